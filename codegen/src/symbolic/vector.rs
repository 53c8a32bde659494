//! 3-vectors and 3×3 matrices of expressions.
//!
//! In: [`ExprId`] components in an [`Arena`]. Out: new components built with the arena's
//! simplifying constructors, so a product with a constant axis such as `[0, 0, 1]` costs
//! nothing beyond the non-zero terms. Matrices are row-major (`m[row][column]`).

use super::arena::{Arena, ExprId};

/// A 3-vector of expressions.
pub type Vec3 = [ExprId; 3];

/// A row-major 3×3 matrix of expressions.
pub type Mat3 = [[ExprId; 3]; 3];

/// The constant vector `values`.
pub fn constant_vector(arena: &mut Arena, values: [f64; 3]) -> Vec3 {
    values.map(|value| arena.constant(value))
}

/// The constant matrix `values`.
pub fn constant_matrix(arena: &mut Arena, values: [[f64; 3]; 3]) -> Mat3 {
    values.map(|row| row.map(|value| arena.constant(value)))
}

/// The zero vector.
pub fn zero_vector(arena: &mut Arena) -> Vec3 {
    constant_vector(arena, [0.0; 3])
}

/// `a + b`.
pub fn add(arena: &mut Arena, a: Vec3, b: Vec3) -> Vec3 {
    [0, 1, 2].map(|axis| arena.add(a[axis], b[axis]))
}

/// `a − b`.
pub fn sub(arena: &mut Arena, a: Vec3, b: Vec3) -> Vec3 {
    [0, 1, 2].map(|axis| arena.sub(a[axis], b[axis]))
}

/// `factor · a`.
pub fn scale(arena: &mut Arena, factor: ExprId, a: Vec3) -> Vec3 {
    a.map(|component| arena.mul(factor, component))
}

/// `a · b`.
pub fn dot(arena: &mut Arena, a: Vec3, b: Vec3) -> ExprId {
    let products: Vec<ExprId> = (0..3).map(|axis| arena.mul(a[axis], b[axis])).collect();
    arena.sum(products)
}

/// `a × b`.
pub fn cross(arena: &mut Arena, a: Vec3, b: Vec3) -> Vec3 {
    let component = |arena: &mut Arena, i: usize, j: usize| {
        let left = arena.mul(a[i], b[j]);
        let right = arena.mul(a[j], b[i]);
        arena.sub(left, right)
    };
    [
        component(arena, 1, 2),
        component(arena, 2, 0),
        component(arena, 0, 1),
    ]
}

/// `m v`.
pub fn mat_vec(arena: &mut Arena, m: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|row| dot(arena, m[row], v))
}

/// `mᵀ v`.
pub fn mat_t_vec(arena: &mut Arena, m: &Mat3, v: Vec3) -> Vec3 {
    let transposed = transpose(m);
    mat_vec(arena, &transposed, v)
}

/// `mᵀ`.
pub fn transpose(m: &Mat3) -> Mat3 {
    [0, 1, 2].map(|row| [0, 1, 2].map(|column| m[column][row]))
}

/// `a b`.
pub fn mat_mul(arena: &mut Arena, a: &Mat3, b: &Mat3) -> Mat3 {
    let columns = transpose(b);
    [0, 1, 2].map(|row| [0, 1, 2].map(|column| dot(arena, a[row], columns[column])))
}

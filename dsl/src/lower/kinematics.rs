//! Rigid transforms for the manipulator front end: roll-pitch-yaw, Denavit–Hartenberg rows,
//! composition, and moving inertial parameters between frames.
//!
//! Conventions (all transforms map child coordinates to parent: `p_parent = R p_child + t`):
//! * `rpy = [roll, pitch, yaw]` is URDF's fixed-axis convention,
//!   `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
//! * Modified DH (Craig): the fixed part of joint `i` is `Rx(α) · Tx(a) · Rz(θ) · Tz(d)`,
//!   followed by the joint motion about (or along) the new `z`; this is directly a joint
//!   origin of the IR.
//! * Standard DH: joint `i` is `Rz(θ + q) · Tz(d) · Tx(a) · Rx(α)`, i.e. the motion `Rz(q)`
//!   *first* and then the fixed part `F_i = Rz(θ) · Tz(d) · Tx(a) · Rx(α)`. So the chain
//!   `Rz(q1) F1 Rz(q2) F2 … Rz(qn) Fn` becomes IR joints whose origins are
//!   `I, F1, F2, …, F(n-1)`, with `Fn` composed into the tool frame. Link `i`'s DH frame is
//!   the IR link frame `i` moved by `F_i`, so inertials given in the DH frame transform as
//!   `com' = R com + t` and `I' = R I Rᵀ` with `(R, t) = F_i`.

use crate::ir::Transform;

type Matrix = [[f64; 3]; 3];

fn multiply(a: &Matrix, b: &Matrix) -> Matrix {
    let mut out = [[0.0; 3]; 3];
    for (row, out_row) in out.iter_mut().enumerate() {
        for (column, slot) in out_row.iter_mut().enumerate() {
            *slot = (0..3).map(|k| a[row][k] * b[k][column]).sum();
        }
    }
    out
}

fn apply(rotation: &Matrix, vector: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (row, slot) in out.iter_mut().enumerate() {
        *slot = (0..3).map(|k| rotation[row][k] * vector[k]).sum();
    }
    out
}

fn transpose(matrix: &Matrix) -> Matrix {
    let mut out = [[0.0; 3]; 3];
    for (row, out_row) in out.iter_mut().enumerate() {
        for (column, slot) in out_row.iter_mut().enumerate() {
            *slot = matrix[column][row];
        }
    }
    out
}

/// Rotation about x by `angle`.
pub fn rotation_x(angle: f64) -> Matrix {
    let (s, c) = angle.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Rotation about y by `angle`.
pub fn rotation_y(angle: f64) -> Matrix {
    let (s, c) = angle.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// Rotation about z by `angle`.
pub fn rotation_z(angle: f64) -> Matrix {
    let (s, c) = angle.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// A pure rotation.
pub fn rotation(rotation: Matrix) -> Transform {
    Transform {
        translation: [0.0; 3],
        rotation,
    }
}

/// A pure translation.
pub fn translation(translation: [f64; 3]) -> Transform {
    Transform {
        translation,
        rotation: Transform::IDENTITY.rotation,
    }
}

/// `a · b`: first `b`'s frame inside `a`'s child frame.
pub fn compose(a: &Transform, b: &Transform) -> Transform {
    let rotated = apply(&a.rotation, b.translation);
    Transform {
        translation: [
            a.translation[0] + rotated[0],
            a.translation[1] + rotated[1],
            a.translation[2] + rotated[2],
        ],
        rotation: multiply(&a.rotation, &b.rotation),
    }
}

/// The transform of `xyz` and URDF `rpy`.
pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Transform {
    let rotation = multiply(
        &multiply(&rotation_z(rpy[2]), &rotation_y(rpy[1])),
        &rotation_x(rpy[0]),
    );
    Transform {
        translation: xyz,
        rotation,
    }
}

/// URDF `[roll, pitch, yaw]` of a rotation matrix (pitch in [-π/2, π/2]).
pub fn rpy_of(rotation: &Matrix) -> [f64; 3] {
    let pitch = (-rotation[2][0]).clamp(-1.0, 1.0).asin();
    if rotation[2][0].abs() < 1.0 - 1e-12 {
        [
            rotation[2][1].atan2(rotation[2][2]),
            pitch,
            rotation[1][0].atan2(rotation[0][0]),
        ]
    } else {
        // Gimbal lock: only roll ∓ yaw is defined; report it as a roll with zero yaw.
        [(-rotation[1][2]).atan2(rotation[1][1]), pitch, 0.0]
    }
}

/// Modified (Craig) DH fixed part `Rx(α) Tx(a) Rz(θ) Tz(d)`.
pub fn dh_modified(a: f64, alpha: f64, d: f64, theta: f64) -> Transform {
    let fixed = compose(&rotation(rotation_x(alpha)), &translation([a, 0.0, 0.0]));
    let fixed = compose(&fixed, &rotation(rotation_z(theta)));
    compose(&fixed, &translation([0.0, 0.0, d]))
}

/// Standard DH fixed part `Rz(θ) Tz(d) Tx(a) Rx(α)` (the motion `Rz(q)` comes before it).
pub fn dh_standard(a: f64, alpha: f64, d: f64, theta: f64) -> Transform {
    let fixed = compose(&rotation(rotation_z(theta)), &translation([0.0, 0.0, d]));
    let fixed = compose(&fixed, &translation([a, 0.0, 0.0]));
    compose(&fixed, &rotation(rotation_x(alpha)))
}

/// Expresses a centre of mass and an inertia tensor given in a child frame in the parent
/// frame of `transform`: `com' = R com + t`, `I' = R I Rᵀ`.
pub fn move_inertials(
    transform: &Transform,
    com: [f64; 3],
    inertia: &Matrix,
) -> ([f64; 3], Matrix) {
    let rotated = apply(&transform.rotation, com);
    let com = [
        rotated[0] + transform.translation[0],
        rotated[1] + transform.translation[1],
        rotated[2] + transform.translation[2],
    ];
    let inertia = multiply(
        &multiply(&transform.rotation, inertia),
        &transpose(&transform.rotation),
    );
    (com, inertia)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Transform, b: &Transform) -> bool {
        let translation = a
            .translation
            .iter()
            .zip(&b.translation)
            .all(|(x, y)| (x - y).abs() < 1e-12);
        let rotation = a
            .rotation
            .iter()
            .flatten()
            .zip(b.rotation.iter().flatten())
            .all(|(x, y)| (x - y).abs() < 1e-12);
        translation && rotation
    }

    #[test]
    fn rpy_is_fixed_axis_zyx() {
        // Yaw 90°: x maps to y.
        let yaw = from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = apply(&yaw.rotation, [1.0, 0.0, 0.0]);
        assert!((x[1] - 1.0).abs() < 1e-12 && x[0].abs() < 1e-12);
        // Roll then yaw (fixed axes): z -> (roll 90° about x) -> -y -> (yaw 90° about z) -> x.
        let both = from_xyz_rpy(
            [0.0; 3],
            [
                std::f64::consts::FRAC_PI_2,
                0.0,
                std::f64::consts::FRAC_PI_2,
            ],
        );
        let z = apply(&both.rotation, [0.0, 0.0, 1.0]);
        assert!((z[0] - 1.0).abs() < 1e-12, "{z:?}");
        let rpy = [0.3, -0.4, 1.1];
        let round_trip = rpy_of(&from_xyz_rpy([0.0; 3], rpy).rotation);
        for (a, b) in rpy.iter().zip(round_trip) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn dh_rows_match_their_definitions() {
        // Modified DH with only `a`: a pure x translation; with only α: a pure x rotation.
        assert!(close(
            &dh_modified(0.5, 0.0, 0.0, 0.0),
            &translation([0.5, 0.0, 0.0])
        ));
        assert!(close(
            &dh_modified(0.0, 0.7, 0.0, 0.0),
            &rotation(rotation_x(0.7))
        ));
        // Standard DH with θ = 90° and a = 1: the x offset is turned onto y.
        let row = dh_standard(1.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!((row.translation[1] - 1.0).abs() < 1e-12 && row.translation[0].abs() < 1e-12);
    }

    #[test]
    fn inertials_move_with_the_frame() {
        let turn = from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let (com, inertia) = move_inertials(
            &turn,
            [1.0, 0.0, 0.0],
            &[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]],
        );
        assert!((com[0] - 1.0).abs() < 1e-12 && (com[1] - 1.0).abs() < 1e-12);
        // The x and y moments swap under a quarter turn about z.
        assert!((inertia[0][0] - 2.0).abs() < 1e-12 && (inertia[1][1] - 1.0).abs() < 1e-12);
    }
}

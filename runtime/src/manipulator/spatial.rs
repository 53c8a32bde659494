//! Small vector-algebra helpers: the skew matrix and Plücker spatial vectors.
//!
//! A spatial motion vector is `v̂ = [ω; v_O]`: the angular velocity and the linear velocity of
//! the body point momentarily at the base origin `O`, both in base coordinates. A spatial
//! force is `f̂ = [n_O; f]`: the moment about `O` and the force. Power is `v̂ᵀ f̂`.
//!
//! With `[x]` the skew matrix of `x` (`[x] y = x × y`):
//!
//! ```text
//! crm(v̂) = [[ω], 0; [v], [ω]]       motion cross product  v̂ × m̂ = crm(v̂) m̂
//! crf(v̂) = −crm(v̂)ᵀ = [[ω], [v]; 0, [ω]]   force cross product
//! I_O = [[I_c + m [c][c]ᵀ, m [c]]; [m [c]ᵀ, m 1]]   spatial inertia of a body at O
//! ```
//!
//! where `c` is the centre of mass and `I_c` the inertia tensor about it, in base axes. Then
//! `I_O v̂ = [h_O; m v_c]` (angular momentum about `O`, linear momentum) and the kinetic energy
//! is `½ v̂ᵀ I_O v̂`. A body-fixed quantity moving with spatial velocity `v̂` changes as
//! `d m̂/dt = crm(v̂) m̂` (motion vectors) and `dI_O/dt = crf(v̂) I_O − I_O crm(v̂)` (inertias)
//! (Featherstone, *Rigid Body Dynamics Algorithms*, §2.9–2.13).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// `[x]`, the matrix with `[x] y = x × y`.
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Spatial motion vector from its angular and linear parts.
pub fn motion_vector(angular: &Vector3<f64>, linear: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
    )
}

/// The motion cross-product matrix `crm(v̂)`.
pub fn motion_cross(motion: &Vector6<f64>) -> Matrix6<f64> {
    let angular = skew(&motion.fixed_rows::<3>(0).into_owned());
    let linear = skew(&motion.fixed_rows::<3>(3).into_owned());
    let mut matrix = Matrix6::zeros();
    matrix.fixed_view_mut::<3, 3>(0, 0).copy_from(&angular);
    matrix.fixed_view_mut::<3, 3>(3, 0).copy_from(&linear);
    matrix.fixed_view_mut::<3, 3>(3, 3).copy_from(&angular);
    matrix
}

/// The force cross-product matrix `crf(v̂) = −crm(v̂)ᵀ`.
pub fn force_cross(motion: &Vector6<f64>) -> Matrix6<f64> {
    -motion_cross(motion).transpose()
}

/// Spatial inertia at the base origin of a body with `mass`, centre of mass `center` and
/// inertia tensor `inertia_about_center` (both in base coordinates).
pub fn spatial_inertia(
    mass: f64,
    center: &Vector3<f64>,
    inertia_about_center: &Matrix3<f64>,
) -> Matrix6<f64> {
    let center_skew = skew(center);
    let mut matrix = Matrix6::zeros();
    matrix
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(inertia_about_center + mass * center_skew * center_skew.transpose()));
    matrix
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(mass * center_skew));
    matrix
        .fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(mass * center_skew.transpose()));
    matrix
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(mass * Matrix3::identity()));
    matrix
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_the_cross_product() {
        let x = Vector3::new(0.3, -1.2, 2.0);
        let y = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&x) * y - x.cross(&y)).norm() < 1e-15);
    }

    #[test]
    fn spatial_inertia_gives_momentum_and_energy() {
        let mass = 2.5;
        let center = Vector3::new(0.1, -0.2, 0.3);
        let inertia = Matrix3::new(0.2, 0.01, 0.0, 0.01, 0.3, 0.02, 0.0, 0.02, 0.25);
        let omega = Vector3::new(0.5, -1.0, 2.0);
        let origin_velocity = Vector3::new(1.0, 0.5, -0.3);
        let center_velocity = origin_velocity + omega.cross(&center);
        let momentum =
            spatial_inertia(mass, &center, &inertia) * motion_vector(&omega, &origin_velocity);
        let linear = mass * center_velocity;
        let angular_about_origin = inertia * omega + center.cross(&linear);
        assert!((momentum.fixed_rows::<3>(3) - linear).norm() < 1e-14);
        assert!((momentum.fixed_rows::<3>(0) - angular_about_origin).norm() < 1e-14);
        let energy = 0.5 * motion_vector(&omega, &origin_velocity).dot(&momentum);
        let expected =
            0.5 * mass * center_velocity.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
        assert!((energy - expected).abs() < 1e-13);
    }
}

//! The environment of a force-control scenario: a flat, frictionless, task-space wall.
//!
//! In: the tool origin's position `x` and velocity `ẋ` (base frame). Out: the force the
//! wall exerts on the tool.
//!
//! The wall is the half-space behind a plane through `surface_point` with unit `normal`
//! pointing out of the wall into free space. With penetration `δ = (x_w − x)·n` and its rate
//! `δ̇ = −ẋ·n`, a Kelvin–Voigt contact gives
//!
//! ```text
//! F_env = max(0, k δ + b δ̇) n      when δ > 0,   0 otherwise
//! ```
//!
//! The `max(0, …)` keeps the contact unilateral: the wall only pushes, even while the tool
//! leaves it faster than the spring relaxes (otherwise the damper would pull the tool in).

use nalgebra::{Unit, Vector3};

/// A task-space wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Unit normal pointing out of the wall into free space.
    pub normal: Unit<Vector3<f64>>,
    /// Any point on the wall surface, m.
    pub surface_point: Vector3<f64>,
    /// Contact stiffness `k`, N/m.
    pub stiffness: f64,
    /// Contact damping `b`, N·s/m.
    pub damping: f64,
}

impl Wall {
    /// Penetration depth `δ` of `position` (negative in free space), m.
    pub fn penetration(&self, position: &Vector3<f64>) -> f64 {
        (self.surface_point - position).dot(&self.normal)
    }

    /// Force the wall exerts on a tool at `position` moving with `velocity`, N.
    pub fn contact_force(&self, position: &Vector3<f64>, velocity: &Vector3<f64>) -> Vector3<f64> {
        let penetration = self.penetration(position);
        if penetration <= 0.0 {
            return Vector3::zeros();
        }
        let penetration_rate = -velocity.dot(&self.normal);
        let magnitude = (self.stiffness * penetration + self.damping * penetration_rate).max(0.0);
        self.normal.into_inner() * magnitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> Wall {
        Wall {
            normal: Vector3::y_axis(),
            surface_point: Vector3::new(0.0, 0.2, 0.0),
            stiffness: 1000.0,
            damping: 10.0,
        }
    }

    #[test]
    fn no_force_in_free_space() {
        let wall = floor();
        assert_eq!(
            wall.contact_force(&Vector3::new(0.3, 0.25, 0.0), &Vector3::new(0.0, -1.0, 0.0)),
            Vector3::zeros()
        );
    }

    #[test]
    fn spring_and_damper_push_out_only() {
        let wall = floor();
        let inside = Vector3::new(0.0, 0.19, 0.0);
        let pressing = wall.contact_force(&inside, &Vector3::new(0.0, -0.5, 0.0));
        assert!((pressing - Vector3::new(0.0, 1000.0 * 0.01 + 10.0 * 0.5, 0.0)).norm() < 1e-12);
        // Leaving fast: k δ + b δ̇ = 10 − 20 < 0, so the wall lets go instead of pulling.
        let leaving = wall.contact_force(&inside, &Vector3::new(0.0, 2.0, 0.0));
        assert_eq!(leaving, Vector3::zeros());
    }
}

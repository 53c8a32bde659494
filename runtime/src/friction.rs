//! Evaluation of the IR's friction model (see [`plantc_dsl::ir::Friction`] for its definition).

use plantc_dsl::ir::{Friction, FrictionTable};

/// Friction torque (N·m, or N for a prismatic joint) at velocity `velocity`:
/// `viscous·v + coulomb·clamp(v / v_s, −1, 1) + table(v)`.
pub fn friction_torque(friction: &Friction, velocity: f64) -> f64 {
    let ramp = (velocity / friction.coulomb_smoothing_velocity).clamp(-1.0, 1.0);
    let table = friction
        .table
        .as_ref()
        .map_or(0.0, |table| table_torque(table, velocity));
    friction.viscous * velocity + friction.coulomb * ramp + table
}

/// Linear interpolation in a friction table, held constant beyond its ends.
pub fn table_torque(table: &FrictionTable, velocity: f64) -> f64 {
    let (velocities, torques) = (&table.velocity, &table.torque);
    let last = velocities.len() - 1;
    if velocity <= velocities[0] {
        return torques[0];
    }
    if velocity >= velocities[last] {
        return torques[last];
    }
    // Invariant from the front end: velocities strictly increase and there are ≥ 2 points,
    // so exactly one segment brackets `velocity`.
    let upper = velocities.partition_point(|&v| v <= velocity).min(last);
    let lower = upper - 1;
    let fraction = (velocity - velocities[lower]) / (velocities[upper] - velocities[lower]);
    torques[lower] + fraction * (torques[upper] - torques[lower])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> FrictionTable {
        FrictionTable {
            velocity: vec![-1.0, 0.0, 2.0],
            torque: vec![-3.0, 0.0, 4.0],
        }
    }

    #[test]
    fn table_interpolates_and_holds_ends() {
        let table = table();
        assert_eq!(table_torque(&table, -5.0), -3.0);
        assert_eq!(table_torque(&table, -0.5), -1.5);
        assert_eq!(table_torque(&table, 0.0), 0.0);
        assert_eq!(table_torque(&table, 1.0), 2.0);
        assert_eq!(table_torque(&table, 2.0), 4.0);
        assert_eq!(table_torque(&table, 9.0), 4.0);
    }

    #[test]
    fn coulomb_ramp_saturates() {
        let friction = Friction {
            viscous: 0.5,
            coulomb: 2.0,
            coulomb_smoothing_velocity: 0.1,
            table: Some(table()),
        };
        assert!((friction_torque(&friction, 0.05) - (0.025 + 1.0 + 0.1)).abs() < 1e-12);
        assert!((friction_torque(&friction, -3.0) - (-1.5 - 2.0 - 3.0)).abs() < 1e-12);
    }
}

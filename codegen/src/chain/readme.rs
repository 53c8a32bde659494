//! The README sections of a generated chain crate: how to call it, every constant and where it
//! comes from, and the cost of every `step`.
//!
//! In: a [`ChainDesign`] and its model. Out: Markdown listing, block by block, the model
//! parameters used (by their parameter path), the derivation, and every coefficient that the
//! generated code contains, in the same shortest round-trip form as the code. Deterministic.

use std::fmt::Write as _;

use nalgebra::DMatrix;
use plantc_dsl::ir::{Chain, ModelObserverMethod};

use super::FunctionOperationCount;
use super::design::{ChainDesign, observer_path};

fn matrix_lines(out: &mut String, name: &str, matrix: &DMatrix<f64>) {
    for row in 0..matrix.nrows() {
        let entries: Vec<String> = (0..matrix.ncols())
            .map(|column| format!("{:?}", matrix[(row, column)]))
            .collect();
        let _ = writeln!(out, "    {name}[{row}] = [{}]", entries.join(", "));
    }
}

fn block(out: &mut String, title: &str, parameters: &[(String, f64, &str)], derivation: &str) {
    let _ = writeln!(out, "### {title}\n");
    let _ = writeln!(out, "Model parameters:\n");
    for (path, value, unit) in parameters {
        let _ = writeln!(out, "- `{path}` = {value:?} {unit}");
    }
    let _ = writeln!(out, "\nDerivation: {derivation}\n");
}

/// "How to call it", the provenance section and "Operations per call".
pub fn sections(
    design: &ChainDesign,
    chain: &Chain,
    counts: &[FunctionOperationCount],
    crate_name: &str,
) -> String {
    let mut out = String::from("## How to call it\n\n");
    if design.pid.is_some() {
        let _ = write!(
            out,
            "Call `step` once per `SAMPLE_TIME` ({} s), with the measurements of that sample:\n\n\
             ```rust,ignore\n\
             let mut controller = {crate_name}::Controller::new();\n\
             // every period:\n\
             let measurement = {crate_name}::Measurement {{ current, motor_position, motor_velocity }};\n\
             let output = controller.step(&measurement, reference);\n\
             drive.set_current(output.current_ref);\n\
             ```\n\n\
             The observers can also be used on their own: ",
            design.sample_time
        );
    } else {
        let _ = write!(
            out,
            "Call each observer's `step` once per `SAMPLE_TIME` ({} s), with the measurements \
             of that sample: ",
            design.sample_time
        );
    }
    let _ = write!(
        out,
        "`DisturbanceObserver::step(current, motor_velocity)`, \
         `ReactionTorqueObserver::step(current, motor_velocity)`, \
         `PositionObserver::step(motor_position, motor_velocity, reaction_torque)`, \
         `ModelObserver::step(motor_position, motor_velocity, reaction_torque)` and \
         `RigidMotionEstimator::step(reaction_torque)` (each present when the model asks for it). \
         Units: A, rad, rad/s, N*m.\n\n"
    );
    if let Some(pid) = &design.pid {
        out.push_str(&crate::faults::readme_section(
            "`Controller::step`",
            &[
                crate::faults::BoundRow {
                    slot: "`current`".into(),
                    constant: "`MEASURED_CURRENT_BOUND` = 2 × the current limit",
                    value: crate::faults::readme_value(
                        crate::faults::measured_current_bound(pid.current_limit),
                        "A",
                    ),
                },
                crate::faults::BoundRow {
                    slot: "`motor_velocity`".into(),
                    constant: "`MOTOR_VELOCITY_BOUND` = π / `SAMPLE_TIME`",
                    value: crate::faults::readme_value(
                        crate::faults::velocity_bound(design.sample_time),
                        "rad/s",
                    ),
                },
                crate::faults::BoundRow {
                    slot: "`motor_position`".into(),
                    constant: "`MOTOR_POSITION_BOUND` = 10⁶ rad",
                    value: crate::faults::readme_value(crate::faults::POSITION_BOUND, "rad"),
                },
            ],
        ));
    }
    out.push_str("## Constants and where they come from\n\n");
    out.push_str(&provenance(design, chain));
    out.push_str("## Operations per call\n\n");
    for entry in counts {
        let _ = writeln!(
            out,
            "- `{}`: {} flops ({} additions, {} multiplications, {} divisions), {} comparisons",
            entry.function,
            entry.count.flops(),
            entry.count.additions,
            entry.count.multiplications,
            entry.count.divisions,
            entry.count.comparisons
        );
    }
    out
}

/// The provenance section; see the module docs.
fn provenance(design: &ChainDesign, chain: &Chain) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Sample time `SAMPLE_TIME` = {:?} s (`sample_time`); discretisation: {}.\n",
        design.sample_time, design.discretization_name
    );
    let _ = writeln!(
        out,
        "Each block below is a discrete state-space system `x[k+1] = Phi x[k] + Gamma u[k]`, \
         `y[k] = C x[k] + D u[k]`; the generated `step` first outputs `y[k]`, then advances the state. \
         Exact zeros are not emitted.\n"
    );
    if let Some(dob) = &design.disturbance {
        let path = observer_path("disturbance");
        block(
            &mut out,
            "DisturbanceObserver",
            &[
                (format!("{path}.bandwidth"), dob.bandwidth, "rad/s"),
                (
                    format!("{path}.nominal_inertia"),
                    dob.nominal_inertia,
                    "kg*m^2",
                ),
                (
                    format!("{path}.nominal_torque_constant"),
                    dob.nominal_torque_constant,
                    "N*m/A",
                ),
            ],
            "continuous filter A = -g, B = [g k_to, g^2 J_mo], C = 1, D = [0, -g J_mo] on inputs (current, motor_velocity), discretised.",
        );
        write_system(&mut out, &dob.system);
    }
    if let Some(rtob) = &design.reaction_torque {
        let path = observer_path("reaction_torque");
        block(
            &mut out,
            "ReactionTorqueObserver and identified_friction_torque",
            &[
                (format!("{path}.bandwidth"), rtob.bandwidth, "rad/s"),
                (format!("{path}.inertia"), rtob.inertia, "kg*m^2"),
                (
                    format!("{path}.torque_constant"),
                    rtob.torque_constant,
                    "N*m/A",
                ),
                (
                    format!("{path}.viscous"),
                    rtob.friction.viscous,
                    "N*m*s/rad",
                ),
                (format!("{path}.coulomb"), rtob.friction.coulomb, "N*m"),
                (
                    format!("{path}.coulomb_smoothing"),
                    rtob.friction.coulomb_smoothing_velocity,
                    "rad/s",
                ),
            ],
            &format!(
                "continuous filter A = -g, B = [g k_t, g^2 J, -g], C = 1, D = [0, -g J, 0] on inputs (current, motor_velocity, friction), discretised; \
                 the friction input is identified_friction_torque(w_f) = viscous*w + coulomb*clamp(w * {:?} s/rad, -1, 1) + table(w) at w = w_f, \
                 {:?} s/rad = 1/coulomb_smoothing, and w_f the friction velocity: motor_velocity through the friction-velocity filter \
                 A = -g, B = g, C = 1, D = 0, discretised the same way (its matrices follow the observer's).",
                1.0 / rtob.friction.coulomb_smoothing_velocity,
                1.0 / rtob.friction.coulomb_smoothing_velocity,
            ),
        );
        write_system(&mut out, &rtob.system);
        write_system(&mut out, &rtob.friction_velocity);
    }
    if let Some(system) = &design.rigid_motion {
        let parameters: Vec<(String, f64, &str)> = chain
            .masses
            .iter()
            .map(|mass| (format!("{}.inertia", mass.name), mass.inertia, "kg*m^2"))
            .collect();
        block(
            &mut out,
            "RigidMotionEstimator",
            &parameters,
            &format!(
                "double integrator of reaction_torque / {:?} kg*m^2 (the sum of the mass inertias), zero-order hold.",
                design.total_mass_inertia
            ),
        );
        write_system(&mut out, system);
    }
    let mut chain_parameters: Vec<(String, f64, &str)> = Vec::new();
    for (index, (mass, coupling)) in chain.masses.iter().zip(&chain.couplings).enumerate() {
        let inner = if index == 0 {
            chain.actuator.name.clone()
        } else {
            chain.masses[index - 1].name.clone()
        };
        chain_parameters.push((format!("{}.inertia", mass.name), mass.inertia, "kg*m^2"));
        chain_parameters.push((
            format!("coupling.{inner}-{}.stiffness", mass.name),
            coupling.stiffness,
            "N*m/rad",
        ));
        chain_parameters.push((
            format!("coupling.{inner}-{}.damping", mass.name),
            coupling.damping,
            "N*m*s/rad",
        ));
    }
    if let Some(position) = &design.position {
        let mut parameters = chain_parameters.clone();
        parameters.push((
            format!("{}.derivative_bandwidth", observer_path("position")),
            position.derivative_bandwidth,
            "rad/s",
        ));
        block(
            &mut out,
            "PositionObserver",
            &parameters,
            &format!(
                "states per coupling: the deflection e_c = tau_c/(B_c s + k_c) (when B_c > 0), then two filtered-derivative states \
                 per mass except the last; inputs (motor_position, reaction_torque), outputs the mass positions; discretised as one \
                 system by {}.",
                position.discretization_name
            ),
        );
        write_system(&mut out, &position.system);
    }
    if let (Some(model_observer), Some(requested)) = (&design.model, &chain.observers.model) {
        let path = observer_path("model");
        let mut parameters = chain_parameters.clone();
        match &requested.method {
            ModelObserverMethod::Kalman {
                process_noise,
                measurement_noise,
            } => {
                parameters.push((format!("{path}.process_noise"), *process_noise, "N*m"));
                parameters.push((
                    format!("{path}.measurement_noise"),
                    *measurement_noise,
                    "N*m",
                ));
            }
            ModelObserverMethod::Luenberger { poles } => {
                for (index, pole) in poles.iter().enumerate() {
                    parameters.push((format!("{path}.poles.{index}"), *pole, "rad/s"));
                }
            }
        }
        block(
            &mut out,
            "ModelObserver",
            &parameters,
            &format!(
                "chain model with states (positions, velocities) of the masses and z, the reaction-torque observer's \
                 low-pass of the first coupling's torque tau_1 (z' = g (tau_1 - z)); inputs (motor_position, \
                 motor_velocity); measurement z compared with reaction_torque; {}.",
                model_observer.method_description
            ),
        );
        let entries: Vec<String> = model_observer
            .gain
            .iter()
            .map(|value| format!("{value:?}"))
            .collect();
        let gain_line = format!("L = [{}]", entries.join(", "));
        // The code folds the correction into the prediction: x⁻ ← Φ x⁻ + (Φ L)·innovation + Γ u.
        let predictor: Vec<String> = (&model_observer.plant.phi * &model_observer.gain)
            .iter()
            .map(|value| format!("{value:?}"))
            .collect();
        let predictor_line = format!("Phi L = [{}]", predictor.join(", "));
        write_system_with(
            &mut out,
            &model_observer.plant,
            &[gain_line, predictor_line],
        );
    }
    if let (Some(pid), Some(requested)) = (&design.pid, &chain.pid) {
        block(
            &mut out,
            "Controller",
            &[
                ("controller.pid.kp".into(), requested.kp, "A/rad"),
                ("controller.pid.ki".into(), requested.ki, "A/(rad*s)"),
                ("controller.pid.kd".into(), requested.kd, "A*s/rad"),
                (
                    "controller.pid.derivative_bandwidth".into(),
                    requested.derivative_bandwidth,
                    "rad/s",
                ),
                (
                    format!("{}.current_limit", chain.actuator.name),
                    chain.actuator.current_limit,
                    "A",
                ),
            ],
            &format!(
                "PID on mass `{}` with derivative filter z' = g_d (estimate - z), error rate = -g_d (estimate - z), discretised; \
                 compensation gain 1/k_to = {}.",
                design.mass_names[pid.target],
                pid.compensation_gain
                    .map_or("none (no disturbance observer)".to_owned(), |gain| format!(
                        "{gain:?} A/(N*m)"
                    ))
            ),
        );
        write_system(&mut out, &pid.derivative_filter);
    }
    out
}

fn write_system(out: &mut String, system: &crate::discretize::DiscreteSystem) {
    write_system_with(out, system, &[]);
}

/// The matrices of `system` and `extra` lines (such as an observer gain) in one text block.
fn write_system_with(
    out: &mut String,
    system: &crate::discretize::DiscreteSystem,
    extra: &[String],
) {
    let _ = writeln!(out, "```text");
    matrix_lines(out, "Phi", &system.phi);
    matrix_lines(out, "Gamma", &system.gamma);
    matrix_lines(out, "C", &system.c);
    matrix_lines(out, "D", &system.d);
    for line in extra {
        let _ = writeln!(out, "    {line}");
    }
    let _ = writeln!(out, "```\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::test_models::three_inertia_model;
    use plantc_dsl::SourceMap;
    use plantc_dsl::ir::Plant;

    #[test]
    fn the_controller_example_appears_only_when_a_controller_is_emitted() {
        let model = three_inertia_model();
        let Plant::Chain(chain) = &model.plant else {
            panic!("three-inertia is a chain");
        };
        let mut design =
            crate::chain::design::design(&model, chain, &SourceMap::default()).expect("designs");
        let counts = crate::chain::emit_design(&design, crate::Float::F64).counts;
        let with_pid = sections(&design, chain, &counts, "three_inertia");
        assert!(with_pid.contains("three_inertia::Controller::new()"));
        assert!(with_pid.contains("- `Controller::step`: "));
        design.pid = None;
        let without = sections(&design, chain, &counts, "three_inertia");
        assert!(!without.contains("Controller::new()"), "{without}");
        assert!(without.contains("`DisturbanceObserver::step(current, motor_velocity)`"));
    }
}

//! The README sections of a generated manipulator crate: how to call it, every constant of
//! the observers and controllers and where it comes from, and the cost of every function.
//!
//! In: a checked manipulator model. Out: Markdown, deterministic. The observer coefficients are
//! those of [`super::joint_filters`], printed in the same shortest round-trip form as the code.

use std::fmt::Write as _;

use plantc_dsl::ir::{JointObserver, Manipulator, Model};

use super::joint_filters::{FilterBank, discrete_bank};
use crate::chain::FunctionOperationCount;
use crate::emit::human_number;

/// "How to call it" (with the `*_batch` functions when `batch`), "Constants and where they
/// come from" and "Operations per call" (`counts`, of the derivation the code was emitted
/// from).
pub fn sections(
    model: &Model,
    arm: &Manipulator,
    counts: &[FunctionOperationCount],
    crate_name: &str,
    batch: bool,
) -> String {
    let mut out = String::new();
    calling(&mut out, model, arm, crate_name);
    faults(&mut out, model, arm);
    if batch {
        let names: Vec<String> = super::batch::BATCH_FUNCTIONS
            .iter()
            .map(|function| format!("`{}_batch`", function.name()))
            .collect();
        let _ = writeln!(
            out,
            "Batch evaluation: {} take and return every number as its `LANES` ({}) lanes, one \
             state per lane (`q[joint][state]`), and give exactly the scalar function's result \
             in each lane.\n",
            names.join(", "),
            super::batch::LANES
        );
    }
    constants(&mut out, model, arm);
    let _ = writeln!(out, "## Operations per call\n");
    for FunctionOperationCount { function, count } in counts {
        let _ = writeln!(
            out,
            "- `{function}`: {} flops ({} additions, {} multiplications, {} divisions, {} sin/cos)",
            count.flops(),
            count.additions,
            count.multiplications,
            count.divisions,
            count.sines_cosines
        );
    }
    out
}

fn calling(out: &mut String, model: &Model, arm: &Manipulator, crate_name: &str) {
    let names: Vec<String> = arm
        .joints
        .iter()
        .map(|joint| format!("`{}`", joint.name))
        .collect();
    let _ = writeln!(
        out,
        "## How to call it\n\n\
         `DOF` = {} joints ({}), in this order in every array. Units: rad, rad/s, rad/s² and N·m \
         (m, m/s, m/s² and N for a prismatic joint); currents in A.\n\n\
         Dynamics, all pure functions of `&[f64; DOF]` arguments: `mass_matrix(q)`, \
         `coriolis_matrix(q, qd)` (Christoffel form, `Ṁ − 2C` skew), `coriolis_torque(q, qd)`, \
         `gravity_torque(q)`, `friction_torque(qd)`, `inverse_dynamics(q, qd, qdd)` \
         (`M q̈ + C q̇ + g`), `interactive_torque(q, qd, qdd)`, `tool_pose(q)` (position, \
         row-major rotation), `tool_jacobian(q)` (rows `vx vy vz wx wy wz`), \
         `tool_jacobian_dot_qd(q, qd)`, and `tool_kinematics(q, qd)`, which returns the last \
         three as one `ToolKinematics` from a single pass that shares their sines, cosines \
         and rotations.\n",
        arm.joints.len(),
        names.join(", ")
    );
    let period = human_number(model.sample_time);
    if arm.force.is_some() {
        let _ = writeln!(
            out,
            "Call the hybrid force/position `Controller` once per `SAMPLE_TIME` ({period} s), \
             with the measurements of that sample (each current the one that flowed over the \
             period before it):\n\n\
             ```rust,ignore\n\
             let mut controller = {crate_name}::Controller::new();\n\
             // every period:\n\
             let measurement = {crate_name}::Measurement {{ positions, velocities, currents }};\n\
             let reference = {crate_name}::Reference {{ position, rotation, force }};\n\
             let output = controller.step(&measurement, &reference);\n\
             drives.set_currents(&output.current_reference);\n\
             // output.force_estimate: what the tool exerts, on the rows TASK_JACOBIAN_ROWS\n\
             ```\n"
        );
    } else if arm.acceleration.is_some() {
        let _ = writeln!(
            out,
            "Call `AccelerationController::step` once per `SAMPLE_TIME` ({period} s) with a \
             `JointMeasurement` and a `JointReference` of that sample.\n"
        );
    }
    if arm.observers.disturbance.is_some() || arm.observers.reaction_torque.is_some() {
        let _ = writeln!(
            out,
            "The observers can also run on their own, once per period: \
             `DisturbanceObserver::step(currents, velocities)` and \
             `TorqueEstimator::step(positions, velocities, currents)` (each present when the \
             model asks for it).\n"
        );
    }
}

/// The "Faults" section, for an arm with a generated controller.
fn faults(out: &mut String, model: &Model, arm: &Manipulator) {
    let acceleration = arm.acceleration.is_some() && arm.observers.disturbance.is_some();
    let controllers = match (acceleration, arm.force.is_some()) {
        (true, true) => "`AccelerationController::step`, `Controller::step`",
        (true, false) => "`AccelerationController::step`",
        (false, true) => "`Controller::step`",
        (false, false) => return,
    };
    let currents: Vec<String> = arm
        .joints
        .iter()
        .map(|joint| {
            let bound =
                crate::faults::measured_current_bound(joint.motor_or_placeholder().current_limit);
            format!(
                "`{}`: {}",
                joint.name,
                crate::faults::readme_value(bound, "A")
            )
        })
        .collect();
    out.push_str(&crate::faults::readme_section(
        controllers,
        &[
            crate::faults::BoundRow {
                slot: "`positions[i]`".into(),
                constant: "`POSITION_BOUND` = 10⁶ rad (m)",
                value: crate::faults::readme_value(crate::faults::POSITION_BOUND, "rad (m)"),
            },
            crate::faults::BoundRow {
                slot: "`velocities[i]`".into(),
                constant: "`VELOCITY_BOUND` = π / `SAMPLE_TIME` rad/s (m/s)",
                value: crate::faults::readme_value(
                    crate::faults::velocity_bound(model.sample_time),
                    "rad/s (m/s)",
                ),
            },
            crate::faults::BoundRow {
                slot: "`currents[i]`".into(),
                constant: "`MEASURED_CURRENT_BOUNDS[i]` = 2 × joint `i`'s current limit",
                value: currents.join(", "),
            },
        ],
    ));
}

fn constants(out: &mut String, model: &Model, arm: &Manipulator) {
    let method = model.discretization.name();
    let _ = writeln!(
        out,
        "## Constants and where they come from\n\n\
         Sample time `SAMPLE_TIME` = {:?} s (`sample_time`); discretisation: {method}. The \
         dynamics functions are straight-line expressions whose constants are folded from the \
         joints' origins and axes, the links' inertial parameters, the rotor inertias through \
         the gear ratios and the gravity vector (`plantc inspect` lists every one by its \
         parameter path).\n",
        model.sample_time
    );
    let _ = writeln!(out, "Per joint (parameter paths `joint.NAME.motor.…`):\n");
    for joint in &arm.joints {
        let Some(motor) = &joint.motor else {
            let _ = writeln!(out, "- `{}`: no motor (unactuated)", joint.name);
            continue;
        };
        let _ = writeln!(
            out,
            "- `{}`: nominal inertia `J_n` = {:?} (`nominal_inertia`), nominal torque constant \
             `K_tn` = {:?} (`nominal_torque_constant`), current limit {:?} A (`current_limit`)",
            joint.name, motor.nominal_inertia, motor.nominal_torque_constant, motor.current_limit
        );
    }
    let _ = writeln!(out);
    let banks = [
        (
            &arm.observers.disturbance,
            FilterBank::DisturbanceObserver,
            "DisturbanceObserver",
            "observer.disturbance.bandwidth",
            "per joint `ẋ = −g x + g K_tn I + g² J_n q̇`, `τ̂_dis = x − g J_n q̇`; \
             inputs `[I, q̇]`",
        ),
        (
            &arm.observers.reaction_torque,
            FilterBank::EstimatorLowPass,
            "TorqueEstimator low-pass",
            "observer.reaction_torque.bandwidth",
            "per joint `g/(s + g)` without delay on `v = K_tn (I[k] + I[k−1])/2 − \
             inverse_dynamics(q, q̇, (q̇[k] − q̇[k−1])/Ts) − friction(q̇)`; input `[v]`",
        ),
    ];
    for (observer, bank, title, path, definition) in banks {
        if let Some(observer) = observer {
            observer_bank(out, model, arm, observer, bank, title, path, definition);
        }
    }
    if let Some(gains) = &arm.acceleration {
        let _ = writeln!(out, "### AccelerationController\n");
        for (index, joint) in arm.joints.iter().enumerate() {
            let _ = writeln!(
                out,
                "- `{}`: `kp` = {:?} 1/s², `kv` = {:?} 1/s (`controller.acceleration.kp`, `.kv`)",
                joint.name,
                gains.kp.get(index).copied().unwrap_or(0.0),
                gains.kv.get(index).copied().unwrap_or(0.0)
            );
        }
        let _ = writeln!(out);
    }
    if let Some(force) = &arm.force {
        let axes = |axes: &[plantc_dsl::ir::TaskAxis]| {
            axes.iter()
                .map(|axis| axis.name())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            out,
            "### Controller\n\n\
             Force axes [{}], position axes [{}] (`controller.force.force_axes`, \
             `.position_axes`); `kp` = {:?} 1/s², `kv` = {:?} 1/s, `kf` = {:?} m/(s²·N), \
             `force_damping` = {:?} 1/s, `singularity_damping` = {:?} (`controller.force.…`).\n",
            axes(&force.force_axes),
            axes(&force.position_axes),
            force.kp,
            force.kv,
            force.kf,
            force.force_damping,
            force.singularity_damping
        );
    }
    let tables: Vec<&str> = arm
        .joints
        .iter()
        .filter(|joint| joint.friction.table.is_some())
        .map(|joint| joint.name.as_str())
        .collect();
    if !tables.is_empty() {
        let _ = writeln!(
            out,
            "Friction tables `FRICTION_TABLE_JOINT_i` of joints {}: the points of \
             `joint.NAME.friction.table` with the slope to the next point computed by plantc.\n",
            tables.join(", ")
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn observer_bank(
    out: &mut String,
    model: &Model,
    arm: &Manipulator,
    observer: &JointObserver,
    bank: FilterBank,
    title: &str,
    path: &str,
    definition: &str,
) {
    let _ = writeln!(out, "### {title}\n\nDefinition: {definition}.\n");
    let Ok(system) = discrete_bank(arm, observer, bank, model.sample_time, model.discretization)
    else {
        return;
    };
    let n = arm.joints.len();
    for (index, joint) in arm.joints.iter().enumerate() {
        let inputs: Vec<String> = (0..system.gamma.ncols() / n)
            .map(|input| format!("{:?}", system.gamma[(index, input * n + index)]))
            .collect();
        let feedthrough: Vec<String> = (0..system.d.ncols() / n)
            .map(|input| format!("{:?}", system.d[(index, input * n + index)]))
            .collect();
        let _ = writeln!(
            out,
            "- `{}`: `g` = {:?} rad/s (`{path}`); Phi = {:?}, Gamma = [{}], C = {:?}, D = [{}]",
            joint.name,
            observer.bandwidth.get(index).copied().unwrap_or(0.0),
            system.phi[(index, index)],
            inputs.join(", "),
            system.c[(index, index)],
            feedthrough.join(", ")
        );
    }
    let _ = writeln!(out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manipulator::control::test_arms::two_link_arm;

    #[test]
    fn readme_lists_the_observer_coefficients_gains_and_every_function() {
        let (model, source_map) = two_link_arm();
        let plantc_dsl::ir::Plant::Manipulator(arm) = &model.plant else {
            panic!("two-link arm is a manipulator");
        };
        let counts = crate::derive(&model, &source_map, crate::Float::F64)
            .expect("derives")
            .operation_counts;
        let text = sections(&model, arm, &counts, "two_link_arm", false);
        // ZOH pole of the 200 rad/s observers at 1 ms, as printed in the generated code.
        let pole = format!("Phi = {:?}", (-200.0_f64 * 1e-3).exp());
        assert_eq!(text.matches(&pole).count(), 4, "{text}");
        assert!(text.contains("`force_damping` = 80.0 1/s"));
        assert!(text.contains("two_link_arm::Controller::new()"));
        for (function, count) in crate::manipulator::operation_counts(arm) {
            let line = format!("- `{function}`: {} flops", count.flops());
            assert!(text.contains(&line), "{line}");
        }
        assert_eq!(
            text,
            sections(&model, arm, &counts, "two_link_arm", false),
            "deterministic"
        );
        assert!(!text.contains("_batch"));
        let batched = sections(&model, arm, &counts, "two_link_arm", true);
        for function in crate::manipulator::batch::BATCH_FUNCTIONS {
            assert!(
                batched.contains(&format!("`{}_batch`", function.name())),
                "{}",
                function.name()
            );
        }
    }
}

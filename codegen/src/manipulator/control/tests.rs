//! Unit tests of the controller emission: shape of the emitted items, safety properties of the
//! generated text, the task rows, bad input, and snapshots of the emitted source.

use plantc_dsl::ir::{Model, Plant, TaskAxis};

use super::test_arms::{
    THREE_DOF_DIRECT_DRIVE, compile_model, two_link_arm, two_link_arm_with_force_axes,
};
use super::*;
use crate::Float;

fn options(float: Float) -> EmitOptions {
    EmitOptions {
        float,
        module: true,
        model_path: "models/two-link-arm.plant".into(),
        batch: false,
    }
}

fn emitted_source(model: &Model, source_map: &SourceMap, float: Float) -> String {
    let Plant::Manipulator(arm) = &model.plant else {
        panic!("manipulator");
    };
    let tokens = emit_controllers(arm, source_map, &options(float)).expect("emits");
    crate::emit::format_items(tokens).expect("the emitted tokens parse as Rust items")
}

#[test]
fn task_rows_are_in_jacobian_order_with_their_laws() {
    let gains = ForceController {
        force_axes: vec![TaskAxis::Z, TaskAxis::X],
        position_axes: vec![TaskAxis::Rz, TaskAxis::Y],
        kp: 1.0,
        kv: 1.0,
        kf: 1.0,
        force_damping: 0.0,
        singularity_damping: 0.1,
    };
    let rows = task_rows(&gains);
    let summary: Vec<(usize, RowLaw)> =
        rows.iter().map(|row| (row.jacobian_row, row.law)).collect();
    assert_eq!(
        summary,
        vec![
            (0, RowLaw::Force),
            (1, RowLaw::Translation),
            (2, RowLaw::Force),
            (5, RowLaw::Rotation)
        ]
    );
}

#[test]
fn two_link_arm_emits_a_panic_free_controller_calling_the_dynamics_by_name() {
    let (model, source_map) = two_link_arm();
    let source = emitted_source(&model, &source_map, Float::F64);
    for item in [
        "pub const TASK_ROWS: usize = 2;",
        "pub const TASK_JACOBIAN_ROWS: [usize; TASK_ROWS] = [0, 1];",
        "pub struct Controller",
        "pub const fn new() -> Self",
        "pub fn reset(&mut self)",
        "pub fn step(",
        "measurement: &Measurement,",
        "reference: &Reference,",
        ") -> ControlOutput {",
        // The controller checked the sample: it runs its observers' unchecked step proper.
        "self.disturbance_observer.advance(currents, velocities)",
        ".advance(positions, velocities, currents)",
        // x is a position row: the fused pass's position is used, its rotation is not.
        "let ToolKinematics { position: tool_position, jacobian, jacobian_dot_qd, .. }",
    ] {
        assert!(source.contains(item), "missing `{item}` in\n{source}");
    }
    // One fused kinematics pass per step, not the three separate functions.
    assert_eq!(source.matches("tool_kinematics(").count(), 1);
    for separate in ["tool_pose(", "tool_jacobian(", "tool_jacobian_dot_qd("] {
        assert!(
            !source.contains(separate),
            "`{separate}` called in\n{source}"
        );
    }
    for forbidden in [
        "unsafe", "unwrap", "expect(", "panic!", "Vec", "alloc", "std::", "as_slice", "..]",
    ] {
        assert!(
            !source.contains(forbidden),
            "`{forbidden}` in the generated controller"
        );
    }
    // x is a position row, y a force row: no rotation error is computed or emitted.
    assert!(!source.contains("orientation_error"));
    // Both current limits are 15 A.
    assert_eq!(source.matches(".clamp(-15.0_f64, 15.0_f64)").count(), 2);
}

#[test]
fn single_precision_uses_f32_throughout() {
    let (model, source_map) = two_link_arm();
    let source = emitted_source(&model, &source_map, Float::F32);
    assert!(source.contains("pub positions: [f32; DOF]"));
    assert!(!source.contains("f64"), "an f64 in the f32 controller");
}

#[test]
fn rotational_position_axis_emits_the_orientation_error() {
    let (model, source_map, _) = two_link_arm_with_force_axes("[x]", "[rz]");
    let source = emitted_source(&model, &source_map, Float::F64);
    assert!(source.contains("fn orientation_error"));
    assert!(source.contains("rotation_error[2]"));
    assert!(source.contains("pub const TASK_JACOBIAN_ROWS: [usize; TASK_ROWS] = [0, 5];"));
}

#[test]
fn model_without_force_controller_emits_nothing() {
    let source = super::test_arms::TWO_LINK_ARM;
    let start = source.find("    controller force {").expect("force block");
    let end = source[start..].find("    }\n").expect("block end") + start + "    }\n".len();
    let without = format!("{}{}", &source[..start], &source[end..]);
    let (model, source_map) = compile_model(&without);
    let Plant::Manipulator(arm) = &model.plant else {
        panic!("manipulator");
    };
    assert!(arm.force.is_none());
    let tokens = emit_controllers(arm, &source_map, &options(Float::F64)).expect("emits");
    assert!(tokens.is_empty());
}

#[test]
fn force_axis_out_of_the_plane_is_rejected_at_the_force_controller() {
    let (model, source_map, source) = two_link_arm_with_force_axes("[z]", "[x]");
    let Plant::Manipulator(arm) = &model.plant else {
        panic!("manipulator");
    };
    let errors = emit_controllers(arm, &source_map, &options(Float::F64))
        .expect_err("a planar arm cannot push along z");
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].code, plantc_dsl::codes::FORCE_AXES_UNREACHABLE);
    assert_eq!(&source[errors[0].primary.span.range()], "controller force");
}

#[test]
fn snapshot_two_link_arm_controller() {
    let (model, source_map) = two_link_arm();
    insta::assert_snapshot!(emitted_source(&model, &source_map, Float::F64));
}

#[test]
fn snapshot_three_dof_direct_drive_controller() {
    let (model, source_map) = compile_model(THREE_DOF_DIRECT_DRIVE);
    insta::assert_snapshot!(emitted_source(&model, &source_map, Float::F64));
}

#[test]
fn force_controller_without_its_observers_is_an_internal_error_not_a_panic() {
    let (mut model, source_map) = two_link_arm();
    let Plant::Manipulator(arm) = &mut model.plant else {
        panic!("manipulator");
    };
    arm.observers.reaction_torque = None;
    let arm = arm.clone();
    let errors = emit_controllers(&arm, &source_map, &options(Float::F64))
        .expect_err("the front end would have rejected this");
    assert_eq!(errors[0].code, crate::assemble::INTERNAL_ERROR);
}

#[test]
fn absurd_observer_bandwidth_is_a_located_error_not_a_panic() {
    let (mut model, source_map) = two_link_arm();
    let Plant::Manipulator(arm) = &mut model.plant else {
        panic!("manipulator");
    };
    // g² J_n overflows: the discrete coefficients cannot be finite.
    arm.observers
        .disturbance
        .as_mut()
        .expect("observer")
        .bandwidth = vec![1e200, 1e200];
    let arm = arm.clone();
    let errors = crate::manipulator::emit(&model, &arm, &source_map, &options(Float::F64))
        .expect_err("not finite");
    assert_eq!(errors[0].code, plantc_dsl::codes::NOT_FINITE);
    assert_eq!(
        errors[0].primary.span,
        source_map.locate("observer.disturbance.bandwidth")
    );
    assert_ne!(errors[0].primary.span.range(), 0..0);
}

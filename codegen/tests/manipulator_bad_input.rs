//! Arms the code generator must reject with a diagnostic rather than a panic.

mod manipulator_fixtures;

use plantc_codegen::{EmitOptions, Float, emit_items};
use plantc_dsl::ir::{Discretization, LinkId, Manipulator, Model, Plant};
use plantc_dsl::{Severity, SourceMap};

fn emit(arm: Manipulator) -> Result<proc_macro2::TokenStream, Vec<plantc_dsl::Diagnostic>> {
    let model = Model {
        name: "bad".to_owned(),
        sample_time: 1e-3,
        discretization: Discretization::Zoh,
        uncertainties: Vec::new(),
        plant: Plant::Manipulator(arm),
    };
    let options = EmitOptions {
        float: Float::F64,
        module: true,
        model_path: "bad.plant".to_owned(),
        batch: false,
    };
    emit_items(&model, &SourceMap::default(), &options)
}

fn assert_rejected(arm: Manipulator, code: &str) {
    match emit(arm) {
        Ok(_) => panic!("accepted"),
        Err(diagnostics) => {
            assert_eq!(diagnostics.len(), 1);
            assert_eq!(diagnostics[0].code, code);
            assert_eq!(diagnostics[0].severity, Severity::Error);
        }
    }
}

#[test]
fn structural_invariant_violations_are_internal_errors() {
    let mut no_joints = manipulator_fixtures::two_link_arm();
    no_joints.joints.clear();
    no_joints.links.clear();
    assert_rejected(no_joints, plantc_codegen::assemble::INTERNAL_ERROR);
    let mut missing_link = manipulator_fixtures::two_link_arm();
    missing_link.links.pop();
    missing_link.tool.link = LinkId(0);
    assert_rejected(missing_link, plantc_codegen::assemble::INTERNAL_ERROR);
    let mut tool_on_no_link = manipulator_fixtures::two_link_arm();
    tool_on_no_link.tool.link = LinkId(7);
    assert_rejected(tool_on_no_link, plantc_codegen::assemble::INTERNAL_ERROR);
}

#[test]
fn overflowing_parameters_are_reported_not_emitted() {
    let mut huge = manipulator_fixtures::two_link_arm();
    huge.links[1].mass = 1e300;
    huge.links[1].center_of_mass = [1e10, 0.0, 0.0];
    assert_rejected(huge, plantc_dsl::codes::NOT_FINITE);
}

#[test]
fn a_valid_arm_is_accepted() {
    assert!(emit(manipulator_fixtures::two_link_arm()).is_ok());
}

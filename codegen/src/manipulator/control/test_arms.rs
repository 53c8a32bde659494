//! Example manipulators for the unit tests of this module: the repository's two-link arm, and
//! variants of it with other force and position axes.

use plantc_dsl::ir::Model;
use plantc_dsl::{SourceMap, compile};

/// The text of `models/two-link-arm.plant`.
pub const TWO_LINK_ARM: &str = include_str!("../../../../models/two-link-arm.plant");
/// The text of `models/three-dof-direct-drive.plant`.
pub const THREE_DOF_DIRECT_DRIVE: &str =
    include_str!("../../../../models/three-dof-direct-drive.plant");

/// Compiles a model text that must be accepted.
pub fn compile_model(source: &str) -> (Model, SourceMap) {
    let compiled = compile(source);
    let messages: Vec<&str> = compiled
        .diagnostics
        .iter()
        .filter(|diagnostic| diagnostic.is_error())
        .map(|diagnostic| diagnostic.message.as_str())
        .collect();
    let model = compiled
        .model
        .unwrap_or_else(|| panic!("the test model compiles: {messages:?}"));
    (model, compiled.source_map)
}

/// The two-link arm.
pub fn two_link_arm() -> (Model, SourceMap) {
    compile_model(TWO_LINK_ARM)
}

/// The two-link arm with `force_axes = #force;` and `position_axes = #position;` (each a list
/// such as `[y]`), with its source text.
pub fn two_link_arm_with_force_axes(force: &str, position: &str) -> (Model, SourceMap, String) {
    let source = TWO_LINK_ARM
        .replace("force_axes = [y];", &format!("force_axes = {force};"))
        .replace(
            "position_axes = [x];",
            &format!("position_axes = {position};"),
        );
    assert!(
        TWO_LINK_ARM.contains("force_axes = [y];") && TWO_LINK_ARM.contains("position_axes = [x];"),
        "the axes lines of the two-link arm changed"
    );
    let (model, source_map) = compile_model(&source);
    (model, source_map, source)
}

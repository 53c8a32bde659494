//! Every manipulator model in `models/` (and `models/scaling/`), through the parser: the
//! generated crate's public interface is snapshotted (the two-link arm's whole source too),
//! the operation counts of the published robots
//! are below the Pinocchio + CppADCodeGen figures, and derivation stays fast.

mod manipulator_fixtures;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use plantc_codegen::manipulator::{emit_dynamics, operation_counts};
use plantc_codegen::{EmitOptions, Float, emit_items};
use plantc_dsl::ir::{Manipulator, Plant};

fn models_directory() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}

fn manipulator_of(path: &Path) -> Option<Manipulator> {
    let source = std::fs::read_to_string(path).ok()?;
    let compiled = plantc_dsl::compile(&source);
    match compiled.model?.plant {
        Plant::Manipulator(arm) => Some(arm),
        Plant::Chain(_) => None,
    }
}

fn manipulator_models() -> Vec<(String, Manipulator)> {
    let mut found = Vec::new();
    for directory in [models_directory(), models_directory().join("scaling")] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&directory)
            .map(|entries| {
                entries
                    .filter_map(Result::ok)
                    .map(|entry| entry.path())
                    .collect()
            })
            .unwrap_or_default();
        paths.sort();
        for path in paths
            .into_iter()
            .filter(|path| path.extension().is_some_and(|ext| ext == "plant"))
        {
            if let Some(arm) = manipulator_of(&path) {
                let stem = path
                    .file_stem()
                    .map(|stem| stem.to_string_lossy().into_owned())
                    .unwrap_or_default();
                found.push((stem, arm));
            }
        }
    }
    found
}

fn model(name: &str) -> Manipulator {
    let path = models_directory().join(format!("{name}.plant"));
    let source = std::fs::read_to_string(&path).expect("model file exists");
    let compiled = plantc_dsl::compile(&source);
    match compiled.model.map(|model| model.plant) {
        Some(Plant::Manipulator(arm)) => arm,
        _ => panic!(
            "{name} is not a valid manipulator model: {:?}",
            compiled.diagnostics
        ),
    }
}

#[test]
fn the_model_corpus_holds_the_manipulators_this_file_checks() {
    let names: Vec<String> = manipulator_models()
        .into_iter()
        .map(|(name, _)| name)
        .collect();
    for expected in ["panda", "two-link-arm", "ur5"] {
        assert!(
            names.iter().any(|name| name == expected),
            "{expected} missing from {names:?}"
        );
    }
}

/// The generated crate of every manipulator model directly in `models/` (the scaling models in
/// `models/scaling/` are timed below instead), as a snapshot a reviewer can read: its public
/// interface with the documentation, every function body and every constant's value left out
/// (see [`outline`]).
///
/// Why not the whole source: the dynamics of a published robot are thousands of lines of
/// straight-line arithmetic (the Panda's alone ran to 6 442 lines), which nobody can review
/// and which would only say "something changed". Whether those lines are *right* is what the
/// numeric tests check: the generated dynamics against the runtime's RNEA/CRBA and finite
/// differences (`tests/tests/manipulator_differential.rs`), the observers and controllers in
/// lockstep with the runtime (`tests/tests/manipulator_observers.rs`,
/// `manipulator_control_lockstep.rs`), and the operation counts below. The outline catches
/// what those cannot: a function, field or constant appearing, disappearing or changing type.
/// The smallest arm's full source is kept as well ([`full_source_of_the_two_link_arm`]), so
/// the shape of the emitted arithmetic stays reviewable on one model.
#[test]
fn public_interface_of_every_manipulator_model() {
    let mut outlined = 0;
    for (name, model, source_map) in corpus_manipulators() {
        let file = emitted_file(&model, &source_map, &name);
        insta::assert_snapshot!(format!("manipulator_interface_{name}"), outline(file));
        outlined += 1;
    }
    assert!(outlined >= 4, "only {outlined} manipulator models outlined");
}

/// The whole emission (dynamics, observers, controllers) of the two-link arm, whose dynamics
/// are small enough to read against their closed form (`models/two-link-arm.plant`).
#[test]
fn full_source_of_the_two_link_arm() {
    let (name, model, source_map) = corpus_manipulators()
        .into_iter()
        .find(|(name, _, _)| name == "two-link-arm")
        .expect("models/two-link-arm.plant");
    let generated = prettyplease::unparse(&emitted_file(&model, &source_map, &name));
    insta::assert_snapshot!("manipulator_two-link-arm", generated);
}

/// Every valid manipulator model directly in `models/`, by file stem, in name order.
fn corpus_manipulators() -> Vec<(String, plantc_dsl::ir::Model, plantc_dsl::SourceMap)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(models_directory())
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|entry| entry.path())
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    paths
        .into_iter()
        .filter(|path| path.extension().is_some_and(|ext| ext == "plant"))
        .filter_map(|path| {
            let compiled = plantc_dsl::compile(&std::fs::read_to_string(&path).ok()?);
            let model = compiled.model?;
            if !matches!(model.plant, Plant::Manipulator(_)) {
                return None;
            }
            let name = path.file_stem()?.to_string_lossy().into_owned();
            Some((name, model, compiled.source_map))
        })
        .collect()
}

fn emitted_file(
    model: &plantc_dsl::ir::Model,
    source_map: &plantc_dsl::SourceMap,
    name: &str,
) -> syn::File {
    let options = EmitOptions {
        float: Float::F64,
        module: true,
        model_path: format!("models/{name}.plant"),
        batch: false,
    };
    let tokens = emit_items(model, source_map, &options).expect("the model generates");
    syn::parse2(tokens).expect("emitted tokens form a file")
}

/// The file with every function body emptied and every constant's value that is more than a
/// single literal or name (a table, a computed array) replaced by `_`: the items, their
/// documentation, signatures, fields and types remain.
fn outline(mut file: syn::File) -> String {
    let hide = |value: &mut syn::Expr| {
        if !matches!(value, syn::Expr::Lit(_) | syn::Expr::Path(_)) {
            *value = syn::parse_quote!(_);
        }
    };
    for item in &mut file.items {
        match item {
            syn::Item::Fn(function) => function.block.stmts.clear(),
            syn::Item::Const(constant) => hide(&mut constant.expr),
            syn::Item::Static(value) => hide(&mut value.expr),
            syn::Item::Impl(block) => {
                for member in &mut block.items {
                    match member {
                        syn::ImplItem::Fn(function) => function.block.stmts.clear(),
                        syn::ImplItem::Const(constant) => hide(&mut constant.expr),
                        _ => {}
                    }
                }
            }
            _ => {}
        }
    }
    prettyplease::unparse(&file)
}

/// Pinocchio traced through CppADCodeGen (the figures issue 5 quotes): inverse dynamics, mass
/// matrix, gravity, Jacobian, Coriolis matrix.
const PINOCCHIO_PANDA: [(&str, usize); 5] = [
    ("inverse_dynamics", 1260),
    ("mass_matrix", 1081),
    ("gravity_torque", 339),
    ("tool_jacobian", 302),
    ("coriolis_matrix", 4393),
];
const PINOCCHIO_UR5: [(&str, usize); 5] = [
    ("inverse_dynamics", 569),
    ("mass_matrix", 291),
    ("gravity_torque", 124),
    ("tool_jacobian", 138),
    ("coriolis_matrix", 3033),
];

fn check_against(name: &str, arm: &Manipulator, reference: &[(&str, usize)]) {
    let counts = operation_counts(arm);
    for (function, published) in reference {
        let (_, count) = counts
            .iter()
            .find(|(candidate, _)| candidate == function)
            .expect("function counted");
        println!(
            "{name} {function}: {} flops ({count:?}), Pinocchio {published}",
            count.flops()
        );
        assert!(
            count.flops() < *published,
            "{name} {function}: {} ≥ {published}",
            count.flops()
        );
    }
}

#[test]
fn operation_counts_beat_pinocchio_on_the_published_robots() {
    check_against("panda", &model("panda"), &PINOCCHIO_PANDA);
    check_against("ur5", &model("ur5"), &PINOCCHIO_UR5);
}

/// The hand-built arm with the Panda's kinematics but generic full inertias (every centre of
/// mass off-axis, every tensor non-diagonal): the worst case for the same kinematics.
#[test]
fn operation_counts_with_generic_inertias_on_the_panda_kinematics() {
    check_against(
        "panda kinematics, generic inertias",
        &manipulator_fixtures::panda_kinematics_arm(),
        &PINOCCHIO_PANDA,
    );
}

/// Recursive algorithms keep the cost polynomial and small: inverse dynamics linear in the
/// number of joints `n`, the mass matrix quadratic. The bounds are about twice what the
/// generic 12-joint synthetic arm (no exact zeros or ones at all) needs per joint, so they
/// catch an exponential blow-up or a lost simplification, not ordinary model changes.
#[test]
fn operation_counts_grow_gently_with_the_number_of_joints() {
    let mut arms: Vec<(String, Manipulator)> = manipulator_models();
    arms.push((
        "panda-generic".to_owned(),
        manipulator_fixtures::panda_kinematics_arm(),
    ));
    for (name, arm) in arms {
        let n = arm.joints.len();
        let counts = operation_counts(&arm);
        println!("{name} ({n} DOF):");
        for (function, count) in &counts {
            println!("    {function:22} {:6}  {count:?}", count.flops());
        }
        // A function that is missing or emits no arithmetic fails rather than passing its bound.
        let total = |wanted: &str| {
            let flops = counts
                .iter()
                .find(|(function, _)| *function == wanted)
                .map(|(_, count)| count.flops())
                .unwrap_or_else(|| panic!("{name}: {wanted} is not counted"));
            assert!(flops > 0, "{name}: {wanted} counts no operation");
            flops
        };
        assert!(
            total("inverse_dynamics") <= 450 * n,
            "{name}: inverse dynamics {}",
            total("inverse_dynamics")
        );
        assert!(
            total("gravity_torque") <= 100 * n,
            "{name}: gravity {}",
            total("gravity_torque")
        );
        assert!(
            total("tool_jacobian") <= 180 * n,
            "{name}: Jacobian {}",
            total("tool_jacobian")
        );
        assert!(
            total("mass_matrix") <= 70 * n * n,
            "{name}: mass matrix {}",
            total("mass_matrix")
        );
    }
}

/// The generated `Controller` calls `tool_kinematics` once instead of `tool_pose`,
/// `tool_jacobian` and `tool_jacobian_dot_qd`: one DAG computes each joint's sine and cosine
/// once (as the pose alone does) and shares the base-frame rotations, so it costs less than
/// the three together and at least as much as the dearest of them.
#[test]
fn fused_tool_kinematics_costs_less_than_the_three_functions() {
    for (name, arm) in manipulator_models() {
        let counts = operation_counts(&arm);
        let count = |wanted: &str| {
            counts
                .iter()
                .find(|(function, _)| *function == wanted)
                .map(|(_, count)| *count)
                .unwrap_or_else(|| panic!("{name}: {wanted} is not counted"))
        };
        let separate = ["tool_pose", "tool_jacobian", "tool_jacobian_dot_qd"].map(count);
        let fused = count("tool_kinematics");
        let (separate_flops, separate_trigonometry) =
            separate
                .iter()
                .fold((0, 0), |(flops, trigonometry), count| {
                    (flops + count.flops(), trigonometry + count.sines_cosines)
                });
        println!(
            "{name}: tool_pose + tool_jacobian + tool_jacobian_dot_qd {separate_flops} flops \
             ({separate_trigonometry} sin/cos), tool_kinematics {} ({})",
            fused.flops(),
            fused.sines_cosines
        );
        assert!(fused.flops() < separate_flops, "{name}");
        assert!(
            separate.iter().all(|count| fused.flops() >= count.flops()),
            "{name}"
        );
        assert_eq!(fused.sines_cosines, separate[0].sines_cosines, "{name}");
    }
}

#[test]
fn derivation_of_every_function_is_fast() {
    let mut arms: Vec<(String, Manipulator)> = manipulator_models();
    arms.push((
        "panda-generic".to_owned(),
        manipulator_fixtures::panda_kinematics_arm(),
    ));
    for (name, arm) in arms {
        let start = Instant::now();
        let tokens = emit_dynamics(&arm, Float::F64, true);
        let elapsed = start.elapsed();
        println!(
            "{name}: {} DOF, {elapsed:?}, {} bytes of tokens",
            arm.joints.len(),
            tokens.to_string().len()
        );
        // Generation must stay well under a second for 7 DOF; debug builds are ~10× slower
        // than release, so the bound here is loose and still catches a blow-up.
        if arm.joints.len() <= 7 {
            assert!(elapsed < Duration::from_secs(1), "{name}: {elapsed:?}");
        }
    }
}

/// Both Coriolis derivations on every model, for the report; `coriolis_matrix` emits the
/// cheaper one, so its count is never above either.
#[test]
fn coriolis_matrix_uses_the_cheaper_derivation() {
    use plantc_codegen::manipulator::{CoriolisMethod, PreparedArm, derive_coriolis};
    use plantc_codegen::symbolic::count_operations;
    let mut arms: Vec<(String, Manipulator)> = manipulator_models();
    arms.push((
        "panda-generic".to_owned(),
        manipulator_fixtures::panda_kinematics_arm(),
    ));
    for (name, arm) in arms {
        let prepared = PreparedArm::new(&arm);
        let cost = |method| {
            let derived = derive_coriolis(&prepared, method);
            count_operations(&derived.arena, &derived.outputs).flops()
        };
        let (differentiation, recursion) = (
            cost(CoriolisMethod::Differentiation),
            cost(CoriolisMethod::Recursion),
        );
        let emitted = operation_counts(&arm)
            .into_iter()
            .find(|(function, _)| *function == "coriolis_matrix")
            .map_or(usize::MAX, |(_, count)| count.flops());
        println!(
            "{name}: differentiation {differentiation}, recursion {recursion}, emitted {emitted}"
        );
        assert_eq!(emitted, differentiation.min(recursion), "{name}");
    }
}

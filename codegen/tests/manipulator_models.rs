//! Every manipulator model in `models/` (and `models/scaling/`), through the parser: the
//! generated dynamics source is snapshotted, the operation counts of the published robots
//! are below the Pinocchio + CppADCodeGen figures, and derivation stays fast.

mod manipulator_fixtures;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use plantc_codegen::manipulator::{emit_dynamics, operation_counts};
use plantc_codegen::{EmitOptions, Float, emit::format_items, emit_items};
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

/// The whole manipulator emission (dynamics, observers, controllers) of every model directly
/// in `models/` (the scaling models in `models/scaling/` are too large to review as snapshots;
/// their derivation is timed below instead).
#[test]
fn generated_source_of_every_manipulator_model() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(models_directory())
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
        let source = std::fs::read_to_string(&path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        let Some(model) = compiled.model else {
            continue;
        };
        if !matches!(model.plant, Plant::Manipulator(_)) {
            continue;
        }
        let name = path
            .file_stem()
            .map(|stem| stem.to_string_lossy().into_owned())
            .unwrap_or_default();
        let options = EmitOptions {
            float: Float::F64,
            module: true,
            model_path: format!("models/{name}.plant"),
            batch: false,
        };
        let tokens =
            emit_items(&model, &compiled.source_map, &options).expect("the model generates");
        let generated = format_items(tokens).expect("emitted tokens form a file");
        insta::assert_snapshot!(format!("manipulator_{name}"), generated);
    }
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

//! Every chain model in `models/`, through the parser: snapshots of the generated crate source
//! and README, determinism, and the located diagnostics of models that cannot be generated.

use std::path::Path;

use plantc_codegen::{Float, generate, operation_counts};
use plantc_dsl::ir::{MassId, Plant};

mod chain_common;
mod model_files;

use chain_common::{compile, options, three_inertia_source};
use model_files::{file_name, plant_files};

#[test]
fn generated_source_of_every_chain_model() {
    for (path, model, source_map) in chain_models() {
        let file_name = file_name(&path);
        let shown = format!("models/{file_name}");
        let generated =
            generate(&model, &source_map, &options(&shown, Float::F64, false)).expect("generates");
        insta::with_settings!({ snapshot_suffix => file_name, input_file => &path }, {
            insta::assert_snapshot!("lib_rs", generated.lib_rs);
            insta::assert_snapshot!("readme", generated.readme);
            insta::assert_snapshot!("cargo_toml", generated.cargo_toml);
        });
    }
}

/// Every chain model directly in `models/`, compiled, with its path, in name order.
fn chain_models() -> Vec<(
    std::path::PathBuf,
    plantc_dsl::ir::Model,
    plantc_dsl::SourceMap,
)> {
    plant_files("")
        .into_iter()
        .filter_map(|path| {
            let (model, source_map) = compile(&std::fs::read_to_string(&path).expect("readable"));
            matches!(model.plant, Plant::Chain(_)).then_some((path, model, source_map))
        })
        .collect()
}

#[test]
fn single_precision_and_module_mode_of_every_chain_model_format() {
    for (path, model, source_map) in chain_models() {
        let generated = generate(&model, &source_map, &options("m.plant", Float::F32, true))
            .expect("generates");
        assert!(
            !generated.lib_rs.contains("#!["),
            "{}: inner attribute in module mode",
            path.display()
        );
        let code: Vec<&str> = generated
            .lib_rs
            .lines()
            .filter(|line| !line.trim_start().starts_with("//"))
            .collect();
        assert!(
            code.iter().all(|line| !line.contains("f64")),
            "{}: f64 in single precision",
            path.display()
        );
    }
}

#[test]
fn the_three_inertia_loop_costs_what_its_parts_cost() {
    let (model, source_map) = compile(&three_inertia_source());
    let counts = operation_counts(&model, &source_map).expect("counts");
    let controller = counts
        .iter()
        .find(|entry| entry.function == "Controller::step")
        .expect("controller");
    let position = counts
        .iter()
        .find(|entry| entry.function == "PositionObserver::step")
        .expect("position");
    // 7 states, 2 inputs, 3 outputs. Φ is lower triangular (28 entries at most), exact zeros
    // are skipped and C is ±1; first-order hold gives D its 6 entries, so the step costs at
    // most 28 + 14 + 6 multiplications (measured 46); a dense Φ would cost 49 + 14 + 6.
    assert!(
        position.count.multiplications <= 28 + 14 + 6,
        "{:?}",
        position.count
    );
    // The controller is its observers plus the PID law (error, filtered derivative, three
    // gains, saturation, anti-windup: measured 14 flops); an observer emitted twice or a
    // dense realisation would show here.
    let observers: usize = [
        "DisturbanceObserver::step",
        "ReactionTorqueObserver::step",
        "PositionObserver::step",
        "ModelObserver::step",
    ]
    .iter()
    .map(|name| {
        counts
            .iter()
            .find(|entry| entry.function == *name)
            .map_or(0, |entry| entry.count.flops())
    })
    .sum();
    let law = controller.count.flops() - observers;
    assert!((1..=20).contains(&law), "PID law {law} flops");
    assert_eq!(controller.count.divisions, 0, "no division at run time");
}

fn render(diagnostics: &[plantc_dsl::Diagnostic], source: &str) -> String {
    plantc_dsl::diag::render(diagnostics, "model.plant", source, false)
}

#[test]
fn a_pid_target_that_names_no_mass_is_a_located_error() {
    let source = three_inertia_source();
    let (mut model, source_map) = compile(&source);
    if let Plant::Chain(chain) = &mut model.plant
        && let Some(pid) = &mut chain.pid
    {
        pid.target = MassId(7);
    }
    let diagnostics = generate(&model, &source_map, &options("m.plant", Float::F64, false))
        .expect_err("rejected");
    assert_eq!(diagnostics[0].code, "E0505");
    let rendered = render(&diagnostics, &source);
    assert!(rendered.contains("target = m3"), "{rendered}");
}

#[test]
fn an_unstable_discretisation_is_a_located_error() {
    // Invalid IR (the front end rejects a negative bandwidth) must still give a diagnostic,
    // never a panic or an unstable filter.
    let source = three_inertia_source();
    let (mut model, source_map) = compile(&source);
    if let Plant::Chain(chain) = &mut model.plant
        && let Some(observer) = &mut chain.observers.disturbance
    {
        observer.bandwidth = -100.0;
    }
    let diagnostics = generate(&model, &source_map, &options("m.plant", Float::F64, false))
        .expect_err("rejected");
    assert_eq!(diagnostics[0].code, "E0501");
    let rendered = render(&diagnostics, &source);
    assert!(rendered.contains("observer disturbance"), "{rendered}");
}

/// One undamped mass whose mode sits exactly at the Nyquist frequency: sampled, its state
/// transition is `−I`, and the reaction torque cannot tell position from velocity.
const ALIASED_CHAIN: &str = r#"
chain "aliased" {
    sample_time = 1 ms;
    actuator motor {
        inertia = 1e-4 kg*m^2;
        torque_constant = 0.1 N*m/A;
    }
    mass load { inertia = 1e-3 kg*m^2; }
    coupling motor load {
        stiffness = 9869.604401089358 N*m/rad;
        damping = 0 N*m*s/rad;
    }
    output = load;
    observer reaction_torque { bandwidth = 100 rad/s; }
    observer model {
        method = kalman;
        process_noise = 1 mN*m;
        measurement_noise = 0.2 mN*m;
    }
}
"#;

#[test]
fn an_unobservable_model_observer_is_a_located_error() {
    let compiled = plantc_dsl::compile(ALIASED_CHAIN);
    let Some(model) = compiled.model else {
        panic!(
            "front end rejected the aliased chain: {}",
            render(&compiled.diagnostics, ALIASED_CHAIN)
        );
    };
    let diagnostics = generate(
        &model,
        &compiled.source_map,
        &options("m.plant", Float::F64, false),
    )
    .expect_err("rejected");
    assert_eq!(diagnostics[0].code, "E0502");
    let rendered = render(&diagnostics, ALIASED_CHAIN);
    insta::assert_snapshot!(rendered);
}

/// A high bandwidth is the front end's warning (`W0001`), raised once: generation accepts the
/// model and adds no second bandwidth warning of its own.
#[test]
fn a_high_bandwidth_is_warned_once_and_still_generates() {
    let source = three_inertia_source().replace(
        "derivative_bandwidth = 150 rad/s",
        "derivative_bandwidth = 2000 rad/s",
    );
    let compiled = plantc_dsl::compile(&source);
    let rendered = render(&compiled.diagnostics, &source);
    assert!(rendered.contains("W0001"), "{rendered}");
    let (model, source_map) = compile(&source);
    let generated =
        generate(&model, &source_map, &options("m.plant", Float::F64, false)).expect("generates");
    assert!(
        generated
            .warnings
            .iter()
            .all(|warning| warning.code != plantc_dsl::codes::BANDWIDTH_HIGH),
        "{:?}",
        generated.warnings
    );
    insta::assert_snapshot!(rendered);
}

#[test]
fn operation_counts_cover_manipulators_too() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/two-link-arm.plant");
    let (model, source_map) = compile(&std::fs::read_to_string(path).expect("two-link arm"));
    let counts = operation_counts(&model, &source_map).expect("counts");
    assert!(
        counts
            .iter()
            .any(|entry| entry.function.contains("mass_matrix") && entry.count.flops() > 0),
        "{counts:?}"
    );
}

/// Every index expression `name[…]` in `code` uses an integer literal.
fn runtime_indices(code: &str) -> Vec<String> {
    let bytes = code.as_bytes();
    let mut found = Vec::new();
    for (position, _) in code.match_indices('[') {
        let preceded_by_name = position > 0 && {
            let previous = bytes[position - 1];
            previous.is_ascii_alphanumeric() || previous == b'_' || previous == b')'
        };
        if !preceded_by_name {
            continue;
        }
        let inside: String = code[position + 1..]
            .chars()
            .take_while(|c| *c != ']')
            .collect();
        if !inside.trim().chars().all(|c| c.is_ascii_digit()) {
            found.push(inside);
        }
    }
    found
}

#[test]
fn generated_chain_code_has_no_panicking_or_unsafe_operation() {
    // The scanner itself: literal indices and array types pass, a variable index does not.
    assert_eq!(
        runtime_indices("a[i] + b[0] + c()[2]; let x: [f64; 3] = [0.0; 3];"),
        vec!["i".to_owned()]
    );
    for (path, model, source_map) in chain_models() {
        for float in [Float::F64, Float::F32] {
            let generated = generate(&model, &source_map, &options("m.plant", float, false))
                .expect("generates");
            let code: String = generated
                .lib_rs
                .lines()
                .filter(|line| !line.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            for forbidden in [
                "unwrap",
                "expect(",
                "panic!",
                "unsafe {",
                "unreachable!",
                " / ",
                "std::",
                "alloc::",
            ] {
                assert!(
                    !code.contains(forbidden),
                    "{}: generated code contains `{forbidden}`",
                    path.display()
                );
            }
            assert_eq!(
                runtime_indices(&code),
                Vec::<String>::new(),
                "{}: runtime index",
                path.display()
            );
        }
    }
}

/// The floating-point literals of generated code, as written (`1.5_f64` → `1.5`).
fn float_literals(code: &str) -> Vec<String> {
    let mut literals = Vec::new();
    for (end, _) in code.match_indices("_f64") {
        let start = code[..end]
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '_' || c == '-'))
            .map_or(0, |index| index + 1);
        // A negative literal's sign may belong to a binary minus: compare magnitudes.
        let literal = code[start..end].trim_start_matches('-').replace('_', "");
        if literal.contains('.') || literal.contains('e') {
            literals.push(literal);
        }
    }
    literals
}

/// The README's promise (its "every constant and where it comes from"): every coefficient the
/// generated code contains is printed in the README in the same round-trip form.
#[test]
fn the_readme_lists_every_coefficient_of_the_code() {
    let mut checked = 0;
    for (path, model, source_map) in chain_models() {
        let generated = generate(&model, &source_map, &options("m.plant", Float::F64, false))
            .expect("generates");
        let literals = float_literals(&generated.lib_rs);
        assert!(literals.len() > 20, "{}: {literals:?}", path.display());
        let missing: Vec<&String> = literals
            .iter()
            .filter(|literal| !generated.readme.contains(literal.as_str()))
            .collect();
        assert!(
            missing.is_empty(),
            "{}: the README does not list {missing:?}",
            path.display()
        );
        checked += 1;
    }
    assert!(checked >= 2, "every shipped chain model is checked");
}

#[test]
fn float_literals_are_read_as_written() {
    let code = "let x = 1.5_f64 * y - 2.0e-5_f64; let z = (w * 20.0_f64).clamp(-1.0_f64, 1.0_f64); let n = 3_usize; a_f64";
    assert_eq!(
        float_literals(code),
        ["1.5", "2.0e-5", "20.0", "1.0", "1.0"]
    );
}

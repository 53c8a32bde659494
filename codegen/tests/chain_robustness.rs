//! The loop over an uncertainty box (`plantc_codegen::loops::robust`,
//! `chain::analysis::over_box`): what it reports, where it warns, and that the box changes
//! nothing that is generated.
//!
//! The model is the three-inertia chain with the gains of its sensorless PID written out here
//! (so that the test does not move with the shipped model's tuning): its nominal loop is stable
//! with a gain margin of 0.05 dB.

use plantc_codegen::chain::analysis::{ChainLoop, over_box};
use plantc_codegen::chain::design::ChainDesign;
use plantc_codegen::derive::Derived;
use plantc_codegen::loops::robust::{INTERIOR_SAMPLES, PointKind, RobustReport};
use plantc_codegen::{Float, derive, generate};
use plantc_dsl::ir::{Chain, Model, Plant};
use plantc_dsl::{SourceMap, codes};

mod chain_common;

use chain_common::{compile, options, three_inertia_source};

/// The three-inertia chain and its PID; `STIFFNESS` is replaced by the coupling's stiffness.
const MODEL: &str = r#"chain "three-inertia" {
    sample_time = 1 ms;
    actuator motor {
        inertia = 209 g*cm^2;
        torque_constant = 40.6 mN*m/A;
        viscous = 2e-6 N*m*s/rad;
        coulomb = 0.5 mN*m;
        coulomb_smoothing = 0.05 rad/s;
        current_limit = 3 A;
    }
    mass m1 { inertia = 5152.99 g*cm^2; }
    mass m2 { inertia = 5152.99 g*cm^2; }
    mass m3 { inertia = 6192.707 g*cm^2; }
    coupling uniform { stiffness = STIFFNESS; damping = 75.6 uN*m*s/rad; }
    observer disturbance { bandwidth = 100 rad/s; }
    observer reaction_torque { bandwidth = 100 rad/s; }
    observer position { derivative_bandwidth = 150 rad/s; }
    observer model { method = kalman; process_noise = 1 mN*m; measurement_noise = 0.2 mN*m; }
    controller pid {
        target = m3;
        estimator = model;
        kp = 0.05 A/rad;
        kd = 0.05 A*s/rad;
        derivative_bandwidth = 200 rad/s;
    }
}"#;

/// The nominal stiffness, N·m/rad.
const STIFFNESS: f64 = 1.458;

fn source(stiffness: &str) -> String {
    MODEL.replace("STIFFNESS", stiffness)
}

fn chain_of(model: &Model) -> &Chain {
    match &model.plant {
        Plant::Chain(chain) => chain,
        Plant::Manipulator(_) => panic!("not a chain"),
    }
}

/// The model, its source map and its derivation's design and warnings.
fn derived(source: &str) -> (Model, SourceMap, ChainDesign, Vec<plantc_dsl::Diagnostic>) {
    let (model, source_map) = compile(source);
    let derivation = derive(&model, &source_map, Float::F64).expect("derives");
    let Derived::Chain { design, .. } = derivation.derived else {
        panic!("not a chain")
    };
    (model, source_map, *design, derivation.warnings)
}

/// The nominal design's loop around the chain with every coupling's stiffness `stiffness`.
fn loop_with_stiffness(
    model: &Model,
    design: &ChainDesign,
    stiffness: f64,
) -> plantc_codegen::loops::report::LoopReport {
    let mut truth = chain_of(model).clone();
    for coupling in &mut truth.couplings {
        coupling.stiffness = stiffness;
    }
    ChainLoop::new(&truth, design)
        .and_then(|analysed| analysed.report(false))
        .expect("analyses")
}

#[test]
fn a_box_with_an_unstable_vertex_is_reported_unstable_at_that_vertex() {
    let text = source("1.458 N*m/rad ± 20 %");
    let (model, _, design, warnings) = derived(&text);
    // Found with the analysis itself: the nominal design is unstable against the chain with
    // 20 % less stiffness and stable against 20 % more.
    let softer = loop_with_stiffness(&model, &design, 0.8 * STIFFNESS);
    let stiffer = loop_with_stiffness(&model, &design, 1.2 * STIFFNESS);
    assert!(!softer.stable && stiffer.stable);
    assert!(design.analysis.as_ref().expect("analysed").stable);

    let robust = design.robustness.as_ref().expect("analysed over the box");
    assert_eq!(robust.vertices, 2);
    assert_eq!(robust.interior_samples, INTERIOR_SAMPLES);
    assert!(!robust.stable_everywhere && robust.unstable_points >= 1);
    let worst = robust
        .largest_spectral_radius
        .as_ref()
        .expect("a worst case");
    assert_eq!(worst.point.kind, PointKind::Vertex);
    assert_eq!(worst.point.index, 0, "the lower end");
    assert!((worst.point.values[0] - 0.8 * STIFFNESS).abs() < 1e-12);
    assert_eq!(worst.value, softer.spectral_radius);
    assert_eq!(robust.unstable_pole.as_ref(), softer.unstable_pole());

    let warning = warnings
        .iter()
        .find(|diagnostic| diagnostic.code == codes::ROBUST_UNSTABLE)
        .expect("a W0572");
    let span = warning.primary.span;
    assert_eq!(&text[span.start..span.end], "± 20 %");
    assert!(
        warning
            .message
            .contains("vertex 0: coupling.uniform.stiffness = 1.1664 N*m/rad (lower end)"),
        "{}",
        warning.message
    );
}

#[test]
fn a_tiny_box_reproduces_the_nominal_margins() {
    let (_, _, design, warnings) = derived(&source("1.458 N*m/rad ± 1e-7 %"));
    let nominal = design.analysis.as_ref().expect("analysed");
    let robust = design.robustness.as_ref().expect("analysed over the box");
    assert!(robust.stable_everywhere);
    let gain = robust
        .smallest_gain_margin_db
        .as_ref()
        .expect("a gain margin");
    let phase = robust
        .smallest_phase_margin_deg
        .as_ref()
        .expect("a phase margin");
    let peak = robust.largest_sensitivity_peak.as_ref().expect("a peak");
    let radius = robust.largest_spectral_radius.as_ref().expect("a radius");
    let close = |box_value: f64, nominal: f64, tolerance: f64| {
        assert!(
            (box_value - nominal).abs() <= tolerance * nominal.abs(),
            "{box_value} against the nominal {nominal}"
        );
    };
    // A 1e-9 relative change of the stiffness moves the loop's quantities by the same order
    // times their sensitivity; 1e-5 is far above that and far below any real difference.
    close(
        gain.value,
        nominal.worst_gain_margin_db().expect("nominal"),
        1e-5,
    );
    close(
        phase.value,
        nominal.worst_phase_margin_deg().expect("nominal"),
        1e-5,
    );
    close(peak.value, nominal.worst_sensitivity_peak(), 1e-5);
    close(radius.value, nominal.spectral_radius, 1e-9);
    // The nominal loop misses every threshold, so every plant of the box does.
    assert_eq!(
        robust.points_below_thresholds,
        robust.vertices + robust.interior_samples
    );
    assert!(
        warnings
            .iter()
            .any(|diagnostic| diagnostic.code == codes::ROBUST_MARGINS)
    );
}

#[test]
fn the_analysis_over_the_box_is_deterministic() {
    let text = source("1.458 N*m/rad ± 10 %").replace(
        "mass m3 { inertia = 6192.707 g*cm^2; }",
        "mass m3 { inertia = 6192.707 g*cm^2 ± 5 %; }",
    );
    let (model, _, design, _) = derived(&text);
    let chain = chain_of(&model);
    let again = |samples| -> RobustReport {
        over_box(chain, &model.uncertainties, &design, samples).expect("analyses")
    };
    let (first, second) = (again(3), again(3));
    assert_eq!(first, second);
    // The derivation's report is the same computation with the full sample.
    assert_eq!(design.robustness.as_ref(), Some(&again(INTERIOR_SAMPLES)));
    assert_eq!(first.vertices, 4);
    assert_eq!(first.interior_samples, 3);
    let ranges = &first.parameters;
    assert_eq!(ranges[0].path, "m3.inertia");
    assert_eq!(ranges[1].path, "coupling.uniform.stiffness");
}

#[test]
fn the_generated_crate_is_the_same_with_and_without_uncertainties() {
    let generated = |text: &str| {
        let (model, source_map) = compile(text);
        generate(
            &model,
            &source_map,
            &options("models/three-inertia.plant", Float::F64, false),
        )
        .expect("generates")
    };
    let shipped = three_inertia_source();
    let shipped_boxed = shipped.replace(
        "stiffness = spring * lever^2;",
        "stiffness = spring * lever^2 ± 20 %;",
    );
    assert_ne!(shipped, shipped_boxed);
    // The shipped model's warnings over the box depend on its tuning; this file's are known.
    for (text, boxed_text, known_unstable) in [
        (
            source("1.458 N*m/rad"),
            source("1.458 N*m/rad ± 20 %"),
            true,
        ),
        (shipped, shipped_boxed, false),
    ] {
        let plain = generated(&text);
        let boxed = generated(&boxed_text);
        assert_eq!(plain.package_name, boxed.package_name);
        assert_eq!(plain.lib_rs, boxed.lib_rs);
        assert_eq!(plain.cargo_toml, boxed.cargo_toml);
        assert_eq!(plain.readme, boxed.readme);
        // What the box adds are the warnings of the loop over it, nothing else.
        let extra: Vec<&str> = boxed
            .warnings
            .iter()
            .map(|warning| warning.code)
            .filter(|code| !plain.warnings.iter().any(|warning| warning.code == *code))
            .collect();
        assert!(
            extra
                .iter()
                .all(|code| [codes::ROBUST_UNSTABLE, codes::ROBUST_MARGINS].contains(code)),
            "{extra:?}"
        );
        if known_unstable {
            assert_eq!(extra, [codes::ROBUST_UNSTABLE]);
        }
    }
}

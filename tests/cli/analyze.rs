//! `plantc analyze` as a process: the figures and `analysis.json` of the bundled chain, the
//! margins `inspect --json` reports, its output set's refusal of a foreign directory, and a
//! clean refusal of a model without a chain's PID loop.

use std::path::Path;
use std::process::Output;

use serde_json::Value;

use super::{assert_no_panic, model, plantc, text};

const FIGURES: [&str; 5] = [
    "loop_gain.png",
    "sensitivity.png",
    "estimate_reaction_torque.png",
    "estimate_recursive_observer.png",
    "estimate_model_observer.png",
];

fn analyze(model_name: &str, output: &Path, force: bool) -> Output {
    let mut command = plantc();
    command
        .arg("analyze")
        .arg(model(model_name))
        .arg("-o")
        .arg(output);
    if force {
        command.arg("--force");
    }
    let output = command.output().expect("runs");
    assert_no_panic(&output);
    output
}

fn json_of(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes).expect("JSON")
}

#[test]
fn the_chain_s_figures_and_margins_are_written_and_agree_with_inspect() {
    let root = tempfile::tempdir().expect("temporary directory");
    let directory = root.path().join("analysis");
    let output = analyze("three-inertia.plant", &directory, false);
    assert!(output.status.success(), "{}", text(&output.stderr));
    for figure in FIGURES {
        let bytes = std::fs::read(directory.join(figure)).expect(figure);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{figure}");
        assert!(bytes.len() > 20_000, "{figure} is nearly empty");
    }
    let analysis = json_of(&std::fs::read(directory.join("analysis.json")).expect("json"));
    let inspected = plantc()
        .args(["inspect", "--json"])
        .arg(model("three-inertia.plant"))
        .output()
        .expect("runs");
    assert!(inspected.status.success());
    let inspected = json_of(&inspected.stdout);
    let channel = |report: &Value| report["closed_loop"][0]["channels"][0].clone();
    let analysed = channel(&analysis);
    assert_eq!(analysed, channel(&inspected));
    for key in [
        "gain_margin_db",
        "phase_margin_deg",
        "crossover_frequency_rad_s",
        "sensitivity_peak",
    ] {
        assert!(analysed[key].as_f64().is_some(), "{key}: {analysed}");
    }
    assert_eq!(analysis["modes_rad_s"], inspected["modes_rad_s"]);
    let files: Vec<&str> = analysis["figures"]
        .as_array()
        .expect("figures")
        .iter()
        .filter_map(|figure| figure["file"].as_str())
        .collect();
    assert_eq!(files, FIGURES);
    // A rerun replaces its own result without --force.
    let again = analyze("three-inertia.plant", &directory, false);
    assert!(again.status.success(), "{}", text(&again.stderr));
}

#[test]
fn a_foreign_directory_is_refused_without_force() {
    let root = tempfile::tempdir().expect("temporary directory");
    let directory = root.path().join("notes");
    std::fs::create_dir(&directory).expect("directory");
    std::fs::write(directory.join("notes.txt"), "mine").expect("file");
    let refused = analyze("three-inertia.plant", &directory, false);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused.stderr).contains("--force"),
        "{}",
        text(&refused.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(directory.join("notes.txt")).expect("kept"),
        "mine"
    );
    assert!(!directory.join("analysis.json").exists());
    let forced = analyze("three-inertia.plant", &directory, true);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert!(directory.join("analysis.json").exists());
    assert!(!directory.join("notes.txt").exists());
}

#[test]
fn a_manipulator_is_rejected_in_one_line_and_nothing_is_written() {
    let root = tempfile::tempdir().expect("temporary directory");
    let directory = root.path().join("arm");
    let output = analyze("two-link-arm.plant", &directory, false);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("manipulator") && stderr.contains("controller pid"),
        "{stderr}"
    );
    assert!(!directory.exists());
}

#[test]
fn a_chain_without_a_pid_is_rejected_in_one_line() {
    let root = tempfile::tempdir().expect("temporary directory");
    let source = std::fs::read_to_string(model("three-inertia.plant")).expect("model");
    let start = source.find("    controller pid {").expect("a PID block");
    let end = start + source[start..].find('}').expect("its end") + 1;
    let without = root.path().join("no-pid.plant");
    std::fs::write(&without, format!("{}{}", &source[..start], &source[end..])).expect("write");
    let directory = root.path().join("out");
    let output = plantc()
        .arg("analyze")
        .arg(&without)
        .arg("-o")
        .arg(&directory)
        .output()
        .expect("runs");
    assert_no_panic(&output);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("has no `controller pid`"), "{stderr}");
    assert!(!directory.exists());
}

//! `plantc simulate` on extreme but valid models returns, with results or a located error,
//! instead of spinning: a spring ten orders of magnitude too soft (the Kalman design of the
//! model observer cannot converge) and a sample time of 100 s on modes of about 300 rad/s
//! (the plant is integrated in as many sub-steps as its fastest rate needs).

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use super::{assert_no_panic, model, plantc, text};

/// The three-inertia model with `from` replaced by `to`, in `directory`.
fn variant(directory: &Path, from: &str, to: &str) -> std::path::PathBuf {
    let source = std::fs::read_to_string(model("three-inertia.plant")).expect("model");
    assert!(source.contains(from), "{from}");
    let path = directory.join("variant.plant");
    std::fs::write(&path, source.replace(from, to)).expect("write");
    path
}

/// Runs `plantc simulate` with `arguments`, killing it after `limit`.
fn simulate_within(arguments: &[&std::ffi::OsStr], limit: Duration) -> Output {
    let mut child = plantc()
        .arg("simulate")
        .args(arguments)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    let start = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("plantc simulate {arguments:?} did not return within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}

#[test]
fn a_spring_too_soft_for_the_kalman_design_is_an_error_naming_the_observer() {
    let root = tempfile::tempdir().expect("temp dir");
    let model = variant(
        root.path(),
        "let spring = 1.62 kN/m;",
        "let spring = 1e-10 kN/m;",
    );
    let out = root.path().join("out");
    // One million Riccati iterations take about 8 s in a debug build.
    let output = simulate_within(
        &[
            model.as_os_str(),
            "--scenario".as_ref(),
            "ring-modes".as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
        ],
        Duration::from_secs(120),
    );
    assert_no_panic(&output);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("the model observer: Riccati iteration did not converge"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn a_sample_time_of_100_s_is_simulated_or_refused_with_the_block_that_breaks() {
    let root = tempfile::tempdir().expect("temp dir");
    let model = variant(root.path(), "sample_time = 1 ms;", "sample_time = 100 s;");
    let listed = simulate_within(
        &[model.as_os_str(), "--list".as_ref()],
        Duration::from_secs(60),
    );
    assert!(listed.status.success(), "{}", text(&listed.stderr));
    for scenario in ["ring-modes", "rigid-motion", "free-run", "pid-m3"] {
        let out = root.path().join(scenario);
        let output = simulate_within(
            &[
                model.as_os_str(),
                "--scenario".as_ref(),
                scenario.as_ref(),
                "--duration".as_ref(),
                "1000".as_ref(),
                "-o".as_ref(),
                out.as_os_str(),
            ],
            Duration::from_secs(120),
        );
        assert_no_panic(&output);
        let stderr = text(&output.stderr);
        if output.status.success() {
            let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary");
            assert!(!summary.contains("null"), "{scenario}: {summary}");
        } else {
            assert_eq!(output.status.code(), Some(1), "{scenario}: {stderr}");
            assert!(stderr.contains("at t = "), "{scenario}: {stderr}");
            assert!(stderr.contains("observer"), "{scenario}: {stderr}");
            assert!(!out.exists(), "{scenario}");
        }
    }
}

//! End-to-end tests of the `plantc` binary as a process: what it does when its output streams
//! cannot be written, when its file outputs fail half-way or it is killed, and with inputs
//! that never end. (These need a real process: a closed pipe, `/dev/full`, a file-size limit,
//! `kill -9`.) The rest of `tests/` is the `plantc-tests` crate; this target belongs to the
//! `plantc` package, whose binary it runs.

use std::os::unix::process::ExitStatusExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

mod analyze;
mod identify;
mod model_mutants;
mod simulate;

const PLANTC: &str = env!("CARGO_BIN_EXE_plantc");

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(name)
}

fn plantc() -> Command {
    let mut command = Command::new(PLANTC);
    command.env_remove("RUST_BACKTRACE");
    command
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_no_panic(output: &Output) {
    let stderr = text(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(output.status.code(), Some(101), "{stderr}");
    assert_eq!(output.status.signal(), None, "{stderr}");
}

/// Entries next to `destination` that an output set stages or retires.
fn leftovers_beside(destination: &Path) -> Vec<String> {
    let name = destination.file_name().expect("name").to_string_lossy();
    let prefix = format!(".{name}.plantc-");
    std::fs::read_dir(destination.parent().expect("parent"))
        .expect("listing")
        .filter_map(|entry| {
            let name = entry.ok()?.file_name().to_string_lossy().into_owned();
            name.starts_with(&prefix).then_some(name)
        })
        .collect()
}

#[test]
fn a_closed_pipe_ends_quietly_with_the_sigpipe_status() {
    let (reader, writer) = rustix::pipe::pipe().expect("pipe");
    drop(reader);
    for arguments in [
        vec!["inspect", "--json"],
        vec!["inspect"],
        vec!["check"],
        vec!["simulate", "--list"],
    ] {
        let output = plantc()
            .args(&arguments)
            // A model without warnings, so that anything on stderr is about the pipe.
            .arg(model("two-link-arm.plant"))
            .stdout(Stdio::from(writer.try_clone().expect("dup")))
            .output()
            .expect("runs");
        assert_no_panic(&output);
        assert_eq!(output.status.code(), Some(141), "{arguments:?}");
        assert_eq!(text(&output.stderr), "", "{arguments:?}: quiet");
    }
}

#[test]
fn a_full_standard_output_is_an_error_message_and_a_failure() {
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    let output = plantc()
        .args(["inspect", "--json"])
        .arg(model("two-link-arm.plant"))
        .stdout(Stdio::from(full))
        .output()
        .expect("runs");
    assert_no_panic(&output);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        text(&output.stderr),
        "error: cannot write to standard output: no space is left on the device\n"
    );
}

#[test]
fn a_full_standard_error_still_fails_without_a_panic() {
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    let output = plantc()
        .arg("check")
        .arg(model("fail/nan.plant"))
        .stderr(Stdio::from(full))
        .output()
        .expect("runs");
    assert_no_panic(&output);
    assert_eq!(output.status.code(), Some(1));
}

#[test]
fn an_endless_input_is_refused_at_the_size_limit() {
    let output = plantc()
        .args(["check", "/dev/zero"])
        .output()
        .expect("runs");
    assert_no_panic(&output);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output.stderr).contains("/dev/zero is larger than 4 MiB"),
        "{}",
        text(&output.stderr)
    );
}

/// Runs `plantc simulate` on the three-inertia chain for `duration` seconds into `output`,
/// through a shell that limits the size of any file it writes to `blocks` × 512 bytes
/// (`SIGXFSZ` ignored, so a write past the limit fails with `EFBIG` as a full disk fails with
/// `ENOSPC`).
fn simulate_with_file_size_limit(output: &Path, duration: &str, blocks: Option<u32>) -> Output {
    let limit = blocks.map_or("unlimited".to_owned(), |b| b.to_string());
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f {limit}; exec \"$0\" \"$@\""
        ))
        .arg(PLANTC)
        .args([
            "simulate",
            "--scenario",
            "pid-m3",
            "--duration",
            duration,
            "-o",
        ])
        .arg(output)
        .arg(model("three-inertia.plant"))
        .output()
        .expect("runs")
}

#[test]
fn a_write_that_fails_half_way_leaves_the_previous_results_whole() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("results");
    let first = simulate_with_file_size_limit(&out, "0.5", None);
    assert!(first.status.success(), "{}", text(&first.stderr));
    let before = std::fs::read(out.join("summary.json")).expect("summary");
    let trace_before = std::fs::read(out.join("trace.csv")).expect("trace");

    // 32 blocks (16 KiB): the 10-row trace and the summary fit, the figures (tens of KiB
    // each) do not, so the failure comes after two files of the set were written.
    let failed = simulate_with_file_size_limit(&out, "0.01", Some(32));
    assert_no_panic(&failed);
    assert_eq!(failed.status.code(), Some(1));
    let stderr = text(&failed.stderr);
    assert!(
        stderr.contains("cannot write ") && stderr.contains("is unchanged"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("os error") && !stderr.contains("IoError"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(out.join("summary.json")).expect("summary"),
        before
    );
    assert_eq!(
        std::fs::read(out.join("trace.csv")).expect("trace"),
        trace_before
    );
    assert_eq!(leftovers_beside(&out), Vec::<String>::new());
}

#[test]
fn a_run_killed_at_any_moment_leaves_a_complete_set_or_none_and_is_cleaned_after() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("results");
    // Kill points spread over a run of a few hundred milliseconds: while simulating, while
    // writing, around the rename.
    for delay_ms in [20, 80, 150, 250, 400, 700] {
        let mut child = plantc()
            .args([
                "simulate",
                "--scenario",
                "pid-m3",
                "--duration",
                "2",
                "--force",
                "-o",
            ])
            .arg(&out)
            .arg(model("three-inertia.plant"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawns");
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        if out.exists() {
            for file in ["trace.csv", "summary.json"] {
                assert!(
                    out.join(file).is_file(),
                    "{file} missing after a kill at {delay_ms} ms"
                );
            }
        }
    }
    // The next run cleans whatever the killed ones left beside the destination.
    let status = plantc()
        .args([
            "simulate",
            "--scenario",
            "ring-modes",
            "--duration",
            "0.1",
            "--force",
            "-o",
        ])
        .arg(&out)
        .arg(model("three-inertia.plant"))
        .stdout(Stdio::null())
        .status()
        .expect("runs");
    assert!(status.success());
    assert_eq!(leftovers_beside(&out), Vec::<String>::new());
}

#[test]
fn check_accepts_a_model_and_rejects_a_bad_one_with_a_located_diagnostic() {
    let good = plantc()
        .arg("check")
        .arg(model("three-inertia.plant"))
        .output()
        .expect("plantc runs");
    assert_no_panic(&good);
    assert!(good.status.success(), "{}", text(&good.stderr));
    assert!(
        text(&good.stdout).contains(r#"(chain "three-inertia", "#),
        "{}",
        text(&good.stdout)
    );

    let bad_path = std::env::temp_dir().join(format!("plantc-check-{}.plant", std::process::id()));
    std::fs::write(&bad_path, "model x {\n    sample_time = 1 ms;\n}\n").expect("writes");
    let bad = plantc()
        .arg("check")
        .arg(&bad_path)
        .output()
        .expect("plantc runs");
    std::fs::remove_file(&bad_path).expect("removes");
    assert_no_panic(&bad);
    assert_eq!(bad.status.code(), Some(1));
    let stderr = text(&bad.stderr);
    // The code, the file, line and column of the unquoted name, and one error counted.
    assert!(stderr.contains("error[E0001]"), "{stderr}");
    assert!(
        stderr.contains(&format!("{}:1:7", bad_path.display())),
        "{stderr}"
    );
    assert!(stderr.contains("1 error"), "{stderr}");
    assert!(text(&bad.stdout).is_empty(), "{}", text(&bad.stdout));
}

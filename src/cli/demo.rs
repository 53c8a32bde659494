//! `plantc demo`: the whole workflow on the bundled three-inertia chain.
//!
//! Writes the built-in model (`models/three-inertia.plant`, embedded in the binary) into the
//! output directory, then runs on that file exactly what a user would run by hand:
//! `check`, `inspect`, `simulate --scenario pid-m3` (sensorless PID of the outermost mass with
//! realistic sensors) into `simulation/`, and `generate` into `crate/`. Each step prints the
//! equivalent command first, so the demo doubles as a tutorial.
//!
//! Invariants: the demo never deletes or overwrites anything it did not write. It replaces a
//! directory only if that directory holds the marker file of an earlier demo run (or with
//! `--force`). The whole directory is one [`OutputSet`]: every step runs inside its staging
//! directory, and only a demo whose every step succeeded is put in place; the messages name
//! the final paths.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::output::{OutputSet, Policy};
use super::{check, generate, inspect, simulate};

/// The bundled model, the three-inertia chain of Khalil, Kunt & Šabanović (2010).
const BUILT_IN_MODEL: &str = include_str!("../../models/three-inertia.plant");

/// File name of the bundled model inside the demo directory.
const MODEL_FILE: &str = "three-inertia.plant";

/// Marker file that identifies a directory written by `plantc demo`.
const MARKER_FILE: &str = ".plantc-demo";

/// The scenario the demo simulates.
const SCENARIO: &str = "pid-m3";

/// Arguments of `plantc demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for the demo's model, simulation results and generated crate.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "DIR",
        default_value = "plantc-demo"
    )]
    pub output: PathBuf,
    /// Replace `DIR` even if it was not written by an earlier `plantc demo`.
    #[arg(long)]
    pub force: bool,
}

/// Runs `plantc demo`.
pub fn run(args: &Args) -> ExitCode {
    let policy = Policy {
        what: "plantc demo output",
        is_previous: |directory| directory.join(MARKER_FILE).is_file(),
        force: args.force,
        inputs: &[],
    };
    let set = match OutputSet::directory(&args.output, &policy) {
        Ok(set) => set,
        Err(error) => {
            crate::errln!("error: {error}");
            return ExitCode::FAILURE;
        }
    };
    let written = set
        .write(MARKER_FILE, b"written by plantc demo\n")
        .and_then(|()| set.write(MODEL_FILE, BUILT_IN_MODEL.as_bytes()));
    if let Err(error) = written {
        crate::errln!("error: {error}");
        return ExitCode::FAILURE;
    }
    let status = steps(set.staging_path(), &args.output);
    if status != ExitCode::SUCCESS {
        return status;
    }
    if let Err(error) = set.commit() {
        crate::errln!("error: {error}");
        return ExitCode::FAILURE;
    }
    let shown = args.output.display();
    crate::outln!();
    crate::outln!("done. Look at:");
    crate::outln!("  {shown}/simulation/*.png  the simulated run, estimates vs truth");
    crate::outln!("  {shown}/crate/src/lib.rs  the generated no_std controller");
    crate::outln!("  {shown}/crate/README.md  how to call it");
    ExitCode::SUCCESS
}

/// Runs the four steps on the model in `staging`; the announced commands name `shown`, where
/// the demo will be once it is complete.
fn steps(staging: &Path, shown: &Path) -> ExitCode {
    let model = staging.join(MODEL_FILE);
    let shown_model = shown.join(MODEL_FILE);
    let show = |relative: &str| shown.join(relative).display().to_string();

    announce(&format!("plantc check {}", show(MODEL_FILE)));
    if !check::check_one(&model, &shown_model) {
        return ExitCode::FAILURE;
    }

    announce(&format!("plantc inspect {}", show(MODEL_FILE)));
    let status = inspect::run_as(
        &inspect::Args {
            model: model.clone(),
            json: false,
        },
        &shown_model,
    );
    if status != ExitCode::SUCCESS {
        return status;
    }

    announce(&format!(
        "plantc simulate {} --scenario {SCENARIO} -o {}",
        show(MODEL_FILE),
        show("simulation")
    ));
    let simulation = staging.join("simulation");
    let status = simulate::run_as(
        &simulate::Args {
            model: model.clone(),
            scenario: Some(SCENARIO.to_owned()),
            output: Some(simulation.clone()),
            duration: None,
            seed: 0,
            ideal_sensors: false,
            force: false,
            list: false,
            truth: None,
        },
        &shown_model,
        &shown.join("simulation"),
    );
    if status != ExitCode::SUCCESS {
        return status;
    }
    print_figures(
        &simulation.join("summary.json"),
        &show("simulation/summary.json"),
    );

    announce(&format!(
        "plantc generate {} -o {}",
        show(MODEL_FILE),
        show("crate")
    ));
    generate::run_as(
        &generate::Args {
            model,
            output: staging.join("crate"),
            float: generate::FloatArg::F64,
            batch: false,
            module: false,
            force: false,
        },
        &shown_model,
        &shown.join("crate"),
    )
}

/// Prints the figures of a run's `summary.json`, one per line; `shown` names it.
fn print_figures(summary_path: &Path, shown: &str) {
    let figures = std::fs::read_to_string(summary_path)
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|summary| summary.get("figures").and_then(|f| f.as_object().cloned()));
    let Some(figures) = figures else {
        crate::errln!("warning: cannot read {shown}");
        return;
    };
    crate::outln!("figures (SI units, from {shown}):");
    for (name, value) in figures {
        crate::outln!("  {name:<36} {value}");
    }
}

fn announce(command: &str) {
    crate::outln!();
    crate::outln!("$ {command}");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the demo; its exit code and everything it printed.
    fn demo(output: &Path, force: bool) -> (ExitCode, String) {
        let (code, out, err) = crate::cli::console::capture(|| {
            run(&Args {
                output: output.to_path_buf(),
                force,
            })
        });
        (code, format!("{out}{err}"))
    }

    #[test]
    fn refuses_a_foreign_directory_and_replaces_its_own() {
        let root = tempfile::tempdir().expect("temp dir");
        let foreign = root.path().join("foreign");
        std::fs::create_dir_all(&foreign).expect("mkdir");
        std::fs::write(foreign.join("precious.txt"), "keep me").expect("write");
        assert_eq!(demo(&foreign, false).0, ExitCode::FAILURE);
        assert!(
            foreign.join("precious.txt").is_file(),
            "foreign file untouched"
        );

        let own = root.path().join("own");
        let (code, printed) = demo(&own, false);
        assert_eq!(code, ExitCode::SUCCESS);
        // Every message names the final paths, never the staging directory the demo works in.
        assert!(!printed.contains("plantc-staging"), "{printed}");
        assert!(printed.contains(&format!("plantc check {}", own.join(MODEL_FILE).display())));
        for file in [MODEL_FILE, "simulation/summary.json", "crate/src/lib.rs"] {
            assert!(own.join(file).is_file(), "{file}");
        }
        std::fs::write(own.join("stale.txt"), "from an earlier run").expect("write");
        assert_eq!(demo(&own, false).0, ExitCode::SUCCESS);
        assert!(!own.join("stale.txt").exists());
        assert_eq!(
            std::fs::read_to_string(own.join(MODEL_FILE)).expect("model"),
            BUILT_IN_MODEL
        );
        let mut names: Vec<_> = std::fs::read_dir(root.path())
            .expect("listing")
            .map(|entry| entry.expect("entry").file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["foreign", "own"], "nothing left beside the outputs");
    }
}

//! `plantc simulate MODEL --scenario NAME -o DIR` and `plantc simulate MODEL --list`.
//!
//! Runs a named scenario in the reference simulator and writes, into `DIR`:
//! `trace.csv` (one row per control period, header `name [unit]`), `summary.json`
//! (`model`, `scenario`, `seed`, `realistic_sensors`, `duration_s` and the scenario's
//! `figures`), and one PNG per figure the scenario asks for. `--list` prints the scenarios of
//! the model with their default durations.
//!
//! `--truth TRUE.plant` simulates the plant of another model of the same structure (other
//! numbers) while the observers, controllers and the scenario's design come from `MODEL`: a
//! structural difference is reported as diagnostics located in the truth file (`E0800`), and
//! `summary.json` then names the truth (`truth`). Without it nothing changes.
//!
//! Exit codes: 0 on success; 1 when the model does not load, the scenario is unknown (the
//! message lists the known ones) or cannot run, `DIR` may not be replaced (without
//! `--force`), or a file cannot be written; 2 for unusable options (clap's usage errors and
//! the checks below: a non-positive duration, `--list` together with `-o`/`--scenario`, a
//! missing `--scenario` or `-o`).
//!
//! Invariants: nothing panics on user input; the files form one [`OutputSet`]: `DIR` holds
//! either the previous results or the complete new set, never a mixture or a part, and a run
//! that fails writes nothing. `DIR` is replaced without `--force` only when it is missing,
//! empty or the results of an earlier `plantc simulate` ([`is_previous_simulation`]); with
//! `--force` whatever it held is replaced. Sensors are realistic by default
//! (16 384-count encoder, differenced velocity, 5 mA rms current noise); `--ideal-sensors`
//! makes them exact. Progress is drawn on stderr only when it is a terminal.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use plantc_dsl::ir::{Model, Plant};
use plantc_runtime::plot;
use plantc_runtime::progress::TerminalProgress;
use plantc_runtime::scenario::{self, Outcome, RunOptions, ScenarioError};
use serde_json::json;

use super::load::{load_model, load_model_as, print_diagnostics};
use super::output::{Found, OutputSet, Policy, holds_only_results, json_has_field};

/// Arguments of `plantc simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file.
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Scenario to run (see `--list`).
    #[arg(long, value_name = "NAME")]
    pub scenario: Option<String>,
    /// Output directory (created if missing; replaced when it holds earlier results).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Simulated duration in seconds (default: the scenario's).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Seed of the sensor noise.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u64,
    /// Exact, noise-free sensors instead of realistic ones.
    #[arg(long)]
    pub ideal_sensors: bool,
    /// Replace the output directory even if it is not an earlier `plantc simulate` result.
    #[arg(long)]
    pub force: bool,
    /// List the model's scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Simulate the plant of this model instead (same structure, other numbers); observers and
    /// controllers still come from MODEL.
    #[arg(long, value_name = "TRUE.plant")]
    pub truth: Option<PathBuf>,
}

/// Exit code of unusable options (as for clap's usage errors).
const USAGE: u8 = 2;

/// Runs `plantc simulate`.
pub fn run(args: &Args) -> ExitCode {
    run_as(
        args,
        &args.model,
        args.output.as_deref().unwrap_or(Path::new("")),
    )
}

/// Runs `plantc simulate`, naming the model `shown_model` and the output `shown` in messages
/// (`plantc demo` works in a staging directory that becomes `shown`).
pub fn run_as(args: &Args, shown_model: &Path, shown: &Path) -> ExitCode {
    if let Err(message) = check_options(args) {
        crate::errln!("error: {message}");
        return ExitCode::from(USAGE);
    }
    let loaded = match load_model_as(&args.model, shown_model) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let model = &loaded.model;
    if args.list {
        let scenarios = scenario::list(model);
        if scenarios.is_empty() {
            crate::outln!("{} has no scenarios in this build", loaded.path_display);
        }
        for info in scenarios {
            crate::outln!(
                "{:<22} {:>6.1} s  {}",
                info.name,
                info.duration,
                info.description
            );
        }
        return ExitCode::SUCCESS;
    }
    // `check_options` guaranteed both.
    let (Some(name), Some(output)) = (&args.scenario, &args.output) else {
        return ExitCode::from(USAGE);
    };
    let truth = match &args.truth {
        None => None,
        Some(path) => match load_model(path) {
            Ok(truth) => {
                let differences = scenario::truth::check(model, &truth.model, &truth.source_map);
                if !differences.is_empty() {
                    print_diagnostics(&differences, &truth.path_display, &truth.source);
                    crate::errln!(
                        "error: {} cannot stand in for the plant of {}: {} structural difference{}",
                        truth.path_display,
                        loaded.path_display,
                        differences.len(),
                        if differences.len() == 1 { "" } else { "s" }
                    );
                    return ExitCode::FAILURE;
                }
                Some(truth)
            }
            Err(code) => return code,
        },
    };
    // Before any output is prepared: the scenario exists and the model has what it needs.
    if let Err(error) = scenario::validate(model, name) {
        crate::errln!("error: {}: {error}", loaded.path_display);
        return ExitCode::FAILURE;
    }
    let inputs: Vec<&Path> = std::iter::once(args.model.as_path())
        .chain(args.truth.as_deref())
        .collect();
    let policy = Policy {
        what: "plantc simulate result",
        is_previous: is_previous_simulation,
        force: args.force,
        inputs: &inputs,
    };
    let set = match OutputSet::directory(output, &policy) {
        Ok(set) => set,
        Err(error) => {
            crate::errln!("error: {error}");
            return ExitCode::FAILURE;
        }
    };
    let progress = TerminalProgress::new(&format!("{} {name}", model.name));
    let report = |fraction: f64| progress.update(fraction);
    let options = RunOptions {
        duration: args.duration,
        realistic_sensors: !args.ideal_sensors,
        seed: args.seed,
        progress: if progress.is_visible() {
            Some(&report)
        } else {
            None
        },
    };
    let true_model = truth.as_ref().map_or(model, |truth| &truth.model);
    let outcome = scenario::run_against(model, true_model, name, &options);
    progress.finish();
    let outcome = match outcome {
        Ok(outcome) => outcome,
        Err(error) => {
            match &error {
                ScenarioError::BadOption(_) => crate::errln!("error: {error}"),
                _ => crate::errln!("error: {}: {error}", loaded.path_display),
            }
            return if matches!(error, ScenarioError::BadOption(_)) {
                ExitCode::from(USAGE)
            } else {
                ExitCode::FAILURE
            };
        }
    };
    let simulated = truth
        .as_ref()
        .map(|truth| (truth.path_display.as_str(), &truth.model));
    match write_outcome(set, &outcome, args, model, name, simulated) {
        Ok(written) => {
            for file in written {
                crate::outln!("wrote {}", shown.join(file).display());
            }
            crate::outln!("{}", verdict(name, &outcome.summary));
            ExitCode::SUCCESS
        }
        Err(message) => {
            crate::errln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Checks the combinations clap cannot express.
fn check_options(args: &Args) -> Result<(), String> {
    if args.list {
        if args.output.is_some() || args.scenario.is_some() {
            return Err("--list prints the scenarios; it takes no --scenario or -o".into());
        }
        return Ok(());
    }
    if args.scenario.is_none() {
        return Err("--scenario NAME is required (use --list to see the scenarios)".into());
    }
    if args.output.is_none() {
        return Err("-o DIR is required: the directory to write the results into".into());
    }
    if let Some(duration) = args.duration
        && !(duration.is_finite() && duration > 0.0)
    {
        return Err(format!(
            "--duration must be a positive number of seconds, got {duration}"
        ));
    }
    Ok(())
}

/// True when `directory` holds the results of an earlier `plantc simulate`: nothing but
/// `trace.csv`, `summary.json`, PNG figures (and the `.tmp-*` files of a run of an older
/// plantc that was killed), with a trace or a summary that plantc wrote.
pub fn is_previous_simulation(directory: &Path) -> bool {
    holds_only_results(directory, |name, path| match name {
        "trace.csv" if first_line(path).is_some_and(|line| line.starts_with("time [s],")) => {
            Found::Ours
        }
        "summary.json" if json_has_field(path, "scenario") => Found::Ours,
        "trace.csv" | "summary.json" => Found::Allowed,
        _ if name.ends_with(".png") && path.is_file() => Found::Allowed,
        _ if name.starts_with(".tmp-") && path.is_file() => Found::Allowed,
        _ => Found::Foreign,
    })
}

fn first_line(path: &Path) -> Option<String> {
    use std::io::{BufRead as _, Read as _};
    let file = std::fs::File::open(path).ok()?;
    let mut line = String::new();
    std::io::BufReader::new(file)
        .take(4096)
        .read_line(&mut line)
        .ok()?;
    Some(line)
}

/// The unit a summary figure's name ends in (`_s`, `_rad`, `_nm`, …), and the name without it.
fn split_unit(key: &str) -> (&str, &'static str) {
    const UNITS: [(&str, &str); 13] = [
        ("_n_s_per_m", "N*s/m"),
        ("_rad_per_s", "rad/s"),
        ("_m_per_s", "m/s"),
        ("_n_per_m", "N/m"),
        ("_rad_s", "rad/s"),
        ("_percent", "%"),
        ("_rad", "rad"),
        ("_nm", "N*m"),
        ("_m_s", "m/s"),
        ("_s", "s"),
        ("_a", "A"),
        ("_n", "N"),
        ("_m", "m"),
    ];
    UNITS
        .iter()
        .find_map(|(suffix, unit)| key.strip_suffix(suffix).map(|base| (base, *unit)))
        .unwrap_or((key, ""))
}

/// One line on how the run went, from its summary figures: settled or not (and when), the
/// overshoot, and every RMS error (of an estimate, or of a tracking), with units.
fn verdict(scenario: &str, summary: &plantc_runtime::trace::Summary) -> String {
    let number = |value: f64| plantc_dsl::number::format_significant(value + 0.0, 4);
    let with_unit = |key: &str, value: f64| {
        let (_, unit) = split_unit(key);
        if unit.is_empty() {
            number(value)
        } else {
            format!("{} {unit}", number(value))
        }
    };
    let mut parts = Vec::new();
    let settling = summary
        .iter()
        .find(|(key, _)| key.starts_with("settling_time"));
    match (summary.get("settled"), settling) {
        (Some(settled), _) if *settled == 0.0 => parts.push("did NOT settle within the run".into()),
        (_, Some((key, time))) if time.is_finite() => {
            let band = if key.contains("2pct") {
                " (2 % band)"
            } else {
                ""
            };
            parts.push(format!("settled in {}{band}", with_unit(key, *time)));
        }
        _ => {}
    }
    if let Some((key, overshoot)) = summary.iter().find(|(key, _)| key.starts_with("overshoot")) {
        parts.push(format!("overshoot {}", with_unit(key, *overshoot)));
    }
    let errors: Vec<String> = summary
        .iter()
        .filter_map(|(key, value)| {
            let (base, _) = split_unit(key);
            let quantity = base
                .strip_suffix("_error_rms")
                .or_else(|| base.strip_suffix("_rms_error"))?;
            Some(format!("{quantity} {}", with_unit(key, *value)))
        })
        .collect();
    if !errors.is_empty() {
        parts.push(format!("RMS errors: {}", errors.join(", ")));
    }
    if parts.is_empty() {
        parts.push("ran to the end (no step response or estimate to judge)".into());
    }
    format!("{scenario}: {}", parts.join("; "))
}

/// Checks, before anything is written, that every summary figure is finite and every column a
/// figure draws is in the trace.
fn check_outcome(outcome: &Outcome) -> Result<(), String> {
    if let Some((name, value)) = outcome.summary.iter().find(|(_, value)| !value.is_finite()) {
        return Err(format!(
            "the summary figure `{name}` is {value}: the run produced values a figure cannot \
             summarise; nothing was written"
        ));
    }
    for spec in &outcome.plots {
        for series in &spec.series {
            let truth = match &series.role {
                scenario::Role::Estimate { truth } => Some(truth),
                _ => None,
            };
            for column in std::iter::once(&series.column).chain(truth) {
                if outcome.trace.column(column).is_none() {
                    return Err(format!(
                        "the figure {} draws column `{column}`, which the trace does not have; \
                         nothing was written",
                        spec.file_name
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Writes the trace, the summary and the figures as one set; returns the file names written.
fn write_outcome(
    set: OutputSet,
    outcome: &Outcome,
    args: &Args,
    model: &Model,
    scenario_name: &str,
    truth: Option<(&str, &Model)>,
) -> Result<Vec<String>, String> {
    check_outcome(outcome)?;
    let sample_time = model.sample_time;
    let mut written = Vec::new();
    let mut write = |name: &str, contents: &[u8]| {
        set.write(name, contents)
            .map_err(|error| error.to_string())?;
        written.push(name.to_owned());
        Ok::<(), String>(())
    };
    write("trace.csv", outcome.trace.to_csv().as_bytes())?;
    let duration = outcome.trace.rows().len() as f64 * sample_time;
    let realistic = !args.ideal_sensors;
    // The sensors are the simulated plant's.
    let plant_model = truth.map_or(model, |(_, truth)| truth);
    let (encoder_counts, current_noise) = match &plant_model.plant {
        Plant::Chain(chain) => (
            json!(realistic.then_some(chain.actuator.encoder_counts)),
            json!(realistic.then_some(chain.actuator.current_noise_rms)),
        ),
        Plant::Manipulator(arm) => {
            let motors = || arm.joints.iter().map(|joint| joint.motor_or_placeholder());
            (
                json!(realistic.then(|| motors().map(|m| m.encoder_counts).collect::<Vec<_>>())),
                json!(realistic.then(|| motors().map(|m| m.current_noise_rms).collect::<Vec<_>>())),
            )
        }
    };
    let encoder_key = match &model.plant {
        Plant::Chain(_) => "encoder_counts_per_revolution",
        Plant::Manipulator(_) => "encoder_counts_per_joint",
    };
    let mut summary = json!({
        "model": &model.name,
        "scenario": scenario_name,
        "seed": args.seed,
        "realistic_sensors": realistic,
        "current_noise_rms_a": current_noise,
        "duration_s": duration,
        "figures": outcome.summary,
    });
    summary[encoder_key] = encoder_counts;
    if let Some((truth, _)) = truth {
        summary["truth"] = json!(truth);
    }
    super::output::tidy_numbers(&mut summary);
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|error| format!("cannot encode the summary: {error}"))?;
    write("summary.json", format!("{text}\n").as_bytes())?;
    for spec in &outcome.plots {
        let png = plot::render_png(&outcome.trace, spec).map_err(|error| error.to_string())?;
        write(&spec.file_name, &png)?;
    }
    set.commit().map_err(|error| error.to_string())?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use std::ffi::OsString;
    use std::process::ExitCode;

    fn model_path() -> String {
        format!("{}/models/three-inertia.plant", env!("CARGO_MANIFEST_DIR"))
    }

    fn plantc(arguments: &[&str]) -> ExitCode {
        plantc_output(arguments).0
    }

    fn plantc_output(arguments: &[&str]) -> (ExitCode, String, String) {
        let mut all = vec![OsString::from("plantc"), OsString::from("simulate")];
        all.extend(arguments.iter().map(OsString::from));
        crate::cli::console::capture(|| crate::cli::run(all))
    }

    /// The three-inertia model with `from` replaced by `to`, written into `directory`.
    fn variant(directory: &std::path::Path, from: &str, to: &str) -> String {
        let source = std::fs::read_to_string(model_path()).expect("model");
        assert!(source.contains(from), "{from}");
        let path = directory.join("variant.plant");
        std::fs::write(&path, source.replace(from, to)).expect("write");
        path.to_str().expect("utf-8").to_owned()
    }

    #[test]
    fn a_runaway_fails_naming_the_block_and_the_time_and_writes_nothing() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let model = variant(
            directory.path(),
            "torque_constant = 40.6 mN*m/A",
            "torque_constant = 1e200 N*m/A",
        );
        let output = directory.path().join("out");
        let (code, stdout, stderr) = plantc_output(&[
            &model,
            "--scenario",
            "pid-m3",
            "-o",
            output.to_str().expect("utf-8"),
        ]);
        assert_eq!(code, ExitCode::FAILURE, "{stdout}");
        assert!(!output.exists(), "nothing is written");
        assert!(stderr.contains("at t = "), "{stderr}");
        assert!(
            stderr.contains("observer") || stderr.contains("actuator `motor`"),
            "{stderr}"
        );
        assert!(stderr.contains("check torque_constant"), "{stderr}");
    }

    #[test]
    fn a_scenario_needing_a_missing_observer_is_refused_before_any_output_and_not_listed() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let model = variant(
            directory.path(),
            "observer reaction_torque { bandwidth = 100 rad/s; }",
            "",
        );
        // The position observers and the PID's estimator need the reaction-torque observer;
        // drop them too.
        let source = std::fs::read_to_string(&model).expect("variant");
        let start = source
            .find("    observer position")
            .expect("position observer");
        let end = source.rfind("\n}").expect("end of chain");
        std::fs::write(&model, format!("{}{}", &source[..start], &source[end..])).expect("write");
        let (code, listed, _) = plantc_output(&[&model, "--list"]);
        assert_eq!(code, ExitCode::SUCCESS);
        let names: Vec<&str> = listed
            .lines()
            .filter_map(|line| line.split_whitespace().next())
            .collect();
        assert_eq!(names, ["ring-modes", "free-run", "excitation"], "{listed}");
        let output = directory.path().join("out");
        for scenario in ["rigid-motion", "pid-m3"] {
            let (code, _, stderr) = plantc_output(&[
                &model,
                "--scenario",
                scenario,
                "-o",
                output.to_str().expect("utf-8"),
            ]);
            assert_eq!(code, ExitCode::FAILURE);
            assert!(
                stderr.contains("this model can run: ring-modes, free-run, excitation"),
                "{stderr}"
            );
            assert!(
                !output.exists(),
                "{scenario}: nothing is prepared or written"
            );
        }
        // ring-modes runs without any observer, and a rerun replaces its results.
        for _ in 0..2 {
            let (code, stdout, stderr) = plantc_output(&[
                &model,
                "--scenario",
                "ring-modes",
                "--duration",
                "0.1",
                "-o",
                output.to_str().expect("utf-8"),
            ]);
            assert_eq!(code, ExitCode::SUCCESS, "{stderr}");
            assert!(stdout.contains("wrote"), "{stdout}");
        }
        assert!(!output.join("reaction_torque.png").exists());
    }

    #[test]
    fn the_verdict_line_says_whether_the_step_settled_with_units() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let output = directory.path().join("out");
        let out = output.to_str().expect("utf-8");
        let arguments = |duration: &'static str| {
            [
                model_path(),
                "--scenario".into(),
                "pid-m3".into(),
                "--duration".into(),
                duration.into(),
                "-o".into(),
                out.into(),
                "--force".into(),
            ]
        };
        let run = |duration| {
            let arguments = arguments(duration);
            let arguments: Vec<&str> = arguments.iter().map(String::as_str).collect();
            let (code, stdout, stderr) = plantc_output(&arguments);
            assert_eq!(code, ExitCode::SUCCESS, "{stderr}");
            stdout.lines().last().expect("verdict").to_owned()
        };
        // The three-inertia step settles in about 2.0 s (runtime/tests/chain_scenarios.rs).
        let settled = run("6");
        assert!(settled.starts_with("pid-m3: settled in 2.0"), "{settled}");
        assert!(settled.contains(" s (2 % band); overshoot "), "{settled}");
        assert!(
            settled.contains("theta_m3_model ") && settled.contains(" rad"),
            "{settled}"
        );
        assert!(
            settled.contains("tau_reac ") && settled.contains(" N*m"),
            "{settled}"
        );
        let unsettled = run("1");
        assert!(
            unsettled.starts_with("pid-m3: did NOT settle within the run"),
            "{unsettled}"
        );
    }

    #[test]
    fn unknown_scenario_fails_and_writes_nothing() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let output = directory.path().join("out");
        let code = plantc(&[
            &model_path(),
            "--scenario",
            "no-such",
            "-o",
            output.to_str().expect("utf-8"),
        ]);
        assert_eq!(code, ExitCode::FAILURE);
        let leftovers = std::fs::read_dir(&output)
            .map(|entries| entries.count())
            .unwrap_or(0);
        assert_eq!(leftovers, 0);
    }

    #[test]
    fn replaces_its_own_results_and_a_foreign_directory_only_when_forced() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let keep = directory.path().join("notes.txt");
        std::fs::write(&keep, "mine").expect("write");
        let out = directory.path().to_str().expect("utf-8");
        let arguments = [
            model_path(),
            "--scenario".into(),
            "ring-modes".into(),
            "--duration".into(),
            "0.3".into(),
            "-o".into(),
            out.into(),
        ];
        let arguments: Vec<&str> = arguments.iter().map(String::as_str).collect();
        assert_eq!(plantc(&arguments), ExitCode::FAILURE);
        assert!(!directory.path().join("trace.csv").exists());
        assert_eq!(std::fs::read_to_string(&keep).expect("kept"), "mine");
        let mut forced = arguments.clone();
        forced.push("--force");
        assert_eq!(plantc(&forced), ExitCode::SUCCESS);
        assert!(!keep.exists(), "--force replaces the directory whole");
        // A rerun replaces the earlier results without --force.
        assert_eq!(plantc(&arguments), ExitCode::SUCCESS);
        let csv = std::fs::read_to_string(directory.path().join("trace.csv")).expect("trace");
        assert!(
            csv.starts_with("time [s],reference [rad],"),
            "{}",
            &csv[..80.min(csv.len())]
        );
        // 0.3 s at 1 ms: 300 rows and the header.
        assert_eq!(csv.lines().count(), 301);
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(directory.path().join("summary.json")).expect("summary"),
        )
        .expect("json");
        assert_eq!(summary["scenario"], "ring-modes");
        assert!((summary["duration_s"].as_f64().expect("duration") - 0.3).abs() < 1e-12);
        assert_eq!(summary["encoder_counts_per_revolution"], 16384.0);
        assert!(
            summary["figures"]["tau_reac_error_rms_nm"]
                .as_f64()
                .expect("figure")
                > 0.0
        );
        let png = std::fs::read(directory.path().join("reaction_torque.png")).expect("plot");
        assert_eq!(&png[..4], b"\x89PNG");
        let name = directory
            .path()
            .file_name()
            .expect("name")
            .to_string_lossy();
        let staging = format!(".{name}.plantc-");
        let parent = directory.path().parent().expect("parent");
        let temporaries = std::fs::read_dir(parent)
            .expect("listing")
            .filter(|entry| {
                entry
                    .as_ref()
                    .is_ok_and(|e| e.file_name().to_string_lossy().starts_with(&staging))
            })
            .count();
        assert_eq!(temporaries, 0);
    }

    #[test]
    fn bad_options_are_usage_errors() {
        let directory = tempfile::tempdir().expect("temporary directory");
        let out = directory.path().join("out");
        let out = out.to_str().expect("utf-8");
        let path = model_path();
        let usage = ExitCode::from(super::USAGE);
        assert_eq!(
            plantc(&[
                &path,
                "--scenario",
                "ring-modes",
                "-o",
                out,
                "--duration",
                "-1"
            ]),
            usage
        );
        assert_eq!(
            plantc(&[
                &path,
                "--scenario",
                "ring-modes",
                "-o",
                out,
                "--duration",
                "NaN"
            ]),
            usage
        );
        assert_eq!(plantc(&[&path, "--list", "-o", out]), usage);
        assert_eq!(plantc(&[&path, "-o", out]), usage);
        assert_eq!(plantc(&[&path, "--scenario", "ring-modes"]), usage);
        assert_eq!(plantc(&[&path, "--list"]), ExitCode::SUCCESS);
        assert!(!directory.path().join("out").exists());
    }

    #[test]
    fn manipulator_summary_reports_each_joint_encoder_of_the_model() {
        let arm = format!("{}/models/two-link-arm.plant", env!("CARGO_MANIFEST_DIR"));
        let directory = tempfile::tempdir().expect("temporary directory");
        let summary_of = |extra: &[&str]| {
            let out = directory.path().join(format!("out{}", extra.len()));
            let mut arguments = vec![
                arm.as_str(),
                "--scenario",
                "force-step",
                "--duration",
                "0.05",
                "-o",
                out.to_str().expect("utf-8"),
            ];
            arguments.extend_from_slice(extra);
            assert_eq!(plantc(&arguments), ExitCode::SUCCESS);
            let text = std::fs::read_to_string(out.join("summary.json")).expect("summary");
            serde_json::from_str::<serde_json::Value>(&text).expect("json")
        };
        // `encoder_counts = 2^24;` on both motors of the model file.
        assert_eq!(
            summary_of(&[])["encoder_counts_per_joint"],
            serde_json::json!([16_777_216, 16_777_216])
        );
        assert!(summary_of(&["--ideal-sensors"])["encoder_counts_per_joint"].is_null());
    }

    #[test]
    fn lists_scenarios_of_both_plant_kinds_and_reports_a_missing_model() {
        let arm = format!("{}/models/two-link-arm.plant", env!("CARGO_MANIFEST_DIR"));
        assert_eq!(plantc(&[&arm, "--list"]), ExitCode::SUCCESS);
        assert_eq!(plantc(&[&model_path(), "--list"]), ExitCode::SUCCESS);
        assert_eq!(
            plantc(&["/nonexistent/model.plant", "--list"]),
            ExitCode::FAILURE
        );
    }
}

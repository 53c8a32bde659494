//! `plantc analyze MODEL -o DIR`: Bode plots of a chain's sensorless PID loop and its
//! observers, from the closed-loop analysis the derivation made (`docs/THEORY.md` §6.4).
//!
//! Writes into `DIR`:
//!
//! * `loop_gain.png`: the loop gain `L` at the actuator input (the loop broken at the motor
//!   current), with the 0 dB and −180° levels, the phase margin marked at the gain crossover
//!   and the gain margin at the phase crossover;
//! * `sensitivity.png`: `S = 1/(1 + L)`, its peak marked;
//! * one `estimate_<observer>.png` per observer: each estimate over the truth it estimates
//!   (`τ̂_reac/τ_1`, `θ̂_m3/θ_m3`), driven through the actuator;
//! * `analysis.json`: `model`, `sample_time_s`, `modes_rad_s` (undamped, rigid mode first),
//!   `closed_loop` (the report `plantc inspect --json` prints under `closed_loop`, one entry)
//!   and `figures` (`file` and `shows` per PNG).
//!
//! Every figure marks the chain's flexible modes. The frequency grid is the analysis's own
//! (logarithmic up to just below Nyquist, refined around the poles), so the margins drawn are
//! those reported.
//!
//! Exit codes: 0 on success; 1 when the model does not load or has no analysed loop (a
//! manipulator, or a chain without a `controller pid`), `DIR` may not be replaced (without
//! `--force`), or a file cannot be written. The files form one [`OutputSet`]; `DIR` is
//! replaced without `--force` only when it is missing, empty or an earlier `plantc analyze`
//! result ([`is_previous_analysis`]: its `analysis.json` has `loop_gain_file`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use nalgebra::Complex;
use plantc_codegen::chain::analysis::{ChainLoop, EstimateRatio, LoopGain};
use plantc_codegen::chain::design::ChainDesign;
use plantc_codegen::derive::Derived;
use plantc_codegen::loops::report::LoopReport;
use plantc_dsl::ir::{Chain, Plant};
use plantc_runtime::bode::{
    Annotation, AnnotationStyle, BodeCurve, BodeFigure, BodePoint, Mark, Panel, bode_points,
    render_bode_png,
};
use serde_json::json;

use super::load::{load_model, print_diagnostics};
use super::output::{Found, OutputSet, Policy, holds_only_results, json_has_field};

/// Arguments of `plantc analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (a chain with a `controller pid`).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Output directory for the figures and `analysis.json`.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Replace the output directory even if it is not an earlier `plantc analyze` result.
    #[arg(long)]
    pub force: bool,
}

/// The key of `analysis.json` that marks a directory as an earlier `plantc analyze` result.
const MARKER_KEY: &str = "loop_gain_file";
const LOOP_GAIN_FILE: &str = "loop_gain.png";
const SENSITIVITY_FILE: &str = "sensitivity.png";
/// The magnitude range of the estimate figures, dB: where an estimate is useful, and beyond
/// which a ratio only says that the truth has vanished (above a chain's modes the far masses
/// barely move, so any estimate error is a huge ratio).
const ESTIMATE_RANGE_DB: (f64, f64) = (-40.0, 40.0);

/// True when `directory` holds only what `plantc analyze` writes, with its `analysis.json`.
pub fn is_previous_analysis(directory: &Path) -> bool {
    holds_only_results(directory, |name, path| match name {
        "analysis.json" if json_has_field(path, MARKER_KEY) => Found::Ours,
        "analysis.json" => Found::Allowed,
        _ if name.ends_with(".png") && path.is_file() => Found::Allowed,
        _ => Found::Foreign,
    })
}

/// Runs `plantc analyze`.
pub fn run(args: &Args) -> ExitCode {
    let loaded = match load_model(&args.model) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let shown = &loaded.path_display;
    let Plant::Chain(chain) = &loaded.model.plant else {
        crate::errln!(
            "error: {shown} is a manipulator; `plantc analyze` needs a chain with a `controller pid` (the loop it plots)"
        );
        return ExitCode::FAILURE;
    };
    let derivation = match plantc_codegen::derive(
        &loaded.model,
        &loaded.source_map,
        plantc_codegen::Float::F64,
    ) {
        Ok(derivation) => derivation,
        Err(diagnostics) => {
            print_diagnostics(&diagnostics, shown, &loaded.source);
            return ExitCode::FAILURE;
        }
    };
    print_diagnostics(&derivation.warnings, shown, &loaded.source);
    let Derived::Chain { design, .. } = &derivation.derived else {
        return ExitCode::FAILURE;
    };
    let Some(report) = design.analysis.as_ref() else {
        crate::errln!(
            "error: {shown} has no `controller pid`; `plantc analyze` needs one (the loop it plots)"
        );
        return ExitCode::FAILURE;
    };
    let policy = Policy {
        what: "plantc analyze result",
        is_previous: is_previous_analysis,
        force: args.force,
        inputs: &[args.model.as_path()],
    };
    let set = match OutputSet::directory(&args.output, &policy) {
        Ok(set) => set,
        Err(error) => {
            crate::errln!("error: {error}");
            return ExitCode::FAILURE;
        }
    };
    match write_analysis(set, &loaded.model.name, chain, design, report) {
        Ok(files) => {
            crate::outln!(
                "wrote {} files to {}: {}",
                files.len(),
                args.output.display(),
                files.join(", ")
            );
            ExitCode::SUCCESS
        }
        Err(message) => {
            crate::errln!("error: {message}; nothing was written");
            ExitCode::FAILURE
        }
    }
}

/// The figures and `analysis.json`, written as one set; returns the file names.
fn write_analysis(
    set: OutputSet,
    name: &str,
    chain: &Chain,
    design: &ChainDesign,
    report: &LoopReport,
) -> Result<Vec<String>, String> {
    let composed = ChainLoop::new(chain, design).map_err(|error| error.0)?;
    let grid = composed.grid(&report.poles);
    let modes = mode_annotation(&composed.chain_modes_rad_s);
    let loop_gain = composed.loop_gain().map_err(|error| error.0)?;
    let gain: Vec<(f64, Complex<f64>)> = grid.iter().map(|&w| (w, loop_gain.at(w))).collect();
    let sensitivity: Vec<(f64, Complex<f64>)> = gain
        .iter()
        .map(|&(w, l)| (w, (Complex::new(1.0, 0.0) + l).inv()))
        .collect();
    let mut figures = vec![
        loop_gain_figure(name, report, &gain, &loop_gain, modes.clone()),
        sensitivity_figure(name, report, &sensitivity, modes.clone()),
    ];
    let mut shows = vec![
        json!({"file": LOOP_GAIN_FILE, "shows": "loop gain L at the motor current, margins marked"}),
        json!({"file": SENSITIVITY_FILE, "shows": "sensitivity S = 1/(1 + L), peak marked"}),
    ];
    for (observer, ratios) in grouped(composed.estimate_ratios().map_err(|error| error.0)?) {
        let file = format!("estimate_{}.png", observer.replace(' ', "_"));
        let curves = ratios
            .into_iter()
            .map(|(ratio, response)| BodeCurve {
                name: legend_of_ratio(&ratio),
                points: bode_points(
                    &grid
                        .iter()
                        .map(|&w| (w, response.at(w)))
                        .collect::<Vec<_>>(),
                ),
            })
            .collect();
        shows.push(
            json!({"file": file, "shows": format!("{observer} estimates over their truths")}),
        );
        figures.push(BodeFigure {
            file_name: file,
            title: format!("{name}: {observer}, estimate over truth"),
            magnitude_label: "|estimate/truth| [dB]".into(),
            magnitude_range_db: Some(ESTIMATE_RANGE_DB),
            phase_label: "∠(estimate/truth) [°]".into(),
            curves,
            annotations: [
                Annotation {
                    legend: "ideal estimate: 0 dB, 0°".into(),
                    style: AnnotationStyle::Reference,
                    marks: vec![
                        Mark::Level {
                            panel: Panel::Magnitude,
                            value: 0.0,
                        },
                        Mark::Level {
                            panel: Panel::Phase,
                            value: 0.0,
                        },
                    ],
                },
                modes.clone(),
            ]
            .into_iter()
            .filter(|annotation| !annotation.marks.is_empty())
            .collect(),
        });
    }
    let mut written = Vec::new();
    for figure in &figures {
        let png = render_bode_png(figure).map_err(|error| error.to_string())?;
        set.write(&figure.file_name, &png)
            .map_err(|error| error.to_string())?;
        written.push(figure.file_name.clone());
    }
    let mut analysis = json!({
        "model": name,
        "sample_time_s": composed.sample_time,
        "modes_rad_s": composed.chain_modes_rad_s,
        MARKER_KEY: LOOP_GAIN_FILE,
        "closed_loop": super::closed_loop::json(&[report]),
        "figures": shows,
    });
    super::output::tidy_numbers(&mut analysis);
    let text = serde_json::to_string_pretty(&analysis)
        .map_err(|error| format!("cannot encode the analysis: {error}"))?;
    set.write("analysis.json", format!("{text}\n").as_bytes())
        .map_err(|error| error.to_string())?;
    written.push("analysis.json".into());
    set.commit().map_err(|error| error.to_string())?;
    Ok(written)
}

/// The ratios grouped by observer: `"recursive observer θ̂_m1/θ_m1"` is the ratio
/// `θ̂_m1/θ_m1` of the `recursive observer`.
fn grouped(ratios: Vec<(String, EstimateRatio)>) -> Vec<(String, Vec<(String, EstimateRatio)>)> {
    let mut groups: Vec<(String, Vec<_>)> = Vec::new();
    for (label, ratio) in ratios {
        let (observer, name) = label
            .rsplit_once(' ')
            .map_or((label.as_str(), label.as_str()), |(a, b)| (a, b));
        let (observer, name) = (observer.to_owned(), name.to_owned());
        match groups.iter_mut().find(|(group, _)| *group == observer) {
            Some((_, members)) => members.push((name, ratio)),
            None => groups.push((observer, vec![(name, ratio)])),
        }
    }
    groups
}

/// `θ̂_m1/θ_m1` as a legend entry, `θ_m1 estimate / θ_m1` (the bundled font cannot place the
/// combining hat).
fn legend_of_ratio(ratio: &str) -> String {
    match ratio.split_once('/') {
        Some((estimate, truth)) => {
            format!("{} estimate / {truth}", estimate.replace('\u{302}', ""))
        }
        None => ratio.to_owned(),
    }
}

fn level(panel: Panel, value: f64, legend: &str) -> Annotation {
    Annotation {
        legend: legend.into(),
        style: AnnotationStyle::Reference,
        marks: vec![Mark::Level { panel, value }],
    }
}

/// The chain's flexible modes (the rigid mode at 0 has no place on a log axis).
fn mode_annotation(modes: &[f64]) -> Annotation {
    let flexible: Vec<f64> = modes.iter().copied().filter(|w| *w > 0.0).collect();
    let list: Vec<String> = flexible.iter().map(|w| format!("{w:.1}")).collect();
    Annotation {
        legend: format!("chain modes (undamped) {} rad/s", list.join(", ")),
        style: AnnotationStyle::Mode,
        marks: flexible.into_iter().map(Mark::Frequency).collect(),
    }
}

/// The phase at `omega` of `value`, on the branch of the drawn curve `points`.
fn phase_on_curve(points: &[BodePoint], omega: f64, value: Complex<f64>) -> f64 {
    let nearest = points
        .iter()
        .min_by(|a, b| {
            (a.frequency_rad_s.ln() - omega.ln())
                .abs()
                .total_cmp(&(b.frequency_rad_s.ln() - omega.ln()).abs())
        })
        .map_or(0.0, |point| point.phase_deg);
    let principal = value.arg().to_degrees();
    principal + 360.0 * ((nearest - principal) / 360.0).round()
}

/// The odd multiple of 180° nearest `phase_deg`.
fn nearest_half_turn(phase_deg: f64) -> f64 {
    180.0 * (2.0 * ((phase_deg - 180.0) / 360.0).round() + 1.0)
}

fn loop_gain_figure(
    name: &str,
    report: &LoopReport,
    gain: &[(f64, Complex<f64>)],
    loop_gain: &LoopGain,
    modes: Annotation,
) -> BodeFigure {
    let points = bode_points(gain);
    let margins = &report.channels[0].margins;
    let mut annotations = vec![];
    let mut reference = level(Panel::Magnitude, 0.0, "0 dB, −180°");
    let mut margin_marks = Vec::new();
    let mut phase_margin_legend = None;
    if let (Some(pm), Some(omega)) = (margins.phase_margin_deg, margins.crossover_frequency_rad_s) {
        let phase = phase_on_curve(&points, omega, loop_gain.at(omega));
        let critical = nearest_half_turn(phase);
        reference.marks.push(Mark::Level {
            panel: Panel::Phase,
            value: critical,
        });
        margin_marks.push(Mark::Span {
            panel: Panel::Phase,
            frequency_rad_s: omega,
            from: critical,
            to: phase,
        });
        phase_margin_legend = Some(format!("phase margin {pm:.1}° at {omega:.2} rad/s"));
    }
    let mut gain_margin_legend = None;
    if let (Some(gm), Some(omega)) = (margins.gain_margin_db, margins.gain_margin_frequency_rad_s) {
        let magnitude = 20.0 * loop_gain.at(omega).norm().log10();
        margin_marks.push(Mark::Span {
            panel: Panel::Magnitude,
            frequency_rad_s: omega,
            from: 0.0,
            to: magnitude,
        });
        gain_margin_legend = Some(format!("gain margin {gm:.2} dB at {omega:.2} rad/s"));
    }
    if reference.marks.len() == 1 {
        reference.legend = "0 dB".into();
    }
    annotations.push(reference);
    let legend = [phase_margin_legend, gain_margin_legend]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>();
    if !margin_marks.is_empty() {
        annotations.push(Annotation {
            legend: legend.join("; "),
            style: AnnotationStyle::Highlight,
            marks: margin_marks,
        });
    }
    if !modes.marks.is_empty() {
        annotations.push(modes);
    }
    BodeFigure {
        file_name: LOOP_GAIN_FILE.into(),
        title: format!("{name}: loop gain at the motor current"),
        magnitude_label: "|L| [dB]".into(),
        magnitude_range_db: None,
        phase_label: "∠L [°]".into(),
        curves: vec![BodeCurve {
            name: "L, loop broken at the current command [A/A]".into(),
            points,
        }],
        annotations,
    }
}

fn sensitivity_figure(
    name: &str,
    report: &LoopReport,
    sensitivity: &[(f64, Complex<f64>)],
    modes: Annotation,
) -> BodeFigure {
    let margins = &report.channels[0].margins;
    let (peak, omega) = (
        margins.sensitivity_peak,
        margins.sensitivity_peak_frequency_rad_s,
    );
    let peak_db = 20.0 * peak.log10();
    let mut annotations = vec![
        level(Panel::Magnitude, 0.0, "0 dB"),
        Annotation {
            legend: format!("peak |S| = {peak:.3} ({peak_db:.2} dB) at {omega:.2} rad/s"),
            style: AnnotationStyle::Highlight,
            marks: vec![Mark::Span {
                panel: Panel::Magnitude,
                frequency_rad_s: omega,
                from: 0.0,
                to: peak_db,
            }],
        },
    ];
    if !modes.marks.is_empty() {
        annotations.push(modes);
    }
    BodeFigure {
        file_name: SENSITIVITY_FILE.into(),
        title: format!("{name}: sensitivity at the motor current"),
        magnitude_label: "|S| [dB]".into(),
        magnitude_range_db: None,
        phase_label: "∠S [°]".into(),
        curves: vec![BodeCurve {
            name: "S = 1/(1 + L), current disturbance to current [A/A]".into(),
            points: bode_points(sensitivity),
        }],
        annotations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_legends_spell_the_estimate_out() {
        assert_eq!(legend_of_ratio("τ̂_reac/τ_1"), "τ_reac estimate / τ_1");
        assert_eq!(legend_of_ratio("θ̂_m3/θ_m3"), "θ_m3 estimate / θ_m3");
    }

    #[test]
    fn half_turns_are_odd_multiples_of_180_degrees() {
        assert_eq!(nearest_half_turn(-150.0), -180.0);
        assert_eq!(nearest_half_turn(-530.0), -540.0);
        assert_eq!(nearest_half_turn(170.0), 180.0);
    }
}

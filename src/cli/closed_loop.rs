//! The closed-loop section of `plantc inspect`: what the derivation's loop analysis found
//! (`docs/THEORY.md` §6.4), as JSON and as text.
//!
//! JSON: `closed_loop` is a list with one object per controller: `description`, `stable`,
//! `spectral_radius`, `poles` (each `z_real`, `z_imaginary`, `modulus`,
//! `natural_frequency_rad_s`, `damping`, `decay_rate`, `damped_frequency_rad_s`; a complex
//! pair listed once, slowest decay first; `null` for the infinite frequency of a pole at
//! `z = 0`), `channels` (per actuator input: `channel`, `gain_margin_db`,
//! `gain_margin_frequency_rad_s`, `gain_margin_direction`, `phase_margin_deg`,
//! `crossover_frequency_rad_s`, `sensitivity_peak`, `sensitivity_peak_frequency_rad_s`) and
//! `step` (`settling_time_2pct_s`, `overshoot_percent`, `final_value`, `horizon_s`, or null).
//!
//! `robustness` is a list with one object per controller analysed over the model's
//! uncertainty box (`docs/THEORY.md` §6.6): `parameters` (each `path`, `unit`, `nominal`,
//! `lower`, `upper`, SI), `vertices`, `interior_samples`, `seed`, `unstable_points`,
//! `stable_everywhere`, `points_below_thresholds`, `unstable_pole` (as in `poles`, or null)
//! and the worst cases `largest_spectral_radius`, `smallest_gain_margin_db`,
//! `smallest_phase_margin_deg`, `largest_sensitivity_peak` (margins over the stable points;
//! null when there are none), each `value` and `point` (`kind` `"vertex"` or `"interior"`,
//! `index`, `values` in the order of `parameters`).

use std::fmt::Write as _;

use plantc_codegen::loops::report::LoopReport;
use plantc_codegen::loops::robust::{RobustReport, WorstCase};
use serde_json::Value;

/// Poles printed in the text report (the slowest; `--json` lists all of them).
const TEXT_POLES: usize = 12;

/// The reports as the JSON value of `closed_loop`.
pub fn json(reports: &[&LoopReport]) -> Value {
    serde_json::to_value(reports).unwrap_or(Value::Null)
}

/// The reports as the JSON value of `robustness`.
pub fn robust_json(reports: &[&RobustReport]) -> Value {
    serde_json::to_value(reports).unwrap_or(Value::Null)
}

fn optional(value: Option<f64>, digits: usize, unit: &str) -> String {
    value.map_or_else(
        || "none".to_owned(),
        |value| format!("{value:.digits$}{unit}"),
    )
}

/// The text section for `reports`.
pub fn text(reports: &[&LoopReport], out: &mut String) {
    for report in reports {
        let _ = writeln!(out, "\nclosed loop: {}", report.description);
        let verdict = if report.stable { "stable" } else { "UNSTABLE" };
        let _ = writeln!(
            out,
            "  {verdict}, largest pole modulus {:.6}",
            report.spectral_radius
        );
        for channel in &report.channels {
            let margins = &channel.margins;
            let _ = writeln!(
                out,
                "  broken at the {}: gain margin {} (phase crossover {}), phase margin {} (crossover {}), sensitivity peak {:.3} at {:.3} rad/s",
                channel.channel,
                optional(margins.gain_margin_db, 2, " dB"),
                optional(margins.gain_margin_frequency_rad_s, 3, " rad/s"),
                optional(margins.phase_margin_deg, 1, "°"),
                optional(margins.crossover_frequency_rad_s, 3, " rad/s"),
                margins.sensitivity_peak,
                margins.sensitivity_peak_frequency_rad_s
            );
        }
        let shortfalls = report.shortfalls();
        if !shortfalls.is_empty() {
            let _ = writeln!(out, "  below the thresholds: {}", shortfalls.join(", "));
        }
        if let Some(step) = &report.step {
            let settling = step.settling_time_2pct_s.map_or_else(
                || format!("does not settle within {:.1} s", step.horizon_s),
                |time| format!("settles (2 %) in {time:.3} s"),
            );
            let _ = writeln!(
                out,
                "  unit reference step of the linear loop: {settling}, overshoot {:.1} %",
                step.overshoot_percent.max(0.0)
            );
        }
        let _ = writeln!(
            out,
            "  poles, slowest first ({} of {}):\n  {:>14} {:>10} {:>12} {:>10}",
            TEXT_POLES.min(report.poles.len()),
            report.poles.len(),
            "ω_n (rad/s)",
            "ζ",
            "|z|",
            "ω_d (rad/s)"
        );
        for pole in report.poles.iter().take(TEXT_POLES) {
            let _ = writeln!(
                out,
                "  {:>14.4} {:>10.4} {:>12.6} {:>10.3}",
                pole.natural_frequency_rad_s,
                pole.damping,
                pole.modulus,
                pole.damped_frequency_rad_s
            );
        }
    }
}

/// The text section for the loops over the uncertainty box, `robust`.
pub fn robust_text(robust: &[&RobustReport], out: &mut String) {
    for report in robust {
        let _ = writeln!(
            out,
            "\nclosed loop over the uncertainty box ({} vertices and {} interior points, seed {:#x}):",
            report.vertices, report.interior_samples, report.seed
        );
        let width = report
            .parameters
            .iter()
            .map(|range| range.path.len())
            .max()
            .unwrap_or(0);
        for range in &report.parameters {
            let _ = writeln!(
                out,
                "  {:<width$}  nominal {} {unit}, box [{}, {}] {unit}",
                range.path,
                significant(range.nominal),
                significant(range.lower),
                significant(range.upper),
                unit = range.unit
            );
        }
        let points = report.vertices + report.interior_samples;
        if report.stable_everywhere {
            let _ = writeln!(out, "  stable at all {points} plants");
        } else {
            let _ = writeln!(
                out,
                "  UNSTABLE at {} of {points} plants",
                report.unstable_points
            );
        }
        let line = |out: &mut String, what: &str, worst: Option<&WorstCase>, digits: usize| {
            if let Some(worst) = worst {
                let _ = writeln!(
                    out,
                    "  {what} {:.digits$} at {}",
                    worst.value,
                    report.describe_point(&worst.point)
                );
            }
        };
        line(
            out,
            "largest pole modulus",
            report.largest_spectral_radius.as_ref(),
            6,
        );
        line(
            out,
            "smallest gain margin (dB)",
            report.smallest_gain_margin_db.as_ref(),
            2,
        );
        line(
            out,
            "smallest phase margin (°)",
            report.smallest_phase_margin_deg.as_ref(),
            1,
        );
        line(
            out,
            "largest sensitivity peak",
            report.largest_sensitivity_peak.as_ref(),
            3,
        );
        let _ = writeln!(
            out,
            "  {} of the stable plants miss a margin threshold",
            report.points_below_thresholds
        );
    }
}

fn significant(value: f64) -> String {
    plantc_dsl::number::format_significant(value + 0.0, 6)
}

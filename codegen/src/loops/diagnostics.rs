//! The diagnostics a closed-loop analysis raises, located at the controller block.
//!
//! In: a [`LoopReport`] and the span of the controller it analyses. Out: an `E0600` error when
//! the nominal loop is unstable, otherwise one warning per threshold of [`super::report`] the
//! loop misses (`W0600` gain margin, `W0601` phase margin, `W0602` sensitivity peak); and for
//! the loop over an uncertainty box, `W0572` or `W0573` at the first uncertainty.

use plantc_dsl::{Diagnostic, Span, codes};

use super::poles::Pole;
use super::report::{
    GAIN_MARGIN_WARNING_DB, LoopReport, PHASE_MARGIN_WARNING_DEG, SENSITIVITY_PEAK_WARNING,
};
use super::robust::RobustReport;

/// `"a 18.786 rad/s oscillation growing at 6.626 1/s (…)"`, a sign alternation at the Nyquist
/// frequency (negative real `z`) or a real mode.
pub fn describe_pole(pole: &Pole) -> String {
    let z = if pole.z_imaginary > 0.0 {
        format!("z = {:.4} ± {:.4}i", pole.z_real, pole.z_imaginary)
    } else {
        format!("z = {:.4}", pole.z_real)
    };
    let growth = if pole.decay_rate < 0.0 {
        format!("growing at {:.3} 1/s", -pole.decay_rate)
    } else {
        format!("decaying at {:.3} 1/s", pole.decay_rate)
    };
    if pole.z_imaginary == 0.0 && pole.z_real < 0.0 {
        format!(
            "a mode alternating in sign every sample (the Nyquist frequency {:.3} rad/s) {growth} ({z}, |z| = {:.6})",
            pole.damped_frequency_rad_s, pole.modulus
        )
    } else if pole.damped_frequency_rad_s > 0.0 {
        format!(
            "a {:.3} rad/s oscillation {growth} (damping {:.3}; {z}, |z| = {:.6})",
            pole.damped_frequency_rad_s, pole.damping, pole.modulus
        )
    } else {
        format!("a real mode {growth} ({z}, |z| = {:.6})", pole.modulus)
    }
}

/// The diagnostics of `report` for the controller at `span`; `controller` names it in prose
/// (`the PID`, `the acceleration controller`) and `gains` says what to change.
pub fn loop_diagnostics(
    report: &LoopReport,
    span: Span,
    controller: &str,
    gains: &str,
) -> Vec<Diagnostic> {
    if let Some(pole) = report.unstable_pole() {
        let unstable = report
            .poles
            .iter()
            .filter(|pole| pole.modulus >= super::report::UNSTABLE_MODULUS)
            .count();
        return vec![
            Diagnostic::error(
                codes::UNSTABLE_LOOP,
                format!(
                    "{controller}'s nominal closed loop is unstable: {}",
                    describe_pole(pole)
                ),
                span,
            )
            .with_label("this controller does not stabilise the plant")
            .with_note(format!(
                "{unstable} pole{} on or outside the unit circle; the loop analysed: {}",
                if unstable == 1 { "" } else { "s" },
                report.description
            ))
            .with_help(format!(
                "change {gains}; `plantc inspect` lists the loop's poles and margins"
            )),
        ];
    }
    let mut out = Vec::new();
    let channel = |pick: &dyn Fn(&super::margins::Margins) -> Option<f64>, worst_is_low: bool| {
        report
            .channels
            .iter()
            .filter_map(|channel| pick(&channel.margins).map(|value| (value, channel)))
            .min_by(|a, b| {
                if worst_is_low {
                    a.0.total_cmp(&b.0)
                } else {
                    b.0.total_cmp(&a.0)
                }
            })
    };
    if let Some((margin, at)) = channel(&|margins| margins.gain_margin_db, true)
        .filter(|(margin, _)| *margin < GAIN_MARGIN_WARNING_DB)
    {
        let direction = match at.margins.gain_margin_direction {
            Some(super::margins::GainDirection::Decrease) => "a loop gain lower by",
            _ => "a loop gain higher by",
        };
        out.push(
            Diagnostic::warning(
                codes::LOW_GAIN_MARGIN,
                format!(
                    "{controller}'s gain margin is {margin:.2} dB at the {}: {direction} a factor {:.3} makes it unstable",
                    at.channel,
                    10f64.powf(margin / 20.0)
                ),
                span,
            )
            .with_label("small gain margin")
            .with_note(format!(
                "the phase crosses ±180° at {:.2} rad/s; plantc warns below {GAIN_MARGIN_WARNING_DB} dB",
                at.margins.gain_margin_frequency_rad_s.unwrap_or(f64::NAN)
            ))
            .with_help(format!("change {gains}; `plantc inspect` prints the margins")),
        );
    }
    if let Some((margin, at)) = channel(&|margins| margins.phase_margin_deg, true)
        .filter(|(margin, _)| *margin < PHASE_MARGIN_WARNING_DEG)
    {
        out.push(
            Diagnostic::warning(
                codes::LOW_PHASE_MARGIN,
                format!(
                    "{controller}'s phase margin is {margin:.1}° at the {} (crossover {:.2} rad/s)",
                    at.channel,
                    at.margins.crossover_frequency_rad_s.unwrap_or(f64::NAN)
                ),
                span,
            )
            .with_label("small phase margin")
            .with_note(format!(
                "a delay of {:.2} ms at the crossover makes the loop unstable; plantc warns below {PHASE_MARGIN_WARNING_DEG}°",
                1e3 * margin.to_radians() / at.margins.crossover_frequency_rad_s.unwrap_or(f64::NAN)
            ))
            .with_help(format!("change {gains}; `plantc inspect` prints the margins")),
        );
    }
    if let Some((peak, at)) = channel(&|margins| Some(margins.sensitivity_peak), false)
        .filter(|(peak, _)| *peak > SENSITIVITY_PEAK_WARNING)
    {
        out.push(
            Diagnostic::warning(
                codes::HIGH_SENSITIVITY_PEAK,
                format!(
                    "{controller}'s sensitivity peaks at {peak:.2} at {:.2} rad/s (the {})",
                    at.margins.sensitivity_peak_frequency_rad_s, at.channel
                ),
                span,
            )
            .with_label("disturbances near this frequency are amplified")
            .with_note(format!(
                "the loop's Nyquist curve passes within {:.3} of −1; plantc warns above {SENSITIVITY_PEAK_WARNING}",
                1.0 / peak
            ))
            .with_help(format!("change {gains}; `plantc inspect` prints the margins")),
        );
    }
    out
}

/// The warnings of the loop over an uncertainty box (see [`super::robust`]), located at `span`
/// (the first uncertainty): `W0572` when some point of the box is unstable, naming the one
/// with the largest pole modulus, otherwise `W0573` when some point misses a threshold of
/// [`super::report`], naming the worst point of each threshold missed.
pub fn robust_diagnostics(
    robust: &RobustReport,
    span: Span,
    controller: &str,
    gains: &str,
) -> Vec<Diagnostic> {
    let points = robust.vertices + robust.interior_samples;
    let help = format!(
        "change {gains} so that the loop holds over the box, or narrow the box; `plantc inspect` prints the worst cases"
    );
    if let (true, Some(worst)) = (robust.unstable_points > 0, &robust.largest_spectral_radius) {
        let mut diagnostic = Diagnostic::warning(
            codes::ROBUST_UNSTABLE,
            format!(
                "{controller}'s loop is unstable at {} of {points} plants of the uncertainty box; the worst is {}",
                robust.unstable_points,
                robust.describe_point(&worst.point)
            ),
            span,
        )
        .with_label("the uncertainty box starts here");
        if let Some(pole) = &robust.unstable_pole {
            diagnostic =
                diagnostic.with_note(format!("there the loop has {}", describe_pole(pole)));
        }
        return vec![
            diagnostic
                .with_note(
                    "the generated code uses the nominal values; the box only says how far the real plant may be from them",
                )
                .with_help(help),
        ];
    }
    let mut misses = Vec::new();
    if let Some(worst) = robust
        .smallest_gain_margin_db
        .as_ref()
        .filter(|worst| worst.value < GAIN_MARGIN_WARNING_DB)
    {
        misses.push((
            format!(
                "gain margin {:.2} dB (below {GAIN_MARGIN_WARNING_DB} dB)",
                worst.value
            ),
            worst,
        ));
    }
    if let Some(worst) = robust
        .smallest_phase_margin_deg
        .as_ref()
        .filter(|worst| worst.value < PHASE_MARGIN_WARNING_DEG)
    {
        misses.push((
            format!(
                "phase margin {:.1}° (below {PHASE_MARGIN_WARNING_DEG}°)",
                worst.value
            ),
            worst,
        ));
    }
    if let Some(worst) = robust
        .largest_sensitivity_peak
        .as_ref()
        .filter(|worst| worst.value > SENSITIVITY_PEAK_WARNING)
    {
        misses.push((
            format!(
                "sensitivity peak {:.2} (above {SENSITIVITY_PEAK_WARNING})",
                worst.value
            ),
            worst,
        ));
    }
    if misses.is_empty() {
        return Vec::new();
    }
    let list: Vec<&str> = misses.iter().map(|(what, _)| what.as_str()).collect();
    let mut diagnostic = Diagnostic::warning(
        codes::ROBUST_MARGINS,
        format!(
            "{controller}'s loop is stable over the uncertainty box but misses the margin thresholds at {} of {points} plants: worst {}",
            robust.points_below_thresholds,
            list.join(", ")
        ),
        span,
    )
    .with_label("the uncertainty box starts here");
    for (what, worst) in &misses {
        diagnostic =
            diagnostic.with_note(format!("{what} at {}", robust.describe_point(&worst.point)));
    }
    vec![diagnostic.with_help(help)]
}

//! `rigid-motion`: the couplings' stiffness and damping from a rigid manoeuvre, by the
//! least squares of Khalil & Šabanović (eqs 18–20), twice — with the paper's own online
//! estimates and with offline ones — and each with and without the exact inertia-ratio
//! correction.
//!
//! # The paper's method
//! A manoeuvre slow enough not to excite the flexible modes (a step through a 1 rad/s
//! pre-filter) moves the chain as one body. Its rigid motion is the double integral of the
//! reaction torque, `Θ̂ = ∬ τ̂_reac / ΣJ` (eq 18, ΣJ the inertia of the masses), and eq 20 fits
//! `τ̂_reac = k (θ_m − Θ̂) + B (θ̇_m − Θ̂̇)` by least squares.
//! * *Online* (faithful): `τ̂_reac` from the reaction-torque observer the model declares
//!   (the runtime's implementation, on the logged current and the drive's velocity
//!   `motor_velocity`, or the backward difference of the logged angle when the log has none),
//!   `Θ̂` from the runtime's eq-18 integrator with zero initial conditions, `θ_m`, `θ̇_m` as
//!   logged.
//! * *Offline*: the rigid motion from the rotor's own equation, integrated exactly over the
//!   periods of the logged current from the log's start (the chain must be at rest there),
//!   `ΣJ Θ = k_t ∬i − J_m (θ_m − θ_m(0)) − ∬f(ω)`, so nothing is differentiated before it is
//!   integrated; then `ξ = F(θ_m − θ_m(0) − Θ)`, `η = ξ'` and
//!   `τ_reac = k_t F(i) − J_m F(θ_m)'' − F(f(ω))` through one zero-phase filter `F` at
//!   [`CUTOFF_OVER_LOWEST_MODE`] × the lowest flexible mode (`ω = F(θ_m)'`). The fit adds the
//!   integration constants `c₂ t + c₃` of eq 18 and a constant torque bias `b` (which
//!   integrates to `b t²/(2ΣJ)`) per log: regressors `(ξ, η, 1, t, t²)`. It uses the
//!   manoeuvre only: from the log's start until [`MANOEUVRE_ENERGY`] of the reaction torque's
//!   energy has passed (after it the deflection is gone while the integrated noise keeps
//!   growing).
//!
//! # Why the method is fragile, and its standard error
//! The spring's deflection is small (for three-inertia about 3 mrad a second into the
//! manoeuvre) and `Θ` integrates the current twice, so the current's measurement noise
//! becomes a random walk in the regressor (5 mA rms at 1 kHz: about 0.4 mrad after 1.5 s),
//! an error in the variable that the residuals do not show. Measured on four simulated
//! manoeuvres (16 384-count encoder, 5 mA current noise): the corrected stiffness of single
//! manoeuvres scatters by about ±5 % around a −2 % bias (noise-free). The method therefore
//! wants the manoeuvre repeated: with several logs every log gets its own integration
//! constants, the logs are fitted together, and the standard error is the larger of the
//! sandwich estimate and the spread of the single-log estimates over √(logs). With one log
//! the report says that its standard error leaves out the integrated current noise. The rotor
//! inertia enters `Θ` as `J_m θ_m / ΣJ`, as large as the deflection when `J_m` is 10 % off:
//! identify it by `free-run` first.
//!
//! # The inertia-ratio correction
//! `Θ` is the inertia-weighted centre of the masses, not the first mass. In quasi-static
//! motion at acceleration `a` coupling `c` carries `T_c a` (`T_c` the inertia beyond it) and
//! deflects by `T_c a / k_c`, so `θ_m − Θ = (a/ΣJ) Σ_c T_c²/k_c` while `τ_reac = ΣJ a`: the
//! least squares returns `k_paper = ΣJ² / Σ_c (T_c²/k_c)`, for uniform springs `k/γ` with
//! `γ = Σ_c T_c² / ΣJ²` (1.6138 for the paper's Table 1: 38 % low on perfect data). The same
//! holds for the damping in the deflection rates. Knowing the inertias, the correction is
//! exact: every coupling is scaled by `s = k_paper / k_paper(model)`, which for uniform
//! couplings is `k = γ k_paper`.
//!
//! `identified.plant` takes the offline corrected stiffness; the report gives all four. The
//! damping is fitted too (eq 20), but a rigid manoeuvre barely deflects the couplings at a
//! rate: when the model's damping would carry less than [`MIN_DAMPING_SHARE`] of the reaction
//! torque the fitted damping only absorbs what the quasi-static model misses, and it is
//! reported, not written.

use plantc_dsl::ir::{self, Plant};
use plantc_dsl::{Diagnostic, codes};
use plantc_runtime::chain::observers::{ReactionTorqueObserver, RigidMotionEstimator};
use plantc_runtime::friction::friction_torque;
use serde_json::{Value, json};

use crate::chain_motion::{ChainMotion, coupling_groups};
use crate::estimate::{Admissible, Estimate, judge_all};
use crate::log::Log;
use crate::regression::{FitError, LinearFit, least_squares, numerical_failure};
use crate::signal::{ZeroPhase, derivative, shift};
use crate::{Figure, Findings, Located, Request, columns};

/// Fewest samples a log needs.
pub const MIN_SAMPLES: usize = 2000;
/// Cutoff of the offline filter, in units of the model's lowest flexible mode (whose ringing
/// after the manoeuvre's start then reaches the fit halved, its harmonics far less).
pub const CUTOFF_OVER_LOWEST_MODE: f64 = 1.0;
/// Least share of the reaction torque the model's damping must carry for the damping to be
/// written (module docs).
pub const MIN_DAMPING_SHARE: f64 = 0.01;
/// Fraction of the reaction torque's energy the offline fit's window holds.
pub const MANOEUVRE_ENERGY: f64 = 0.99;

/// `ΣJ² / Σ_c (T_c² / x_c)` for coupling values `x` (stiffness or damping): what the paper's
/// least squares returns for a chain with these couplings.
pub fn paper_value(inertias: &[f64], values: &[f64]) -> f64 {
    let total: f64 = inertias.iter().sum();
    let compliance: f64 = (0..values.len())
        .map(|c| {
            let beyond: f64 = inertias[c..].iter().sum();
            beyond * beyond / values[c]
        })
        .sum();
    total * total / compliance
}

/// `γ = Σ_c T_c² / ΣJ²` of a chain with masses `inertias`.
pub fn inertia_ratio(inertias: &[f64]) -> f64 {
    let total: f64 = inertias.iter().sum();
    (0..inertias.len())
        .map(|c| inertias[c..].iter().sum::<f64>().powi(2))
        .sum::<f64>()
        / (total * total)
}

/// One method's result: the paper's `k`, `B` with standard errors and the fit.
struct MethodFit {
    stiffness: f64,
    stiffness_error: f64,
    damping: f64,
    damping_error: f64,
    fit: LinearFit,
}

fn fit_method(
    torque: &[f64],
    deflection: &[f64],
    rate: &[f64],
    extra: &[Vec<f64>],
) -> Result<MethodFit, FitError> {
    let mut columns = vec![deflection.to_vec(), rate.to_vec()];
    columns.extend(extra.iter().cloned());
    let fit = least_squares(&columns, torque)?;
    Ok(MethodFit {
        stiffness: fit.coefficients[0],
        stiffness_error: fit.standard_errors[0],
        damping: fit.coefficients[1],
        damping_error: fit.standard_errors[1],
        fit,
    })
}

/// The exact double integral from rest of a signal held constant over each period
/// (`period[k]` over `[t_k, t_{k+1})`): its value at every sample.
fn double_integral(period: &[f64], sample_time: f64) -> Vec<f64> {
    let mut position = vec![0.0; period.len()];
    let mut velocity = 0.0;
    for k in 1..period.len() {
        let u = period[k - 1];
        position[k] =
            position[k - 1] + sample_time * velocity + 0.5 * sample_time * sample_time * u;
        velocity += sample_time * u;
    }
    position
}

/// The offline signals of one log over its manoeuvre.
struct Offline {
    time: Vec<f64>,
    torque: Vec<f64>,
    deflection: Vec<f64>,
    rate: Vec<f64>,
    motor: Vec<f64>,
    rigid: Vec<f64>,
}

/// The offline signals of `log` (module docs).
fn offline_signals(log: &Log, chain: &ir::Chain, filter: &ZeroPhase, lag: f64) -> Offline {
    let actuator = &chain.actuator;
    let sample_time = log.sample_time;
    let total_inertia: f64 = chain.masses.iter().map(|mass| mass.inertia).sum();
    let motion = ChainMotion::from_rest(log, filter, actuator.torque_constant, lag);
    let friction: Vec<f64> = motion
        .velocity
        .iter()
        .map(|v| friction_torque(&actuator.friction, *v))
        .collect();
    let filtered_friction = filter.apply_from_rest(&friction);
    let reaction: Vec<f64> = (0..motion.time.len())
        .map(|k| {
            motion.motor_torque[k]
                - actuator.inertia * motion.acceleration[k]
                - filtered_friction[k]
        })
        .collect();
    // The rotor's equation, integrated over the periods: the current of period k is the
    // logged current `lag + ½` samples later.
    let angle = columns::channel(log, "motor_position");
    let period_current = shift(columns::channel(log, "current"), lag + 0.5);
    let drive: Vec<f64> = period_current
        .iter()
        .zip(&friction)
        .map(|(i, f)| actuator.torque_constant * i - f)
        .collect();
    let integral = double_integral(&drive, sample_time);
    let start = angle.first().copied().unwrap_or(0.0);
    let rigid: Vec<f64> = (0..angle.len())
        .map(|k| (integral[k] - actuator.inertia * (angle[k] - start)) / total_inertia)
        .collect();
    let relative: Vec<f64> = (0..angle.len())
        .map(|k| angle[k] - start - rigid[k])
        .collect();
    let deflection = filter.apply_from_rest(&relative);
    let rate = derivative(&deflection, sample_time);
    let range = manoeuvre(&reaction, filter.edge());
    let pick = |values: &[f64]| values[range.clone()].to_vec();
    Offline {
        time: pick(&motion.time),
        torque: pick(&reaction),
        deflection: pick(&deflection),
        rate: pick(&rate),
        motor: pick(&motion.position),
        rigid: range.clone().map(|k| start + rigid[k]).collect(),
    }
}

/// The joint fit of the logs' offline signals, each log with its own integration constants.
fn fit_offline(logs: &[&Offline]) -> Result<MethodFit, FitError> {
    let mut torque = Vec::new();
    let mut deflection = Vec::new();
    let mut rate = Vec::new();
    let total: usize = logs.iter().map(|log| log.time.len()).sum();
    let mut constants: Vec<Vec<f64>> = Vec::new();
    let mut offset = 0;
    for log in logs {
        torque.extend_from_slice(&log.torque);
        deflection.extend_from_slice(&log.deflection);
        rate.extend_from_slice(&log.rate);
        let start = log.time.first().copied().unwrap_or(0.0);
        for power in 0..3 {
            let mut column = vec![0.0; total];
            for (index, t) in log.time.iter().enumerate() {
                column[offset + index] = (t - start).powi(power);
            }
            constants.push(column);
        }
        offset += log.time.len();
    }
    fit_method(&torque, &deflection, &rate, &constants)
}

/// The paper's online signals of one log: `(τ̂, θ_m − Θ̂, θ̇_m − Θ̂̇, Θ̂)`.
type OnlineSignals = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// [`OnlineSignals`] of one log, from the runtime's observers as the paper runs them.
fn online_signals(
    log: &Log,
    observer: &ir::ReactionTorqueObserver,
    total_inertia: f64,
    model: &ir::Model,
) -> Option<OnlineSignals> {
    let sample_time = model.sample_time;
    let position = columns::channel(log, "motor_position");
    let current = columns::channel(log, "current");
    let velocity: Vec<f64> = match log.channel("motor_velocity") {
        Some(velocity) => velocity.to_vec(),
        None => (0..position.len())
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    (position[k] - position[k - 1]) / sample_time
                }
            })
            .collect(),
    };
    let mut rtob = ReactionTorqueObserver::new(observer, sample_time, model.discretization).ok()?;
    let mut rigid = RigidMotionEstimator::new(total_inertia, sample_time).ok()?;
    let mut torque = Vec::with_capacity(position.len());
    let mut deflection = Vec::with_capacity(position.len());
    let mut rate = Vec::with_capacity(position.len());
    let mut rigid_position = Vec::with_capacity(position.len());
    let mut rigid_velocity = 0.0;
    for k in 0..position.len() {
        let estimate = rtob.step(current[k], velocity[k]);
        let theta = rigid.step(estimate);
        torque.push(estimate);
        deflection.push(position[k] - theta);
        rate.push(velocity[k] - rigid_velocity);
        rigid_position.push(theta);
        // The eq-18 integrator's rate, held like its input.
        rigid_velocity += sample_time * estimate / total_inertia;
    }
    Some((torque, deflection, rate, rigid_position))
}

/// Runs the rigid-motion identification.
pub fn identify(request: &Request<'_>) -> Result<Findings, Vec<Located>> {
    let Plant::Chain(chain) = &request.model.plant else {
        return Err(vec![crate::not_applicable(
            request,
            "rigid-motion identifies a chain's couplings; this model is a manipulator",
            "for a manipulator use `--experiment constant-velocity`",
        )]);
    };
    let logs = columns::read_all(request, MIN_SAMPLES)?;
    let model = request.model;
    let sample_time = model.sample_time;
    let inertias: Vec<f64> = chain.masses.iter().map(|mass| mass.inertia).collect();
    let total_inertia: f64 = inertias.iter().sum();
    let gamma = inertia_ratio(&inertias);
    let lowest = plantc_runtime::scenario::chain_experiments::flexible_modes(chain)
        .first()
        .copied()
        .unwrap_or(10.0);
    let filter = ZeroPhase::new(CUTOFF_OVER_LOWEST_MODE * lowest, sample_time);
    let lag = request.options.current_lag;
    let offline_logs: Vec<Offline> = logs
        .iter()
        .map(|log| offline_signals(log, chain, &filter, lag))
        .collect();
    let not_identifiable = |error: FitError, method: &str| {
        let message = match error {
            FitError::Numerical(error) => {
                return vec![numerical_failure(0, logs[0].header_span, &error)];
            }
            FitError::TooFewSamples { samples, .. } => {
                format!("{samples} samples are too few for the {method} rigid-motion fit")
            }
            FitError::RankDeficient {
                condition_number, ..
            } => format!(
                "the {method} rigid-motion fit is rank deficient (condition number {condition_number:.3e}): the log holds no rigid manoeuvre"
            ),
        };
        vec![Located::log(
            0,
            Diagnostic::error(codes::NOT_IDENTIFIABLE, message, logs[0].header_span)
                .with_label("in this log")
                .with_help("run the rigid-motion manoeuvre from rest: a position step through a 1 rad/s pre-filter (docs/IDENTIFICATION.md)"),
        )]
    };
    let all: Vec<&Offline> = offline_logs.iter().collect();
    let mut offline = fit_offline(&all).map_err(|error| not_identifiable(error, "offline"))?;
    // With several manoeuvres, their spread bounds the standard error from below.
    let singles: Vec<f64> = offline_logs
        .iter()
        .filter_map(|log| fit_offline(&[log]).ok().map(|fit| fit.stiffness))
        .collect();
    let between = (singles.len() >= 2).then(|| {
        let mean = crate::signal::mean(&singles);
        let variance =
            singles.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / (singles.len() - 1) as f64;
        (variance / singles.len() as f64).sqrt()
    });
    if let Some(between) = between {
        let scale = between / offline.stiffness_error.max(f64::MIN_POSITIVE);
        if scale > 1.0 {
            offline.stiffness_error *= scale;
            offline.damping_error *= scale;
        }
    }
    // The paper's online estimates.
    let online = match &chain.observers.reaction_torque {
        Some(observer) => {
            let mut signals = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for log in &logs {
                if let Some((t, d, r, theta)) = online_signals(log, observer, total_inertia, model)
                {
                    signals.0.extend(t);
                    signals.1.extend(d);
                    signals.2.extend(r);
                    signals.3.extend(theta);
                }
            }
            fit_method(&signals.0, &signals.1, &signals.2, &[])
                .ok()
                .map(|fit| (fit, signals.3))
        }
        None => None,
    };
    // The correction: scale every coupling by the ratio of the paper's values.
    let stiffness_prior: Vec<f64> = chain.couplings.iter().map(|c| c.stiffness).collect();
    let damping_prior: Vec<f64> = chain.couplings.iter().map(|c| c.damping).collect();
    let paper_stiffness_prior = paper_value(&inertias, &stiffness_prior);
    let uniform_damping = damping_prior.iter().any(|b| *b <= 0.0);
    let paper_damping_prior = if uniform_damping {
        f64::NAN
    } else {
        paper_value(&inertias, &damping_prior)
    };
    let correct_stiffness = |paper: f64| paper / paper_stiffness_prior;
    // Without a prior damping the couplings are taken alike: B = γ B_paper; else every
    // coupling's damping is scaled like the stiffness.
    let damping_factor = if uniform_damping {
        gamma
    } else {
        1.0 / paper_damping_prior
    };
    let describe = |method: &MethodFit| -> Value {
        let stiffness_scale = correct_stiffness(method.stiffness);
        json!({
            "stiffness_paper_n_m_per_rad": method.stiffness,
            "stiffness_paper_standard_error": method.stiffness_error,
            "damping_paper_n_m_s_per_rad": method.damping,
            "damping_paper_standard_error": method.damping_error,
            "stiffness_scale_corrected": stiffness_scale,
            "residual_rms_nm": method.fit.residual_rms,
            "target_rms_nm": method.fit.target_rms,
            "condition_number": method.fit.condition_number,
            "samples": method.fit.residuals.len(),
        })
    };
    let method_name =
        "rigid-motion (Khalil & Šabanović eqs 18-20, offline estimates, inertia-ratio corrected)";
    let stiffness_scale = correct_stiffness(offline.stiffness);
    let stiffness_scale_error = offline.stiffness_error / paper_stiffness_prior;
    let mut estimates = Vec::new();
    for group in coupling_groups(request, chain) {
        let prior = &chain.couplings[group.couplings[0]];
        estimates.push(Estimate::new(
            group.stiffness_paths.clone(),
            prior.stiffness,
            stiffness_scale * prior.stiffness,
            stiffness_scale_error * prior.stiffness,
            "N*m/rad",
            method_name,
            Admissible::Positive,
        ));
        let damping_weight = if uniform_damping { 1.0 } else { prior.damping };
        estimates.push(Estimate::new(
            group.damping_paths.clone(),
            prior.damping,
            offline.damping * damping_factor * damping_weight,
            offline.damping_error * damping_factor * damping_weight,
            "N*m*s/rad",
            method_name,
            Admissible::NonNegative,
        ));
    }
    let mut warnings = judge_all(
        &mut estimates,
        request.options.max_relative_error,
        request.source_map,
    );
    // The damping's share of the torque, with the model's damping and the measured rates.
    let rate_rms = crate::signal::rms(
        &offline_logs
            .iter()
            .flat_map(|log| log.rate.iter().copied())
            .collect::<Vec<_>>(),
    );
    let damping_share = damping_prior.iter().copied().fold(0.0, f64::max) * rate_rms
        / offline.fit.target_rms.max(f64::MIN_POSITIVE);
    if damping_share < MIN_DAMPING_SHARE {
        for estimate in estimates.iter_mut().filter(|e| e.unit == "N*m*s/rad") {
            if estimate.applied {
                estimate.applied = false;
                warnings.push(Located::model(
                    Diagnostic::warning(
                        codes::NOT_IDENTIFIED,
                        format!(
                            "`{}` is not identified by a rigid manoeuvre: with the model's damping its torque is {:.1e} of the reaction torque",
                            estimate.path(),
                            damping_share
                        ),
                        request.source_map.locate(estimate.path()),
                    )
                    .with_label("the model's value is kept")
                    .with_help("identify the damping with `--experiment excitation`"),
                ));
            }
            estimate.note = Some(format!(
                "kept at the model's value: a rigid manoeuvre barely deflects the couplings at a rate (the model's damping carries {damping_share:.1e} of the torque), so the fitted damping only absorbs what the quasi-static model misses"
            ));
        }
    }
    let offline_details = describe(&offline);
    let online_details = online
        .as_ref()
        .map_or(Value::Null, |(fit, _)| describe(fit));
    let bias = 1.0 / gamma - 1.0;
    let details = json!({
        "inertia_ratio_gamma": gamma,
        "paper_bias_on_uniform_couplings": bias,
        "total_mass_inertia_kg_m2": total_inertia,
        "filter_cutoff_rad_s": filter.cutoff,
        "offline": offline_details,
        "offline_single_log_stiffness_paper": singles,
        "online": online_details,
        "online_observer": if chain.observers.reaction_torque.is_some() { "the model's reaction-torque observer (runtime implementation) on the logged current and velocity" } else { "none: the model declares no reaction-torque observer" },
    });
    let mut notes = vec![format!(
        "inertia ratio γ = {:.4}: the paper's least squares returns k/γ on uniform couplings ({:+.1} %)",
        gamma,
        100.0 * bias
    )];
    let line = |label: &str, method: &MethodFit| {
        format!(
            "{label}: paper's k = {} N*m/rad, corrected {} N*m/rad; paper's B = {} N*m*s/rad",
            plantc_dsl::number::format_significant(method.stiffness, 5),
            plantc_dsl::number::format_significant(
                correct_stiffness(method.stiffness) * stiffness_prior[0],
                5
            ),
            plantc_dsl::number::format_significant(method.damping, 4),
        )
    };
    notes.push(line("offline", &offline));
    match &online {
        Some((fit, _)) => notes.push(line("online (the paper's own estimates)", fit)),
        None => {
            notes.push("online: not run, the model declares no reaction-torque observer".into())
        }
    }
    // Figures of the first log: the rigid motion (Khalil & Šabanović Fig. 10) and the
    // torque reconstruction (their Fig. 11).
    let first = &offline_logs[0];
    let mut rigid_columns = vec![
        ("theta_motor".into(), "rad", first.motor.clone()),
        ("theta_rigid_offline".into(), "rad", first.rigid.clone()),
    ];
    if let Some((_, theta)) = &online {
        let start = logs[0].len().min(2);
        rigid_columns.push((
            "theta_rigid_online".into(),
            "rad",
            theta[start..(start + first.time.len()).min(theta.len())].to_vec(),
        ));
    }
    let reconstructed: Vec<f64> = first
        .torque
        .iter()
        .zip(&offline.fit.residuals)
        .map(|(t, r)| t - r)
        .collect();
    let figures = vec![
        Figure::time_series(
            "rigid_motion.png",
            "Rigid motion: rotor angle and the rigid-motion estimates",
            "angle [rad]",
            &first.time,
            rigid_columns,
        ),
        Figure::time_series(
            "reaction_torque.png",
            "Reaction torque: offline estimate vs reconstruction from the fitted k, B",
            "torque [N*m]",
            &first.time,
            vec![
                ("tau_reac_offline".into(), "N*m", first.torque.clone()),
                ("tau_reac_reconstructed".into(), "N*m", reconstructed),
            ],
        ),
    ];
    if between.is_none() {
        notes.push("one manoeuvre: its standard error leaves out the current noise integrated into the rigid motion; repeat the manoeuvre (four logs or more)".into());
    }
    Ok(Findings {
        estimates,
        details,
        warnings,
        figures,
        notes,
        logs: crate::report::log_summaries(request, &logs),
    })
}

/// The samples the offline fit uses: from the start of the log (which must start at rest)
/// until [`MANOEUVRE_ENERGY`] of the reaction torque's energy has passed, at least
/// `edge` samples from the log's end. After the manoeuvre the deflection is gone while the
/// double integral's noise keeps growing (like `t^{3/2}`), so the quiet tail would only add
/// errors in the regressor.
fn manoeuvre(reaction: &[f64], edge: usize) -> std::ops::Range<usize> {
    let total: f64 = reaction.iter().map(|t| t * t).sum();
    let mut cumulative = 0.0;
    let mut end = reaction.len();
    for (index, torque) in reaction.iter().enumerate() {
        cumulative += torque * torque;
        if cumulative >= MANOEUVRE_ENERGY * total {
            end = index + 1;
            break;
        }
    }
    let last = reaction.len().saturating_sub(edge);
    2.min(last)..end.max(reaction.len() / 10).min(last)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inertia_ratio_of_the_papers_table_1() {
        // J_1 = J_2 = 5152.99 g cm², J_3 = 6192.707 g cm² (Khalil & Šabanović, Table 1).
        let inertias = [5152.99e-7, 5152.99e-7, 6192.707e-7];
        assert!((inertia_ratio(&inertias) - 1.6138).abs() < 1e-4);
        let k = 1.458;
        assert!((paper_value(&inertias, &[k, k, k]) * inertia_ratio(&inertias) - k).abs() < 1e-12);
    }
}

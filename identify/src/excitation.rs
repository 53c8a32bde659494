//! `excitation`: the couplings' stiffness and damping by an output-error fit.
//!
//! # The fit
//! Drive the model of the masses ([`crate::mass_response`]) with the measured rotor angle
//! `F(θ_m)` and compare its reaction torque with the one measured at the rotor,
//!
//! ```text
//! τ_meas = k_t F(i) − J_m F(θ_m)'' − F(f(F(θ_m)'))        (k_t, J_m, f: the model's)
//! r(p) = τ_meas − τ_1(p; F(θ_m)) − Σ_j x₀ⱼ y_free,j(p) − ΔJ F(θ_m)'' − c
//! ```
//!
//! with `F` one zero-phase filter (the model is linear, so driving it with `F(θ_m)` equals
//! filtering its output) at [`CUTOFF_OVER_MODES`] × the highest flexible mode of the model.
//! The unknowns `p` are `log k` and `log B` of every coupling group — one pair for `coupling
//! uniform`, one per coupling when the model gives them per pair (the groups are the distinct
//! spans of the source map). For every trial `p` the linear nuisance parameters — the masses'
//! initial state `x₀` of each log (so a log need not start at rest), a correction `ΔJ` of the
//! rotor inertia and a torque offset `c` per log — are eliminated by least squares (variable
//! projection), and Levenberg–Marquardt minimises `‖r(p)‖²` with the Jacobian of `r` by central
//! differences. The lightly damped modes make the cost rugged in stiffness: the search starts
//! from the best common stiffness scale on a grid from ½ to 2 × the model's over the first
//! [`GRID_WINDOW`] of data.
//!
//! # Standard errors
//! Two parts, added in quadrature:
//! * the residuals' part, the sandwich estimate of [`crate::regression::sandwich`] with the
//!   Jacobian of the projected residual (Golub–Pereyra), which accounts for correlated
//!   residuals;
//! * the position noise's part. The rotor angle is an *input* of the model, so its
//!   measurement error (an encoder's quantisation, variance `q²/12`) moves the estimate in a
//!   way residuals do not show (errors in variables). When the logged angle is quantised
//!   ([`crate::signal::quantum`]) the fit is repeated [`NOISE_REPLICATES`] times on the angle
//!   plus independent uniform noise of the same variance (simulation–extrapolation): the mean
//!   change `Δ` estimates the bias the existing noise causes and is subtracted, their spread is
//!   the noise's standard error, and the correction's own uncertainty (spread/√R) is added.
//!   Measured on a 120 s three-inertia excitation with a 16 384-count encoder: damping +0.85 %
//!   before the correction, +0.15 % after, standard error 0.4 %.
//!
//! `k = e^{log k}`: `σ_k = k σ_{log k}`.
//!
//! # Identifiability of damping
//! The damping of modes with `ζ ≈ 1e-3` shows only in how sharply they resonate and how
//! slowly they ring; its standard error falls like `1/√T` with the experiment's length `T`.
//! A parameter whose standard error exceeds [`crate::Options::max_relative_error`] is
//! reported and not written.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{self, Plant};
use plantc_dsl::{Diagnostic, codes};
use plantc_runtime::friction::friction_torque;
use serde_json::json;

use crate::chain_motion::{ChainMotion, Group, coupling_groups};
use crate::estimate::{Admissible, Estimate, judge_all};
use crate::log::Log;
use crate::mass_response::MassResponse;
use crate::regression::{RANK_CONDITION, conditioning, numerical_failure, sandwich};
use crate::signal::{ZeroPhase, quantum};
use crate::{Figure, Findings, Located, Request, columns};

/// Fewest samples a log needs.
pub const MIN_SAMPLES: usize = 5000;
/// Cutoff of the zero-phase filter, in units of the model's highest flexible mode.
pub const CUTOFF_OVER_MODES: f64 = 2.5;
/// Data used by the grid search of the stiffness scale, s.
pub const GRID_WINDOW: f64 = 20.0;
/// Points of the grid, log-spaced from ½ to 2.
pub const GRID_POINTS: usize = 141;
/// Most Levenberg–Marquardt iterations of the main fit.
pub const MAX_ITERATIONS: usize = 60;
/// Most iterations of a noise replicate (started at the main fit's optimum).
pub const REPLICATE_ITERATIONS: usize = 8;
/// Step of the finite-difference Jacobian in log parameters.
pub const JACOBIAN_STEP: f64 = 1e-5;
/// Fits repeated with added position noise (module docs).
pub const NOISE_REPLICATES: usize = 4;

/// The filtered signals of the logs: what the fit compares.
#[derive(Clone)]
struct Data {
    /// Per log: (filtered angle, acceleration, measured torque) over the whole log.
    logs: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// Per log: the samples that enter the cost.
    windows: Vec<std::ops::Range<usize>>,
    inertias: Vec<f64>,
    sample_time: f64,
}

impl Data {
    /// The data of logged `(time, angle, current)` per log.
    fn new(
        logs: &[(Vec<f64>, Vec<f64>, Vec<f64>)],
        chain: &ir::Chain,
        filter: &ZeroPhase,
        sample_time: f64,
        lag: f64,
    ) -> Self {
        let actuator = &chain.actuator;
        let mut data = Data {
            logs: Vec::new(),
            windows: Vec::new(),
            inertias: chain.masses.iter().map(|mass| mass.inertia).collect(),
            sample_time,
        };
        for (time, angle, current) in logs {
            let motion = ChainMotion::from_signals(
                time,
                angle,
                current,
                sample_time,
                filter,
                actuator.torque_constant,
                lag,
            );
            let friction = filter.apply(
                &motion
                    .velocity
                    .iter()
                    .map(|v| friction_torque(&actuator.friction, *v))
                    .collect::<Vec<_>>(),
            );
            let torque: Vec<f64> = (0..motion.time.len())
                .map(|k| {
                    motion.motor_torque[k] - actuator.inertia * motion.acceleration[k] - friction[k]
                })
                .collect();
            data.windows.push(motion.interior());
            data.logs
                .push((motion.position, motion.acceleration, torque));
        }
        data
    }

    /// The same data cut to the first `samples` of every window.
    fn head(&self, samples: usize) -> Data {
        Data {
            windows: self
                .windows
                .iter()
                .map(|window| window.start..window.end.min(window.start + samples))
                .collect(),
            ..self.clone()
        }
    }
}

/// The problem: data, groups and the number of couplings.
struct Problem<'a> {
    data: &'a Data,
    groups: &'a [Group],
    couplings: usize,
}

impl Problem<'_> {
    /// The projected residual at `p` (log k per group, then log B per group) and the
    /// nuisance parameters (per log: x₀ and the offset; then ΔJ).
    fn residual(&self, p: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let data = self.data;
        let mut stiffness = vec![0.0; self.couplings];
        let mut damping = vec![0.0; self.couplings];
        for (index, group) in self.groups.iter().enumerate() {
            for &coupling in &group.couplings {
                stiffness[coupling] = p[index].exp();
                damping[coupling] = p[self.groups.len() + index].exp();
            }
        }
        let Ok(model) = MassResponse::new(&data.inertias, &stiffness, &damping, data.sample_time)
        else {
            // Parameters whose discretisation fails (an overflowing exponential) are no
            // candidate: an infinite residual makes the search reject the step.
            let length = data.windows.iter().map(|window| window.len()).sum();
            return (vec![f64::INFINITY; length], Vec::new());
        };
        let states = 2 * data.inertias.len();
        let per_log = states + 1;
        let nuisance = data.logs.len() * per_log + 1;
        // Per log: the target and the nuisance columns over the window.
        let mut targets: Vec<Vec<f64>> = Vec::new();
        let mut bases: Vec<Vec<Vec<f64>>> = Vec::new();
        for ((position, _, torque), window) in data.logs.iter().zip(&data.windows) {
            let forced = model.forced(&position[..window.end], data.sample_time);
            let free = model.free(window.end);
            targets.push(window.clone().map(|k| torque[k] - forced[k]).collect());
            bases.push(
                free.into_iter()
                    .map(|column| column[window.clone()].to_vec())
                    .collect(),
            );
        }
        // Normal equations of the nuisance least squares, column-scaled.
        let column = |log: usize, j: usize, t: usize| -> f64 {
            let window = &data.windows[log];
            if j == nuisance - 1 {
                data.logs[log].1[window.start + t]
            } else if j / per_log != log {
                0.0
            } else if j % per_log == states {
                1.0
            } else {
                bases[log][j % per_log][t]
            }
        };
        let mut normal = DMatrix::<f64>::zeros(nuisance, nuisance);
        let mut rhs = DVector::<f64>::zeros(nuisance);
        let mut row = vec![0.0; nuisance];
        for (log, target) in targets.iter().enumerate() {
            let active: Vec<usize> = (log * per_log..(log + 1) * per_log)
                .chain([nuisance - 1])
                .collect();
            for (t, value) in target.iter().enumerate() {
                for &j in &active {
                    row[j] = column(log, j, t);
                }
                for &i in &active {
                    rhs[i] += row[i] * value;
                    for &j in &active {
                        normal[(i, j)] += row[i] * row[j];
                    }
                }
            }
        }
        let scale: Vec<f64> = (0..nuisance)
            .map(|i| {
                let d = normal[(i, i)].sqrt();
                if d > 0.0 { d } else { 1.0 }
            })
            .collect();
        let scaled = DMatrix::from_fn(nuisance, nuisance, |i, j| {
            normal[(i, j)] / (scale[i] * scale[j])
        });
        let scaled_rhs = DVector::from_fn(nuisance, |i, _| rhs[i] / scale[i]);
        // A decomposition that fails (a non-finite response) makes the candidate's residual
        // infinite, as a failed discretisation does.
        let Ok(solution) =
            plantc_dsl::numeric::svd(scaled, true, true).map(|svd| svd.solve(&scaled_rhs, 1e-13))
        else {
            let length = targets.iter().map(Vec::len).sum();
            return (vec![f64::INFINITY; length], Vec::new());
        };
        let solution = solution.unwrap_or_else(|_| DVector::zeros(nuisance));
        let values: Vec<f64> = (0..nuisance).map(|i| solution[i] / scale[i]).collect();
        let mut residuals = Vec::new();
        for (log, target) in targets.iter().enumerate() {
            for (t, value) in target.iter().enumerate() {
                let mut fitted = values[nuisance - 1] * column(log, nuisance - 1, t);
                for (j, value) in values
                    .iter()
                    .enumerate()
                    .take((log + 1) * per_log)
                    .skip(log * per_log)
                {
                    fitted += value * column(log, j, t);
                }
                residuals.push(value - fitted);
            }
        }
        (residuals, values)
    }

    fn cost(&self, p: &[f64]) -> f64 {
        self.residual(p).0.iter().map(|r| r * r).sum()
    }

    /// The Jacobian of the residual by central differences.
    fn jacobian(&self, p: &[f64]) -> DMatrix<f64> {
        let columns: Vec<Vec<f64>> = (0..p.len())
            .map(|i| {
                let mut up = p.to_vec();
                let mut down = p.to_vec();
                up[i] += JACOBIAN_STEP;
                down[i] -= JACOBIAN_STEP;
                let (r_up, _) = self.residual(&up);
                let (r_down, _) = self.residual(&down);
                r_up.iter()
                    .zip(&r_down)
                    .map(|(a, b)| (a - b) / (2.0 * JACOBIAN_STEP))
                    .collect()
            })
            .collect();
        DMatrix::from_fn(columns[0].len(), p.len(), |t, i| columns[i][t])
    }

    /// Levenberg–Marquardt from `start`; returns the optimum, iterations, whether it
    /// converged.
    fn minimise(
        &self,
        start: Vec<f64>,
        max_iterations: usize,
        report: &dyn Fn(f64),
    ) -> (Vec<f64>, usize, bool) {
        let parameters = start.len();
        let mut p = start;
        let (mut residuals, _) = self.residual(&p);
        let mut current: f64 = residuals.iter().map(|r| r * r).sum();
        let mut lambda = 1e-3;
        let mut iterations = 0usize;
        let mut converged = false;
        while iterations < max_iterations && !converged {
            iterations += 1;
            report(iterations as f64 / max_iterations as f64);
            let jacobian = self.jacobian(&p);
            let gradient = jacobian.transpose() * DVector::from_column_slice(&residuals);
            let normal = jacobian.transpose() * &jacobian;
            converged = true;
            for _ in 0..12 {
                let mut damped = normal.clone();
                for i in 0..parameters {
                    damped[(i, i)] += lambda * normal[(i, i)].max(1e-30);
                }
                let Some(step) = damped.lu().solve(&gradient) else {
                    lambda *= 10.0;
                    continue;
                };
                // r ≈ r₀ + J δ is least at δ = −(JᵀJ + λ diag)⁻¹ Jᵀ r₀.
                let trial: Vec<f64> = (0..parameters).map(|i| p[i] - step[i]).collect();
                let (trial_residuals, _) = self.residual(&trial);
                let trial_cost: f64 = trial_residuals.iter().map(|r| r * r).sum();
                if trial_cost < current {
                    let largest = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
                    let relative = (current - trial_cost) / current.max(f64::MIN_POSITIVE);
                    p = trial;
                    residuals = trial_residuals;
                    current = trial_cost;
                    lambda = (lambda / 3.0).max(1e-12);
                    converged = largest < 1e-7 || relative < 1e-12;
                    break;
                }
                lambda *= 10.0;
            }
        }
        (p, iterations, converged)
    }
}

/// Uniform noise in `[−q/2, q/2)` from a small deterministic generator (SplitMix64).
fn uniform_noise(length: usize, quantum: f64, seed: u64) -> Vec<f64> {
    let mut state = seed;
    (0..length)
        .map(|_| {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            ((z >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * quantum
        })
        .collect()
}

/// Runs the output-error identification.
pub fn identify(request: &Request<'_>) -> Result<Findings, Vec<Located>> {
    let Plant::Chain(chain) = &request.model.plant else {
        return Err(vec![crate::not_applicable(
            request,
            "excitation identifies a chain's couplings; this model is a manipulator",
            "for a manipulator use `--experiment constant-velocity`",
        )]);
    };
    let logs = columns::read_all(request, MIN_SAMPLES)?;
    let sample_time = request.model.sample_time;
    let highest = plantc_runtime::scenario::chain_experiments::flexible_modes(chain)
        .last()
        .copied()
        .unwrap_or(100.0);
    let filter = ZeroPhase::new(CUTOFF_OVER_MODES * highest, sample_time);
    let lag = request.options.current_lag;
    let raw: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = logs
        .iter()
        .map(|log: &Log| {
            (
                columns::channel(log, "time").to_vec(),
                columns::channel(log, "motor_position").to_vec(),
                columns::channel(log, "current").to_vec(),
            )
        })
        .collect();
    let data = Data::new(&raw, chain, &filter, sample_time, lag);
    let groups = coupling_groups(request, chain);
    let couplings = chain.couplings.len();
    let groups_count = groups.len();
    let prior: Vec<f64> = groups
        .iter()
        .map(|group| chain.couplings[group.couplings[0]].stiffness.ln())
        .chain(groups.iter().map(|group| {
            let coupling = &chain.couplings[group.couplings[0]];
            // A model without damping starts from a damping ratio of about 1e-3.
            let damping = if coupling.damping > 0.0 {
                coupling.damping
            } else {
                2e-3 * (coupling.stiffness * data.inertias[group.couplings[0]]).sqrt()
            };
            damping.ln()
        }))
        .collect();
    let report = |fraction: f64| {
        if let Some(progress) = request.progress {
            progress(fraction.clamp(0.0, 1.0));
        }
    };
    // Stage 1: the common stiffness scale on a grid, over the first GRID_WINDOW of data.
    let grid_data = data.head((GRID_WINDOW / sample_time) as usize);
    let grid = Problem {
        data: &grid_data,
        groups: &groups,
        couplings,
    };
    let mut best = (f64::INFINITY, 0.0);
    for point in 0..GRID_POINTS {
        let scale = 2.0f64.ln() * (2.0 * point as f64 / (GRID_POINTS - 1) as f64 - 1.0);
        let mut trial = prior.clone();
        for value in trial.iter_mut().take(groups_count) {
            *value += scale;
        }
        let value = grid.cost(&trial);
        if value < best.0 {
            best = (value, scale);
        }
        report(0.2 * point as f64 / GRID_POINTS as f64);
    }
    let mut start = prior.clone();
    for value in start.iter_mut().take(groups_count) {
        *value += best.1;
    }
    // Stage 2: Levenberg–Marquardt on every log parameter over all the data.
    let problem = Problem {
        data: &data,
        groups: &groups,
        couplings,
    };
    let (fitted, iterations, converged) =
        problem.minimise(start, MAX_ITERATIONS, &|f| report(0.2 + 0.4 * f));
    let (residuals, nuisance) = problem.residual(&fitted);
    if !fitted.iter().all(|value| value.is_finite()) || !residuals.iter().all(|r| r.is_finite()) {
        return Err(vec![Located::log(
            0,
            Diagnostic::error(
                codes::FIT_FAILED,
                "the output-error fit did not converge to finite parameters",
                logs[0].header_span,
            )
            .with_help("check that the log is an excitation of the chain: the rotor must move at the modes"),
        )]);
    }
    let jacobian = problem.jacobian(&fitted);
    let sensitivity: Vec<Vec<f64>> = (0..jacobian.ncols())
        .map(|column| jacobian.column(column).iter().copied().collect())
        .collect();
    let conditioning = conditioning(&sensitivity)
        .map_err(|error| vec![numerical_failure(0, logs[0].header_span, &error)])?;
    let silent = sensitivity
        .iter()
        .any(|column| column.iter().all(|v| *v == 0.0));
    if silent
        || conditioning.condition_number.is_nan()
        || conditioning.condition_number >= RANK_CONDITION
    {
        let names: Vec<String> = groups
            .iter()
            .map(|group| format!("`{}`", group.stiffness_paths[0]))
            .chain(
                groups
                    .iter()
                    .map(|group| format!("`{}`", group.damping_paths[0])),
            )
            .collect();
        let affected: Vec<String> = conditioning
            .affected()
            .into_iter()
            .filter_map(|index| names.get(index).cloned())
            .collect();
        let affected = if silent || affected.is_empty() {
            names
        } else {
            affected
        };
        return Err(vec![Located::log(
            0,
            Diagnostic::error(
                codes::NOT_IDENTIFIABLE,
                format!(
                    "the log does not determine {}: too little excitation",
                    affected.join(", ")
                ),
                logs[0].header_span,
            )
            .with_label("in this excitation log")
            .with_note(format!(
                "the fit's sensitivity has condition number {:.3e}",
                conditioning.condition_number
            ))
            .with_help("the rotor must move at the chain's modes: run the excitation multisine (docs/IDENTIFICATION.md)"),
        )]);
    }
    let (covariance, block_length, reliable) = sandwich(&jacobian, &residuals)
        .map_err(|error| vec![numerical_failure(0, logs[0].header_span, &error)])?;
    // Position noise: repeat the fit with as much noise again (module docs).
    let quanta: Vec<Option<f64>> = raw.iter().map(|(_, angle, _)| quantum(angle)).collect();
    let mut shifts: Vec<Vec<f64>> = Vec::new();
    if quanta.iter().all(Option::is_some) {
        for replicate in 0..NOISE_REPLICATES {
            let noisy: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = raw
                .iter()
                .zip(&quanta)
                .enumerate()
                .map(|(log, ((time, angle, current), step))| {
                    let noise = uniform_noise(
                        angle.len(),
                        step.unwrap_or(0.0),
                        0x5eed_0000 + (replicate * 97 + log) as u64,
                    );
                    let angle = angle.iter().zip(&noise).map(|(a, n)| a + n).collect();
                    (time.clone(), angle, current.clone())
                })
                .collect();
            let noisy_data = Data::new(&noisy, chain, &filter, sample_time, lag);
            let noisy_problem = Problem {
                data: &noisy_data,
                groups: &groups,
                couplings,
            };
            let base = 0.6 + 0.4 * replicate as f64 / NOISE_REPLICATES as f64;
            let (replicate_fit, _, _) =
                noisy_problem.minimise(fitted.clone(), REPLICATE_ITERATIONS, &|f| {
                    report(base + 0.4 * f / NOISE_REPLICATES as f64)
                });
            shifts.push(
                replicate_fit
                    .iter()
                    .zip(&fitted)
                    .map(|(a, b)| a - b)
                    .collect(),
            );
        }
    }
    let parameters = fitted.len();
    let replicates = shifts.len() as f64;
    let bias: Vec<f64> = (0..parameters)
        .map(|i| {
            if shifts.is_empty() {
                0.0
            } else {
                shifts.iter().map(|shift| shift[i]).sum::<f64>() / replicates
            }
        })
        .collect();
    let noise_spread: Vec<f64> = (0..parameters)
        .map(|i| {
            if shifts.len() < 2 {
                0.0
            } else {
                (shifts
                    .iter()
                    .map(|shift| (shift[i] - bias[i]).powi(2))
                    .sum::<f64>()
                    / (replicates - 1.0))
                    .sqrt()
            }
        })
        .collect();
    let corrected: Vec<f64> = (0..parameters).map(|i| fitted[i] - bias[i]).collect();
    let method = "excitation (output-error fit of the chain's response to the rotor's motion)";
    let mut estimates = Vec::new();
    let mut uncertainty = Vec::new();
    for (index, group) in groups.iter().enumerate() {
        let first = group.couplings[0];
        for (offset, paths, prior, unit, admissible) in [
            (
                index,
                &group.stiffness_paths,
                chain.couplings[first].stiffness,
                "N*m/rad",
                Admissible::Positive,
            ),
            (
                groups_count + index,
                &group.damping_paths,
                chain.couplings[first].damping,
                "N*m*s/rad",
                Admissible::NonNegative,
            ),
        ] {
            let residual_part = covariance[(offset, offset)].max(0.0).sqrt();
            let noise_part = noise_spread[offset] * (1.0 + 1.0 / replicates.max(1.0)).sqrt();
            let value = corrected[offset].exp();
            let standard_error = value * residual_part.hypot(noise_part);
            uncertainty.push(json!({
                "path": paths[0],
                "uncorrected": fitted[offset].exp(),
                "position_noise_correction_relative": -bias[offset],
                "standard_error_relative_residuals": residual_part,
                "standard_error_relative_position_noise": noise_part,
            }));
            estimates.push(Estimate::new(
                paths.clone(),
                prior,
                value,
                standard_error,
                unit,
                method,
                admissible,
            ));
        }
    }
    let warnings = judge_all(
        &mut estimates,
        request.options.max_relative_error,
        request.source_map,
    );
    let states = 2 * data.inertias.len();
    let delta_inertia = nuisance.last().copied().unwrap_or(0.0);
    // Measured against model torque, and a zoom into the middle of the first log.
    let first_window = data.windows[0].clone();
    let time = columns::channel(&logs[0], "time");
    let measured: Vec<f64> = data.logs[0].2[first_window.clone()].to_vec();
    let model_torque: Vec<f64> = measured
        .iter()
        .zip(&residuals)
        .map(|(m, r)| m - r)
        .collect();
    let window_time = &time[first_window];
    let zoom_length = ((2.0 / sample_time) as usize).min(window_time.len());
    let zoom_start = (window_time.len() - zoom_length) / 2;
    let zoom = zoom_start..zoom_start + zoom_length;
    let figures = vec![
        Figure::time_series(
            "reaction_torque.png",
            "Reaction torque: measured at the rotor vs identified model",
            "torque [N*m]",
            window_time,
            vec![
                ("tau_reac_measured".into(), "N*m", measured.clone()),
                ("tau_reac_model".into(), "N*m", model_torque.clone()),
            ],
        ),
        Figure::time_series(
            "reaction_torque_zoom.png",
            "Reaction torque, 2 s in the middle of the log: measured vs identified model",
            "torque [N*m]",
            &window_time[zoom.clone()],
            vec![
                (
                    "tau_reac_measured".into(),
                    "N*m",
                    measured[zoom.clone()].to_vec(),
                ),
                ("tau_reac_model".into(), "N*m", model_torque[zoom].to_vec()),
            ],
        ),
    ];
    let residual_rms = crate::signal::rms(&residuals);
    let measured_rms = crate::signal::rms(&measured);
    let details = json!({
        "samples": residuals.len(),
        "filter_cutoff_rad_s": filter.cutoff,
        "current_lag_samples": lag,
        "residual_rms_nm": residual_rms,
        "target_rms_nm": measured_rms,
        "iterations": iterations,
        "converged": converged,
        "grid_stiffness_scale": best.1.exp(),
        "standard_error_block_samples": block_length,
        "standard_errors_reliable": reliable,
        "coupling_groups": groups.iter().map(|group| group.stiffness_paths.clone()).collect::<Vec<_>>(),
        "rotor_inertia_correction_kg_m2": delta_inertia,
        "position_quantum_rad": quanta.first().copied().flatten(),
        "position_noise_replicates": shifts.len(),
        "uncertainty": uncertainty,
        "states": states,
    });
    let mut notes = vec![format!(
        "fit over {} samples in {iterations} iteration{}; residual {} N*m rms of {} N*m",
        residuals.len(),
        if iterations == 1 { "" } else { "s" },
        plantc_dsl::number::format_significant(residual_rms, 3),
        plantc_dsl::number::format_significant(measured_rms, 3)
    )];
    if shifts.is_empty() {
        notes.push("the logged rotor angle is not quantised (or not in whole counts): the standard errors leave out the effect of its measurement noise".into());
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

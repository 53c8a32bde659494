//! `free-run`: the rotor's inertia and friction from a run of the actuator with the chain
//! uncoupled (Khalil & Šabanović, eqs 10–12).
//!
//! # Model
//! Without load the rotor obeys `k_t i = J_m θ̈ + f(θ̇)`, with the IR's friction
//! `f(ω) = D ω + F_c r(ω/v_s) + T(ω)` (`r` the Coulomb ramp, `T` the friction table). The
//! paper writes it as the disturbance observer's output, `d̂ = Δk_t i − ΔJ θ̈ − D θ̇`, a
//! regression on the same three signals through the observer's filter; here every signal
//! passes through one zero-phase filter `F` instead ([`crate::chain_motion`]):
//!
//! ```text
//! k_t F(i) = J_m F(θ̈) + D F(θ̇) + F_c F(r(ω/v_s)) + Σ_j T_j F(φ_j(ω))
//! ```
//!
//! with `ω = F(θ)'` the zero-phase velocity and `φ_j` the interpolation weights of table row
//! `j` (the table is linear in its torques). Without a table, `J_m`, `D` and `F_c` are the
//! unknowns; with one, `J_m` and the torques of the rows the data visit (at least
//! [`MIN_ROW_SAMPLES`] samples with weight above ½), the others — and `D`, `F_c` — held at the
//! model's values and moved to the left-hand side.
//!
//! # The torque constant is held
//! In an ideal free run `k_t i = J θ̈ + D θ̇ + …` holds exactly, so `i` is a combination of
//! the other regressors: `k_t` and `J_m` are not separately identifiable, only their ratio.
//! Coulomb friction and noise hide the dependence, and a fit with `k_t` free looks fine while
//! its `k_t` and `J_m` are arbitrary along one direction. The fit therefore holds `k_t` at the
//! model's value (from a datasheet, or measured with a known inertia added), and the report
//! gives the condition number the regression would have with `k_t` free and that direction.

use plantc_dsl::ir::{self, Plant};
use plantc_dsl::{Diagnostic, codes};
use plantc_runtime::friction::{friction_torque, table_torque};
use plantc_runtime::plot::{XyFigure, XySeries, XyStyle};
use serde_json::json;

use crate::chain_motion::ChainMotion;
use crate::estimate::{Admissible, Estimate, judge_all};
use crate::regression::{FitError, conditioning, least_squares, numerical_failure};
use crate::signal::ZeroPhase;
use crate::{Figure, Findings, Located, Request, columns};

/// Cutoff of the zero-phase filter, rad/s.
pub const CUTOFF: f64 = 200.0;
/// Fewest samples a log needs.
pub const MIN_SAMPLES: usize = 2000;
/// Fewest samples near a table row for its torque to be fitted.
pub const MIN_ROW_SAMPLES: usize = 200;
/// Condition number above which holding `k_t` is reported as a warning.
pub const HELD_CONDITION_WARNING: f64 = 1e3;
/// Least share of the motor torque's RMS the inertia's torque (model inertia × the logged
/// acceleration) must carry for the inertia to be identified.
pub const MIN_INERTIA_SHARE: f64 = 1e-3;

/// The interpolation weight of table row `row` at `velocity` (held beyond the ends).
fn row_weight(table: &ir::FrictionTable, row: usize, velocity: f64) -> f64 {
    let mut unit = table.clone();
    unit.torque = (0..table.torque.len())
        .map(|j| if j == row { 1.0 } else { 0.0 })
        .collect();
    table_torque(&unit, velocity)
}

/// The Coulomb ramp `clamp(ω/v_s, −1, 1)`.
fn ramp(friction: &ir::Friction, velocity: f64) -> f64 {
    (velocity / friction.coulomb_smoothing_velocity).clamp(-1.0, 1.0)
}

/// Paths of an actuator value and of the reaction-torque observer's copy when it is written.
pub(crate) fn actuator_paths(request: &Request<'_>, actuator: &str, property: &str) -> Vec<String> {
    let mut paths = vec![format!("{actuator}.{property}")];
    let copy = format!("observer.reaction_torque.{property}");
    if request.source_map.get(&copy).is_some() {
        paths.push(copy);
    }
    paths
}

/// Runs the free-run identification.
pub fn identify(request: &Request<'_>) -> Result<Findings, Vec<Located>> {
    let Plant::Chain(chain) = &request.model.plant else {
        return Err(vec![crate::not_applicable(
            request,
            "free-run identifies a chain's actuator; this model is a manipulator",
            "for a manipulator use `--experiment constant-velocity`",
        )]);
    };
    let logs = columns::read_all(request, MIN_SAMPLES)?;
    let actuator = &chain.actuator;
    let friction = &actuator.friction;
    let torque_constant = actuator.torque_constant;
    let filter = ZeroPhase::new(CUTOFF, request.model.sample_time);
    let motions: Vec<ChainMotion> = logs
        .iter()
        .map(|log| ChainMotion::new(log, &filter, torque_constant, request.options.current_lag))
        .collect();
    let name = &actuator.name;
    // Which table rows the data visit (weight above ½ at enough interior samples).
    let fitted_rows: Vec<usize> = match &friction.table {
        None => Vec::new(),
        Some(table) => (0..table.velocity.len())
            .filter(|&row| {
                let support: usize = motions
                    .iter()
                    .map(|motion| {
                        motion.velocity[motion.interior()]
                            .iter()
                            .filter(|v| row_weight(table, row, **v) > 0.5)
                            .count()
                    })
                    .sum();
                support >= MIN_ROW_SAMPLES
            })
            .collect(),
    };
    // The estimates' descriptions, in regressor order: (paths, prior, unit, admissible).
    let mut described: Vec<(Vec<String>, f64, &'static str, Admissible)> = vec![(
        actuator_paths(request, name, "inertia"),
        actuator.inertia,
        "kg*m^2",
        Admissible::Positive,
    )];
    match &friction.table {
        None => {
            described.push((
                actuator_paths(request, name, "viscous"),
                friction.viscous,
                "N*m*s/rad",
                Admissible::NonNegative,
            ));
            described.push((
                actuator_paths(request, name, "coulomb"),
                friction.coulomb,
                "N*m",
                Admissible::NonNegative,
            ));
        }
        Some(table) => {
            for &row in &fitted_rows {
                let mut paths = vec![format!("{name}.friction_table.{row}.torque")];
                let copy = format!("observer.reaction_torque.friction_table.{row}.torque");
                if request.source_map.get(&copy).is_some() {
                    paths.push(copy);
                }
                described.push((paths, table.torque[row], "N*m", Admissible::Any));
            }
        }
    }
    // Every log's regressors and target, each filtered once by F, then their interiors
    // concatenated.
    let mut regressors: Vec<Vec<f64>> = vec![Vec::new(); described.len()];
    let mut target = Vec::new();
    let (mut time, mut velocity, mut acceleration, mut torque, mut current_column) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for motion in &motions {
        let filtered = |values: Vec<f64>| filter.apply(&values);
        let ramp_column = filtered(motion.velocity.iter().map(|v| ramp(friction, *v)).collect());
        let mut columns = vec![motion.acceleration.clone()];
        let mut held = vec![0.0; motion.time.len()];
        match &friction.table {
            None => {
                columns.push(motion.velocity.clone());
                columns.push(ramp_column);
            }
            Some(table) => {
                for (index, value) in held.iter_mut().enumerate() {
                    *value = friction.viscous * motion.velocity[index]
                        + friction.coulomb * ramp_column[index];
                }
                for row in 0..table.velocity.len() {
                    let weights = filtered(
                        motion
                            .velocity
                            .iter()
                            .map(|v| row_weight(table, row, *v))
                            .collect(),
                    );
                    if fitted_rows.contains(&row) {
                        columns.push(weights);
                    } else {
                        for (value, weight) in held.iter_mut().zip(&weights) {
                            *value += table.torque[row] * weight;
                        }
                    }
                }
            }
        }
        let range = motion.interior();
        for (regressor, column) in regressors.iter_mut().zip(&columns) {
            regressor.extend_from_slice(&column[range.clone()]);
        }
        target.extend(range.clone().map(|k| motion.motor_torque[k] - held[k]));
        time.extend_from_slice(&motion.time[range.clone()]);
        velocity.extend_from_slice(&motion.velocity[range.clone()]);
        acceleration.extend_from_slice(&motion.acceleration[range.clone()]);
        torque.extend_from_slice(&motion.motor_torque[range.clone()]);
        current_column.extend(
            motion.motor_torque[range]
                .iter()
                .map(|tau| tau / torque_constant),
        );
    }
    // The inertia needs acceleration: with the model's inertia its torque must be a visible
    // part of the motor torque.
    let inertia_torque = actuator.inertia * crate::signal::rms(&regressors[0]);
    let least = MIN_INERTIA_SHARE * crate::signal::rms(&target);
    if inertia_torque.is_nan() || least.is_nan() || inertia_torque < least {
        let mut located = rank_error(
            request,
            &logs,
            &described,
            FitError::RankDeficient {
                condition_number: f64::INFINITY,
                direction: Vec::new(),
                affected: vec![0],
            },
        );
        located.diagnostic = located.diagnostic.with_note(format!(
            "the rotor's acceleration carries {inertia_torque:.3e} N*m rms with the model's inertia, under {MIN_INERTIA_SHARE} of the motor torque's"
        ));
        return Err(vec![located]);
    }
    let fit = least_squares(&regressors, &target)
        .map_err(|error| vec![rank_error(request, &logs, &described, error)])?;
    let method = "free-run (Khalil & Šabanović, eqs 10-12, zero-phase offline regression)";
    let mut estimates: Vec<Estimate> = described
        .iter()
        .enumerate()
        .map(|(index, (paths, prior, unit, admissible))| {
            Estimate::new(
                paths.clone(),
                *prior,
                fit.coefficients[index],
                fit.standard_errors[index],
                unit,
                method,
                *admissible,
            )
        })
        .collect();
    let mut warnings = judge_all(
        &mut estimates,
        request.options.max_relative_error,
        request.source_map,
    );
    // The torque constant: the conditioning with it free.
    let mut free_columns = vec![current_column];
    free_columns.extend(regressors.iter().cloned());
    let free = conditioning(&free_columns).map_err(|error| {
        let header = logs
            .first()
            .map_or(plantc_dsl::Span::new(0, 0), |log| log.header_span);
        vec![numerical_failure(0, header, &error)]
    })?;
    let mut parameter_names = vec!["torque_constant".to_owned()];
    parameter_names.extend(described.iter().map(|(paths, ..)| paths[0].clone()));
    let direction: serde_json::Map<String, serde_json::Value> = parameter_names
        .iter()
        .zip(&free.weakest_direction)
        .map(|(name, component)| (name.clone(), json!(component)))
        .collect();
    let held_note = format!(
        "torque_constant held at the model's {} N*m/A: with it free the regression's condition number would be {:.3e} (inseparable from the inertia in a free run)",
        plantc_dsl::number::format_significant(torque_constant, 6),
        free.condition_number
    );
    if free.condition_number > HELD_CONDITION_WARNING {
        warnings.push(Located::model(
            Diagnostic::warning(
                codes::ILL_CONDITIONED,
                format!(
                    "a free run cannot tell `{name}.torque_constant` from `{name}.inertia`; the torque constant is held at the model's value"
                ),
                request.source_map.locate(&format!("{name}.torque_constant")),
            )
            .with_label("held, not identified")
            .with_note(format!(
                "with the torque constant free the regression's condition number is {:.3e}",
                free.condition_number
            ))
            .with_help("take the torque constant from the datasheet, or measure it with a known inertia added to the rotor"),
        ));
    }
    let identified_inertia = fit.coefficients[0];
    let predicted: Vec<f64> = target
        .iter()
        .zip(&fit.residuals)
        .map(|(value, residual)| value - residual)
        .collect();
    let mut identified_friction = friction.clone();
    match &mut identified_friction.table {
        None => {
            identified_friction.viscous = fit.coefficients[1];
            identified_friction.coulomb = fit.coefficients[2];
        }
        Some(table) => {
            for (offset, row) in fitted_rows.iter().enumerate() {
                table.torque[*row] = fit.coefficients[1 + offset];
            }
        }
    }
    let figures = vec![
        Figure::time_series(
            "free_run_torque.png",
            "Free run: motor torque k_t i, measured vs identified model",
            "torque [N*m]",
            &time,
            vec![
                ("torque_measured".into(), "N*m", target.clone()),
                ("torque_model".into(), "N*m", predicted),
            ],
        ),
        friction_figure(
            &velocity,
            &acceleration,
            &torque,
            identified_inertia,
            friction,
            &identified_friction,
        ),
    ];
    let details = json!({
        "samples": target.len(),
        "filter_cutoff_rad_s": filter.cutoff,
        "current_lag_samples": request.options.current_lag,
        "residual_rms_nm": fit.residual_rms,
        "target_rms_nm": fit.target_rms,
        "condition_number": fit.condition_number,
        "standard_error_block_samples": fit.block_length,
        "standard_errors_reliable": fit.reliable,
        "torque_constant": {
            "held": true,
            "value": torque_constant,
            "condition_number_if_free": free.condition_number,
            "unresolved_direction_if_free": direction,
        },
        "velocity_range_rad_s": [
            velocity.iter().copied().fold(f64::INFINITY, f64::min),
            velocity.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ],
    });
    Ok(Findings {
        estimates,
        details,
        warnings,
        figures,
        notes: vec![held_note],
        logs: crate::report::log_summaries(request, &logs),
    })
}

/// The diagnostic for a fit the data do not determine.
fn rank_error(
    request: &Request<'_>,
    logs: &[crate::log::Log],
    described: &[(Vec<String>, f64, &'static str, Admissible)],
    error: FitError,
) -> Located {
    let header = logs
        .first()
        .map_or(plantc_dsl::Span::new(0, 0), |log| log.header_span);
    let (message, note) = match error {
        FitError::Numerical(error) => return numerical_failure(0, header, &error),
        FitError::TooFewSamples {
            samples,
            parameters,
        } => (
            format!("{samples} usable samples cannot determine {parameters} parameters"),
            String::new(),
        ),
        FitError::RankDeficient {
            condition_number,
            affected,
            ..
        } => (
            format!(
                "the free run does not determine {}: too little excitation",
                affected
                    .iter()
                    .map(|&index| format!("`{}`", described[index].0[0]))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            format!("the regressors' condition number is {condition_number:.3e}"),
        ),
    };
    Located::log(
        0,
        Diagnostic::error(codes::NOT_IDENTIFIABLE, message, header)
            .with_label(format!("in this {} log", request.experiment.name()))
            .with_note(note)
            .with_help("run the free-run profile: velocity plateaus of both signs joined by fast ramps (docs/IDENTIFICATION.md)"),
    )
}

/// Friction against velocity: binned measurements of `k_t i − Ĵ α` and both models' curves.
fn friction_figure(
    velocity: &[f64],
    acceleration: &[f64],
    torque: &[f64],
    inertia: f64,
    prior: &ir::Friction,
    identified: &ir::Friction,
) -> Figure {
    let low = velocity.iter().copied().fold(f64::INFINITY, f64::min);
    let high = velocity.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bins = 80usize;
    let width = ((high - low) / bins as f64).max(f64::MIN_POSITIVE);
    let mut sums = vec![(0.0, 0.0, 0usize); bins];
    for index in 0..velocity.len() {
        let bin = (((velocity[index] - low) / width) as usize).min(bins - 1);
        let friction = torque[index] - inertia * acceleration[index];
        sums[bin].0 += velocity[index];
        sums[bin].1 += friction;
        sums[bin].2 += 1;
    }
    let measured: Vec<(f64, f64)> = sums
        .iter()
        .filter(|(_, _, count)| *count >= 50)
        .map(|(v, f, count)| (v / *count as f64, f / *count as f64))
        .collect();
    let curve = |friction: &ir::Friction| -> Vec<(f64, f64)> {
        (0..=400)
            .map(|k| {
                let v = low + (high - low) * k as f64 / 400.0;
                (v, friction_torque(friction, v))
            })
            .collect()
    };
    Figure::Xy(XyFigure {
        file_name: "friction.png".into(),
        title: "Rotor friction: measured (k_t i - J a, binned) and models".into(),
        x_label: "velocity [rad/s]".into(),
        y_label: "friction torque [N*m]".into(),
        series: vec![
            XySeries {
                name: "identified".into(),
                points: curve(identified),
                style: XyStyle::Line,
            },
            XySeries {
                name: "model (prior)".into(),
                points: curve(prior),
                style: XyStyle::Line,
            },
            XySeries {
                name: "measured".into(),
                points: measured,
                style: XyStyle::Markers,
            },
        ],
    })
}

//! `constant-velocity`: a manipulator's gravity and friction from constant-velocity sweeps
//! (Murakami, Yu & Ohnishi 1993, §II-C, Fig. 8, Tables II–III).
//!
//! In: logs of sweeps (`plantc simulate --scenario constant-velocity-sweep-jN`, or the same
//! experiment on hardware): in each, one revolute joint moves at a list of velocities of both
//! signs while the others are held. Out: per joint, the gravity sinusoid `A cos(q + φ)` it
//! feels with the others held (reported), the link masses those sinusoids determine with the
//! centres of mass held ([`crate::link_masses`], written), and the friction at each logged
//! velocity, written into the rows of the joint's friction table at that velocity.
//!
//! Method. The moving joint of a log is the one whose position spans the widest range. Its
//! position is filtered forward and backward ([`CUTOFF`]) and differenced centrally; the
//! current is filtered alike. The cruises are the plateaus of that velocity
//! ([`crate::plateaus`]); plateaus whose median velocities agree within
//! [`VELOCITY_MATCH`] (same sign) are one *level*. At constant velocity of one joint with the
//! others held, its torque balance has no inertial or velocity-product term (its own diagonal
//! inertia does not depend on its own angle), so over every plateau sample of every log of the
//! joint
//!
//! ```text
//! n K_t i = a cos q + b sin q + Σ_levels f_l [sample in level l]
//! ```
//!
//! by least squares (standard errors from [`crate::regression`]): `A = √(a² + b²)`,
//! `φ = atan2(b, a)`, and `f_l` the friction at level `l`. The table row at `v_l` (within
//! [`VELOCITY_MATCH`]) receives `f_l` less the model's viscous and Coulomb terms at `v_l`, so
//! that the model's total friction there becomes the measured one. A level that matches no
//! row is reported (`W0803`) and not written.

use std::collections::BTreeMap;

use plantc_dsl::ir::{JointKind, Manipulator, Plant};
use plantc_dsl::{Diagnostic, codes};
use plantc_runtime::friction::friction_torque;
use plantc_runtime::plot::{XyFigure, XySeries, XyStyle};
use serde_json::json;

use crate::estimate::{Admissible, Estimate, judge_all};
use crate::log::Log;
use crate::regression::{FitError, least_squares, numerical_failure};
use crate::signal::{ZeroPhase, derivative};
use crate::{Figure, Findings, Located, Request, columns};

/// Cutoff of the zero-phase filter, rad/s.
pub const CUTOFF: f64 = 50.0;
/// Fewest samples a log needs.
pub const MIN_SAMPLES: usize = 2000;
/// Relative difference within which two velocities are the same level, or a level a table
/// row.
pub const VELOCITY_MATCH: f64 = 0.02;

/// The samples of one joint at constant velocity, pooled over its logs.
#[derive(Default)]
struct JointData {
    angle: Vec<f64>,
    torque: Vec<f64>,
    /// Index into `levels` per sample.
    level: Vec<usize>,
    /// Each level's velocity (mean of its plateaus' medians) and sample count.
    levels: Vec<(f64, usize)>,
    logs: Vec<usize>,
    /// Sum over the plateau samples of every joint's position, SI.
    held_sum: Vec<f64>,
}

/// What one log gives: the moving joint, its plateau samples `(angle, joint torque, plateau
/// velocity)`, and every joint's summed position over those samples.
struct Samples {
    joint: usize,
    samples: Vec<(f64, f64, f64)>,
    held_sum: Vec<f64>,
}

impl JointData {
    /// The level of velocity `v`, added if new.
    fn level_of(&mut self, velocity: f64) -> usize {
        let found = self.levels.iter().position(|(level, _)| {
            level.signum() == velocity.signum()
                && (level - velocity).abs() <= VELOCITY_MATCH * velocity.abs()
        });
        found.unwrap_or_else(|| {
            self.levels.push((velocity, 0));
            self.levels.len() - 1
        })
    }
}

/// Runs the identification (module docs).
pub fn identify(request: &Request<'_>) -> Result<Findings, Vec<Located>> {
    let Plant::Manipulator(arm) = &request.model.plant else {
        return Err(vec![crate::not_applicable(
            request,
            "constant-velocity identifies a manipulator's gravity and friction; this model is a chain",
            "for a chain use `--experiment free-run`, `rigid-motion` or `excitation`",
        )]);
    };
    let logs = columns::read_all(request, MIN_SAMPLES)?;
    let sample_time = request.model.sample_time;
    let filter = ZeroPhase::new(CUTOFF, sample_time);
    let mut joints: BTreeMap<usize, JointData> = BTreeMap::new();
    let mut problems = Vec::new();
    for (index, log) in logs.iter().enumerate() {
        match joint_samples(request, arm, log, &filter) {
            Ok(Samples {
                joint,
                samples,
                held_sum,
            }) => {
                let data = joints.entry(joint).or_default();
                data.logs.push(index);
                data.held_sum.resize(held_sum.len(), 0.0);
                for (sum, add) in data.held_sum.iter_mut().zip(held_sum) {
                    *sum += add;
                }
                for (angle, torque, velocity) in samples {
                    let level = data.level_of(velocity);
                    data.levels[level].1 += 1;
                    data.angle.push(angle);
                    data.torque.push(torque);
                    data.level.push(level);
                }
            }
            Err(diagnostic) => problems.push(Located::log(index, diagnostic)),
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut estimates = Vec::new();
    let mut warnings = Vec::new();
    let mut figures = Vec::new();
    let mut notes = Vec::new();
    let mut details = serde_json::Map::new();
    let mut sweeps = Vec::new();
    for (&joint_index, data) in &joints {
        let joint = &arm.joints[joint_index];
        let fit = fit_joint(&logs, joint_index, arm, data)?;
        let (a, b) = (fit.coefficients[0], fit.coefficients[1]);
        sweeps.push(crate::link_masses::Sweep {
            joint: joint_index,
            held: data
                .held_sum
                .iter()
                .map(|sum| sum / data.angle.len() as f64)
                .collect(),
            coefficients: [a, b],
            covariance: fit.covariance.fixed_view::<2, 2>(0, 0).into_owned(),
        });
        let amplitude = a.hypot(b);
        let phase = b.atan2(a);
        // Delta method: ∂A/∂(a, b) = (a, b)/A.
        let amplitude_error = if amplitude > 0.0 {
            let (caa, cbb, cab) = (
                fit.covariance[(0, 0)],
                fit.covariance[(1, 1)],
                fit.covariance[(0, 1)],
            );
            ((a * a * caa + b * b * cbb + 2.0 * a * b * cab).max(0.0)).sqrt() / amplitude
        } else {
            0.0
        };
        notes.push(format!(
            "{}: gravity {} N*m (± {:.2e}) cos(q {:+.4} rad) with the other joints held; residual {:.3e} N*m rms",
            joint.name,
            plantc_dsl::number::format_significant(amplitude, 6),
            amplitude_error,
            phase,
            fit.residual_rms
        ));
        let mut points = Vec::new();
        for (level, &(velocity, samples)) in data.levels.iter().enumerate() {
            let friction = fit.coefficients[2 + level];
            let friction_error = fit.standard_errors[2 + level];
            points.push(json!({
                "velocity": velocity,
                "friction_nm": friction,
                "standard_error_nm": friction_error,
                "samples": samples,
            }));
            let row = joint.friction.table.as_ref().and_then(|table| {
                table.velocity.iter().position(|&row_velocity| {
                    (row_velocity - velocity).abs() <= VELOCITY_MATCH * velocity.abs()
                })
            });
            let (Some(table), Some(row)) = (&joint.friction.table, row) else {
                warnings.push(unmatched(request, &joint.name, velocity));
                continue;
            };
            let table_velocity = table.velocity[row];
            let mut base = joint.friction.clone();
            base.table = None;
            let value = friction - friction_torque(&base, table_velocity);
            estimates.push(Estimate::new(
                vec![format!("joint.{}.friction.table.{row}.torque", joint.name)],
                table.torque[row],
                value,
                friction_error,
                "N*m",
                "constant-velocity (Murakami, Yu & Ohnishi, plateau mean with gravity removed)",
                Admissible::Any,
            ));
        }
        figures.push(friction_figure(joint, data, &fit.coefficients[2..]));
        details.insert(
            joint.name.clone(),
            json!({
                "gravity_amplitude_nm": amplitude,
                "gravity_amplitude_standard_error_nm": amplitude_error,
                "gravity_phase_rad": phase,
                "gravity_cos_sin_nm": [a, b],
                "friction": points,
                "samples": data.angle.len(),
                "residual_rms_nm": fit.residual_rms,
                "condition_number": fit.condition_number,
                "standard_errors_reliable": fit.reliable,
                "logs": data.logs.iter().map(|&index| request.logs[index].name.clone()).collect::<Vec<_>>(),
            }),
        );
    }
    let masses = crate::link_masses::fit(request, arm, &sweeps);
    estimates.extend(masses.estimates);
    warnings.extend(masses.warnings);
    notes.extend(masses.notes);
    warnings.extend(judge_all(
        &mut estimates,
        request.options.max_relative_error,
        request.source_map,
    ));
    Ok(Findings {
        estimates,
        details: json!({ "filter_cutoff_rad_s": CUTOFF, "joints": details, "masses": masses.details }),
        warnings,
        figures,
        notes,
        logs: crate::report::log_summaries(request, &logs),
    })
}

/// The plateau samples of the joint that moves in `log` ([`Samples`]).
fn joint_samples(
    request: &Request<'_>,
    arm: &Manipulator,
    log: &Log,
    filter: &ZeroPhase,
) -> Result<Samples, Diagnostic> {
    let span = |angle: &[f64]| {
        let low = angle.iter().copied().fold(f64::INFINITY, f64::min);
        let high = angle.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        high - low
    };
    let moving = (0..arm.joints.len())
        .max_by(|&a, &b| {
            let position = |index: usize| {
                columns::channel(log, &format!("{}.position", arm.joints[index].name))
            };
            span(position(a)).total_cmp(&span(position(b)))
        })
        .unwrap_or(0);
    let joint = &arm.joints[moving];
    if joint.kind == JointKind::Prismatic {
        return Err(Diagnostic::error(
            codes::EXPERIMENT_NOT_APPLICABLE,
            format!(
                "the joint that moves in this log, `{}`, is prismatic: its gravity is a constant that one sign of velocity cannot tell from friction",
                joint.name
            ),
            log.header_span,
        )
        .with_label("in this constant-velocity log")
        .with_help("sweep a revolute joint; a prismatic joint's friction needs a known load or a horizontal axis"));
    }
    let angle = filter.apply(columns::channel(log, &format!("{}.position", joint.name)));
    let velocity = derivative(&angle, request.model.sample_time);
    let current = filter.apply(columns::channel(log, &format!("{}.current", joint.name)));
    let Some(motor) = &joint.motor else {
        return Err(Diagnostic::error(
            codes::EXPERIMENT_NOT_APPLICABLE,
            format!(
                "the joint that moves in this log, `{}`, has no motor in the model: its current cannot be turned into a torque",
                joint.name
            ),
            log.header_span,
        )
        .with_label("in this constant-velocity log")
        .with_help("give the joint a `motor { … }` block with its torque constant and gear ratio"));
    };
    let gain = motor.gear_ratio * motor.torque_constant;
    let plateaus = crate::plateaus::find(&velocity, request.model.sample_time);
    if plateaus.is_empty() {
        return Err(Diagnostic::error(
            codes::NOT_CONSTANT_VELOCITY,
            format!(
                "`{}` moves in this log but never at a constant velocity",
                joint.name
            ),
            log.header_span,
        )
        .with_label("in this constant-velocity log")
        .with_note(format!(
            "a plateau is at least {} s within {} % of one velocity",
            crate::plateaus::MIN_DURATION,
            100.0 * crate::plateaus::RELATIVE_TOLERANCE
        ))
        .with_help("run the velocity sweep (`plantc simulate --scenario constant-velocity-sweep-jN` shows the profile)"));
    }
    let positions: Vec<&[f64]> = arm
        .joints
        .iter()
        .map(|joint| columns::channel(log, &format!("{}.position", joint.name)))
        .collect();
    let mut samples = Vec::new();
    let mut held_sum = vec![0.0; arm.joints.len()];
    for plateau in plateaus {
        let mut sorted = velocity[plateau.clone()].to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        for (sum, position) in held_sum.iter_mut().zip(&positions) {
            *sum += position[plateau.clone()].iter().sum::<f64>();
        }
        samples.extend(plateau.map(|k| (angle[k], gain * current[k], median)));
    }
    Ok(Samples {
        joint: moving,
        samples,
        held_sum,
    })
}

/// The regression of one joint (module docs); a located error when the data do not
/// determine it.
fn fit_joint(
    logs: &[Log],
    joint_index: usize,
    arm: &Manipulator,
    data: &JointData,
) -> Result<crate::regression::LinearFit, Vec<Located>> {
    let mut columns = vec![
        data.angle.iter().map(|q| q.cos()).collect::<Vec<_>>(),
        data.angle.iter().map(|q| q.sin()).collect(),
    ];
    for level in 0..data.levels.len() {
        columns.push(
            data.level
                .iter()
                .map(|&l| if l == level { 1.0 } else { 0.0 })
                .collect(),
        );
    }
    least_squares(&columns, &data.torque).map_err(|error| {
        let name = &arm.joints[joint_index].name;
        let message = match error {
            FitError::Numerical(error) => {
                return vec![numerical_failure(data.logs[0], logs[data.logs[0]].header_span, &error)];
            }
            FitError::TooFewSamples { samples, parameters } => format!(
                "{samples} plateau samples of `{name}` cannot determine {parameters} parameters"
            ),
            FitError::RankDeficient { affected, .. } => {
                let mut parameters: Vec<String> = Vec::new();
                if affected.iter().any(|&index| index < 2) {
                    parameters.push(format!("the gravity of `{name}`"));
                }
                for &index in affected.iter().filter(|&&index| index >= 2) {
                    parameters.push(format!(
                        "the friction at {} rad/s",
                        plantc_dsl::number::format_significant(data.levels[index - 2].0, 4)
                    ));
                }
                format!(
                    "the logs of `{name}` do not determine {}: the constant-velocity runs cover too little of its range",
                    parameters.join(", ")
                )
            }
        };
        let log = data.logs[0];
        vec![Located::log(
            log,
            Diagnostic::error(codes::NOT_IDENTIFIABLE, message, logs[log].header_span)
                .with_label("in this constant-velocity log")
                .with_help("cruise over the joint's whole range at the faster velocities so the gravity sinusoid is seen (docs/IDENTIFICATION.md)"),
        )]
    })
}

/// The warning for a level that matches no row of the joint's friction table.
fn unmatched(request: &Request<'_>, joint: &str, velocity: f64) -> Located {
    let path = format!("joint.{joint}.friction");
    Located::model(
        Diagnostic::warning(
            codes::UNMATCHED_VELOCITY,
            format!(
                "the friction of `{joint}` measured at {} rad/s matches no row of its friction table; it is reported, not written",
                plantc_dsl::number::format_significant(velocity, 4)
            ),
            request.source_map.locate(&path),
        )
        .with_label("no row at that velocity")
        .with_help("add a row at that velocity to the friction table, or sweep at the table's velocities"),
    )
}

/// Friction against velocity (Murakami, Yu & Ohnishi, Fig. 8): the measured levels and the
/// model's friction curve.
fn friction_figure(joint: &plantc_dsl::ir::Joint, data: &JointData, friction: &[f64]) -> Figure {
    let measured: Vec<(f64, f64)> = data
        .levels
        .iter()
        .zip(friction)
        .map(|(&(velocity, _), &value)| (velocity, value))
        .collect();
    let top = measured
        .iter()
        .map(|(velocity, _)| velocity.abs())
        .fold(0.0, f64::max)
        * 1.1;
    let model: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let v = -top + 2.0 * top * k as f64 / 400.0;
            (v, friction_torque(&joint.friction, v))
        })
        .collect();
    Figure::Xy(XyFigure {
        file_name: format!("friction_{}.png", joint.name),
        title: format!("Friction of {} against velocity", joint.name),
        x_label: "velocity [rad/s]".into(),
        y_label: "friction [N*m]".into(),
        series: vec![
            XySeries {
                name: "measured (constant-velocity plateaus)".into(),
                points: measured,
                style: XyStyle::Markers,
            },
            XySeries {
                name: "model".into(),
                points: model,
                style: XyStyle::Line,
            },
        ],
    })
}

//! The named scenarios of a chain model.
//!
//! In: a chain [`Model`], the chain of the plant to simulate (the model's own, or a truth's of
//! the same structure), a scenario name and [`RunOptions`]. Out: an [`Outcome`] (trace,
//! summary, plots). The trace columns are those of [`crate::chain::run`]; every experiment is
//! designed from the model, never from the truth.
//!
//! * `rigid-motion`: the rigid manoeuvre of Khalil, Kunt & Šabanović (2010), §5.1: a position step of amplitude `A` passes
//!   through the paper's 1 rad/s low-pass filter so that no energy reaches the flexible modes,
//!   `r(t) = A (1 − e^{−t})`. The rotor follows it with a collocated PD designed on the whole
//!   inertia `J_tot` (rotor and masses): `i = J_tot (ω_s² (r − θ_m) + 2 ω_s (ṙ − ω_m)) / k_t`,
//!   `ω_s = min(`[`RIGID_SERVO_BANDWIDTH`]`, J_m / (4 J_tot Ts))`. Collocated PD on a passive
//!   chain is stable for any positive gains in continuous time; sampled, the velocity gain
//!   `2 ω_s J_tot` acts on the rotor alone at high frequency, and `2 ω_s J_tot Ts / J_m` must
//!   stay well below 2 (here ≤ 0.5; three-inertia: `ω_s` = 3.13 rad/s, two-inertia: 20 rad/s).
//!   (DOB-based control with the model's `J_mo = J_m` is not used: the DOB-compensated rigid
//!   plant is `J_mo (s + g) / (s² (J_tot s + g J_mo))`, whose pole `−g J_mo/J_tot` is
//!   −1.2 rad/s for three-inertia, too slow for any useful servo.) The largest acceleration
//!   demand is at `t = 0⁺`, `2 ω_s A ω_lpf`, so `A = min(2π, 0.3 k_t i_max / (2 ω_s ω_lpf J_tot))`
//!   keeps the current below about 30 % of its limit. Records `τ̂_reac` and the rigid-motion
//!   estimate `Θ̂ = ∬ τ̂_reac/ΣJ` against the true inertia-weighted centre.
//! * `ring-modes`: open loop, a linear current chirp `i = A sin(ω₀ t + (ω₁ − ω₀) t²/(2 T))` over
//!   the first 5/6 of the run, then free ringing; `ω₀` = 0.2 × the lowest flexible mode,
//!   `ω₁` = 1.5 × the highest (capped at 0.8 × Nyquist), `A` = 20 % of the current limit
//!   (at most [`RING_MODES_MAX_AMPLITUDE`]). Records the reaction-torque estimate against the
//!   true coupling-1 torque and both position observers against the true mass positions.
//! * `free-run`: the identification experiment of the rotor (inertia and friction, Khalil & Šabanović
//!   eqs 10–12) with the chain decoupled: velocity plateaus of both signs joined by fast
//!   ramps, see [`super::chain_experiments`].
//! * `excitation`: the identification experiment of the couplings (output-error fit): a
//!   multisine current with lines around every flexible mode of the model, the rigid mode held
//!   by a weak rotor servo, see [`super::chain_experiments`].
//! * `pid-<mass>` (`pid-load` for `mass load`): the model's sensorless PID, retargeted at that
//!   mass, with its estimator; the reference steps from 0 to [`PID_STEP`] rad at
//!   [`PID_STEP_TIME`].
//!
//! What each scenario needs from the model (`rigid-motion` a reaction-torque observer, `pid-*`
//! the PID and the observer it reads) is declared with it; [`list`] shows only the scenarios
//! the model can run and [`validate`] refuses the others before anything runs, with what is
//! missing and what the model can run. The figures drawn are checked against the columns the
//! run records, also before it runs.
//!
//! Summary figures (SI units, the unit is the key's suffix): for every estimate, the RMS and
//! maximum error after [`ESTIMATION_TRANSIENT`] (`<quantity>_error_rms_<unit>`,
//! `<quantity>_error_max_<unit>`), and for the reaction torque also the mean error
//! (`tau_reac_error_mean_nm`, the bias that a double integration turns into drift); for every
//! mass its flexible motion, the RMS of `θ_i − θ_m` (`theta_<mass>_flexible_rms_rad`: the error
//! of the trivial estimate `θ̂_i = θ_m`), and each position observer's RMS error divided by it
//! (`theta_<mass>_<observer>_error_relative`; an observer is useful only below 1); for
//! `pid-*`, `settling_time_2pct_s` (absent when the run ends unsettled, then `settled` = 0),
//! `overshoot_percent`, `steady_state_error_rad` (mean over the last 10 % of the run),
//! `tracking_error_rms_rad` (RMS of the target's true position minus the reference over the
//! whole run) and `current_peak_a`; definitions in [`crate::metrics`].

use plantc_dsl::ir::{self, Model};

use super::chain_experiments::{ExcitationLaw, FreeRunLaw};
use super::{Outcome, PlotSpec, RunOptions, ScenarioError, ScenarioInfo, Series};
use crate::chain::controller::ChainController;
use crate::chain::plant::ChainPlant;
use crate::chain::run::{ChainRunOptions, CommandLaw, PeriodView, run_chain};
use crate::chain::simulation::{DEFAULT_INTEGRATOR, substeps_needed};
use crate::metrics::{error_statistics, mean_error, rms_since, step_response};
use crate::sensors::SensorModel;
use crate::trace::{Summary, Trace};

/// Upper bound of the bandwidth of the rotor position servo of `rigid-motion`, rad/s.
pub const RIGID_SERVO_BANDWIDTH: f64 = 20.0;
/// Corner of the rigid-motion reference pre-filter (Khalil, Kunt & Šabanović (2010), Table 1 `g_lpf`), rad/s.
pub const RIGID_REFERENCE_CORNER: f64 = 1.0;
/// Upper bound of the chirp amplitude of `ring-modes`, A.
pub const RING_MODES_MAX_AMPLITUDE: f64 = 1.0;
/// Size of the PID reference step, rad.
pub const PID_STEP: f64 = 1.0;
/// Time of the PID reference step, s.
pub const PID_STEP_TIME: f64 = 0.1;
/// Estimation errors are evaluated from this time on, s: 20 time constants of a 100 rad/s
/// observer filter, so the zero initial state of every observer has been forgotten.
pub const ESTIMATION_TRANSIENT: f64 = 0.2;

/// Default duration of `free-run`, s: two cycles of its velocity profile for three-inertia.
pub const FREE_RUN_DURATION: f64 = 20.0;
/// Default duration of `excitation`, s (see docs/IDENTIFICATION.md for the damping's standard
/// error against the experiment's length).
pub const EXCITATION_DURATION: f64 = 120.0;

/// Most RK4 steps of one run (control periods × sub-steps): about a minute of computing.
pub const MAX_INTEGRATION_STEPS: f64 = 1e8;

/// Most control periods of one run: the trace holds every period in memory (about 200 bytes
/// per period for a three-mass chain, so 1 GB at this limit).
pub const MAX_PERIODS: usize = 5_000_000;

/// A chain scenario: what it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    RigidMotion,
    RingModes,
    FreeRun,
    Excitation,
    /// The PID step of the mass at this index.
    PidStep(usize),
}

/// Something a scenario needs from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Requirement {
    /// `observer reaction_torque { … }` (the rigid-motion estimate is built on it).
    ReactionTorqueObserver,
    /// `controller pid { … }`.
    Pid,
    /// The observer the PID reads (`estimator = recursive` or `model`).
    PidEstimator,
}

impl Requirement {
    fn met(self, chain: &ir::Chain) -> bool {
        match self {
            Requirement::ReactionTorqueObserver => chain.observers.reaction_torque.is_some(),
            Requirement::Pid => chain.pid.is_some(),
            Requirement::PidEstimator => {
                chain.pid.as_ref().is_some_and(|pid| match pid.estimator {
                    ir::PositionEstimator::Recursive => chain.observers.position.is_some(),
                    ir::PositionEstimator::Model => chain.observers.model.is_some(),
                })
            }
        }
    }

    /// What to add to the model, in words and DSL.
    fn words(self) -> &'static str {
        match self {
            Requirement::ReactionTorqueObserver => {
                "a reaction-torque observer (`observer reaction_torque { bandwidth = 100 rad/s; }`)"
            }
            Requirement::Pid => {
                "a PID controller (`controller pid { target = …; estimator = model; kp = …; ki = …; kd = …; derivative_bandwidth = …; }`)"
            }
            Requirement::PidEstimator => {
                "the observer the PID reads (`observer position { … }` for `estimator = recursive`, `observer model { … }` for `estimator = model`)"
            }
        }
    }
}

/// Every scenario a chain of this shape has, runnable or not, with what each needs.
fn catalogue(chain: &ir::Chain) -> Vec<(ScenarioInfo, Kind, &'static [Requirement])> {
    let info = |name: &'static str, description: &'static str, duration: f64| ScenarioInfo {
        name,
        description,
        duration,
    };
    let mut scenarios = vec![
        (
            info(
                "rigid-motion",
                "step through a 1 rad/s pre-filter, rotor PD; rigid-motion estimate vs true centre",
                10.0,
            ),
            Kind::RigidMotion,
            &[Requirement::ReactionTorqueObserver][..],
        ),
        (
            info(
                "ring-modes",
                "open-loop current chirp across the flexible modes; reaction torque and positions, estimated vs true",
                3.0,
            ),
            Kind::RingModes,
            &[][..],
        ),
        (
            info(
                "free-run",
                "identification experiment: rotor decoupled, velocity plateaus of both signs and fast ramps (inertia, friction)",
                FREE_RUN_DURATION,
            ),
            Kind::FreeRun,
            &[][..],
        ),
        (
            info(
                "excitation",
                "identification experiment: multisine current around every flexible mode (stiffness, damping)",
                EXCITATION_DURATION,
            ),
            Kind::Excitation,
            &[][..],
        ),
    ];
    for (index, mass) in chain.masses.iter().enumerate() {
        scenarios.push((
            info(
                super::intern(format!("pid-{}", mass.name)),
                "sensorless PID step of this mass, estimated vs true",
                5.0,
            ),
            Kind::PidStep(index),
            &[Requirement::Pid, Requirement::PidEstimator][..],
        ));
    }
    scenarios
}

/// The scenarios `chain` can run: those whose every requirement the model meets.
pub fn list(chain: &ir::Chain) -> Vec<ScenarioInfo> {
    catalogue(chain)
        .into_iter()
        .filter(|(_, _, needs)| needs.iter().all(|need| need.met(chain)))
        .map(|(info, _, _)| info)
        .collect()
}

/// Checks that `chain` can run scenario `name` ([`validate`]).
///
/// Errors: [`ScenarioError::Unknown`] (with the runnable names) for a name no chain of this
/// shape has; [`ScenarioError::Unsupported`] naming what the model lacks and what it can run.
fn entry(chain: &ir::Chain, name: &str) -> Result<(ScenarioInfo, Kind), ScenarioError> {
    let runnable: Vec<&'static str> = list(chain).iter().map(|info| info.name).collect();
    let Some((info, kind, needs)) = catalogue(chain)
        .into_iter()
        .find(|(info, _, _)| info.name == name)
    else {
        return Err(ScenarioError::Unknown {
            name: name.to_owned(),
            known: runnable,
        });
    };
    let missing: Vec<&str> = needs
        .iter()
        .filter(|need| !need.met(chain))
        .map(|need| need.words())
        .collect();
    if !missing.is_empty() {
        return Err(ScenarioError::Unsupported(format!(
            "scenario `{name}` needs {}, which the model lacks; add it, or run one of \
             the scenarios this model can run: {}",
            missing.join(" and "),
            runnable.join(", ")
        )));
    }
    Ok((info, kind))
}

/// Checks that `chain` can run scenario `name`: the name exists and the model has every
/// observer and controller it needs. [`run`] checks this first; `plantc simulate` before it
/// prepares any output.
///
/// Errors: [`ScenarioError::Unknown`] (with the runnable names) for a name no chain of this
/// shape has; [`ScenarioError::Unsupported`] naming what the model lacks and what it can run.
pub fn validate(chain: &ir::Chain, name: &str) -> Result<(), ScenarioError> {
    entry(chain, name).map(|_| ())
}

/// Runs scenario `name` with the observers and controllers of `model` (whose plant is
/// `chain`) on the plant `true_chain`, of the same structure.
pub fn run(
    model: &Model,
    chain: &ir::Chain,
    true_chain: &ir::Chain,
    name: &str,
    options: &RunOptions<'_>,
) -> Result<Outcome, ScenarioError> {
    let (info, kind) = entry(chain, name)?;
    let pid_target = match kind {
        Kind::PidStep(target) => Some(target),
        _ => None,
    };
    // Every column a figure draws is one the run records, checked before anything runs.
    let plots = plots(chain, kind);
    let recorded = crate::chain::run::columns(chain);
    for series in plots.iter().flat_map(|plot| plot.series.iter()) {
        let truth = match &series.role {
            super::Role::Estimate { truth } => Some(truth),
            _ => None,
        };
        for column in std::iter::once(&series.column).chain(truth) {
            if !recorded.iter().any(|(recorded, _)| recorded == column) {
                return Err(ScenarioError::Unsupported(format!(
                    "scenario `{name}` would draw column `{column}`, which a run of this model \
                     does not record"
                )));
            }
        }
    }
    let duration = options.duration.unwrap_or(info.duration);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(ScenarioError::BadOption(format!(
            "duration must be a positive number of seconds, got {duration}"
        )));
    }
    let periods = (duration / model.sample_time).round().max(1.0);
    if periods > MAX_PERIODS as f64 {
        return Err(ScenarioError::BadOption(format!(
            "duration {duration} s is {periods} control periods; at most {MAX_PERIODS} fit in memory"
        )));
    }
    let periods = periods as usize;
    let run_options = ChainRunOptions {
        sensors: SensorModel::of_actuator(&true_chain.actuator, options.realistic_sensors),
        seed: options.seed,
        integrator: DEFAULT_INTEGRATOR,
        progress: options.progress,
    };
    let plant = ChainPlant::new(true_chain);
    let steps = periods as f64 * substeps_needed(&plant, model.sample_time) as f64;
    if steps > MAX_INTEGRATION_STEPS {
        return Err(ScenarioError::Unsupported(format!(
            "the plant's fastest rate, {} rad/s, needs {steps:.3e} integration steps over \
             {duration} s at sample_time = {} s (at most {MAX_INTEGRATION_STEPS:e}); check the \
             inertias and stiffnesses for a unit slip, or shorten the run with --duration",
            crate::divergence::short(plant.fastest_rate()),
            crate::divergence::short(model.sample_time),
        )));
    }
    let built = |pid: Option<ir::Pid>| {
        ChainController::new(model, chain, pid).map_err(|error| {
            ScenarioError::Unsupported(format!(
                "the model's observers and controller cannot be built: {error}"
            ))
        })
    };
    let run = |plant: ChainPlant, controller: ChainController, law: &mut dyn CommandLaw| {
        run_chain(model, chain, plant, controller, law, periods, &run_options)
    };
    let trace = match kind {
        Kind::RigidMotion => run(plant, built(None)?, &mut RigidMotionLaw::new(model, chain)),
        Kind::RingModes => run(
            plant,
            built(None)?,
            &mut RingModesLaw::new(model, chain, periods as f64 * model.sample_time),
        ),
        Kind::FreeRun => run(plant.decoupled(), built(None)?, &mut FreeRunLaw::new(chain)),
        Kind::Excitation => run(plant, built(None)?, &mut ExcitationLaw::new(model, chain)),
        Kind::PidStep(target) => {
            let mut pid = chain.pid.clone().ok_or_else(|| {
                ScenarioError::Unsupported("the model has no PID controller".into())
            })?;
            pid.target = ir::MassId(target);
            run(plant, built(Some(pid))?, &mut PidStepLaw)
        }
    };
    let trace = trace
        .map_err(|error| ScenarioError::Unsupported(format!("the simulation failed: {error}")))?;
    let summary = summarize(chain, &trace, pid_target);
    Ok(Outcome {
        trace,
        summary,
        plots,
    })
}

/// `rigid-motion`'s law: pre-filtered step reference, collocated PD on the rotor.
struct RigidMotionLaw {
    amplitude: f64,
    bandwidth: f64,
    total_inertia: f64,
    torque_constant: f64,
}

impl RigidMotionLaw {
    fn new(model: &Model, chain: &ir::Chain) -> Self {
        let total_inertia = plantc_dsl::facts::total_inertia(chain);
        let bandwidth = RIGID_SERVO_BANDWIDTH
            .min(chain.actuator.inertia / (4.0 * total_inertia * model.sample_time));
        let torque_constant = chain.actuator.torque_constant;
        let torque_budget = 0.3 * torque_constant * chain.actuator.current_limit;
        let amplitude = (torque_budget
            / (2.0 * bandwidth * RIGID_REFERENCE_CORNER * total_inertia))
            .min(std::f64::consts::TAU);
        RigidMotionLaw {
            amplitude,
            bandwidth,
            total_inertia,
            torque_constant,
        }
    }
}

impl CommandLaw for RigidMotionLaw {
    fn reference(&mut self, time: f64) -> f64 {
        self.amplitude * (1.0 - (-RIGID_REFERENCE_CORNER * time).exp())
    }

    fn command(&mut self, view: &PeriodView<'_>, reference: f64) -> f64 {
        let reference_rate =
            self.amplitude * RIGID_REFERENCE_CORNER * (-RIGID_REFERENCE_CORNER * view.time).exp();
        let bandwidth = self.bandwidth;
        let acceleration = bandwidth * bandwidth * (reference - view.measurement.rotor_position)
            + 2.0 * bandwidth * (reference_rate - view.measurement.rotor_velocity);
        self.total_inertia * acceleration / self.torque_constant
    }
}

/// `ring-modes`' law: an open-loop current chirp, then nothing.
struct RingModesLaw {
    amplitude: f64,
    start_frequency: f64,
    end_frequency: f64,
    chirp_duration: f64,
}

impl RingModesLaw {
    fn new(model: &Model, chain: &ir::Chain, duration: f64) -> Self {
        let frequencies = ChainPlant::new(chain).natural_frequencies();
        let lowest = frequencies.get(1).copied().unwrap_or(1.0);
        let highest = frequencies.last().copied().unwrap_or(1.0);
        let nyquist = std::f64::consts::PI / model.sample_time;
        let amplitude = (0.2 * chain.actuator.current_limit).min(RING_MODES_MAX_AMPLITUDE);
        RingModesLaw {
            amplitude,
            start_frequency: 0.2 * lowest,
            end_frequency: (1.5 * highest).min(0.8 * nyquist),
            chirp_duration: duration * 5.0 / 6.0,
        }
    }
}

impl CommandLaw for RingModesLaw {
    fn reference(&mut self, _time: f64) -> f64 {
        0.0
    }

    fn command(&mut self, view: &PeriodView<'_>, _reference: f64) -> f64 {
        let time = view.time;
        if time >= self.chirp_duration {
            return 0.0;
        }
        let sweep = (self.end_frequency - self.start_frequency) / self.chirp_duration;
        self.amplitude * (self.start_frequency * time + 0.5 * sweep * time * time).sin()
    }
}

/// `pid-*`'s law: a reference step; the command is the PID's.
struct PidStepLaw;

impl CommandLaw for PidStepLaw {
    fn reference(&mut self, time: f64) -> f64 {
        if time >= PID_STEP_TIME { PID_STEP } else { 0.0 }
    }

    fn command(&mut self, view: &PeriodView<'_>, _reference: f64) -> f64 {
        view.controller.pid.map_or(0.0, |signals| signals.command)
    }
}

/// The summary figures of a chain run (see the module docs).
fn summarize(chain: &ir::Chain, trace: &Trace, pid_target: Option<usize>) -> Summary {
    let mut summary = Summary::new();
    let time = trace.column("time").unwrap_or_default();
    summary.insert("estimation_transient_s".into(), ESTIMATION_TRANSIENT);
    // The error figures of one estimate; its RMS error when both columns exist.
    let compare = |summary: &mut Summary, key: &str, estimate: &str, truth: &str, unit: &str| {
        let (estimate, truth) = (trace.column(estimate)?, trace.column(truth)?);
        let (rms, max) = error_statistics(&time, &estimate, &truth, ESTIMATION_TRANSIENT);
        summary.insert(format!("{key}_error_rms_{unit}"), rms);
        summary.insert(format!("{key}_error_max_{unit}"), max);
        Some((rms, estimate, truth))
    };
    compare(
        &mut summary,
        "disturbance",
        "disturbance_estimate",
        "disturbance_true",
        "nm",
    );
    if let Some((_, estimate, truth)) = compare(
        &mut summary,
        "tau_reac",
        "tau_reac_estimate",
        "tau_reac_true",
        "nm",
    ) {
        summary.insert(
            "tau_reac_error_mean_nm".into(),
            mean_error(&time, &estimate, &truth, ESTIMATION_TRANSIENT),
        );
    }
    compare(
        &mut summary,
        "theta_rigid",
        "theta_rigid_estimate",
        "theta_rigid_true",
        "rad",
    );
    let rotor = trace.column("theta_motor_true").unwrap_or_default();
    for mass in &chain.masses {
        let truth_column = format!("theta_{}_true", mass.name);
        let truth = trace.column(&truth_column).unwrap_or_default();
        let (flexible, _) = error_statistics(&time, &truth, &rotor, ESTIMATION_TRANSIENT);
        summary.insert(format!("theta_{}_flexible_rms_rad", mass.name), flexible);
        for observer in ["recursive", "model"] {
            let column = format!("theta_{}_{observer}", mass.name);
            let error = compare(&mut summary, &column, &column, &truth_column, "rad");
            if let Some((error, _, _)) = error
                && flexible > 0.0
            {
                summary.insert(format!("{column}_error_relative"), error / flexible);
            }
        }
    }
    if let Some(truth) = trace.column("tau_reac_true") {
        summary.insert(
            "tau_reac_true_rms_nm".into(),
            rms_since(&time, &truth, ESTIMATION_TRANSIENT),
        );
    }
    if let Some(target) = pid_target {
        let response = trace
            .column(&format!("theta_{}_true", chain.masses[target].name))
            .unwrap_or_default();
        let figures = step_response(&time, &response, (0.0, PID_STEP), PID_STEP_TIME, 0.02);
        let reference = trace.column("reference").unwrap_or_default();
        let (tracking, _) = error_statistics(&time, &response, &reference, 0.0);
        summary.insert("tracking_error_rms_rad".into(), tracking);
        match figures.settling_time {
            Some(settling) => {
                summary.insert("settling_time_2pct_s".into(), settling);
                summary.insert("settled".into(), 1.0);
            }
            None => {
                summary.insert("settled".into(), 0.0);
            }
        }
        summary.insert("overshoot_percent".into(), figures.overshoot_percent);
        summary.insert("steady_state_error_rad".into(), figures.steady_state_error);
        let peak = trace
            .column("current_true")
            .unwrap_or_default()
            .iter()
            .fold(0.0f64, |m, i| m.max(i.abs()));
        summary.insert("current_peak_a".into(), peak);
    }
    summary
}

/// The figures of a run.
fn plots(chain: &ir::Chain, kind: Kind) -> Vec<PlotSpec> {
    let plot = |file: &str, title: &str, y_label: &str, series: Vec<Series>| PlotSpec {
        file_name: file.into(),
        title: title.into(),
        y_label: y_label.into(),
        series,
    };
    let mut plots = Vec::new();
    if chain.observers.reaction_torque.is_some() {
        plots.push(plot(
            "reaction_torque.png",
            "Reaction torque: estimate vs truth",
            "torque [N*m]",
            vec![
                Series::truth("tau_reac_true", "reaction torque, true"),
                Series::estimate(
                    "tau_reac_estimate",
                    "reaction torque, observer estimate",
                    "tau_reac_true",
                ),
            ],
        ));
    }
    let observers = &chain.observers;
    // Every scenario draws the motor current, with what it is compared with.
    let current_plot = |with: Option<Series>| {
        let mut series = vec![Series::truth("current_true", "motor current, true")];
        series.extend(with);
        plot("current.png", "Motor current", "current [A]", series)
    };
    match kind {
        Kind::FreeRun => {
            plots.push(plot(
                "velocity.png",
                "Free run: rotor velocity",
                "velocity [rad/s]",
                vec![
                    Series::truth("omega_motor_true", "rotor velocity, true"),
                    Series::measured("motor_velocity", "rotor velocity, measured"),
                ],
            ));
            plots.push(current_plot(Some(Series::measured(
                "current",
                "motor current, measured",
            ))));
        }
        Kind::RigidMotion => {
            plots.push(plot(
                "rigid_motion.png",
                "Rigid motion: estimate vs inertia-weighted centre",
                "angle [rad]",
                vec![
                    Series::reference("reference", "reference"),
                    Series::truth("theta_rigid_true", "rigid-motion angle, true"),
                    Series::estimate(
                        "theta_rigid_estimate",
                        "rigid-motion angle, estimate",
                        "theta_rigid_true",
                    ),
                ],
            ));
            plots.push(current_plot(Some(Series::measured(
                "current",
                "motor current, measured",
            ))));
        }
        Kind::PidStep(target) => {
            let mass = &chain.masses[target].name;
            let truth = format!("theta_{mass}_true");
            let mut series = vec![
                Series::reference("reference", "reference"),
                Series::truth(&truth, format!("{mass} angle, true")),
            ];
            if observers.position.is_some() {
                series.push(Series::estimate(
                    format!("theta_{mass}_recursive"),
                    format!("{mass} angle, recursive estimate"),
                    &truth,
                ));
            }
            if observers.model.is_some() {
                series.push(Series::estimate(
                    format!("theta_{mass}_model"),
                    format!("{mass} angle, model-observer estimate"),
                    &truth,
                ));
            }
            plots.push(plot(
                "response.png",
                &format!("PID step of {mass}: reference vs response"),
                "angle [rad]",
                series,
            ));
            plots.push(current_plot(Some(Series::reference(
                "current_command",
                "current command (PID output)",
            ))));
        }
        _ => {
            for (observer, present, words) in [
                (
                    "recursive",
                    observers.position.is_some(),
                    "recursive estimate",
                ),
                (
                    "model",
                    observers.model.is_some(),
                    "model-observer estimate",
                ),
            ] {
                if !present {
                    continue;
                }
                let mut series = Vec::new();
                for mass in &chain.masses {
                    let truth = format!("theta_{}_true", mass.name);
                    series.push(Series::truth(&truth, format!("{}, true", mass.name)));
                    series.push(Series::estimate(
                        format!("theta_{}_{observer}", mass.name),
                        format!("{}, {words}", mass.name),
                        truth,
                    ));
                }
                plots.push(plot(
                    &format!("positions_{observer}.png"),
                    &format!("Mass angles: {words} vs truth"),
                    "angle [rad]",
                    series,
                ));
            }
            plots.push(current_plot(None));
        }
    }
    plots
}

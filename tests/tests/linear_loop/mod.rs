//! The runtime's simulation of a chain's loop made linear, as the closed-loop analysis assumes,
//! for the tests that check the analysis against it (`chain_loop_analysis`, `chain_robustness`).
//!
//! Linear: no Coulomb friction (in the plant and in the reaction-torque observer's identified
//! friction), no current limit, and sensors without quantisation or noise whose velocity is
//! the backward difference. The runtime integrates the plant ODE (RK4) and steps its own
//! reference controller; nothing here calls the analysis.

use plantc_codegen::chain::analysis::ChainLoop;
use plantc_codegen::chain::design::design;
use plantc_dsl::ir::{Chain, Model, Plant};
use plantc_runtime::chain::controller::ChainController;
use plantc_runtime::chain::plant::ChainPlant;
use plantc_runtime::chain::run::{ChainRunOptions, CommandLaw, PeriodView, run_chain};
use plantc_runtime::chain::simulation::DEFAULT_INTEGRATOR;
use plantc_runtime::sensors::{SensorModel, VelocityMeasurement};

/// The current pulse, A (a small fraction of the limits the linearisation ignores).
pub const PULSE: f64 = 0.05;

/// The model of `source`, made linear (see the module docs).
pub fn linearised(source: &str) -> Model {
    let compiled = plantc_dsl::compile(source);
    let mut model = compiled.model.expect("the model compiles");
    let Plant::Chain(chain) = &mut model.plant else {
        panic!("not a chain")
    };
    for friction in [
        Some(&mut chain.actuator.friction),
        chain
            .observers
            .reaction_torque
            .as_mut()
            .map(|rtob| &mut rtob.friction),
    ]
    .into_iter()
    .flatten()
    {
        friction.coulomb = 0.0;
        friction.table = None;
    }
    chain.actuator.current_limit = f64::INFINITY;
    model
}

/// The chain of `model`.
pub fn chain_of(model: &Model) -> &Chain {
    match &model.plant {
        Plant::Chain(chain) => chain,
        Plant::Manipulator(_) => panic!("not a chain"),
    }
}

/// The analysis of `model`'s nominal loop.
pub fn analysis(model: &Model) -> ChainLoop {
    let chain = chain_of(model);
    let design = design(model, chain, &plantc_dsl::SourceMap::default()).expect("designs");
    ChainLoop::new(chain, &design).expect("composes")
}

fn linear_sensors() -> SensorModel {
    SensorModel {
        encoder_resolution: None,
        velocity: VelocityMeasurement::BackwardDifference,
        current_noise_rms: 0.0,
    }
}

/// A command law: reference `step`, the PID's command times `gain` plus `pulse` in the first
/// period. A `gain` other than 1 scales the loop at the actuator input, where the analysis
/// breaks it: the current sensor measures the scaled current that flows.
pub struct Law {
    /// The current added in the first period, A.
    pub pulse: f64,
    /// The reference, rad.
    pub step: f64,
    /// The factor on the PID's command.
    pub gain: f64,
}

impl CommandLaw for Law {
    fn reference(&mut self, _time: f64) -> f64 {
        self.step
    }
    fn command(&mut self, view: &PeriodView<'_>, _reference: f64) -> f64 {
        let pid = self.gain * view.controller.pid.map_or(0.0, |signals| signals.command);
        if view.time == 0.0 {
            pid + self.pulse
        } else {
            pid
        }
    }
}

/// `periods` of `model`'s controller (designed for `model`'s chain) running against the plant
/// `truth` under `law`.
pub fn simulate(
    model: &Model,
    truth: &Chain,
    law: &mut Law,
    periods: usize,
) -> plantc_runtime::trace::Trace {
    let chain = chain_of(model);
    let controller = ChainController::new(model, chain, chain.pid.clone()).expect("controller");
    let options = ChainRunOptions {
        sensors: linear_sensors(),
        seed: 0,
        integrator: DEFAULT_INTEGRATOR,
        progress: None,
    };
    run_chain(
        model,
        chain,
        ChainPlant::new(truth),
        controller,
        law,
        periods,
        &options,
    )
    .expect("runs")
}

/// How the runtime loop's response to a current pulse evolves with its command scaled by
/// `gain`, against the plant `truth`: the growth rate of the command's RMS from the window
/// ending at half the run to the window ending at its end (1/s, negative when it decays), and
/// the frequency of the oscillation in the last window, from the first and last of its zero
/// crossings (linearly interpolated), rad/s.
pub fn pulse_response_growth(
    model: &Model,
    truth: &Chain,
    gain: f64,
    seconds: f64,
    window: f64,
) -> (f64, f64) {
    let ts = model.sample_time;
    let periods = (seconds / ts).round() as usize;
    let trace = simulate(
        model,
        truth,
        &mut Law {
            pulse: PULSE,
            step: 0.0,
            gain,
        },
        periods,
    );
    let command = trace.column("current_command").expect("command column");
    let width = (window / ts).round() as usize;
    let rms = |end: usize| {
        let values = &command[end - width..end];
        (values.iter().map(|value| value * value).sum::<f64>() / width as f64).sqrt()
    };
    let growth = (rms(periods) / rms(periods / 2)).ln() / ((periods - periods / 2) as f64 * ts);
    let crossings: Vec<f64> = (periods - width..periods - 1)
        .filter(|&k| command[k].signum() != command[k + 1].signum())
        .map(|k| (k as f64 + command[k] / (command[k] - command[k + 1])) * ts)
        .collect();
    let frequency = match (crossings.first(), crossings.last()) {
        (Some(first), Some(last)) if crossings.len() > 2 => {
            std::f64::consts::PI * (crossings.len() - 1) as f64 / (last - first)
        }
        _ => 0.0,
    };
    (growth, frequency)
}

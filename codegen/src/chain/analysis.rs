//! The chain's closed loop: the sensorless PID with every block it runs, around the sampled
//! flexible chain, linearised and analysed.
//!
//! In: a chain (the *true* plant: for robustness studies it may differ from the one the design
//! was made for) and a finished [`ChainDesign`] with a PID. Out: [`ChainLoop`], the composed
//! discrete loop, and from it a [`LoopReport`] (poles, margins at the actuator input, predicted
//! step response) and each observer's estimate over its truth as a function of frequency.
//!
//! # The loop, sample by sample
//!
//! Every block is the discrete realisation `(Φ, Γ, C, D)` the generator emits, so whatever
//! the design derives (a new discretisation, a larger observer) is what is analysed. Around
//! them:
//!
//! * **Plant.** `M θ̈ + (C + D e₀e₀ᵀ) θ̇ + K θ = k_t e₀ i` (docs/THEORY.md §4.1; `D` the rotor's viscous
//!   friction), the current held over each period, discretised exactly (ZOH, whatever the
//!   model's `discretization`: it is physics, not a design choice). Outputs at sample `k`: the
//!   rotor angle and velocity, every mass angle and the first coupling's torque
//!   `τ_1 = B_1(θ̇_m − θ̇_1) + k_1(θ_m − θ_1)`.
//! * **Sensors.** The rotor angle exactly (encoder quantisation is noise, not dynamics); the
//!   velocity by backward difference `ω[k] = (θ_m[k] − θ_m[k−1])/Ts`, as a drive without a
//!   tachometer computes it (one state); the current measured at sample `k` is the current
//!   that flowed during the previous period (one state).
//! * **Controller** (docs/THEORY.md §6.3): `d̂ = DOB(i, ω)`,
//!   `τ̂ = RTOB(i, ω, f̂(ω_f))` with `ω_f` its friction-velocity filter's output, the PID's estimator fed `(θ_m, τ̂)` (recursive) or
//!   `(θ_m, ω, τ̂)` (model), then `u = k_p (r − θ̂) + k_i I + k_d ė + d̂/k_to` with
//!   `I[k+1] = I[k] + Ts (r − θ̂)[k]` and `ė` the derivative filter's output.
//! * **Linearisation.** The current limit is ignored (the nominal loop). Friction enters
//!   through its viscous part only, in the plant and in the RTOB's `f̂`: the Coulomb ramp and a
//!   friction table are disturbances the loop rejects, not dynamics (away from a standstill the
//!   Coulomb term has zero slope; at a standstill it is static friction, not a damper). The
//!   PID's conditional-integration anti-windup never acts without saturation.
//!
//! # What is reported
//!
//! * the poles of the whole closed loop (plant, sensors, the blocks on the feedback path);
//! * the loop broken at the actuator input: with the plant driven by an external current `w`
//!   alone, `L = −∂u/∂w` (`u` the controller's current command), so that closing `i = u + w`
//!   gives the sensitivity `S = 1/(1 + L) = ∂i/∂w`; its margins are [`Margins`];
//! * the predicted response of the true target angle to a unit reference step;
//! * each observer's estimate over the truth it estimates, both driven
//!   through the actuator (`τ̂_reac/τ_1`, `θ̂_c/θ_c`): the ratio is the same open or closed, since
//!   the closed loop multiplies both by `S`.

use nalgebra::{Complex, DMatrix};
use plantc_dsl::ir::{Chain, PositionEstimator, Uncertainty};

use super::design::{ChainDesign, PidDesign, closed_loop_observer};
use crate::discretize::{self, ContinuousSystem, DiscreteSystem};
use crate::loops::frequency::FrequencyResponse;
use crate::loops::interconnect::{
    Combination, Composite, InterconnectError, Interconnection, Signal,
};
use crate::loops::margins::{Margins, analysis_grid, margins};
use crate::loops::poles::{Pole, poles};
use crate::loops::report::{ChannelMargins, LoopReport, step_prediction};
use crate::loops::robust::{RobustReport, SAMPLE_SEED, analyse_box};

/// Lowest frequency of the analysis grids, rad/s.
pub const LOWEST_FREQUENCY: f64 = 1e-2;
/// Shortest horizon of the predicted step response, s.
pub const SHORTEST_STEP_HORIZON: f64 = 5.0;
/// Longest horizon of the predicted step response, s.
pub const LONGEST_STEP_HORIZON: f64 = 60.0;

/// The continuous chain plant, input the current, outputs `(θ_m, θ̇_m, θ_1 … θ_n, τ_1)`.
pub fn plant(chain: &Chain) -> ContinuousSystem {
    let masses = chain.masses.len();
    let nodes = masses + 1;
    let mut inertia = vec![chain.actuator.inertia];
    inertia.extend(chain.masses.iter().map(|mass| mass.inertia));
    let mut stiffness = DMatrix::<f64>::zeros(nodes, nodes);
    let mut damping = DMatrix::<f64>::zeros(nodes, nodes);
    for (index, coupling) in chain.couplings.iter().enumerate() {
        for (matrix, value) in [
            (&mut stiffness, coupling.stiffness),
            (&mut damping, coupling.damping),
        ] {
            matrix[(index, index)] += value;
            matrix[(index + 1, index + 1)] += value;
            matrix[(index, index + 1)] -= value;
            matrix[(index + 1, index)] -= value;
        }
    }
    damping[(0, 0)] += chain.actuator.friction.viscous;
    let mut a = DMatrix::<f64>::zeros(2 * nodes, 2 * nodes);
    for node in 0..nodes {
        a[(node, nodes + node)] = 1.0;
        for other in 0..nodes {
            a[(nodes + node, other)] = -stiffness[(node, other)] / inertia[node];
            a[(nodes + node, nodes + other)] = -damping[(node, other)] / inertia[node];
        }
    }
    let mut b = DMatrix::<f64>::zeros(2 * nodes, 1);
    b[(nodes, 0)] = chain.actuator.torque_constant / inertia[0];
    let mut c = DMatrix::<f64>::zeros(masses + 3, 2 * nodes);
    c[(0, 0)] = 1.0;
    c[(1, nodes)] = 1.0;
    for mass in 0..masses {
        c[(2 + mass, 1 + mass)] = 1.0;
    }
    let first = &chain.couplings[0];
    c[(masses + 2, 0)] = first.stiffness;
    c[(masses + 2, 1)] = -first.stiffness;
    c[(masses + 2, nodes)] = first.damping;
    c[(masses + 2, nodes + 1)] = -first.damping;
    ContinuousSystem {
        a,
        b,
        c,
        d: DMatrix::zeros(masses + 3, 1),
    }
}

/// The sensor that differences the sampled angle: input `θ[k]`, output `(θ[k] − θ[k−1])/Ts`.
pub fn backward_difference(sample_time: f64) -> DiscreteSystem {
    DiscreteSystem {
        phi: DMatrix::zeros(1, 1),
        gamma: DMatrix::from_element(1, 1, 1.0),
        c: DMatrix::from_element(1, 1, -1.0 / sample_time),
        d: DMatrix::from_element(1, 1, 1.0 / sample_time),
    }
}

/// One sample of delay: input `u[k]`, output `u[k−1]`.
pub fn unit_delay() -> DiscreteSystem {
    DiscreteSystem {
        phi: DMatrix::zeros(1, 1),
        gamma: DMatrix::from_element(1, 1, 1.0),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::zeros(1, 1),
    }
}

/// An observer's estimate and the true signal it estimates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EstimatePair {
    /// E.g. `reaction torque τ̂_reac/τ_1` or `model observer θ̂_m3/θ_m3`.
    pub label: String,
    /// The estimate.
    estimate: Signal,
    /// The truth.
    truth: Signal,
}

/// The composed loop; see the module docs.
#[derive(Debug, Clone)]
pub struct ChainLoop {
    /// Sample time, s.
    pub sample_time: f64,
    /// The controlled mass's name.
    pub target_name: String,
    description: String,
    closed: Composite,
    open: Composite,
    actuator: Signal,
    reference: Signal,
    closed_command: Signal,
    open_actuator: Signal,
    open_command: Signal,
    target_truth: Signal,
    estimates: Vec<EstimatePair>,
    /// Undamped natural frequencies of the true chain (rigid mode first), rad/s.
    pub chain_modes_rad_s: Vec<f64>,
}

/// The signals of one wiring of plant, sensors and controller.
struct Wired {
    graph: Interconnection,
    actuator: Signal,
    reference: Signal,
    command: Signal,
    target_truth: Signal,
    estimates: Vec<EstimatePair>,
}

/// Wires plant, sensors and controller; `closed` feeds the command back to the plant, and
/// `every_observer` adds the observers the PID does not use (for their transfer functions).
fn wire(
    chain: &Chain,
    design: &ChainDesign,
    pid: &PidDesign,
    closed: bool,
    every_observer: bool,
) -> Result<Wired, InterconnectError> {
    let ts = design.sample_time;
    let masses = chain.masses.len();
    let missing = |what: &str| InterconnectError(format!("the design has no {what}"));
    let mut graph = Interconnection::new();
    let actuator = graph.external();
    let reference = graph.external();

    let plant_system = discretize::zero_order_hold(&plant(chain), ts)
        .map_err(|_| InterconnectError("the plant's zero-order hold is not finite".to_owned()))?;
    let (plant_block, plant_out) = graph.block("plant", plant_system);
    let rotor_angle = plant_out[0];
    let truths = plant_out[2..2 + masses].to_vec();
    let coupling_torque = plant_out[masses + 2];
    let (velocity_block, velocity) = graph.block("velocity sensor", backward_difference(ts));
    graph.connect(velocity_block, 0, rotor_angle)?;
    let velocity = velocity[0];
    let (current_block, measured_current) = graph.block("current sensor", unit_delay());
    let measured_current = measured_current[0];

    let disturbance = match (&design.disturbance, pid.compensation_gain) {
        (Some(dob), Some(_)) => {
            let (block, out) = graph.block("disturbance observer", dob.system.clone());
            graph.connect_all(block, vec![measured_current.into(), velocity.into()])?;
            Some(out[0])
        }
        _ => None,
    };
    let rtob = design
        .reaction_torque
        .as_ref()
        .ok_or_else(|| missing("reaction-torque observer"))?;
    let (filter_block, friction_velocity) =
        graph.block("friction-velocity filter", rtob.friction_velocity.clone());
    graph.connect(filter_block, 0, velocity)?;
    let (rtob_block, rtob_out) = graph.block("reaction-torque observer", rtob.system.clone());
    graph.connect_all(
        rtob_block,
        vec![
            measured_current.into(),
            velocity.into(),
            Combination::new().term(friction_velocity[0], rtob.friction.viscous),
        ],
    )?;
    let reaction_torque = rtob_out[0];
    let mut estimates = vec![EstimatePair {
        label: "reaction torque τ̂_reac/τ_1".into(),
        estimate: reaction_torque,
        truth: coupling_torque,
    }];

    let uses_recursive = pid.estimator == PositionEstimator::Recursive;
    let mut recursive = None;
    if let Some(position) = design
        .position
        .as_ref()
        .filter(|_| every_observer || uses_recursive)
    {
        let (block, out) = graph.block("recursive position observer", position.system.clone());
        graph.connect_all(block, vec![rotor_angle.into(), reaction_torque.into()])?;
        for (index, name) in design.mass_names.iter().enumerate() {
            estimates.push(EstimatePair {
                label: format!("recursive observer θ̂_{name}/θ_{name}"),
                estimate: out[index],
                truth: truths[index],
            });
        }
        recursive = Some(out);
    }
    let mut model_positions = None;
    if let Some(model) = design
        .model
        .as_ref()
        .filter(|_| every_observer || !uses_recursive)
    {
        let system = closed_loop_observer(&model.plant, &model.gain, masses);
        let (block, out) = graph.block("model observer", system);
        graph.connect_all(
            block,
            vec![rotor_angle.into(), velocity.into(), reaction_torque.into()],
        )?;
        for (index, name) in design.mass_names.iter().enumerate() {
            estimates.push(EstimatePair {
                label: format!("model observer θ̂_{name}/θ_{name}"),
                estimate: out[index],
                truth: truths[index],
            });
        }
        model_positions = Some(out);
    }
    let positions = if uses_recursive {
        recursive.ok_or_else(|| missing("recursive position observer"))?
    } else {
        model_positions.ok_or_else(|| missing("model observer"))?
    };
    let estimate = positions[pid.target];

    // A term with a zero gain does not reach the command, so its block is left out: an unused
    // integrator would add a pole at z = 1 that is not a mode of the loop.
    let error = Combination::from(reference).term(estimate, -1.0);
    let rate = if pid.kd != 0.0 {
        let (block, out) = graph.block("derivative filter", pid.derivative_filter.clone());
        graph.connect(block, 0, estimate)?;
        Combination::from(out[0])
    } else {
        Combination::new()
    };
    let integral = if pid.ki != 0.0 {
        let integrator = DiscreteSystem {
            phi: DMatrix::from_element(1, 1, 1.0),
            gamma: DMatrix::from_element(1, 1, ts),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        };
        let (block, out) = graph.block("integrator", integrator);
        graph.connect(block, 0, error.clone())?;
        Combination::from(out[0])
    } else {
        Combination::new()
    };
    let compensation = pid.compensation_gain.unwrap_or(0.0);
    let (command_block, command) = graph.static_gain(
        "PID",
        DMatrix::from_row_slice(1, 4, &[pid.kp, pid.ki, pid.kd, compensation]),
    );
    let disturbance_input = disturbance.map_or_else(Combination::new, Combination::from);
    graph.connect_all(
        command_block,
        vec![error, integral, rate, disturbance_input],
    )?;
    let command = command[0];
    let flowing = if closed {
        Combination::from(command).term(actuator, 1.0)
    } else {
        Combination::from(actuator)
    };
    graph.connect(plant_block, 0, flowing.clone())?;
    graph.connect(current_block, 0, flowing)?;
    Ok(Wired {
        graph,
        actuator,
        reference,
        command,
        target_truth: truths[pid.target],
        estimates,
    })
}

impl ChainLoop {
    /// Composes the loop of `design`'s PID around the true plant `chain`.
    pub fn new(chain: &Chain, design: &ChainDesign) -> Result<Self, InterconnectError> {
        Self::compose(chain, design, true)
    }

    /// [`ChainLoop::new`]; `every_observer` adds the observers the PID does not use to the
    /// open loop, for [`ChainLoop::estimate_ratios`] (without them the loop gain is the same,
    /// from fewer states).
    fn compose(
        chain: &Chain,
        design: &ChainDesign,
        every_observer: bool,
    ) -> Result<Self, InterconnectError> {
        let pid = design
            .pid
            .as_ref()
            .ok_or_else(|| InterconnectError("the design has no PID".into()))?;
        let closed_wiring = wire(chain, design, pid, true, false)?;
        let open_wiring = wire(chain, design, pid, false, every_observer)?;
        let estimator = match pid.estimator {
            PositionEstimator::Recursive => "recursive position observer",
            PositionEstimator::Model => "model observer",
        };
        let target_name = design.mass_names[pid.target].clone();
        Ok(ChainLoop {
            sample_time: design.sample_time,
            description: format!(
                "sensorless PID of `{target_name}` on the {estimator}'s estimate, with the plant sampled every {} s, \
                 backward-differenced velocity and the current measured one period late; current limit ignored",
                design.sample_time
            ),
            target_name,
            closed: closed_wiring.graph.compose()?,
            open: open_wiring.graph.compose()?,
            actuator: closed_wiring.actuator,
            reference: closed_wiring.reference,
            closed_command: closed_wiring.command,
            open_actuator: open_wiring.actuator,
            open_command: open_wiring.command,
            target_truth: closed_wiring.target_truth,
            estimates: open_wiring.estimates,
            // `check` has already rejected a chain whose modes cannot be computed; the modes
            // only mark plots, so an empty list is the honest fallback.
            chain_modes_rad_s: plantc_dsl::facts::chain_modes(chain)
                .map(|modes| modes.frequencies_rad_s)
                .unwrap_or_default(),
        })
    }

    /// The closed loop's state matrix.
    pub fn closed_loop_matrix(&self) -> &DMatrix<f64> {
        &self.closed.system.phi
    }

    /// The closed loop from `(actuator disturbance, reference)` to the controller's command and
    /// the target's true angle; for tests that simulate it.
    pub fn closed_loop(&self) -> Result<DiscreteSystem, InterconnectError> {
        self.closed.select(
            &[self.actuator, self.reference],
            &[self.closed_command, self.target_truth],
        )
    }

    /// The loop gain `L` at the actuator input (see the module docs), prepared for evaluation.
    pub fn loop_gain(&self) -> Result<LoopGain, InterconnectError> {
        let open = self
            .open
            .select(&[self.open_actuator], &[self.open_command])?;
        Ok(LoopGain {
            response: FrequencyResponse::new(&open, self.sample_time),
        })
    }

    /// Each observer's estimate over its truth, prepared for evaluation.
    pub fn estimate_ratios(&self) -> Result<Vec<(String, EstimateRatio)>, InterconnectError> {
        self.estimates
            .iter()
            .map(|pair| {
                let system = self
                    .open
                    .select(&[self.open_actuator], &[pair.estimate, pair.truth])?;
                Ok((
                    pair.label.clone(),
                    EstimateRatio {
                        response: FrequencyResponse::new(&system, self.sample_time),
                    },
                ))
            })
            .collect()
    }

    /// The frequency grid the analysis uses, refined around the open- and closed-loop poles.
    pub fn grid(&self, closed_poles: &[Pole]) -> Vec<f64> {
        let mut all = closed_poles.to_vec();
        all.extend(poles(&self.open.system.phi, self.sample_time).unwrap_or_default());
        analysis_grid(self.sample_time, LOWEST_FREQUENCY, &all)
    }

    /// Analyses the loop; `with_step` adds the predicted step response (the costliest part).
    pub fn report(&self, with_step: bool) -> Result<LoopReport, InterconnectError> {
        let closed_poles = poles(self.closed_loop_matrix(), self.sample_time).ok_or_else(|| {
            InterconnectError("the closed loop's eigenvalues did not converge".into())
        })?;
        let spectral_radius = closed_poles
            .iter()
            .map(|pole| pole.modulus)
            .fold(0.0, f64::max);
        let stable = spectral_radius < crate::loops::report::UNSTABLE_MODULUS;
        let loop_gain = self.loop_gain()?;
        let grid = self.grid(&closed_poles);
        let channel_margins: Margins = margins(&|omega| loop_gain.at(omega), &grid);
        let step = if with_step && stable {
            let slowest = closed_poles
                .iter()
                .map(|pole| pole.decay_rate)
                .fold(f64::INFINITY, f64::min);
            let horizon = (10.0 / slowest).clamp(SHORTEST_STEP_HORIZON, LONGEST_STEP_HORIZON);
            let transfer = self
                .closed
                .select(&[self.reference], &[self.target_truth])?;
            Some(step_prediction(&transfer, self.sample_time, horizon))
        } else {
            None
        };
        Ok(LoopReport {
            description: self.description.clone(),
            stable,
            spectral_radius,
            poles: closed_poles,
            channels: vec![ChannelMargins {
                channel: "motor current".into(),
                margins: channel_margins,
            }],
            step,
        })
    }
}

/// The loop of `design`'s PID — the nominal design, what is generated — around every plant of
/// the uncertainty box `boxes` of `chain`: its vertices and `samples` interior points of the
/// seeded sample of [`crate::loops::robust`] (`check` analyses
/// [`crate::loops::robust::INTERIOR_SAMPLES`]; `docs/THEORY.md` §6.6).
pub fn over_box(
    chain: &Chain,
    boxes: &[Uncertainty],
    design: &ChainDesign,
    samples: usize,
) -> Result<RobustReport, InterconnectError> {
    analyse_box(boxes, samples, SAMPLE_SEED, |values| {
        let mut truth = chain.clone();
        for (range, value) in boxes.iter().zip(values) {
            range.parameter.set(&mut truth, *value);
        }
        ChainLoop::compose(&truth, design, false)?.report(false)
    })
}

/// `L(e^{jωTs})` at the actuator input.
#[derive(Debug, Clone)]
pub struct LoopGain {
    response: FrequencyResponse,
}

impl LoopGain {
    /// `L` at `omega` rad/s.
    pub fn at(&self, omega: f64) -> Complex<f64> {
        -self.response.siso(omega)
    }
}

/// An observer's estimate over its truth as functions of frequency.
#[derive(Debug, Clone)]
pub struct EstimateRatio {
    response: FrequencyResponse,
}

impl EstimateRatio {
    /// `estimate/truth` at `omega` rad/s.
    pub fn at(&self, omega: f64) -> Complex<f64> {
        let values = self.response.at(omega);
        values[(0, 0)] / values[(1, 0)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::design::design;
    use crate::chain::test_models::three_inertia_model;
    use plantc_dsl::ir::Plant;

    fn chain_of(model: &plantc_dsl::ir::Model) -> &Chain {
        match &model.plant {
            Plant::Chain(chain) => chain,
            Plant::Manipulator(_) => unreachable!(),
        }
    }

    fn with_gains(kp: f64, ki: f64, kd: f64) -> plantc_dsl::ir::Model {
        let mut model = three_inertia_model();
        if let Plant::Chain(chain) = &mut model.plant {
            let pid = chain.pid.as_mut().expect("a PID");
            (pid.kp, pid.ki, pid.kd) = (kp, ki, kd);
        }
        model
    }

    #[test]
    fn the_shipped_loop_is_stable_and_the_papers_disturbance_observer_is_not() {
        let model = three_inertia_model();
        let chain = chain_of(&model);
        let designed = design(&model, chain, &plantc_dsl::SourceMap::default()).expect("designs");
        let report = designed.analysis.as_ref().expect("analysed");
        assert!(report.stable && report.spectral_radius < 1.0);
        // Recomposing the loop gives the same report: the design analysed its own blocks.
        let again = ChainLoop::new(chain, &designed)
            .expect("composes")
            .report(true)
            .expect("reports");
        assert_eq!(&again, report);
        let step = report.step.expect("a step prediction");
        assert!((step.final_value - 1.0).abs() < 1e-3, "{step:?}");

        // The rotor alone as the DOB's nominal inertia cancels the chain's reaction torque
        // (docs/THEORY.md §6.4): the same PID no longer stabilises the loop.
        let mut model = three_inertia_model();
        if let Plant::Chain(chain) = &mut model.plant {
            let rotor = chain.actuator.inertia;
            let dob = chain.observers.disturbance.as_mut().expect("a DOB");
            (dob.nominal_inertia, dob.bandwidth) = (rotor, 100.0);
        }
        let diagnostics = design(&model, chain_of(&model), &plantc_dsl::SourceMap::default())
            .expect_err("an unstable loop is rejected");
        assert_eq!(diagnostics[0].code, plantc_dsl::codes::UNSTABLE_LOOP);
        assert!(
            diagnostics[0].message.contains("growing"),
            "{}",
            diagnostics[0].message
        );
    }

    #[test]
    fn the_reaction_torque_estimate_follows_its_truth_below_its_bandwidth() {
        let model = with_gains(0.05, 0.0, 0.05);
        let chain = chain_of(&model);
        let designed = design(&model, chain, &plantc_dsl::SourceMap::default()).expect("designs");
        let analysed = ChainLoop::new(chain, &designed).expect("composes");
        let ratios = analysed.estimate_ratios().expect("ratios");
        let (label, ratio) = &ratios[0];
        assert!(label.starts_with("reaction torque"), "{label}");
        // τ̂_reac ≈ LPF_100(τ_1) seen through sensors one period late (the measured current):
        // at 1 rad/s the phase is −atan(1/100) − 1 rad/s · 1 ms and the magnitude
        // 1/√(1 + 1e-4). Measured 6.4e-4 below that magnitude and 1.5e-5 rad off that phase.
        let value = ratio.at(1.0);
        let phase = -(0.01_f64).atan() - 1e-3;
        assert!((value.arg() - phase).abs() < 1e-4, "{value}");
        assert!(
            (value.norm() * (1.0_f64 + 1e-4).sqrt() - 1.0).abs() < 1e-3,
            "{value}"
        );
    }
}

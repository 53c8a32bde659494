//! Reference observers of the chain in noise-free simulation.

use nalgebra::{Complex, DMatrix, DVector};
use plantc_dsl::ir;
use plantc_runtime::chain::fixtures::{chain_of, three_inertia, two_inertia};
use plantc_runtime::chain::lti::ContinuousSystem;
use plantc_runtime::chain::model_observer::ModelObserver;
use plantc_runtime::chain::observers::{DisturbanceObserver, ReactionTorqueObserver};
use plantc_runtime::chain::plant::{ChainPlant, ExternalTorque};
use plantc_runtime::chain::position_observer::{RecursivePositionObserver, continuous_system};
use plantc_runtime::chain::simulation::{ChainSimulation, IntegratorChoice};
use plantc_runtime::integrate::{AdaptiveOptions, DormandPrince, OdeSystem};

const INTEGRATOR: IntegratorChoice = IntegratorChoice::Rk4 { substeps: 20 };

/// The three-inertia chain with the rotor decoupled (a coupling of 1e-9 N·m/rad) and no
/// friction: the rotor alone, so the only disturbance is the load torque. The disturbance
/// observer's nominal inertia is that rotor's (the shipped model's is the whole chain, which
/// the decoupled rotor no longer drives), at the paper's 100 rad/s.
fn free_rotor() -> (ir::Model, ir::Chain) {
    let model = three_inertia();
    let mut chain = chain_of(&model).expect("chain").clone();
    chain.couplings[0] = ir::Coupling {
        stiffness: 1e-9,
        damping: 0.0,
    };
    chain.actuator.friction = ir::Friction::NONE;
    let dob = chain.observers.disturbance.as_mut().expect("dob");
    dob.nominal_inertia = chain.actuator.inertia;
    dob.bandwidth = 100.0;
    (model, chain)
}

#[test]
fn dob_tracks_a_step_load_with_its_first_order_response() {
    let (model, chain) = free_rotor();
    let dob_parameters = chain.observers.disturbance.clone().expect("dob");
    let bandwidth = dob_parameters.bandwidth;
    let (load, load_time) = (5e-3, 0.1);
    let mut plant = ChainPlant::new(&chain);
    // A load opposing positive motion, switched on at 0.1 s: d = +5 mN·m.
    plant.external_torques.push(ExternalTorque {
        node: 0,
        torque: Box::new(move |t| if t >= load_time { -load } else { 0.0 }),
    });
    let sample_time = model.sample_time;
    let mut simulation = ChainSimulation::new(plant, sample_time, INTEGRATOR);
    let mut dob =
        DisturbanceObserver::new(&dob_parameters, sample_time, model.discretization).expect("dob");
    // A velocity loop holds the rotor near rest (ω_v = 300 rad/s on the nominal inertia),
    // without disturbance compensation, so the DOB's output does not act on the plant.
    let velocity_gain =
        300.0 * dob_parameters.nominal_inertia / dob_parameters.nominal_torque_constant;
    let mut previous_current = 0.0;
    let mut worst: f64 = 0.0;
    for period in 0..400 {
        let time = period as f64 * sample_time;
        let velocity = simulation.state()[4];
        let estimate = dob.step(previous_current, velocity);
        if time >= load_time {
            // The load enters between samples; the sample at t_step already sees none of it.
            let expected = load * (1.0 - (-bandwidth * (time - load_time)).exp());
            worst = worst.max((estimate - expected).abs() / load);
        }
        previous_current = simulation
            .advance(-velocity_gain * velocity)
            .expect("integrates");
    }
    println!(
        "DOB step response: worst deviation from 1 − e^(−g t): {:.3} % of the step",
        100.0 * worst
    );
    // Sampling costs accuracy of order g Ts = 0.1: the filter input is held over a sample
    // while the rotor's velocity changes, and the measured current lags by one sample. For a
    // velocity ramp the ZOH filter's steady bias is g Ts/(1 − e^{−g Ts}) − 1 = 5.08 %; measured
    // 5.05 % here. Bound: 6 %.
    assert!(worst < 0.06, "worst deviation {worst}");
}

/// Drives `model`'s plant with `current(t)` for `periods` and returns, per period, the state
/// and the current that flowed during the previous period.
fn drive(
    model: &ir::Model,
    periods: usize,
    current: impl Fn(f64) -> f64,
) -> (ChainPlant, Vec<(DVector<f64>, f64)>) {
    let chain = chain_of(model).expect("chain");
    let mut simulation =
        ChainSimulation::new(ChainPlant::new(chain), model.sample_time, INTEGRATOR);
    let mut samples = Vec::with_capacity(periods);
    let mut previous = 0.0;
    for period in 0..periods {
        samples.push((simulation.state().clone(), previous));
        previous = simulation
            .advance(current(period as f64 * model.sample_time))
            .expect("integrates");
    }
    (ChainPlant::new(chain), samples)
}

/// Frequency response `C (jω − A)⁻¹ B + D` of a continuous system, per (output, input).
fn frequency_response(system: &ContinuousSystem, omega: f64) -> DMatrix<Complex<f64>> {
    let states = system.a.nrows();
    let complex = |matrix: &DMatrix<f64>| matrix.map(|v| Complex::new(v, 0.0));
    let resolvent = (DMatrix::<Complex<f64>>::identity(states, states) * Complex::new(0.0, omega)
        - complex(&system.a))
    .try_inverse()
    .expect("jω is not an eigenvalue");
    complex(&system.c) * resolvent * complex(&system.b) + complex(&system.d)
}

#[test]
fn recursive_observer_realisation_matches_the_recursion_of_its_definition() {
    let model = three_inertia();
    let mut chain = chain_of(&model).expect("chain").clone();
    // Also cover a coupling without damping (a static 1/k instead of a lag).
    chain.couplings[1].damping = 0.0;
    let derivative_bandwidth = 2000.0;
    let system = continuous_system(&chain, derivative_bandwidth).expect("realisation");
    for omega in [0.1, 10.0, 50.0, 100.0, 1000.0, 3000.0] {
        let s = Complex::new(0.0, omega);
        let response = frequency_response(&system, omega);
        let derivative = s * derivative_bandwidth / (s + derivative_bandwidth);
        // Transfer functions from (θ_m, τ̂) of θ_c and τ_c, by the recursion itself.
        let one = Complex::new(1.0, 0.0);
        let mut position = [one, Complex::new(0.0, 0.0)];
        let mut torque = [Complex::new(0.0, 0.0), one];
        for (index, (mass, coupling)) in chain.masses.iter().zip(&chain.couplings).enumerate() {
            let compliance = one / (s * coupling.damping + coupling.stiffness);
            for input in 0..2 {
                position[input] -= torque[input] * compliance;
                let expected = position[input];
                let actual = response[(index, input)];
                assert!(
                    (actual - expected).norm() <= 1e-9 * expected.norm().max(1.0),
                    "ω = {omega}, mass {index}, input {input}: {actual} vs {expected}"
                );
                torque[input] -= derivative * derivative * position[input] * mass.inertia;
            }
        }
    }
}

/// `ẋ = A x + B u` with `u` linear from `from` at `start` to `to` one sample later, for the
/// adaptive integrator.
struct InterpolatedInput<'a> {
    system: &'a ContinuousSystem,
    start: f64,
    sample_time: f64,
    from: DVector<f64>,
    to: DVector<f64>,
}

impl OdeSystem for InterpolatedInput<'_> {
    fn derivative(&self, time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
        let fraction = (time - self.start) / self.sample_time;
        let input = &self.from + (&self.to - &self.from) * fraction;
        derivative.copy_from(&(&self.system.a * state + &self.system.b * input));
    }
}

#[test]
fn recursive_observer_discretisation_is_exact_for_inputs_linear_between_samples() {
    let model = three_inertia();
    let chain = chain_of(&model).expect("chain").clone();
    let parameters = chain.observers.position.clone().expect("position observer");
    let system = continuous_system(&chain, parameters.derivative_bandwidth).expect("realisation");
    let mut observer = RecursivePositionObserver::new(
        &chain,
        &parameters,
        model.sample_time,
        model.discretization,
    )
    .expect("observer");
    assert_eq!(model.discretization, ir::Discretization::Zoh);
    let options = AdaptiveOptions {
        relative_tolerance: 1e-12,
        absolute_tolerance: 1e-15,
        ..AdaptiveOptions::default()
    };
    let mut integrator = DormandPrince::new(system.a.nrows(), options);
    let mut state = DVector::zeros(system.a.nrows());
    let sampled = |period: usize| {
        let time = period as f64 * model.sample_time;
        DVector::from_vec(vec![0.3 * (13.0 * time).sin(), 0.05 * (71.0 * time).sin()])
    };
    let (mut worst, mut scale): (f64, f64) = (0.0, 0.0);
    for period in 0..200 {
        let time = period as f64 * model.sample_time;
        let input = sampled(period);
        let discrete = observer.step(input[0], input[1]);
        let continuous = &system.c * &state + &system.d * &input;
        worst = worst.max((&discrete - &continuous).amax());
        scale = scale.max(continuous.amax());
        let interpolated = InterpolatedInput {
            system: &system,
            start: time,
            sample_time: model.sample_time,
            from: input,
            to: sampled(period + 1),
        };
        integrator
            .integrate(&interpolated, time, time + model.sample_time, &mut state)
            .expect("integrates");
    }
    println!(
        "recursive observer: first-order-hold block vs integrated definition, worst difference \
         {worst:e} rad of {scale:e} rad"
    );
    // The observer's gain reaches 1e4 at these frequencies (the output is 1e4 times the
    // input), so the integrator's 1e-12 relative state error shows up amplified; 1e-8 of the
    // output still separates a correct Φ, Γ, D from any wrong one (a zero-order hold is off
    // by a sample of the input's travel) by orders of magnitude.
    assert!(worst < 1e-8 * scale, "{worst} of {scale}");
}

#[test]
fn model_observer_designs_are_stable_and_converge_on_exact_inputs() {
    for model in [three_inertia(), two_inertia()] {
        let chain = chain_of(&model).expect("chain").clone();
        let masses = chain.masses.len();
        // Poles of the masses' states from a fifth of the chain's fastest mode up to 0.7
        // times it, and the reaction-torque filter state at its own pole (the front end's
        // default). The observer measures the low-passed shaft torque, so a fast design
        // amplifies the ZOH input mismatch (below) through large gains: on these inputs poles
        // from 1× to 3.5× the fastest mode give 1.4e-2 rad on three-inertia, eight samples of
        // travel; the ring-modes tests use poles of this order too.
        let fastest_mode = *ChainPlant::new(&chain)
            .natural_frequencies()
            .last()
            .expect("modes");
        let filter_bandwidth = chain
            .observers
            .reaction_torque
            .as_ref()
            .expect("rtob")
            .bandwidth;
        let luenberger = ir::ModelObserverMethod::Luenberger {
            poles: (0..2 * masses)
                .map(|k| 0.2 * fastest_mode * (1.0 + 0.5 * k as f64))
                .chain([filter_bandwidth])
                .collect(),
        };
        let kalman = chain
            .observers
            .model
            .clone()
            .expect("model observer")
            .method;
        for method in [kalman, luenberger.clone()] {
            let mut observer =
                ModelObserver::new(&chain, &method, model.sample_time, model.discretization)
                    .expect("design");
            let radii = observer.error_dynamics_radii();
            assert!(radii[0] < 1.0, "{radii:?}");
            if let ir::ModelObserverMethod::Luenberger { poles } = &method {
                let mut expected: Vec<f64> = poles
                    .iter()
                    .map(|p| (-p * model.sample_time).exp())
                    .collect();
                expected.sort_by(|a, b| b.total_cmp(a));
                // Ackermann inverts an observability matrix (that of Φ has condition 6e10 for
                // three-inertia; the runtime's scaled δ-operator one far less), so the gain
                // carries rounding, which the non-normal closed-loop matrix amplifies in its
                // eigenvalues: measured 3e-9 (three-inertia) and 6e-12 (two-inertia); faster
                // poles (1× to 3.5× the fastest mode) place only to 5e-5. Bound: 1e-6.
                let states = observer.phi.nrows();
                let mut observability = DMatrix::zeros(states, states);
                let mut row = observer.c.clone();
                for index in 0..states {
                    observability.row_mut(index).copy_from(&row.row(0));
                    row = &row * &observer.phi;
                }
                let singular = observability.singular_values();
                let condition = singular.max() / singular.min();
                let worst_pole = radii
                    .iter()
                    .zip(&expected)
                    .map(|(radius, target)| (radius - target).abs())
                    .fold(0.0, f64::max);
                println!(
                    "{}: Luenberger poles placed to {worst_pole:e} (observability condition {condition:e})",
                    model.name
                );
                assert!(worst_pole < 1e-6, "{radii:?} vs {expected:?}");
            }
            let periods = (2.0 / model.sample_time) as usize;
            let (plant, samples) = drive(&model, periods, |t| {
                0.3 * (20.0 * t).sin() + 0.2 * (t * 7.0).cos()
            });
            // The exact measurement is the shaft torque through the reaction-torque observer's
            // low-pass g/(s + g), here integrated exactly for a torque that is linear between
            // samples (first-order hold: z⁺ = a z + (1 − a) τ + (1 − (1 − a)/(g Ts)) Δτ), which
            // differs from the smooth truth by O(Ts² τ̈).
            let bandwidth = chain
                .observers
                .reaction_torque
                .as_ref()
                .expect("rtob")
                .bandwidth;
            let decay = (-bandwidth * model.sample_time).exp();
            let slope_gain = 1.0 - (1.0 - decay) / (bandwidth * model.sample_time);
            let torques: Vec<f64> = samples
                .iter()
                .map(|(state, _)| plant.coupling_torque(state, 0))
                .collect();
            let mut filtered = vec![0.0; torques.len()];
            for k in 1..torques.len() {
                filtered[k] = decay * filtered[k - 1]
                    + (1.0 - decay) * torques[k - 1]
                    + slope_gain * (torques[k] - torques[k - 1]);
            }
            let (mut worst, mut fastest): (f64, f64) = (0.0, 0.0);
            for (period, (state, _)) in samples.iter().enumerate() {
                let nodes = masses + 1;
                fastest = fastest.max(state[nodes].abs());
                let estimate = observer.step(state[0], state[nodes], filtered[period]);
                if period as f64 * model.sample_time >= 1.0 {
                    for mass in 0..masses {
                        worst = worst.max((estimate[mass] - state[mass + 1]).abs());
                    }
                }
            }
            let one_sample_of_travel = fastest * model.sample_time;
            println!(
                "{} {method:?}: worst error on exact inputs after 1 s {worst:e} rad \
                 (one sample of rotor travel: {one_sample_of_travel:e} rad)",
                model.name
            );
            // The observer's model is the plant's exactly; what is left is the forgotten
            // initial error and the ZOH of the rotor input: the model holds (θ_m, θ̇_m) over a
            // sample while the true rotor moves on, an error of order half a sample of travel,
            // amplified by slow observer poles and by large gains. Measured: three-inertia
            // 5.7e-4 (Kalman) and 5.9e-4 rad (Luenberger) of 1.7e-3; two-inertia 4.8e-3 and
            // 3.9e-3 rad of 1.1e-2. Bound: one sample of travel.
            assert!(
                worst < one_sample_of_travel,
                "{worst} vs {one_sample_of_travel}"
            );
        }
    }
}

#[test]
fn rtob_error_on_the_three_inertia_chain() {
    let model = three_inertia();
    let chain = chain_of(&model).expect("chain").clone();
    let parameters = chain.observers.reaction_torque.clone().expect("rtob");
    let mut rtob =
        ReactionTorqueObserver::new(&parameters, model.sample_time, model.discretization)
            .expect("rtob");
    let bandwidth = parameters.bandwidth;
    // The ring-modes excitation: a 0.6 A chirp from 10 to 400 rad/s over 2.5 s.
    let (start, end, sweep_time) = (10.0, 400.0, 2.5);
    let periods = (3.0 / model.sample_time) as usize;
    let (plant, samples) = drive(&model, periods, |t| {
        if t < sweep_time {
            0.6 * (start * t + 0.5 * (end - start) / sweep_time * t * t).sin()
        } else {
            0.0
        }
    });
    let nodes = chain.masses.len() + 1;
    let alpha = (-bandwidth * model.sample_time).exp();
    let mut lagged_truth = 0.0;
    let (mut raw_sum, mut lagged_sum, mut truth_sum, mut count) = (0.0, 0.0, 0.0, 0usize);
    let (mut raw_max, mut lagged_max): (f64, f64) = (0.0, 0.0);
    for (period, (state, previous_current)) in samples.iter().enumerate() {
        let estimate = rtob.step(*previous_current, state[nodes]);
        let truth = plant.coupling_torque(state, 0);
        if period as f64 * model.sample_time >= 0.2 {
            raw_sum += (estimate - truth).powi(2);
            lagged_sum += (estimate - lagged_truth).powi(2);
            truth_sum += truth * truth;
            count += 1;
            raw_max = raw_max.max((estimate - truth).abs());
            lagged_max = lagged_max.max((estimate - lagged_truth).abs());
        }
        // The truth seen through the observer's own first-order filter (discretised alike).
        lagged_truth = alpha * lagged_truth + (1.0 - alpha) * truth;
    }
    let count = count as f64;
    let (raw_rms, lagged_rms, truth_rms) = (
        (raw_sum / count).sqrt(),
        (lagged_sum / count).sqrt(),
        (truth_sum / count).sqrt(),
    );
    println!(
        "RTOB on three-inertia, chirp 10-400 rad/s, noise-free: true tau_reac rms {truth_rms:.4e} N*m; \
         error vs truth rms {raw_rms:.4e} max {raw_max:.4e}; error vs LPF_g(truth) rms {lagged_rms:.4e} max {lagged_max:.4e}"
    );
    // The estimate is LPF_g(τ_reac) up to sampling: against the filtered truth the error is a
    // few percent (measured 6.558e-3 of 1.267e-1 N·m rms, 5.18 %; bound 10 % above, the run is
    // deterministic and noise-free); against the raw truth the filter's lag at the modes
    // (50–270 rad/s against g = 100 rad/s) dominates (measured 1.188e-1 N·m, 93.8 %).
    assert!(
        lagged_rms < 0.057 * truth_rms,
        "{lagged_rms} vs {truth_rms}"
    );
    assert!(
        raw_rms > lagged_rms,
        "the raw error includes the filter lag"
    );
}

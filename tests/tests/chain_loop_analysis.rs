//! The closed-loop analysis of codegen against the runtime's simulation of the same loop, for
//! every chain model in `models/` with a PID.
//!
//! The analysis (`plantc_codegen::chain::analysis`) composes the generated blocks' discrete
//! realisations with the exactly discretised plant and the sensors' sampling, and reports the
//! loop's poles. The runtime knows nothing of that: it integrates the plant ODE (RK4), samples
//! it with its sensors and steps its own reference controller. Two independent checks:
//!
//! * **Impulse response.** A one-period current pulse hits the runtime loop at rest; the
//!   controller's current command is recorded and its decay and oscillation fitted by the
//!   matrix-pencil method (Hua & Sarkar 1990: the signal is a sum of damped exponentials
//!   `Σ a_i z_iᵏ`; the shift invariance of its Hankel matrix's dominant right singular vectors
//!   gives the `z_i`). Every mode the fit finds with a visible amplitude must be a pole of the
//!   analysis, in natural frequency and damping.
//! * **Step response.** The analysis' reference-to-target transfer, simulated, must reproduce
//!   the runtime's true target angle after a reference step sample for sample (and its
//!   actuator-to-command transfer the command after the current pulse).
//! * **Gain margin.** The runtime loop with its command scaled just below and just above the
//!   critical factor the analysis' gain margin names must decay and grow, oscillating at the
//!   analysed phase crossover.
//!
//! Both runs make the runtime loop linear, as the analysis assumes: no Coulomb friction (in the
//! plant and in the reaction-torque observer's identified friction), no current limit, and
//! sensors without quantisation or noise whose velocity is the backward difference.

use nalgebra::{Complex, DMatrix, DVector};
use plantc_codegen::loops::margins::GainDirection;
use plantc_dsl::ir::Model;
use plantc_tests::compare;

use crate::linear_loop::{
    Law, PULSE, analysis, chain_of, linearised, pulse_response_growth, simulate,
};

/// Every `DECIMATION`-th sample enters the fit, so the Hankel matrix stays small; the fitted
/// poles are then `z^DECIMATION`.
const DECIMATION: usize = 4;
/// Singular values below this fraction of the largest are noise (the RK4 integration error is
/// about 1e-10 of the signal).
const RANK_TOLERANCE: f64 = 1e-8;
/// The fit starts this long after the pulse, s (a duration, so that both sample times skip the
/// same transient). The first milliseconds are dominated by the fastest modes (the observers'
/// filters, the sensors' delays), which decimation aliases and whose integration error is
/// largest relative to their few samples. Fitted from the first sample on, they bias the slow
/// modes of three-inertia by up to 5e-3. Fitted from 5 ms on (twenty periods of two-inertia's
/// 0.25 ms), two-inertia's real 205.50 rad/s mode came out at 205.17 rad/s (1.6e-3), beside
/// the real pair at 1000 and 1003.4 rad/s (the reaction-torque filter and a Kalman error
/// mode, z⁴ = 0.3679 and 0.3665 once decimated), which still carried e⁻⁵ of its amplitude.
/// The reaction-torque observer's friction-velocity filter has the observer's own pole and
/// feeds it (the viscous term): a defective pair, whose `t e^{−g t}` term no sum of
/// exponentials fits. On three-inertia (g = 100 rad/s) it still carries 1.5e-3 of the signal
/// at 30 ms and pulled the real 125.86 rad/s mode to 125.25 (4.9e-3), at 60 ms to 124.60. From
/// 200 ms on it is below [`RANK_TOLERANCE`], and every visible fitted mode agrees with the
/// analysis to 5.3e-11 (three-inertia: 90.97, 49.83, 16.51, 3.22 and 2.08 rad/s) and 8.3e-6
/// (two-inertia: 50.53, 8.89 and 2.71 rad/s; its 205.5 rad/s mode has decayed by then).
const SKIP: f64 = 200e-3;
/// A fitted mode counts as visible when its share of the signal's energy is at least this.
const VISIBLE_ENERGY: f64 = 1e-6;
/// Agreement required between a fitted mode and the analysis pole it matches: relative
/// distance in the continuous-time plane, `|s_fit − s| / |s|`.
const POLE_TOLERANCE: f64 = 1e-4;

/// Modes `(z, energy share)` of `signal` by the matrix-pencil method.
fn matrix_pencil(signal: &[f64]) -> Vec<(Complex<f64>, f64)> {
    let n = signal.len();
    let pencil = n / 3;
    let rows = n - pencil;
    let hankel = DMatrix::from_fn(rows, pencil + 1, |row, column| signal[row + column]);
    let svd = hankel.clone().svd(false, true);
    let largest = svd.singular_values.max();
    let order = svd
        .singular_values
        .iter()
        .filter(|value| **value > RANK_TOLERANCE * largest)
        .count();
    let v_t = svd.v_t.expect("right singular vectors");
    // V (pencil+1 × order): columns are the dominant right singular vectors.
    let v = v_t.rows(0, order).transpose();
    let first = v.rows(0, pencil).into_owned();
    let second = v.rows(1, pencil).into_owned();
    let shift = first.pseudo_inverse(1e-14).expect("pseudo-inverse") * second;
    // V's rows obey v[k+1] = v[k] Zᵀ-ish; the eigenvalues of the shift are the poles.
    let poles: Vec<Complex<f64>> = shift.complex_eigenvalues().iter().copied().collect();
    // Amplitudes by least squares, then each mode's energy Σ_k |a z^k|².
    let basis = DMatrix::<Complex<f64>>::from_fn(n, poles.len(), |k, i| poles[i].powu(k as u32));
    let values =
        DVector::<Complex<f64>>::from_iterator(n, signal.iter().map(|v| Complex::new(*v, 0.0)));
    let amplitudes = basis
        .clone()
        .svd(true, true)
        .solve(&values, 1e-14)
        .expect("amplitudes");
    let energies: Vec<f64> = (0..poles.len())
        .map(|i| {
            (0..n)
                .map(|k| (amplitudes[i] * poles[i].powu(k as u32)).norm_sqr())
                .sum()
        })
        .collect();
    let total: f64 = energies.iter().sum();
    poles
        .into_iter()
        .zip(energies)
        .map(|(z, energy)| (z, energy / total))
        .collect()
}

/// `ln(z)/Ts` on the principal branch.
fn continuous(z: Complex<f64>, sample_time: f64) -> Complex<f64> {
    z.ln() / sample_time
}

/// Relative distance between a fitted continuous pole `fitted` (from decimated samples, so
/// known only up to multiples of `2π/(DECIMATION Ts)` in frequency) and an analysed one.
fn alias_distance(fitted: Complex<f64>, analysed: Complex<f64>, sample_time: f64) -> f64 {
    let period = std::f64::consts::TAU / (DECIMATION as f64 * sample_time);
    let mut difference = fitted - analysed;
    difference.im -= period * (difference.im / period).round();
    difference.norm() / analysed.norm()
}

fn check_impulse_response(source: &str, seconds: f64) {
    let model = linearised(source);
    let loop_analysis = analysis(&model);
    let report = loop_analysis.report(false).expect("analyses");
    assert!(
        report.stable,
        "the nominal loop of the test model is stable"
    );
    let ts = model.sample_time;
    let periods = (seconds / ts).round() as usize;
    let command = pulse_response(&model, periods);
    // The free response of the loop, from `SKIP` after the pulse on.
    let skip = (SKIP / ts).round() as usize;
    let signal: Vec<f64> = command[skip..]
        .iter()
        .step_by(DECIMATION)
        .copied()
        .collect();
    let fitted = matrix_pencil(&signal);
    let decimated_ts = ts * DECIMATION as f64;
    let analysed: Vec<Complex<f64>> = report
        .poles
        .iter()
        .map(|pole| continuous(pole.z(), ts))
        .collect();
    let visible: Vec<&(Complex<f64>, f64)> = fitted
        .iter()
        .filter(|(z, energy)| *energy >= VISIBLE_ENERGY && z.im >= 0.0)
        .collect();
    assert!(!visible.is_empty(), "the fit finds no mode");
    for (z, energy) in &visible {
        let s = continuous(*z, decimated_ts);
        let (distance, nearest) = analysed
            .iter()
            .flat_map(|pole| [*pole, pole.conj()])
            .map(|pole| (alias_distance(s, pole, ts), pole))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("the analysis has poles");
        eprintln!(
            "fitted ω_n {:.6} rad/s ζ {:.6} (energy {energy:.2e}); analysis ω_n {:.6} ζ {:.6}; relative distance {distance:.2e}",
            s.norm(),
            -s.re / s.norm(),
            nearest.norm(),
            -nearest.re / nearest.norm()
        );
        assert!(
            distance < POLE_TOLERANCE,
            "fitted mode s = {s} is no pole of the analysis (nearest {nearest}, relative distance {distance:.2e})"
        );
    }
    // The slowest analysed pole with a damped frequency the decimated record can resolve must
    // dominate the tail, so the fit must have found it.
    let slowest = analysed
        .iter()
        .filter(|s| s.im.abs() < std::f64::consts::PI / decimated_ts)
        .min_by(|a, b| (-a.re).total_cmp(&(-b.re)))
        .expect("a slowest pole");
    assert!(
        visible.iter().any(|(z, _)| {
            let s = continuous(*z, decimated_ts);
            alias_distance(s, *slowest, ts) < POLE_TOLERANCE
        }),
        "the slowest pole {slowest} of the analysis is not in the impulse response"
    );
}

/// Largest difference between the runtime's and the analysis' response to the current pulse,
/// relative to the response's peak. RK4 with 20 sub-steps against the exact discretisation:
/// measured 1.8e-9 (two-inertia, 0.4 s) and 4.7e-10 (three-inertia, 4 s).
const IMPULSE_TOLERANCE: f64 = 1e-8;

/// The runtime's controller command over `periods` after the current pulse [`PULSE`].
fn pulse_response(model: &Model, periods: usize) -> Vec<f64> {
    let mut law = Law {
        pulse: PULSE,
        step: 0.0,
        gain: 1.0,
    };
    let trace = simulate(model, chain_of(model), &mut law, periods);
    trace
        .column("current_command")
        .expect("command column")
        .to_vec()
}

/// The analysis' closed loop, driven by the same current pulse, reproduces the runtime's
/// controller command sample for sample (the command the runtime records includes the pulse;
/// the analysis' output is the controller's alone).
fn check_impulse_samples(source: &str, seconds: f64) {
    let model = linearised(source);
    let loop_analysis = analysis(&model);
    let periods = (seconds / model.sample_time).round() as usize;
    let command = pulse_response(&model, periods);
    let system = loop_analysis.closed_loop().expect("closed loop");
    let mut state = DVector::<f64>::zeros(system.phi.nrows());
    let (mut largest, mut peak): (f64, f64) = (0.0, 0.0);
    for (k, recorded) in command.iter().enumerate() {
        let pulse = if k == 0 { PULSE } else { 0.0 };
        let input = DVector::from_row_slice(&[pulse, 0.0]);
        let output = &system.c * &state + &system.d * &input;
        let controller = recorded - pulse;
        largest = largest.max((output[0] - controller).abs());
        peak = peak.max(controller.abs());
        state = &system.phi * &state + &system.gamma * &input;
    }
    eprintln!("largest impulse-response difference {largest:.3e} A of a {peak:.3e} A peak");
    assert!(largest < IMPULSE_TOLERANCE * peak, "{largest} of {peak}");
}

fn check_step_response(source: &str, seconds: f64) {
    let model = linearised(source);
    let loop_analysis = analysis(&model);
    let ts = model.sample_time;
    let periods = (seconds / ts).round() as usize;
    let target = chain_of(&model).pid.as_ref().expect("a PID").target;
    let name = &chain_of(&model).masses[target.0].name;
    let trace = simulate(
        &model,
        chain_of(&model),
        &mut Law {
            pulse: 0.0,
            step: 1.0,
            gain: 1.0,
        },
        periods,
    );
    let simulated = trace
        .column(&format!("theta_{name}_true"))
        .expect("target column");
    let system = loop_analysis.closed_loop().expect("closed loop");
    let mut state = DVector::<f64>::zeros(system.phi.nrows());
    let input = DVector::from_row_slice(&[0.0, 1.0]);
    let mut differences = Vec::with_capacity(simulated.len());
    for value in &simulated {
        let output = &system.c * &state + &system.d * &input;
        differences.push(compare::relative_difference(output[1], *value, 1.0));
        state = &system.phi * &state + &system.gamma * &input;
    }
    // Infinite on a non-finite sample, so a diverged run cannot pass.
    let largest_error = compare::worst(differences);
    eprintln!("largest step-response difference {largest_error:.3e} rad for a 1 rad step");
    // RK4 with 20 sub-steps against the exact discretisation: 1e-9 of the step is far above
    // its error and far below any modelling difference.
    assert!(largest_error < 1e-7, "{largest_error}");
}

const THREE_INERTIA: &str = include_str!("../../models/three-inertia.plant");
const TWO_INERTIA: &str = include_str!("../../models/two-inertia.plant");

#[test]
fn three_inertia_impulse_response_has_the_analysed_poles() {
    check_impulse_response(THREE_INERTIA, 4.0);
}

/// Two-inertia's modes are fast: 0.4 s of record holds them (its slowest visible mode, 2.7
/// rad/s, carries 6e-5 of the energy).
#[test]
fn two_inertia_impulse_response_has_the_analysed_poles() {
    check_impulse_response(TWO_INERTIA, 0.4);
}

#[test]
fn three_inertia_impulse_response_is_the_analysed_one() {
    check_impulse_samples(THREE_INERTIA, 4.0);
}

#[test]
fn two_inertia_impulse_response_is_the_analysed_one() {
    check_impulse_samples(TWO_INERTIA, 0.4);
}

#[test]
fn three_inertia_step_response_is_the_analysed_one() {
    check_step_response(THREE_INERTIA, 3.0);
}

#[test]
fn two_inertia_step_response_is_the_analysed_one() {
    check_step_response(TWO_INERTIA, 1.0);
}

/// Relative step around the analysed critical gain factor at which the runtime loop must be
/// on either side of stability: the margin is asserted to 0.2 % of the factor. Measured for
/// three-inertia (critical factor 7.953053, 18.01 dB): the pulse response decays at 1.50e-2 1/s
/// at 0.2 % below and grows at 1.54e-2 1/s at 0.2 % above, oscillating at 18.332 rad/s
/// against the analysed 18.328 rad/s phase crossover; for the same chain with the paper's
/// disturbance observer (critical factor 1.005530, 0.05 dB) −9.25e-2 and +9.26e-2 1/s,
/// oscillating at 11.286 rad/s against 11.271 rad/s; for two-inertia (1.187122, 1.49 dB)
/// −5.05e-1 and +5.07e-1 1/s, oscillating at 69.996 rad/s against 69.808 rad/s.
const GAIN_FLIP: f64 = 2e-3;

/// The gain margin the analysis reports is where the runtime's simulated loop (its own plant
/// integration, sensors and reference controller, no analysis algorithm) turns unstable: with
/// the command scaled by the critical factor times `1 ∓ GAIN_FLIP` the pulse response decays,
/// times `1 ± GAIN_FLIP` it grows, and the growing oscillation's frequency is the analysed
/// phase crossover's.
fn check_gain_margin(source: &str, seconds: f64, window: f64) {
    let model = linearised(source);
    let report = analysis(&model).report(false).expect("analyses");
    let margins = report.channels[0].margins;
    let decibels = margins.gain_margin_db.expect("a phase crossover");
    let critical = match margins.gain_margin_direction.expect("a direction") {
        GainDirection::Increase => 10f64.powf(decibels / 20.0),
        GainDirection::Decrease => 10f64.powf(-decibels / 20.0),
    };
    let towards_one = if critical > 1.0 { -1.0 } else { 1.0 };
    let stable_gain = critical * (1.0 + towards_one * GAIN_FLIP);
    let unstable_gain = critical * (1.0 - towards_one * GAIN_FLIP);
    let (decay, _) = pulse_response_growth(&model, chain_of(&model), stable_gain, seconds, window);
    let (growth, frequency) =
        pulse_response_growth(&model, chain_of(&model), unstable_gain, seconds, window);
    let crossover = margins
        .gain_margin_frequency_rad_s
        .expect("a phase crossover");
    eprintln!(
        "critical gain factor {critical:.6} at {crossover:.4} rad/s: ×{stable_gain:.6} grows at {decay:.4e} 1/s, \
         ×{unstable_gain:.6} at {growth:.4e} 1/s, oscillating at {frequency:.4} rad/s"
    );
    assert!(
        decay < 0.0,
        "×{stable_gain}: the response grows at {decay} 1/s"
    );
    // The growing mode dominates the last window; 1 % admits the zero-crossing estimate.
    assert!(
        growth > 0.0,
        "×{unstable_gain}: the response decays at {growth} 1/s"
    );
    assert!(
        (frequency / crossover - 1.0).abs() < 1e-2,
        "oscillation at {frequency} rad/s, phase crossover at {crossover} rad/s"
    );
}

#[test]
fn three_inertia_gain_margin_is_where_the_runtime_loop_turns_unstable() {
    check_gain_margin(THREE_INERTIA, 40.0, 4.0);
}

/// `models/three-inertia.plant` with the paper's disturbance observer (the rotor alone as
/// nominal inertia, 100 rad/s) and the gains that observer allows at all (`k_p` = 0.05 A/rad,
/// `k_d` = 0.05 A·s/rad, 200 rad/s derivative filter): the loop docs/THEORY.md §6.4 analyses,
/// with a gain margin of 0.05 dB.
fn paper_observer_three_inertia() -> String {
    let start = THREE_INERTIA
        .find("    observer disturbance {")
        .expect("a disturbance observer");
    let end = start + THREE_INERTIA[start..].find("    }\n").expect("its end") + 6;
    let source = format!(
        "{}    observer disturbance {{ bandwidth = 100 rad/s; }}\n{}",
        &THREE_INERTIA[..start],
        &THREE_INERTIA[end..]
    );
    let retuned = [
        "kp = 0.15 A/rad;",
        "kd = 0.12 A*s/rad;",
        "derivative_bandwidth = 20 rad/s;",
    ];
    let paper = [
        "kp = 0.05 A/rad;",
        "kd = 0.05 A*s/rad;",
        "derivative_bandwidth = 200 rad/s;",
    ];
    retuned
        .iter()
        .zip(paper)
        .fold(source, |source, (from, to)| {
            assert!(source.contains(from), "{from}");
            source.replace(from, to)
        })
}

#[test]
fn the_paper_observer_s_gain_margin_is_where_the_runtime_loop_turns_unstable() {
    check_gain_margin(&paper_observer_three_inertia(), 40.0, 4.0);
}

#[test]
fn two_inertia_gain_margin_is_where_the_runtime_loop_turns_unstable() {
    check_gain_margin(TWO_INERTIA, 20.0, 2.0);
}

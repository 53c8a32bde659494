//! Continuous-to-discrete conversion of linear time-invariant systems.
//!
//! In: a continuous system `ẋ = A x + B u`, `y = C x + D u`, a sample time `Ts` and the
//! model's [`Discretization`]. Out: the discrete system `x[k+1] = Φ x[k] + Γ u[k]`,
//! `y[k] = C' x[k] + D' u[k]` that ARCHITECTURE.md "Discrete-time conventions" defines:
//!
//! * **ZOH** (exact for inputs held over a sample): `Φ = e^{A Ts}`,
//!   `Γ = ∫₀^Ts e^{Aτ} dτ B`, `C' = C`, `D' = D`. Both come from one matrix exponential of the
//!   augmented matrix (Van Loan's identity)
//!
//!   ```text
//!   exp([A B; 0 0] Ts) = [Φ Γ; 0 I]
//!   ```
//!
//!   computed by nalgebra's scaling-and-squaring Padé approximant, through
//!   [`plantc_dsl::numeric::matrix_exponential`], which bounds the number of squarings. This stays exact for stiff
//!   poles: a pole at −2·10⁴ rad/s sampled at 1 ms gives `e^{−20}`, where forward Euler would
//!   give `1 − 20 = −19` and diverge.
//! * **Tustin** (bilinear): with `W = (I − A Ts/2)⁻¹`, `Φ = W (I + A Ts/2)`, `Γ = W B Ts`,
//!   `C' = C W`, `D' = D + C W B Ts/2`.
//! * **First-order hold** (exact for inputs linear between samples; [`first_order_hold`]), for
//!   a block whose inputs are samples of continuous signals and whose poles are far beyond
//!   Nyquist: ZOH answers such a pole's input one sample late (its state forgets the past
//!   within a sample and holds the response to `u[k − 1]`), FOH uses `u[k]` through `D'`.
//!   [`discretize_interpolating`] chooses FOH for a ZOH model and Tustin (which also uses
//!   `u[k]`) for a Tustin model; ARCHITECTURE.md names the blocks discretised this way.
//!
//! **Structural zeros.** `Φ_ij` can be non-zero only if state `j` reaches state `i` along the
//! graph of `A` (the pattern of `(I + |A|)^n`); `Γ_ij` only if input `j` reaches state `i`
//! through `B` and then `A`; and likewise for Tustin's `W`. Floating-point evaluation leaves
//! rounding noise of order `ε‖Φ‖` in those places (for the recursive position observer, whose
//! `A` is lower triangular, about 1e-11 above the diagonal). [`enforce_structural_zeros`] sets
//! them to exact zeros, which is the exact value, and the emitter then skips them.
//!
//! Invariant: the returned matrices have the dimensions of the input system; a singular
//! `I − A Ts/2` (a continuous pole exactly at `2/Ts`) is reported as an error value, never a
//! panic.

use nalgebra::DMatrix;
use plantc_dsl::ir::Discretization;
use plantc_dsl::numeric;

/// A continuous-time linear system `ẋ = A x + B u`, `y = C x + D u`.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousSystem {
    /// State matrix `A` (n × n).
    pub a: DMatrix<f64>,
    /// Input matrix `B` (n × m).
    pub b: DMatrix<f64>,
    /// Output matrix `C` (p × n).
    pub c: DMatrix<f64>,
    /// Feedthrough `D` (p × m).
    pub d: DMatrix<f64>,
}

/// A discrete-time linear system `x[k+1] = Φ x[k] + Γ u[k]`, `y[k] = C x[k] + D u[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteSystem {
    /// State transition `Φ` (n × n).
    pub phi: DMatrix<f64>,
    /// Input matrix `Γ` (n × m).
    pub gamma: DMatrix<f64>,
    /// Output matrix (p × n).
    pub c: DMatrix<f64>,
    /// Feedthrough (p × m).
    pub d: DMatrix<f64>,
}

impl DiscreteSystem {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.phi.nrows()
    }

    /// The equilibrium gain `S = (I − Φ)⁻¹ Γ`: for an input `u` held constant, `x = S u` is
    /// the state a step leaves unchanged (the start from a first measurement, ARCHITECTURE.md
    /// "Discrete-time conventions"). `None` when `Φ` has an eigenvalue at 1 (an integrator:
    /// no equilibrium) or `S` is not finite.
    pub fn equilibrium_gain(&self) -> Option<DMatrix<f64>> {
        let n = self.n_states();
        let gain = (DMatrix::identity(n, n) - &self.phi)
            .lu()
            .solve(&self.gamma)?;
        gain.iter().all(|value| value.is_finite()).then_some(gain)
    }
}

/// Why a system could not be discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscretizeError {
    /// `I − A Ts/2` is singular: a continuous pole sits exactly at `s = 2/Ts` (Tustin only).
    SingularTustinMatrix,
    /// A coefficient came out infinite or NaN (the sample time or a pole is absurdly large).
    NonFinite,
}

/// Discretises `system` with sample time `sample_time` by the requested method.
pub fn discretize(
    system: &ContinuousSystem,
    sample_time: f64,
    method: Discretization,
) -> Result<DiscreteSystem, DiscretizeError> {
    let mut discrete = match method {
        Discretization::Zoh => zero_order_hold(system, sample_time)?,
        Discretization::Tustin => tustin(system, sample_time)?,
    };
    enforce_structural_zeros(system, &mut discrete);
    finite(discrete)
}

/// Discretises a block whose inputs are samples of continuous signals (not held values):
/// first-order hold for a ZOH model, Tustin for a Tustin model. See the module docs.
pub fn discretize_interpolating(
    system: &ContinuousSystem,
    sample_time: f64,
    method: Discretization,
) -> Result<DiscreteSystem, DiscretizeError> {
    match method {
        Discretization::Zoh => {
            let mut discrete = first_order_hold(system, sample_time)?;
            enforce_structural_zeros(system, &mut discrete);
            finite(discrete)
        }
        Discretization::Tustin => discretize(system, sample_time, method),
    }
}

/// The name of what [`discretize_interpolating`] does for `method`.
pub fn interpolating_name(method: Discretization) -> &'static str {
    match method {
        Discretization::Zoh => "first-order hold",
        Discretization::Tustin => Discretization::Tustin.name(),
    }
}

fn finite(discrete: DiscreteSystem) -> Result<DiscreteSystem, DiscretizeError> {
    let all_finite = [&discrete.phi, &discrete.gamma, &discrete.c, &discrete.d]
        .iter()
        .all(|matrix| matrix.iter().all(|value| value.is_finite()));
    if all_finite {
        Ok(discrete)
    } else {
        Err(DiscretizeError::NonFinite)
    }
}

/// `reach[(i, j)]` is true when state `j` influences state `i` through any power of `A`
/// (including the zeroth).
fn state_reachability(a: &DMatrix<f64>) -> DMatrix<bool> {
    let n = a.nrows();
    let mut reach = DMatrix::from_fn(n, n, |row, column| row == column || a[(row, column)] != 0.0);
    // Transitive closure (Warshall); n is small.
    for middle in 0..n {
        for row in 0..n {
            if reach[(row, middle)] {
                for column in 0..n {
                    if reach[(middle, column)] {
                        reach[(row, column)] = true;
                    }
                }
            }
        }
    }
    reach
}

/// Sets the entries of `Φ`, `Γ` and (for Tustin) `C`, `D` that are zero by structure to exact
/// zeros; see the module docs.
pub fn enforce_structural_zeros(system: &ContinuousSystem, discrete: &mut DiscreteSystem) {
    let reach = state_reachability(&system.a);
    let n = system.a.nrows();
    let input_reaches = |state: usize, input: usize| {
        (0..n).any(|entry| reach[(state, entry)] && system.b[(entry, input)] != 0.0)
    };
    for row in 0..n {
        for column in 0..n {
            if !reach[(row, column)] {
                discrete.phi[(row, column)] = 0.0;
            }
        }
        for input in 0..system.b.ncols() {
            if !input_reaches(row, input) {
                discrete.gamma[(row, input)] = 0.0;
            }
        }
    }
    for output in 0..system.c.nrows() {
        let output_sees = |state: usize| {
            (0..n).any(|entry| system.c[(output, entry)] != 0.0 && reach[(entry, state)])
        };
        for state in 0..n {
            if !output_sees(state) {
                discrete.c[(output, state)] = 0.0;
            }
        }
        for input in 0..system.b.ncols() {
            let through_states =
                (0..n).any(|state| output_sees(state) && system.b[(state, input)] != 0.0);
            if !through_states && system.d[(output, input)] == 0.0 {
                discrete.d[(output, input)] = 0.0;
            }
        }
    }
}

/// Exact zero-order-hold discretisation through the augmented matrix exponential; an error
/// when the exponential overflows or cannot be computed (see
/// [`plantc_dsl::numeric::matrix_exponential`], which bounds the work).
pub fn zero_order_hold(
    system: &ContinuousSystem,
    sample_time: f64,
) -> Result<DiscreteSystem, DiscretizeError> {
    let n_states = system.a.nrows();
    let n_inputs = system.b.ncols();
    let mut augmented = DMatrix::<f64>::zeros(n_states + n_inputs, n_states + n_inputs);
    augmented
        .view_mut((0, 0), (n_states, n_states))
        .copy_from(&(&system.a * sample_time));
    augmented
        .view_mut((0, n_states), (n_states, n_inputs))
        .copy_from(&(&system.b * sample_time));
    let exponential =
        numeric::matrix_exponential(&augmented).map_err(|_| DiscretizeError::NonFinite)?;
    Ok(DiscreteSystem {
        phi: exponential.view((0, 0), (n_states, n_states)).into_owned(),
        gamma: exponential
            .view((0, n_states), (n_states, n_inputs))
            .into_owned(),
        c: system.c.clone(),
        d: system.d.clone(),
    })
}

/// Exact first-order-hold (triangle-hold) discretisation: the input is taken as linear between
/// samples. One exponential of the doubly augmented matrix gives `Φ`, the ZOH `Γ` and the
/// ramp integral `Γ₁ = ∫₀^Ts e^{A(Ts−s)} B s/Ts ds`:
///
/// ```text
/// exp([A Ts, B Ts, 0; 0, 0, I; 0, 0, 0]) = [Φ, Γ, Γ₁; 0, I, I; 0, 0, I]
/// ```
///
/// With the state `ξ[k] = x(k Ts) − Γ₁ u[k]` the exact response is
/// `ξ[k+1] = Φ ξ[k] + (Γ + (Φ − I) Γ₁) u[k]`, `y[k] = C ξ[k] + (D + C Γ₁) u[k]`.
pub fn first_order_hold(
    system: &ContinuousSystem,
    sample_time: f64,
) -> Result<DiscreteSystem, DiscretizeError> {
    let n_states = system.a.nrows();
    let n_inputs = system.b.ncols();
    let size = n_states + 2 * n_inputs;
    let mut augmented = DMatrix::<f64>::zeros(size, size);
    augmented
        .view_mut((0, 0), (n_states, n_states))
        .copy_from(&(&system.a * sample_time));
    augmented
        .view_mut((0, n_states), (n_states, n_inputs))
        .copy_from(&(&system.b * sample_time));
    augmented
        .view_mut((n_states, n_states + n_inputs), (n_inputs, n_inputs))
        .fill_with_identity();
    let exponential =
        numeric::matrix_exponential(&augmented).map_err(|_| DiscretizeError::NonFinite)?;
    // Γ₁ has the structure of Γ: clear its rounding noise first, so that `C Γ₁` adds nothing
    // to the feedthrough of an input that reaches no state the output sees.
    let mut ramp = DiscreteSystem {
        phi: exponential.view((0, 0), (n_states, n_states)).into_owned(),
        gamma: exponential
            .view((0, n_states + n_inputs), (n_states, n_inputs))
            .into_owned(),
        c: system.c.clone(),
        d: system.d.clone(),
    };
    enforce_structural_zeros(system, &mut ramp);
    let held = exponential.view((0, n_states), (n_states, n_inputs));
    let identity = DMatrix::<f64>::identity(n_states, n_states);
    Ok(DiscreteSystem {
        gamma: held + (&ramp.phi - identity) * &ramp.gamma,
        c: system.c.clone(),
        d: &system.d + &system.c * &ramp.gamma,
        phi: ramp.phi,
    })
}

/// Bilinear (Tustin) discretisation with the output correction that keeps `y` exact at DC.
pub fn tustin(
    system: &ContinuousSystem,
    sample_time: f64,
) -> Result<DiscreteSystem, DiscretizeError> {
    let n_states = system.a.nrows();
    let identity = DMatrix::<f64>::identity(n_states, n_states);
    let half_step = &system.a * (sample_time / 2.0);
    let w = (&identity - &half_step)
        .try_inverse()
        .ok_or(DiscretizeError::SingularTustinMatrix)?;
    let phi = &w * (&identity + &half_step);
    let gamma = &w * &system.b * sample_time;
    let c = &system.c * &w;
    let d = &system.d + &system.c * &w * &system.b * (sample_time / 2.0);
    Ok(DiscreteSystem { phi, gamma, c, d })
}

/// Eigenvalue moduli of `phi` (the discrete poles' distances from the origin); an error when
/// the eigenvalues do not converge within their iteration bound or are not finite.
pub fn pole_moduli(phi: &DMatrix<f64>) -> Result<Vec<f64>, numeric::NumericalError> {
    Ok(numeric::complex_eigenvalues(phi)?
        .iter()
        .map(|eigenvalue| eigenvalue.norm())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn scalar_lag(bandwidth: f64) -> ContinuousSystem {
        ContinuousSystem {
            a: DMatrix::from_element(1, 1, -bandwidth),
            b: DMatrix::from_element(1, 1, bandwidth),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        }
    }

    #[test]
    fn zoh_of_first_order_lag_matches_closed_form() {
        let discrete = zero_order_hold(&scalar_lag(100.0), 1e-3).expect("zoh");
        let a = (-0.1_f64).exp();
        assert_relative_eq!(discrete.phi[(0, 0)], a, max_relative = 1e-15);
        assert_relative_eq!(discrete.gamma[(0, 0)], 1.0 - a, max_relative = 1e-14);
    }

    #[test]
    fn foh_of_a_lag_is_exact_for_a_ramp_and_answers_without_delay() {
        // y = p/(s + p) u for the ramp u = t from rest: y(t) = t − (1 − e^{−p t})/p.
        for (bandwidth, ts) in [(100.0, 1e-3), (2e4, 1e-3)] {
            let discrete = first_order_hold(&scalar_lag(bandwidth), ts).expect("foh");
            let (mut state, mut worst) = (0.0, 0.0_f64);
            for k in 0..50 {
                let t = k as f64 * ts;
                let exact = t - (1.0 - (-bandwidth * t).exp()) / bandwidth;
                let output = discrete.c[(0, 0)] * state + discrete.d[(0, 0)] * t;
                worst = worst.max((output - exact).abs());
                state = discrete.phi[(0, 0)] * state + discrete.gamma[(0, 0)] * t;
            }
            assert!(worst < 1e-15, "{bandwidth}: {worst:e}");
        }
        // The stiff lag passes the current sample almost at once: D' = 1 − 1/(p Ts) + O(e^{−p Ts}).
        let stiff = first_order_hold(&scalar_lag(2e4), 1e-3).expect("foh");
        assert_relative_eq!(stiff.d[(0, 0)], 1.0 - 1.0 / 20.0, max_relative = 1e-9);
    }

    #[test]
    fn zoh_folds_a_stiff_pole_instead_of_diverging() {
        let discrete = zero_order_hold(&scalar_lag(2e4), 1e-3).expect("zoh");
        assert_relative_eq!(discrete.phi[(0, 0)], (-20.0_f64).exp(), max_relative = 1e-9);
        assert_relative_eq!(
            discrete.gamma[(0, 0)],
            1.0 - (-20.0_f64).exp(),
            max_relative = 1e-15
        );
    }

    #[test]
    fn zoh_of_undamped_oscillator_is_a_rotation() {
        // ẍ = −ω² x + u: Φ = [cos ωT, sin ωT/ω; −ω sin ωT, cos ωT],
        // Γ = [(1 − cos ωT)/ω², sin ωT/ω].
        let omega = 300.0;
        let ts = 1e-3;
        let system = ContinuousSystem {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega * omega, 0.0]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        let discrete = zero_order_hold(&system, ts).expect("zoh");
        let (sin, cos) = (omega * ts).sin_cos();
        assert_relative_eq!(discrete.phi[(0, 0)], cos, max_relative = 1e-13);
        assert_relative_eq!(discrete.phi[(0, 1)], sin / omega, max_relative = 1e-13);
        assert_relative_eq!(discrete.phi[(1, 0)], -omega * sin, max_relative = 1e-13);
        assert_relative_eq!(
            discrete.gamma[(0, 0)],
            (1.0 - cos) / (omega * omega),
            max_relative = 1e-12
        );
        assert_relative_eq!(discrete.gamma[(1, 0)], sin / omega, max_relative = 1e-13);
    }

    #[test]
    fn tustin_of_first_order_lag_matches_bilinear_formula() {
        let g = 100.0;
        let ts = 1e-3;
        let discrete = tustin(&scalar_lag(g), ts).expect("regular");
        let w = 1.0 / (1.0 + g * ts / 2.0);
        assert_relative_eq!(
            discrete.phi[(0, 0)],
            w * (1.0 - g * ts / 2.0),
            max_relative = 1e-15
        );
        assert_relative_eq!(discrete.gamma[(0, 0)], w * g * ts, max_relative = 1e-15);
        assert_relative_eq!(discrete.c[(0, 0)], w, max_relative = 1e-15);
        assert_relative_eq!(discrete.d[(0, 0)], w * g * ts / 2.0, max_relative = 1e-15);
        // DC gain of the continuous lag is 1; the corrected discrete map keeps it.
        let dc = discrete.c[(0, 0)] * discrete.gamma[(0, 0)] / (1.0 - discrete.phi[(0, 0)])
            + discrete.d[(0, 0)];
        assert_relative_eq!(dc, 1.0, max_relative = 1e-14);
    }

    #[test]
    fn tustin_reports_a_pole_at_two_over_ts() {
        let ts = 1e-3;
        let system = ContinuousSystem {
            a: DMatrix::from_element(1, 1, 2.0 / ts),
            ..scalar_lag(1.0)
        };
        assert_eq!(
            tustin(&system, ts),
            Err(DiscretizeError::SingularTustinMatrix)
        );
    }

    #[test]
    fn structural_zeros_of_a_triangular_system_are_exact() {
        // A stiff lower-triangular cascade: exp(A Ts) is lower triangular in exact arithmetic.
        let system = ContinuousSystem {
            a: DMatrix::from_row_slice(3, 3, &[-2e4, 0.0, 0.0, 300.0, -2e3, 0.0, 0.0, 4e6, -2e3]),
            b: DMatrix::from_row_slice(3, 2, &[1e4, 0.0, 0.0, 0.0, 0.0, 0.0]),
            c: DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]),
            d: DMatrix::zeros(1, 2),
        };
        for method in [Discretization::Zoh, Discretization::Tustin] {
            let discrete = discretize(&system, 1e-3, method).expect("discretises");
            for row in 0..3 {
                for column in row + 1..3 {
                    assert_eq!(discrete.phi[(row, column)], 0.0);
                }
            }
            assert_eq!(
                discrete
                    .gamma
                    .column(1)
                    .iter()
                    .filter(|value| **value != 0.0)
                    .count(),
                0
            );
            assert!(
                discrete.gamma[(2, 0)] != 0.0,
                "the cascade does reach the last state"
            );
        }
    }

    #[test]
    fn pole_moduli_of_rotation_are_one() {
        let phi = DMatrix::from_row_slice(2, 2, &[0.6, -0.8, 0.8, 0.6]);
        let moduli = pole_moduli(&phi).expect("moduli");
        assert_eq!(moduli.len(), 2, "one modulus per pole");
        for modulus in moduli {
            assert_relative_eq!(modulus, 1.0, max_relative = 1e-14);
        }
    }

    #[test]
    fn foh_of_several_inputs_is_the_foh_of_each_input_alone() {
        // The discretisation is linear in the inputs: with three inputs (more than the two
        // that the augmented matrix's size formula could get right by accident) each column
        // of Γ′ and D′ is the first-order hold of that input alone.
        let system = ContinuousSystem {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -900.0, -3.0]),
            b: DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, 0.0, 1.0, -1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.5]),
            d: DMatrix::from_row_slice(1, 3, &[0.0, 0.25, 0.0]),
        };
        let ts = 1e-3;
        let together = first_order_hold(&system, ts).expect("foh");
        for input in 0..3 {
            let alone = ContinuousSystem {
                b: system.b.columns(input, 1).into_owned(),
                d: system.d.columns(input, 1).into_owned(),
                ..system.clone()
            };
            let single = first_order_hold(&alone, ts).expect("foh");
            // The exponentials differ in size (and so in their scaling), hence in rounding only.
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-18;
            for (got, want) in together.phi.iter().zip(single.phi.iter()) {
                assert!(close(*got, *want), "Φ: {got:e} vs {want:e}");
            }
            for state in 0..2 {
                let (got, want) = (together.gamma[(state, input)], single.gamma[(state, 0)]);
                assert!(
                    close(got, want),
                    "Γ′[{state}, {input}]: {got:e} vs {want:e}"
                );
            }
            let (got, want) = (together.d[(0, input)], single.d[(0, 0)]);
            assert!(close(got, want), "D′[0, {input}]: {got:e} vs {want:e}");
        }
    }

    #[test]
    fn the_interpolating_method_is_named_as_it_is_computed() {
        assert_eq!(interpolating_name(Discretization::Zoh), "first-order hold");
        assert_eq!(
            interpolating_name(Discretization::Tustin),
            Discretization::Tustin.name()
        );
    }
    #[test]
    fn structural_zeros_follow_the_graph_of_the_continuous_system() {
        // A cascade s0 → s1 → s2; input 0 drives s0, input 1 nothing, inputs 2 and 3 drive s2;
        // the output sees s1 only (so s0 through it, never s2) and input 3 passes through D.
        let system = ContinuousSystem {
            a: DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, 2.0, -1.0, 0.0, 0.0, 3.0, -1.0]),
            b: DMatrix::from_row_slice(
                3,
                4,
                &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0],
            ),
            c: DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 0.0]),
            d: DMatrix::from_row_slice(1, 4, &[0.0, 0.0, 0.0, 0.5]),
        };
        // Every entry starts as rounding noise; the structurally zero ones must be cleared
        // and every other one left alone.
        let mut discrete = DiscreteSystem {
            phi: DMatrix::from_element(3, 3, 1.0),
            gamma: DMatrix::from_element(3, 4, 1.0),
            c: DMatrix::from_element(1, 3, 1.0),
            d: DMatrix::from_element(1, 4, 1.0),
        };
        enforce_structural_zeros(&system, &mut discrete);
        let phi = [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0];
        assert_eq!(discrete.phi, DMatrix::from_row_slice(3, 3, &phi));
        let gamma = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0];
        assert_eq!(discrete.gamma, DMatrix::from_row_slice(3, 4, &gamma));
        assert_eq!(
            discrete.c,
            DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]),
            "the output never sees s2"
        );
        assert_eq!(
            discrete.d,
            DMatrix::from_row_slice(1, 4, &[1.0, 0.0, 0.0, 1.0]),
            "only input 0 (through s0, s1) and input 3 (its own feedthrough) reach the output"
        );
    }
}

//! Derivation of every discrete chain block, with the compile-time checks.
//!
//! In: a checked chain model and its [`SourceMap`]. Out: a [`ChainDesign`] holding the
//! discretised `(Φ, Γ, C, D)` of every requested block and the model observer's gain, or the
//! located diagnostics explaining why the model cannot be generated. Warnings (the closed loop's
//! margins) travel inside the design; the bandwidth warnings are the front end's (`W0001`).
//!
//! Checks, each reported at the source of the block that fails it:
//! * every discrete pole of every emitted filter, and of the model observer's error dynamics
//!   `Φ (I − L C)`, lies strictly inside the unit circle (the rigid-motion estimator is a double
//!   integrator by definition and is exempt);
//! * the model observer's plant is observable from `τ̂_reac` (rank of the observability matrix);
//! * the Kalman DARE converges, or the Luenberger placement succeeds;
//! * the PID target is a mass, its estimator is present, and a reaction-torque observer exists
//!   to feed the position observers.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{Chain, Friction, Model, ModelObserverMethod, PositionEstimator};
use plantc_dsl::{Diagnostic, SourceMap, codes};

use super::analysis::{ChainLoop, over_box};
use super::{gains, systems};
use crate::discretize::{self, ContinuousSystem, DiscreteSystem, DiscretizeError, pole_moduli};
use crate::loops::diagnostics::{loop_diagnostics, robust_diagnostics};
use crate::loops::report::LoopReport;
use crate::loops::robust::{INTERIOR_SAMPLES, RobustReport};

/// Source-map path of an observer block (`observer.<name>`, as `plantc_dsl` records it).
pub fn observer_path(name: &str) -> String {
    format!("observer.{name}")
}

/// The disturbance observer's design.
#[derive(Debug, Clone)]
pub struct DisturbanceDesign {
    /// Inputs `(i, ω)`, output `d̂`.
    pub system: DiscreteSystem,
    /// Bandwidth `g`, rad/s.
    pub bandwidth: f64,
    /// Nominal torque constant `k_to`, N·m/A.
    pub nominal_torque_constant: f64,
    /// Nominal inertia `J_mo`, kg·m².
    pub nominal_inertia: f64,
}

/// The reaction-torque observer's design.
#[derive(Debug, Clone)]
pub struct ReactionTorqueDesign {
    /// Inputs `(i, ω, f̂(ω_f))`, output `τ̂`.
    pub system: DiscreteSystem,
    /// Input `ω`, output `ω_f`, the velocity the friction is evaluated at.
    pub friction_velocity: DiscreteSystem,
    /// Bandwidth `g`, rad/s.
    pub bandwidth: f64,
    /// Identified torque constant, N·m/A.
    pub torque_constant: f64,
    /// Identified inertia, kg·m².
    pub inertia: f64,
    /// Identified friction subtracted inside the filter.
    pub friction: Friction,
}

/// The recursive position observer's design.
#[derive(Debug, Clone)]
pub struct PositionDesign {
    /// Inputs `(θ_m, τ̂)`, outputs `θ̂_1 … θ̂_n`.
    pub system: DiscreteSystem,
    /// Filtered-derivative bandwidth `g_d`, rad/s.
    pub derivative_bandwidth: f64,
    /// How the block was discretised (its inputs are interpolated, not held).
    pub discretization_name: &'static str,
    /// The same block in modal coordinates when that is accurate and cheaper (see
    /// [`crate::realize`]; identical couplings give repeated, defective poles, so usually not).
    pub modal: Option<(DiscreteSystem, f64)>,
}

/// The model observer's design.
#[derive(Debug, Clone)]
pub struct ModelObserverDesign {
    /// The discretised plant, states `(θ_1 … θ_n, θ̇_1 … θ̇_n, z)`: inputs `(θ_m, θ̇_m)`,
    /// output the predicted `z = LPF_g(τ_1)`, compared with `τ̂_reac`.
    pub plant: DiscreteSystem,
    /// Current-estimator gain `L` (one entry per state).
    pub gain: DVector<f64>,
    /// Largest modulus of the error dynamics' poles `eig(Φ (I − L C))`.
    pub error_spectral_radius: f64,
    /// How the gain was obtained, in words, for documentation.
    pub method_description: String,
    /// The whole observer as one block from `(θ_m, θ̇_m, τ̂)` to the mass positions in modal
    /// coordinates, with the condition number of its transform, when that is accurate and
    /// cheaper (see [`crate::realize`]); the a-priori state is then `ξ = T⁻¹ x̂⁻`.
    pub modal: Option<(DiscreteSystem, f64)>,
}

/// The PID's design.
#[derive(Debug, Clone)]
pub struct PidDesign {
    /// Index of the controlled mass.
    pub target: usize,
    /// Which position estimate is controlled.
    pub estimator: PositionEstimator,
    /// Proportional gain, A/rad.
    pub kp: f64,
    /// Integral gain, A/(rad·s).
    pub ki: f64,
    /// Derivative gain, A·s/rad.
    pub kd: f64,
    /// Derivative filter: input `θ̂`, output `ė`.
    pub derivative_filter: DiscreteSystem,
    /// Derivative filter bandwidth, rad/s.
    pub derivative_bandwidth: f64,
    /// Current limit, A (infinite when the model gives none).
    pub current_limit: f64,
    /// `1/k_to` of the disturbance compensation, or `None` without a disturbance observer.
    pub compensation_gain: Option<f64>,
}

/// Everything emission needs about a chain.
#[derive(Debug, Clone)]
pub struct ChainDesign {
    /// Sample time, s.
    pub sample_time: f64,
    /// Mass names from the rotor outwards.
    pub mass_names: Vec<String>,
    /// Sum of the mass inertias (rotor excluded), kg·m².
    pub total_mass_inertia: f64,
    /// `"zero-order hold"` or `"Tustin"`.
    pub discretization_name: &'static str,
    /// The actuator's current limit, A (infinite when the model gives none): sets the
    /// measured-current bound every observer and the controller check.
    pub current_limit: f64,
    /// Disturbance observer, if requested.
    pub disturbance: Option<DisturbanceDesign>,
    /// Reaction-torque observer, if requested.
    pub reaction_torque: Option<ReactionTorqueDesign>,
    /// Rigid-motion estimator (present with the reaction-torque observer).
    pub rigid_motion: Option<DiscreteSystem>,
    /// Recursive position observer, if requested.
    pub position: Option<PositionDesign>,
    /// Model observer, if requested.
    pub model: Option<ModelObserverDesign>,
    /// PID controller, if requested.
    pub pid: Option<PidDesign>,
    /// The nominal closed loop of the PID, analysed (see [`super::analysis`]).
    pub analysis: Option<LoopReport>,
    /// The same loop over the model's uncertainty box, when it declares one.
    pub robustness: Option<RobustReport>,
    /// Warnings found on the way.
    pub warnings: Vec<Diagnostic>,
}

struct Checker<'a> {
    model: &'a Model,
    source_map: &'a SourceMap,
    errors: Vec<Diagnostic>,
}

impl Checker<'_> {
    fn discretize(
        &mut self,
        system: &ContinuousSystem,
        path: &str,
        what: &str,
    ) -> Option<DiscreteSystem> {
        let result =
            discretize::discretize(system, self.model.sample_time, self.model.discretization);
        self.discretized(result, path, what)
    }

    /// Like [`Checker::discretize`], for a block whose inputs are samples of continuous signals
    /// (first-order hold under a ZOH model; `discretize::discretize_interpolating`).
    fn discretize_interpolating(
        &mut self,
        system: &ContinuousSystem,
        path: &str,
        what: &str,
    ) -> Option<DiscreteSystem> {
        let result = discretize::discretize_interpolating(
            system,
            self.model.sample_time,
            self.model.discretization,
        );
        self.discretized(result, path, what)
    }

    fn discretized(
        &mut self,
        result: Result<DiscreteSystem, DiscretizeError>,
        path: &str,
        what: &str,
    ) -> Option<DiscreteSystem> {
        match result {
            Ok(discrete) => Some(discrete),
            Err(error) => {
                let reason = match error {
                    DiscretizeError::SingularTustinMatrix => {
                        "a continuous pole lies exactly at s = 2/Ts, where the Tustin map is singular"
                    }
                    DiscretizeError::NonFinite => "a coefficient is infinite or not a number",
                };
                self.errors.push(
                    Diagnostic::error(
                        codes::DISCRETIZATION,
                        format!("the {what} cannot be discretised: {reason}"),
                        self.source_map.locate(path),
                    )
                    .with_label("this block")
                    .with_help(
                        "change the bandwidth or the sample time, or use `discretization = zoh;`",
                    ),
                );
                None
            }
        }
    }

    /// Reports a numerical computation that failed for the block at `path`.
    fn numerical_failure(&mut self, failure: &dyn std::fmt::Display, path: &str, what: &str) {
        self.errors.push(
            Diagnostic::error(
                codes::NUMERICAL_FAILURE,
                format!("the {what} cannot be designed: {failure}"),
                self.source_map.locate(path),
            )
            .with_label("this block")
            .with_note(format!(
                "sample time {} s; inertias and stiffnesses many orders of magnitude apart, or a \
                 sample time far longer than the chain's periods, leave no floating-point answer",
                self.model.sample_time
            ))
            .with_help("check the units of the inertias, stiffnesses and the sample time"),
        );
    }

    fn check_stable(&mut self, phi: &DMatrix<f64>, path: &str, what: &str) {
        let radius = match pole_moduli(phi) {
            Ok(moduli) => moduli.into_iter().fold(0.0, f64::max),
            Err(failure) => {
                self.numerical_failure(&failure, path, what);
                return;
            }
        };
        if radius.is_nan() || radius >= 1.0 - 1e-12 {
            self.errors.push(
                Diagnostic::error(
                    codes::UNSTABLE,
                    format!("the discretised {what} is not stable: a pole has modulus {radius:.6}"),
                    self.source_map.locate(path),
                )
                .with_label("this block")
                .with_note("every discrete pole must lie strictly inside the unit circle")
                .with_help("lower the bandwidth, shorten the sample time, or choose other gains"),
            );
        }
    }
}

/// Derives every block of `chain`; see the module docs.
pub fn design(
    model: &Model,
    chain: &Chain,
    source_map: &SourceMap,
) -> Result<ChainDesign, Vec<Diagnostic>> {
    let mut checker = Checker {
        model,
        source_map,
        errors: Vec::new(),
    };
    let observers = &chain.observers;

    let disturbance = observers.disturbance.as_ref().and_then(|observer| {
        let path = observer_path("disturbance");
        let system = checker.discretize(
            &systems::disturbance_observer(observer),
            &path,
            "disturbance observer",
        )?;
        checker.check_stable(&system.phi, &path, "disturbance observer");
        Some(DisturbanceDesign {
            system,
            bandwidth: observer.bandwidth,
            nominal_torque_constant: observer.nominal_torque_constant,
            nominal_inertia: observer.nominal_inertia,
        })
    });

    let reaction_torque = observers.reaction_torque.as_ref().and_then(|observer| {
        let path = observer_path("reaction_torque");
        let system = checker.discretize(
            &systems::reaction_torque_observer(observer),
            &path,
            "reaction-torque observer",
        )?;
        checker.check_stable(&system.phi, &path, "reaction-torque observer");
        let friction_velocity = checker.discretize(
            &systems::friction_velocity_filter(observer),
            &path,
            "reaction-torque observer's friction-velocity filter",
        )?;
        Some(ReactionTorqueDesign {
            system,
            friction_velocity,
            bandwidth: observer.bandwidth,
            torque_constant: observer.torque_constant,
            inertia: observer.inertia,
            friction: observer.friction.clone(),
        })
    });

    let total_mass_inertia: f64 = chain.masses.iter().map(|mass| mass.inertia).sum();
    // The double integral of a torque held over each sample is exact under the zero-order
    // hold, so the rigid-motion estimator uses it whatever the model's discretisation; then
    // its state is literally the estimated position and velocity.
    let rigid_motion = reaction_torque.as_ref().and_then(|_| {
        match discretize::zero_order_hold(
            &systems::rigid_motion(total_mass_inertia),
            model.sample_time,
        ) {
            Ok(system) => Some(system),
            Err(_) => {
                checker.numerical_failure(
                    &"the zero-order hold of the rigid motion is not finite",
                    &observer_path("reaction_torque"),
                    "rigid-motion estimator",
                );
                None
            }
        }
    });

    let position = observers.position.as_ref().and_then(|observer| {
        let path = observer_path("position");
        let continuous = systems::recursive_position_observer(chain, observer.derivative_bandwidth);
        let system =
            checker.discretize_interpolating(&continuous, &path, "recursive position observer")?;
        checker.check_stable(&system.phi, &path, "recursive position observer");
        let modal = crate::realize::modal_realization(&system);
        Some(PositionDesign {
            system,
            derivative_bandwidth: observer.derivative_bandwidth,
            discretization_name: discretize::interpolating_name(model.discretization),
            modal,
        })
    });

    let model_observer = observers
        .model
        .as_ref()
        .and_then(|observer| design_model_observer(&mut checker, chain, &observer.method));

    let pid = chain.pid.as_ref().and_then(|pid| {
        let target_path = "controller.pid.target";
        if pid.target.0 >= chain.masses.len() {
            checker.errors.push(
                Diagnostic::error(codes::PID_TARGET, "the PID target is not a mass of this chain", source_map.locate(target_path))
                    .with_label("names no mass")
                    .with_help(format!("choose one of: {}", mass_list(chain))),
            );
            return None;
        }
        let (present, name) = match pid.estimator {
            PositionEstimator::Recursive => (observers.position.is_some(), "position"),
            PositionEstimator::Model => (observers.model.is_some(), "model"),
        };
        if !present {
            checker.errors.push(
                Diagnostic::error(
                    codes::PID_ESTIMATOR,
                    format!("the PID uses the `{name}` observer, which the model does not declare"),
                    source_map.locate("controller.pid.estimator"),
                )
                .with_label("no such observer")
                .with_help(format!("add `observer {name} {{ … }}` or choose another estimator")),
            );
        }
        if observers.reaction_torque.is_none() {
            checker.errors.push(
                Diagnostic::error(
                    codes::PID_ESTIMATOR,
                    "the PID's position estimate needs a reaction-torque observer, which the model does not declare",
                    source_map.locate("controller.pid"),
                )
                .with_label("sensorless control needs the reaction torque")
                .with_help("add `observer reaction_torque { bandwidth = …; }`"),
            );
        }
        let path = "controller.pid.derivative_bandwidth";
        let filter = checker.discretize(&systems::pid_derivative_filter(pid.derivative_bandwidth), path, "PID derivative filter")?;
        checker.check_stable(&filter.phi, path, "PID derivative filter");
        Some(PidDesign {
            target: pid.target.0,
            estimator: pid.estimator,
            kp: pid.kp,
            ki: pid.ki,
            kd: pid.kd,
            derivative_filter: filter,
            derivative_bandwidth: pid.derivative_bandwidth,
            current_limit: chain.actuator.current_limit,
            compensation_gain: observers.disturbance.as_ref().map(|dob| 1.0 / dob.nominal_torque_constant),
        })
    });

    if !checker.errors.is_empty() {
        return Err(checker.errors);
    }
    let mut design = ChainDesign {
        sample_time: model.sample_time,
        mass_names: chain.masses.iter().map(|mass| mass.name.clone()).collect(),
        total_mass_inertia,
        discretization_name: model.discretization.name(),
        current_limit: chain.actuator.current_limit,
        disturbance,
        reaction_torque,
        rigid_motion,
        position,
        model: model_observer,
        pid,
        analysis: None,
        robustness: None,
        warnings: Vec::new(),
    };
    if design.pid.is_some() {
        let span = source_map.locate("controller.pid");
        let internal = |error: crate::loops::interconnect::InterconnectError| {
            vec![Diagnostic::error(
                codes::INTERNAL_ERROR,
                format!("the closed-loop analysis failed: {error}; this is a bug in plantc"),
                span,
            )]
        };
        let report = ChainLoop::new(chain, &design)
            .and_then(|analysed| analysed.report(true))
            .map_err(internal)?;
        let gains = "the PID gains or the observer bandwidths";
        let found = loop_diagnostics(&report, span, "the PID", gains);
        if found.iter().any(Diagnostic::is_error) {
            let mut diagnostics = found;
            diagnostics.extend(design.warnings);
            return Err(diagnostics);
        }
        design.warnings.extend(found);
        design.analysis = Some(report);
        if let Some(first) = model.uncertainties.first() {
            let robustness = over_box(chain, &model.uncertainties, &design, INTERIOR_SAMPLES)
                .map_err(internal)?;
            let at = source_map.locate(&first.source_path());
            design
                .warnings
                .extend(robust_diagnostics(&robustness, at, "the PID", gains));
            design.robustness = Some(robustness);
        }
    }
    Ok(design)
}

fn mass_list(chain: &Chain) -> String {
    chain
        .masses
        .iter()
        .map(|mass| mass.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn design_model_observer(
    checker: &mut Checker<'_>,
    chain: &Chain,
    method: &ModelObserverMethod,
) -> Option<ModelObserverDesign> {
    let path = observer_path("model");
    let sample_time = checker.model.sample_time;
    let Some(reaction_torque) = &chain.observers.reaction_torque else {
        checker.errors.push(
            Diagnostic::error(
                codes::INCONSISTENT,
                "the model observer needs the reaction-torque observer",
                checker.source_map.locate(&path),
            )
            .with_label("its measurement is the estimated reaction torque")
            .with_help("add `observer reaction_torque { bandwidth = ... rad/s; }`"),
        );
        return None;
    };
    let (continuous, noise_input) = systems::model_observer_plant(chain, reaction_torque.bandwidth);
    let plant = checker.discretize(&continuous, &path, "model observer's plant")?;
    let n_states = plant.n_states();

    let (rank, smallest) = gains::observability(&plant.phi, &plant.c, sample_time);
    if rank < n_states {
        checker.errors.push(
            Diagnostic::error(
                codes::UNOBSERVABLE,
                format!(
                    "the model observer cannot see every chain state from the reaction torque: the observability matrix has rank {rank} of {n_states}"
                ),
                checker.source_map.locate(&path),
            )
            .with_label("unobservable configuration")
            .with_note(format!("smallest relative singular value {smallest:.3e}"))
            .with_help("use the recursive position observer, or change the sample time so that no two modes alias"),
        );
        return None;
    }

    let (gain, method_description) = match method {
        ModelObserverMethod::Kalman {
            process_noise,
            measurement_noise,
        } => {
            let noise_system = ContinuousSystem {
                a: continuous.a.clone(),
                b: noise_input,
                c: DMatrix::zeros(0, n_states),
                d: DMatrix::zeros(0, chain.masses.len()),
            };
            // The process noise is a torque held over each sample, so its covariance is mapped
            // through the ZOH input matrix whatever the model's discretisation (ARCHITECTURE.md).
            let noise_gamma = match discretize::zero_order_hold(&noise_system, sample_time) {
                Ok(system) => system.gamma,
                Err(_) => {
                    checker.numerical_failure(
                        &"the zero-order hold of the process noise is not finite",
                        &path,
                        "Kalman observer",
                    );
                    return None;
                }
            };
            let q = &noise_gamma * noise_gamma.transpose() * (process_noise * process_noise);
            let r = measurement_noise * measurement_noise;
            let Some(p) = gains::solve_filter_dare(&plant.phi, &plant.c, &q, r) else {
                checker.errors.push(
                    Diagnostic::error(
                        codes::RICCATI,
                        "the Kalman observer's Riccati equation has no stabilising solution",
                        checker.source_map.locate(&path),
                    )
                    .with_label("Kalman design failed")
                    .with_help(
                        "check the noise levels, or use `method = luenberger` with explicit poles",
                    ),
                );
                return None;
            };
            let description = format!(
                "Steady-state Kalman gain from the a-priori DARE solved by structure-preserving doubling, process noise {process_noise} N·m per mass, measurement noise {measurement_noise} N·m"
            );
            (gains::kalman_gain(&p, &plant.c, r), description)
        }
        ModelObserverMethod::Luenberger { poles } => {
            let discrete: Vec<f64> = poles
                .iter()
                .map(|pole| (-pole * sample_time).exp())
                .collect();
            match gains::luenberger_gain(&plant.phi, &plant.c, &discrete, sample_time) {
                Some(gain) => {
                    let list: Vec<String> = poles.iter().map(|pole| format!("-{pole}")).collect();
                    (
                        gain,
                        format!(
                            "Luenberger gain placing the error poles at e^(p Ts) for p = {} rad/s",
                            list.join(", ")
                        ),
                    )
                }
                None => {
                    checker.errors.push(
                        Diagnostic::error(
                            codes::POLE_PLACEMENT,
                            format!(
                                "the model observer's {} poles cannot be placed accurately",
                                poles.len()
                            ),
                            checker.source_map.locate(&path),
                        )
                        .with_label("pole placement failed")
                        .with_note(format!(
                            "the observer has {n_states} states and needs exactly that many poles"
                        ))
                        .with_help("spread the poles apart or use `method = kalman`"),
                    );
                    return None;
                }
            }
        }
    };
    let error_dynamics =
        &plant.phi * (DMatrix::<f64>::identity(n_states, n_states) - &gain * &plant.c);
    // check_stable reports a failed eigenvalue computation; the design is then discarded.
    let error_spectral_radius = pole_moduli(&error_dynamics)
        .map_or(f64::NAN, |moduli| moduli.into_iter().fold(0.0, f64::max));
    checker.check_stable(&error_dynamics, &path, "model observer's error dynamics");
    let modal =
        crate::realize::modal_realization(&closed_loop_observer(&plant, &gain, chain.masses.len()));
    Some(ModelObserverDesign {
        plant,
        gain,
        error_spectral_radius,
        method_description,
        modal,
    })
}

/// The current estimator as one block: inputs `(θ_m, θ̇_m, τ̂)`, state the a-priori `x̂⁻`,
/// outputs the positions of `x̂ = x̂⁻ + L (τ̂ − C x̂⁻ − D u)`:
///
/// ```text
/// x̂⁻[k+1] = Φ (I − L C) x̂⁻ + [Γ − Φ L D, Φ L] (u, τ̂)
/// θ̂[k]    = P (I − L C) x̂⁻ + [−P L D, P L] (u, τ̂)        (P selects the positions)
/// ```
pub fn closed_loop_observer(
    plant: &DiscreteSystem,
    gain: &DVector<f64>,
    n_masses: usize,
) -> DiscreteSystem {
    let n_states = plant.n_states();
    let identity = DMatrix::<f64>::identity(n_states, n_states);
    let correction = &identity - gain * &plant.c;
    let phi_gain = &plant.phi * gain;
    let mut gamma = DMatrix::<f64>::zeros(n_states, 3);
    gamma
        .view_mut((0, 0), (n_states, 2))
        .copy_from(&(&plant.gamma - &phi_gain * &plant.d));
    gamma.set_column(2, &phi_gain);
    let selection = DMatrix::<f64>::identity(n_masses, n_states);
    let position_gain = &selection * gain;
    let mut d = DMatrix::<f64>::zeros(n_masses, 3);
    d.view_mut((0, 0), (n_masses, 2))
        .copy_from(&(-&position_gain * &plant.d));
    d.set_column(2, &position_gain);
    DiscreteSystem {
        phi: &plant.phi * &correction,
        gamma,
        c: &selection * &correction,
        d,
    }
}

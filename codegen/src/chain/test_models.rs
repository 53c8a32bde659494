//! Hand-built IR of `models/three-inertia.plant` in SI units, for unit tests that must not
//! depend on the parser.

use plantc_dsl::ir::{
    Actuator, Chain, ChainObservers, Coupling, Discretization, DisturbanceObserver, Friction, Mass,
    MassId, Model, ModelObserver, ModelObserverMethod, Pid, Plant, PositionEstimator,
    ReactionTorqueObserver, RecursivePositionObserver,
};

/// `g·cm²` in kg·m².
const GRAM_SQUARE_CENTIMETRE: f64 = 1e-3 * 1e-4;

/// The three-inertia chain of Khalil, Kunt & Šabanović (2010), Table 1, with the 30 mm lever assumption.
pub fn three_inertia_chain() -> Chain {
    let lever_squared = 0.03 * 0.03;
    let friction = Friction {
        viscous: 2e-6,
        coulomb: 0.5e-3,
        coulomb_smoothing_velocity: 0.05,
        table: None,
    };
    let actuator = Actuator {
        name: "motor".into(),
        inertia: 209.0 * GRAM_SQUARE_CENTIMETRE,
        torque_constant: 40.6e-3,
        back_emf_constant: Some(1.0 / (235.0 * 2.0 * std::f64::consts::PI / 60.0)),
        friction: friction.clone(),
        current_limit: 3.0,
        encoder_counts: plantc_dsl::ir::DEFAULT_CHAIN_ENCODER_COUNTS,
        current_noise_rms: plantc_dsl::ir::DEFAULT_CURRENT_NOISE_RMS,
    };
    let coupling = Coupling {
        stiffness: 1.62e3 * lever_squared,
        damping: 0.084 * lever_squared,
    };
    let masses: Vec<Mass> = [("m1", 5152.99), ("m2", 5152.99), ("m3", 6192.707)]
        .into_iter()
        .map(|(name, grams)| Mass {
            name: name.into(),
            inertia: grams * GRAM_SQUARE_CENTIMETRE,
        })
        .collect();
    // The disturbance observer's nominal inertia is the whole chain, J_m + J_1 + J_2 + J_3.
    let chain_inertia = actuator.inertia + masses.iter().map(|mass| mass.inertia).sum::<f64>();
    Chain {
        observers: ChainObservers {
            disturbance: Some(DisturbanceObserver {
                bandwidth: 3.0,
                nominal_inertia: chain_inertia,
                nominal_torque_constant: actuator.torque_constant,
            }),
            reaction_torque: Some(ReactionTorqueObserver {
                bandwidth: 100.0,
                inertia: actuator.inertia,
                torque_constant: actuator.torque_constant,
                friction,
            }),
            position: Some(RecursivePositionObserver {
                derivative_bandwidth: 150.0,
            }),
            model: Some(ModelObserver {
                method: ModelObserverMethod::Kalman {
                    process_noise: 1e-3,
                    measurement_noise: 0.2e-3,
                },
            }),
        },
        actuator,
        masses,
        couplings: vec![coupling.clone(), coupling.clone(), coupling],
        output: MassId(2),
        pid: Some(Pid {
            target: MassId(2),
            estimator: PositionEstimator::Model,
            kp: 0.15,
            ki: 0.0,
            kd: 0.12,
            derivative_bandwidth: 20.0,
            specification: None,
        }),
    }
}

/// The whole model around [`three_inertia_chain`].
pub fn three_inertia_model() -> Model {
    Model {
        name: "three-inertia".into(),
        sample_time: 1e-3,
        discretization: Discretization::Zoh,
        plant: Plant::Chain(three_inertia_chain()),
    }
}

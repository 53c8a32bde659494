//! The example chain models of `models/`, built directly in Rust.
//!
//! In: nothing. Out: [`ir::Model`] values equal to what the front end produces for
//! `models/three-inertia.plant` and `models/two-inertia.plant`, with every number converted to
//! SI by hand (the conversions are written next to each value). Tests and benchmarks of the
//! simulator use them so that they do not depend on the parser; a test elsewhere checks that
//! the parsed files agree.

use plantc_dsl::ir;

/// `1 g·cm² = 1e-3 kg · 1e-4 m²`.
const GRAM_SQUARE_CENTIMETRE: f64 = 1e-7;

/// `models/three-inertia.plant`: Khalil, Kunt & Šabanović (2010), Table 1, springs at a 30 mm lever.
pub fn three_inertia() -> ir::Model {
    let lever: f64 = 0.030;
    let stiffness = 1.62e3 * lever * lever; // 1.62 kN/m · r² = 1.458 N·m/rad
    let damping = 0.084 * lever * lever; // 0.084 N·s/m · r² = 7.56e-5 N·m·s/rad
    let torque_constant = 40.6e-3;
    let rotor_inertia = 209.0 * GRAM_SQUARE_CENTIMETRE;
    // 235 rpm/V = 235 · 2π/60 rad/(V·s); the back-EMF constant is its reciprocal.
    let back_emf = 1.0 / (235.0 * 2.0 * std::f64::consts::PI / 60.0);
    let friction = ir::Friction {
        viscous: 2e-6,
        coulomb: 0.5e-3,
        coulomb_smoothing_velocity: 0.05,
        table: None,
    };
    let coupling = ir::Coupling { stiffness, damping };
    let mass_inertias = [5152.99, 5152.99, 6192.707].map(|grams| grams * GRAM_SQUARE_CENTIMETRE);
    // The disturbance observer's nominal inertia is the whole chain, J_m + J_1 + J_2 + J_3.
    let chain_inertia = rotor_inertia + mass_inertias.iter().sum::<f64>();
    let chain = ir::Chain {
        actuator: ir::Actuator {
            name: "motor".into(),
            inertia: rotor_inertia,
            torque_constant,
            back_emf_constant: Some(back_emf),
            friction: friction.clone(),
            current_limit: 3.0,
            encoder_counts: ir::DEFAULT_CHAIN_ENCODER_COUNTS,
            current_noise_rms: ir::DEFAULT_CURRENT_NOISE_RMS,
        },
        masses: ["m1", "m2", "m3"]
            .into_iter()
            .zip(mass_inertias)
            .map(|(name, inertia)| ir::Mass {
                name: name.into(),
                inertia,
            })
            .collect(),
        couplings: vec![coupling.clone(), coupling.clone(), coupling],
        output: ir::MassId(2),
        observers: ir::ChainObservers {
            disturbance: Some(ir::DisturbanceObserver {
                bandwidth: 3.0,
                nominal_inertia: chain_inertia,
                nominal_torque_constant: torque_constant,
            }),
            reaction_torque: Some(ir::ReactionTorqueObserver {
                bandwidth: 100.0,
                inertia: rotor_inertia,
                torque_constant,
                friction,
            }),
            position: Some(ir::RecursivePositionObserver {
                derivative_bandwidth: 150.0,
            }),
            model: Some(ir::ModelObserver {
                method: ir::ModelObserverMethod::Kalman {
                    process_noise: 1e-3,
                    measurement_noise: 0.2e-3,
                },
            }),
        },
        pid: Some(ir::Pid {
            target: ir::MassId(2),
            estimator: ir::PositionEstimator::Model,
            kp: 0.15,
            ki: 0.0,
            kd: 0.12,
            derivative_bandwidth: 20.0,
            specification: None,
        }),
    };
    ir::Model {
        name: "three-inertia".into(),
        sample_time: 1e-3,
        discretization: ir::Discretization::Zoh,
        uncertainties: Vec::new(),
        plant: ir::Plant::Chain(chain),
    }
}

/// `models/two-inertia.plant`: a 1 kW servo axis with a flexible shaft.
pub fn two_inertia() -> ir::Model {
    let rotor_inertia = 1.5e-4;
    let torque_constant = 0.64;
    // `back_emf = 0.64 V*s/rad` (k_e = k_t in SI units).
    let back_emf = 0.64;
    let friction = ir::Friction {
        viscous: 5e-5,
        coulomb: 20e-3,
        coulomb_smoothing_velocity: 0.8, // twice one count of the friction velocity (W0650)
        table: None,
    };
    let chain = ir::Chain {
        actuator: ir::Actuator {
            name: "motor".into(),
            inertia: rotor_inertia,
            torque_constant,
            back_emf_constant: Some(back_emf),
            friction: friction.clone(),
            current_limit: 15.0,
            encoder_counts: ir::DEFAULT_CHAIN_ENCODER_COUNTS,
            current_noise_rms: ir::DEFAULT_CURRENT_NOISE_RMS,
        },
        masses: vec![ir::Mass {
            name: "load".into(),
            inertia: 6e-4,
        }],
        couplings: vec![ir::Coupling {
            stiffness: 300.0,
            damping: 0.017,
        }],
        output: ir::MassId(0),
        observers: ir::ChainObservers {
            disturbance: Some(ir::DisturbanceObserver {
                bandwidth: 1000.0,
                nominal_inertia: rotor_inertia,
                nominal_torque_constant: torque_constant,
            }),
            reaction_torque: Some(ir::ReactionTorqueObserver {
                bandwidth: 1000.0,
                inertia: rotor_inertia,
                torque_constant,
                friction,
            }),
            position: Some(ir::RecursivePositionObserver {
                derivative_bandwidth: 3000.0,
            }),
            model: Some(ir::ModelObserver {
                method: ir::ModelObserverMethod::Kalman {
                    process_noise: 20e-3,
                    measurement_noise: 80e-3,
                },
            }),
        },
        pid: Some(ir::Pid {
            target: ir::MassId(0),
            estimator: ir::PositionEstimator::Model,
            kp: 0.09375,
            ki: 0.1875,
            kd: 0.009375,
            derivative_bandwidth: 100.0,
            specification: None,
        }),
    };
    ir::Model {
        name: "two-inertia".into(),
        sample_time: 0.25e-3,
        discretization: ir::Discretization::Zoh,
        uncertainties: Vec::new(),
        plant: ir::Plant::Chain(chain),
    }
}

/// The chain of a model built by this module (every fixture here is a chain).
pub fn chain_of(model: &ir::Model) -> Option<&ir::Chain> {
    match &model.plant {
        ir::Plant::Chain(chain) => Some(chain),
        ir::Plant::Manipulator(_) => None,
    }
}

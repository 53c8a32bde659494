//! The link masses that `constant-velocity` sweeps determine, from the gravity sinusoids of
//! the swept joints.
//!
//! With the centres of mass held at the model's values, gravity torque is linear in the link
//! masses: the sweep of joint `j` with the other joints held at `q_h` fits
//! `a_j cos q_j + b_j sin q_j` ([`crate::constant_velocity`]), and
//!
//! ```text
//! (a_j, b_j) = Σ_k m_k (α_jk, β_jk),   α_jk = g_j(q_h, q_j = 0),  β_jk = g_j(q_h, q_j = π/2)
//! ```
//!
//! where `g_j` is the gravity torque of an arm whose only mass is 1 kg on link `k` (the
//! runtime's Newton–Euler dynamics on the model's kinematics; the held positions are the
//! means of the other joints' logged positions over the sweep's plateaus). Every swept joint
//! gives two equations. They are whitened with the covariance of the sweep's `(a_j, b_j)` and
//! solved by least squares for the masses that appear in them.
//!
//! Which masses are fitted:
//! * a link whose unit-mass gravity torque stays below `|g|` × [`INVISIBLE_LEVER`] in every
//!   swept configuration is *invisible* and held: a base link below every swept joint, a
//!   link whose centre of mass lies on every swept axis, or a joint about the vertical;
//! * when the whitened, column-scaled regressor's condition number reaches
//!   [`RANK_CONDITION`], the masses with a large component in its weakest direction are held
//!   (`W0804`) and the rest refitted — a shoulder sweep alone sees the upper arm and forearm
//!   only through one combination of their masses; so are all masses left when there are
//!   fewer equations than masses;
//! * the masses held keep the model's values, and their gravity is subtracted first.
//!
//! Standard errors: the covariance `(X̃ᵀX̃)⁻¹` of the whitened regressor `X̃` propagates the
//! sweeps' own gravity-fit errors, and is multiplied by the residual's `χ²/dof` when that
//! exceeds 1 (the held centres of mass do not quite explain the sinusoids). Each mass is then
//! judged like every estimate ([`crate::estimate`]): written when positive and its relative
//! standard error is below `--max-relative-error`.
//!
//! Assumption: a mass change moves no centre of mass and leaves each link's rotational
//! inertia about its centre of mass as the model wrote it. Gravity at rest says nothing about
//! rotational inertia, and whether it should scale with the mass depends on where the change
//! is (a heavier tube, or a concentrated payload at the centre of mass); the model's tensor is
//! the better prior.

use nalgebra::{DMatrix, DVector, Matrix2};
use plantc_dsl::Diagnostic;
use plantc_dsl::codes;
use plantc_dsl::ir::Manipulator;
use plantc_runtime::manipulator::Arm;
use serde_json::{Value, json};

use crate::estimate::{Admissible, Estimate};
use crate::regression::{RANK_CONDITION, conditioning};
use crate::{Located, Request};

/// Lever below which a link's unit-mass gravity counts as none, m.
pub const INVISIBLE_LEVER: f64 = 1e-6;

/// One swept joint's gravity sinusoid.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Index of the swept joint.
    pub joint: usize,
    /// Positions of every joint during the sweep (the swept joint's entry is not used), SI.
    pub held: Vec<f64>,
    /// `(a, b)` of `a cos q + b sin q`, N·m.
    pub coefficients: [f64; 2],
    /// Their covariance, (N·m)².
    pub covariance: Matrix2<f64>,
}

/// The outcome of the mass fit.
#[derive(Debug, Clone, PartialEq)]
pub struct MassFit {
    /// One estimate per fitted mass (not yet judged).
    pub estimates: Vec<Estimate>,
    /// `W0804` for masses held as not separable.
    pub warnings: Vec<Located>,
    /// `report.json`'s `details.masses`.
    pub details: Value,
    /// Lines for the terminal.
    pub notes: Vec<String>,
}

/// The method every mass estimate names.
const METHOD: &str = "constant-velocity gravity (least squares of every sweep's a cos q + b sin q in the link masses, centres of mass and rotational inertia held)";

/// `(α, β)` rows of every sweep, one column per link: the gravity of 1 kg on that link.
fn unit_mass_columns(arm: &Manipulator, sweeps: &[Sweep]) -> Vec<Vec<f64>> {
    (0..arm.links.len())
        .map(|link| {
            let mut unit = arm.clone();
            for (index, other) in unit.links.iter_mut().enumerate() {
                other.mass = if index == link { 1.0 } else { 0.0 };
            }
            let dynamics = Arm::new(&unit);
            sweeps
                .iter()
                .flat_map(|sweep| {
                    [0.0, 0.5 * std::f64::consts::PI].map(|angle| {
                        let mut q = sweep.held.clone();
                        q[sweep.joint] = angle;
                        dynamics.gravity_torque(&q)[sweep.joint]
                    })
                })
                .collect()
        })
        .collect()
}

/// `L⁻¹` with `L Lᵀ` the covariance: rows multiplied by it have unit covariance. A singular
/// covariance (noise-free data) falls back to its diagonal, floored.
fn whitener(sweep: &Sweep) -> Matrix2<f64> {
    let scale = sweep.coefficients[0].hypot(sweep.coefficients[1]).max(1.0);
    let cholesky = sweep
        .covariance
        .cholesky()
        .and_then(|factor| factor.l().try_inverse());
    cholesky.unwrap_or_else(|| {
        let floor = (1e-12 * scale).powi(2);
        Matrix2::from_diagonal(&nalgebra::Vector2::new(
            1.0 / sweep.covariance[(0, 0)].max(floor).sqrt(),
            1.0 / sweep.covariance[(1, 1)].max(floor).sqrt(),
        ))
    })
}

/// Applies each sweep's whitener to its two entries of `values`.
fn whiten(whiteners: &[Matrix2<f64>], values: &[f64]) -> Vec<f64> {
    whiteners
        .iter()
        .enumerate()
        .flat_map(|(sweep, w)| {
            let pair = nalgebra::Vector2::new(values[2 * sweep], values[2 * sweep + 1]);
            let white = w * pair;
            [white[0], white[1]]
        })
        .collect()
}

/// The regression's columns, one per link: raw (N·m/kg) and whitened.
struct Columns {
    raw: Vec<Vec<f64>>,
    white: Vec<Vec<f64>>,
    whiteners: Vec<Matrix2<f64>>,
}

/// Which masses are fitted and which held, with why (module docs).
struct Selection {
    active: Vec<usize>,
    held: Vec<(usize, String)>,
    warnings: Vec<Located>,
    /// Of the active masses' whitened regressor (NaN when none is active).
    condition_number: f64,
}

/// `link.<name>.mass`.
fn mass_path(arm: &Manipulator, link: usize) -> String {
    format!("link.{}.mass", arm.links[link].name)
}

/// The masses to fit and those held, with why (module docs).
fn select(request: &Request<'_>, arm: &Manipulator, columns: &Columns) -> Selection {
    let gravity = arm.gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
    let mut selection = Selection {
        active: Vec::new(),
        held: Vec::new(),
        warnings: Vec::new(),
        condition_number: f64::NAN,
    };
    for (link, column) in columns.raw.iter().enumerate() {
        let largest = column.iter().fold(0.0_f64, |top, v| top.max(v.abs()));
        if largest.is_finite() && largest > gravity * INVISIBLE_LEVER {
            selection.active.push(link);
        } else {
            selection.held.push((link, INVISIBLE.into()));
        }
    }
    let rows = 2 * columns.whiteners.len();
    while !selection.active.is_empty() {
        let active = &selection.active;
        let (affected, why) = if rows < active.len() {
            (
                active.clone(),
                format!(
                    "{rows} equations (two per swept joint) cannot determine {} masses",
                    active.len()
                ),
            )
        } else {
            let chosen: Vec<Vec<f64>> = active.iter().map(|&k| columns.white[k].clone()).collect();
            let conditioning = match conditioning(&chosen) {
                Ok(conditioning) => conditioning,
                Err(error) => {
                    selection.condition_number = f64::NAN;
                    hold_all(
                        &mut selection,
                        request,
                        arm,
                        &format!("the gravity regression cannot be computed: {error}"),
                    );
                    break;
                }
            };
            selection.condition_number = conditioning.condition_number;
            if conditioning.condition_number < RANK_CONDITION {
                break;
            }
            let mut affected: Vec<usize> =
                conditioning.affected().iter().map(|&i| active[i]).collect();
            if affected.is_empty() {
                affected.clone_from(active);
            }
            let names: Vec<String> = affected.iter().map(|&k| mass_path(arm, k)).collect();
            let why = format!(
                "the sweeps' gravity sees {} only in a combination (condition number {:.3e})",
                names.join(", "),
                conditioning.condition_number
            );
            (affected, why)
        };
        for &link in &affected {
            let path = mass_path(arm, link);
            selection.warnings.push(not_separated(request, &path, &why));
            selection.held.push((link, format!("not separated: {why}")));
        }
        selection.active.retain(|link| !affected.contains(link));
    }
    if selection.active.is_empty() {
        selection.condition_number = f64::NAN;
    }
    selection
}

/// Holds every active mass of `selection` for `why`.
fn hold_all(selection: &mut Selection, request: &Request<'_>, arm: &Manipulator, why: &str) {
    for link in std::mem::take(&mut selection.active) {
        let path = mass_path(arm, link);
        selection.warnings.push(not_separated(request, &path, why));
        selection.held.push((link, format!("not separated: {why}")));
    }
}

/// Why an invisible mass is held.
const INVISIBLE: &str = "invisible: its gravity torque is zero at every swept joint (below every swept joint, its centre of mass on every swept axis, or the swept axes vertical)";

/// Least squares for the active masses, the held ones' gravity subtracted first: the
/// estimates and `details.masses.fit`.
fn solve(
    arm: &Manipulator,
    sweeps: &[Sweep],
    columns: &Columns,
    selection: &Selection,
) -> (Vec<Estimate>, Value) {
    let active = &selection.active;
    let rows = 2 * sweeps.len();
    let measured: Vec<f64> = sweeps.iter().flat_map(|s| s.coefficients).collect();
    let target: Vec<f64> = (0..rows)
        .map(|row| {
            let held: f64 = selection
                .held
                .iter()
                .map(|&(link, _)| arm.links[link].mass * columns.raw[link][row])
                .sum();
            measured[row] - held
        })
        .collect();
    let target = DVector::from_vec(whiten(&columns.whiteners, &target));
    let design = DMatrix::from_fn(rows, active.len(), |row, i| columns.white[active[i]][row]);
    let Some(inverse) = (design.transpose() * &design).try_inverse() else {
        return (Vec::new(), Value::Null);
    };
    let masses = &inverse * design.transpose() * &target;
    let chi2 = (&target - &design * &masses).norm_squared();
    let freedom = rows - active.len();
    let chi2_per_dof = (freedom > 0).then(|| chi2 / freedom as f64);
    let inflation = chi2_per_dof.unwrap_or(1.0).max(1.0);
    let estimates = active
        .iter()
        .enumerate()
        .map(|(i, &link)| {
            Estimate::new(
                vec![mass_path(arm, link)],
                arm.links[link].mass,
                masses[i],
                (inverse[(i, i)] * inflation).max(0.0).sqrt(),
                "kg",
                METHOD,
                Admissible::Positive,
            )
        })
        .collect();
    let details = json!({
        "condition_number": selection.condition_number,
        "equations": rows,
        "chi2_per_dof": chi2_per_dof,
        "standard_error_inflation": inflation.sqrt(),
    });
    (estimates, details)
}

/// Fits the masses (module docs).
pub fn fit(request: &Request<'_>, arm: &Manipulator, sweeps: &[Sweep]) -> MassFit {
    let raw = unit_mass_columns(arm, sweeps);
    let whiteners: Vec<Matrix2<f64>> = sweeps.iter().map(whitener).collect();
    let white = raw.iter().map(|c| whiten(&whiteners, c)).collect();
    let columns = Columns {
        raw,
        white,
        whiteners,
    };
    let selection = select(request, arm, &columns);
    let (estimates, fit_details) = if selection.active.is_empty() {
        (Vec::new(), Value::Null)
    } else {
        solve(arm, sweeps, &columns, &selection)
    };
    let held: Vec<Value> = selection
        .held
        .iter()
        .map(|(link, why)| json!({ "path": mass_path(arm, *link), "reason": why }))
        .collect();
    let swept: Vec<Value> = sweeps
        .iter()
        .map(|sweep| {
            let others: serde_json::Map<String, Value> = arm
                .joints
                .iter()
                .zip(&sweep.held)
                .enumerate()
                .filter(|(index, _)| *index != sweep.joint)
                .map(|(_, (joint, &position))| (joint.name.clone(), json!(position)))
                .collect();
            json!({ "joint": arm.joints[sweep.joint].name, "held_positions": others })
        })
        .collect();
    MassFit {
        estimates,
        warnings: selection.warnings,
        notes: selection
            .held
            .iter()
            .map(|(link, why)| {
                format!("{} kept at the model's value: {why}", mass_path(arm, *link))
            })
            .collect(),
        details: json!({
            "fit": fit_details,
            "held": held,
            "sweeps": swept,
            "assumption": "centres of mass, and rotational inertia about them, as the model writes them",
        }),
    }
}

/// The warning for a mass the sweeps cannot separate.
fn not_separated(request: &Request<'_>, path: &str, why: &str) -> Located {
    Located::model(
        Diagnostic::warning(
            codes::MASSES_NOT_SEPARATED,
            format!("`{path}` is not identified: {why}"),
            request.source_map.locate(path),
        )
        .with_label("the model's value is kept")
        .with_help("sweep another joint whose gravity weighs these links differently (the outermost joint first), or hold the other joints elsewhere"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Experiment, Options};
    use plantc_dsl::ir::Plant;

    /// The three-joint arm, and the sweeps of `joints` with the others at 0 whose `(a, b)`
    /// are the exact gravity of the arm with the forearm 10 % heavier, standard error 1 mN*m.
    fn arm_and_sweeps(joints: &[usize]) -> (plantc_dsl::Compiled, Vec<Sweep>) {
        let source = include_str!("../../models/three-dof-direct-drive.plant");
        let compiled = plantc_dsl::compile(source);
        let Some(Plant::Manipulator(arm)) = compiled.model.as_ref().map(|m| &m.plant) else {
            panic!("an arm");
        };
        let mut truth = arm.clone();
        truth.links[2].mass *= 1.1;
        let dynamics = Arm::new(&truth);
        let sweeps = joints
            .iter()
            .map(|&joint| {
                let at = |angle: f64| {
                    let mut q = vec![0.0; 3];
                    q[joint] = angle;
                    dynamics.gravity_torque(&q)[joint]
                };
                Sweep {
                    joint,
                    held: vec![0.0; 3],
                    coefficients: [at(0.0), at(0.5 * std::f64::consts::PI)],
                    covariance: Matrix2::identity() * 1e-6,
                }
            })
            .collect();
        (compiled, sweeps)
    }

    fn fit_of(joints: &[usize]) -> MassFit {
        let (compiled, sweeps) = arm_and_sweeps(joints);
        let model = compiled.model.as_ref().expect("compiles");
        let Plant::Manipulator(arm) = &model.plant else {
            panic!("an arm");
        };
        let request = Request {
            model,
            source_map: &compiled.source_map,
            source: "",
            experiment: Experiment::ConstantVelocity,
            logs: &[],
            options: &Options::default(),
            progress: None,
        };
        fit(&request, arm, &sweeps)
    }

    #[test]
    fn exact_sinusoids_give_the_masses_and_hold_the_invisible_one() {
        let fit = fit_of(&[0, 1, 2]);
        let found: Vec<(&str, f64)> = fit
            .estimates
            .iter()
            .map(|estimate| (estimate.path(), estimate.value))
            .collect();
        assert_eq!(found.len(), 2, "{found:?}");
        assert_eq!(found[0].0, "link.upper_arm.mass");
        assert!((found[0].1 - 6.0).abs() < 1e-9, "{found:?}");
        assert_eq!(found[1].0, "link.forearm.mass");
        assert!((found[1].1 - 2.75).abs() < 1e-9, "{found:?}");
        assert!(fit.warnings.is_empty());
        assert_eq!(fit.details["held"][0]["path"], "link.turret.mass");
        // Consistent data: the standard errors are the fits' own, propagated (not inflated).
        assert_eq!(fit.details["fit"]["standard_error_inflation"], 1.0);
        // The elbow sees the forearm alone (lever l_c3 = 0.21 m), the shoulder both (l_c2 =
        // 0.3 m, l_2 + l_c3 = 0.61 m): σ/(g l_c3) and σ √(1 + (0.61/0.21)²)/(g l_c2).
        let (sigma, g) = (1e-3, 9.81);
        let forearm = sigma / (g * 0.21);
        let upper_arm = sigma * (1.0 + (0.61_f64 / 0.21).powi(2)).sqrt() / (g * 0.3);
        for (estimate, expected) in fit.estimates.iter().zip([upper_arm, forearm]) {
            assert!(
                (estimate.standard_error / expected - 1.0).abs() < 1e-6,
                "{}: {} kg, expected {expected} kg",
                estimate.path(),
                estimate.standard_error
            );
        }
    }

    #[test]
    fn one_shoulder_sweep_holds_the_two_masses_it_sees_as_one() {
        let fit = fit_of(&[1]);
        assert!(fit.estimates.is_empty());
        let codes: Vec<&str> = fit.warnings.iter().map(|w| w.diagnostic.code).collect();
        assert_eq!(codes, [codes::MASSES_NOT_SEPARATED; 2]);
        assert_eq!(fit.details["held"].as_array().map(Vec::len), Some(3));
    }

    #[test]
    fn the_elbow_alone_gives_the_forearm() {
        let fit = fit_of(&[2]);
        assert_eq!(fit.estimates.len(), 1);
        assert_eq!(fit.estimates[0].path(), "link.forearm.mass");
        assert!((fit.estimates[0].value - 2.75).abs() < 1e-9);
    }
}

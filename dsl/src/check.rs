//! Semantic checks that look at more than one value at a time.
//!
//! Single values are range-checked where they are read (see `lower::common`). Here are the
//! checks across values: friction tables, inertia tensors, what a controller needs, and the
//! warnings that compare a model with its sample time.
//!
//! # Inertia tensor
//! A rigid body's inertia tensor about its centre of mass is symmetric with principal
//! moments `λ1, λ2, λ3` (its eigenvalues). Physically `λi = ∫ (rj² + rk²) dm`, so every
//! `λi ≥ 0` and `λi ≤ λj + λk` (the triangle inequality), with equality only for a body
//! that is flat in one plane. A body with mass must have `λi > 0`. The tolerance on the
//! triangle inequality is `1e-9 · (λ1 + λ2 + λ3)`, enough for decimal rounding of a
//! tensor written by hand and far below any real violation.
//!
//! # Warnings and their thresholds
//! * A disturbance or reaction-torque observer bandwidth `g` with `g·Ts > 0.5`
//!   ([`BANDWIDTH_FRACTION`]): the first-order filter pole `e^{-g Ts}` is then below 0.61, so
//!   the filter settles in about two samples and the continuous design, and the
//!   lag-matching argument of docs/THEORY.md §3, no longer describe what the discrete filter does.
//! * A filtered-derivative bandwidth or a Luenberger pole `p` above a quarter of the Nyquist
//!   frequency, `p·Ts > π/4` ([`DERIVATIVE_FRACTION`]): a sampled derivative `s g/(s + g)`
//!   there has lost its phase lead to the sample-and-hold (the hold alone lags `ω Ts/2`, 22°
//!   at that frequency), so it no longer behaves like its continuous design. This is the one
//!   place the bandwidth warnings are raised: `check` and `generate` report the same.
//! * A Coulomb ramp wider than [`COULOMB_RAMP_WARNING`] (1 rad/s or 1 m/s): below that speed
//!   the ramp acts like a large viscous friction, which is rarely what was measured.
//! * A chain's Coulomb ramp narrower than one encoder count of the velocity the
//!   reaction-torque observer evaluates friction at ([`crate::friction_quantum`]).
//! * The chain's fastest natural frequency `ω_max` against the sample time: a period
//!   `2π/ω_max` shorter than `Ts` ([`codes::SAMPLE_TIME_ABOVE_MODE_PERIOD`]) means the mode
//!   completes more than a cycle between samples and the controller cannot see it at all; a
//!   mode above the Nyquist frequency `π/Ts` ([`codes::MODE_ABOVE_NYQUIST`]) aliases to a
//!   lower frequency in every sampled signal. A chain whose modes cannot be computed in
//!   floating point is an error ([`codes::DERIVED_NOT_FINITE`]).

use crate::codes;
use crate::diag::{Diagnostic, Span};
use crate::eval::TableRow;
use crate::ir;
use crate::lower::common::{Context, pretty};

/// Observer bandwidth times sample time above which a warning is given.
pub const BANDWIDTH_FRACTION: f64 = 0.5;
/// Filtered-derivative bandwidth (or Luenberger pole) times sample time above which a warning
/// is given: a quarter of the Nyquist frequency `π/Ts`.
pub const DERIVATIVE_FRACTION: f64 = std::f64::consts::FRAC_PI_4;
/// Coulomb ramp width above which a warning is given, rad/s (m/s).
pub const COULOMB_RAMP_WARNING: f64 = 1.0;

/// Validates a friction table read from the model: at least two points, velocities strictly
/// increasing. Returns it in IR form when valid.
pub fn friction_table(
    points: &[(f64, f64)],
    rows: &[TableRow],
    table_span: Span,
    context: &mut Context,
) -> Option<ir::FrictionTable> {
    if points.len() < 2 {
        context.report(
            Diagnostic::error(
                codes::BAD_FRICTION_TABLE,
                format!("a friction table needs at least two points, found {}", points.len()),
                table_span,
            )
            .with_label("too few points to interpolate")
            .with_help("give at least two `velocity => friction` points, or use `coulomb` and `viscous` instead"),
        );
        return None;
    }
    let mut valid = true;
    for index in 1..points.len() {
        let (previous, current) = (points[index - 1].0, points[index].0);
        if current == previous {
            context.report(
                Diagnostic::error(
                    codes::BAD_FRICTION_TABLE,
                    format!("the velocity {} appears twice in the friction table", pretty(current)),
                    rows[index].velocity_span,
                )
                .with_label("repeated velocity")
                .with_secondary(rows[index - 1].velocity_span, "first given here")
                .with_help("each velocity may appear once; a jump in friction needs two close but distinct velocities"),
            );
            valid = false;
        } else if current < previous {
            context.report(
                Diagnostic::error(
                    codes::BAD_FRICTION_TABLE,
                    "the friction table is not sorted by velocity",
                    rows[index].velocity_span,
                )
                .with_label(format!(
                    "{} comes after the larger {}",
                    pretty(current),
                    pretty(previous)
                ))
                .with_secondary(rows[index - 1].velocity_span, "previous point")
                .with_help("list the points from the most negative velocity to the most positive"),
            );
            valid = false;
        }
    }
    valid.then(|| ir::FrictionTable {
        velocity: points.iter().map(|(velocity, _)| *velocity).collect(),
        torque: points.iter().map(|(_, torque)| *torque).collect(),
    })
}

/// Principal moments of a symmetric 3×3 tensor, ascending; an error when entries near the
/// float range make them incomputable.
pub fn principal_moments(
    tensor: &[[f64; 3]; 3],
) -> Result<[f64; 3], crate::numeric::NumericalError> {
    let matrix = nalgebra::DMatrix::from_fn(3, 3, |row, column| tensor[row][column]);
    let eigen = crate::numeric::symmetric_eigen(matrix)?;
    let mut moments = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    moments.sort_by(f64::total_cmp);
    Ok(moments)
}

/// What is physically wrong with the inertia tensor (about the centre of mass) of a body of
/// `mass` (see the module docs), if anything. Shared by the model checker and the URDF
/// importer, so a tensor passes one exactly when it passes the other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InertiaProblem {
    /// Entries so large (near the float range) that the principal moments cannot be computed.
    Incomputable(crate::numeric::NumericalError),
    /// A massless body with a non-zero tensor.
    MasslessWithInertia,
    /// A body with mass whose smallest principal moment is not positive; the principal
    /// moments, ascending.
    NotPositiveDefinite([f64; 3]),
    /// The largest principal moment exceeds the sum of the other two (beyond the tolerance);
    /// the principal moments, ascending.
    TriangleInequality([f64; 3]),
}

/// The [`InertiaProblem`] of a body, or `None` for a physical one.
pub fn inertia_problem(mass: f64, tensor: &[[f64; 3]; 3]) -> Option<InertiaProblem> {
    if mass == 0.0 {
        let all_zero = tensor.iter().flatten().all(|value| *value == 0.0);
        return (!all_zero).then_some(InertiaProblem::MasslessWithInertia);
    }
    let moments = match principal_moments(tensor) {
        Ok(moments) => moments,
        Err(error) => return Some(InertiaProblem::Incomputable(error)),
    };
    if moments[0] <= 0.0 {
        return Some(InertiaProblem::NotPositiveDefinite(moments));
    }
    let tolerance = 1e-9 * (moments[0] + moments[1] + moments[2]);
    (moments[2] > moments[0] + moments[1] + tolerance)
        .then_some(InertiaProblem::TriangleInequality(moments))
}

/// The principal moments as a model writes them: `"0.1, 0.2, 0.3 kg*m^2"`.
pub fn moments_text(moments: &[f64; 3]) -> String {
    format!(
        "{}, {}, {} kg*m^2",
        pretty(moments[0]),
        pretty(moments[1]),
        pretty(moments[2])
    )
}

/// Checks a link's inertia tensor against its mass (see the module docs).
pub fn inertia_tensor(
    mass: f64,
    tensor: &[[f64; 3]; 3],
    span: Span,
    mass_span: Span,
    context: &mut Context,
) {
    match inertia_problem(mass, tensor) {
        None => {}
        Some(InertiaProblem::Incomputable(error)) => context.report(
            Diagnostic::error(
                codes::DERIVED_NOT_FINITE,
                "the principal moments of this inertia tensor cannot be computed",
                span,
            )
            .with_label(error.to_string())
            .with_help(
                "the entries are too large for 64-bit floats; check the unit and the exponents",
            ),
        ),
        Some(InertiaProblem::MasslessWithInertia) => context.report(
            Diagnostic::error(
                codes::INERTIA_NOT_POSITIVE_DEFINITE,
                "a massless link must have a zero inertia tensor",
                span,
            )
            .with_label("non-zero inertia")
            .with_secondary(mass_span, "the mass is zero")
            .with_help("give the link its mass, or remove the inertia"),
        ),
        Some(InertiaProblem::NotPositiveDefinite(moments)) => context.report(
            Diagnostic::error(codes::INERTIA_NOT_POSITIVE_DEFINITE, "the inertia tensor is not positive definite", span)
                .with_label(format!("principal moments {}", moments_text(&moments)))
                .with_secondary(mass_span, "a link with mass needs positive principal moments")
                .with_help("check the signs of the products of inertia (ixy, ixz, iyz) and that ixx, iyy, izz are positive"),
        ),
        Some(InertiaProblem::TriangleInequality(moments)) => context.report(
            Diagnostic::error(codes::INERTIA_TRIANGLE_INEQUALITY, "the principal moments break the triangle inequality", span)
                .with_label(format!("{} > {} + {}", pretty(moments[2]), pretty(moments[0]), pretty(moments[1])))
                .with_help(format!(
                    "no rigid body has these principal moments ({}): each must be at most the sum of the other two",
                    moments_text(&moments)
                )),
        ),
    }
}

/// A PID needs the disturbance observer and the position observer it estimates with.
pub fn pid_requirements(
    estimator: ir::PositionEstimator,
    observers: &ir::ChainObservers,
    pid_span: Span,
    context: &mut Context,
) {
    if observers.disturbance.is_none() {
        context.report_unless_misspelt(
            "observer disturbance",
            Diagnostic::error(
                codes::INCONSISTENT,
                "the PID controller needs a disturbance observer",
                pid_span,
            )
            .with_label("compensates the estimated disturbance")
            .with_help("add `observer disturbance { bandwidth = ... rad/s; }`"),
        );
    }
    let (missing, example) = match estimator {
        ir::PositionEstimator::Model if observers.model.is_none() => (
            Some("model"),
            "observer model { method = kalman; process_noise = ... N*m; measurement_noise = ... N*m; }",
        ),
        ir::PositionEstimator::Recursive if observers.position.is_none() => (
            Some("position"),
            "observer position { derivative_bandwidth = ... rad/s; }",
        ),
        _ => (None, ""),
    };
    if let Some(kind) = missing {
        let span = context
            .source_map
            .get("controller.pid.estimator")
            .unwrap_or(pid_span);
        context.report_unless_misspelt(
            format!("observer {kind}"),
            Diagnostic::error(codes::INCONSISTENT, format!("the PID controller estimates its position with the {kind} observer, which is missing"), span)
                .with_label(format!("uses `observer {kind}`"))
                .with_help(format!("add `{example}`")),
        );
    }
}

fn bandwidth_warning(
    bandwidth: f64,
    sample_time: f64,
    limit: f64,
    path: &str,
    context: &mut Context,
) {
    let product = bandwidth * sample_time;
    if product <= limit {
        return;
    }
    let span = context.source_map.locate(path);
    let sample_span = context.source_map.locate("sample_time");
    context.report(
        Diagnostic::warning(
            codes::BANDWIDTH_HIGH,
            format!(
                "the bandwidth {} rad/s is high for a sample time of {} s",
                pretty(bandwidth),
                pretty(sample_time)
            ),
            span,
        )
        .with_label(format!("bandwidth * sample_time = {}", pretty(product)))
        .with_secondary(sample_span, "sample time")
        .with_note(format!(
            "plantc warns when bandwidth * sample_time > {}",
            pretty(limit)
        ))
        .with_help(format!(
            "lower the bandwidth to at most {} rad/s or sample faster",
            pretty(limit / sample_time)
        )),
    );
}

fn coulomb_warning(
    friction: &ir::Friction,
    path: &str,
    velocity_unit: &str,
    context: &mut Context,
) {
    if friction.coulomb > 0.0 && friction.coulomb_smoothing_velocity > COULOMB_RAMP_WARNING {
        let span = context.source_map.locate(path);
        context.report(
            Diagnostic::warning(
                codes::COULOMB_RAMP_WIDE,
                format!(
                    "the Coulomb ramp is {} {velocity_unit} wide, unusually large",
                    pretty(friction.coulomb_smoothing_velocity)
                ),
                span,
            )
            .with_label("Coulomb friction reaches its level only at this speed")
            .with_help(format!(
                "below this speed the ramp acts like viscous friction; typical widths are 0.001 to 0.1 {velocity_unit}"
            )),
        );
    }
}

/// The mode checks of the module docs.
fn chain_modes_against_sample_time(chain: &ir::Chain, sample_time: f64, context: &mut Context) {
    let modes = match crate::facts::chain_modes(chain) {
        Ok(modes) => modes,
        Err(error) => {
            // Located at the stiffest coupling, the usual culprit.
            let mut nodes = vec![chain.actuator.name.as_str()];
            nodes.extend(chain.masses.iter().map(|mass| mass.name.as_str()));
            let stiffest = chain
                .couplings
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.stiffness.total_cmp(&b.1.stiffness))
                .map_or(0, |(index, _)| index);
            let span = match (nodes.get(stiffest), nodes.get(stiffest + 1)) {
                (Some(a), Some(b)) => context
                    .source_map
                    .locate(&format!("coupling.{a}-{b}.stiffness")),
                _ => context.source_map.locate("sample_time"),
            };
            context.report(
                Diagnostic::error(
                    codes::DERIVED_NOT_FINITE,
                    "the natural frequencies of this chain cannot be computed",
                    span,
                )
                .with_label(error.to_string())
                .with_help(
                    "inertias and stiffnesses this far apart do not fit 64-bit floats; \
                     check their units and exponents",
                ),
            );
            return;
        }
    };
    let Some((mode, &fastest)) = modes
        .frequencies_rad_s
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
    else {
        return;
    };
    let nyquist = std::f64::consts::PI / sample_time;
    if fastest <= nyquist {
        return;
    }
    let period = std::f64::consts::TAU / fastest;
    let hertz = |omega: f64| pretty(omega / std::f64::consts::TAU);
    let (code, message) = if sample_time > period {
        (
            codes::SAMPLE_TIME_ABOVE_MODE_PERIOD,
            format!(
                "the sample time {} s is longer than the period {} s of the chain's fastest mode ({} Hz)",
                pretty(sample_time),
                pretty(period),
                hertz(fastest)
            ),
        )
    } else {
        (
            codes::MODE_ABOVE_NYQUIST,
            format!(
                "the chain's fastest mode ({} Hz) is above the Nyquist frequency {} Hz of the sample time",
                hertz(fastest),
                hertz(nyquist)
            ),
        )
    };
    let above = modes
        .frequencies_rad_s
        .iter()
        .filter(|omega| **omega > nyquist)
        .count();
    let mut nodes = vec![chain.actuator.name.as_str()];
    nodes.extend(chain.masses.iter().map(|mass| mass.name.as_str()));
    let moving = modes.shapes[mode]
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or(0, |(node, _)| node);
    let node_path = format!("{}.inertia", nodes[moving]);
    let node_span = context.source_map.locate(&node_path);
    let sample_span = context.source_map.locate("sample_time");
    context.report(
        Diagnostic::warning(code, message, sample_span)
            .with_label("sample time")
            .with_secondary(
                node_span,
                format!("`{}` moves most in that mode", nodes[moving]),
            )
            .with_note(format!(
                "{above} of the chain's modes {} above {} Hz; the sampled signals alias {}",
                if above == 1 { "is" } else { "are" },
                hertz(nyquist),
                if above == 1 { "it" } else { "them" }
            ))
            .with_help(format!(
                "sample faster than {} s, or check the units of the inertias and stiffnesses",
                pretty(std::f64::consts::PI / fastest)
            )),
    );
}

/// Warnings comparing the model with its sample time, and unusual friction ramps.
pub fn warnings(model: &ir::Model, context: &mut Context) {
    let sample_time = model.sample_time;
    match &model.plant {
        ir::Plant::Chain(chain) => {
            chain_modes_against_sample_time(chain, sample_time, context);
            crate::friction_quantum::check(chain, context);
            coulomb_warning(
                &chain.actuator.friction,
                &format!("{}.coulomb_smoothing", chain.actuator.name),
                "rad/s",
                context,
            );
            let observers = &chain.observers;
            if let Some(observer) = &observers.disturbance {
                bandwidth_warning(
                    observer.bandwidth,
                    sample_time,
                    BANDWIDTH_FRACTION,
                    "observer.disturbance.bandwidth",
                    context,
                );
            }
            if let Some(observer) = &observers.reaction_torque {
                bandwidth_warning(
                    observer.bandwidth,
                    sample_time,
                    BANDWIDTH_FRACTION,
                    "observer.reaction_torque.bandwidth",
                    context,
                );
            }
            if let Some(observer) = &observers.position {
                bandwidth_warning(
                    observer.derivative_bandwidth,
                    sample_time,
                    DERIVATIVE_FRACTION,
                    "observer.position.derivative_bandwidth",
                    context,
                );
            }
            if let Some(ir::ModelObserver {
                method: ir::ModelObserverMethod::Luenberger { poles },
            }) = &observers.model
            {
                for (index, pole) in poles.iter().enumerate() {
                    bandwidth_warning(
                        *pole,
                        sample_time,
                        DERIVATIVE_FRACTION,
                        &format!("observer.model.poles.{index}"),
                        context,
                    );
                }
            }
            if let Some(pid) = &chain.pid {
                bandwidth_warning(
                    pid.derivative_bandwidth,
                    sample_time,
                    DERIVATIVE_FRACTION,
                    "controller.pid.derivative_bandwidth",
                    context,
                );
            }
        }
        ir::Plant::Manipulator(manipulator) => {
            for joint in &manipulator.joints {
                coulomb_warning(
                    &joint.friction,
                    &format!("joint.{}.friction.coulomb_smoothing", joint.name),
                    match joint.kind {
                        ir::JointKind::Revolute => "rad/s",
                        ir::JointKind::Prismatic => "m/s",
                    },
                    context,
                );
            }
            let observers = [
                (
                    &manipulator.observers.disturbance,
                    "observer.disturbance.bandwidth",
                ),
                (
                    &manipulator.observers.reaction_torque,
                    "observer.reaction_torque.bandwidth",
                ),
            ];
            for (observer, path) in observers {
                if let Some(observer) = observer {
                    for (joint, bandwidth) in manipulator.joints.iter().zip(&observer.bandwidth) {
                        bandwidth_warning(
                            *bandwidth,
                            sample_time,
                            BANDWIDTH_FRACTION,
                            &format!("{path}.{}", joint.name),
                            context,
                        );
                    }
                }
            }
            if let Some(force) = &manipulator.force {
                undamped_force_axes_warning(force, context);
            }
        }
    }
}

/// The hybrid law of Murakami, Yu & Ohnishi (1993) leaves a force axis a double integrator of the force error.
fn undamped_force_axes_warning(force: &ir::ForceController, context: &mut Context) {
    if force.force_damping > 0.0 || force.force_axes.is_empty() {
        return;
    }
    let span = context.source_map.locate("controller.force");
    context.report(
        Diagnostic::warning(
            codes::UNDAMPED_FORCE_AXES,
            "the force axes have no velocity damping",
            span,
        )
        .with_label("`force_damping` is zero")
        .with_note(
            "out of contact, or whenever the force estimate equals the command, the tool keeps \
             whatever velocity it has along a force axis",
        )
        .with_help(
            "add `force_damping = ... 1/s;`: against a surface of stiffness K_w it adds \
             force_damping / (2 sqrt(kf K_w)) to the force loop's damping ratio",
        ),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors_for(mass: f64, tensor: [[f64; 3]; 3]) -> Vec<&'static str> {
        let mut context = Context::default();
        inertia_tensor(
            mass,
            &tensor,
            Span::new(0, 1),
            Span::new(0, 1),
            &mut context,
        );
        context
            .diagnostics
            .iter()
            .map(|diagnostic| diagnostic.code)
            .collect()
    }

    #[test]
    fn inertia_tensor_checks() {
        let diagonal = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        assert!(errors_for(1.0, diagonal(1.0, 1.0, 1.0)).is_empty());
        // A thin rod: 1e-4 + 0.0417 >= 0.0417.
        assert!(errors_for(2.0, diagonal(1e-4, 0.0417, 0.0417)).is_empty());
        // A flat plate sits exactly on the triangle inequality: accepted.
        assert!(errors_for(1.0, diagonal(1.0, 2.0, 3.0)).is_empty());
        assert_eq!(
            errors_for(1.0, diagonal(1.0, 1.0, 3.0)),
            [codes::INERTIA_TRIANGLE_INEQUALITY]
        );
        assert_eq!(
            errors_for(1.0, diagonal(1.0, -1.0, 1.0)),
            [codes::INERTIA_NOT_POSITIVE_DEFINITE]
        );
        // Positive diagonal but a large product of inertia: eigenvalues 1 ± 2 → one negative.
        let mut skew = diagonal(1.0, 1.0, 1.0);
        skew[0][1] = 2.0;
        skew[1][0] = 2.0;
        assert_eq!(
            errors_for(1.0, skew),
            [codes::INERTIA_NOT_POSITIVE_DEFINITE]
        );
        assert!(errors_for(0.0, diagonal(0.0, 0.0, 0.0)).is_empty());
        assert_eq!(
            errors_for(0.0, diagonal(1.0, 1.0, 1.0)),
            [codes::INERTIA_NOT_POSITIVE_DEFINITE]
        );
    }

    #[test]
    fn principal_moments_of_a_rotated_tensor() {
        // diag(1, 2, 3) rotated 45° about z: [[1.5, -0.5, 0], [-0.5, 1.5, 0], [0, 0, 3]].
        let moments = principal_moments(&[[1.5, -0.5, 0.0], [-0.5, 1.5, 0.0], [0.0, 0.0, 3.0]])
            .expect("moments");
        for (moment, expected) in moments.iter().zip([1.0, 2.0, 3.0]) {
            assert!((moment - expected).abs() < 1e-12);
        }
    }
    fn rows(points: &[(f64, f64)]) -> Vec<TableRow> {
        points
            .iter()
            .enumerate()
            .map(|(index, (velocity, torque))| TableRow {
                velocity: crate::units::Quantity::number(*velocity),
                torque: crate::units::Quantity::number(*torque),
                velocity_span: Span::new(10 * index, 10 * index + 2),
                torque_span: Span::new(10 * index + 5, 10 * index + 7),
            })
            .collect()
    }

    fn table(points: &[(f64, f64)]) -> (Option<ir::FrictionTable>, Vec<&'static str>) {
        let mut context = Context::default();
        let table = friction_table(points, &rows(points), Span::new(0, 50), &mut context);
        let codes = context.diagnostics.iter().map(|d| d.code).collect();
        (table, codes)
    }

    #[test]
    fn a_valid_friction_table_is_accepted_as_written() {
        // Two points are enough to interpolate.
        let (accepted, codes) = table(&[(-1.0, -0.002), (2.0, 0.003)]);
        assert!(codes.is_empty(), "{codes:?}");
        let accepted = accepted.expect("two points make a table");
        assert_eq!(accepted.velocity, [-1.0, 2.0]);
        assert_eq!(accepted.torque, [-0.002, 0.003]);
        let (accepted, _) = table(&[(-1.0, -0.001), (0.0, 0.0), (2.0, 0.003)]);
        assert_eq!(accepted.expect("three points").velocity, [-1.0, 0.0, 2.0]);
        // One point, a repeated and an unsorted velocity are errors.
        for bad in [
            vec![(0.0, 0.0)],
            vec![(0.0, 0.0), (0.0, 1.0)],
            vec![(1.0, 0.0), (0.0, 1.0)],
        ] {
            let (rejected, codes) = table(&bad);
            assert!(rejected.is_none(), "{bad:?}");
            assert_eq!(codes, [codes::BAD_FRICTION_TABLE], "{bad:?}");
        }
    }

    #[test]
    fn a_bad_friction_row_points_at_itself_and_at_the_row_before() {
        for points in [
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)],
            [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0)],
        ] {
            let mut context = Context::default();
            assert!(
                friction_table(&points, &rows(&points), Span::new(0, 50), &mut context).is_none()
            );
            let [diagnostic] = &context.diagnostics[..] else {
                panic!("one diagnostic for {points:?}")
            };
            assert_eq!(diagnostic.primary.span, Span::new(20, 22), "{points:?}");
            let secondary: Vec<Span> = diagnostic
                .secondary
                .iter()
                .map(|label| label.span)
                .collect();
            assert_eq!(secondary, [Span::new(10, 12)], "{points:?}");
        }
    }

    #[test]
    fn the_triangle_inequality_tolerance_is_a_billionth_of_the_trace() {
        let diagonal = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        // diag(1, 2, 3 + ε): the trace is 6, so the tolerance is 6e-9. Excesses of 5.5e-9 and
        // 6.5e-9 sit on either side of it, and tell it apart from 5e-9 (1·2 + 3) or 7e-9
        // (1 + 2·3), the nearest wrong combinations of the moments.
        assert!(errors_for(1.0, diagonal(1.0, 2.0, 3.0 + 5.5e-9)).is_empty());
        assert_eq!(
            errors_for(1.0, diagonal(1.0, 2.0, 3.0 + 6.5e-9)),
            [codes::INERTIA_TRIANGLE_INEQUALITY]
        );
        // The tolerance scales with the tensor: the same relative excess at 1000× the size.
        assert!(errors_for(1.0, diagonal(1e3, 2e3, 3e3 + 5.5e-6)).is_empty());
        assert_eq!(
            errors_for(1.0, diagonal(1e3, 2e3, 3e3 + 6.5e-6)),
            [codes::INERTIA_TRIANGLE_INEQUALITY]
        );
    }

    #[test]
    fn only_a_wide_ramp_of_a_real_coulomb_friction_warns() {
        let warnings = |coulomb: f64, ramp: f64| {
            let mut context = Context::default();
            let friction = ir::Friction {
                coulomb,
                coulomb_smoothing_velocity: ramp,
                ..ir::Friction::NONE
            };
            coulomb_warning(&friction, "actuator.motor.coulomb", "rad/s", &mut context);
            context
                .diagnostics
                .iter()
                .map(|d| d.code)
                .collect::<Vec<_>>()
        };
        assert_eq!(warnings(0.01, 2.0), [codes::COULOMB_RAMP_WIDE]);
        // No Coulomb friction: the ramp width means nothing, so nothing to warn about.
        assert!(warnings(0.0, 2.0).is_empty());
        // At the threshold itself, and below it, no warning.
        assert!(warnings(0.01, COULOMB_RAMP_WARNING).is_empty());
        assert!(warnings(0.01, 0.05).is_empty());
    }
}

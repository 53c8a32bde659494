//! The catalogue of diagnostic codes.
//!
//! `E0xxx` are errors (the model is rejected), `W0xxx` warnings. Codes are stable: tests and
//! users may match on them. Hundreds group the phase: `E00xx` syntax and input, `E01xx`
//! units and values, `E02xx` names and structure, `E03xx` physical validity, `E05xx` code
//! generation (reported by `plantc-codegen` while deriving, located through the source map),
//! `E06xx` the closed loop (reported by `plantc-codegen`'s loop analysis), `E07xx` the URDF
//! importer (`plantc-urdf`; located in the URDF, not in a model), `E08xx` identification from
//! logged data (`plantc identify`, located in the CSV log or in the model) and mismatched-plant
//! simulation (`plantc simulate --truth`). Warnings follow the same grouping: `W00xx` the front
//! end, `W06xx` the closed loop and its observers, `W07xx` the URDF importer, `W08xx` identification.
//!
//! Every code here has a row (meaning and an example) in the table of diagnostic codes in
//! `docs/LANGUAGE.md` §6; `dsl/tests/codes_documented.rs` checks the two against each other.

/// The text does not follow the grammar (also: an empty file).
pub const SYNTAX: &str = "E0001";
/// Brackets nested deeper than [`crate::syntax::MAX_NESTING_DEPTH`].
pub const NESTING_TOO_DEEP: &str = "E0002";
/// The file is not valid UTF-8.
pub const INVALID_UTF8: &str = "E0003";
/// The text is longer than [`crate::MAX_SOURCE_BYTES`].
pub const INPUT_TOO_LARGE: &str = "E0004";
/// More than [`crate::diag::MAX_ERRORS`] errors: the first ones are reported, the rest only
/// counted (this diagnostic says how many).
pub const TOO_MANY_ERRORS: &str = "E0005";

/// A unit name that is not in the unit table.
pub const UNKNOWN_UNIT: &str = "E0101";
/// A value whose dimension is not the one the property expects.
pub const WRONG_UNIT: &str = "E0102";
/// A number that is not finite (overflow to infinity, NaN from arithmetic).
pub const NOT_FINITE: &str = "E0103";
/// An operation that needs dimensionless or integer operands (`2^x`, `1 kg + 1 m`).
pub const INVALID_ARITHMETIC: &str = "E0104";
/// A list where a single value is expected, a table where a list is, and so on.
pub const WRONG_SHAPE: &str = "E0105";
/// A name used in arithmetic that is not a `let` constant.
pub const UNKNOWN_CONSTANT: &str = "E0106";
/// A word (`kalman`, `y`, `revolute`) that is not one of the allowed choices.
pub const UNKNOWN_WORD: &str = "E0107";
/// A unit power or a dimension exponent beyond ±[`crate::units::MAX_EXPONENT`] (`m^1000`,
/// or powers of powers): no physical quantity has one, and the exponent is never saturated.
pub const EXPONENT_OUT_OF_RANGE: &str = "E0108";
/// A non-zero value smaller in magnitude than the smallest normal 64-bit float (about
/// 2.2e-308) after unit conversion: it has lost precision, and its reciprocal is infinite.
pub const SUBNORMAL: &str = "E0109";
/// A `let` constant defined in terms of itself (`let lever = lever;`).
pub const SELF_REFERENCE: &str = "E0110";
/// A quantity derived from the model is not finite: the sample time of a `sample_rate`, a
/// natural frequency of the chain.
pub const DERIVED_NOT_FINITE: &str = "E0111";
/// A unit written with spaces around `*` or `/` (`0.05 A * s / rad`), so that its unit names
/// are read as constants.
pub const SPACED_UNIT: &str = "E0120";

/// A property that the block does not have.
pub const UNKNOWN_PROPERTY: &str = "E0201";
/// A block that is not allowed here.
pub const UNKNOWN_BLOCK: &str = "E0202";
/// Two things with the same name, or the same property twice.
pub const DUPLICATE: &str = "E0203";
/// A required property or block is missing.
pub const MISSING: &str = "E0204";
/// A reference to a name that does not exist (pid target, output, tool link).
pub const DANGLING_REFERENCE: &str = "E0205";
/// A block header with the wrong words (`mass { }` without a name).
pub const BAD_HEADER: &str = "E0206";
/// Parts that contradict each other (couplings given both uniformly and per pair, a
/// controller whose observer is missing, overlapping force and position axes).
pub const INCONSISTENT: &str = "E0207";
/// A list with the wrong number of elements.
pub const WRONG_LENGTH: &str = "E0208";

/// A value that must be positive is zero or negative.
pub const NOT_POSITIVE: &str = "E0301";
/// A value that must not be negative is negative.
pub const NEGATIVE: &str = "E0302";
/// An inertia tensor that is not positive definite (or not zero for a massless link).
pub const INERTIA_NOT_POSITIVE_DEFINITE: &str = "E0303";
/// Principal moments that break the triangle inequality.
pub const INERTIA_TRIANGLE_INEQUALITY: &str = "E0304";
/// A friction table that is unsorted, has a repeated velocity or a single point.
pub const BAD_FRICTION_TABLE: &str = "E0305";
/// A chain without masses or a manipulator without joints.
pub const EMPTY_PLANT: &str = "E0306";
/// A joint axis of zero length.
pub const ZERO_AXIS: &str = "E0307";
/// Joint limits with `lower >= upper`.
pub const BAD_LIMITS: &str = "E0308";
/// More masses or joints than plantc generates code for ([`crate::lower::MAX_BODIES`]).
pub const TOO_MANY_BODIES: &str = "E0309";

/// A discrete pole on or outside the unit circle.
pub const UNSTABLE: &str = "E0501";
/// The model observer cannot see every state from the reaction torque.
pub const UNOBSERVABLE: &str = "E0502";
/// The Kalman DARE has no stabilising solution or did not converge.
pub const RICCATI: &str = "E0503";
/// The requested Luenberger poles cannot be placed.
pub const POLE_PLACEMENT: &str = "E0504";
/// The PID controls something that is not a mass of the chain.
pub const PID_TARGET: &str = "E0505";
/// The PID needs an observer the model does not request.
pub const PID_ESTIMATOR: &str = "E0506";
/// A block could not be discretised (pole at 2/Ts for Tustin, non-finite coefficients).
pub const DISCRETIZATION: &str = "E0507";
/// Force axes the arm cannot act along: the Jacobian rows of the force axes are rank
/// deficient at every sampled configuration.
pub const FORCE_AXES_UNREACHABLE: &str = "E0508";
/// A numerical computation of the code generator (eigenvalues, matrix exponential, Riccati
/// iteration) did not converge within its iteration bound or produced non-finite numbers;
/// the model is too extreme for the sample time (stiffness, inertia or sample time far off).
pub const NUMERICAL_FAILURE: &str = "E0509";
/// An uncertainty whose width is negative or not finite (`± -5 %`, `± 1e300 * 1e300 %`).
pub const UNCERTAINTY_WIDTH: &str = "E0570";
/// An uncertainty so wide that the box reaches a value the parameter may not take: `± 100 %`
/// or more on a quantity that must stay positive, a lower bound below zero on one that must
/// not be negative.
pub const UNCERTAINTY_TOO_WIDE: &str = "E0571";
/// An absolute uncertainty in another unit than its value (`± 2 kg*m^2` on a stiffness), or a
/// plain number without `%`.
pub const UNCERTAINTY_UNIT: &str = "E0572";
/// An uncertainty on something that is not a plant parameter of the chain's linear closed
/// loop: a design value (sample time, gains, bandwidths, an observer's nominal values), a
/// quantity outside the linear analysis (Coulomb friction, current limit, sensors), a word, a
/// list, a manipulator parameter.
pub const UNCERTAINTY_NOT_PHYSICAL: &str = "E0573";
/// More uncertain parameters than vertex enumeration allows
/// ([`crate::lower::uncertainty::MAX_UNCERTAIN_PARAMETERS`]).
pub const TOO_MANY_UNCERTAINTIES: &str = "E0574";
/// An uncertainty on a `let` constant: it belongs on the property that uses the value.
pub const UNCERTAINTY_ON_LET: &str = "E0575";
/// A failure inside the emitter: a bug in plantc, never a user error.
pub const INTERNAL_ERROR: &str = "E0599";

/// The nominal closed loop (plant, sensors and every generated block, current limit ignored)
/// has a pole on or outside the unit circle; reported at the controller.
pub const UNSTABLE_LOOP: &str = "E0600";
/// A `controller pid` gives both gains (`kp`, `ki`, `kd`) and a specification (`bandwidth`,
/// `damping`), or only part of a specification.
pub const PID_GAINS_AND_SPECIFICATION: &str = "E0610";

/// The truth model of `plantc simulate --truth` differs from the model in structure: plant
/// kind, sample time, actuator or mass names, joints, links or the tool's link.
pub const TRUTH_STRUCTURE: &str = "E0800";
/// A log that is empty, has no header row, or is not UTF-8 text.
pub const LOG_EMPTY: &str = "E0801";
/// A column the experiment needs is not in the log's header.
pub const LOG_MISSING_COLUMN: &str = "E0802";
/// A header that names a column twice, or a `--column NAME=HEADER` mapping that names an
/// unknown column or a header the log does not have.
pub const LOG_BAD_HEADER: &str = "E0803";
/// A unit in a header's brackets that is unknown, malformed, of the wrong dimension, or a
/// `count` the model gives no encoder for.
pub const LOG_BAD_UNIT: &str = "E0804";
/// A cell that is not a number.
pub const LOG_NOT_A_NUMBER: &str = "E0805";
/// A cell that is NaN or infinite.
pub const LOG_NOT_FINITE: &str = "E0806";
/// A row with more or fewer cells than the header.
pub const LOG_ROW_LENGTH: &str = "E0807";
/// Time that does not increase, or samples that are not equally spaced.
pub const LOG_TIME: &str = "E0808";
/// A log whose sample time is not the model's.
pub const LOG_SAMPLE_TIME: &str = "E0809";
/// A log with too few samples for the experiment.
pub const LOG_TOO_SHORT: &str = "E0810";
/// The data do not determine the parameters: too little excitation, or a rank-deficient
/// regressor (the diagnostic names the parameters affected).
pub const NOT_IDENTIFIABLE: &str = "E0811";
/// A constant-velocity log in which no joint moves at a constant velocity.
pub const NOT_CONSTANT_VELOCITY: &str = "E0812";
/// An experiment that does not apply to the model (a manipulator experiment on a chain, an
/// output-error fit of a chain without couplings to fit).
pub const EXPERIMENT_NOT_APPLICABLE: &str = "E0813";
/// A fit that cannot be computed: the output-error fit did not converge to finite
/// parameters, or a decomposition of the regressors failed (a non-finite entry, or no
/// convergence within its iteration limit).
pub const FIT_FAILED: &str = "E0814";

/// An observer or filter bandwidth that the sample time cannot support well.
pub const BANDWIDTH_HIGH: &str = "W0001";
/// A Coulomb ramp so wide that friction acts like extra viscous friction.
pub const COULOMB_RAMP_WIDE: &str = "W0002";
/// A `let` constant that is never used.
pub const UNUSED_LET: &str = "W0003";
/// Force axes without velocity damping (`force_damping` zero or absent).
pub const UNDAMPED_FORCE_AXES: &str = "W0004";
/// The sample time is longer than the period of the chain's fastest mode: the controller
/// cannot see that mode at all, it aliases to a slow one.
pub const SAMPLE_TIME_ABOVE_MODE_PERIOD: &str = "W0005";
/// A chain mode above the Nyquist frequency `π/Ts` (but with a period above the sample
/// time): the sampled signals alias it.
pub const MODE_ABOVE_NYQUIST: &str = "W0006";
/// A parameter many orders of magnitude outside the range of any physical device of its kind
/// (the bounds are in the language reference); usually a unit or exponent typo.
pub const IMPLAUSIBLE_MAGNITUDE: &str = "W0007";
/// More than [`crate::diag::MAX_ERRORS`] warnings (and no error dropped): the first ones are
/// reported, the rest only counted.
pub const TOO_MANY_WARNINGS: &str = "W0008";

/// An uncertainty of zero width (`± 0 %`): it changes nothing and is ignored.
pub const UNCERTAINTY_ZERO: &str = "W0570";
/// Uncertainties in a model without a controller whose loop could be analysed over them.
pub const UNCERTAINTY_UNUSED: &str = "W0571";
/// The closed loop is unstable at some point of the uncertainty box (a vertex or a sampled
/// interior point); reported at the first uncertainty with the worst case.
pub const ROBUST_UNSTABLE: &str = "W0572";
/// The closed loop is stable over the uncertainty box but misses a margin threshold of
/// `W0600`–`W0602` somewhere in it; reported at the first uncertainty with the worst case.
pub const ROBUST_MARGINS: &str = "W0573";

/// The nominal loop's gain margin is below 6 dB.
pub const LOW_GAIN_MARGIN: &str = "W0600";
/// The nominal loop's phase margin is below 30°.
pub const LOW_PHASE_MARGIN: &str = "W0601";
/// The nominal loop's sensitivity peak `max |1/(1 + L)|` is above 2.
pub const HIGH_SENSITIVITY_PEAK: &str = "W0602";

/// A chain's Coulomb ramp narrower than one encoder count of the velocity its reaction-torque
/// observer evaluates friction at (`bandwidth · 2π / encoder_counts`).
pub const COULOMB_RAMP_BELOW_COUNT: &str = "W0650";

/// The URDF is not well-formed XML (or not UTF-8, or has no `<robot>` root element).
pub const URDF_XML: &str = "E0701";
/// A URDF element or attribute the importer needs is missing (a joint without `<parent>`, a
/// link or joint without `name`, an `<inertial>` without `<mass>`).
pub const URDF_MISSING: &str = "E0702";
/// A URDF number that does not parse, is not finite, or a list with the wrong count; an
/// inertia so large that its principal moments cannot be computed.
pub const URDF_BAD_NUMBER: &str = "E0703";
/// A name that no link or joint has: a joint's `<parent>`/`<child>`, `--base`, `--tip`,
/// `--exclude`, `--lock`, a mimic's leader.
pub const URDF_UNKNOWN_NAME: &str = "E0704";
/// Two links or two joints with one name, or a link that is the child of two joints.
pub const URDF_DUPLICATE: &str = "E0705";
/// The joints form a cycle (a link is its own ancestor, or no link is the root).
pub const URDF_CYCLE: &str = "E0706";
/// More than one link is nobody's child: the URDF describes several trees.
pub const URDF_SEVERAL_ROOTS: &str = "E0707";
/// An inertia tensor that is not positive definite (or not zero for a massless link).
pub const URDF_INERTIA_NOT_POSITIVE_DEFINITE: &str = "E0708";
/// An inertia tensor whose principal moments break the triangle inequality.
pub const URDF_INERTIA_TRIANGLE_INEQUALITY: &str = "E0709";
/// A joint axis of zero length.
pub const URDF_ZERO_AXIS: &str = "E0710";
/// A joint the model cannot carry where it matters: `mimic` on the chain or unresolved off
/// it, `floating`, `planar`, or an unknown joint type.
pub const URDF_UNSUPPORTED_JOINT: &str = "E0711";
/// No `--tip` and the tree has several leaves; the error lists them.
pub const URDF_SEVERAL_LEAVES: &str = "E0712";
/// The tree does not reduce to a chain: the tip is not below the base or was excluded, or a
/// body hangs off the chain behind a movable joint that is neither locked nor excluded.
pub const URDF_NOT_A_CHAIN: &str = "E0713";
/// Joint limits with `lower > upper`, or a negative velocity or effort limit.
pub const URDF_BAD_LIMITS: &str = "E0714";
/// A `--lock JOINT=VALUE` that is malformed, names a fixed joint, or is outside the joint's
/// limits.
pub const URDF_BAD_LOCK: &str = "E0715";
/// A negative mass, damping or friction.
pub const URDF_NEGATIVE: &str = "E0716";
/// No movable joint between the base and the tip.
pub const URDF_NO_JOINTS: &str = "E0717";
/// The model written from a URDF does not pass `plantc check`: a bug in the importer.
pub const URDF_INTERNAL_ERROR: &str = "E0799";

/// URDF elements or attributes the model does not carry (`<visual>`, `<collision>`,
/// `<gazebo>`, `<material>`, `<calibration>`, `<safety_controller>`, unknown attributes…):
/// one warning per kind, with the count and the lines.
pub const URDF_NOT_CARRIED: &str = "W0701";
/// Bodies that do not move with the arm (the base, what is fixed to it, branches off it) and
/// whose inertials are therefore not in the model; their total mass.
pub const URDF_BODIES_NOT_MOVING: &str = "W0702";
/// Joints above `--base` taken at zero (or their `--lock` value) to express gravity in the
/// base frame.
pub const URDF_JOINTS_ABOVE_BASE: &str = "W0703";
/// A URDF limit the model cannot carry: a zero velocity or effort limit (the model needs a
/// positive one), equal lower and upper limits, the limits of a continuous joint (the model's
/// `limits` block needs a position range; URDF itself ignores its `lower` and `upper`).
pub const URDF_LIMIT_NOT_CARRIED: &str = "W0704";
/// The `<axis>`, `<limit>`, `<dynamics>` or transmission `<mechanicalReduction>` of joints
/// that are not joints of the model (fixed, locked, or off the chain): one warning per kind,
/// with the count and the lines.
pub const URDF_JOINT_DATA_NOT_CARRIED: &str = "W0705";
/// `plantc check` warns about the model written from a URDF (an implausible magnitude of one
/// of the URDF's numbers): the warnings, rendered on the written model, are passed on.
pub const URDF_MODEL_WARNINGS: &str = "W0706";
/// An estimated parameter whose standard error is too large to trust it: `identified.plant`
/// keeps the model's value.
pub const NOT_IDENTIFIED: &str = "W0800";
/// A regression that is poorly conditioned (the free run's torque constant against the rotor
/// inertia): the report gives the condition number and the direction it cannot resolve.
pub const ILL_CONDITIONED: &str = "W0801";
/// An identified value replaced an expression or a shared `let`; the old expression is kept in a
/// comment.
pub const EXPRESSION_REPLACED: &str = "W0802";
/// A measured friction point at a velocity that matches no row of the model's friction table.
pub const UNMATCHED_VELOCITY: &str = "W0803";
/// Link masses whose gravity the constant-velocity sweeps cannot tell apart (their columns of
/// the mass regression are collinear, or there are fewer equations than masses):
/// `identified.plant` keeps the model's values.
pub const MASSES_NOT_SEPARATED: &str = "W0804";

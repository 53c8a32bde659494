//! Code generation for serial manipulators: the dynamics terms as straight-line functions, the
//! standalone per-joint observers built on them ([`observers`]) and the joint-space
//! acceleration controller ([`acceleration`]). The workspace hybrid force/position
//! `Controller` lives in [`control`].
//!
//! ```text
//! ir::Manipulator --prepared--> constants (snapped axes, inertias about link origins)
//!   --functions::derive (Newton–Euler, composite rigid body, Christoffel, kinematics)-->
//!   one hash-consed DAG per generated function --symbolic::emit_body--> `let` bindings
//! ```
//!
//! Out: `pub const SAMPLE_TIME`, `pub const DOF`, `mass_matrix`, `coriolis_matrix`, `coriolis_torque`,
//! `gravity_torque`, `friction_torque`, `inverse_dynamics`, `interactive_torque`, `tool_pose`,
//! `tool_jacobian`, `tool_jacobian_dot_qd` and `tool_kinematics` (+ `ToolKinematics`: the last
//! three in one pass) (names and signatures from the generated dynamics API), in `f64` or
//! `f32`; with [`EmitOptions::batch`] also `LANES` and the [`batch::BATCH_FUNCTIONS`]' `*_batch`
//! variants; when the model asks for them, `DisturbanceObserver`,
//! `TorqueEstimator` (+ `TorqueEstimate`) and `AccelerationController` (+ `JointMeasurement`,
//! `JointReference`, `JointControlOutput`). Each function body is allocation-free, loop-free (except the
//! friction-table bisection) and panic-free: every array index is a constant, except the
//! bisection's, which goes through `get`.
//!
//! The recursive algorithms are evaluated symbolically, so the DAG size grows like `n` (inverse
//! dynamics, gravity, kinematics) or `n²` (mass matrix) with the number of joints `n`, instead
//! of the exponential swell of a naively expanded Lagrangian; [`operation_counts`] reports the
//! resulting cost of each function.

pub mod acceleration;
pub mod batch;
pub mod composite_rigid_body;
pub mod control;
pub mod coriolis;
pub mod coriolis_recursive;
pub mod friction;
pub mod functions;
pub mod gravity;
pub mod joint_filters;
pub mod kinematics;
pub mod newton_euler;
pub mod observers;
pub mod prepared;
pub mod readme;
pub mod trigonometry;

use plantc_dsl::ir::{Manipulator, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

pub use functions::{CoriolisMethod, DynamicsFunction, SymbolicFunction, derive, derive_coriolis};
pub use prepared::PreparedArm;

use crate::emit::OperationCount;
use crate::emit::{float_type, uses_identifier};
use crate::symbolic::{Evaluation, Node, count_operations, emit_body, reachable};
use crate::{EmitOptions, Float};
use friction::emit_friction;

/// Emitted manipulator items and the cost of its dynamics functions, from one derivation.
pub struct ManipulatorEmission {
    /// The items.
    pub tokens: TokenStream,
    /// Operation counts of every generated dynamics function, as [`operation_counts`] gives
    /// them.
    pub counts: Vec<(&'static str, OperationCount)>,
}

/// Emits the manipulator's dynamics terms, observers and controllers ([`emission`] without the
/// operation counts).
pub fn emit(
    model: &Model,
    arm: &Manipulator,
    source_map: &SourceMap,
    options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    emission(model, arm, source_map, options).map(|emission| emission.tokens)
}

/// Emits the manipulator's dynamics terms, observers and controllers, and counts the
/// operations of the dynamics functions it derived for them.
///
/// Errors: an arm that breaks the IR's structural invariants (no joint, a link count that
/// differs from the joint count, a tool on no link) is reported as an internal error, since the
/// front end must have rejected it; parameters so large that a derived constant overflows
/// double precision are reported as a user error at the model's name.
pub fn emission(
    model: &Model,
    arm: &Manipulator,
    source_map: &SourceMap,
    options: &EmitOptions,
) -> Result<ManipulatorEmission, Vec<Diagnostic>> {
    if arm.joints.is_empty()
        || arm.joints.len() != arm.links.len()
        || arm.tool.link.0 >= arm.links.len()
    {
        return Err(vec![Diagnostic::error(
            crate::assemble::INTERNAL_ERROR,
            "the manipulator reached code generation without joints, with a link per joint \
             missing, or with its tool on no link; this is a bug in plantc",
            source_map.locate("name"),
        )]);
    }
    let prepared = PreparedArm::new(arm);
    let derived = DynamicsFunction::ALL.map(|function| derive(&prepared, function));
    if derived.iter().any(has_non_finite_constant) {
        return Err(vec![
            Diagnostic::error(
                plantc_dsl::codes::NOT_FINITE,
                "the arm's parameters overflow double precision in its dynamics",
                source_map.locate("name"),
            )
            .with_help(
                "check the magnitudes of masses, inertias and lengths (SI units: kg, kg·m², m)",
            ),
        ]);
    }
    let observers = observers::emit_observers(model, arm, source_map, options.float)?;
    let dynamics = emit_derived(&prepared, arm, &derived, options.float, options.batch);
    let controller = acceleration::emit_acceleration_controller(arm, options.float);
    let measurement = if controller.is_empty() {
        TokenStream::new()
    } else {
        acceleration::emit_joint_measurement(options.float)
    };
    let hybrid_controller = control::emit_controllers(arm, source_map, options)?;
    // Every observer and controller checks its samples (ARCHITECTURE.md "Controllers under
    // faults"; a controller needs an observer); only the torque estimator and the controllers
    // (the hybrid one needs the estimator) check positions.
    let checks_positions = arm.observers.reaction_torque.is_some() || !controller.is_empty();
    let fault_support = if observers.is_empty() {
        TokenStream::new()
    } else {
        control::faults::emit_fault_support(arm, model.sample_time, checks_positions, options.float)
    };
    let sample_time = crate::emit::float_literal(model.sample_time, options.float);
    let sample_time_doc = format!(
        " Control period in seconds ({} s) the observers and controllers were designed for: \
         call every `step` once per period.",
        crate::emit::human_number(model.sample_time)
    );
    let float = float_type(options.float);
    Ok(ManipulatorEmission {
        tokens: quote! {
            #[doc = #sample_time_doc]
            pub const SAMPLE_TIME: #float = #sample_time;
            #dynamics #observers #measurement #controller #hybrid_controller #fault_support
        },
        counts: counts_of(&derived),
    })
}

/// The dynamics items (constant, functions, friction tables, and with `batch` the `*_batch`
/// functions) for `arm`, which must satisfy the IR invariants (see [`emit`] for the checked
/// version).
pub fn emit_dynamics(arm: &Manipulator, float: Float, batch: bool) -> TokenStream {
    let prepared = PreparedArm::new(arm);
    let derived = DynamicsFunction::ALL.map(|function| derive(&prepared, function));
    emit_derived(&prepared, arm, &derived, float, batch)
}

fn emit_derived(
    prepared: &PreparedArm,
    arm: &Manipulator,
    derived: &[SymbolicFunction],
    float: Float,
    batch: bool,
) -> TokenStream {
    let dof = Literal::usize_unsuffixed(prepared.dof());
    let needs_sin_cos = derived.iter().any(uses_sin_cos);
    let functions = derived
        .iter()
        .map(|function| emit_function(function, float, Evaluation::Scalar));
    let batch_functions: TokenStream = derived
        .iter()
        .filter(|function| batch && batch::BATCH_FUNCTIONS.contains(&function.function))
        .map(|function| emit_function(function, float, Evaluation::Lanes))
        .collect();
    let lanes = if batch {
        batch::lanes_support(
            float,
            uses_identifier(&batch_functions, "splat"),
            uses_identifier(&batch_functions, "sin_cos"),
        )
    } else {
        TokenStream::new()
    };
    let friction = emit_friction(arm, float);
    let tool_kinematics = tool_kinematics_struct(float);
    let support = if needs_sin_cos {
        trigonometry::sin_cos_support(float)
    } else {
        TokenStream::new()
    };
    quote! {
        /// Number of joints (the length of every `q`, `qd`, `qdd` argument).
        pub const DOF: usize = #dof;
        #(#functions)*
        #tool_kinematics
        #lanes
        #batch_functions
        #friction
        #support
    }
}

fn has_non_finite_constant(derived: &SymbolicFunction) -> bool {
    let needed = reachable(&derived.arena, &derived.outputs);
    derived
        .arena
        .nodes()
        .iter()
        .zip(needed)
        .any(|(node, needed)| {
            needed && matches!(node, Node::Constant(bits) if !f64::from_bits(*bits).is_finite())
        })
}

/// Operation counts of every generated dynamics function, in emission order (friction, a few
/// operations per joint, is not a DAG function and is left out).
pub fn operation_counts(arm: &Manipulator) -> Vec<(&'static str, OperationCount)> {
    let prepared = PreparedArm::new(arm);
    counts_of(&DynamicsFunction::ALL.map(|function| derive(&prepared, function)))
}

fn counts_of(derived: &[SymbolicFunction]) -> Vec<(&'static str, OperationCount)> {
    derived
        .iter()
        .map(|derived| {
            (
                derived.function.name(),
                count_operations(&derived.arena, &derived.outputs),
            )
        })
        .collect()
}

fn emit_function(derived: &SymbolicFunction, float: Float, evaluation: Evaluation) -> TokenStream {
    let scalar = float_type(float);
    // The type of one number: a float, or one float per lane of a batch.
    let element = match evaluation {
        Evaluation::Scalar => scalar.clone(),
        Evaluation::Lanes => quote!([#scalar; LANES]),
    };
    let function = derived.function;
    let name = match evaluation {
        Evaluation::Scalar => function.name().to_owned(),
        Evaluation::Lanes => format!("{}_batch", function.name()),
    };
    let name = Ident::new(&name, Span::call_site());
    let body = emit_body(&derived.arena, &derived.outputs, float, evaluation);
    let statements = &body.statements;
    let outputs = &body.outputs;
    let parameter_names = &["q", "qd", "qdd"][..function.input_count()];
    let parameters = parameter_names.iter().map(|name| {
        let name = crate::emit::ident::fixed(name);
        quote!(#name: &[#element; DOF])
    });
    let dof = derived.outputs.len();
    let (return_type, result) = match function {
        DynamicsFunction::MassMatrix | DynamicsFunction::CoriolisMatrix => {
            let size = (dof as f64).sqrt().round() as usize;
            (quote!([[#element; DOF]; DOF]), matrix(outputs, size))
        }
        DynamicsFunction::ToolPose => {
            let (position, rotation) = (&outputs[..3], matrix(&outputs[3..], 3));
            (
                quote!(([#element; 3], [[#element; 3]; 3])),
                quote!(([#(#position),*], #rotation)),
            )
        }
        DynamicsFunction::ToolJacobian => (
            quote!([[#element; DOF]; 6]),
            matrix(outputs, outputs.len() / 6),
        ),
        DynamicsFunction::ToolJacobianDotQd => (quote!([#element; 6]), quote!([#(#outputs),*])),
        DynamicsFunction::ToolKinematics => {
            // Pose (12 entries), Jacobian (6 rows of DOF), J̇ q̇ (6): `functions::derive`'s order.
            let (pose, rest) = outputs.split_at(12);
            let (jacobian, jacobian_dot_qd) = rest.split_at(rest.len() - 6);
            let (position, rotation) = (&pose[..3], matrix(&pose[3..], 3));
            let jacobian = matrix(jacobian, jacobian.len() / 6);
            (
                quote!(ToolKinematics),
                quote! {
                    ToolKinematics {
                        position: [#(#position),*],
                        rotation: #rotation,
                        jacobian: #jacobian,
                        jacobian_dot_qd: [#(#jacobian_dot_qd),*],
                    }
                },
            )
        }
        DynamicsFunction::CoriolisTorque
        | DynamicsFunction::GravityTorque
        | DynamicsFunction::InverseDynamics
        | DynamicsFunction::InteractiveTorque => (quote!([#element; DOF]), quote!([#(#outputs),*])),
    };
    let body = quote! {
        #(#statements)*
        #result
    };
    // A parameter the result does not depend on (e.g. `q` of a Cartesian robot's mass
    // matrix) stays in the signature so that every model has the same API.
    let unused = crate::emit::discard_unused(parameter_names, &body);
    // A batch body computes on `Lanes`: wrap every argument it reads.
    let wrapped = match evaluation {
        Evaluation::Scalar => TokenStream::new(),
        Evaluation::Lanes => parameter_names
            .iter()
            .filter(|name| uses_identifier(&body, name))
            .map(|name| {
                let name = crate::emit::ident::fixed(name);
                quote!(let #name = #name.map(Lanes);)
            })
            .collect(),
    };
    let doc = match evaluation {
        Evaluation::Scalar => function_doc(function),
        Evaluation::Lanes => batch_doc(function),
    };
    quote! {
        #(#[doc = #doc])*
        pub fn #name(#(#parameters),*) -> #return_type {
            #unused
            #wrapped
            #body
        }
    }
}

/// `entries` (row-major) as a nested array literal of rows of `width`.
fn matrix(entries: &[TokenStream], width: usize) -> TokenStream {
    let rows = entries.chunks(width.max(1)).map(|row| quote!([#(#row),*]));
    quote!([#(#rows),*])
}

/// The documented result type of `tool_kinematics`.
fn tool_kinematics_struct(float: Float) -> TokenStream {
    let float = float_type(float);
    quote! {
        /// The tool's pose, Jacobian and `J̇ q̇` at one state, from one `tool_kinematics` pass;
        /// each field is what the separate function returns, bit for bit. Base frame throughout.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct ToolKinematics {
            /// Tool frame origin, m: the first result of `tool_pose`.
            pub position: [#float; 3],
            /// Tool frame rotation, row-major, `p_base = rotation · p_tool + position`: the
            /// second result of `tool_pose`.
            pub rotation: [[#float; 3]; 3],
            /// Geometric Jacobian of the tool origin, rows `vx vy vz` (m/s per joint unit) then
            /// `wx wy wz` (rad/s per joint unit): `tool_jacobian`.
            pub jacobian: [[#float; DOF]; 6],
            /// `J̇(q, q̇) q̇`: the tool origin's linear (m/s²) and angular (rad/s²) acceleration
            /// at `q̈ = 0`, rows as in `jacobian`: `tool_jacobian_dot_qd`.
            pub jacobian_dot_qd: [#float; 6],
        }
    }
}

fn batch_doc(function: DynamicsFunction) -> Vec<String> {
    let name = function.name();
    [
        format!("[`{name}`] of `LANES` states at once, for identification and offline analysis:"),
        "lane `k` of every argument and of every result entry is state `k` (same units and"
            .to_owned(),
        format!("layout as [`{name}`], each number replaced by its `LANES` lanes). Bit-identical"),
        format!("to calling [`{name}`] on each state; faster where the target has vectors."),
    ]
    .iter()
    .map(|line| format!(" {line}"))
    .collect()
}

fn function_doc(function: DynamicsFunction) -> Vec<String> {
    let text: &[&str] = match function {
        DynamicsFunction::MassMatrix => &[
            "Joint-space mass matrix `M(q)` (kg·m², kg for prismatic rows/columns), symmetric",
            "positive definite, with the reflected rotor inertias `N² J_r` on the diagonal.",
            "`q`: joint positions, rad (m for prismatic joints).",
        ],
        DynamicsFunction::CoriolisMatrix => &[
            "Coriolis/centrifugal matrix `C(q, q̇)` in Christoffel form,",
            "`C_ij = Σ_k ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k`, so that `Ṁ − 2C` is",
            "skew-symmetric and `C q̇` is `coriolis_torque`. `qd` in rad/s (m/s).",
        ],
        DynamicsFunction::CoriolisTorque => {
            &["Coriolis and centrifugal torques `C(q, q̇) q̇`, N·m (N for prismatic joints)."]
        }
        DynamicsFunction::GravityTorque => {
            &["Gravity torques `g(q) = ∂V/∂q`, N·m (N): the effort that holds the arm still."]
        }
        DynamicsFunction::InverseDynamics => &[
            "Inverse dynamics `M(q) q̈ + C(q, q̇) q̇ + g(q)` (no friction), N·m (N),",
            "by recursive Newton–Euler; `qdd` in rad/s² (m/s²).",
        ],
        DynamicsFunction::InteractiveTorque => &[
            "Interactive torque `τ_int,i = Σ_{j≠i} M_ij q̈_j + (C q̇)_i + g_i` (plantc docs/THEORY.md §8.1),",
            "N·m (N): what the rest of the arm and gravity load joint `i` with.",
        ],
        DynamicsFunction::ToolPose => &[
            "Tool frame pose in the base frame: `(origin, rotation)` with",
            "`p_base = rotation · p_tool + origin`; origin in m, rotation row-major.",
        ],
        DynamicsFunction::ToolJacobian => &[
            "Geometric Jacobian of the tool frame origin in the base frame, rows",
            "`vx vy vz` (m/s per joint unit) then `wx wy wz` (rad/s per joint unit).",
        ],
        DynamicsFunction::ToolJacobianDotQd => &[
            "`J̇(q, q̇) q̇` of the tool Jacobian: the tool origin's linear (m/s²) and angular",
            "(rad/s²) acceleration at `q̈ = 0`, base frame, rows as in `tool_jacobian`.",
        ],
        DynamicsFunction::ToolKinematics => &[
            "`tool_pose(q)`, `tool_jacobian(q)` and `tool_jacobian_dot_qd(q, qd)` in one pass",
            "that computes their shared sines, cosines and link rotations once (units and",
            "layouts as there, see `ToolKinematics`). `q` in rad (m), `qd` in rad/s (m/s).",
        ],
    };
    text.iter().map(|line| format!(" {line}")).collect()
}

fn uses_sin_cos(derived: &SymbolicFunction) -> bool {
    let needed = reachable(&derived.arena, &derived.outputs);
    derived
        .arena
        .nodes()
        .iter()
        .zip(needed)
        .any(|(node, needed)| needed && matches!(node, Node::Sin(_) | Node::Cos(_)))
}

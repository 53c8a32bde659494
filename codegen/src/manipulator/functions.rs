//! The generated dynamics functions, each derived into its own DAG.
//!
//! In: a [`PreparedArm`] and which [`DynamicsFunction`] to derive. Out: a
//! [`SymbolicFunction`]: the arena and the output ids in the order the generated function
//! returns them. Each function gets a fresh arena, so its emitted body and its operation count
//! contain exactly what it needs (shared subexpressions once, nothing dead).
//!
//! Physics symbols: `q`, `qd` (q̇), `qdd` (q̈) are joint positions (rad or m), velocities and
//! accelerations; `M` the mass matrix, `C` the Christoffel Coriolis matrix, `g` the gravity
//! torque, as in docs/THEORY.md §8.1.
//!
//! - `inverse_dynamics = M q̈ + C q̇ + g` by Newton–Euler with gravity and rotor inertia;
//! - `coriolis_matrix` by differentiating `M` or by the `O(n²)` spatial recursion, whichever
//!   has fewer operations for this arm (both are the exact Christoffel form);
//! - `gravity_torque = RNEA(q, 0, 0)`, computed from composite first moments
//!   ([`super::gravity`]);
//! - `coriolis_torque = C q̇ = RNEA(q, q̇, 0)` evaluated without gravity, which equals
//!   `RNEA(q, q̇, 0) − g` and saves the gravity terms;
//! - `interactive_torque_i = Σ_{j≠i} M_ij q̈_j + (C q̇)_i + g_i`, computed as
//!   `RNEA_i` without rotor inertia minus `M_ii^links q̈_i` (the rotor term is diagonal, so it
//!   belongs to the excluded self-inertia term either way);
//! - `tool_kinematics` is `tool_pose`, `tool_jacobian` and `tool_jacobian_dot_qd` built into
//!   one arena: hash-consing then shares their joint sines and cosines and the base-frame
//!   rotation chain, and every output is the same expression (so the same number, bit for
//!   bit) as in the separate function.

use super::composite_rigid_body::{RotorInertia, mass_matrix};
use super::coriolis::christoffel_coriolis_matrix;
use super::coriolis_recursive::recursive_coriolis_matrix;
use super::gravity::gravity_torque;
use super::kinematics::{
    joint_transforms, link_poses, tool_jacobian, tool_jacobian_dot_qd, tool_pose,
};
use super::newton_euler::{NewtonEulerTerms, newton_euler};
use super::prepared::PreparedArm;
use crate::symbolic::{Arena, ExprId, Symbol, count_operations};

/// One generated dynamics function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DynamicsFunction {
    /// `mass_matrix(q) -> [[_; DOF]; DOF]`.
    MassMatrix,
    /// `coriolis_matrix(q, qd) -> [[_; DOF]; DOF]`.
    CoriolisMatrix,
    /// `coriolis_torque(q, qd) -> [_; DOF]`.
    CoriolisTorque,
    /// `gravity_torque(q) -> [_; DOF]`.
    GravityTorque,
    /// `inverse_dynamics(q, qd, qdd) -> [_; DOF]`.
    InverseDynamics,
    /// `interactive_torque(q, qd, qdd) -> [_; DOF]`.
    InteractiveTorque,
    /// `tool_pose(q) -> ([_; 3], [[_; 3]; 3])`.
    ToolPose,
    /// `tool_jacobian(q) -> [[_; DOF]; 6]`.
    ToolJacobian,
    /// `tool_jacobian_dot_qd(q, qd) -> [_; 6]`.
    ToolJacobianDotQd,
    /// `tool_kinematics(q, qd) -> ToolKinematics`: the three above in one pass.
    ToolKinematics,
}

impl DynamicsFunction {
    /// Every function, in the order they are emitted.
    pub const ALL: [DynamicsFunction; 10] = [
        DynamicsFunction::MassMatrix,
        DynamicsFunction::CoriolisMatrix,
        DynamicsFunction::CoriolisTorque,
        DynamicsFunction::GravityTorque,
        DynamicsFunction::InverseDynamics,
        DynamicsFunction::InteractiveTorque,
        DynamicsFunction::ToolPose,
        DynamicsFunction::ToolJacobian,
        DynamicsFunction::ToolJacobianDotQd,
        DynamicsFunction::ToolKinematics,
    ];

    /// The generated function's name.
    pub fn name(self) -> &'static str {
        match self {
            DynamicsFunction::MassMatrix => "mass_matrix",
            DynamicsFunction::CoriolisMatrix => "coriolis_matrix",
            DynamicsFunction::CoriolisTorque => "coriolis_torque",
            DynamicsFunction::GravityTorque => "gravity_torque",
            DynamicsFunction::InverseDynamics => "inverse_dynamics",
            DynamicsFunction::InteractiveTorque => "interactive_torque",
            DynamicsFunction::ToolPose => "tool_pose",
            DynamicsFunction::ToolJacobian => "tool_jacobian",
            DynamicsFunction::ToolJacobianDotQd => "tool_jacobian_dot_qd",
            DynamicsFunction::ToolKinematics => "tool_kinematics",
        }
    }

    /// How many of `q`, `qd`, `qdd` the function takes (always a prefix of that list).
    pub fn input_count(self) -> usize {
        match self {
            DynamicsFunction::MassMatrix
            | DynamicsFunction::GravityTorque
            | DynamicsFunction::ToolPose
            | DynamicsFunction::ToolJacobian => 1,
            DynamicsFunction::CoriolisMatrix
            | DynamicsFunction::CoriolisTorque
            | DynamicsFunction::ToolJacobianDotQd
            | DynamicsFunction::ToolKinematics => 2,
            DynamicsFunction::InverseDynamics | DynamicsFunction::InteractiveTorque => 3,
        }
    }
}

/// How the Christoffel Coriolis matrix is derived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoriolisMethod {
    /// Differentiating the mass-matrix DAG ([`super::coriolis`]).
    Differentiation,
    /// The `O(n²)` spatial recursion ([`super::coriolis_recursive`]).
    Recursion,
}

/// `coriolis_matrix` by the given method (`derive` keeps the cheaper of the two).
pub fn derive_coriolis(arm: &PreparedArm, method: CoriolisMethod) -> SymbolicFunction {
    let mut arena = Arena::new();
    let velocities: Vec<ExprId> = (0..arm.dof())
        .map(|i| arena.symbol(Symbol::velocity(i)))
        .collect();
    let transforms = joint_transforms(&mut arena, arm);
    let matrix = match method {
        CoriolisMethod::Differentiation => {
            let mass = mass_matrix(&mut arena, arm, &transforms, RotorInertia::Included);
            christoffel_coriolis_matrix(&mut arena, arm, &mass, &velocities)
        }
        CoriolisMethod::Recursion => {
            recursive_coriolis_matrix(&mut arena, arm, &transforms, &velocities)
        }
    };
    SymbolicFunction {
        function: DynamicsFunction::CoriolisMatrix,
        arena,
        outputs: matrix.concat(),
    }
}

/// A derived function: its DAG and outputs.
///
/// Output layout: matrices row-major (`DOF × DOF`); the tool pose as the 3 position entries
/// then the 9 rotation entries row-major; the Jacobian row-major over its 6 rows
/// (`vx vy vz wx wy wz`) and `DOF` columns; vectors in joint order; `tool_kinematics` as the
/// pose's 12, the Jacobian's `6 · DOF` and `J̇ q̇`'s 6 entries, in this order.
#[derive(Debug, Clone)]
pub struct SymbolicFunction {
    /// Which function.
    pub function: DynamicsFunction,
    /// The DAG.
    pub arena: Arena,
    /// Output ids.
    pub outputs: Vec<ExprId>,
}

/// Derives `function` for `arm`.
pub fn derive(arm: &PreparedArm, function: DynamicsFunction) -> SymbolicFunction {
    let mut arena = Arena::new();
    let dof = arm.dof();
    let arena_ref = &mut arena;
    let velocities: Vec<ExprId> = (0..dof)
        .map(|i| arena_ref.symbol(Symbol::velocity(i)))
        .collect();
    let accelerations: Vec<ExprId> = (0..dof)
        .map(|i| arena_ref.symbol(Symbol::acceleration(i)))
        .collect();
    let zeros = vec![arena.zero(); dof];
    let full = NewtonEulerTerms {
        gravity: true,
        rotor_inertia: true,
    };
    let outputs = match function {
        DynamicsFunction::MassMatrix => {
            let transforms = joint_transforms(&mut arena, arm);
            mass_matrix(&mut arena, arm, &transforms, RotorInertia::Included).concat()
        }
        DynamicsFunction::CoriolisMatrix => {
            // Both methods give the same matrix; keep whichever the engine makes cheaper.
            let by_differentiation = derive_coriolis(arm, CoriolisMethod::Differentiation);
            let by_recursion = derive_coriolis(arm, CoriolisMethod::Recursion);
            let cost = |derived: &SymbolicFunction| {
                count_operations(&derived.arena, &derived.outputs).flops()
            };
            return if cost(&by_recursion) < cost(&by_differentiation) {
                by_recursion
            } else {
                by_differentiation
            };
        }
        DynamicsFunction::CoriolisTorque => {
            let transforms = joint_transforms(&mut arena, arm);
            let terms = NewtonEulerTerms {
                gravity: false,
                rotor_inertia: false,
            };
            newton_euler(&mut arena, arm, &transforms, &velocities, &zeros, terms)
        }
        DynamicsFunction::GravityTorque => {
            let transforms = joint_transforms(&mut arena, arm);
            gravity_torque(&mut arena, arm, &transforms)
        }
        DynamicsFunction::InverseDynamics => {
            let transforms = joint_transforms(&mut arena, arm);
            newton_euler(
                &mut arena,
                arm,
                &transforms,
                &velocities,
                &accelerations,
                full,
            )
        }
        DynamicsFunction::InteractiveTorque => {
            let transforms = joint_transforms(&mut arena, arm);
            let terms = NewtonEulerTerms {
                gravity: true,
                rotor_inertia: false,
            };
            let torques = newton_euler(
                &mut arena,
                arm,
                &transforms,
                &velocities,
                &accelerations,
                terms,
            );
            let links_only = mass_matrix(&mut arena, arm, &transforms, RotorInertia::Excluded);
            (0..dof)
                .map(|i| {
                    let self_inertia = arena.mul(links_only[i][i], accelerations[i]);
                    arena.sub(torques[i], self_inertia)
                })
                .collect()
        }
        DynamicsFunction::ToolPose => pose_outputs(&mut arena, arm),
        DynamicsFunction::ToolJacobian => jacobian_outputs(&mut arena, arm),
        DynamicsFunction::ToolJacobianDotQd => tool_jacobian_dot_qd(&mut arena, arm).to_vec(),
        DynamicsFunction::ToolKinematics => {
            let mut outputs = pose_outputs(&mut arena, arm);
            outputs.extend(jacobian_outputs(&mut arena, arm));
            outputs.extend(tool_jacobian_dot_qd(&mut arena, arm));
            outputs
        }
    };
    SymbolicFunction {
        function,
        arena,
        outputs,
    }
}

/// The tool pose as `tool_pose` returns it: position, then rotation row-major.
fn pose_outputs(arena: &mut Arena, arm: &PreparedArm) -> Vec<ExprId> {
    let transforms = joint_transforms(arena, arm);
    let poses = link_poses(arena, &transforms);
    let (origin, rotation) = tool_pose(arena, arm, &poses);
    origin.into_iter().chain(rotation.concat()).collect()
}

/// The tool Jacobian row-major, as `tool_jacobian` returns it.
fn jacobian_outputs(arena: &mut Arena, arm: &PreparedArm) -> Vec<ExprId> {
    let columns = tool_jacobian(arena, arm);
    (0..6)
        .flat_map(|row| columns.iter().map(move |column| column[row]))
        .collect()
}

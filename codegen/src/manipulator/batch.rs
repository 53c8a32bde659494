//! Batch evaluation: `LANES` joint states through one call of the same straight-line code.
//!
//! Opt-in ([`EmitOptions::batch`](crate::EmitOptions::batch): `plantc generate --batch`,
//! `plantc_build::Builder::batch`, `plant!(…, batch = true)`): the batch functions are the
//! largest items of a generated crate and triple its optimised build (the twelve-joint
//! model's clean release build measured 9.7 CPU seconds without them and 31.3 with them),
//! while the firmware and the controllers only ever call the scalar functions.
//!
//! In: the float type. Out: `pub const LANES` and the private `Lanes` vector type that the
//! `*_batch` functions compute with ([`BATCH_FUNCTIONS`] lists them). A batch function is the
//! scalar function's body emitted with [`Evaluation::Lanes`](crate::symbolic::Evaluation):
//! every binding `let t7 = t3 * sin_q2;` is the same line, but on `Lanes`, whose operators
//! apply the scalar operation lane by lane, so lane `k` of every output is exactly the scalar
//! function of state `k` (the same operations in the same order: bit-identical results), and
//! the optimiser turns each lane-wise operation into one vector instruction.
//!
//! Layout (structure of arrays): argument `q[i][k]` is joint `i` of state `k`; an output
//! `[[_; DOF]; DOF]` becomes `[[[_; LANES]; DOF]; DOF]`, entry `[i][j][k]` of state `k`.
//!
//! The `Lanes` methods are `#[inline]`, not `#[inline(always)]`: forcing every lane-wise
//! operation inline made the release build of the twelve-joint model take 1474 s instead of
//! 85 s (measured on a loaded two-core machine), the optimiser still inlining where it pays.
//!
//! `LANES` is 4: four doubles fill one AVX2 register (two SSE2 registers), and eight floats
//! one AVX2 register of `f32` (two SSE registers).

use proc_macro2::TokenStream;
use quote::quote;

use super::DynamicsFunction;
use crate::Float;
use crate::emit::float_type;

/// States per batch call.
pub const LANES: usize = 4;

/// The dynamics functions that also get a `*_batch` variant, for identification and
/// offline analysis over many states. `tool_kinematics` has none: it exists for the
/// controller, which evaluates one state per period, and offline work over many states has
/// `tool_jacobian_batch`.
pub const BATCH_FUNCTIONS: [DynamicsFunction; 4] = [
    DynamicsFunction::InverseDynamics,
    DynamicsFunction::MassMatrix,
    DynamicsFunction::GravityTorque,
    DynamicsFunction::ToolJacobian,
];

/// `pub const LANES` and the private `Lanes` type with its operators, and with `splat` and
/// `sin_cos` where the batch functions use them (so that no unused method is emitted).
pub fn lanes_support(float: Float, with_splat: bool, with_sin_cos: bool) -> TokenStream {
    let float = float_type(float);
    let splat = if with_splat {
        quote! {
            /// `value` in every lane.
            #[inline]
            const fn splat(value: #float) -> Lanes {
                Lanes([value; LANES])
            }
        }
    } else {
        TokenStream::new()
    };
    let sin_cos = if with_sin_cos {
        quote! {
            /// Sine and cosine of every lane, in one pass.
            #[inline]
            fn sin_cos(self) -> (Lanes, Lanes) {
                let (sines, cosines) = sin_cos_each(self.0);
                (Lanes(sines), Lanes(cosines))
            }
        }
    } else {
        TokenStream::new()
    };
    let lanes = proc_macro2::Literal::usize_unsuffixed(LANES);
    let operators = [
        (quote!(Add), quote!(add), quote!(+=)),
        (quote!(Sub), quote!(sub), quote!(-=)),
        (quote!(Mul), quote!(mul), quote!(*=)),
        (quote!(Div), quote!(div), quote!(/=)),
    ]
    .map(|(operator, method, assign)| {
        quote! {
            impl ::core::ops::#operator for Lanes {
                type Output = Lanes;
                #[inline]
                fn #method(self, other: Lanes) -> Lanes {
                    let mut result = self.0;
                    for (value, other) in result.iter_mut().zip(other.0) {
                        *value #assign other;
                    }
                    Lanes(result)
                }
            }
        }
    });
    quote! {
        /// States evaluated by one call of a `*_batch` function: lane `k` of every argument
        /// and every result is state `k`.
        pub const LANES: usize = #lanes;

        /// One quantity in every lane of a batch; the operators act lane by lane.
        #[derive(Clone, Copy)]
        struct Lanes([#float; LANES]);

        impl Lanes {
            #splat
            #sin_cos
        }

        #(#operators)*

        impl ::core::ops::Neg for Lanes {
            type Output = Lanes;
            #[inline]
            fn neg(self) -> Lanes {
                Lanes(self.0.map(|value| -value))
            }
        }
    }
}

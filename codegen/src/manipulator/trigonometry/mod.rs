//! Sines and cosines for generated code: one routine per precision that evaluates every angle
//! a function needs in one pass over an array, needing only `core`.
//!
//! Each routine is compiled and tested here, and its text is embedded verbatim (made private)
//! into the generated code that needs it, which calls it once per function:
//! `let ([sin_q1, …], [cos_q1, …]) = sin_cos_each([q[1], …]);`.
//!
//! Why one call per function: a dynamics function needs the sine and cosine of (nearly) every
//! joint angle, all known at its start. One branch-free loop over all of them lets LLVM
//! evaluate two or four angles per vector instruction, where a call per joint runs the same
//! polynomial once per joint in sequence. LLVM vectorises that loop only for an even number
//! of angles (for an odd one it runs it angle by angle), so the double-precision code pads an
//! odd call of three or more angles with a `0.0` (`crate::symbolic::emit`).
//!
//! Why the accurate range ends at 2¹⁰ quarter turns (1608 rad, 256 turns): a joint angle
//! beyond it is a wound-up continuous joint, whose input itself is then known only to
//! `|x|·2⁻⁵³`. Two exact parts of π/2 reach that far; a third (three parts of 33 bits reach
//! 2²⁰ quarter turns) would cost one product, one subtraction and its error term more per
//! angle on the critical path of every dynamics function.
//!
//! Why no fused multiply-add in the polynomials (or anywhere in generated code): the code is
//! `no_std`, `unsafe`-free and stable Rust, where `core` has no `f64::mul_add` (it is a `std`
//! method), `core::f64::math::mul_add` is unstable and the `core::arch` intrinsics need
//! `unsafe`; rustc never contracts `a * b + c` by itself, so every product is rounded, on
//! every target alike.
//!
//! The maths (the same in both precisions, with other constants):
//!
//! ```text
//! n = round(x · 2/π)                  (adding and subtracting 1.5·2^p, p = 52 or 23)
//! r = x − n·P1 − n·P2 (− n·P3 − n·P4) − n·P_tail     with π/2 = P1 + P2 + … (short parts)
//! (head, tail) = r, each subtraction's rounding error carried in the tail (Fast2Sum)
//! sin r ≈ head + S1 head³ + head⁵ R_s(head²) + tail (1 − head²/2)
//! cos r ≈ 1 − head²/2 + head⁴ R_c(head²) − head · tail      (compensated, as fdlibm)
//! (sin x, cos x) = (s, c), (c, −s), (−s, −c), (−c, s)   for n mod 4 = 0, 1, 2, 3
//! ```
//!
//! Each part has so few significant bits that `n·P_k` is exact for every `n` in the
//! accurate range, and the first difference is exact by Sterbenz' lemma, so the reduced
//! argument is exact to far below the result's last place even where `x` is within a few
//! units in the last place of a multiple of π/2 (the hard cases of range reduction). The
//! quadrant comes from the low bits of the rounded `x·2/π`, the selection and the signs are
//! bit operations, so there is no branch to defeat vectorisation.
//!
//! | precision | accurate range | error there | parts | kernels |
//! |---|---|---|---|---|
//! | `f64` | `|x| ≤ 1608` rad | ≤ 1 ulp of `f64::sin_cos` | 2 × 43 bits + tail | fdlibm (musl `__sin`, `__cos`) |
//! | `f32` | `|x| ≤ 6434` rad | ≤ 1 ulp of the correctly rounded value | 4 × 12 bits + tail | Cephes `sinf`, `cosf` |
//!
//! Outside the accurate range the error grows like `|x|` times the input's own relative
//! spacing, until 2⁵⁰ rad (`f64`) or 2²¹ rad (`f32`), beyond which, and for infinities and
//! not-a-number, both results are not-a-number (so a wildly wrong measured angle shows as
//! not-a-number downstream instead of as a plausible torque).

use proc_macro2::TokenStream;
use quote::quote;

use crate::Float;

/// The double-precision routine.
pub mod sin_cos_f64;

/// The single-precision routine: `f32` arithmetic only.
pub mod sin_cos_f32;

/// The text of [`sin_cos_f64`], embedded into double-precision code.
const SIN_COS_F64_SOURCE: &str = include_str!("sin_cos_f64.rs");

/// The text of [`sin_cos_f32`], embedded into single-precision code.
const SIN_COS_F32_SOURCE: &str = include_str!("sin_cos_f32.rs");

/// The embedded `sin_cos_each` of `float`, private to the generated code.
pub fn sin_cos_support(float: Float) -> TokenStream {
    let source = match float {
        Float::F64 => SIN_COS_F64_SOURCE,
        Float::F32 => SIN_COS_F32_SOURCE,
    };
    let private = source.replacen("pub fn sin_cos_each", "fn sin_cos_each", 1);
    match private.parse() {
        Ok(tokens) => tokens,
        // The text is this crate's own compiled source, so it always tokenizes; a failure
        // shows up as a compile error in the generated code rather than a panic here.
        Err(_) => quote!(compile_error!("plantc could not embed sin_cos_each");),
    }
}

//! Emission of the identified friction `f̂(ω)` used inside the reaction-torque observer.
//!
//! In: an IR [`Friction`]. Out: a generated `pub fn identified_friction_torque(velocity)`
//! evaluating `viscous·ω + coulomb·clamp(ω/ω_s, −1, 1) + table(ω)` exactly as
//! [`plantc_dsl::ir::Friction`] defines it. The table is unrolled into an `if` chain over its
//! compile-time breakpoints (no array indexing at all): below the first point and above the
//! last the end values hold; in between, `t_j + (ω − v_j)·s_j` with the segment slope `s_j`
//! folded at compile time. `clamp` has constant bounds `−1 ≤ 1`, so it cannot panic.

use plantc_dsl::ir::Friction;
use proc_macro2::TokenStream;
use quote::quote;

use crate::Float;
use crate::emit::{LinearCombination, OperationCount, float_literal, float_type, ident};

/// Emits `identified_friction_torque` and returns it with the cost of one call.
pub fn emit_friction_function(friction: &Friction, float: Float) -> (TokenStream, OperationCount) {
    let scalar = float_type(float);
    let velocity = ident::fixed("velocity");
    let mut count = OperationCount::default();
    let mut statements = TokenStream::new();
    let mut sum = LinearCombination::new().term(friction.viscous, quote!(#velocity));

    if friction.coulomb != 0.0 {
        let inverse_width = float_literal(1.0 / friction.coulomb_smoothing_velocity, float);
        let (minus_one, one) = (float_literal(-1.0, float), float_literal(1.0, float));
        count.multiplications += 1;
        count.comparisons += 2;
        statements.extend(quote! {
            let coulomb_ramp = (#velocity * #inverse_width).clamp(#minus_one, #one);
        });
        sum.push(friction.coulomb, quote!(coulomb_ramp));
    }

    if let Some(table) = &friction.table {
        let points: Vec<(f64, f64)> = table
            .velocity
            .iter()
            .copied()
            .zip(table.torque.iter().copied())
            .collect();
        if let (Some(first), Some(last)) = (points.first(), points.last()) {
            let first_velocity = float_literal(first.0, float);
            let first_torque = float_literal(first.1, float);
            let last_torque = float_literal(last.1, float);
            let mut branches = quote!(if #velocity <= #first_velocity { #first_torque });
            count.comparisons += 1;
            for segment in points.windows(2) {
                let [
                    (lower_velocity, lower_torque),
                    (upper_velocity, upper_torque),
                ] = [segment[0], segment[1]];
                let slope = (upper_torque - lower_torque) / (upper_velocity - lower_velocity);
                let bound = float_literal(upper_velocity, float);
                // `ω − v_j`, written as a sum so that a negative or zero breakpoint reads as
                // `ω + 1.0` or `ω` rather than `ω - -1.0`; it is only computed with a slope.
                let mut offset_count = OperationCount::default();
                let offset = LinearCombination::new()
                    .term(1.0, quote!(#velocity))
                    .plus_constant(-lower_velocity)
                    .emit(float, &mut offset_count);
                let offset = if lower_velocity == 0.0 {
                    offset
                } else {
                    quote!((#offset))
                };
                let value = LinearCombination::new()
                    .term(slope, offset)
                    .plus_constant(lower_torque)
                    .emit(float, &mut count);
                if slope != 0.0 {
                    count += offset_count;
                }
                count.comparisons += 1;
                branches.extend(quote!(else if #velocity < #bound { #value }));
            }
            branches.extend(quote!(else { #last_torque }));
            statements.extend(quote!(let friction_table = #branches;));
            sum.push(1.0, quote!(friction_table));
        }
    }

    let total = sum.emit(float, &mut count);
    let tokens = quote! {
        /// The identified rotor friction torque the reaction-torque observer subtracts inside its
        /// filter, in N·m, at rotor velocity `velocity` in rad/s: viscous, smoothed Coulomb and
        /// table friction as the model states them.
        #[inline]
        pub fn identified_friction_torque(#velocity: #scalar) -> #scalar {
            #statements
            #total
        }
    };
    (tokens, count)
}

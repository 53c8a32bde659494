//! Emission of `friction_torque(qd)` and its `const` friction tables.
//!
//! In: the arm's per-joint [`Friction`]. Out: a function computing, per joint (the definition in
//! [`plantc_dsl::ir::Friction`], evaluated in the same order as the runtime),
//!
//! ```text
//! f(v) = viscous · v + coulomb · clamp(v / v_s, −1, 1) + table(v)
//! ```
//!
//! with terms whose coefficient is zero left out. A table becomes a `const [[_; 3]; N]` of
//! `(velocity, torque, slope to the next point)` rows (slopes computed here; the last row's is
//! zero) and is interpolated by one small generic function that holds the end values beyond
//! the first and last point and finds the segment by bisection: `⌈log₂(N − 1)⌉` comparisons
//! and one multiply-add, no division. Its only computed index goes through `get`, so it cannot
//! panic, and it never allocates.

use plantc_dsl::ir::{Friction, Manipulator};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::Float;
use crate::emit::{float_literal, float_type};

/// The `friction_torque` function and its tables.
pub fn emit_friction(arm: &Manipulator, float: Float) -> TokenStream {
    let float_type = float_type(float);
    let dof = arm.joints.len();
    let mut tables = Vec::new();
    let mut entries = Vec::with_capacity(dof);
    for (index, joint) in arm.joints.iter().enumerate() {
        let table_name = Ident::new(&format!("FRICTION_TABLE_JOINT_{index}"), Span::call_site());
        if let Some(table) = &joint.friction.table {
            let points = (0..table.velocity.len()).map(|point| {
                let (velocity, torque) = (table.velocity[point], table.torque[point]);
                let slope = match (table.velocity.get(point + 1), table.torque.get(point + 1)) {
                    (Some(next_velocity), Some(next_torque)) => {
                        (next_torque - torque) / (next_velocity - velocity)
                    }
                    _ => 0.0,
                };
                let (velocity, torque, slope) = (
                    float_literal(velocity, float),
                    float_literal(torque, float),
                    float_literal(slope, float),
                );
                quote!([#velocity, #torque, #slope])
            });
            let count = Literal::usize_unsuffixed(table.velocity.len());
            let doc = format!(
                " Friction table of joint `{}`: (velocity rad/s or m/s, friction N·m or N, slope \
                 to the next point) rows.",
                joint.name
            );
            tables.push(quote! {
                #[doc = #doc]
                const #table_name: [[#float_type; 3]; #count] = [#(#points),*];
            });
        }
        entries.push(joint_friction(&joint.friction, index, &table_name, float));
    }
    let helper = if tables.is_empty() {
        TokenStream::new()
    } else {
        table_helper(float)
    };
    // Keeps a frictionless arm's `qd` used, so that the signature is the same for every model.
    let unused = crate::emit::discard_unused(&["qd"], &quote!(#(#entries)*));
    quote! {
        #(#tables)*
        #helper
        /// Joint friction `viscous·q̇ + coulomb·clamp(q̇/v_s, −1, 1) + table(q̇)` per joint,
        /// N·m (N for prismatic joints), for joint velocities `qd` in rad/s (m/s).
        pub fn friction_torque(qd: &[#float_type; DOF]) -> [#float_type; DOF] {
            #unused
            [#(#entries),*]
        }
    }
}

fn joint_friction(
    friction: &Friction,
    index: usize,
    table_name: &Ident,
    float: Float,
) -> TokenStream {
    let element = Literal::usize_unsuffixed(index);
    let velocity = quote!(qd[#element]);
    let mut terms = Vec::new();
    if friction.viscous != 0.0 {
        let viscous = float_literal(friction.viscous, float);
        terms.push(quote!(#viscous * #velocity));
    }
    if friction.coulomb != 0.0 {
        let coulomb = float_literal(friction.coulomb, float);
        let smoothing = float_literal(friction.coulomb_smoothing_velocity, float);
        let one = float_literal(1.0, float);
        terms.push(quote!(#coulomb * (#velocity / #smoothing).clamp(-#one, #one)));
    }
    if friction.table.is_some() {
        terms.push(quote!(interpolate_friction_table(&#table_name, #velocity)));
    }
    if terms.is_empty() {
        float_literal(0.0, float)
    } else {
        quote!(#(#terms)+*)
    }
}

fn table_helper(float: Float) -> TokenStream {
    let float_type = float_type(float);
    let zero = float_literal(0.0, float);
    quote! {
        /// Linear interpolation in `(velocity, torque, slope)` rows sorted by velocity, held
        /// constant beyond the first and last point; the segment is found by bisection with
        /// `get`, so there is no panicking index.
        fn interpolate_friction_table<const N: usize>(
            table: &[[#float_type; 3]; N],
            velocity: #float_type,
        ) -> #float_type {
            let (Some(first), Some(last)) = (table.first(), table.last()) else {
                return #zero;
            };
            if velocity.is_nan() || velocity <= first[0] {
                return first[1];
            }
            if velocity >= last[0] {
                return last[1];
            }
            // Invariant: table[low][0] ≤ velocity < table[high][0]. Saturating arithmetic
            // (never saturating here) keeps overflow checks out of the code.
            let (mut low, mut high) = (0, N.saturating_sub(1));
            loop {
                let span = high.saturating_sub(low);
                if span <= 1 {
                    break;
                }
                let middle = low.saturating_add(span / 2);
                match table.get(middle) {
                    Some(point) if point[0] <= velocity => low = middle,
                    _ => high = middle,
                }
            }
            table
                .get(low)
                .map_or(#zero, |point| point[1] + (velocity - point[0]) * point[2])
        }
    }
}

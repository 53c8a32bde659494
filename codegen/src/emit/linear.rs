//! Emission of one step of a discrete linear block.
//!
//! In: a [`DiscreteSystem`] `(Φ, Γ, C, D)`, the place its state lives (`self.state`, an array
//! of compile-time length), and the input expressions. Out: straight-line statements that, in
//! the step order of ARCHITECTURE.md, first bind every output `y[k] = C x[k] + D u[k]` to a
//! local and then advance `x[k+1] = Φ x[k] + Γ u[k]`, plus their operation count.
//!
//! The state is copied into a local array first, so the update reads only old values and may
//! assign the whole array at once; every index is a literal, so nothing can panic.

use proc_macro2::{Ident, TokenStream};
use quote::quote;

use super::{LinearCombination, OperationCount};
use crate::Float;
use crate::discretize::DiscreteSystem;

/// One row `Σ_j left[(row, j)] · state[j] + Σ_j right[(row, j)] · input_j`.
fn row_combination(
    state_matrix: &nalgebra::DMatrix<f64>,
    input_matrix: &nalgebra::DMatrix<f64>,
    row: usize,
    state_local: &Ident,
    inputs: &[TokenStream],
) -> LinearCombination {
    let mut combination = LinearCombination::new();
    for column in 0..state_matrix.ncols() {
        let index = proc_macro2::Literal::usize_unsuffixed(column);
        combination.push(state_matrix[(row, column)], quote!(#state_local[#index]));
    }
    for (column, input) in inputs.iter().enumerate().take(input_matrix.ncols()) {
        combination.push(input_matrix[(row, column)], input.clone());
    }
    combination
}

/// The statements of one step; see the module docs.
///
/// `inputs` are atomic expressions (locals or parameters), one per column of `Γ` and `D`;
/// `outputs` name one local per row of `C`.
pub fn emit_step(
    system: &DiscreteSystem,
    state_place: &TokenStream,
    inputs: &[TokenStream],
    outputs: &[Ident],
    float: Float,
    count: &mut OperationCount,
) -> TokenStream {
    let state_local = super::ident::fixed("state");
    let mut statements = TokenStream::new();
    let n_states = system.n_states();
    if n_states > 0 {
        statements.extend(quote!(let #state_local = #state_place;));
    }
    for (row, output) in outputs.iter().enumerate().take(system.c.nrows()) {
        let value =
            row_combination(&system.c, &system.d, row, &state_local, inputs).emit(float, count);
        statements.extend(quote!(let #output = #value;));
    }
    if n_states > 0 {
        let rows: Vec<TokenStream> = (0..n_states)
            .map(
                |row| match output_equal_to_next_state(system, row, outputs.len()) {
                    // The same coefficients in the same order: the same value, computed once.
                    Some(output) => {
                        let output = &outputs[output];
                        quote!(#output)
                    }
                    None => row_combination(&system.phi, &system.gamma, row, &state_local, inputs)
                        .emit(float, count),
                },
            )
            .collect();
        statements.extend(quote!(#state_place = [#(#rows),*];));
    }
    statements
}

/// The statement `state_place = [S u]` that puts a block with equilibrium gain `gain`
/// ([`DiscreteSystem::equilibrium_gain`], one row per state) at its equilibrium for the
/// inputs `inputs` (atomic expressions, one per column of `gain`).
pub fn emit_equilibrium(
    gain: &nalgebra::DMatrix<f64>,
    state_place: &TokenStream,
    inputs: &[TokenStream],
    float: Float,
    count: &mut OperationCount,
) -> TokenStream {
    let no_state = nalgebra::DMatrix::zeros(gain.nrows(), 0);
    let unused = super::ident::fixed("state");
    let rows = (0..gain.nrows())
        .map(|row| row_combination(&no_state, gain, row, &unused, inputs).emit(float, count));
    quote!(#state_place = [#(#rows),*];)
}

/// The first output whose row `[C D]` equals state `row`'s `[Φ Γ]` entry for entry, if any.
fn output_equal_to_next_state(
    system: &DiscreteSystem,
    row: usize,
    outputs: usize,
) -> Option<usize> {
    (0..outputs.min(system.c.nrows())).find(|&output| {
        system.c.row(output) == system.phi.row(row) && system.d.row(output) == system.gamma.row(row)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The step of `system` with one input `input` and one output `output`, and its count.
    fn step_of(system: DiscreteSystem) -> (TokenStream, OperationCount) {
        let mut count = OperationCount::default();
        let tokens = emit_step(
            &system,
            &quote!(self.state),
            &[quote!(input)],
            &[super::super::ident::fixed("output")],
            Float::F64,
            &mut count,
        );
        (tokens, count)
    }

    #[test]
    fn an_output_equal_to_the_next_state_is_reused() {
        // y = 0.8 x + 0.2 u and x' = 0.8 x + 0.2 u: the step-invariant low-pass read after
        // its update.
        let (tokens, count) = step_of(DiscreteSystem {
            phi: DMatrix::from_row_slice(1, 1, &[0.8]),
            gamma: DMatrix::from_row_slice(1, 1, &[0.2]),
            c: DMatrix::from_row_slice(1, 1, &[0.8]),
            d: DMatrix::from_row_slice(1, 1, &[0.2]),
        });
        assert_eq!(
            tokens.to_string(),
            "let state = self . state ; \
             let output = 0.8_f64 * state [0] + 0.2_f64 * input ; \
             self . state = [output] ;"
        );
        assert_eq!(count.multiplications, 2);
        assert_eq!(count.additions, 1);
    }

    #[test]
    fn step_outputs_before_advancing_and_skips_zeros() {
        let (tokens, count) = step_of(DiscreteSystem {
            phi: DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 1.0, 0.25]),
            gamma: DMatrix::from_row_slice(2, 1, &[1.0, 0.0]),
            c: DMatrix::from_row_slice(1, 2, &[0.0, 2.0]),
            d: DMatrix::from_row_slice(1, 1, &[-1.0]),
        });
        assert_eq!(
            tokens.to_string(),
            "let state = self . state ; \
             let output = 2.0_f64 * state [1] - input ; \
             self . state = [0.5_f64 * state [0] + input , state [0] + 0.25_f64 * state [1]] ;"
        );
        assert_eq!(
            count,
            OperationCount {
                additions: 3,
                multiplications: 3,
                ..Default::default()
            }
        );
    }
}

//! The one derivation of a model that `plantc check`, `inspect` and `generate` share.
//!
//! In: a checked model and its source map. Out: a [`Derivation`] (the emitted items, the
//! operation counts and the closed-loop analyses) with every warning found, or every error.
//! Because the three commands call this one function, they report the same diagnostics:
//! `check` accepts exactly the models `generate` accepts, with the same warnings.

use plantc_dsl::ir::{Model, Plant};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;

use crate::Float;
use crate::chain::{self, ChainEmission, FunctionOperationCount};
use crate::loops::report::LoopReport;
use crate::loops::robust::RobustReport;

/// What a derivation yields per plant kind.
pub enum Derived {
    /// A chain's design and its emitted items with their operation counts.
    Chain {
        /// Every block, discretised, and the loop analysis.
        design: Box<chain::design::ChainDesign>,
        /// The emitted items.
        emission: ChainEmission,
    },
    /// A manipulator's emitted items.
    Manipulator(TokenStream),
}

/// Everything derived from one model; see the module docs.
pub struct Derivation {
    /// The derived items.
    pub derived: Derived,
    /// Operation counts of every generated function.
    pub operation_counts: Vec<FunctionOperationCount>,
    /// Every warning the derivation found (the front end's are reported by `plantc_dsl`).
    pub warnings: Vec<Diagnostic>,
}

impl Derivation {
    /// The items to emit.
    pub fn items(&self) -> TokenStream {
        match &self.derived {
            Derived::Chain { emission, .. } => emission.tokens.clone(),
            Derived::Manipulator(items) => items.clone(),
        }
    }

    /// The closed-loop analyses, one per controller of the model.
    pub fn loop_reports(&self) -> Vec<&LoopReport> {
        match &self.derived {
            Derived::Chain { design, .. } => design.analysis.iter().collect(),
            Derived::Manipulator(_) => Vec::new(),
        }
    }

    /// The loops over the model's uncertainty box, one per controller analysed over it.
    pub fn robust_reports(&self) -> Vec<&RobustReport> {
        match &self.derived {
            Derived::Chain { design, .. } => design.robustness.iter().collect(),
            Derived::Manipulator(_) => Vec::new(),
        }
    }
}

/// Derives `model` for code of precision `float`, without a manipulator's opt-in `*_batch`
/// functions (which change no diagnostic and no operation count); see the module docs.
pub fn derive(
    model: &Model,
    source_map: &SourceMap,
    float: Float,
) -> Result<Derivation, Vec<Diagnostic>> {
    derive_with_batch(model, source_map, float, false)
}

/// [`derive`], with a manipulator's `*_batch` functions among the items when `batch` is set
/// ([`crate::EmitOptions::batch`]).
pub fn derive_with_batch(
    model: &Model,
    source_map: &SourceMap,
    float: Float,
    batch: bool,
) -> Result<Derivation, Vec<Diagnostic>> {
    Ok(match &model.plant {
        Plant::Chain(chain_plant) => {
            let design = chain::design::design(model, chain_plant, source_map)?;
            let emission = chain::emit_design(&design, float);
            let warnings = design.warnings.clone();
            Derivation {
                operation_counts: emission.counts.clone(),
                derived: Derived::Chain {
                    design: Box::new(design),
                    emission,
                },
                warnings,
            }
        }
        Plant::Manipulator(arm) => {
            let options = crate::EmitOptions {
                float,
                module: true,
                model_path: String::new(),
                batch,
            };
            // One derivation of the dynamics serves the items and their operation counts.
            let emission = crate::manipulator::emission(model, arm, source_map, &options)?;
            Derivation {
                derived: Derived::Manipulator(emission.tokens),
                operation_counts: emission
                    .counts
                    .into_iter()
                    .map(|(function, count)| FunctionOperationCount {
                        function: function.to_owned(),
                        count,
                    })
                    .collect(),
                warnings: Vec::new(),
            }
        }
    })
}

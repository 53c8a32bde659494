//! `plantc-dsl`: the front end of plantc.
//!
//! Text goes in; a checked, span-free [`ir::Model`] in SI units comes out, together with a
//! [`SourceMap`] that lets later phases point back at the source, and every
//! [`diag::Diagnostic`] found on the way. The pipeline is:
//!
//! ```text
//! source --syntax--> parse tree --lower (units, names, lets)--> ir::Model --check--> ir::Model
//! ```
//!
//! Invariant: a `Model` is returned only when no error was reported, and then every invariant
//! documented in [`ir`] holds.

pub mod diag;
pub mod ir;

use std::collections::BTreeMap;

pub use diag::{Diagnostic, Severity, Span};

/// Where each parameter of a model was written, keyed by the same paths as
/// [`facts::parameters`] (for example `motor.inertia`, `observers.disturbance`,
/// `controller.pid.target`, `joint.j2.motor.gear_ratio`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SourceMap {
    spans: BTreeMap<String, Span>,
}

impl SourceMap {
    /// Records the span of `path` (the first record wins).
    pub fn insert(&mut self, path: impl Into<String>, span: Span) {
        self.spans.entry(path.into()).or_insert(span);
    }

    /// The span of `path`, if it was written in the source.
    pub fn get(&self, path: &str) -> Option<Span> {
        self.spans.get(path).copied()
    }

    /// The span of `path`, or of the longest recorded prefix of it, or the start of the file.
    pub fn locate(&self, path: &str) -> Span {
        let mut candidate = path;
        loop {
            if let Some(span) = self.get(candidate) {
                return span;
            }
            match candidate.rfind('.') {
                Some(dot) => candidate = &candidate[..dot],
                None => return Span::new(0, 0),
            }
        }
    }
}

/// The result of compiling one model text.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The model, present exactly when `diagnostics` holds no error.
    pub model: Option<ir::Model>,
    /// Spans of everything the model wrote.
    pub source_map: SourceMap,
    /// Errors and warnings, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

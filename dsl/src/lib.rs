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

pub mod check;
pub mod codes;
pub mod diag;
pub mod eval;
pub mod facts;
pub mod friction_quantum;
pub mod ir;
pub mod lower;
pub mod number;
pub mod numeric;
pub mod plausible;
pub mod suggest;
pub mod syntax;
pub mod units;

use std::collections::BTreeMap;

/// The longest model text accepted, in bytes (4 MiB). The largest model in the corpus is a few
/// kilobytes and a 100-joint arm written out in full about 100 KiB; anything near the limit is
/// the wrong file (a binary, a log, `/dev/zero`). [`compile`] rejects a longer text with
/// [`codes::INPUT_TOO_LARGE`] before parsing it, so the cost of a rejection is bounded.
pub const MAX_SOURCE_BYTES: usize = 4 << 20;

pub use diag::{Diagnostic, Severity, Span};

/// Where each parameter of a model was written, keyed by the same paths as
/// [`facts::parameters`] (for example `motor.inertia`, `observer.disturbance.bandwidth`,
/// `controller.pid.target`, `joint.j2.motor.gear_ratio`). Blocks are recorded too, at their
/// header (`observer.disturbance`, `joint.j2`, `link.l2`), so [`SourceMap::locate`] finds the
/// enclosing block of a parameter that was defaulted.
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

/// Compiles one model text: parse, evaluate, lower, check.
///
/// Never panics, whatever the input; every problem is a diagnostic. The model is present
/// exactly when no error was reported. Diagnostics are sorted by position (stable, so
/// diagnostics at the same place keep the order in which they were found).
pub fn compile(source: &str) -> Compiled {
    if source.len() > MAX_SOURCE_BYTES {
        let mut start = MAX_SOURCE_BYTES;
        while !source.is_char_boundary(start) {
            start -= 1;
        }
        let diagnostic = Diagnostic::error(
            codes::INPUT_TOO_LARGE,
            format!(
                "the model text is {} bytes long; plantc reads at most {MAX_SOURCE_BYTES}",
                source.len()
            ),
            Span::new(start, start),
        )
        .with_label("the limit is here")
        .with_help("a model file is a few kilobytes of text; is this the right file?");
        return Compiled {
            model: None,
            source_map: SourceMap::default(),
            diagnostics: vec![diagnostic],
        };
    }
    let file = match syntax::parse(source) {
        Ok(file) => file,
        Err(diagnostics) => {
            return Compiled {
                model: None,
                source_map: SourceMap::default(),
                diagnostics,
            };
        }
    };
    let mut context = lower::common::Context::default();
    let top = eval::evaluate(&file, source, &mut context);
    context.record("name", file.name_span);
    let model = lower::lower(&top, &file.name, &mut context);
    let (mut diagnostics, source_map) = context.into_diagnostics();
    diagnostics.sort_by_key(|diagnostic| diagnostic.primary.span.start);
    let model = if diag::has_errors(&diagnostics) {
        None
    } else {
        model
    };
    Compiled {
        model,
        source_map,
        diagnostics,
    }
}

/// Compiles a model read as bytes: invalid UTF-8 is reported as a located error.
///
/// Returns the text that the diagnostics' spans refer to (the input, or its lossy UTF-8
/// conversion when it was not valid UTF-8; the bytes before the first invalid sequence are
/// identical in both, so the error's span is exact).
pub fn compile_bytes(bytes: &[u8]) -> (String, Compiled) {
    match utf8_text(bytes) {
        Ok(text) => (text.to_owned(), compile(text)),
        Err(NotUtf8 { text, span }) => {
            let diagnostic = Diagnostic::error(
                codes::INVALID_UTF8,
                "the model file is not valid UTF-8 text",
                span,
            )
            .with_label(format!("invalid byte sequence at byte {}", span.start))
            .with_help("model files are UTF-8 text; is this the right file?");
            (
                text,
                Compiled {
                    model: None,
                    source_map: SourceMap::default(),
                    diagnostics: vec![diagnostic],
                },
            )
        }
    }
}

/// Bytes that are not UTF-8: their lossy conversion (which keeps every byte before the first
/// invalid sequence at its offset) and the span of that sequence in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotUtf8 {
    /// The lossy conversion the span refers to.
    pub text: String,
    /// The first invalid sequence (its first replacement character).
    pub span: Span,
}

/// `bytes` as text, or where they stop being UTF-8, for a located diagnostic.
pub fn utf8_text(bytes: &[u8]) -> Result<&str, NotUtf8> {
    std::str::from_utf8(bytes).map_err(|error| {
        let text = String::from_utf8_lossy(bytes).into_owned();
        let start = error.valid_up_to();
        let end = text[start..]
            .chars()
            .next()
            .map_or(start, |c| start + c.len_utf8());
        NotUtf8 {
            text,
            span: Span::new(start, end),
        }
    })
}

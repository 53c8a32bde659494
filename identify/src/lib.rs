//! `plantc-identify`: from logged data to a model — the identification procedures of the two
//! papers plantc implements, and better ones where theirs are weak.
//!
//! In: a checked model (with its source text and source map), an experiment kind and the CSV
//! logs of that experiment. Out: an [`Identification`]: every estimated parameter with its
//! prior, value and standard error in SI ([`Estimate`]), the fits' figures, the model text
//! with each identified value rewritten in place (`identified.plant`, [`rewrite`]), the
//! report (`report.json`, [`report`]), the table printed on the terminal and the figures to
//! draw ([`Figure`]). Or, for bad data, diagnostics located in the log (line and column) or in
//! the model ([`Located`]) and nothing else.
//!
//! The experiments ([`Experiment`]):
//! * `free-run` ([`free_run`]): rotor inertia and friction from a run of the uncoupled
//!   actuator (Khalil & Šabanović, eqs 10–12), the torque constant held.
//! * `rigid-motion` ([`rigid_motion`]): the couplings' stiffness and damping by the paper's
//!   least squares on the rigid motion (eqs 18–20), online and offline, with and without the
//!   exact inertia-ratio correction.
//! * `excitation` ([`excitation`]): stiffness and damping by an output-error fit of the chain's
//!   response to the measured rotor motion.
//! * `constant-velocity` ([`constant_velocity`]): gravity and friction of a manipulator's
//!   joints from constant-velocity sweeps (Murakami, Yu & Ohnishi 1993, §II-C).
//!
//! Identification is offline: signals are filtered forward and backward ([`signal`]), so
//! target and regressors share one zero-phase filter, and positions are differenced
//! centrally. Standard errors account for correlated residuals ([`regression`]).

#![allow(
    clippy::result_large_err,
    reason = "a diagnostic is returned at most once per log and run, never in a loop: boxing it would only add indirection"
)]

pub mod chain_motion;
pub mod columns;
pub mod constant_velocity;
pub mod estimate;
pub mod excitation;
pub mod figure;
pub mod free_run;
pub mod link_masses;
pub mod log;
pub mod mass_response;
pub mod plateaus;
pub mod regression;
pub mod report;
pub mod rewrite;
pub mod rigid_motion;
pub mod signal;

use plantc_dsl::ir::Model;
use plantc_dsl::{Diagnostic, SourceMap};

pub use estimate::Estimate;
pub use figure::Figure;

/// The experiments `plantc identify --experiment KIND` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Experiment {
    /// Rotor inertia and friction of the uncoupled actuator.
    FreeRun,
    /// Coupling stiffness and damping from a rigid motion (Khalil & Šabanović, eqs 18–20).
    RigidMotion,
    /// Coupling stiffness and damping by an output-error fit.
    Excitation,
    /// Manipulator gravity and friction from constant-velocity sweeps.
    ConstantVelocity,
}

impl Experiment {
    /// Every experiment, in the order of the docs.
    pub const ALL: [Experiment; 4] = [
        Experiment::FreeRun,
        Experiment::RigidMotion,
        Experiment::Excitation,
        Experiment::ConstantVelocity,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Experiment::FreeRun => "free-run",
            Experiment::RigidMotion => "rigid-motion",
            Experiment::Excitation => "excitation",
            Experiment::ConstantVelocity => "constant-velocity",
        }
    }

    /// The experiment called `name`.
    pub fn from_name(name: &str) -> Option<Experiment> {
        Experiment::ALL
            .into_iter()
            .find(|experiment| experiment.name() == name)
    }
}

/// One log given to [`identify`].
#[derive(Debug, Clone)]
pub struct LogInput {
    /// The name diagnostics and the report use (the path as the user wrote it).
    pub name: String,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

/// Options of an identification.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// `(NAME, HEADER)`: read log column `NAME` from header `HEADER`.
    pub column_map: Vec<(String, String)>,
    /// Samples by which the logged current lags the instant it is logged at: 0.5 for a
    /// current averaged over the period that ends at the sample (plantc simulate, most
    /// drives), 0 for an instantaneous sample at the same instant as the position.
    pub current_lag: f64,
    /// An estimate is written to `identified.plant` only if its standard error is below this
    /// fraction of its value.
    pub max_relative_error: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            column_map: Vec::new(),
            current_lag: 0.5,
            max_relative_error: 0.25,
        }
    }
}

/// What to identify.
pub struct Request<'a> {
    /// The checked model.
    pub model: &'a Model,
    /// Its source map.
    pub source_map: &'a SourceMap,
    /// Its text.
    pub source: &'a str,
    /// The experiment.
    pub experiment: Experiment,
    /// The logs, at least one.
    pub logs: &'a [LogInput],
    /// Options.
    pub options: &'a Options,
    /// Called now and then with the fraction done.
    pub progress: Option<&'a dyn Fn(f64)>,
}

/// Where a diagnostic points: the model or one of the logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The model text.
    Model,
    /// The log with this index in [`Request::logs`].
    Log(usize),
}

/// A diagnostic and the text it is located in.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    /// Which text.
    pub origin: Origin,
    /// The diagnostic.
    pub diagnostic: Diagnostic,
}

impl Located {
    /// A diagnostic in the model.
    pub fn model(diagnostic: Diagnostic) -> Self {
        Located {
            origin: Origin::Model,
            diagnostic,
        }
    }

    /// A diagnostic in log `index`.
    pub fn log(index: usize, diagnostic: Diagnostic) -> Self {
        Located {
            origin: Origin::Log(index),
            diagnostic,
        }
    }
}

/// The error for an experiment that does not apply to the model, located at its name.
pub(crate) fn not_applicable(request: &Request<'_>, message: &str, help: &str) -> Located {
    Located::model(
        Diagnostic::error(
            plantc_dsl::codes::EXPERIMENT_NOT_APPLICABLE,
            message,
            request.source_map.locate("name"),
        )
        .with_label(format!(
            "`--experiment {}` does not apply here",
            request.experiment.name()
        ))
        .with_help(help),
    )
}

/// What one experiment found, before the outputs are assembled.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// The estimated parameters.
    pub estimates: Vec<Estimate>,
    /// Experiment-specific figures for the report (fits, conditioning, comparisons).
    pub details: serde_json::Value,
    /// Warnings (parameters not identified, poor conditioning).
    pub warnings: Vec<Located>,
    /// Figures to draw.
    pub figures: Vec<Figure>,
    /// Lines for the terminal after the parameter table.
    pub notes: Vec<String>,
    /// What the report says about each log ([`report::log_summary`]).
    pub logs: Vec<serde_json::Value>,
}

/// The complete result of an identification.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// What the experiment found.
    pub findings: Findings,
    /// The model text with the applied estimates written in place.
    pub identified_plant: String,
    /// `report.json`.
    pub report: serde_json::Value,
    /// The table printed on the terminal.
    pub table: String,
}

/// Runs the identification of `request` (module docs). Nothing is returned but diagnostics
/// when any log is unusable or the data do not determine the parameters.
pub fn identify(request: &Request<'_>) -> Result<Identification, Vec<Located>> {
    if request.logs.is_empty() {
        return Err(vec![Located::model(
            Diagnostic::error(
                plantc_dsl::codes::LOG_EMPTY,
                "no log given",
                plantc_dsl::Span::new(0, 0),
            )
            .with_help("give the CSV log(s) of the experiment after the model"),
        )]);
    }
    let findings = match request.experiment {
        Experiment::FreeRun => free_run::identify(request)?,
        Experiment::RigidMotion => rigid_motion::identify(request)?,
        Experiment::Excitation => excitation::identify(request)?,
        Experiment::ConstantVelocity => constant_velocity::identify(request)?,
    };
    let rewritten = rewrite::rewrite(request, &findings.estimates)
        .map_err(|diagnostic| vec![Located::model(diagnostic)])?;
    let mut findings = findings;
    findings.warnings.extend(rewritten.warnings);
    let report = report::json(request, &findings);
    let table = report::table(request, &findings);
    Ok(Identification {
        findings,
        identified_plant: rewritten.text,
        report,
        table,
    })
}

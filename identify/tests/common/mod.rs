//! What the identification tests share: loading a model, simulating experiments against a
//! truth model with realistic sensors, and identifying from their traces.

use std::path::Path;

use plantc_dsl::ir::Model;
use plantc_identify::{Experiment, Identification, LogInput, Options, Request};
use plantc_runtime::scenario::{self, Outcome, RunOptions};

/// A compiled model with the text and source map `identify` needs.
pub struct Loaded {
    pub source: String,
    pub model: Model,
    pub source_map: plantc_dsl::SourceMap,
}

impl Loaded {
    /// Compiles `source`, which must be a valid model.
    pub fn from_source(source: String) -> Self {
        let compiled = plantc_dsl::compile(&source);
        Loaded {
            model: compiled.model.expect("the model compiles"),
            source_map: compiled.source_map,
            source,
        }
    }
}

/// The model file at `relative` from the workspace root.
pub fn load(relative: &str) -> Loaded {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    Loaded::from_source(std::fs::read_to_string(&path).expect("model file"))
}

/// Runs scenario `name` (default duration, seed 0, realistic sensors) with the observers and
/// controllers of `model` on the plant of `truth`.
pub fn simulate(model: &Model, truth: &Model, name: &str) -> Outcome {
    let options = RunOptions {
        duration: None,
        realistic_sensors: true,
        seed: 0,
        progress: None,
    };
    scenario::run_against(model, truth, name, &options)
        .unwrap_or_else(|error| panic!("{name} runs: {error}"))
}

/// The trace of `outcome` as the log `identify` reads, named after `scenario`.
pub fn log_of(scenario: &str, outcome: &Outcome) -> LogInput {
    LogInput {
        name: format!("{scenario}.csv"),
        bytes: outcome.trace.to_csv().into_bytes(),
    }
}

/// Identifies `experiment` from `logs` with `model` as the prior, default options.
pub fn identify(model: &Loaded, experiment: Experiment, logs: &[LogInput]) -> Identification {
    let request = Request {
        model: &model.model,
        source_map: &model.source_map,
        source: &model.source,
        experiment,
        logs,
        options: &Options::default(),
        progress: None,
    };
    plantc_identify::identify(&request).expect("the logs identify")
}

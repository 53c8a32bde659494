//! Named simulation scenarios: what `plantc simulate MODEL --scenario NAME` runs.
//!
//! Each plant kind has its own scenario list ([`chain`] here, and
//! [`crate::manipulator::scenarios`]); this module holds the types they share and dispatches
//! on the plant kind ([`list`], [`run`]).

pub mod chain;
pub mod chain_experiments;
pub mod truth;

use plantc_dsl::ir::{Model, Plant};

use crate::trace::{Summary, Trace};

/// A scenario's name and what it does, for `plantc simulate --list`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioInfo {
    /// Name passed to `--scenario`.
    pub name: &'static str,
    /// One line for `--list`.
    pub description: &'static str,
    /// Default simulated duration, s.
    pub duration: f64,
}

/// `name` as a `&'static str`, stored once per distinct name: the scenario names of a chain
/// are made from its masses' names (`pid-load`), and a process loads a handful of models.
pub(crate) fn intern(name: String) -> &'static str {
    use std::collections::BTreeSet;
    use std::sync::{Mutex, OnceLock};
    static NAMES: OnceLock<Mutex<BTreeSet<&'static str>>> = OnceLock::new();
    let mut names = NAMES
        .get_or_init(|| Mutex::new(BTreeSet::new()))
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(known) = names.get(name.as_str()) {
        return known;
    }
    let name: &'static str = Box::leak(name.into_boxed_str());
    names.insert(name);
    name
}

/// Options of one run.
pub struct RunOptions<'a> {
    /// Simulated duration, s; the scenario's default when `None`.
    pub duration: Option<f64>,
    /// Realistic sensors (encoder quantisation, current noise) instead of ideal ones.
    pub realistic_sensors: bool,
    /// Seed of every random source of the run.
    pub seed: u64,
    /// Called now and then with the fraction of the run done, for a progress bar.
    pub progress: Option<&'a dyn Fn(f64)>,
}

/// One figure to draw from a trace: which columns go on it, and what each one is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotSpec {
    /// File name inside the output directory, e.g. `positions.png`.
    pub file_name: String,
    /// Figure title.
    pub title: String,
    /// Y-axis label with unit.
    pub y_label: String,
    /// The curves drawn against time.
    pub series: Vec<Series>,
}

/// One curve of a [`PlotSpec`]: a trace column, its legend and its role.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Series {
    /// Trace column drawn.
    pub column: String,
    /// Legend text, in words (`m3 angle, model observer`); the column's unit is appended.
    pub label: String,
    /// What the curve is, which decides its style and drawing order.
    pub role: Role,
}

/// What a plotted curve is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Role {
    /// A true (simulated) quantity: solid black, drawn first.
    Truth,
    /// A noisy sensor reading: thin, light, drawn over the truth.
    Measured,
    /// A reference, a command or a prediction the others are compared with: dashed orange,
    /// drawn over the truth and the readings.
    Reference,
    /// An estimate of the truth in column `truth`: dashed in colour, drawn last; the figure
    /// gets a panel of `estimate − truth`.
    Estimate {
        /// The column holding the true value.
        truth: String,
    },
}

impl Series {
    /// A true quantity.
    pub fn truth(column: impl Into<String>, label: impl Into<String>) -> Self {
        Series::new(column, label, Role::Truth)
    }

    /// A sensor reading.
    pub fn measured(column: impl Into<String>, label: impl Into<String>) -> Self {
        Series::new(column, label, Role::Measured)
    }

    /// A reference, command or prediction.
    pub fn reference(column: impl Into<String>, label: impl Into<String>) -> Self {
        Series::new(column, label, Role::Reference)
    }

    /// An estimate of the true quantity in column `truth`.
    pub fn estimate(
        column: impl Into<String>,
        label: impl Into<String>,
        truth: impl Into<String>,
    ) -> Self {
        let truth = truth.into();
        Series::new(column, label, Role::Estimate { truth })
    }

    fn new(column: impl Into<String>, label: impl Into<String>, role: Role) -> Self {
        Series {
            column: column.into(),
            label: label.into(),
            role,
        }
    }
}

/// What a run produces.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Time series.
    pub trace: Trace,
    /// Summary figures.
    pub summary: Summary,
    /// Figures to draw.
    pub plots: Vec<PlotSpec>,
}

/// Why a scenario could not run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScenarioError {
    /// No scenario of that name for this model; carries the known names.
    Unknown {
        /// The name asked for.
        name: String,
        /// The names that exist.
        known: Vec<&'static str>,
    },
    /// The model lacks something the scenario needs (e.g. a PID controller).
    Unsupported(String),
    /// An option is out of range (e.g. a negative duration).
    BadOption(String),
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScenarioError::Unknown { name, known } => {
                write!(
                    formatter,
                    "no scenario named `{name}`; known scenarios: {}",
                    known.join(", ")
                )
            }
            ScenarioError::Unsupported(reason) => formatter.write_str(reason),
            ScenarioError::BadOption(reason) => formatter.write_str(reason),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// The scenarios available for `model`.
pub fn list(model: &Model) -> Vec<ScenarioInfo> {
    match &model.plant {
        Plant::Chain(chain) => chain::list(chain),
        Plant::Manipulator(arm) => crate::manipulator::scenarios::list_for(arm),
    }
}

/// Checks that `model` can run scenario `name` (it exists for this kind of plant and the model
/// has every observer, controller, joint and force sensor it needs), without running it.
///
/// Errors: [`ScenarioError::Unknown`] with the names the model can run, or
/// [`ScenarioError::Unsupported`] saying what is missing and what the model can run.
pub fn validate(model: &Model, name: &str) -> Result<(), ScenarioError> {
    match &model.plant {
        Plant::Chain(chain) => chain::validate(chain, name),
        Plant::Manipulator(_) => {
            let runnable: Vec<&'static str> = list(model).iter().map(|info| info.name).collect();
            if runnable.contains(&name) {
                Ok(())
            } else if crate::manipulator::scenarios::list()
                .iter()
                .any(|info| info.name == name)
            {
                Err(ScenarioError::Unsupported(format!(
                    "scenario `{name}` needs a joint, observer or controller this model does not \
                     have; it can run: {}",
                    runnable.join(", ")
                )))
            } else {
                Err(ScenarioError::Unknown {
                    name: name.to_owned(),
                    known: runnable,
                })
            }
        }
    }
}

/// Runs scenario `name` on `model`.
pub fn run(model: &Model, name: &str, options: &RunOptions<'_>) -> Result<Outcome, ScenarioError> {
    run_against(model, model, name, options)
}

/// Runs scenario `name` with the observers and controllers of `model` on the plant of
/// `truth` (see [`truth`]; `run_against(model, model, …)` is [`run`]). Experiments are designed
/// from `model`, as they would be on hardware whose true numbers are unknown.
///
/// Errors: [`ScenarioError::Unsupported`] when the truth's structure differs from the model's
/// (use [`truth::check`] first for located diagnostics).
pub fn run_against(
    model: &Model,
    truth: &Model,
    name: &str,
    options: &RunOptions<'_>,
) -> Result<Outcome, ScenarioError> {
    if let Some(difference) = truth::check(model, truth, &plantc_dsl::SourceMap::default()).first()
    {
        return Err(ScenarioError::Unsupported(format!(
            "the truth model cannot stand in for the model's plant: {}",
            difference.message
        )));
    }
    let outcome = match (&model.plant, &truth.plant) {
        (Plant::Chain(chain), Plant::Chain(true_chain)) => {
            chain::run(model, chain, true_chain, name, options)
        }
        (Plant::Manipulator(arm), Plant::Manipulator(true_arm)) => {
            crate::manipulator::scenarios::run_against(model, arm, true_arm, name, options)
        }
        _ => Err(ScenarioError::Unsupported(
            "the truth is another kind of plant".into(),
        )),
    }?;
    check_trace(&outcome.trace)?;
    Ok(outcome)
}

/// The backstop of every plant kind: a trace value that is NaN, infinite or beyond
/// [`CEILING`](crate::divergence::CEILING) is an error naming its column and time. (A chain's
/// run checks its values each period against tighter limits and names the block; an arm's
/// estimates and commands are caught here.)
fn check_trace(trace: &Trace) -> Result<(), ScenarioError> {
    use crate::divergence::{Divergence, short};
    let columns = trace.columns();
    let time_column = columns.iter().position(|column| column.name == "time");
    for row in trace.rows() {
        let Some(index) = row
            .iter()
            .position(|value| Divergence::out_of_range(*value, f64::INFINITY))
        else {
            continue;
        };
        let column = &columns[index];
        let time = time_column.map_or(f64::NAN, |time| row[time]);
        return Err(ScenarioError::Unsupported(format!(
            "the simulation ran away: `{}` [{}] became {} at t = {} s; an estimator or \
             controller of the model diverged, or its numbers overflow: check the gains and \
             bandwidths against the sample time, and the torque constants, masses and \
             inertias for a unit slip",
            column.name,
            column.unit,
            short(row[index]),
            short(time)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_or_enormous_trace_value_is_named_by_column_and_time() {
        let mut trace = Trace::new([("time", "s"), ("tau_hat_elbow", "N*m")]);
        trace.push(vec![0.0, 1.0]);
        assert!(check_trace(&trace).is_ok());
        trace.push(vec![0.001, 2e100]);
        let message = check_trace(&trace).expect_err("runaway").to_string();
        assert!(
            message.contains("`tau_hat_elbow` [N*m] became 2e100 at t = 0.001 s"),
            "{message}"
        );
        let mut trace = Trace::new([("time", "s"), ("current_reference_shoulder", "A")]);
        trace.push(vec![0.25, f64::NAN]);
        let message = check_trace(&trace).expect_err("runaway").to_string();
        assert!(message.contains("became NaN at t = 0.25 s"), "{message}");
    }
}

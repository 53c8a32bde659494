//! Composition of discrete blocks into one system: the signal graph of a sampled loop.
//!
//! In: blocks `x_b[k+1] = Φ_b x_b[k] + Γ_b u_b[k]`, `y_b[k] = C_b x_b[k] + D_b u_b[k]` (the
//! step convention of ARCHITECTURE.md), external inputs `w`, and for every block input a
//! linear combination of signals (external inputs and block outputs, any block, including a
//! block's own outputs through a delay elsewhere). Out: one [`DiscreteSystem`] from all
//! external inputs to all signals, whose state stacks the blocks' states in the order they
//! were added.
//!
//! Derivation. Stack the states `x`, the block inputs `u` and every signal `s` (block outputs
//! and external inputs, in creation order). The blocks give `s = C x + D u + E w` (the rows of
//! an external signal are `E`'s identity rows) and the wiring `u = W s`. Within one sample the
//! signals satisfy `(I − D W) s = C x + E w`; with `F = (I − D W)⁻¹`
//!
//! ```text
//! s      = F C x + F E w
//! x[k+1] = (Φ + Γ W F C) x + Γ W F E w
//! ```
//!
//! `I − D W` is singular exactly when a loop of feedthrough terms has gain one (an ill-posed
//! algebraic loop); that is reported, never inverted.

use nalgebra::DMatrix;

use crate::discretize::DiscreteSystem;

/// A scalar signal of an [`Interconnection`]: an external input or a block output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Signal(usize);

/// A block of an [`Interconnection`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockId(usize);

/// `Σ weight · signal`, what drives a block input.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Combination {
    terms: Vec<(Signal, f64)>,
}

impl Combination {
    /// The zero signal.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `weight · signal`.
    pub fn term(mut self, signal: Signal, weight: f64) -> Self {
        self.terms.push((signal, weight));
        self
    }
}

impl From<Signal> for Combination {
    fn from(signal: Signal) -> Self {
        Combination::new().term(signal, 1.0)
    }
}

/// Why blocks could not be composed (a mistake in the code that wires them, never in a model).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InterconnectError(pub String);

impl std::fmt::Display for InterconnectError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(&self.0)
    }
}

impl std::error::Error for InterconnectError {}

#[derive(Debug, Clone)]
struct Block {
    name: String,
    system: DiscreteSystem,
    inputs: Vec<Option<Combination>>,
    outputs: Vec<Signal>,
}

/// Blocks and their wiring; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct Interconnection {
    blocks: Vec<Block>,
    /// Per signal: its column among the external inputs, or `None` for a block output.
    signals: Vec<Option<usize>>,
    external_count: usize,
}

impl Interconnection {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new external input.
    pub fn external(&mut self) -> Signal {
        let signal = Signal(self.signals.len());
        self.signals.push(Some(self.external_count));
        self.external_count += 1;
        signal
    }

    /// Adds `system` as a block with unconnected inputs; returns it and its output signals.
    pub fn block(&mut self, name: &str, system: DiscreteSystem) -> (BlockId, Vec<Signal>) {
        let id = self.blocks.len();
        let outputs: Vec<Signal> = (0..system.c.nrows())
            .map(|_| {
                let signal = Signal(self.signals.len());
                self.signals.push(None);
                signal
            })
            .collect();
        self.blocks.push(Block {
            name: name.to_owned(),
            inputs: vec![None; system.gamma.ncols().max(system.d.ncols())],
            system,
            outputs: outputs.clone(),
        });
        (BlockId(id), outputs)
    }

    /// A block without state whose outputs are `D u`.
    pub fn static_gain(&mut self, name: &str, gain: DMatrix<f64>) -> (BlockId, Vec<Signal>) {
        let (outputs, inputs) = gain.shape();
        self.block(
            name,
            DiscreteSystem {
                phi: DMatrix::zeros(0, 0),
                gamma: DMatrix::zeros(0, inputs),
                c: DMatrix::zeros(outputs, 0),
                d: gain,
            },
        )
    }

    /// Drives input `input` of `block` by `combination` (replacing an earlier connection).
    pub fn connect(
        &mut self,
        block: BlockId,
        input: usize,
        combination: impl Into<Combination>,
    ) -> Result<(), InterconnectError> {
        let entry = self
            .blocks
            .get_mut(block.0)
            .ok_or_else(|| InterconnectError(format!("no block {}", block.0)))?;
        let count = entry.inputs.len();
        let slot = entry.inputs.get_mut(input).ok_or_else(|| {
            InterconnectError(format!(
                "block `{}` has {count} inputs, not {}",
                entry.name,
                input + 1
            ))
        })?;
        *slot = Some(combination.into());
        Ok(())
    }

    /// Connects every input of `block`, in order.
    pub fn connect_all(
        &mut self,
        block: BlockId,
        combinations: Vec<Combination>,
    ) -> Result<(), InterconnectError> {
        let expected = self
            .blocks
            .get(block.0)
            .map_or(0, |entry| entry.inputs.len());
        if combinations.len() != expected {
            let name = self
                .blocks
                .get(block.0)
                .map_or("?", |entry| entry.name.as_str());
            return Err(InterconnectError(format!(
                "block `{name}` has {expected} inputs, {} connections given",
                combinations.len()
            )));
        }
        for (input, combination) in combinations.into_iter().enumerate() {
            self.connect(block, input, combination)?;
        }
        Ok(())
    }

    /// Composes the graph; see the module docs.
    pub fn compose(&self) -> Result<Composite, InterconnectError> {
        let n_states: usize = self.blocks.iter().map(|b| b.system.phi.nrows()).sum();
        let n_inputs: usize = self.blocks.iter().map(|b| b.inputs.len()).sum();
        let n_signals = self.signals.len();
        let n_external = self.external_count;
        let mut phi = DMatrix::<f64>::zeros(n_states, n_states);
        let mut gamma = DMatrix::<f64>::zeros(n_states, n_inputs);
        let mut c = DMatrix::<f64>::zeros(n_signals, n_states);
        let mut d = DMatrix::<f64>::zeros(n_signals, n_inputs);
        let mut e = DMatrix::<f64>::zeros(n_signals, n_external);
        let mut wiring = DMatrix::<f64>::zeros(n_inputs, n_signals);
        let (mut state_offset, mut input_offset) = (0, 0);
        for block in &self.blocks {
            let system = &block.system;
            let (states, inputs) = (system.phi.nrows(), block.inputs.len());
            let shapes_agree = system.phi.ncols() == states
                && system.gamma.shape() == (states, inputs)
                && system.c.shape() == (block.outputs.len(), states)
                && system.d.shape() == (block.outputs.len(), inputs);
            if !shapes_agree {
                return Err(InterconnectError(format!(
                    "block `{}` has inconsistent matrix shapes",
                    block.name
                )));
            }
            phi.view_mut((state_offset, state_offset), (states, states))
                .copy_from(&system.phi);
            gamma
                .view_mut((state_offset, input_offset), (states, inputs))
                .copy_from(&system.gamma);
            for (row, signal) in block.outputs.iter().enumerate() {
                c.view_mut((signal.0, state_offset), (1, states))
                    .copy_from(&system.c.row(row));
                d.view_mut((signal.0, input_offset), (1, inputs))
                    .copy_from(&system.d.row(row));
            }
            for (input, combination) in block.inputs.iter().enumerate() {
                let combination = combination.as_ref().ok_or_else(|| {
                    InterconnectError(format!(
                        "input {} of block `{}` is not connected",
                        input + 1,
                        block.name
                    ))
                })?;
                for (signal, weight) in &combination.terms {
                    if signal.0 >= n_signals {
                        return Err(InterconnectError(format!(
                            "block `{}` reads an unknown signal",
                            block.name
                        )));
                    }
                    wiring[(input_offset + input, signal.0)] += weight;
                }
            }
            state_offset += states;
            input_offset += inputs;
        }
        for (index, column) in self.signals.iter().enumerate() {
            if let Some(column) = column {
                e[(index, *column)] = 1.0;
            }
        }
        let loop_matrix = DMatrix::<f64>::identity(n_signals, n_signals) - &d * &wiring;
        let inverse = loop_matrix.try_inverse().ok_or_else(|| {
            InterconnectError("the feedthrough terms form an algebraic loop of gain one".into())
        })?;
        if !inverse.iter().all(|value| value.is_finite()) || inverse.norm() > 1e12 {
            return Err(InterconnectError(
                "the feedthrough terms form an ill-conditioned algebraic loop".into(),
            ));
        }
        let (fc, fe) = (&inverse * &c, &inverse * &e);
        let gamma_wiring = &gamma * &wiring;
        Ok(Composite {
            system: DiscreteSystem {
                phi: &phi + &gamma_wiring * &fc,
                gamma: &gamma_wiring * &fe,
                c: fc,
                d: fe,
            },
            externals: self.signals.clone(),
        })
    }
}

/// A composed graph: one system from every external input to every signal.
#[derive(Debug, Clone)]
pub struct Composite {
    /// Inputs: the external signals in creation order; outputs: every signal, by index.
    pub system: DiscreteSystem,
    externals: Vec<Option<usize>>,
}

impl Composite {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.system.phi.nrows()
    }

    /// The subsystem from the external signals `from` to the signals `to`.
    pub fn select(
        &self,
        from: &[Signal],
        to: &[Signal],
    ) -> Result<DiscreteSystem, InterconnectError> {
        let columns: Vec<usize> = from
            .iter()
            .map(|signal| {
                self.externals
                    .get(signal.0)
                    .copied()
                    .flatten()
                    .ok_or_else(|| {
                        InterconnectError("a transfer must start at an external input".into())
                    })
            })
            .collect::<Result<_, _>>()?;
        if let Some(bad) = to.iter().find(|signal| signal.0 >= self.externals.len()) {
            return Err(InterconnectError(format!("unknown signal {}", bad.0)));
        }
        let n = self.n_states();
        let system = &self.system;
        Ok(DiscreteSystem {
            phi: system.phi.clone(),
            gamma: DMatrix::from_fn(n, columns.len(), |row, column| {
                system.gamma[(row, columns[column])]
            }),
            c: DMatrix::from_fn(to.len(), n, |row, column| system.c[(to[row].0, column)]),
            d: DMatrix::from_fn(to.len(), columns.len(), |row, column| {
                system.d[(to[row].0, columns[column])]
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn first_order(pole: f64) -> DiscreteSystem {
        DiscreteSystem {
            phi: DMatrix::from_element(1, 1, pole),
            gamma: DMatrix::from_element(1, 1, 1.0 - pole),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        }
    }

    #[test]
    fn unity_feedback_of_a_lag_has_the_closed_form_pole() {
        // y[k+1] = a y[k] + (1 − a)(r − K y)[k]: pole a − K (1 − a).
        let (a, k) = (0.9, 3.0);
        let mut graph = Interconnection::new();
        let reference = graph.external();
        let (plant, outputs) = graph.block("plant", first_order(a));
        graph
            .connect(plant, 0, Combination::from(reference).term(outputs[0], -k))
            .expect("connects");
        let composite = graph.compose().expect("composes");
        assert_relative_eq!(
            composite.system.phi[(0, 0)],
            a - k * (1.0 - a),
            epsilon = 1e-15
        );
        let transfer = composite
            .select(&[reference], &[outputs[0]])
            .expect("selects");
        assert_relative_eq!(transfer.gamma[(0, 0)], 1.0 - a, epsilon = 1e-15);
    }

    #[test]
    fn feedthrough_loops_are_solved_and_ill_posed_ones_reported() {
        // A static gain g in positive feedback with itself: s = w + g s ⇒ s = w/(1 − g).
        let mut graph = Interconnection::new();
        let w = graph.external();
        let (gain, out) = graph.static_gain("gain", DMatrix::from_element(1, 1, 0.5));
        graph
            .connect(gain, 0, Combination::from(w).term(out[0], 1.0))
            .expect("connects");
        let composite = graph.compose().expect("well posed");
        let transfer = composite.select(&[w], &[out[0]]).expect("selects");
        assert_relative_eq!(transfer.d[(0, 0)], 1.0, epsilon = 1e-15);

        let mut ill_posed = Interconnection::new();
        let (gain, out) = ill_posed.static_gain("gain", DMatrix::from_element(1, 1, 1.0));
        ill_posed.connect(gain, 0, out[0]).expect("connects");
        assert!(ill_posed.compose().is_err());
    }

    #[test]
    fn unconnected_inputs_and_wrong_counts_are_errors() {
        let mut graph = Interconnection::new();
        let (plant, _) = graph.block("plant", first_order(0.5));
        assert!(graph.compose().is_err());
        assert!(graph.connect_all(plant, vec![]).is_err());
        assert!(graph.connect(plant, 1, Combination::new()).is_err());
    }
}

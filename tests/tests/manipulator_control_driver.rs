//! Support for the generated-controller tests: every generated hybrid force/position
//! `Controller` they drive is a [`ControllerUnderTest`]. For a model of `models/` it is the
//! code the build script compiled into the test crate ([`compiled_controller!`]); for a model
//! variant that is not in `models/` (Tustin discretisation, rotational position axes), which
//! the build script does not generate, [`GeneratedController`] compiles the model's generated
//! module (dynamics, observers and `Controller`) with `rustc` into a small driver program and
//! steps it over a pipe, one control period per line. [`compile_as_no_std_library`] checks
//! that the generated module compiles as a `no_std` library without warnings. Numbers cross
//! the pipe as the hexadecimal bits of `f64` values, so the transport is exact.
//!
//! Protocol, one line each way per call: `step <3·DOF + 18 hex words>` (positions,
//! velocities, currents, tool position command, row-major rotation command, force command)
//! answers `<6·DOF + TASK_ROWS hex words> <0|1>` (current reference, disturbance, external
//! torque, acceleration estimate, interactive torque, acceleration reference, force estimate,
//! near-singular flag); `reset` answers `ok`.
//!
//! Used by the `manipulator_control_*` tests.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

use plantc_codegen::{EmitOptions, Float};
use plantc_dsl::SourceMap;
use plantc_dsl::ir::{Manipulator, Model, Plant};

/// A model text compiled by the front end.
pub fn compile_model(source: &str) -> (Model, SourceMap) {
    let compiled = plantc_dsl::compile(source);
    let errors: Vec<&str> = compiled
        .diagnostics
        .iter()
        .filter(|diagnostic| diagnostic.is_error())
        .map(|diagnostic| diagnostic.message.as_str())
        .collect();
    let model = compiled
        .model
        .unwrap_or_else(|| panic!("the model compiles: {errors:?}"));
    (model, compiled.source_map)
}

/// The manipulator of a model.
pub fn manipulator(model: &Model) -> &Manipulator {
    match &model.plant {
        Plant::Manipulator(arm) => arm,
        Plant::Chain(_) => panic!("expected a manipulator model"),
    }
}

/// The text of a model in `models/`.
pub fn model_text(file_name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("models")
        .join(file_name);
    std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

/// The generated items of `model` (dynamics, observers, acceleration controller and hybrid
/// controller), formatted.
pub fn generated_items(model: &Model, source_map: &SourceMap, float: Float) -> String {
    let arm = manipulator(model);
    let options = EmitOptions {
        float,
        module: true,
        model_path: "model.plant".into(),
        batch: false,
    };
    let tokens = plantc_codegen::manipulator::emit(model, arm, source_map, &options)
        .unwrap_or_else(|errors| panic!("manipulator emit: {errors:?}"));
    plantc_codegen::emit::format_items(tokens).unwrap_or_else(|error| panic!("format: {error}"))
}

fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// Compiles `items` as a `#![no_std]` library with every warning denied; returns rustc's
/// diagnostics on failure.
pub fn compile_as_no_std_library(items: &str) -> Result<(), String> {
    let directory = tempfile::tempdir().map_err(|error| error.to_string())?;
    let source = directory.path().join("lib.rs");
    let text = format!(
        "#![no_std]\n#![forbid(unsafe_code)]\n#![deny(warnings, missing_docs)]\n\
         //! Generated controller.\n{items}"
    );
    std::fs::write(&source, text).map_err(|error| error.to_string())?;
    let output = Command::new(rustc())
        .args([
            "--edition",
            "2024",
            "--crate-type",
            "lib",
            "--crate-name",
            "generated",
        ])
        .arg("--out-dir")
        .arg(directory.path())
        .arg(&source)
        .output()
        .map_err(|error| error.to_string())?;
    if output.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&output.stderr).into_owned())
    }
}

const DRIVER_MAIN: &str = r#"
use std::io::{BufRead, Write};

fn word(value: f64) -> String {
    format!("{:016x}", value.to_bits())
}

fn main() {
    let stdin = std::io::stdin();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut controller = generated::Controller::new();
    for line in stdin.lock().lines() {
        let line = line.expect("stdin");
        let mut words = line.split_whitespace();
        match words.next() {
            Some("reset") => {
                controller.reset();
                writeln!(out, "ok").expect("stdout");
            }
            Some("step") => {
                let values: Vec<f64> = words
                    .map(|word| f64::from_bits(u64::from_str_radix(word, 16).expect("hex")))
                    .collect();
                let n = generated::DOF;
                assert_eq!(values.len(), 3 * n + 18, "input length");
                let take = |offset: usize| -> [Float; generated::DOF] {
                    core::array::from_fn(|i| values[offset + i] as Float)
                };
                let measurement = generated::Measurement {
                    positions: take(0),
                    velocities: take(n),
                    currents: take(2 * n),
                };
                let at = |index: usize| values[3 * n + index] as Float;
                let reference = generated::Reference {
                    position: [at(0), at(1), at(2)],
                    rotation: [[at(3), at(4), at(5)], [at(6), at(7), at(8)], [at(9), at(10), at(11)]],
                    force: [at(12), at(13), at(14), at(15), at(16), at(17)],
                };
                let output = controller.step(&measurement, &reference);
                let mut words: Vec<String> = Vec::new();
                for field in [
                    &output.current_reference,
                    &output.disturbance,
                    &output.external_torque,
                    &output.acceleration_estimate,
                    &output.acceleration_reference,
                ] {
                    words.extend(field.iter().map(|&value| word(value as f64)));
                }
                words.extend(output.force_estimate.iter().map(|&value| word(value as f64)));
                words.push(if output.near_singular { "1".into() } else { "0".into() });
                writeln!(out, "{}", words.join(" ")).expect("stdout");
            }
            _ => panic!("unknown command"),
        }
        out.flush().expect("stdout");
    }
}
"#;

/// One step of the generated controller, in double precision.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedOutput {
    /// Current references, A.
    pub current_reference: Vec<f64>,
    /// `τ̂_dis`.
    pub disturbance: Vec<f64>,
    /// `τ̂_ext`.
    pub external_torque: Vec<f64>,
    /// `q̈̃ = (q̇[k] − q̇[k−1])/Ts`, the torque estimator's acceleration.
    pub acceleration_estimate: Vec<f64>,
    /// `q̈_ref`.
    pub acceleration_reference: Vec<f64>,
    /// `F̂` on the task rows.
    pub force_estimate: Vec<f64>,
    /// The singularity flag.
    pub near_singular: bool,
}

/// A generated hybrid `Controller`, driven in double precision (a single-precision controller
/// takes the inputs rounded to `f32` and returns its outputs widened).
pub trait ControllerUnderTest {
    /// `Controller::reset`.
    fn reset(&mut self);

    /// `Controller::step` on the given inputs.
    fn step(
        &mut self,
        positions: &[f64],
        velocities: &[f64],
        currents: &[f64],
        tool_position: &[f64; 3],
        rotation_rows: &[[f64; 3]; 3],
        force: &[f64; 6],
    ) -> GeneratedOutput;
}

/// The `Controller` the build script compiled into the test crate for a model of `models/`,
/// as a [`ControllerUnderTest`]: `compiled_controller!(generated::two_link_arm, f64)` or
/// `compiled_controller!(generated_f32::two_link_arm, f32)`, the precision the module's.
macro_rules! compiled_controller {
    ($parent:ident :: $module:ident, $float:ty) => {{
        use plantc_tests::$parent::$module as generated;
        type F = $float;
        struct CompiledIn(generated::Controller);
        impl $crate::manipulator_control_driver::ControllerUnderTest for CompiledIn {
            fn reset(&mut self) {
                self.0.reset();
            }

            fn step(
                &mut self,
                positions: &[f64],
                velocities: &[f64],
                currents: &[f64],
                tool_position: &[f64; 3],
                rotation_rows: &[[f64; 3]; 3],
                force: &[f64; 6],
            ) -> $crate::manipulator_control_driver::GeneratedOutput {
                let joints = |values: &[f64]| -> [F; generated::DOF] {
                    ::std::array::from_fn(|joint| values[joint] as F)
                };
                let measurement = generated::Measurement {
                    positions: joints(positions),
                    velocities: joints(velocities),
                    currents: joints(currents),
                };
                let reference = generated::Reference {
                    position: tool_position.map(|value| value as F),
                    rotation: rotation_rows.map(|row| row.map(|value| value as F)),
                    force: force.map(|value| value as F),
                };
                let output = self.0.step(&measurement, &reference);
                let widen = |values: &[F]| -> Vec<f64> {
                    values.iter().map(|value| f64::from(*value)).collect()
                };
                $crate::manipulator_control_driver::GeneratedOutput {
                    current_reference: widen(&output.current_reference),
                    disturbance: widen(&output.disturbance),
                    external_torque: widen(&output.external_torque),
                    acceleration_estimate: widen(&output.acceleration_estimate),
                    acceleration_reference: widen(&output.acceleration_reference),
                    force_estimate: widen(&output.force_estimate),
                    near_singular: output.near_singular,
                }
            }
        }
        CompiledIn(generated::Controller::new())
    }};
}

/// A running driver program around one generated `Controller`.
pub struct GeneratedController {
    child: Child,
    input: Option<ChildStdin>,
    output: BufReader<ChildStdout>,
    dof: usize,
    _directory: tempfile::TempDir,
}

impl GeneratedController {
    /// Generates, compiles and starts the controller of `model`.
    pub fn start(model: &Model, source_map: &SourceMap, float: Float) -> Self {
        let items = generated_items(model, source_map, float);
        let float_name = match float {
            Float::F64 => "f64",
            Float::F32 => "f32",
        };
        let directory = tempfile::tempdir().expect("temporary directory");
        let source = directory.path().join("driver.rs");
        let text = format!(
            "#[allow(dead_code, clippy::all)]\nmod generated {{\n{items}\n}}\n\
             type Float = {float_name};\n{DRIVER_MAIN}"
        );
        std::fs::write(&source, text).expect("write driver");
        let executable = directory.path().join("driver");
        let compiled = Command::new(rustc())
            .args(["--edition", "2024", "-C", "opt-level=1", "-o"])
            .arg(&executable)
            .arg(&source)
            .output()
            .expect("run rustc");
        assert!(
            compiled.status.success(),
            "the driver does not compile:\n{}",
            String::from_utf8_lossy(&compiled.stderr)
        );
        let mut child = Command::new(&executable)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("start driver");
        let input = child.stdin.take();
        let output = BufReader::new(child.stdout.take().expect("driver stdout"));
        GeneratedController {
            child,
            input,
            output,
            dof: manipulator(model).joints.len(),
            _directory: directory,
        }
    }

    fn exchange(&mut self, line: &str) -> String {
        let input = self.input.as_mut().expect("driver stdin");
        writeln!(input, "{line}").expect("write to driver");
        input.flush().expect("flush driver");
        let mut answer = String::new();
        self.output.read_line(&mut answer).expect("read driver");
        assert!(!answer.is_empty(), "the driver stopped");
        answer
    }
}

impl ControllerUnderTest for GeneratedController {
    fn reset(&mut self) {
        assert_eq!(self.exchange("reset").trim(), "ok");
    }

    fn step(
        &mut self,
        positions: &[f64],
        velocities: &[f64],
        currents: &[f64],
        tool_position: &[f64; 3],
        rotation_rows: &[[f64; 3]; 3],
        force: &[f64; 6],
    ) -> GeneratedOutput {
        let mut words: Vec<String> = vec!["step".into()];
        let values = positions
            .iter()
            .chain(velocities)
            .chain(currents)
            .chain(tool_position)
            .chain(rotation_rows.iter().flatten())
            .chain(force);
        words.extend(values.map(|value| format!("{:016x}", value.to_bits())));
        let answer = self.exchange(&words.join(" "));
        let mut fields: Vec<&str> = answer.split_whitespace().collect();
        let flag = fields.pop().expect("flag");
        let numbers: Vec<f64> = fields
            .iter()
            .map(|word| f64::from_bits(u64::from_str_radix(word, 16).expect("hex")))
            .collect();
        let n = self.dof;
        let part = |index: usize| numbers[index * n..(index + 1) * n].to_vec();
        GeneratedOutput {
            current_reference: part(0),
            disturbance: part(1),
            external_torque: part(2),
            acceleration_estimate: part(3),
            acceleration_reference: part(4),
            force_estimate: numbers[5 * n..].to_vec(),
            near_singular: flag == "1",
        }
    }
}

impl Drop for GeneratedController {
    fn drop(&mut self) {
        // Closing stdin ends the driver's loop.
        self.input = None;
        let _ = self.child.wait();
    }
}

//! `plantc inspect MODEL [--json]`: derived facts a user wants before generating code.
//!
//! The report (text, or one JSON object with `--json`) holds the kind, name, degrees of
//! freedom and sample time; for chains the masses, total inertia (motor included), natural
//! frequencies in rad/s and Hz with mode shapes; for manipulators the joints with their types
//! and limits; for both every physical parameter in SI by path ([`plantc_dsl::facts`]).
//!
//! JSON keys: `name`, `kind` (`"chain"` | `"manipulator"`), `dof` (chain: masses + 1 for the
//! motor; manipulator: joints), `sample_time_s`, `parameters`; chains add `masses`,
//! `total_inertia_kg_m2`, `modes_rad_s`, `modes_hz`, `mode_shapes` and, with a PID,
//! `pid_gains` (`kp_a_per_rad`, `ki_a_per_rad_s`, `kd_a_s_per_rad`,
//! `derivative_bandwidth_rad_s`, `derived`, and for derived gains `specification`:
//! `bandwidth_rad_s`, `damping`, `nominal_inertia_kg_m2`, `nominal_torque_constant_n_m_per_a`);
//! manipulators add `joints`
//! (`name`, `type`, `limits`: `lower`, `upper`, `velocity`, `effort` or null) and `tool_link`.
//! Both kinds add `operation_counts`: for every generated function or `step`, its additions,
//! multiplications, divisions, comparisons, sines/cosines, square roots and `flops` (the sum
//! without comparisons), counted by the code generator on what it emits; when the model cannot
//! be generated the key is absent and the generator's diagnostics are printed on stderr.
//! With them comes `closed_loop`: one analysis per controller of the nominal closed loop
//! (poles, margins at the actuator input, the predicted step; [`super::closed_loop`] lists
//! its keys), empty for a model without an analysed controller. The derivation's warnings
//! (`W06xx`) are printed on stderr, as `check` and `generate` print them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use plantc_codegen::loops::report::LoopReport;
use plantc_dsl::{facts, ir};
use serde_json::{Map, Value, json};

use super::closed_loop;
use super::load::{Loaded, load_model_as, plant_kind, print_diagnostics};

/// Arguments of `plantc inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file.
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Print one JSON object instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// Runs `plantc inspect`.
pub fn run(args: &Args) -> ExitCode {
    run_as(args, &args.model)
}

/// Runs `plantc inspect`, naming the model `shown` in messages (`plantc demo` inspects its
/// model in a staging directory that becomes `shown`).
pub fn run_as(args: &Args, shown: &Path) -> ExitCode {
    let loaded = match load_model_as(&args.model, shown) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let derived = derived(&loaded);
    let report = sections(&loaded, derived.as_ref());
    if args.json {
        let mut report = Value::Object(report);
        super::output::tidy_numbers(&mut report);
        match serde_json::to_string_pretty(&report) {
            Ok(text) => crate::outln!("{text}"),
            Err(error) => {
                crate::errln!("error: cannot format the report as JSON: {error}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        crate::out!("{}", text_report(&loaded, &report, derived.as_ref()));
    }
    ExitCode::SUCCESS
}

/// The report as JSON fields, in the order they are printed.
pub fn sections(loaded: &Loaded, derived: Option<&Derived>) -> Map<String, Value> {
    let model = &loaded.model;
    let mut report = Map::new();
    report.insert("name".into(), json!(model.name));
    report.insert("kind".into(), json!(plant_kind(model)));
    report.insert("sample_time_s".into(), json!(model.sample_time));
    report.insert(
        "discretization".into(),
        json!(match model.discretization {
            ir::Discretization::Zoh => "zoh",
            ir::Discretization::Tustin => "tustin",
        }),
    );
    match &model.plant {
        ir::Plant::Chain(chain) => chain_sections(chain, &mut report),
        ir::Plant::Manipulator(manipulator) => manipulator_sections(manipulator, &mut report),
    }
    if let Some(derived) = derived {
        report.insert("operation_counts".into(), derived.operation_counts.clone());
        report.insert(
            "closed_loop".into(),
            closed_loop::json(&derived.loops.iter().collect::<Vec<_>>()),
        );
    }
    report.insert("parameters".into(), json!(facts::parameters(model)));
    report
}

/// What the code generator's derivation adds to the report.
pub struct Derived {
    /// Operation counts of the generated code as JSON rows.
    operation_counts: Value,
    /// The closed-loop analyses, one per controller.
    loops: Vec<LoopReport>,
}

/// Operation counts of the generated code as JSON rows and the closed-loop analyses, from the
/// derivation `generate` runs (its warnings printed on stderr), or `None` (diagnostics
/// printed) when the model cannot be generated.
pub fn derived(loaded: &Loaded) -> Option<Derived> {
    match plantc_codegen::derive(
        &loaded.model,
        &loaded.source_map,
        plantc_codegen::Float::F64,
    ) {
        Ok(derivation) => {
            print_diagnostics(&derivation.warnings, &loaded.path_display, &loaded.source);
            let counts = derivation
                .operation_counts
                .iter()
                .map(|entry| {
                    let count = &entry.count;
                    json!({
                        "function": entry.function,
                        "additions": count.additions,
                        "multiplications": count.multiplications,
                        "divisions": count.divisions,
                        "comparisons": count.comparisons,
                        "sines_cosines": count.sines_cosines,
                        "flops": count.flops(),
                    })
                })
                .collect();
            Some(Derived {
                operation_counts: Value::Array(counts),
                loops: derivation.loop_reports().into_iter().cloned().collect(),
            })
        }
        Err(diagnostics) => {
            print_diagnostics(&diagnostics, &loaded.path_display, &loaded.source);
            None
        }
    }
}

fn operation_counts_text(report: &Map<String, Value>, out: &mut String) {
    let Some(Value::Array(rows)) = report.get("operation_counts") else {
        return;
    };
    let _ = writeln!(
        out,
        "
operation counts of the generated code, per call:\n  {:<34} {:>6} {:>6} {:>6} {:>6} {:>8} {:>6}",
        "function", "add", "mul", "div", "cmp", "sin/cos", "flops"
    );
    let field = |row: &Value, key: &str| row.get(key).and_then(Value::as_u64).unwrap_or(0);
    for row in rows {
        let _ = writeln!(
            out,
            "  {:<34} {:>6} {:>6} {:>6} {:>6} {:>8} {:>6}",
            row.get("function").and_then(Value::as_str).unwrap_or(""),
            field(row, "additions"),
            field(row, "multiplications"),
            field(row, "divisions"),
            field(row, "comparisons"),
            field(row, "sines_cosines"),
            field(row, "flops"),
        );
    }
}

fn chain_sections(chain: &ir::Chain, report: &mut Map<String, Value>) {
    // A model that compiled has computable modes (the front end checks it).
    let modes = facts::chain_modes(chain).unwrap_or_default();
    let hertz: Vec<f64> = modes
        .frequencies_rad_s
        .iter()
        .map(|omega| omega / std::f64::consts::TAU)
        .collect();
    let mut nodes = vec![chain.actuator.name.clone()];
    nodes.extend(chain.masses.iter().map(|mass| mass.name.clone()));
    report.insert("dof".into(), json!(chain.masses.len() + 1));
    report.insert("actuator".into(), json!(chain.actuator.name));
    report.insert(
        "masses".into(),
        json!(
            chain
                .masses
                .iter()
                .map(|mass| &mass.name)
                .collect::<Vec<_>>()
        ),
    );
    report.insert("nodes".into(), json!(nodes));
    report.insert("output".into(), json!(chain.masses[chain.output.0].name));
    report.insert(
        "total_inertia_kg_m2".into(),
        json!(facts::total_inertia(chain)),
    );
    report.insert("modes_rad_s".into(), json!(modes.frequencies_rad_s));
    report.insert("modes_hz".into(), json!(hertz));
    report.insert("mode_shapes".into(), json!(modes.shapes));
    if let Some(pid) = &chain.pid {
        report.insert("pid_gains".into(), pid_gains_json(pid));
    }
}

/// The PID's gains in SI and, when derived, the specification and nominal drive they come from.
fn pid_gains_json(pid: &ir::Pid) -> Value {
    let mut gains = json!({
        "kp_a_per_rad": pid.kp,
        "ki_a_per_rad_s": pid.ki,
        "kd_a_s_per_rad": pid.kd,
        "derivative_bandwidth_rad_s": pid.derivative_bandwidth,
        "derived": pid.specification.is_some(),
    });
    if let Some(specification) = &pid.specification {
        gains["specification"] = json!({
            "bandwidth_rad_s": specification.bandwidth,
            "damping": specification.damping,
            "nominal_inertia_kg_m2": specification.nominal_inertia,
            "nominal_torque_constant_n_m_per_a": specification.nominal_torque_constant,
        });
    }
    gains
}

/// How a derived PID's gains follow from its specification (docs/THEORY.md §6.5).
fn pid_gains_text(pid: &ir::Pid, out: &mut String) {
    let Some(specification) = &pid.specification else {
        return;
    };
    let _ = writeln!(
        out,
        "
PID gains from the specification bandwidth {} rad/s, damping {} (docs/THEORY.md §6.5):",
        format_number(specification.bandwidth),
        format_number(specification.damping)
    );
    let _ = writeln!(
        out,
        "  poles placed on the disturbance-compensated rigid drive J_mo θ̈ = k_to i, J_mo = {} kg*m^2, k_to = {} N*m/A",
        format_number(specification.nominal_inertia),
        format_number(specification.nominal_torque_constant)
    );
    let _ = writeln!(out, "  kp = J_mo ω²/k_to = {} A/rad", format_number(pid.kp));
    let _ = writeln!(
        out,
        "  kd = 2 ζ ω J_mo/k_to = {} A*s/rad",
        format_number(pid.kd)
    );
    let _ = writeln!(
        out,
        "  ki = 0 A/(rad*s) (the disturbance observer removes constant disturbances)"
    );
    let _ = writeln!(
        out,
        "  derivative filter {} rad/s; the closed-loop analysis below checks the whole loop",
        format_number(pid.derivative_bandwidth)
    );
}

fn manipulator_sections(manipulator: &ir::Manipulator, report: &mut Map<String, Value>) {
    report.insert("dof".into(), json!(manipulator.joints.len()));
    let joints: Vec<Value> = manipulator
        .joints
        .iter()
        .zip(&manipulator.links)
        .map(|(joint, link)| {
            let limits = joint.limits.map(|limits| {
                json!({
                    "lower": limits.lower,
                    "upper": limits.upper,
                    "velocity": limits.velocity,
                    "effort": limits.effort,
                })
            });
            json!({
                "name": joint.name,
                "type": match joint.kind {
                    ir::JointKind::Revolute => "revolute",
                    ir::JointKind::Prismatic => "prismatic",
                },
                "axis": joint.axis,
                "link": link.name,
                "limits": limits,
            })
        })
        .collect();
    report.insert("joints".into(), Value::Array(joints));
    report.insert(
        "tool_link".into(),
        json!(manipulator.links[manipulator.tool.link.0].name),
    );
    report.insert(
        "total_mass_kg".into(),
        json!(manipulator.links.iter().map(|link| link.mass).sum::<f64>()),
    );
}

fn number(value: &Value) -> f64 {
    value.as_f64().unwrap_or(f64::NAN)
}

fn text_report(loaded: &Loaded, report: &Map<String, Value>, derived: Option<&Derived>) -> String {
    let model = &loaded.model;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} \"{}\" ({})",
        plant_kind(model),
        model.name,
        loaded.path_display
    );
    let _ = writeln!(
        out,
        "  degrees of freedom: {}",
        report.get("dof").map_or(0, |dof| dof.as_u64().unwrap_or(0))
    );
    let _ = writeln!(
        out,
        "  sample time: {} s ({} Hz), discretisation {}",
        model.sample_time,
        format_number(1.0 / model.sample_time),
        report
            .get("discretization")
            .and_then(Value::as_str)
            .unwrap_or("zoh")
    );
    match &model.plant {
        ir::Plant::Chain(chain) => chain_text(chain, report, &mut out),
        ir::Plant::Manipulator(manipulator) => manipulator_text(manipulator, &mut out),
    }
    if let Some(derived) = derived {
        closed_loop::text(&derived.loops.iter().collect::<Vec<_>>(), &mut out);
    }
    operation_counts_text(report, &mut out);
    let _ = writeln!(
        out,
        "\nparameters (SI; where written, or the enclosing block for a default):"
    );
    let parameters = facts::parameters(model);
    let width = parameters.keys().map(String::len).max().unwrap_or(0);
    for (path, value) in &parameters {
        let span = loaded.source_map.locate(path);
        let line = loaded
            .source
            .get(..span.start)
            .map_or(1, |before| before.matches('\n').count() + 1);
        let _ = writeln!(
            out,
            "  {path:<width$}  {:<14} line {line}",
            format_number(*value)
        );
    }
    out
}

fn chain_text(chain: &ir::Chain, report: &Map<String, Value>, out: &mut String) {
    let _ = writeln!(out, "\nnodes (from the motor outwards):");
    let _ = writeln!(
        out,
        "  0  {:<12} {} kg*m^2 (actuator)",
        chain.actuator.name,
        format_number(chain.actuator.inertia)
    );
    for (index, mass) in chain.masses.iter().enumerate() {
        let marker = if index == chain.output.0 {
            " (output)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {}  {:<12} {} kg*m^2{marker}",
            index + 1,
            mass.name,
            format_number(mass.inertia)
        );
    }
    let total = report.get("total_inertia_kg_m2").map_or(f64::NAN, number);
    let _ = writeln!(out, "  total inertia: {} kg*m^2", format_number(total));
    let _ = writeln!(out, "\nmodes (undamped):");
    // A model that compiled has computable modes (the front end checks it).
    let modes = facts::chain_modes(chain).unwrap_or_default();
    for (index, (frequency, shape)) in modes
        .frequencies_rad_s
        .iter()
        .zip(&modes.shapes)
        .enumerate()
    {
        let shape_text: Vec<String> = shape
            .iter()
            .map(|value| {
                // A component that rounds to zero prints as `+0.0000`, never `-0.0000`.
                let rounded = (value * 1e4).round() / 1e4 + 0.0;
                format!("{rounded:+.4}")
            })
            .collect();
        let _ = writeln!(
            out,
            "  {index}  {:>12} rad/s  {:>12} Hz   shape [{}]",
            format_number(*frequency),
            format_number(frequency / std::f64::consts::TAU),
            shape_text.join(", ")
        );
    }
    if let Some(pid) = &chain.pid {
        pid_gains_text(pid, out);
    }
}

fn manipulator_text(manipulator: &ir::Manipulator, out: &mut String) {
    let _ = writeln!(out, "\njoints (from the base outwards):");
    for (joint, link) in manipulator.joints.iter().zip(&manipulator.links) {
        let kind = match joint.kind {
            ir::JointKind::Revolute => "revolute",
            ir::JointKind::Prismatic => "prismatic",
        };
        let limits = match joint.limits {
            Some(limits) => {
                let mut text = format!(
                    "[{}, {}]",
                    format_number(limits.lower),
                    format_number(limits.upper)
                );
                if let Some(velocity) = limits.velocity {
                    let _ = write!(text, ", velocity {}", format_number(velocity));
                }
                if let Some(effort) = limits.effort {
                    let _ = write!(text, ", effort {}", format_number(effort));
                }
                text
            }
            None => "no limits".to_owned(),
        };
        let _ = writeln!(
            out,
            "  {:<12} {kind:<9} link {:<12} mass {} kg  limits {limits}",
            joint.name,
            link.name,
            format_number(link.mass)
        );
    }
    let tool_link = &manipulator.links[manipulator.tool.link.0].name;
    let _ = writeln!(out, "  tool on link {tool_link}");
}

/// Six significant digits, without trailing zeros; a negative zero is `0`.
fn format_number(value: f64) -> String {
    // `-0.0 + 0.0` is `+0.0`; every other value is unchanged.
    plantc_dsl::number::format_significant(value + 0.0, 6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn report(model: &str) -> Map<String, Value> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models")
            .join(model);
        let loaded = super::super::load::load_as(&path, &path).expect("the model loads");
        sections(&loaded, derived(&loaded).as_ref())
    }

    #[test]
    fn chain_report_has_the_documented_keys() {
        let report = report("three-inertia.plant");
        assert_eq!(report["kind"], "chain");
        assert_eq!(report["name"], "three-inertia");
        assert_eq!(report["dof"], 4);
        assert_eq!(report["sample_time_s"], 0.001);
        assert_eq!(report["masses"], json!(["m1", "m2", "m3"]));
        let modes = report["modes_rad_s"].as_array().expect("modes");
        assert_eq!(modes.len(), 4);
        assert_eq!(modes[0], 0.0);
        // The same modes in hertz: the rigid-body mode, then three flexible ones in ascending
        // order, each ω / 2π.
        let hertz = report["modes_hz"].as_array().expect("modes in hertz");
        assert_eq!(hertz.len(), modes.len());
        for (omega, frequency) in modes.iter().zip(hertz) {
            let (omega, frequency) = (omega.as_f64().expect("ω"), frequency.as_f64().expect("f"));
            assert!((frequency * std::f64::consts::TAU - omega).abs() <= 1e-12 * omega);
        }
        assert!(
            hertz
                .windows(2)
                .all(|pair| pair[0].as_f64() < pair[1].as_f64())
        );
        assert_eq!(report["mode_shapes"].as_array().map(Vec::len), Some(4));
        // 209 + 5152.99 + 5152.99 + 6192.707 g*cm^2.
        let total = report["total_inertia_kg_m2"].as_f64().expect("total");
        assert!((total - 16707.687e-7).abs() < 1e-15);
        assert_eq!(report["parameters"]["coupling.motor-m1.stiffness"], 1.458);
        let counts = report["operation_counts"]
            .as_array()
            .expect("operation counts");
        let controller = counts
            .iter()
            .find(|row| row["function"] == "Controller::step")
            .expect("Controller::step is counted");
        assert!(controller["flops"].as_u64().is_some_and(|flops| flops > 0));
        assert_eq!(controller["divisions"], 0);
        let loops = report["closed_loop"]
            .as_array()
            .expect("closed-loop analyses");
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0]["stable"], true);
        let poles = loops[0]["poles"].as_array().expect("poles");
        assert!(
            poles
                .iter()
                .all(|pole| pole["modulus"].as_f64().is_some_and(|m| m < 1.0))
        );
        assert!(
            loops[0]["channels"][0]["phase_margin_deg"]
                .as_f64()
                .is_some()
        );
    }

    #[test]
    fn derived_pid_gains_are_reported_with_their_specification() {
        let root = tempfile::tempdir().expect("temporary directory");
        let source = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("models/three-inertia.plant"),
        )
        .expect("model");
        let specified = source
            .replace("kp = 0.15 A/rad;", "bandwidth = 5 rad/s;")
            .replace("ki = 0 A/(rad*s);", "damping = 0.7;")
            .replace("kd = 0.12 A*s/rad;", "")
            .replace("derivative_bandwidth = 20 rad/s;", "");
        let path = root.path().join("specified.plant");
        std::fs::write(&path, specified).expect("write");
        let loaded = super::super::load::load_as(&path, &path).expect("the model loads");
        let derived = derived(&loaded);
        let specified = sections(&loaded, derived.as_ref());
        let gains = &specified["pid_gains"];
        assert_eq!(gains["derived"], true);
        assert_eq!(gains["specification"]["bandwidth_rad_s"], 5.0);
        assert_eq!(gains["specification"]["damping"], 0.7);
        // J_mo ω²/k_to with the whole chain as J_mo: 1.6707687e-3 · 25 / 0.0406.
        let kp = gains["kp_a_per_rad"].as_f64().expect("kp");
        assert!((kp - 1.6707687e-3 * 25.0 / 0.0406).abs() < 1e-12, "{kp}");
        assert_eq!(gains["derivative_bandwidth_rad_s"], 20.0);
        let text = text_report(&loaded, &specified, derived.as_ref());
        assert!(text.contains("PID gains from the specification bandwidth 5 rad/s, damping 0.7"));
        assert!(text.contains("kp = J_mo ω²/k_to = 1.0288 A/rad"), "{text}");
        // Written gains are reported as such.
        let shipped = report("three-inertia.plant");
        assert_eq!(shipped["pid_gains"]["derived"], false);
        assert_eq!(shipped["pid_gains"]["kp_a_per_rad"], 0.15);
    }

    #[test]
    fn manipulator_report_has_the_documented_keys() {
        let report = report("two-link-arm.plant");
        assert_eq!(report["kind"], "manipulator");
        assert_eq!(report["dof"], 2);
        let joints = report["joints"].as_array().expect("joints");
        assert_eq!(joints[1]["name"], "elbow");
        assert_eq!(joints[1]["type"], "revolute");
        assert_eq!(joints[1]["limits"]["velocity"], 6.0);
        assert_eq!(joints[1]["limits"]["effort"], Value::Null);
        assert_eq!(report["parameters"]["link.forearm.mass"], 1.0);
        let counts = report["operation_counts"]
            .as_array()
            .expect("operation counts");
        let functions: Vec<&str> = counts
            .iter()
            .filter_map(|row| row["function"].as_str())
            .collect();
        for function in [
            "mass_matrix",
            "inverse_dynamics",
            "gravity_torque",
            "tool_jacobian",
        ] {
            assert!(functions.contains(&function), "{function} in {functions:?}");
        }
    }

    #[test]
    fn numbers_are_formatted_compactly() {
        assert_eq!(format_number(628.3185307), "628.319");
        assert_eq!(format_number(2.09e-5), "2.09e-5");
        assert_eq!(format_number(0.001), "0.001");
        assert_eq!(format_number(1000.0), "1000");
        assert_eq!(format_number(-0.0), "0");
    }

    #[test]
    fn the_printed_reports_have_no_negative_zero_and_whole_numbers_as_integers() {
        // The arm's joint origins have pitch −0 after the rotation is decomposed.
        let report = report("two-link-arm.plant");
        assert_eq!(
            report["parameters"]["joint.elbow.origin.pitch"].as_f64(),
            Some(-0.0)
        );
        let mut printed = Value::Object(report);
        super::super::output::tidy_numbers(&mut printed);
        let text = serde_json::to_string_pretty(&printed).expect("json");
        assert!(!text.contains("-0.0,") && !text.contains(": -0,"), "{text}");
        assert!(text.contains("\"joint.elbow.origin.pitch\": 0,"), "{text}");
        assert!(text.contains("\"controller.force.kp\": 400,"), "{text}");
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/two-link-arm.plant");
        let loaded = super::super::load::load_as(&path, &path).expect("loads");
        let text = text_report(&loaded, &sections(&loaded, None), None);
        assert!(
            !text
                .split_whitespace()
                .any(|word| word == "-0" || word.starts_with("-0.0000")),
            "{text}"
        );
    }
}

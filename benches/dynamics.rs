//! Benchmarks of every generated manipulator dynamics function, for every manipulator model in
//! `models/`: the generated function, its `*_batch` variant (where there is one), the same
//! generated code calling the platform's `f64::sin_cos` instead of the embedded
//! `sin_cos_each` (`plantc_tests::generated_platform`), and the runtime's numeric
//! implementation (recursive Newton–Euler, composite rigid body, Jacobians).
//!
//! ```sh
//! cargo bench -p plantc-benches --bench dynamics                    # wall clock, ns per state
//! cargo bench -p plantc-benches --bench dynamics -- --instructions  # callgrind, instructions per state
//! cargo bench -p plantc-benches --bench dynamics -- ur5 panda       # only the models named so
//! ```
//!
//! Protocol: 1024 seeded random joint states (every component uniform in ±2 rad, rad/s,
//! rad/s²) are cycled through; every input passes through `black_box` and every result is
//! consumed by `black_box`, so nothing is constant-folded or discarded. A round runs whole
//! passes over the 1024 states for at least 2 ms; the figure is the median of 11 rounds, in
//! nanoseconds per state (a batch call evaluates `LANES` states, so its time is divided by
//! `LANES`). Wall-clock figures on a shared machine move with its load; compare columns of one
//! run, or use `--instructions`, which runs each measurement alone under
//! `valgrind --tool=callgrind` (which must be installed) and counts the instructions executed
//! inside one pass over the 1024 states, a figure that does not depend on the load.
//!
//! Compile for the machine at hand (vector width, fused multiply-add) with
//! `RUSTFLAGS="-C target-cpu=native"`; the default target is baseline x86-64 (SSE2).

use std::hint::black_box;
use std::process::Command;
use std::time::Instant;

use plantc_dsl::ir::{Manipulator, Plant};
use plantc_runtime::manipulator::Arm;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Joint states every measurement cycles through.
const STATES: usize = 1024;
/// States per batch call (the generated crates' `LANES`).
const LANES: usize = plantc_tests::generated::two_link_arm::LANES;
/// Rounds per figure (the median is reported).
const ROUNDS: usize = 11;
/// Minimum duration of one round, ns.
const ROUND_NANOSECONDS: f64 = 2.0e6;

fn arm_of(source: &str) -> Manipulator {
    let compiled = plantc_dsl::compile(source);
    match compiled.model.map(|model| model.plant) {
        Some(Plant::Manipulator(arm)) => arm,
        _ => panic!("not a manipulator model"),
    }
}

/// The joint states, one by one and regrouped into batches of `LANES` (structure of arrays:
/// `q[joint][lane]`).
struct States<const DOF: usize> {
    single: Vec<[[f64; DOF]; 3]>,
    batches: Vec<[[[f64; LANES]; DOF]; 3]>,
}

fn states<const DOF: usize>() -> States<DOF> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let single: Vec<[[f64; DOF]; 3]> = (0..STATES)
        .map(|_| [0; 3].map(|_| [0.0; DOF].map(|_| rng.random_range(-2.0..2.0))))
        .collect();
    let batches = single
        .chunks(LANES)
        .map(|chunk| {
            std::array::from_fn(|input| {
                std::array::from_fn(|joint| std::array::from_fn(|lane| chunk[lane][input][joint]))
            })
        })
        .collect();
    States { single, batches }
}

/// The ways one function is evaluated, each as one pass over all states.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Variant {
    Scalar,
    Batch,
    Platform,
    Runtime,
}

impl Variant {
    const ALL: [Variant; 4] = [
        Variant::Scalar,
        Variant::Batch,
        Variant::Platform,
        Variant::Runtime,
    ];

    fn name(self) -> &'static str {
        match self {
            Variant::Scalar => "scalar",
            Variant::Batch => "batch",
            Variant::Platform => "platform",
            Variant::Runtime => "runtime",
        }
    }
}

/// One function of one model: a pass over every state per variant it has.
struct Case {
    model: &'static str,
    function: &'static str,
    passes: Vec<(Variant, Box<dyn Fn()>)>,
}

/// Median nanoseconds per state of `pass` (which evaluates `STATES` states).
fn nanoseconds_per_state(pass: &dyn Fn()) -> f64 {
    pass();
    let start = Instant::now();
    pass();
    let estimate = start.elapsed().as_nanos().max(1) as f64;
    let repetitions = (ROUND_NANOSECONDS / estimate).ceil().max(1.0) as usize;
    let mut per_state: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..repetitions {
                pass();
            }
            start.elapsed().as_nanos() as f64 / (repetitions * STATES) as f64
        })
        .collect();
    per_state.sort_by(f64::total_cmp);
    per_state[ROUNDS / 2]
}

/// One pass of every variant of `$function`, calling `$generated` (a path prefix whose
/// `$function` and, with `batch`, `${function}_batch` exist) and the runtime's `$runtime`.
macro_rules! case {
    ($model:expr, $states:expr, $arm:expr, $function:ident, $batch:ident,
     |$s:ident| ($($argument:expr),*), |$b:ident| ($($batch_argument:expr),*),
     |$r:ident| $runtime:expr) => {{
        let states = $states.clone();
        let platform_states = $states.clone();
        let runtime_states = $states.clone();
        let batch_states = $states.clone();
        let arm = $arm.clone();
        let mut passes: Vec<(Variant, Box<dyn Fn()>)> = vec![
            (Variant::Scalar, Box::new(move || {
                for $s in states.single.iter() {
                    let $s = black_box($s);
                    black_box(generated::$function($($argument),*));
                }
            })),
            (Variant::Platform, Box::new(move || {
                for $s in platform_states.single.iter() {
                    let $s = black_box($s);
                    black_box(platform::$function($($argument),*));
                }
            })),
            (Variant::Runtime, Box::new(move || {
                for $r in runtime_states.single.iter() {
                    let $r = black_box($r);
                    black_box($runtime(&arm));
                }
            })),
        ];
        case!(@batch $batch, passes, batch_states, $function, |$b| ($($batch_argument),*));
        Case { model: $model, function: stringify!($function), passes }
    }};
    (@batch batch, $passes:ident, $states:ident, $function:ident, |$b:ident| ($($argument:expr),*)) => {
        $passes.push((Variant::Batch, Box::new(move || {
            for $b in $states.batches.iter() {
                let $b = black_box($b);
                black_box(paste_batch!($function)($($argument),*));
            }
        })));
    };
    (@batch scalar_only, $passes:ident, $states:ident, $function:ident, |$b:ident| ($($argument:expr),*)) => {
        let _ = (&mut $passes, $states);
    };
}

/// The `*_batch` function of a generated function name.
macro_rules! paste_batch {
    (mass_matrix) => {
        generated::mass_matrix_batch
    };
    (gravity_torque) => {
        generated::gravity_torque_batch
    };
    (inverse_dynamics) => {
        generated::inverse_dynamics_batch
    };
    (tool_jacobian) => {
        generated::tool_jacobian_batch
    };
}

macro_rules! model_cases {
    ($module:ident, $file:literal) => {
        fn $module(cases: &mut Vec<Case>) {
            use plantc_tests::generated::$module as generated;
            use plantc_tests::generated_platform::$module as platform;
            let source = include_str!(concat!("../models/", $file));
            let arm = std::rc::Rc::new(Arm::new(&arm_of(source)));
            let states = std::rc::Rc::new(states::<{ generated::DOF }>());
            let name = stringify!($module);
            cases.push(case!(
                name,
                states,
                arm,
                mass_matrix,
                batch,
                |s| (&s[0]),
                |b| (&b[0]),
                |s| |arm: &Arm| arm.mass_matrix(&s[0])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                coriolis_matrix,
                scalar_only,
                |s| (&s[0], &s[1]),
                |b| (),
                |s| |arm: &Arm| arm.coriolis_matrix(&s[0], &s[1])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                coriolis_torque,
                scalar_only,
                |s| (&s[0], &s[1]),
                |b| (),
                |s| |arm: &Arm| arm.coriolis_torque(&s[0], &s[1])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                gravity_torque,
                batch,
                |s| (&s[0]),
                |b| (&b[0]),
                |s| |arm: &Arm| arm.gravity_torque(&s[0])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                friction_torque,
                scalar_only,
                |s| (&s[1]),
                |b| (),
                |s| |arm: &Arm| arm.friction_torque(&s[1])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                inverse_dynamics,
                batch,
                |s| (&s[0], &s[1], &s[2]),
                |b| (&b[0], &b[1], &b[2]),
                |s| |arm: &Arm| arm.inverse_dynamics(&s[0], &s[1], &s[2])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                interactive_torque,
                scalar_only,
                |s| (&s[0], &s[1], &s[2]),
                |b| (),
                |s| |arm: &Arm| arm.interactive_torque(&s[0], &s[1], &s[2])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                tool_pose,
                scalar_only,
                |s| (&s[0]),
                |b| (),
                |s| |arm: &Arm| arm.tool_pose(&s[0])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                tool_jacobian,
                batch,
                |s| (&s[0]),
                |b| (&b[0]),
                |s| |arm: &Arm| arm.tool_jacobian(&s[0])
            ));
            cases.push(case!(
                name,
                states,
                arm,
                tool_jacobian_dot_qd,
                scalar_only,
                |s| (&s[0], &s[1]),
                |b| (),
                |s| |arm: &Arm| arm.tool_jacobian_dot_qd(&s[0], &s[1])
            ));
        }
    };
}

plantc_tests::for_each_manipulator_model!(model_cases);

fn all_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    macro_rules! collect {
        ($module:ident, $file:literal) => {
            $module(&mut cases);
        };
    }
    plantc_tests::for_each_manipulator_model!(collect);
    cases
}

/// Runs one pass of one variant; callgrind collects inside this function only.
#[inline(never)]
fn instruction_pass(pass: &dyn Fn()) {
    pass();
}

/// Instructions per state of one variant, counted by callgrind in a child process.
fn instructions_per_state(case: &Case, variant: Variant) -> Result<f64, String> {
    let output_file = std::env::temp_dir().join(format!(
        "plantc-dynamics-callgrind-{}-{}-{}-{}.out",
        std::process::id(),
        case.model,
        case.function,
        variant.name()
    ));
    let this_binary = std::env::current_exe().map_err(|error| error.to_string())?;
    let run = Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", output_file.display()))
        .arg("--toggle-collect=*instruction_pass*")
        .arg(this_binary)
        .args([
            "--instruction-pass",
            case.model,
            case.function,
            variant.name(),
        ])
        .output()
        .map_err(|error| format!("cannot run valgrind ({error}); install it for --instructions"))?;
    if !run.status.success() {
        return Err(String::from_utf8_lossy(&run.stderr).into_owned());
    }
    let profile = std::fs::read_to_string(&output_file).map_err(|error| error.to_string())?;
    let _ = std::fs::remove_file(&output_file);
    let total = profile
        .lines()
        .find_map(|line| {
            line.strip_prefix("summary:")
                .or(line.strip_prefix("totals:"))
        })
        .and_then(|value| value.split_whitespace().next()?.parse::<f64>().ok())
        .ok_or("callgrind wrote no instruction total")?;
    Ok(total / STATES as f64)
}

fn figure(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_owned(), |value| format!("{value:.1}"))
}

fn main() {
    let arguments: Vec<String> = std::env::args().skip(1).collect();
    let cases = all_cases();
    if let Some(position) = arguments.iter().position(|a| a == "--instruction-pass") {
        // Child process of `--instructions`: one pass of one variant, then exit.
        let wanted = &arguments[position + 1..];
        let case = cases
            .iter()
            .find(|case| {
                wanted.first() == Some(&case.model.to_owned())
                    && wanted.get(1) == Some(&case.function.to_owned())
            })
            .expect("a known model and function");
        let (_, pass) = case
            .passes
            .iter()
            .find(|(variant, _)| wanted.get(2).map(String::as_str) == Some(variant.name()))
            .expect("a variant the function has");
        instruction_pass(pass.as_ref());
        return;
    }
    let instructions = arguments.iter().any(|a| a == "--instructions");
    // Any other argument selects the models whose name contains it (all without one).
    let filters: Vec<&String> = arguments.iter().filter(|a| !a.starts_with("--")).collect();
    let selected = |case: &&Case| {
        filters.is_empty()
            || filters
                .iter()
                .any(|filter| case.model.contains(filter.as_str()))
    };
    let unit = if instructions { "instructions" } else { "ns" };
    println!(
        "Generated dynamics, {unit} per state ({STATES} states; batch = *_batch over {LANES} lanes, \
         per state; platform = the same code calling f64::sin_cos; runtime = the numeric reference)"
    );
    println!(
        "{:>22} {:<22} {:>10} {:>10} {:>10} {:>11} {:>15} {:>16}",
        "model",
        "function",
        "scalar",
        "batch",
        "platform",
        "runtime",
        "platform/scalar",
        "scalar/batch"
    );
    for case in cases.iter().filter(selected) {
        let measure = |variant: Variant| -> Option<f64> {
            let (_, pass) = case.passes.iter().find(|(v, _)| *v == variant)?;
            if instructions {
                match instructions_per_state(case, variant) {
                    Ok(count) => Some(count),
                    Err(message) => {
                        eprintln!(
                            "{} {} {}: {message}",
                            case.model,
                            case.function,
                            variant.name()
                        );
                        None
                    }
                }
            } else {
                Some(nanoseconds_per_state(pass.as_ref()))
            }
        };
        let [scalar, batch, platform, runtime] = Variant::ALL.map(measure);
        let ratio = |numerator: Option<f64>, denominator: Option<f64>| {
            numerator.zip(denominator).map(|(n, d)| n / d)
        };
        println!(
            "{:>22} {:<22} {:>10} {:>10} {:>10} {:>11} {:>14}x {:>15}x",
            case.model,
            case.function,
            figure(scalar),
            figure(batch),
            figure(platform),
            figure(runtime),
            figure(ratio(platform, scalar)),
            figure(ratio(scalar, batch)),
        );
    }
}

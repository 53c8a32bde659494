//! The model test tier: every `models/fail/` file and a seeded, deterministic set of mutants
//! of every model in `models/` go through `plantc check`, `plantc inspect --json` and
//! `plantc generate` as processes, each under a time limit.
//!
//! For every call: no panic (exit code 101, a signal, or `panicked` on stderr), no hang (the
//! call is killed after [`CALL_LIMIT`]), an exit code of 0 or 1, and, for every rejection,
//! a diagnostic located as `FILE:LINE:COL`. Across the three: `check` and `generate` give the
//! same verdict (check runs the derivation `generate` runs), a model `inspect` rejects is one
//! `check` rejects, and `inspect --json` that succeeds prints one JSON object.
//!
//! Mutations ([`Mutation`]), drawn from a SplitMix64 sequence seeded per model so that a
//! failure names a mutant that can be reproduced: delete a token, duplicate a line, replace a
//! number by an extreme one (0, −1, 1e308, 1e-320, NaN-like text…), replace a unit by another
//! one, truncate at a byte (possibly inside a UTF-8 sequence).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{PLANTC, assert_no_panic, text};

/// Mutants per model.
const MUTANTS_PER_MODEL: usize = 30;
/// Longest a single call may take before it counts as a hang. The slowest model,
/// `models/scaling/twelve-dof-synthetic.plant`, generates in about 2 s of CPU in a debug
/// build; the margin is for a machine loaded by parallel tests.
const CALL_LIMIT: Duration = Duration::from_secs(60);

/// Numbers a mutation writes in place of a number.
const EXTREME_NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "1e-320",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-0",
    "1e-308",
    "4.9e-324",
    "1.7976931348623157e308",
    "99999999999999999999",
    "1.",
    ".5",
    "1e",
    "0x10",
    "1_000",
];
/// Units a mutation writes in place of a unit.
const UNITS: &[&str] = &[
    "s",
    "ms",
    "us",
    "Hz",
    "kHz",
    "kg",
    "g",
    "kg*m^2",
    "N*m/rad",
    "kN/m",
    "N*m*s/rad",
    "rad/s",
    "rpm",
    "deg",
    "rad",
    "A",
    "mA",
    "N*m/A",
    "m",
    "mm",
    "Ω",
    "mΩ",
    "N",
    "1/s",
    "s^2",
    "m^-1",
    "rad^1000",
    "count",
];

/// One way to damage a model.
#[derive(Debug, Clone, Copy)]
enum Mutation {
    DeleteToken,
    DuplicateLine,
    ExtremeNumber,
    ChangeUnit,
    Truncate,
}

const MUTATIONS: [Mutation; 5] = [
    Mutation::DeleteToken,
    Mutation::DuplicateLine,
    Mutation::ExtremeNumber,
    Mutation::ChangeUnit,
    Mutation::Truncate,
];

/// SplitMix64: a small, seeded, portable sequence.
struct Sequence(u64);

impl Sequence {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// An index below `bound` (which must be positive).
    fn below(&mut self, bound: usize) -> usize {
        (self.next() % bound as u64) as usize
    }
}

/// What a token of model text is, for choosing what to mutate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Number,
    Word,
    Punctuation,
}

/// The tokens of `source` outside comments, as byte ranges: numbers, words (identifiers and
/// units) and single punctuation characters.
fn tokens(source: &str) -> Vec<(Kind, std::ops::Range<usize>)> {
    let bytes = source.as_bytes();
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let byte = bytes[at];
        let start = at;
        if bytes[at..].starts_with(b"//") {
            while at < bytes.len() && bytes[at] != b'\n' {
                at += 1;
            }
            continue;
        }
        if byte.is_ascii_whitespace() {
            at += 1;
            continue;
        }
        let kind = if byte.is_ascii_digit() {
            at += 1;
            while at < bytes.len()
                && (bytes[at].is_ascii_digit()
                    || bytes[at] == b'.'
                    || bytes[at] == b'e'
                    || (matches!(bytes[at], b'-' | b'+') && bytes[at - 1] == b'e'))
            {
                at += 1;
            }
            Kind::Number
        } else if byte.is_ascii_alphabetic() || byte == b'_' || byte >= 0x80 {
            at += 1;
            while at < bytes.len()
                && (bytes[at].is_ascii_alphanumeric() || bytes[at] == b'_' || bytes[at] >= 0x80)
            {
                at += 1;
            }
            Kind::Word
        } else {
            at += 1;
            Kind::Punctuation
        };
        out.push((kind, start..at));
    }
    out
}

/// The range of a unit written after a number: the words, `*`, `/`, `^` and exponents that
/// follow it on the same line, up to `;`, `,`, `]` or `)`.
fn unit_after(source: &str, number_end: usize) -> Option<std::ops::Range<usize>> {
    let rest = &source[number_end..];
    let start = number_end + (rest.len() - rest.trim_start_matches(' ').len());
    let unit_len = source[start..]
        .find([';', ',', ']', ')', '\n', '=', ' '])
        .unwrap_or(source.len() - start);
    (unit_len > 0 && source[start..].starts_with(|c: char| c.is_alphabetic()))
        .then_some(start..start + unit_len)
}

/// Applies `mutation` to `source` with choices from `sequence`; `None` when the model has
/// nothing it applies to.
fn mutate(source: &str, mutation: Mutation, sequence: &mut Sequence) -> Option<Vec<u8>> {
    let tokens = tokens(source);
    let splice = |range: std::ops::Range<usize>, with: &str| {
        let mut text = source.to_owned();
        text.replace_range(range, with);
        text.into_bytes()
    };
    let pick = |kind: Option<Kind>, sequence: &mut Sequence| {
        let candidates: Vec<&std::ops::Range<usize>> = tokens
            .iter()
            .filter(|(k, _)| kind.is_none_or(|kind| kind == *k))
            .map(|(_, range)| range)
            .collect();
        (!candidates.is_empty()).then(|| candidates[sequence.below(candidates.len())].clone())
    };
    match mutation {
        Mutation::DeleteToken => pick(None, sequence).map(|range| splice(range, "")),
        Mutation::DuplicateLine => {
            let lines: Vec<&str> = source.split_inclusive('\n').collect();
            let chosen = sequence.below(lines.len().max(1));
            let mut text = String::new();
            for (index, line) in lines.iter().enumerate() {
                text.push_str(line);
                if index == chosen {
                    text.push_str(line);
                }
            }
            Some(text.into_bytes())
        }
        Mutation::ExtremeNumber => pick(Some(Kind::Number), sequence).map(|range| {
            let number = EXTREME_NUMBERS[sequence.below(EXTREME_NUMBERS.len())];
            splice(range, number)
        }),
        Mutation::ChangeUnit => {
            let numbers: Vec<std::ops::Range<usize>> = tokens
                .iter()
                .filter(|(kind, _)| *kind == Kind::Number)
                .filter_map(|(_, range)| unit_after(source, range.end))
                .collect();
            (!numbers.is_empty()).then(|| {
                let range = numbers[sequence.below(numbers.len())].clone();
                splice(range, UNITS[sequence.below(UNITS.len())])
            })
        }
        Mutation::Truncate => {
            let at = sequence.below(source.len().max(1));
            Some(source.as_bytes()[..at].to_vec())
        }
    }
}

/// The valid models: every `.plant` under `models/` outside `models/fail/`.
fn valid_models() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut found = Vec::new();
    let mut directories = vec![root.clone()];
    while let Some(directory) = directories.pop() {
        for entry in std::fs::read_dir(&directory).expect("models directory") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                if path != root.join("fail") {
                    directories.push(path);
                }
            } else if path
                .extension()
                .is_some_and(|extension| extension == "plant")
            {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Every file under `models/fail/`.
fn failing_models() -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut directories = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("models/fail")];
    while let Some(directory) = directories.pop() {
        for entry in std::fs::read_dir(&directory).expect("fail directory") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                directories.push(path);
            } else {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// The result of one call.
struct Call {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Runs `plantc ARGS`, killing it after [`CALL_LIMIT`]; panics on a hang or a panic.
fn call(arguments: &[&std::ffi::OsStr], what: &str) -> Call {
    let mut child = Command::new(PLANTC)
        .args(arguments)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("plantc starts");
    // Drain the pipes on threads so that a large output cannot block the child.
    let mut stdout = child.stdout.take().expect("stdout");
    let mut stderr = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut buffer = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut buffer).map(|_| buffer)
    });
    let err = std::thread::spawn(move || {
        let mut buffer = Vec::new();
        std::io::Read::read_to_end(&mut stderr, &mut buffer).map(|_| buffer)
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waits") {
            break status;
        }
        if started.elapsed() > CALL_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: no answer within {CALL_LIMIT:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let output = std::process::Output {
        status,
        stdout: out.join().expect("reader").expect("stdout read"),
        stderr: err.join().expect("reader").expect("stderr read"),
    };
    assert_no_panic(&output);
    let code = output.status.code().expect("an exit code");
    assert!(
        code == 0 || code == 1,
        "{what}: exit code {code}\n{}",
        text(&output.stderr)
    );
    Call {
        code,
        stdout: text(&output.stdout),
        stderr: text(&output.stderr),
    }
}

/// Whether `stderr` locates a diagnostic in `file` as `FILE:LINE:COL`.
fn locates(stderr: &str, file: &Path) -> bool {
    let prefix = format!("{}:", file.display());
    stderr.match_indices(&prefix).any(|(at, _)| {
        let rest = &stderr[at + prefix.len()..];
        let mut parts = rest.splitn(3, ':');
        let is_number = |part: Option<&str>| {
            part.is_some_and(|part| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()))
        };
        is_number(parts.next()) && {
            let column: String = parts
                .next()
                .unwrap_or("")
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            !column.is_empty()
        }
    })
}

/// Runs the three commands on the model file `path` (`label` names it in failures) and
/// asserts the tier's invariants; returns whether `check` accepted it.
fn exercise(path: &Path, output: &Path, label: &str) -> bool {
    let check = call(
        &["check".as_ref(), path.as_os_str()],
        &format!("check {label}"),
    );
    let inspect = call(
        &["inspect".as_ref(), "--json".as_ref(), path.as_os_str()],
        &format!("inspect --json {label}"),
    );
    let generate = call(
        &[
            "generate".as_ref(),
            path.as_os_str(),
            "-o".as_ref(),
            output.as_os_str(),
            "--force".as_ref(),
        ],
        &format!("generate {label}"),
    );
    for (name, result) in [
        ("check", &check),
        ("inspect --json", &inspect),
        ("generate", &generate),
    ] {
        if result.code != 0 {
            assert!(
                locates(&result.stderr, path),
                "{name} {label}: a rejection without a located diagnostic:\n{}",
                result.stderr
            );
        }
    }
    assert_eq!(
        check.code, generate.code,
        "{label}: check and generate disagree\ncheck: {}\ngenerate: {}",
        check.stderr, generate.stderr
    );
    if inspect.code != 0 {
        assert_ne!(check.code, 0, "{label}: inspect rejects what check accepts");
    } else {
        let parsed: Result<serde_json::Value, _> = serde_json::from_str(&inspect.stdout);
        assert!(
            parsed.as_ref().is_ok_and(serde_json::Value::is_object),
            "{label}: inspect --json printed no JSON object: {parsed:?}"
        );
    }
    check.code == 0
}

/// Workers running calls at once (the machine's two cores).
const WORKERS: usize = 2;

/// Runs `job(index, output)` for every index below `count` on [`WORKERS`] threads, each with
/// its own scratch output directory under `scratch`.
fn in_parallel(count: usize, scratch: &Path, job: impl Fn(usize, &Path) + Sync) {
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for worker in 0..WORKERS {
            let output = scratch.join(format!("out-{worker}"));
            let (next, job) = (&next, &job);
            scope.spawn(move || {
                loop {
                    let index = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if index >= count {
                        break;
                    }
                    job(index, &output);
                    let _ = std::fs::remove_dir_all(&output);
                }
            });
        }
    });
}

#[test]
fn every_failing_model_is_rejected_by_every_command_with_a_located_diagnostic() {
    let scratch = tempfile::tempdir().expect("temporary directory");
    let failing = failing_models();
    assert!(failing.len() > 20, "{failing:?}");
    in_parallel(failing.len(), scratch.path(), |index, output| {
        let path = &failing[index];
        let label = path.display().to_string();
        assert!(!exercise(path, output, &label), "{label} is accepted");
        assert!(
            !output.exists(),
            "{label}: generate wrote output for a rejected model"
        );
    });
}

/// A mutant: the file name it is written to, what it is, its bytes.
struct Mutant {
    file: String,
    label: String,
    bytes: Vec<u8>,
}

/// The mutants of every valid model ([`MUTANTS_PER_MODEL`] each, fewer where a mutation
/// finds nothing to change).
fn mutants() -> Vec<Mutant> {
    let mut out = Vec::new();
    for model in valid_models() {
        let source = std::fs::read_to_string(&model).expect("readable model");
        let name = model
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        let parent = model.parent().and_then(Path::file_name).expect("directory");
        let name = format!("{}-{name}", parent.to_string_lossy());
        let seed = name.bytes().fold(0xC0FF_EE00_u64, |hash, byte| {
            hash.rotate_left(5) ^ u64::from(byte)
        });
        let mut sequence = Sequence(seed);
        for index in 0..MUTANTS_PER_MODEL {
            let mutation = MUTATIONS[index % MUTATIONS.len()];
            if let Some(bytes) = mutate(&source, mutation, &mut sequence) {
                out.push(Mutant {
                    file: format!("{index:02}-{name}"),
                    label: format!("{name} mutant {index} ({mutation:?}, seed {seed:#x})"),
                    bytes,
                });
            }
        }
    }
    out
}

#[test]
fn mutants_of_every_model_never_panic_hang_or_reject_without_a_location() {
    let scratch = tempfile::tempdir().expect("temporary directory");
    // A mutant that fails stays here, under the name its failure message gives.
    let kept = Path::new(env!("CARGO_TARGET_TMPDIR")).join("model-mutants");
    std::fs::create_dir_all(&kept).expect("mutant directory");
    let models = valid_models();
    assert!(models.len() >= 6, "{models:?}");
    let mutants = mutants();
    assert!(
        mutants.len() >= models.len() * MUTANTS_PER_MODEL * 9 / 10,
        "{}",
        mutants.len()
    );
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    in_parallel(mutants.len(), scratch.path(), |index, output| {
        let mutant = &mutants[index];
        let path = kept.join(&mutant.file);
        std::fs::write(&path, &mutant.bytes).expect("writes the mutant");
        let label = format!("{} at {}", mutant.label, path.display());
        if exercise(&path, output, &label) {
            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        std::fs::remove_file(&path).expect("removes the mutant");
    });
    // Both kinds are exercised: mutants that break a model (truncation, a deleted token) and
    // mutants that keep it valid (a number or a unit replaced), which reach the derivation.
    let accepted = accepted.into_inner();
    assert!(
        accepted > 0 && accepted < mutants.len(),
        "{accepted} of {} accepted",
        mutants.len()
    );
    println!("{accepted} of {} mutants accepted", mutants.len());
}

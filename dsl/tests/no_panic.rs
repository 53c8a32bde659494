//! `compile` never panics: random bytes, random text, and real models with random spans
//! deleted, inserted or duplicated. Each property runs 256 cases.

use proptest::prelude::*;

fn model_sources() -> Vec<Vec<u8>> {
    let directory = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut sources: Vec<Vec<u8>> = std::fs::read_dir(directory)
        .expect("models directory")
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| {
            path.extension()
                .is_some_and(|extension| extension == "plant")
        })
        .map(|path| std::fs::read(path).expect("readable model"))
        .collect();
    sources.sort();
    sources
}

/// Fragments that are likely to reach deeper parts of the front end than random bytes do.
const FRAGMENTS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ";",
    "=",
    "=>",
    "^",
    "-",
    "*",
    "/",
    ",",
    "let x = 1;",
    "1e308",
    "1e-320",
    "0",
    "0 s",
    "-1",
    "kN/m",
    "Hz",
    "rad/s",
    "pi",
    "mass m9 { inertia = 1 kg*m^2; }",
    "joint j revolute { }",
    "coupling motor m1 { stiffness = 1 N*m/rad; }",
    "observer model { method = luenberger; poles = [1] rad/s; }",
    "controller pid { target = m1; }",
    "[1 rad/s => 1 N*m, 0 rad/s => 0 N*m]",
    "dh { convention = standard; }",
    "\u{0}",
    "\u{FFFD}",
    "é",
    "\"",
    "/*",
    "*/",
    "//",
    "\n",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete {
        start: usize,
        length: usize,
    },
    Insert {
        at: usize,
        fragment: usize,
    },
    Duplicate {
        start: usize,
        length: usize,
        at: usize,
    },
}

fn edit_strategy() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(start, length)| Edit::Delete { start, length }),
        (any::<usize>(), 0..FRAGMENTS.len())
            .prop_map(|(at, fragment)| Edit::Insert { at, fragment }),
        (any::<usize>(), 0usize..200, any::<usize>())
            .prop_map(|(start, length, at)| Edit::Duplicate { start, length, at }),
    ]
}

fn apply(source: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut bytes = source.to_vec();
    for edit in edits {
        let len = bytes.len().max(1);
        match *edit {
            Edit::Delete { start, length } => {
                let start = start % len;
                let end = (start + length).min(bytes.len());
                if start < end {
                    bytes.drain(start..end);
                }
            }
            Edit::Insert { at, fragment } => {
                let at = (at % len).min(bytes.len());
                let fragment = FRAGMENTS[fragment].as_bytes();
                bytes.splice(at..at, fragment.iter().copied());
            }
            Edit::Duplicate { start, length, at } => {
                let start = (start % len).min(bytes.len());
                let end = (start + length).min(bytes.len());
                let copied: Vec<u8> = bytes[start..end].to_vec();
                let at = (at % len).min(bytes.len());
                bytes.splice(at..at, copied);
            }
        }
    }
    bytes
}

/// Compiles and checks the result is self-consistent: a model exactly when no error, and
/// every diagnostic span inside the text.
fn compile_and_check(bytes: &[u8]) {
    let (text, compiled) = plantc_dsl::compile_bytes(bytes);
    assert_eq!(
        compiled.model.is_some(),
        !plantc_dsl::diag::has_errors(&compiled.diagnostics)
    );
    for diagnostic in &compiled.diagnostics {
        assert!(diagnostic.primary.span.start <= diagnostic.primary.span.end);
        assert!(diagnostic.primary.span.end <= text.len(), "{diagnostic:?}");
    }
    // Rendering must not panic either.
    let _ = plantc_dsl::diag::render(&compiled.diagnostics, "fuzz.plant", &text, false);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        compile_and_check(&bytes);
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,300}") {
        compile_and_check(text.as_bytes());
        compile_and_check(format!("chain \"t\" {{ {text} }}").as_bytes());
    }

    #[test]
    fn mutated_models_never_panic(model in any::<prop::sample::Index>(), edits in proptest::collection::vec(edit_strategy(), 1..6)) {
        let sources = model_sources();
        let source = &sources[model.index(sources.len())];
        compile_and_check(&apply(source, &edits));
    }
}

#[test]
fn huge_inputs_are_rejected_or_accepted_without_overflow() {
    // Nesting is the only way to make the parser recurse; it is tried at 1 MB. The flat
    // shapes are linear in time and are tried at 128 kB to keep the debug-build test fast.
    let megabyte = 1 << 20;
    let flat = 128 << 10;
    let inputs = [
        format!("chain \"n\" {{ x = {}; }}", "(".repeat(megabyte)),
        format!("chain \"n\" {{ x = {}; }}", "[".repeat(megabyte)),
        format!("chain \"n\" {}", "{".repeat(megabyte)),
        format!(
            "chain \"n\" {{ x = {}{}; }}",
            "(".repeat(megabyte / 2),
            ")".repeat(megabyte / 2)
        ),
        format!("chain \"n\" {{ x = {}1; }}", "-".repeat(flat)),
        format!("chain \"n\" {{ x = 1{}; }}", " * 1".repeat(flat / 4)),
        format!("chain \"n\" {{ x = [{}1]; }}", "1, ".repeat(flat / 3)),
        format!("chain \"n\" {{ x = 1{}; }}", "^1".repeat(flat / 2)),
        "/*".repeat(megabyte / 2),
        "\"".repeat(megabyte),
    ];
    for input in inputs {
        compile_and_check(input.as_bytes());
    }
}

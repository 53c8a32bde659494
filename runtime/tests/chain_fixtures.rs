//! The hand-built chain fixtures equal what the front end makes of the model files.

use plantc_runtime::chain::fixtures::{three_inertia, two_inertia};
use serde_json::Value;

/// Compares two JSON trees, numbers to 1e-12 relative; returns the first difference.
fn difference(path: &str, expected: &Value, actual: &Value) -> Option<String> {
    match (expected, actual) {
        (Value::Number(e), Value::Number(a)) => {
            let (e, a) = (
                e.as_f64().unwrap_or(f64::NAN),
                a.as_f64().unwrap_or(f64::NAN),
            );
            let close = (e - a).abs() <= 1e-12 * e.abs().max(a.abs()) || e == a;
            (!close).then(|| format!("{path}: fixture {e:e}, parsed {a:e}"))
        }
        (Value::Object(e), Value::Object(a)) => {
            if e.keys().ne(a.keys()) {
                return Some(format!("{path}: keys differ"));
            }
            e.iter()
                .find_map(|(key, value)| difference(&format!("{path}.{key}"), value, &a[key]))
        }
        (Value::Array(e), Value::Array(a)) => {
            if e.len() != a.len() {
                return Some(format!("{path}: lengths {} vs {}", e.len(), a.len()));
            }
            e.iter()
                .zip(a)
                .enumerate()
                .find_map(|(i, (e, a))| difference(&format!("{path}[{i}]"), e, a))
        }
        _ => (expected != actual).then(|| format!("{path}: fixture {expected}, parsed {actual}")),
    }
}

#[test]
fn fixtures_match_the_parsed_model_files() {
    for (file, fixture) in [
        ("three-inertia.plant", three_inertia()),
        ("two-inertia.plant", two_inertia()),
    ] {
        let path = format!("{}/../models/{file}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("model file");
        let compiled = plantc_dsl::compile(&text);
        let parsed = compiled
            .model
            .unwrap_or_else(|| panic!("{file}: {:?}", compiled.diagnostics));
        let expected = serde_json::to_value(&fixture).expect("json");
        let actual = serde_json::to_value(&parsed).expect("json");
        if let Some(problem) = difference("model", &expected, &actual) {
            panic!("{file}: {problem}");
        }
    }
}

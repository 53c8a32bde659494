//! Simulation speed of every scenario of every model in `models/`.
//!
//! Run with `cargo bench -p plantc-benches --bench simulate`. Before divan's timing table, a
//! plain table gives the figure of interest directly: simulated seconds per wall-clock second
//! for each `(model, scenario)`, from one run of [`BENCH_DURATION`] simulated seconds with
//! realistic sensors. In divan's table the throughput counter counts simulated milliseconds,
//! so its `item/s` column is simulated milliseconds per wall second.
//!
//! A model that does not compile, or a scenario that cannot run, is reported and skipped.

use std::path::PathBuf;
use std::time::Instant;

use plantc_dsl::ir::Model;
use plantc_runtime::scenario::{self, RunOptions};

/// Simulated duration of one benchmarked run, s.
const BENCH_DURATION: f64 = 1.0;

/// Every model file of `models/` (top level only) that compiles, with its file stem.
fn models() -> Vec<(String, Model)> {
    let directory = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&directory)
        .map(|entries| {
            entries
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .collect()
        })
        .unwrap_or_default();
    paths.retain(|path| {
        path.extension()
            .is_some_and(|extension| extension == "plant")
    });
    paths.sort();
    let mut models = Vec::new();
    for path in paths {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("skipping {}: unreadable", path.display());
            continue;
        };
        match plantc_dsl::compile(&text).model {
            Some(model) => models.push((stem, model)),
            None => eprintln!("skipping {}: does not compile", path.display()),
        }
    }
    models
}

/// `"model/scenario"` for every scenario of every model.
fn cases() -> Vec<String> {
    models()
        .iter()
        .flat_map(|(stem, model)| {
            scenario::list(model)
                .into_iter()
                .map(move |info| format!("{stem}/{}", info.name))
        })
        .collect()
}

fn find(case: &str) -> Option<(Model, String)> {
    let (stem, name) = case.split_once('/')?;
    let model = models()
        .into_iter()
        .find(|(candidate, _)| candidate == stem)?
        .1;
    Some((model, name.to_owned()))
}

fn options() -> RunOptions<'static> {
    RunOptions {
        duration: Some(BENCH_DURATION),
        realistic_sensors: true,
        seed: 1,
        progress: None,
    }
}

#[divan::bench(args = cases(), sample_count = 5, sample_size = 1)]
fn simulate(bencher: divan::Bencher, case: &str) {
    let Some((model, name)) = find(case) else {
        return;
    };
    let simulated_milliseconds = (BENCH_DURATION * 1000.0).round() as usize;
    bencher
        .counter(divan::counter::ItemsCount::new(simulated_milliseconds))
        .bench(|| {
            divan::black_box(scenario::run(&model, &name, &options()).ok());
        });
}

fn main() {
    println!("{:<46} {:>22}", "model/scenario", "simulated s per wall s");
    for case in cases() {
        let Some((model, name)) = find(&case) else {
            continue;
        };
        let start = Instant::now();
        match scenario::run(&model, &name, &options()) {
            Ok(_) => {
                let wall = start.elapsed().as_secs_f64();
                println!("{case:<46} {:>22.1}", BENCH_DURATION / wall);
            }
            Err(error) => println!("{case:<46} {:>22}", format!("skipped: {error}")),
        }
    }
    println!();
    divan::main();
}

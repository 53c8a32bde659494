//! The CSV log reader of `plantc identify` on arbitrary bytes, with the columns of a fixed
//! chain (`models/three-inertia.plant`) and a fixed manipulator (`models/two-link-arm.plant`,
//! whose encoders give `[count]` a meaning).
//!
//! An input line `#map NAME=HEADER` (a comment to the reader) adds the mapping
//! `--column NAME=HEADER`, so the fuzzer mutates mappings as well as headers, units in
//! brackets and cells.
//!
//! Asserts: no panic; a rejection is at least one error, at most the reader's limit, each
//! located in the text; an accepted log has every required column, one finite value per row
//! in each channel, rows inside the text and the model's sample time.
//!
//! Seeds: `fuzz/seeds/log/` (truncated `plantc simulate` traces of both models, with units
//! and mappings).

#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use plantc_dsl::ir::Model;
use plantc_fuzz::{assert_has_error, assert_located};
use plantc_identify::log::{self, MAX_DIAGNOSTICS, ReadOptions, SAMPLE_TIME_TOLERANCE};

const CHAIN: &str = include_str!("../../models/three-inertia.plant");
const ARM: &str = include_str!("../../models/two-link-arm.plant");

fn models() -> &'static [Model; 2] {
    static MODELS: OnceLock<[Model; 2]> = OnceLock::new();
    MODELS.get_or_init(|| {
        [CHAIN, ARM].map(|text| {
            plantc_dsl::compile(text)
                .model
                .expect("the fixed models compile")
        })
    })
}

/// The `#map NAME=HEADER` lines of `text`.
fn mappings(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|line| line.trim().strip_prefix("#map "))
        .filter_map(|pair| pair.split_once('='))
        .map(|(name, header)| (name.trim().to_owned(), header.trim().to_owned()))
        .collect()
}

fuzz_target!(|bytes: &[u8]| {
    let text = log::text_of(bytes);
    let mapping = mappings(&text);
    for model in models() {
        let columns = plantc_identify::columns::specs(model);
        let options = ReadOptions {
            columns: &columns,
            mapping: &mapping,
            sample_time: model.sample_time,
            min_samples: 3,
            experiment: "fuzz",
        };
        match log::read(bytes, &options) {
            Err(diagnostics) => {
                assert_has_error(&diagnostics);
                assert!(diagnostics.len() <= MAX_DIAGNOSTICS, "{diagnostics:?}");
                assert_located(&diagnostics, &text);
            }
            Ok(read) => {
                assert!(read.len() >= options.min_samples);
                for spec in columns.iter().filter(|spec| spec.required) {
                    let channel = read.channel(&spec.name).expect("a required column");
                    assert_eq!(channel.len(), read.len(), "{}", spec.name);
                }
                for spec in &columns {
                    if let Some(channel) = read.channel(&spec.name) {
                        assert_eq!(channel.len(), read.len(), "{}", spec.name);
                        assert!(
                            channel.iter().all(|value| value.is_finite()),
                            "{}",
                            spec.name
                        );
                    }
                }
                for span in read.row_spans.iter().chain([&read.header_span]) {
                    assert!(span.start <= span.end && span.end <= text.len(), "{span:?}");
                }
                let deviation = (read.sample_time / model.sample_time - 1.0).abs();
                assert!(deviation <= SAMPLE_TIME_TOLERANCE, "{}", read.sample_time);
            }
        }
    }
});

//! Integration tests of plantc live in `tests/tests/`; this library holds the code that the
//! build script generated for every model in `models/`, so tests can call
//! `plantc_tests::generated::<model>::Controller` (double precision) and
//! `plantc_tests::generated_f32::<model>::…` (single precision), where `<model>` is the model's
//! name in snake_case (`three_inertia`, `two_link_arm`, …).

include!(concat!(env!("OUT_DIR"), "/generated_modules.rs"));

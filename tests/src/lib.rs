//! Integration tests of plantc live in `tests/tests/`; this library holds shared helpers.

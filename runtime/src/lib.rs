//! `plantc-runtime`: the generic reference simulator that generated code is checked against.

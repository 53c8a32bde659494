//! Reading and compiling a model file for any subcommand.

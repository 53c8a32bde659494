//! The symbolic expression engine used to derive manipulator dynamics.

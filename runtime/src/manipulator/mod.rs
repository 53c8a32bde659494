//! Serial-manipulator half of the reference simulator.

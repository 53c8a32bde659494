//! Linear analysis of sampled feedback loops, shared by both plant kinds.
//!
//! In: discrete blocks `(Φ, Γ, C, D)` (the ones the generator emits, the discretised plant
//! and the sensors' sampling) and how their signals are wired. Out: the composed closed loop
//! ([`interconnect`]), its poles with their continuous-time meaning ([`poles`]), frequency
//! responses ([`frequency`]), the stability margins of a loop broken at one point
//! ([`margins`]), and the same loop over a box of uncertain plant parameters ([`robust`]).

pub mod diagnostics;
pub mod frequency;
pub mod interconnect;
pub mod margins;
pub mod poles;
pub mod report;
pub mod robust;

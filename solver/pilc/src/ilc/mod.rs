//! The time-domain ILC methods of the field beside S-ILC and P-ILC (docs/protocol.md section 4):
//! norm-optimal, gradient and constrained ILC, each on a state-space model of the nominal
//! S_n P_n and O(N) per trial in time and memory.

pub mod constrained;
pub mod gradient;
pub mod norm_optimal;
#[cfg(test)]
mod tests;

pub use constrained::{Constrained, ConstrainedError, Limits};
pub use gradient::{sigma_max_squared, Gradient, SigmaMax};
pub use norm_optimal::NormOptimal;

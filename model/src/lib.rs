//! Ball-screw-driven positioning stage with rolling friction (PROTOCOL.md section 1).
//!
//! Pure Rust, no FFI, nothing of FMI: the plant is plain data ([`Params`], [`State`]) and one
//! integrator ([`Plant::advance`]) that lands exactly on `t + h`.
//!
//! `J dw/dt = K_T i - D w - T_f - T_ext`, `dth/dt = w`, `x = R th`.

mod friction;
mod plant;

pub use friction::{Branch, FrictionModel};
pub use plant::{ParamError, Params, Plant, State, StepError, STATE_LEN};

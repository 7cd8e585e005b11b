//! Ball-screw-driven positioning stage with rolling friction (docs/protocol.md section 1).
//!
//! Pure Rust, no FFI, nothing of FMI: the plant is plain data ([`Params`], [`State`]) and one
//! integrator ([`Plant::advance`]) that lands exactly on `t + h`.
//!
//! `J dw/dt = K_T i - D w - T_f - T_ext`, `dth/dt = w`, `x = R th`.
//!
//! Friction is a function of the angle along the current monotone [`Branch`] of motion (where it
//! started, with which torque, in which direction), so the ODE has two states and the friction is
//! exact on each branch. `advance` takes `ceil(h / max_substep)` equal RK4 sub-steps; a velocity
//! reversal inside a sub-step is located (Illinois iteration on w, re-integrating from the
//! sub-step start), the stage lands on w = 0 and a new branch starts there. The kink where the
//! `approx` element saturates is located the same way. At w = 0 the sign of the net torque picks
//! the direction of the next branch; with zero net torque the stage stays at rest.

mod friction;
mod plant;

pub use friction::{Branch, FrictionModel};
pub use plant::{ParamError, Params, Plant, State, StepError, DEFAULT_MAX_SUBSTEP, STATE_LEN};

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
//!
//! Experiment-like effects, each a parameter and off by default (docs/protocol.md, "Experiment
//! preset"): a two-inertia drive train and a Coulomb ripple (integrated by the generic path,
//! `generic.rs`; the ideal stage keeps its own path), encoder quantisation of the output `x`,
//! and seeded white current noise (`noise.rs`) whose stream position is part of [`State`].

mod friction;
mod noise;
mod params;
mod plant;
mod rk4;
pub mod step_inputs;

pub use friction::{Branch, FrictionModel};
pub use params::{
    real_unit, ParamError, Params, TwoInertia, DEFAULT_MAX_SUBSTEP, EXPERIMENT_MAX_SUBSTEP,
};
pub use plant::{Plant, State, StepError, STATE_LEN};

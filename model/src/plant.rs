//! The stage: parameters, state and the integrator.

use crate::friction::{Branch, FrictionModel};

/// Physical parameters (PROTOCOL.md section 1). `Default` gives the protocol's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Inertia J [kg m^2].
    pub j: f64,
    /// Viscous friction D [N m s/rad].
    pub d: f64,
    /// Torque constant K_T [N m/A].
    pub k_t: f64,
    /// Lead R [m/rad].
    pub r: f64,
    /// Coulomb friction T_c [N m].
    pub t_c: f64,
    /// Width of region 1 of the Dahl model [m].
    pub x_region: f64,
    /// Slope width of the `approx` model [m].
    pub x_mu: f64,
    /// Friction law.
    pub friction: FrictionModel,
    /// Largest internal integration step [s].
    pub max_substep: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ParamError(pub String);

#[derive(Debug, Clone, PartialEq)]
pub struct StepError(pub String);

/// Number of f64 in [`State::to_array`].
pub const STATE_LEN: usize = 6;

/// Complete plant state: plain data that can be copied, saved and restored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Time [s].
    pub t: f64,
    /// Motor angle [rad].
    pub th: f64,
    /// Motor speed [rad/s].
    pub w: f64,
    /// Friction branch.
    pub branch: Branch,
}

pub struct Plant {
    params: Params,
    state: State,
}

impl Default for Params {
    fn default() -> Self {
        todo!("PROTOCOL.md section 1 defaults")
    }
}

impl Params {
    /// Checks every value is finite and physical (J, K_T, R, T_c, x_region, x_mu, max_substep > 0; D >= 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        todo!()
    }
    /// Dahl stiffness `sigma = T_c ln(40) / (x_region / R)` [N m/rad].
    pub fn dahl_sigma(&self) -> f64 {
        todo!()
    }
    /// Stiffness of the `approx` element `2 T_c R / x_mu` [N m/rad].
    pub fn approx_stiffness(&self) -> f64 {
        todo!()
    }
}

impl State {
    /// The initial state of every trial: t = 0, th = 0, w = 0, T_f = 0, no branch yet.
    pub fn initial() -> Self {
        todo!()
    }
    pub fn to_array(&self) -> [f64; STATE_LEN] {
        todo!()
    }
    /// Inverse of [`State::to_array`]; rejects non-finite values and a direction not in {-1, 0, 1}.
    pub fn from_array(a: &[f64; STATE_LEN]) -> Result<Self, ParamError> {
        todo!()
    }
}

impl Plant {
    pub fn new(params: Params) -> Result<Self, ParamError> {
        todo!()
    }
    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn state(&self) -> &State {
        &self.state
    }
    pub fn set_state(&mut self, state: State) {
        self.state = state;
    }
    /// Back to [`State::initial`].
    pub fn reset(&mut self) {
        self.state = State::initial();
    }
    /// Advances from `t` to exactly `t + h` with current `i` [A] and external torque `t_ext`
    /// [N m] held constant. Errors on non-finite or non-positive `h` or non-finite inputs, and
    /// leaves the state untouched then.
    pub fn advance(&mut self, i: f64, t_ext: f64, h: f64) -> Result<(), StepError> {
        todo!()
    }
    /// Stage position x = R th [m].
    pub fn x(&self) -> f64 {
        self.params.r * self.state.th
    }
    /// Stage speed v = R w [m/s].
    pub fn v(&self) -> f64 {
        self.params.r * self.state.w
    }
    /// Friction torque T_f [N m] at the current state.
    pub fn friction_torque(&self) -> f64 {
        todo!()
    }
}

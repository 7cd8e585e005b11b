//! Rolling-friction models, written in the screw angle (rate-independent).

/// Which rolling-friction law the plant uses. The discriminants are the FMU's enumeration values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum FrictionModel {
    /// No friction.
    None = 0,
    /// Dahl model, exponent 1 (the default truth).
    #[default]
    Dahl = 1,
    /// Elasto-plastic element equal to the paper's approximation (17) after saturated reversals.
    Approx = 2,
}

impl FrictionModel {
    pub fn from_index(index: i64) -> Option<Self> {
        todo!()
    }
    pub fn name(self) -> &'static str {
        todo!()
    }
}

/// The monotone branch of motion the friction is on: where it started and in which direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Screw angle where the branch started [rad].
    pub th_rev: f64,
    /// Friction torque where the branch started [N m].
    pub t_f_rev: f64,
    /// Direction of motion on the branch: +1, -1, or 0 before the first motion.
    pub dir: f64,
}

//! The stage's parameters (docs/protocol.md section 1 and "Experiment preset").

use crate::friction::{Branch, BranchLaw, FrictionModel};
use std::f64::consts::PI;

/// Physical parameters (docs/protocol.md section 1). `Default` gives the protocol's defaults,
/// with every experiment-like effect off; [`Params::experiment`] turns them on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Inertia J [kg m^2] (motor, screw and table together).
    pub j: f64,
    /// Viscous friction D [N m s/rad] (on the table side when the drive train is flexible).
    pub d: f64,
    /// Torque constant K_T [N m/A].
    pub k_t: f64,
    /// Lead R [m/rad].
    pub r: f64,
    /// Coulomb friction T_c [N m]; 0 makes the axis frictionless (T_f = 0 for every law).
    pub t_c: f64,
    /// Width of region 1 of the Dahl model \[m\].
    pub x_region: f64,
    /// Slope width of the `approx` model \[m\].
    pub x_mu: f64,
    /// Friction law.
    pub friction: FrictionModel,
    /// Largest internal integration step \[s\].
    pub max_substep: f64,
    /// Motor-side inertia J_m [kg m^2] of the two-inertia drive train (the table side is
    /// J - J_m); used only when `f_res > 0`, where 0 < J_m < J.
    pub j_m: f64,
    /// Resonance frequency of the drive train \[Hz\]; 0 = rigid (the default).
    pub f_res: f64,
    /// Damping ratio of the drive-train resonance (>= 0).
    pub zeta_res: f64,
    /// Encoder quantum of the output `x` \[m\]; 0 = no quantisation.
    pub q_enc: f64,
    /// Standard deviation of the white current noise \[A\]; 0 = no noise.
    pub noise_std: f64,
    /// Seed of the current noise.
    pub noise_seed: i32,
    /// Relative amplitude a of the Coulomb ripple `T_f (1 + a sin(2 pi x / lambda_r))`; 0 = none.
    pub ripple_amplitude: f64,
    /// Wavelength lambda_r of the Coulomb ripple \[m\].
    pub ripple_wavelength: f64,
}

/// Invalid parameter or state value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError(pub String);

/// Default largest internal step \[s\]: 5 RK4 sub-steps per 1 ms communication step. Halving it
/// changes x by < 4e-11 m over the 3 s test trials (criterion: 1e-9 m); 1e-4 would double the cost.
pub const DEFAULT_MAX_SUBSTEP: f64 = 2e-4;

/// Largest internal step of the experiment preset \[s\]: resolves the 150 Hz drive-train mode
/// (docs/protocol.md, "Experiment preset", for the convergence check).
pub const EXPERIMENT_MAX_SUBSTEP: f64 = 5e-5;

impl Default for Params {
    fn default() -> Self {
        Params {
            j: 0.015,
            d: 0.1,
            k_t: 0.715,
            r: 1.91e-3,
            t_c: 3.2,
            x_region: 10e-6,
            x_mu: 5e-6,
            friction: FrictionModel::Dahl,
            max_substep: DEFAULT_MAX_SUBSTEP,
            j_m: 0.0,
            f_res: 0.0,
            zeta_res: 0.0,
            q_enc: 0.0,
            noise_std: 0.0,
            noise_seed: 0,
            ripple_amplitude: 0.0,
            ripple_wavelength: 2e-3,
        }
    }
}

/// Constants of the flexible drive train derived from [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoInertia {
    /// Motor-side inertia J_m [kg m^2].
    pub j_m: f64,
    /// Table-side inertia J_l = J - J_m [kg m^2].
    pub j_l: f64,
    /// Coupling stiffness k = w_r^2 J_red [N m/rad], J_red = J_m J_l / J.
    pub k: f64,
    /// Coupling damping c = 2 zeta w_r J_red [N m s/rad].
    pub c: f64,
}

impl Params {
    /// The experiment-like stage of docs/protocol.md ("Experiment preset"): the defaults plus a
    /// 150 Hz two-inertia drive train, 10 nm encoder, 0.02 A current noise and an 8 % Coulomb
    /// ripple over 2 mm. The values are choices, not the paper's.
    pub fn experiment() -> Self {
        Params {
            j_m: 0.010,
            f_res: 150.0,
            zeta_res: 0.03,
            q_enc: 10e-9,
            noise_std: 0.02,
            noise_seed: 16,
            ripple_amplitude: 0.08,
            ripple_wavelength: 2e-3,
            max_substep: EXPERIMENT_MAX_SUBSTEP,
            ..Params::default()
        }
    }

    /// Checks every value is finite and physical (J, K_T, R, x_region, x_mu, max_substep,
    /// ripple_wavelength > 0; D, T_c, f_res, zeta_res, q_enc, noise_std >= 0;
    /// 0 <= ripple_amplitude < 1; 0 < J_m < J when f_res > 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_each()?;
        if self.f_res > 0.0 && !(self.j_m > 0.0 && self.j_m < self.j) {
            return Err(ParamError(format!(
                "J_m must be > 0 and < J = {} when f_res > 0, got {}",
                self.j, self.j_m
            )));
        }
        if let Some(t) = self.two_inertia() {
            if !(t.k.is_finite() && t.c.is_finite() && t.j_l > 0.0) {
                return Err(ParamError(format!(
                    "the drive train is not finite: J_l = {}, k = {}, c = {}",
                    t.j_l, t.k, t.c
                )));
            }
        }
        Ok(())
    }

    /// [`Params::validate`] without the check that ties J_m to J and f_res, which an importer
    /// setting one parameter at a time cannot satisfy in every order (the FMU checks it when
    /// initialisation ends).
    pub fn validate_each(&self) -> Result<(), ParamError> {
        let positive = [
            ("J", self.j),
            ("K_T", self.k_t),
            ("R", self.r),
            ("x_region", self.x_region),
            ("x_mu", self.x_mu),
            ("max_substep", self.max_substep),
            ("ripple_wavelength", self.ripple_wavelength),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError(format!(
                    "{name} must be finite and > 0, got {v}"
                )));
            }
        }
        let non_negative = [
            ("D", self.d),
            ("T_c", self.t_c),
            ("J_m", self.j_m),
            ("f_res", self.f_res),
            ("zeta_res", self.zeta_res),
            ("q_enc", self.q_enc),
            ("noise_std", self.noise_std),
            ("ripple_amplitude", self.ripple_amplitude),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ParamError(format!(
                    "{name} must be finite and >= 0, got {v}"
                )));
            }
        }
        if self.ripple_amplitude >= 1.0 {
            return Err(ParamError(format!(
                "ripple_amplitude must be < 1 (the friction would change sign), got {}",
                self.ripple_amplitude
            )));
        }
        if self.t_c == 0.0 {
            return Ok(()); // frictionless: the stiffnesses are 0 and never used
        }
        for (name, v) in [
            ("dahl_sigma", self.dahl_sigma()),
            ("approx_stiffness", self.approx_stiffness()),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError(format!("{name} is not finite and > 0: {v}")));
            }
        }
        Ok(())
    }
    /// Dahl stiffness `sigma = T_c ln(40) / (x_region / R)` [N m/rad].
    pub fn dahl_sigma(&self) -> f64 {
        self.t_c * 40f64.ln() / (self.x_region / self.r)
    }
    /// Stiffness of the `approx` element `2 T_c R / x_mu` [N m/rad].
    pub fn approx_stiffness(&self) -> f64 {
        2.0 * self.t_c * self.r / self.x_mu
    }
    /// The two-inertia drive train, `None` when rigid (`f_res = 0`). With w_r = 2 pi f_res and
    /// J_red = J_m J_l / J: k = w_r^2 J_red, c = 2 zeta_res w_r J_red, so that the free-free
    /// mode (motor against table, no friction) has natural frequency f_res and damping zeta_res.
    pub fn two_inertia(&self) -> Option<TwoInertia> {
        if self.f_res == 0.0 {
            return None;
        }
        let j_l = self.j - self.j_m;
        let j_red = self.j_m * j_l / self.j;
        let w_r = 2.0 * PI * self.f_res;
        Some(TwoInertia {
            j_m: self.j_m,
            j_l,
            k: w_r * w_r * j_red,
            c: 2.0 * self.zeta_res * w_r * j_red,
        })
    }
    /// Whether the integrator needs the generic path: a flexible drive train or a ripple (the
    /// rigid path integrates the ideal stage only).
    pub(crate) fn needs_generic_path(&self) -> bool {
        self.f_res > 0.0 || self.ripple_amplitude != 0.0
    }
    /// The law the plant integrates: `friction`, or `None` when `T_c = 0` (every law then gives
    /// T_f = 0, and the Dahl and approx constants would divide by zero).
    pub fn effective_friction(&self) -> FrictionModel {
        if self.t_c == 0.0 {
            FrictionModel::None
        } else {
            self.friction
        }
    }
    /// The friction law on branch `b`.
    pub(crate) fn law(&self, b: Branch) -> BranchLaw {
        let model = self.effective_friction();
        let coef = match model {
            FrictionModel::Dahl => self.dahl_sigma() / self.t_c,
            FrictionModel::Approx => self.approx_stiffness(),
            FrictionModel::None => 0.0,
        };
        BranchLaw::new(model, self.t_c, coef, b)
    }
    /// Every Real parameter by its FMU name (`BallScrewStage`'s variable names), in table order.
    pub fn reals(&self) -> [(&'static str, f64); 15] {
        [
            ("J", self.j),
            ("D", self.d),
            ("K_T", self.k_t),
            ("R", self.r),
            ("T_c", self.t_c),
            ("x_region", self.x_region),
            ("x_mu", self.x_mu),
            ("max_substep", self.max_substep),
            ("J_m", self.j_m),
            ("f_res", self.f_res),
            ("zeta_res", self.zeta_res),
            ("q_enc", self.q_enc),
            ("noise_std", self.noise_std),
            ("ripple_amplitude", self.ripple_amplitude),
            ("ripple_wavelength", self.ripple_wavelength),
        ]
    }
    /// The Real parameter named `name` (a name of [`Params::reals`]), for setting it.
    pub fn real_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "J" => &mut self.j,
            "D" => &mut self.d,
            "K_T" => &mut self.k_t,
            "R" => &mut self.r,
            "T_c" => &mut self.t_c,
            "x_region" => &mut self.x_region,
            "x_mu" => &mut self.x_mu,
            "max_substep" => &mut self.max_substep,
            "J_m" => &mut self.j_m,
            "f_res" => &mut self.f_res,
            "zeta_res" => &mut self.zeta_res,
            "q_enc" => &mut self.q_enc,
            "noise_std" => &mut self.noise_std,
            "ripple_amplitude" => &mut self.ripple_amplitude,
            "ripple_wavelength" => &mut self.ripple_wavelength,
            _ => return None,
        })
    }
}

/// The SI unit of every Real parameter of [`Params::reals`], as FMI writes unit names (`kg.m2`,
/// `N.m.s/rad`); None for a ratio. The FMU's variables and the embedded plant take their units
/// from here.
const REAL_UNITS: [(&str, Option<&str>); 15] = [
    ("J", Some("kg.m2")),
    ("D", Some("N.m.s/rad")),
    ("K_T", Some("N.m/A")),
    ("R", Some("m/rad")),
    ("T_c", Some("N.m")),
    ("x_region", Some("m")),
    ("x_mu", Some("m")),
    ("max_substep", Some("s")),
    ("J_m", Some("kg.m2")),
    ("f_res", Some("Hz")),
    ("zeta_res", None),
    ("q_enc", Some("m")),
    ("noise_std", Some("A")),
    ("ripple_amplitude", None),
    ("ripple_wavelength", Some("m")),
];

/// The unit of the Real parameter `name` (a name of [`Params::reals`]); None for a ratio or a
/// name that is no Real parameter. A `const fn`, so that variable tables can be constants.
pub const fn real_unit(name: &str) -> Option<&'static str> {
    let mut k = 0;
    while k < REAL_UNITS.len() {
        if same(REAL_UNITS[k].0.as_bytes(), name.as_bytes()) {
            return REAL_UNITS[k].1;
        }
        k += 1;
    }
    None
}

/// Byte-wise equality in a `const fn` (`==` on slices is not const).
const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut k = 0;
    while k < a.len() {
        if a[k] != b[k] {
            return false;
        }
        k += 1;
    }
    true
}

#[cfg(test)]
mod unit_tests {
    use super::*;

    #[test]
    fn every_real_parameter_has_its_unit_entry() {
        let names: Vec<&str> = Params::default().reals().map(|(n, _)| n).to_vec();
        let listed: Vec<&str> = REAL_UNITS.iter().map(|(n, _)| *n).collect();
        assert_eq!(
            names, listed,
            "REAL_UNITS lists Params::reals, in its order"
        );
        assert_eq!(real_unit("J"), Some("kg.m2"));
        assert_eq!(real_unit("zeta_res"), None);
        assert_eq!(real_unit("no_such"), None);
    }
}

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
    /// Every model, in index order.
    pub const ALL: [FrictionModel; 3] = [
        FrictionModel::None,
        FrictionModel::Dahl,
        FrictionModel::Approx,
    ];

    /// The model with FMU enumeration value `index`, if any.
    pub fn from_index(index: i64) -> Option<Self> {
        match index {
            0 => Some(FrictionModel::None),
            1 => Some(FrictionModel::Dahl),
            2 => Some(FrictionModel::Approx),
            _ => None,
        }
    }

    /// `"none"`, `"dahl"` or `"approx"`.
    pub fn name(self) -> &'static str {
        match self {
            FrictionModel::None => "none",
            FrictionModel::Dahl => "dahl",
            FrictionModel::Approx => "approx",
        }
    }

    /// Inverse of [`FrictionModel::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The monotone branch of motion the friction is on: where it started and in which direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Screw angle where the branch started \[rad\].
    pub th_rev: f64,
    /// Friction torque where the branch started [N m].
    pub t_f_rev: f64,
    /// Direction of motion on the branch: +1, -1, or 0 before the first motion.
    pub dir: f64,
}

impl Branch {
    /// No motion yet, no friction.
    pub const REST: Branch = Branch {
        th_rev: 0.0,
        t_f_rev: 0.0,
        dir: 0.0,
    };
}

/// Friction as a function of the angle on one branch, with the constants precomputed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BranchLaw {
    pub model: FrictionModel,
    pub t_c: f64,
    /// Dahl: `sigma / T_c` [1/rad]; approx: stiffness `2 T_c R / x_mu` [N m/rad].
    pub coef: f64,
    pub b: Branch,
    /// approx: angle where the branch saturates at `dir T_c`.
    pub th_sat: f64,
    /// Dahl: travel beyond which `T_f` rounds to `dir T_c` (the exponential term is below
    /// 1e-17 T_c, under half an ulp), so `exp` can be skipped without changing the result.
    pub u_flat: f64,
}

impl BranchLaw {
    pub fn new(model: FrictionModel, t_c: f64, coef: f64, b: Branch) -> Self {
        let th_sat = match model {
            FrictionModel::Approx if b.dir != 0.0 => b.th_rev + (b.dir * t_c - b.t_f_rev) / coef,
            _ => b.th_rev,
        };
        let gap = (b.t_f_rev - b.dir * t_c).abs();
        let u_flat = match model {
            FrictionModel::Dahl if gap > 1e-17 * t_c => (gap / (1e-17 * t_c)).ln() / coef,
            _ => 0.0,
        };
        BranchLaw {
            model,
            t_c,
            coef,
            b,
            th_sat,
            u_flat,
        }
    }

    /// Friction torque at angle `th` on this branch [N m].
    #[inline(always)]
    pub fn torque(&self, th: f64) -> f64 {
        let b = &self.b;
        match self.model {
            FrictionModel::None => 0.0,
            _ if b.dir == 0.0 => b.t_f_rev,
            FrictionModel::Dahl => {
                // Travel along the branch; clamped at 0 so a rounding step backwards cannot grow the exponential.
                let u = (b.dir * (th - b.th_rev)).max(0.0);
                let sat = b.dir * self.t_c;
                if u >= self.u_flat {
                    sat
                } else {
                    sat + (b.t_f_rev - sat) * (-self.coef * u).exp()
                }
            }
            FrictionModel::Approx => {
                (b.t_f_rev + self.coef * (th - b.th_rev)).clamp(-self.t_c, self.t_c)
            }
        }
    }

    /// Whether this is a Dahl branch with a direction (motion has started).
    #[inline(always)]
    pub fn is_dahl_branch(&self) -> bool {
        self.model == FrictionModel::Dahl && self.b.dir != 0.0
    }

    /// approx: whether `th` is at or beyond the saturation point of the branch.
    #[inline(always)]
    pub fn saturated(&self, th: f64) -> bool {
        self.b.dir * (th - self.th_sat) >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Skipping `exp` past `u_flat` gives bit-for-bit the full formula's value.
    #[test]
    fn dahl_flat_shortcut_is_exact() {
        let coef = 40f64.ln() * 1.91e-3 / 10e-6;
        for (t_rev, dir) in [(-3.2, 1.0), (3.2, -1.0), (0.0, 1.0), (-1.7, 1.0)] {
            let law = BranchLaw::new(
                FrictionModel::Dahl,
                3.2,
                coef,
                Branch {
                    th_rev: 0.25,
                    t_f_rev: t_rev,
                    dir,
                },
            );
            assert!(law.u_flat > 0.0);
            for k in 0..=2000 {
                let u = law.u_flat * (0.9 + 1e-4 * k as f64);
                let full = dir * 3.2 + (t_rev - dir * 3.2) * (-coef * u).exp();
                let th = 0.25 + dir * u;
                let u_th = dir * (th - 0.25);
                let full_th = dir * 3.2 + (t_rev - dir * 3.2) * (-coef * u_th).exp();
                if u_th >= law.u_flat {
                    assert_eq!(full_th, dir * 3.2, "u = {u}");
                    assert_eq!(full, dir * 3.2);
                }
                assert_eq!(law.torque(th), full_th);
            }
        }
    }
}

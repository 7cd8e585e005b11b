//! The generic path of [`crate::Plant::advance`]: one event-locating RK4 over a state array,
//! for the rigid stage with a Coulomb ripple (`[th, w]`) and for the two-inertia drive train
//! (`[th, w, th_m, w_m]`, table side first). The ideal rigid stage keeps its own hand-written
//! path in `plant.rs` (the hot path, which these effects leave alone).
//!
//! Flexible drive train (docs/protocol.md, "Experiment preset"): the motor current acts on the
//! motor side, friction, viscous friction D and the load torque on the table side:
//!
//! ```text
//! J_m dw_m/dt = K_T i - T_k,    J_l dw/dt = T_k - D w - T_f(th) - T_ext,
//! T_k = k (th_m - th) + c (w_m - w).
//! ```
//!
//! Events are those of the rigid path, on the TABLE: a reversal of `w` (located, the table
//! lands on w = 0, a new friction branch starts there), the `approx` kink, and at w = 0 the sign
//! of the table's net torque picking the direction of the next branch.

use super::{locate, sign, State, StepError, MAX_EVENTS_PER_SUBSTEP};
use crate::friction::{Branch, BranchLaw, FrictionModel};
use crate::params::Params;
use std::f64::consts::PI;

/// The Coulomb ripple factor `1 + a sin(2 pi x / lambda_r)` as a function of the table angle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ripple {
    a: f64,
    /// 2 pi R / lambda_r [1/rad].
    k: f64,
}

impl Ripple {
    pub fn of(p: &Params) -> Self {
        Ripple {
            a: p.ripple_amplitude,
            k: 2.0 * PI * p.r / p.ripple_wavelength,
        }
    }
    #[inline(always)]
    pub fn factor(&self, th: f64) -> f64 {
        if self.a == 0.0 {
            1.0
        } else {
            1.0 + self.a * (self.k * th).sin()
        }
    }
}

/// The equations of motion on a state array whose first two entries are the table's angle and
/// speed.
trait System<const N: usize> {
    /// dy/dt with `tf` the friction torque at `y`.
    fn deriv(&self, y: &[f64; N], tf: f64) -> [f64; N];
    /// Torque on the table other than friction when the table is at rest.
    fn table_drive_at_rest(&self, y: &[f64; N]) -> f64;
}

/// `J w' = u - D w - T_f`, `th' = w`, with u = K_T i - T_ext.
struct Rigid {
    u: f64,
    d: f64,
    inv_j: f64,
}

impl System<2> for Rigid {
    #[inline(always)]
    fn deriv(&self, y: &[f64; 2], tf: f64) -> [f64; 2] {
        [y[1], (self.u - self.d * y[1] - tf) * self.inv_j]
    }
    fn table_drive_at_rest(&self, _: &[f64; 2]) -> f64 {
        self.u
    }
}

/// The two-inertia train of the module's equations on `[th, w, th_m, w_m]`.
struct Flexible {
    u_m: f64,
    t_ext: f64,
    d: f64,
    k: f64,
    c: f64,
    inv_jl: f64,
    inv_jm: f64,
}

impl Flexible {
    #[inline(always)]
    fn coupling(&self, y: &[f64; 4]) -> f64 {
        self.k * (y[2] - y[0]) + self.c * (y[3] - y[1])
    }
}

impl System<4> for Flexible {
    #[inline(always)]
    fn deriv(&self, y: &[f64; 4], tf: f64) -> [f64; 4] {
        let tk = self.coupling(y);
        [
            y[1],
            (tk - self.d * y[1] - self.t_ext - tf) * self.inv_jl,
            y[3],
            (self.u_m - tk) * self.inv_jm,
        ]
    }
    fn table_drive_at_rest(&self, y: &[f64; 4]) -> f64 {
        self.coupling(y) - self.t_ext
    }
}

#[inline(always)]
fn axpy<const N: usize>(y: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|j| y[j] + h * k[j])
}

struct Integrator<'a, S> {
    sys: S,
    params: &'a Params,
    model: FrictionModel,
    ripple: Ripple,
    law: BranchLaw,
}

impl<S> Integrator<'_, S> {
    #[inline(always)]
    fn friction(law: &BranchLaw, ripple: &Ripple, th: f64) -> f64 {
        law.torque(th) * ripple.factor(th)
    }

    /// One classical RK4 step of size `h` from `y0` with `k0 = f(y0)` given, on branch `law`.
    #[inline(always)]
    fn rk4<const N: usize>(&self, y0: &[f64; N], k0: &[f64; N], h: f64) -> [f64; N]
    where
        S: System<N>,
    {
        let f = |y: &[f64; N]| {
            self.sys
                .deriv(y, Self::friction(&self.law, &self.ripple, y[0]))
        };
        let hh = 0.5 * h;
        let y2 = axpy(y0, hh, k0);
        let k2 = f(&y2);
        let y3 = axpy(y0, hh, &k2);
        let k3 = f(&y3);
        let y4 = axpy(y0, h, &k3);
        let k4 = f(&y4);
        let h6 = h / 6.0;
        std::array::from_fn(|j| y0[j] + h6 * (k0[j] + 2.0 * (k2[j] + k3[j]) + k4[j]))
    }

    /// Integrates one sub-step of size `hs`, locating table reversals and the approx kink
    /// (the logic of the rigid path's `substep`, on the table's entries of the array).
    fn substep<const N: usize>(&mut self, mut y: [f64; N], hs: f64) -> [f64; N]
    where
        S: System<N>,
    {
        let model = self.model;
        let mut rem = hs;
        let mut events = 0;
        loop {
            let k0;
            if model == FrictionModel::None {
                k0 = self.sys.deriv(&y, 0.0);
            } else {
                let b = self.law.b;
                let raw = self.law.torque(y[0]);
                let tf = raw * self.ripple.factor(y[0]);
                if y[1] == 0.0 {
                    // Table at rest: its net torque decides whether and where motion starts.
                    let s = sign(self.sys.table_drive_at_rest(&y) - tf);
                    if s == 0.0 && N == 2 {
                        return y; // rigid equilibrium: nothing moves for the rest of the sub-step
                    }
                    // (Flexible: the motor side moves on and changes the torque; integrate.)
                    if s != 0.0 && s != b.dir {
                        self.law = self.params.law(Branch {
                            th_rev: y[0],
                            t_f_rev: raw,
                            dir: s,
                        });
                    }
                } else if y[1] * b.dir <= 0.0 {
                    // Moving without a matching branch (restored state or event cap hit).
                    self.law = self.params.law(Branch {
                        th_rev: y[0],
                        t_f_rev: raw,
                        dir: sign(y[1]),
                    });
                }
                // The raw T_f is continuous across a branch start and the ripple factor depends
                // on the angle only, so `tf` holds on the new branch too.
                k0 = self.sys.deriv(&y, tf);
            }
            let y0 = y;
            let mut y1 = self.rk4(&y0, &k0, rem);
            if model == FrictionModel::None || events >= MAX_EVENTS_PER_SUBSTEP {
                return y1;
            }
            let law = self.law;
            let s = law.b.dir;
            let kink = |th1: f64| {
                model == FrictionModel::Approx && !law.saturated(y0[0]) && law.saturated(th1)
            };
            let reverses = s * y1[1] < 0.0;
            if !reverses && !kink(y1[0]) {
                return y1;
            }
            let mut tau = rem;
            let mut reversal = false;
            if reverses {
                // g = s w(tau) (or s w(tau)/tau when starting at rest, whose limit at 0 is s w'(0)).
                let at_rest = y0[1] == 0.0;
                let g = |t: f64| {
                    let x = self.rk4(&y0, &k0, t);
                    (if at_rest { s * x[1] / t } else { s * x[1] }, x)
                };
                let g0 = if at_rest { s * k0[1] } else { s * y0[1] };
                let gb = if at_rest { s * y1[1] / rem } else { s * y1[1] };
                (tau, y1) = locate(g, g0, rem, gb, y1);
                reversal = true;
            }
            if kink(y1[0]) {
                let g = |t: f64| {
                    let x = self.rk4(&y0, &k0, t);
                    (s * (law.th_sat - x[0]), x)
                };
                let (g0, gb) = (s * (law.th_sat - y0[0]), s * (law.th_sat - y1[0]));
                (tau, y1) = locate(g, g0, tau, gb, y1);
                reversal = false;
            }
            y = y1;
            if reversal {
                y[1] = 0.0;
            }
            if tau >= rem {
                return y;
            }
            rem -= tau;
            events += 1;
        }
    }

    fn run<const N: usize>(
        &mut self,
        mut y: [f64; N],
        n: u64,
        hs: f64,
    ) -> Result<[f64; N], StepError>
    where
        S: System<N>,
    {
        for _ in 0..n {
            y = self.substep(y, hs);
        }
        if y.iter().all(|v| v.is_finite()) {
            Ok(y)
        } else {
            Err(StepError(format!("integration diverged (state {y:?})")))
        }
    }
}

/// `n` sub-steps of `hs` from `st` on branch `law` with `i` and `t_ext` held; returns the state
/// (time and noise position left as in `st`) and the branch law at its end.
pub(crate) fn advance(
    p: &Params,
    st: &State,
    law: BranchLaw,
    i: f64,
    t_ext: f64,
    n: u64,
    hs: f64,
) -> Result<(State, BranchLaw), StepError> {
    let ripple = Ripple::of(p);
    let model = p.effective_friction();
    match p.two_inertia() {
        None => {
            let sys = Rigid {
                u: p.k_t * i - t_ext,
                d: p.d,
                inv_j: 1.0 / p.j,
            };
            let mut int = Integrator {
                sys,
                params: p,
                model,
                ripple,
                law,
            };
            let [th, w] = int.run([st.th, st.w], n, hs)?;
            let state = State {
                th,
                w,
                th_m: th,
                w_m: w,
                branch: int.law.b,
                ..*st
            };
            Ok((state, int.law))
        }
        Some(t) => {
            let sys = Flexible {
                u_m: p.k_t * i,
                t_ext,
                d: p.d,
                k: t.k,
                c: t.c,
                inv_jl: 1.0 / t.j_l,
                inv_jm: 1.0 / t.j_m,
            };
            let mut int = Integrator {
                sys,
                params: p,
                model,
                ripple,
                law,
            };
            let [th, w, th_m, w_m] = int.run([st.th, st.w, st.th_m, st.w_m], n, hs)?;
            let state = State {
                th,
                w,
                th_m,
                w_m,
                branch: int.law.b,
                ..*st
            };
            Ok((state, int.law))
        }
    }
}

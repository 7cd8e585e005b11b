//! The rigid stage's right-hand side and its classical RK4 step, in two forms: the direct one,
//! which evaluates the friction law at each stage's angle, and one for a Dahl branch before it
//! saturates, which carries the branch's exponential along the sub-step instead.
//!
//! On a Dahl branch `T_f = s T_c + (T_f,rev - s T_c) z` with `z = exp(-k s (th - th_rev))`. The
//! stages of an RK4 step sit at angles the step builds from its start, so `z` at each of them is
//! `z` at the start times `exp(-k s dth)` of the offset, and the offsets are the start speed
//! times the stage's time plus terms in the stage accelerations that are small:
//!
//! ```text
//! th2 - th0 = hh w0                      z2 = z0 q,             q = exp(-k s hh w0)
//! th3 - th2 = hh^2 a0                    z3 = z2 exp(-k s hh^2 a0)
//! th4 - th0 = h w0 + h hh a2             z4 = z2 q exp(-k s h hh a2)
//! th1 - th0 = h w0 + h^2/6 (a0+a2+a3)    z1 = z2 q exp(-k s h^2/6 (a0+a2+a3))
//! hh (w1 - w0) = hh h/6 (a0+2a2+2a3+a4)  q1 = q exp(-k s hh h/6 (a0+2a2+2a3+a4))
//! ```
//!
//! (`hh = h/2`, identities of the RK4 stages). The small factors are [`exp_small`], a short
//! polynomial; `z` and `q` at the end are those of the next sub-step's start. The direct form
//! puts two calls of `exp` on the chain of dependent operations of every sub-step (the stage
//! angle waits for the last stage's speed, the speed for the friction at that angle); this form
//! puts two short polynomials there instead, once `z` and `q` are known: those are computed
//! afresh (one `exp`) at the first such sub-step of every [`crate::Plant::advance`], so that a
//! step depends on the state alone and the carried factors cannot drift. Both forms are the
//! same RK4 step and differ by rounding only (within 1e-13 of a step's change, tested).

use crate::friction::BranchLaw;

/// Right-hand side for one constant input: `J w' = u - D w - T_f(th)`, `th' = w`.
pub(crate) struct Rhs {
    /// `K_T i - T_ext` [N m].
    pub u: f64,
    inv_j: f64,
    /// u / J and D / J.
    u_j: f64,
    d_j: f64,
    /// The friction law of the branch the stage is on.
    pub law: BranchLaw,
}

/// The Dahl exponential `z = exp(-k s (th - th_rev))` at a sub-step's start and the factor
/// `q = exp(-k s hh w)` of half a sub-step of travel at its speed, with the constants of the
/// branch and the sub-step size they were made for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DahlTrack {
    pub z: f64,
    pub q: f64,
    c: DahlConsts,
}

/// `w' = free - d_j w - g_j z` and the exponents' factors of the module comment.
#[derive(Clone, Copy, Debug)]
struct DahlConsts {
    /// `(u - s T_c) / J`.
    free: f64,
    /// `(T_f,rev - s T_c) / J`.
    g_j: f64,
    /// `-k s` times hh^2, h hh, h^2/6 and hh h/6.
    c3: f64,
    c4: f64,
    c1: f64,
    cq: f64,
    h: f64,
    hh: f64,
    h6: f64,
}

/// Largest `|x|` for which [`exp_small`] uses its polynomial of degree 4.
const EXP_SMALL_DEG4: f64 = 1.0 / 1024.0;
/// Largest `|x|` for which [`exp_small`] uses its polynomial of degree 7.
const EXP_SMALL_DEG7: f64 = 1.0 / 64.0;

/// `e^x` by its Taylor polynomial: of degree 4 for `|x| <= 2^-10` and of degree 7 for
/// `|x| <= 2^-6`, whose remainders (`x^5/5!` and `x^8/8!`) are below 8e-18 and 9e-20 relative,
/// a tenth of an ulp and less, so that the evaluation's rounding is what is left (within 1.5
/// ulp of `f64::exp`, tested); `f64::exp` beyond. The terms are paired so that the latency is
/// that of three or four dependent operations after `x`: this is on the chain of
/// [`Rhs::rk4_dahl`], where `x` is the stage's small offset.
#[inline(always)]
pub(crate) fn exp_small(x: f64) -> f64 {
    let ax = x.abs();
    let x2 = x * x;
    let p01 = 1.0 + x;
    let p23 = 0.5 + x * (1.0 / 6.0);
    if ax <= EXP_SMALL_DEG4 {
        (p01 + x2 * p23) + (x2 * x2) * (1.0 / 24.0)
    } else if ax <= EXP_SMALL_DEG7 {
        let x4 = x2 * x2;
        let p45 = 1.0 / 24.0 + x * (1.0 / 120.0);
        let p67 = 1.0 / 720.0 + x * (1.0 / 5040.0);
        (p01 + x2 * p23) + x4 * (p45 + x2 * p67)
    } else {
        x.exp()
    }
}

impl Rhs {
    pub fn new(u: f64, d: f64, inv_j: f64, law: BranchLaw) -> Self {
        Rhs {
            u,
            inv_j,
            u_j: u * inv_j,
            d_j: d * inv_j,
            law,
        }
    }

    /// `w' = (u - T_f(th)) / J - (D / J) w`, grouped so that the speed, on which each RK4 stage
    /// waits for the last, meets one multiplication and one subtraction (the friction term is
    /// computed beside it): the step takes 100 ns instead of 138 ns of dependent arithmetic.
    #[inline(always)]
    pub fn acc_with(&self, tf: f64, w: f64) -> f64 {
        (self.u_j - tf * self.inv_j) - self.d_j * w
    }

    #[inline(always)]
    pub fn acc(&self, th: f64, w: f64) -> f64 {
        self.acc_with(self.law.torque(th), w)
    }

    /// One classical RK4 step of size `h` from `(th, w)`, with `a0 = acc(th, w)` given.
    #[inline(always)]
    pub fn rk4(&self, th: f64, w: f64, a0: f64, h: f64) -> (f64, f64) {
        let hh = 0.5 * h;
        let w2 = w + hh * a0;
        let a2 = self.acc(th + hh * w, w2);
        let w3 = w + hh * a2;
        let a3 = self.acc(th + hh * w2, w3);
        let w4 = w + h * a3;
        let a4 = self.acc(th + h * w3, w4);
        let h6 = h / 6.0;
        (
            th + h6 * (w + 2.0 * (w2 + w3) + w4),
            w + h6 * (a0 + 2.0 * (a2 + a3) + a4),
        )
    }

    /// Whether the law is a Dahl branch with motion that has not yet saturated at `th`: where
    /// [`Rhs::rk4_dahl`] applies.
    #[inline(always)]
    pub fn dahl_unsaturated(&self, th: f64) -> bool {
        let law = &self.law;
        law.is_dahl_branch() && (law.b.dir * (th - law.b.th_rev)).max(0.0) < law.u_flat
    }

    /// `z` and `q` of [`DahlTrack`] at `(th, w)` for sub-steps of `h`, as the law computes `z`.
    pub fn dahl_track(&self, th: f64, w: f64, h: f64) -> DahlTrack {
        let law = &self.law;
        let u = (law.b.dir * (th - law.b.th_rev)).max(0.0);
        let ks = -law.coef * law.b.dir;
        let sat = law.b.dir * law.t_c;
        let (hh, h6) = (0.5 * h, h / 6.0);
        DahlTrack {
            z: (-law.coef * u).exp(),
            q: exp_small(ks * hh * w),
            c: DahlConsts {
                free: self.u_j - sat * self.inv_j,
                g_j: (law.b.t_f_rev - sat) * self.inv_j,
                c3: ks * hh * hh,
                c4: ks * h * hh,
                c1: ks * h * h6,
                cq: ks * hh * h6,
                h,
                hh,
                h6,
            },
        }
    }

    /// The acceleration at speed `w` on the track's Dahl branch where the exponential is `z`:
    /// `((u - s T_c)/J - (D/J) w) - ((T_f,rev - s T_c)/J) z`.
    #[inline(always)]
    pub fn acc_dahl(&self, t: &DahlTrack, z: f64, w: f64) -> f64 {
        (t.c.free - self.d_j * w) - t.c.g_j * z
    }

    /// [`Rhs::rk4`] on an unsaturated Dahl branch with the exponential carried (module comment):
    /// `a0 = acc_dahl(t, t.z, w)` given, a sub-step of the track's size. Returns the state and
    /// the track at the end.
    ///
    /// The stages take the law's exponential branch whatever their angle: where the law would
    /// take its saturated value instead (past `u_flat`), the exponential term is below half an
    /// ulp of `T_c` by the definition of `u_flat`, and a stage behind the branch start (where
    /// the law clamps the travel at 0) only comes with a reversal in the sub-step, which is then
    /// located with the direct steps.
    #[inline(always)]
    pub fn rk4_dahl(&self, th: f64, w: f64, a0: f64, t: &DahlTrack) -> (f64, f64, DahlTrack) {
        let DahlConsts {
            c3,
            c4,
            c1,
            cq,
            h,
            hh,
            h6,
            ..
        } = t.c;
        let (z, q) = (t.z, t.q);
        let w2 = w + hh * a0;
        let z2 = z * q;
        let a2 = self.acc_dahl(t, z2, w2);
        let w3 = w + hh * a2;
        let z3 = z2 * exp_small(c3 * a0);
        let a3 = self.acc_dahl(t, z3, w3);
        let w4 = w + h * a3;
        let z2q = z2 * q;
        let z4 = z2q * exp_small(c4 * a2);
        let a4 = self.acc_dahl(t, z4, w4);
        let th1 = th + h6 * (w + 2.0 * (w2 + w3) + w4);
        let w1 = w + h6 * (a0 + 2.0 * (a2 + a3) + a4);
        let next = DahlTrack {
            z: z2q * exp_small(c1 * (a0 + a2 + a3)),
            q: q * exp_small(cq * (a0 + 2.0 * (a2 + a3) + a4)),
            c: t.c,
        };
        (th1, w1, next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Branch, FrictionModel, Params};

    /// The polynomials against `f64::exp` over their whole range (a dense grid and its ends):
    /// the remainders are below a tenth of an ulp, so what is left is rounding, measured at 1.5
    /// ulp at most; 2 ulp is the bound. A term up to x^5 wrong by 1 %, or the x^6 term
    /// missing, fails it; the x^7 term (a quarter of an ulp at 2^-6) is beyond its resolution.
    #[test]
    fn exp_small_is_exp_to_rounding() {
        let n = 200_000;
        for k in -n..=n {
            let x = EXP_SMALL_DEG7 * k as f64 / n as f64;
            let want = x.exp();
            let got = exp_small(x);
            assert!(
                (got - want).abs() <= 2.0 * f64::EPSILON * want,
                "x = {x:e}: {got} vs {want}"
            );
        }
        assert_eq!(exp_small(0.0), 1.0);
        assert_eq!(exp_small(0.5), 0.5f64.exp());
    }

    /// The carried-exponential step equals the direct RK4 step to rounding wherever the plant
    /// takes it (moving along an unsaturated Dahl branch, no reversal in the step): near the
    /// branch start, in mid-branch and into saturation, at speeds from creeping to fast, both
    /// directions, currents below and above the Coulomb level. The bound, 1e-13 of the step's
    /// change of angle and speed (plus 1e-13 of their size, for the rounding of the sums), is
    /// far below a modelling difference: a 1e-6 relative change of the Dahl coefficient moves
    /// these steps by > 1e-9 of their change.
    #[test]
    fn rk4_dahl_is_rk4() {
        let p = Params::default();
        let h = p.max_substep;
        let mut checked = 0;
        for (th_rev, t_f_rev, dir) in [(0.0, 0.0, 1.0), (0.3, 3.2, -1.0), (-1.1, -2.0, 1.0)] {
            let law = p.law(Branch {
                th_rev,
                t_f_rev,
                dir,
            });
            assert_eq!(law.model, FrictionModel::Dahl);
            for i in [-9.0, -4.0, 0.0, 2.0, 5.0, 9.0] {
                let rhs = Rhs::new(p.k_t * i, p.d, 1.0 / p.j, law);
                for travel in [0.0, 1e-9, 1e-5, 1e-3, 2e-2] {
                    for speed in [0.0, 1e-4, 1e-2, 0.5, 4.0] {
                        let (th, w) = (th_rev + dir * travel, dir * speed);
                        let a0 = rhs.acc_with(law.torque(th), w);
                        let direct = rhs.rk4(th, w, a0, h);
                        // Where the plant takes the carried step: moving along the branch,
                        // before saturation; a step that reverses is located with direct
                        // steps (only the sign of its end speed is used).
                        if speed == 0.0 || !rhs.dahl_unsaturated(th) || dir * direct.1 < 0.0 {
                            continue;
                        }
                        let track = rhs.dahl_track(th, w, h);
                        let a0_dahl = rhs.acc_dahl(&track, track.z, w);
                        let (th1, w1, next) = rhs.rk4_dahl(th, w, a0_dahl, &track);
                        let tol = |x0: f64, x1: f64| 1e-13 * ((x1 - x0).abs() + x1.abs());
                        assert!(
                            (th1 - direct.0).abs() <= tol(th, direct.0),
                            "th: {th1} vs {direct:?} (i {i}, travel {travel}, speed {speed})"
                        );
                        assert!(
                            (w1 - direct.1).abs() <= tol(w, direct.1),
                            "w: {w1} vs {direct:?} (i {i}, travel {travel}, speed {speed})"
                        );
                        // The carried track is the one computed afresh at the end.
                        let fresh = rhs.dahl_track(th1, w1, h);
                        if rhs.dahl_unsaturated(th1) && dir * (th1 - th_rev) > 0.0 {
                            assert!((next.z - fresh.z).abs() <= 1e-13 * fresh.z);
                        }
                        assert!((next.q - fresh.q).abs() <= 1e-13 * fresh.q);
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 100, "{checked} cases");
    }
}

//! The stage: parameters, state and the integrator.

mod generic;

use crate::friction::{Branch, BranchLaw, FrictionModel};
use crate::noise::CurrentNoise;
use crate::params::{ParamError, Params};
use crate::rk4::{DahlTrack, Rhs};

/// Rejected [`Plant::advance`] call.
#[derive(Debug, Clone, PartialEq)]
pub struct StepError(pub String);

/// Number of f64 in [`State::to_array`].
pub const STATE_LEN: usize = 9;

/// Largest noise word position a state may hold (f64 integers are exact below 2^53).
const MAX_NOISE_POS: f64 = 9_007_199_254_740_992.0;

/// Complete plant state: plain data that can be copied, saved and restored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Time \[s\].
    pub t: f64,
    /// Table-side screw angle \[rad\] (the motor angle too when the drive train is rigid).
    pub th: f64,
    /// Table-side screw speed [rad/s].
    pub w: f64,
    /// Friction branch (of the table angle).
    pub branch: Branch,
    /// Motor angle \[rad\] (equal to `th` when rigid).
    pub th_m: f64,
    /// Motor speed [rad/s] (equal to `w` when rigid).
    pub w_m: f64,
    /// Position of the current-noise generator in its stream (32-bit words drawn so far).
    pub noise_pos: f64,
}

/// The stage: its parameters, its state and the integrator that advances it from one
/// communication point to the next ([`Plant::advance`]).
#[derive(Clone, Debug)]
pub struct Plant {
    params: Params,
    state: State,
    /// The law of `state.branch`, kept with the state (a pure function of the parameters and the
    /// branch, so keeping it changes no result; it saves a `ln` and three divisions a step).
    law: BranchLaw,
    /// The sub-step split of the last step size: (h, number of sub-steps, sub-step).
    split: (f64, f64, f64),
    /// 1 / J.
    inv_j: f64,
    /// The current-noise generator, at `state.noise_pos` (boxed: 300 bytes the rigid hot path
    /// need not carry around).
    noise: Box<CurrentNoise>,
    /// Whether `advance` takes the generic path (flexible drive train or ripple).
    generic: bool,
}

/// Most events (reversals, saturations) located inside one sub-step; the rest of the sub-step is
/// integrated without event location, so chattering near rest cannot hang `advance`.
pub(crate) const MAX_EVENTS_PER_SUBSTEP: usize = 8;
/// Most sub-steps in one `advance` (guards against h / max_substep overflowing).
const MAX_SUBSTEPS: f64 = 1e9;

impl State {
    /// The initial state of every trial: t = 0, everything at rest at 0, T_f = 0, no branch
    /// yet, the noise at the start of its stream.
    pub fn initial() -> Self {
        State {
            t: 0.0,
            th: 0.0,
            w: 0.0,
            branch: Branch::REST,
            th_m: 0.0,
            w_m: 0.0,
            noise_pos: 0.0,
        }
    }
    /// `[t, th, w, th_rev, t_f_rev, dir, th_m, w_m, noise_pos]`.
    pub fn to_array(&self) -> [f64; STATE_LEN] {
        let b = &self.branch;
        [
            self.t,
            self.th,
            self.w,
            b.th_rev,
            b.t_f_rev,
            b.dir,
            self.th_m,
            self.w_m,
            self.noise_pos,
        ]
    }
    /// Inverse of [`State::to_array`]; rejects non-finite values, a direction not in
    /// {-1, 0, 1} and a noise position that is not an integer in [0, 2^53].
    pub fn from_array(a: &[f64; STATE_LEN]) -> Result<Self, ParamError> {
        if let Some(k) = a.iter().position(|v| !v.is_finite()) {
            return Err(ParamError(format!(
                "state element {k} is not finite: {}",
                a[k]
            )));
        }
        if ![-1.0, 0.0, 1.0].contains(&a[5]) {
            return Err(ParamError(format!(
                "branch direction must be -1, 0 or 1, got {}",
                a[5]
            )));
        }
        let pos = a[8];
        if !((0.0..=MAX_NOISE_POS).contains(&pos) && pos.fract() == 0.0) {
            return Err(ParamError(format!(
                "noise position must be an integer in [0, 2^53], got {pos}"
            )));
        }
        Ok(State {
            t: a[0],
            th: a[1],
            w: a[2],
            branch: Branch {
                th_rev: a[3],
                t_f_rev: a[4],
                dir: a[5],
            },
            th_m: a[6],
            w_m: a[7],
            noise_pos: pos,
        })
    }
}

pub(crate) fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Illinois (modified regula falsi) on `g` over `(0, tb]` with `g(0) = g0 > 0 >= gb = g(tb)`.
/// Returns the right bracket end (where `g <= 0`, i.e. just at or past the event) and the state
/// there, so the event is never found again at the start of the next piece.
pub(crate) fn locate<X: Copy>(
    mut g: impl FnMut(f64) -> (f64, X),
    g0: f64,
    tb: f64,
    gb: f64,
    end: X,
) -> (f64, X) {
    let (mut a, mut fa, mut b, mut fb, mut xb) = (0.0, g0, tb, gb, end);
    let mut side = 0;
    for _ in 0..60 {
        if fb == 0.0 || b - a <= 1e-12 * tb {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let (fc, xc) = g(c);
        if fc > 0.0 {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            xb = xc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    (b, xb)
}

impl Plant {
    /// A plant at [`State::initial`].
    pub fn new(params: Params) -> Result<Self, ParamError> {
        Self::with_state(params, State::initial())
    }
    /// A plant at a given state.
    pub fn with_state(params: Params, state: State) -> Result<Self, ParamError> {
        params.validate()?;
        let mut noise = Box::new(CurrentNoise::new(params.noise_seed));
        noise.seek(state.noise_pos);
        Ok(Plant {
            params,
            state,
            law: params.law(state.branch),
            split: (f64::NAN, 0.0, 0.0),
            inv_j: 1.0 / params.j,
            noise,
            generic: params.needs_generic_path(),
        })
    }
    /// The parameters the plant was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }
    /// Continues from `state` (the noise generator seeks to its word position).
    pub fn set_state(&mut self, state: State) {
        self.state = state;
        self.law = self.params.law(state.branch);
        self.noise.seek(state.noise_pos);
    }
    /// Draws the current noise from stream `stream` of `noise_seed` from now on (0 at
    /// construction; the state's word position is kept). Not part of [`State`]: an input.
    pub fn set_noise_stream(&mut self, stream: u64) {
        self.noise.set_stream(stream);
    }
    /// The noise stream drawn from.
    pub fn noise_stream(&self) -> u64 {
        self.noise.stream()
    }
    /// Back to [`State::initial`].
    pub fn reset(&mut self) {
        self.set_state(State::initial());
    }
    /// Advances from `t` to exactly `t + h` with current `i` \[A\] and external torque `t_ext`
    /// [N m] held constant. Errors on non-finite or non-positive `h` or non-finite inputs, and
    /// leaves the state untouched then.
    ///
    /// With `noise_std > 0` one noise sample is drawn per call and added to `i` for the whole
    /// step (the drive's current is held over the communication step, and so is its error).
    pub fn advance(&mut self, i: f64, t_ext: f64, h: f64) -> Result<(), StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError(format!(
                "step size must be finite and > 0, got {h}"
            )));
        }
        if !i.is_finite() || !t_ext.is_finite() {
            return Err(StepError(format!(
                "inputs must be finite, got i = {i}, T_ext = {t_ext}"
            )));
        }
        let (n, hs) = if h == self.split.0 {
            (self.split.1, self.split.2)
        } else {
            // Equal sub-steps of at most max_substep; the 1e-9 slack keeps rounding of the ratio from adding one.
            let n = (h / self.params.max_substep - 1e-9).ceil().max(1.0);
            if n > MAX_SUBSTEPS {
                return Err(StepError(format!(
                    "step {h} s needs {n} sub-steps (max {MAX_SUBSTEPS})"
                )));
            }
            self.split = (h, n, h / n);
            (n, h / n)
        };
        // (The noise position is read only when noise is drawn: u128 -> f64 is not free.)
        let (i, noise_pos) = if self.params.noise_std > 0.0 {
            let i = i + self.params.noise_std * self.noise.draw();
            (i, self.noise.pos())
        } else {
            (i, self.state.noise_pos)
        };
        let result = if self.generic {
            self.advance_generic(i, t_ext, h, n, hs, noise_pos)
        } else {
            self.advance_rigid(i, t_ext, h, n, hs, noise_pos)
        };
        if result.is_err() {
            self.rewind_noise();
        }
        result
    }

    /// The generic path: a flexible drive train and/or a Coulomb ripple (`generic.rs`). Kept
    /// out of line so that the rigid path compiles as before.
    #[inline(never)]
    fn advance_generic(
        &mut self,
        i: f64,
        t_ext: f64,
        h: f64,
        n: f64,
        hs: f64,
        noise_pos: f64,
    ) -> Result<(), StepError> {
        let (state, law) =
            generic::advance(&self.params, &self.state, self.law, i, t_ext, n as u64, hs)?;
        let t = self.state.t + h;
        if !t.is_finite() {
            return Err(StepError(format!("time diverged (t = {t})")));
        }
        self.state = State {
            t,
            noise_pos,
            ..state
        };
        self.law = law;
        Ok(())
    }

    /// Puts the noise generator back where the state says (after a rejected step).
    #[cold]
    #[inline(never)]
    fn rewind_noise(&mut self) {
        self.noise.seek(self.state.noise_pos);
    }

    /// The ideal rigid stage (the default, and the hot path).
    #[inline(always)]
    fn advance_rigid(
        &mut self,
        i: f64,
        t_ext: f64,
        h: f64,
        n: f64,
        hs: f64,
        noise_pos: f64,
    ) -> Result<(), StepError> {
        let p = &self.params;
        let mut rhs = Rhs::new(p.k_t * i - t_ext, p.d, self.inv_j, self.law);
        let (mut th, mut w) = (self.state.th, self.state.w);
        // Computed afresh in every step, so that a step depends on the state alone.
        let mut track = None;
        for _ in 0..n as u64 {
            (th, w) = self.substep(&mut rhs, th, w, hs, &mut track);
        }
        let t = self.state.t + h;
        if !(th.is_finite() && w.is_finite() && t.is_finite()) {
            return Err(StepError(format!(
                "integration diverged (th = {th}, w = {w}, t = {t})"
            )));
        }
        self.state = State {
            t,
            th,
            w,
            branch: rhs.law.b,
            th_m: th,
            w_m: w,
            noise_pos,
        };
        self.law = rhs.law;
        Ok(())
    }

    /// Integrates one sub-step of size `hs`, locating reversals (and the approx saturation kink).
    /// `track` is the Dahl exponential at `(th, w)` when the last sub-step carried it
    /// ([`Rhs::rk4_dahl`]), and is left as the next sub-step's.
    fn substep(
        &self,
        rhs: &mut Rhs,
        mut th: f64,
        mut w: f64,
        hs: f64,
        track: &mut Option<DahlTrack>,
    ) -> (f64, f64) {
        let model = self.params.effective_friction();
        let mut rem = hs;
        let mut events = 0;
        loop {
            let a0;
            let mut carried = None;
            if model == FrictionModel::None {
                a0 = rhs.acc(th, w);
            } else {
                let b = rhs.law.b;
                if w * b.dir > 0.0 && rhs.dahl_unsaturated(th) && rem == hs {
                    // A whole sub-step along a Dahl branch before saturation: carry the
                    // exponential.
                    let t = track.unwrap_or_else(|| rhs.dahl_track(th, w, hs));
                    a0 = rhs.acc_dahl(&t, t.z, w);
                    carried = Some(t);
                } else {
                    *track = None;
                    let tf = rhs.law.torque(th);
                    if w == 0.0 {
                        // At rest: the net torque decides whether and where motion starts.
                        let s = sign(rhs.u - tf);
                        if s == 0.0 {
                            return (th, w); // equilibrium: nothing moves for the rest of the sub-step
                        }
                        if s != b.dir {
                            rhs.law = self.params.law(Branch {
                                th_rev: th,
                                t_f_rev: tf,
                                dir: s,
                            });
                        }
                    } else if w * b.dir <= 0.0 {
                        // Moving without a matching branch (restored state or event cap hit).
                        rhs.law = self.params.law(Branch {
                            th_rev: th,
                            t_f_rev: tf,
                            dir: sign(w),
                        });
                    }
                    // T_f is continuous across a branch start, so `tf` holds on the new branch too.
                    a0 = rhs.acc_with(tf, w);
                }
            }
            let (th0, w0) = (th, w);
            let (mut th1, mut w1) = match carried {
                Some(t) => {
                    let (th1, w1, next) = rhs.rk4_dahl(th0, w0, a0, &t);
                    *track = Some(next);
                    (th1, w1)
                }
                None => rhs.rk4(th0, w0, a0, rem),
            };
            if model == FrictionModel::None || events >= MAX_EVENTS_PER_SUBSTEP {
                return (th1, w1);
            }
            let law = rhs.law;
            let s = law.b.dir;
            let kink = |th1: f64| {
                model == FrictionModel::Approx && !law.saturated(th0) && law.saturated(th1)
            };
            let reverses = s * w1 < 0.0;
            if !reverses && !kink(th1) {
                // No event in the rest of the sub-step (the common case, kept free of selects).
                return (th1, w1);
            }
            // The rest of the sub-step starts at the event, with the direct steps.
            *track = None;
            let mut tau = rem;
            let mut reversal = false;
            if reverses {
                // g = s w(tau) (or s w(tau)/tau when starting at rest, whose limit at 0 is s a0 > 0).
                let at_rest = w0 == 0.0;
                let g = |t: f64| {
                    let x = rhs.rk4(th0, w0, a0, t);
                    (if at_rest { s * x.1 / t } else { s * x.1 }, x)
                };
                let g0 = if at_rest { s * a0 } else { s * w0 };
                let gb = if at_rest { s * w1 / rem } else { s * w1 };
                (tau, (th1, w1)) = locate(g, g0, rem, gb, (th1, w1));
                reversal = true;
            }
            if kink(th1) {
                let g = |t: f64| {
                    let x = rhs.rk4(th0, w0, a0, t);
                    (s * (law.th_sat - x.0), x)
                };
                let (g0, gb) = (s * (law.th_sat - th0), s * (law.th_sat - th1));
                (tau, (th1, w1)) = locate(g, g0, tau, gb, (th1, w1));
                reversal = false;
            }
            (th, w) = (th1, if reversal { 0.0 } else { w1 });
            if tau >= rem {
                return (th, w);
            }
            rem -= tau;
            events += 1;
        }
    }

    /// Stage position as the encoder reads it \[m\]: `x_true` rounded to a multiple of `q_enc`
    /// (`q round(x/q)`; `x_true` itself when `q_enc = 0`).
    pub fn x(&self) -> f64 {
        let x = self.x_true();
        let q = self.params.q_enc;
        if q > 0.0 {
            q * (x / q).round()
        } else {
            x
        }
    }
    /// True stage position x = R th \[m\] (table side), unquantised.
    pub fn x_true(&self) -> f64 {
        self.params.r * self.state.th
    }
    /// Stage speed v = R w [m/s].
    pub fn v(&self) -> f64 {
        self.params.r * self.state.w
    }
    /// Friction torque T_f [N m] at the current state.
    pub fn friction_torque(&self) -> f64 {
        let tf = self.law.torque(self.state.th);
        if self.params.ripple_amplitude != 0.0 {
            tf * generic::Ripple::of(&self.params).factor(self.state.th)
        } else {
            tf
        }
    }
}

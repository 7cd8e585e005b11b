//! Control design (docs/protocol.md sections 2 and 3): nominal model P_n(z) (ZOH), the pole-placement
//! PID C(z) (Tustin), the process sensitivity S_n P_n(z), its ZPETC inverse L (Tomizuka 1987),
//! the zero-phase Q filter, the convergence figure of eq. (12), and the finite-trial realisations
//! of S_n P_n, L and Q (docs/protocol.md section 4).

pub mod filters;
pub mod measured;
pub mod poly;
pub mod state_space;
#[cfg(test)]
mod tests;
pub mod tf;

use std::f64::consts::PI;
use std::fmt::Write as _;

use nalgebra::{Complex, DMatrix, DVector};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use filters::ControllerState;
pub use measured::{measured_warning, MeasuredConvergence};
pub use poly::Poly;
pub use tf::{ContinuousTf, DiscreteTf};

/// A zero of S_n P_n within this distance of z = 1 is the integrator's zero (cancelled).
pub const UNIT_ZERO_TOL: f64 = 1e-9;

/// Nominal plant `P_n(s) = R K_T / (J s^2 + D s)` from current \[A\] to position \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct NominalPlant {
    /// Inertia J [kg m^2].
    #[serde(rename = "J", alias = "j")]
    pub j: f64,
    /// Viscous friction D [N m s/rad].
    #[serde(rename = "D", alias = "d")]
    pub d: f64,
    /// Torque constant K_T [N m/A].
    #[serde(rename = "K_T", alias = "k_t")]
    pub k_t: f64,
    /// Lead R [m/rad].
    #[serde(rename = "R", alias = "r")]
    pub r: f64,
}

/// The plant's own defaults (no modelling error, as in the paper's simulations).
impl Default for NominalPlant {
    fn default() -> Self {
        let p = ballscrew_model::Params::default();
        Self {
            j: p.j,
            d: p.d,
            k_t: p.k_t,
            r: p.r,
        }
    }
}

impl NominalPlant {
    /// P_n(s) = R K_T / (J s^2 + D s), from the current \[A\] to the position \[m\].
    pub fn continuous_tf(&self) -> ContinuousTf {
        ContinuousTf::new(
            Poly::constant(self.r * self.k_t),
            Poly::new(vec![0.0, self.d, self.j]),
        )
    }

    /// The nominal [J/(R K_T), D/(R K_T)] [A s^2/m, A s/m] (the first two of theta, eq. 19).
    pub fn theta(&self) -> [f64; 2] {
        let [j, d, _] = crate::truth::theta(self.j, self.d, self.k_t, self.r, 0.0);
        [j, d]
    }

    /// State space (th, w) -> x = R th: `(A, B, c)`.
    pub fn state_space(&self) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -self.d / self.j]);
        let b = DVector::from_vec(vec![0.0, self.k_t / self.j]);
        let c = DVector::from_vec(vec![self.r, 0.0]);
        (a, b, c)
    }
}

/// Design settings (defaults: docs/protocol.md sections 2-3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DesignSettings {
    /// Sample time Ts \[s\].
    pub ts: f64,
    /// Closed-loop bandwidth \[Hz\]: all four continuous closed-loop poles at -2 pi bandwidth_hz.
    pub bandwidth_hz: f64,
    /// Order N_Q of Q(z) = ((z + 2 + z^-1)/4)^N_Q (2 N_Q + 1 taps).
    pub n_q: usize,
    /// Zeros of S_n P_n with |z| < cancel_radius (and the one at z = 1) are cancelled by L.
    pub cancel_radius: f64,
    /// Number of frequencies of the eq. (12) grid: f_k = k/grid_points * Nyquist, k = 1..=grid_points.
    pub grid_points: usize,
}

impl Default for DesignSettings {
    fn default() -> Self {
        Self {
            ts: 1e-3,
            bandwidth_hz: 30.0,
            n_q: 16,
            cancel_radius: 0.9,
            grid_points: 20_000,
        }
    }
}

/// Why the controller or the learning filters cannot be designed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A parameter of the nominal model or a design setting outside its range.
    #[error("invalid design input: {name} must be {range}, got {value}")]
    OutOfRange {
        /// The parameter or setting, as the configuration names it.
        name: &'static str,
        /// The range it must lie in.
        range: &'static str,
        /// The value given.
        value: f64,
    },
    /// The bandwidth is too low for the pole-placement PID (4 w J - D).
    #[error(
        "the pole-placement PID needs 4 w J - D > 0 (tau = J/(4 w J - D) > 0), got 4 w J - D = {0:.6e}: \
         raise the bandwidth"
    )]
    TauNotPositive(f64),
    /// The discrete closed loop is unstable (its largest pole modulus).
    #[error("the discrete closed loop is unstable: largest pole modulus {0:.6}")]
    UnstableClosedLoop(f64),
    /// S_n P_n cannot be inverted by zero-phase error tracking (why).
    #[error("S_n P_n has no zero-phase-compensable structure: {0}")]
    Zpetc(String),
}

/// The feedback controller `C(s) = (b2 s^2 + b1 s + b0) / (s (tau s + 1))` and its Tustin C(z).
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// Closed-loop pole frequency w = 2 pi bandwidth [rad/s].
    pub w: f64,
    /// Derivative filter time constant \[s\].
    pub tau: f64,
    /// Coefficient of s^2 of the numerator.
    pub b2: f64,
    /// Coefficient of s of the numerator.
    pub b1: f64,
    /// Constant of the numerator.
    pub b0: f64,
    /// C(s).
    pub continuous: ContinuousTf,
    /// Tustin at Ts, monic denominator.
    pub discrete: DiscreteTf,
}

/// A zero of S_n P_n and how L handles it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpZero {
    /// The zero.
    pub z: Complex<f64>,
    /// true: cancelled by L; false: zero-phase compensated.
    pub cancelled: bool,
}

/// ZPETC of `S_n P_n = K B_a(z) B_u(z) / A(z)` (B_a, B_u monic, A monic):
/// `L(z) = A(z) B_u(z^-1) / (K B_u(1)^2 B_a(z))`, so `S_n P_n L = B_u(z) B_u(z^-1) / B_u(1)^2`
/// (zero phase, unit DC gain). Realised as
/// `L = z^advance * (sum_i fir[i] z^-i) / prod_sections (1 + a1 z^-1 + a2 z^-2)`,
/// advance = deg A - deg B_a = d + deg B_u (d: relative degree of S_n P_n).
#[derive(Debug, Clone, PartialEq)]
pub struct Zpetc {
    /// Leading coefficient K of the numerator of S_n P_n.
    pub gain: f64,
    /// Cancelled zeros (|z| < cancel_radius, and z = 1 snapped to exactly 1).
    pub cancelled: Vec<Complex<f64>>,
    /// Zero-phase-compensated zeros.
    pub uncancelled: Vec<Complex<f64>>,
    /// Monic B_a(z).
    pub ba: Poly,
    /// Monic B_u(z).
    pub bu: Poly,
    /// B_u(1).
    pub bu_at_1: f64,
    /// Relative degree d of S_n P_n.
    pub d: usize,
    /// Non-causal advance of L.
    pub advance: usize,
    /// Causal FIR part `A^(z^-1) B_u(z^-1) / (K B_u(1)^2)`, coefficients of z^-i.
    pub fir: Vec<f64>,
    /// Causal IIR part `1/B_a^(z^-1)` as first/second-order sections `[a1, a2]`:
    /// `1/(1 + a1 z^-1 + a2 z^-2)`; the integrator is `[-1, 0]`.
    pub sections: Vec<[f64; 2]>,
    /// L as one (improper) rational function of z.
    pub tf: DiscreteTf,
}

/// The complete design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The nominal model it is designed on.
    pub plant: NominalPlant,
    /// Its settings.
    pub settings: DesignSettings,
    /// P_n(z), ZOH at Ts (monic denominator).
    pub pn: DiscreteTf,
    /// The feedback controller C.
    pub controller: Controller,
    /// S_n P_n(z) = P_n / (1 + C P_n) from (f - d) to x (monic denominator).
    pub sp: DiscreteTf,
    /// Zeros of S_n P_n, with their treatment.
    pub sp_zeros: Vec<SpZero>,
    /// Poles of S_n P_n (= closed-loop poles).
    pub sp_poles: Vec<Complex<f64>>,
    /// The learning filter L (zero-phase inverse of S_n P_n).
    pub zpetc: Zpetc,
    /// Q taps h[-N_Q..=N_Q] (symmetric, sum 1).
    pub q_taps: Vec<f64>,
    /// max over the grid of |Q (1 - S_n P_n L)| (eq. 12).
    pub max_gain: f64,
    /// Frequency \[Hz\] where it is attained.
    pub max_gain_freq_hz: f64,
}

fn check(ok: bool, name: &'static str, range: &'static str, value: f64) -> Result<(), DesignError> {
    if ok {
        Ok(())
    } else {
        Err(DesignError::OutOfRange { name, range, value })
    }
}

impl Design {
    /// The controller, S_n P_n, L and Q for `plant` with `settings`, and eq. (12) on its grid.
    pub fn new(plant: &NominalPlant, settings: &DesignSettings) -> Result<Self, DesignError> {
        let p = *plant;
        let s = settings.clone();
        let pos = |x: f64| x.is_finite() && x > 0.0;
        check(pos(p.j), "J", "> 0", p.j)?;
        check(p.d.is_finite() && p.d >= 0.0, "D", ">= 0", p.d)?;
        check(pos(p.k_t), "K_T", "> 0", p.k_t)?;
        check(pos(p.r), "R", "> 0", p.r)?;
        check(pos(s.ts), "ts", "> 0", s.ts)?;
        check(pos(s.bandwidth_hz), "bandwidth_hz", "> 0", s.bandwidth_hz)?;
        let radius_ok = pos(s.cancel_radius) && s.cancel_radius <= 1.0;
        check(radius_ok, "cancel_radius", "in (0, 1]", s.cancel_radius)?;
        check(
            s.grid_points >= 2,
            "grid_points",
            ">= 2",
            s.grid_points as f64,
        )?;
        check(s.n_q <= 500, "n_q", "<= 500", s.n_q as f64)?;

        // Nominal model, ZOH.
        let (a, b, c) = p.state_space();
        let pn = tf::zoh(&a, &b, &c, s.ts);

        // Controller by pole placement, Tustin.
        let w = 2.0 * PI * s.bandwidth_hz;
        let g = 4.0 * w * p.j - p.d;
        if g.is_nan() || g <= 0.0 {
            return Err(DesignError::TauNotPositive(g));
        }
        let tau = p.j / g;
        let rk = p.r * p.k_t;
        let b2 = (6.0 * w * w * p.j * tau - p.d) / rk;
        let b1 = 4.0 * w.powi(3) * p.j * tau / rk;
        let b0 = w.powi(4) * p.j * tau / rk;
        let c_cont = ContinuousTf::new(Poly::new(vec![b0, b1, b2]), Poly::new(vec![0.0, 1.0, tau]));
        let c_disc = c_cont.tustin(s.ts);
        let controller = Controller {
            w,
            tau,
            b2,
            b1,
            b0,
            continuous: c_cont,
            discrete: c_disc.clone(),
        };

        // S_n P_n = Bp Ac / (Ap Ac + Bp Bc).
        let sp = DiscreteTf::new(
            &pn.num * &c_disc.den,
            &(&pn.den * &c_disc.den) + &(&pn.num * &c_disc.num),
            s.ts,
        )
        .normalized();
        let sp_poles = sp.poles();
        let rho = sp_poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
        if !rho.is_finite() || rho >= 1.0 || sp_poles.iter().any(|z| !z.norm().is_finite()) {
            return Err(DesignError::UnstableClosedLoop(rho));
        }

        // Zeros and ZPETC.
        let raw_zeros = sp.zeros();
        let mut sp_zeros = Vec::with_capacity(raw_zeros.len());
        let mut cancelled = Vec::new();
        let mut uncancelled = Vec::new();
        for z in raw_zeros {
            if (z - Complex::new(1.0, 0.0)).norm() <= UNIT_ZERO_TOL {
                let one = Complex::new(1.0, 0.0);
                cancelled.push(one);
                sp_zeros.push(SpZero {
                    z: one,
                    cancelled: true,
                });
            } else if z.norm() < s.cancel_radius {
                cancelled.push(z);
                sp_zeros.push(SpZero { z, cancelled: true });
            } else {
                uncancelled.push(z);
                sp_zeros.push(SpZero {
                    z,
                    cancelled: false,
                });
            }
        }
        let zpetc = Self::zpetc(&sp, cancelled, uncancelled)?;

        // Q.
        let q_taps = q_taps(s.n_q);

        let mut d = Self {
            plant: p,
            settings: s,
            pn,
            controller,
            sp,
            sp_zeros,
            sp_poles,
            zpetc,
            q_taps,
            max_gain: 0.0,
            max_gain_freq_hz: 0.0,
        };
        let (mut best, mut best_f) = (0.0, 0.0);
        for (f, _, gq) in d.gain_curves() {
            if !gq.is_finite() {
                return Err(DesignError::Zpetc(format!(
                    "|Q(1 - S_n P_n L)| is not finite at {f} Hz"
                )));
            }
            if gq > best {
                best = gq;
                best_f = f;
            }
        }
        d.max_gain = best;
        d.max_gain_freq_hz = best_f;
        Ok(d)
    }

    fn zpetc(
        sp: &DiscreteTf,
        cancelled: Vec<Complex<f64>>,
        uncancelled: Vec<Complex<f64>>,
    ) -> Result<Zpetc, DesignError> {
        let gain = sp.num.lead();
        let ba = Poly::from_roots(&cancelled);
        let bu = Poly::from_roots(&uncancelled);
        let bu_at_1 = bu.eval(1.0);
        if !bu_at_1.is_finite() || bu_at_1 == 0.0 || !gain.is_finite() || gain == 0.0 {
            return Err(DesignError::Zpetc(format!(
                "B_u(1) = {bu_at_1}, numerator gain {gain}"
            )));
        }
        let n = sp.den.degree();
        let na = ba.degree();
        let nu = bu.degree();
        if na + nu != sp.num.degree() || n < na {
            return Err(DesignError::Zpetc(format!(
                "zero bookkeeping: deg B_a {na} + deg B_u {nu} != deg B {}",
                sp.num.degree()
            )));
        }
        let d = n - sp.num.degree();
        let advance = n - na;
        let k = 1.0 / (gain * bu_at_1 * bu_at_1);
        // A^(z^-1): coefficient of z^-i is a_{n-i}; B_u(z^-1): coefficient of z^-i is bu_i.
        let fir_poly = (&sp.den.reversed() * &bu).scale(k);
        let mut fir = fir_poly.coeffs().to_vec();
        fir.resize(n + nu + 1, 0.0);
        let mut sections = Vec::new();
        for z in &cancelled {
            if z.im == 0.0 {
                sections.push([-z.re, 0.0]);
            } else if z.im > 0.0 {
                sections.push([-2.0 * z.re, z.norm_sqr()]);
            }
        }
        // L(z) = A(z) z^nu B_u(z^-1) / (K B_u(1)^2 z^nu B_a(z)).
        let tf = DiscreteTf::new(
            &sp.den * &bu.reversed(),
            (&Poly::monomial(nu) * &ba).scale(gain * bu_at_1 * bu_at_1),
            sp.ts,
        );
        Ok(Zpetc {
            gain,
            cancelled,
            uncancelled,
            ba,
            bu,
            bu_at_1,
            d,
            advance,
            fir,
            sections,
            tf,
        })
    }

    /// Frequency response of S_n P_n at `w` [rad/sample]: numerator in factored form
    /// `K prod (e^{jw} - z_i)` over the classified zeros (the integrator's zero, snapped to 1,
    /// evaluated without cancellation), denominator in coefficient form. Near DC this is more
    /// accurate than `sp.freq_response` (whose numerator coefficients carry the zero at 1 only to
    /// round-off, ~eps/w relative).
    pub fn sp_freq_response(&self, w: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, w);
        let num = self
            .sp_zeros
            .iter()
            .fold(Complex::new(self.zpetc.gain, 0.0), |acc, zi| {
                acc * if zi.z == Complex::new(1.0, 0.0) {
                    expj_minus_one(w)
                } else {
                    z - zi.z
                }
            });
        num / self.sp.den.eval_c(z)
    }

    /// Frequency response of L at `w` [rad/sample], from its realised pieces (advance, FIR,
    /// IIR sections; the integrator section 1/(1 - z^-1) evaluated without cancellation).
    pub fn l_freq_response(&self, w: f64) -> Complex<f64> {
        let zi = Complex::from_polar(1.0, -w);
        let fir = self
            .zpetc
            .fir
            .iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &f| acc * zi + f);
        let den = self
            .zpetc
            .sections
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, s| {
                acc * if *s == [-1.0, 0.0] {
                    // 1 - e^{-jw} = -(e^{-jw} - 1)
                    -expj_minus_one(-w)
                } else {
                    Complex::new(1.0, 0.0) + zi * s[0] + zi * zi * s[1]
                }
            });
        Complex::from_polar(1.0, w * self.zpetc.advance as f64) * fir / den
    }

    /// Q(e^{jw}) = cos(w/2)^(2 N_Q).
    pub fn q_freq_response(&self, w: f64) -> f64 {
        (0.5 * (1.0 + w.cos())).powi(self.settings.n_q as i32)
    }

    /// The eq. (12) grid: `(f [Hz], |1 - S_n P_n L|, |Q (1 - S_n P_n L)|)` at
    /// f_k = k/grid_points * Nyquist, k = 1..=grid_points (at DC, 1 - S_n P_n L = 0 by construction).
    pub fn gain_curves(&self) -> Vec<(f64, f64, f64)> {
        let m = self.settings.grid_points;
        let nyq = 0.5 / self.settings.ts;
        (1..=m)
            .map(|k| {
                let w = PI * k as f64 / m as f64;
                let spl = self.sp_freq_response(w) * self.l_freq_response(w);
                let e = (Complex::new(1.0, 0.0) - spl).norm();
                (
                    nyq * k as f64 / m as f64,
                    e,
                    self.q_freq_response(w).abs() * e,
                )
            })
            .collect()
    }

    /// Eq. (12) < 1.
    pub fn converges(&self) -> bool {
        self.max_gain < 1.0
    }

    /// A fresh (zeroed) controller C(z) runner.
    pub fn controller_state(&self) -> ControllerState {
        ControllerState::new(&self.controller.discrete)
    }

    /// S_n P_n applied to a trial (causal, zero initial state).
    pub fn apply_sp(&self, u: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; u.len()];
        self.apply_sp_into(u, &mut out);
        out
    }

    /// [`Design::apply_sp`] into `out` (as long as `u`).
    pub fn apply_sp_into(&self, u: &[f64], out: &mut [f64]) {
        ControllerState::new(&self.sp).run_into(u, out);
    }

    /// L applied to a trial (non-causal; zero outside the trial, outputs outside dropped).
    pub fn apply_l(&self, u: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; u.len()];
        self.apply_l_into(u, &mut out);
        out
    }

    /// [`Design::apply_l`] into `out` (as long as `u`).
    pub fn apply_l_into(&self, u: &[f64], out: &mut [f64]) {
        let z = &self.zpetc;
        filters::advanced_iir_fir_into(z.advance, &z.fir, &z.sections, u, out);
    }

    /// Q applied to a trial (zero-phase FIR, zero outside the trial).
    pub fn apply_q(&self, u: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; u.len()];
        self.apply_q_into(u, &mut out);
        out
    }

    /// [`Design::apply_q`] into `out` (as long as `u`).
    pub fn apply_q_into(&self, u: &[f64], out: &mut [f64]) {
        filters::symmetric_fir_into(&self.q_taps[self.settings.n_q..], u, out);
    }

    /// `Q(f + L e)` (the learning step of eq. 8) in one pass over the trial, bitwise equal to
    /// `apply_q(f + apply_l(e))`.
    pub fn q_of_f_plus_l_e(&self, f: &[f64], e: &[f64]) -> Vec<f64> {
        let z = &self.zpetc;
        let q_half = &self.q_taps[self.settings.n_q..];
        filters::q_of_f_plus_l_e(z.advance, &z.fir, &z.sections, q_half, f, e)
    }

    /// Two-sided impulse response of L at samples `-advance .. len - advance`, from its pieces
    /// (IIR sections then FIR). Returns `(first_sample, h)`.
    pub fn impulse_response_l(&self, len: usize) -> (isize, Vec<f64>) {
        let z = &self.zpetc;
        let mut imp = vec![0.0; len];
        if len > 0 {
            imp[0] = 1.0;
        }
        let mut out = vec![0.0; len];
        // Causal (advance 0) response of the FIR/IIR pieces; L's is that shifted by -advance.
        filters::advanced_iir_fir_into(0, &z.fir, &z.sections, &imp, &mut out);
        (-(z.advance as isize), out)
    }

    /// Human-readable summary for `pilc design`.
    pub fn describe(&self) -> String {
        let mut o = String::new();
        let p = &self.plant;
        let s = &self.settings;
        let c = &self.controller;
        let fmt_c = |z: &Complex<f64>| {
            if z.im == 0.0 {
                format!("{:+.12}", z.re)
            } else {
                format!("{:+.12} {:+.12}j", z.re, z.im)
            }
        };
        let _ = writeln!(o, "Nominal plant  P_n(s) = R K_T / (J s^2 + D s)");
        let _ = writeln!(
            o,
            "  J = {} kg m^2, D = {} N m s/rad, K_T = {} N m/A, R = {} m/rad",
            p.j, p.d, p.k_t, p.r
        );
        let _ = writeln!(o, "  Ts = {} s (ZOH)", s.ts);
        let _ = writeln!(
            o,
            "  P_n(z) = ({}) / ({})",
            self.pn.num.display("z"),
            self.pn.den.display("z")
        );
        let _ = writeln!(
            o,
            "\nController  C(s) = (b2 s^2 + b1 s + b0) / (s (tau s + 1)), 4 poles at -2 pi {} Hz = -{:.6} rad/s",
            s.bandwidth_hz, c.w
        );
        let _ = writeln!(o, "  tau = {:.10e} s", c.tau);
        let _ = writeln!(o, "  b2  = {:.10e} A s^2/m", c.b2);
        let _ = writeln!(o, "  b1  = {:.10e} A s/m", c.b1);
        let _ = writeln!(o, "  b0  = {:.10e} A/m", c.b0);
        let _ = writeln!(
            o,
            "  C(z) (Tustin) = ({}) / ({})",
            c.discrete.num.display("z"),
            c.discrete.den.display("z")
        );
        let _ = writeln!(
            o,
            "\nProcess sensitivity  S_n P_n(z) = P_n / (1 + C P_n), (f - d) -> x"
        );
        let _ = writeln!(o, "  num: {}", self.sp.num.display("z"));
        let _ = writeln!(o, "  den: {}", self.sp.den.display("z"));
        let _ = writeln!(o, "  relative degree d = {}", self.zpetc.d);
        let _ = writeln!(o, "  zeros:");
        for z in &self.sp_zeros {
            let _ = writeln!(
                o,
                "    {}  |z| = {:.12}  {}",
                fmt_c(&z.z),
                z.z.norm(),
                if z.cancelled {
                    "cancelled"
                } else {
                    "zero-phase compensated"
                }
            );
        }
        let _ = writeln!(
            o,
            "  poles (closed loop; multiple poles are ill-conditioned):"
        );
        for z in &self.sp_poles {
            let _ = writeln!(o, "    {}  |z| = {:.9}", fmt_c(z), z.norm());
        }
        let zp = &self.zpetc;
        let _ = writeln!(
            o,
            "\nZPETC  L(z) = z^{} (sum_i fir_i z^-i) / B_a^(z^-1),  S_n P_n L = B_u(z) B_u(z^-1) / B_u(1)^2",
            zp.advance
        );
        let _ = writeln!(o, "  K = {:.10e}, B_a(z) = {}", zp.gain, zp.ba.display("z"));
        let _ = writeln!(
            o,
            "  B_u(z) = {}, B_u(1) = {:.10e}",
            zp.bu.display("z"),
            zp.bu_at_1
        );
        let fir: Vec<String> = zp.fir.iter().map(|f| format!("{f:.10e}")).collect();
        let _ = writeln!(o, "  fir = [{}]", fir.join(", "));
        let secs: Vec<String> = zp
            .sections
            .iter()
            .map(|s| format!("1/(1 {:+.10} z^-1 {:+.10} z^-2)", s[0], s[1]))
            .collect();
        let _ = writeln!(o, "  iir = {}", secs.join(" * "));
        let _ = writeln!(
            o,
            "\nQ(z) = ((z + 2 + z^-1)/4)^{}: {} taps, zero phase",
            s.n_q,
            self.q_taps.len()
        );
        let _ = writeln!(
            o,
            "\nConvergence (eq. 12): max |Q(1 - S_n P_n L)| = {:.6} at {:.3} Hz over {} frequencies up to {} Hz: {}",
            self.max_gain,
            self.max_gain_freq_hz,
            s.grid_points,
            0.5 / s.ts,
            if self.converges() { "< 1, converges" } else { ">= 1, NOT monotonically convergent" }
        );
        o
    }
}

/// e^{jw} - 1 = -2 sin^2(w/2) + j sin(w), free of cancellation at small w.
fn expj_minus_one(w: f64) -> Complex<f64> {
    let h = (0.5 * w).sin();
    Complex::new(-2.0 * h * h, w.sin())
}

/// Taps of `((z + 2 + z^-1)/4)^n`: h[i + n] = C(2n, n + i) / 4^n, i = -n..=n.
pub fn q_taps(n: usize) -> Vec<f64> {
    // Binomial row 2n by repeated convolution with [1, 2, 1]/4 (exact in f64 for small n).
    let mut h = vec![1.0f64];
    for _ in 0..n {
        let mut g = vec![0.0; h.len() + 2];
        for (i, &a) in h.iter().enumerate() {
            g[i] += 0.25 * a;
            g[i + 1] += 0.5 * a;
            g[i + 2] += 0.25 * a;
        }
        h = g;
    }
    h
}

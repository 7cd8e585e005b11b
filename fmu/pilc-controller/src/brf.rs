//! The friction basis function b_rf of eq. (18), sample by sample: the causal form of
//! `pilc::basis::b_rf` (same rule, same operations; a test checks them equal bit for bit).
//! pilc's rule counts |r_dot| <= 1e-12 max|r_dot| as rest; here the threshold is `rest_speed`.

/// What b_rf remembers between samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrfState {
    /// r\[0\] before the first reversal; r at the sample before the last reversal after it \[m\].
    pub origin: f64,
    /// r of the previous sample \[m\].
    pub r_prev: f64,
    /// Sign of the last nonzero r_dot: -1, +1, or 0 before any motion.
    pub direction: f64,
    /// The motion has reversed.
    pub reversed: bool,
    /// The first sample has been seen.
    pub started: bool,
}

impl Default for BrfState {
    fn default() -> Self {
        Self {
            origin: 0.0,
            r_prev: 0.0,
            direction: 0.0,
            reversed: false,
            started: false,
        }
    }
}

impl BrfState {
    /// b_rf at the sample (r, r_dot) and the state after it; `self` is unchanged.
    pub fn at(&self, r: f64, r_dot: f64, x_mu: f64, rest_speed: f64) -> (f64, BrfState) {
        let mut s = *self;
        if !s.started {
            s.origin = r;
            s.r_prev = r;
            s.started = true;
        }
        let sign = if r_dot.abs() <= rest_speed {
            0.0
        } else {
            r_dot.signum()
        };
        if sign != 0.0 {
            if s.direction != 0.0 && sign != s.direction {
                s.origin = s.r_prev;
                s.reversed = true;
            }
            s.direction = sign;
        }
        s.r_prev = r;
        let d = (r - s.origin).abs();
        let x_r = if s.reversed { d } else { 0.5 * x_mu + d };
        (sign * (2.0 * x_r / x_mu - 1.0).min(1.0), s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pilc::basis::{b_rf, REST_REL_TOL};
    use pilc::reference::Reference;

    #[test]
    fn equals_pilc_b_rf_on_every_built_in_reference() {
        let x_mu = 5e-6;
        for n in 1..=6 {
            let sig = Reference::builtin(n).unwrap().sample(1e-3, 3000).unwrap();
            let rest = REST_REL_TOL * sig.r_dot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let want = b_rf(&sig.r, &sig.r_dot, x_mu);
            let mut s = BrfState::default();
            for (k, w) in want.iter().enumerate() {
                let (b, next) = s.at(sig.r[k], sig.r_dot[k], x_mu, rest);
                assert_eq!(b.to_bits(), w.to_bits(), "ref{n} sample {k}");
                s = next;
            }
            assert!(s.reversed, "ref{n} reverses");
        }
    }
}

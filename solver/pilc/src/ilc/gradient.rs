//! Gradient ILC: `f_next = f + beta G^T e`, with G^T e the S_n P_n filter run backwards in time
//! (O(N)); by default `beta = 1 / sigma_max(G)^2`, sigma_max(G)^2 the largest eigenvalue of
//! G^T G by power iteration.

use crate::design::state_space::StateSpace;
use crate::design::DiscreteTf;

/// Relative change of the power iteration's estimate at which it stops.
pub const POWER_TOL: f64 = 1e-9;

/// Power iterations at most.
pub const POWER_MAX_ITER: usize = 100_000;

/// sigma_max(G)^2 from power iteration on G^T G, with the number of iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SigmaMax {
    /// The estimate of sigma_max(G)^2 (a Rayleigh quotient, so a lower bound).
    pub sigma2: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the estimate changed by less than [`POWER_TOL`] relative in the last one.
    pub converged: bool,
}

/// sigma_max(G)^2 of G, the lifted `sp` over `n1` samples, by power iteration on G^T G from a
/// fixed pseudo-random start, until the estimate changes by less than [`POWER_TOL`] relative.
pub fn sigma_max_squared(sp: &DiscreteTf, n1: usize) -> SigmaMax {
    let ss = StateSpace::new(sp);
    // A fixed start with every frequency in it (a linear congruential sequence).
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut v: Vec<f64> = (0..n1)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    normalise(&mut v);
    let mut last = 0.0;
    for it in 1..=POWER_MAX_ITER {
        let mut w = ss.apply_transpose(&ss.apply(&v));
        let lambda: f64 = w.iter().zip(&v).map(|(a, b)| a * b).sum();
        normalise(&mut w);
        v = w;
        if it > 1 && (lambda - last).abs() <= POWER_TOL * lambda.abs() {
            return SigmaMax {
                sigma2: lambda,
                iterations: it,
                converged: true,
            };
        }
        last = lambda;
    }
    SigmaMax {
        sigma2: last,
        iterations: POWER_MAX_ITER,
        converged: false,
    }
}

fn normalise(v: &mut [f64]) {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

/// The gradient update over trials through `sp` with step `beta` \[A^2/m^2\].
#[derive(Debug, Clone)]
pub struct Gradient {
    ss: StateSpace,
    beta: f64,
}

impl Gradient {
    /// With step `beta`.
    pub fn new(sp: &DiscreteTf, beta: f64) -> Self {
        Self {
            ss: StateSpace::new(sp),
            beta,
        }
    }

    /// The step beta.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// `f + beta G^T e`.
    pub fn update(&self, f: &[f64], e: &[f64]) -> Vec<f64> {
        assert_eq!(f.len(), e.len(), "feedforward and error lengths");
        let gte = self.ss.apply_transpose(e);
        f.iter().zip(&gte).map(|(f, g)| f + self.beta * g).collect()
    }
}

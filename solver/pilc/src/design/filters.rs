//! Time-domain realisations of the filters on a finite trial (docs/protocol.md section 4): every signal
//! is zero outside samples 0..N, and each filter is the convolution with its two-sided impulse
//! response restricted to 0..N. All O(N) time, O(1) extra memory beyond the output.

use super::tf::DiscreteTf;

/// A proper discrete TF run sample by sample in direct form II transposed (zero initial state).
/// Used as the feedback controller C(z) in the closed loop (`u = step(e)`; C is biproper, so
/// u[k] depends on e[k], e[k-1], ...), and for S_n P_n.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState {
    /// Numerator in powers of z^-1, divided by the leading denominator coefficient.
    b: Vec<f64>,
    /// Denominator in powers of z^-1, a[0] = 1.
    a: Vec<f64>,
    /// DF2T state, length max(order, 1).
    s: Vec<f64>,
}

impl ControllerState {
    /// Panics if `tf` is improper (more zeros than poles).
    pub fn new(tf: &DiscreteTf) -> Self {
        assert!(
            tf.relative_degree() >= 0,
            "ControllerState: improper transfer function"
        );
        let q = tf.den.degree();
        let d0 = tf.den.lead();
        let b: Vec<f64> = (0..=q)
            .map(|i| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0)
            .collect();
        let a: Vec<f64> = (0..=q).map(|i| tf.den.coeffs()[q - i] / d0).collect();
        Self {
            b,
            a,
            s: vec![0.0; q.max(1)],
        }
    }

    /// Zero the state (before every trial).
    pub fn reset(&mut self) {
        self.s.iter_mut().for_each(|x| *x = 0.0);
    }

    /// One sample: input e[k], returns output u[k].
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        let q = self.a.len() - 1;
        if q == 0 {
            return self.b[0] * x;
        }
        let y = self.b[0] * x + self.s[0];
        for i in 0..q - 1 {
            self.s[i] = self.s[i + 1] + self.b[i + 1] * x - self.a[i + 1] * y;
        }
        self.s[q - 1] = self.b[q] * x - self.a[q] * y;
        y
    }

    /// Filters a whole sequence from the current state into `out` (same length as `u`); the
    /// state is left at the end of the sequence.
    pub fn run_into(&mut self, u: &[f64], out: &mut [f64]) {
        assert_eq!(u.len(), out.len());
        match self.a.len() - 1 {
            1 => self.run_fixed::<1>(u, out),
            2 => self.run_fixed::<2>(u, out),
            3 => self.run_fixed::<3>(u, out),
            4 => self.run_fixed::<4>(u, out),
            5 => self.run_fixed::<5>(u, out),
            6 => self.run_fixed::<6>(u, out),
            _ => {
                for (o, &x) in out.iter_mut().zip(u) {
                    *o = self.step(x);
                }
            }
        }
    }

    /// `run_into` with the order Q known at compile time (registers, no bounds checks).
    fn run_fixed<const Q: usize>(&mut self, u: &[f64], out: &mut [f64]) {
        let b0 = self.b[0];
        let b: [f64; Q] = std::array::from_fn(|i| self.b[i + 1]);
        let a: [f64; Q] = std::array::from_fn(|i| self.a[i + 1]);
        let mut s: [f64; Q] = std::array::from_fn(|i| self.s[i]);
        for (o, &x) in out.iter_mut().zip(u) {
            let y = b0 * x + s[0];
            for i in 0..Q - 1 {
                s[i] = s[i + 1] + b[i] * x - a[i] * y;
            }
            s[Q - 1] = b[Q - 1] * x - a[Q - 1] * y;
            *o = y;
        }
        self.s.copy_from_slice(&s);
    }
}

/// Symmetric FIR `h[0] + sum_{i>=1} h[i] (z^i + z^-i)` (`half` = h[0..=m]) applied with zero
/// values outside the trial: out[k] = sum_{|i|<=m, 0<=k-i<=N} h[|i|] u[k-i].
pub fn symmetric_fir_into(half: &[f64], u: &[f64], out: &mut [f64]) {
    assert_eq!(u.len(), out.len());
    let n = u.len();
    let m = half.len() - 1;
    let edge = |k: usize| -> f64 {
        let mut acc = half[0] * u[k];
        for (i, &h) in half.iter().enumerate().skip(1) {
            if k >= i {
                acc += h * u[k - i];
            }
            if k + i < n {
                acc += h * u[k + i];
            }
        }
        acc
    };
    if n <= 2 * m {
        for (k, o) in out.iter_mut().enumerate() {
            *o = edge(k);
        }
        return;
    }
    for k in 0..m {
        out[k] = edge(k);
        out[n - 1 - k] = edge(n - 1 - k);
    }
    // Interior k = m..n-m (full window): LANES outputs at a time, accumulated in registers
    // (the lane loops vectorise), then the remainder one by one.
    const LANES: usize = 8;
    let mut k = m;
    while k + LANES <= n - m {
        // Fixed-size windows: no bounds checks in the lane loops.
        let w0: &[f64; LANES] = u[k..k + LANES].try_into().unwrap();
        let mut acc = w0.map(|x| half[0] * x);
        for (i, &h) in half.iter().enumerate().skip(1) {
            let lo: &[f64; LANES] = u[k - i..k - i + LANES].try_into().unwrap();
            let hi: &[f64; LANES] = u[k + i..k + i + LANES].try_into().unwrap();
            for l in 0..LANES {
                acc[l] += h * (lo[l] + hi[l]);
            }
        }
        out[k..k + LANES].copy_from_slice(&acc);
        k += LANES;
    }
    while k < n - m {
        out[k] = edge(k);
        k += 1;
    }
}

/// `z^advance * (sum_i fir[i] z^-i) / prod_s (1 + s[0] z^-1 + s[1] z^-2)` applied on a finite
/// trial, as the convolution of its two-sided impulse response with the zero-extended input,
/// restricted to 0..N. The causal pieces commute, so the FIR runs first over the zero-padded
/// input up to sample N + advance (w[j] = sum_i fir[i] u[j-i]), the IIR cascade then runs over
/// w[0..=N+advance], and the advance keeps w's filtered samples advance..=N+advance.
/// No allocation beyond `advance` values; `out` doubles as the work buffer.
pub fn advanced_iir_fir_into(
    advance: usize,
    fir: &[f64],
    sections: &[[f64; 2]],
    u: &[f64],
    out: &mut [f64],
) {
    assert_eq!(u.len(), out.len());
    let n = u.len();
    let uz = |j: usize| -> f64 { u.get(j).copied().unwrap_or(0.0) };
    let fir_at = |j: usize| -> f64 {
        // w[j] with bounds checks (edges).
        let mut acc = 0.0;
        for (i, &f) in fir.iter().enumerate() {
            if j >= i {
                acc += f * uz(j - i);
            }
        }
        acc
    };
    // Head w[0..advance] (dropped from the output, but it feeds the IIR state).
    let mut head: Vec<f64> = (0..advance).map(fir_at).collect();
    // IIR states [y[k-1], y[k-2]] per section, warmed up by the head.
    let mut st = vec![[0.0f64; 2]; sections.len()];
    for x in head.iter_mut() {
        let mut v = *x;
        for (sec, y) in sections.iter().zip(st.iter_mut()) {
            let yn = v - sec[0] * y[0] - sec[1] * y[1];
            y[1] = y[0];
            y[0] = yn;
            v = yn;
        }
        *x = v;
    }
    // out[k] = IIR(w)[k + advance], block by block (one pass over memory): the FIR over the
    // block (vectorised where all taps fall inside 0..n), then the IIR cascade over the block.
    let m = fir.len() - 1;
    const BLOCK: usize = 1024;
    let mut c = 0;
    while c < n {
        let len = BLOCK.min(n - c);
        let o = &mut out[c..c + len];
        // Interior k with 0 <= k + advance - m and k + advance < n.
        let lo = m.saturating_sub(advance).clamp(c, c + len);
        let hi = n.saturating_sub(advance).clamp(lo, c + len);
        if lo < hi {
            const LANES: usize = 8;
            let oi = &mut o[lo - c..hi - c];
            for (j, ch) in oi.chunks_mut(LANES).enumerate() {
                let k = lo + j * LANES;
                if ch.len() == LANES {
                    let mut acc = [0.0f64; LANES];
                    for (i, &f) in fir.iter().enumerate() {
                        let s = k + advance - i;
                        let x: &[f64; LANES] = u[s..s + LANES].try_into().unwrap();
                        for l in 0..LANES {
                            acc[l] += f * x[l];
                        }
                    }
                    ch.copy_from_slice(&acc);
                } else {
                    for (l, o) in ch.iter_mut().enumerate() {
                        *o = fir_at(k + l + advance);
                    }
                }
            }
        }
        for k in (c..lo).chain(hi..c + len) {
            o[k - c] = fir_at(k + advance);
        }
        iir_cascade_block(sections, &mut st, o);
        c += len;
    }
}

/// Runs the cascade of sections `1/(1 + a1 z^-1 + a2 z^-2)` over `o` in place, states `st`
/// ([y[k-1], y[k-2]] per section) carried across blocks.
fn iir_cascade_block(sections: &[[f64; 2]], st: &mut [[f64; 2]], o: &mut [f64]) {
    let first_order = sections.iter().all(|s| s[1] == 0.0);
    match (first_order, sections.len()) {
        (_, 0) => {}
        (true, 1) => first_order_fused::<1>(sections, st, o),
        (true, 2) => first_order_fused::<2>(sections, st, o),
        (true, 3) => first_order_fused::<3>(sections, st, o),
        (true, 4) => first_order_fused::<4>(sections, st, o),
        _ => {
            for (sec, y) in sections.iter().zip(st.iter_mut()) {
                let (a1, a2) = (sec[0], sec[1]);
                let (mut y0, mut y1) = (y[0], y[1]);
                for x in o.iter_mut() {
                    let yn = *x - a1 * y0 - a2 * y1;
                    y1 = y0;
                    y0 = yn;
                    *x = yn;
                }
                y[0] = y0;
                y[1] = y1;
            }
        }
    }
}

/// S first-order sections in one pass (their recursions overlap in the pipeline).
fn first_order_fused<const S: usize>(sections: &[[f64; 2]], st: &mut [[f64; 2]], o: &mut [f64]) {
    let a: [f64; S] = std::array::from_fn(|i| sections[i][0]);
    let mut y: [f64; S] = std::array::from_fn(|i| st[i][0]);
    let mut prev: [f64; S] = std::array::from_fn(|i| st[i][1]);
    for x in o.iter_mut() {
        let mut v = *x;
        for i in 0..S {
            prev[i] = y[i];
            y[i] = v - a[i] * y[i];
            v = y[i];
        }
        *x = v;
    }
    for i in 0..S {
        st[i] = [y[i], prev[i]];
    }
}

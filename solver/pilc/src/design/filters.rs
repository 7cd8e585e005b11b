//! Time-domain realisations of the filters on a finite trial (docs/protocol.md section 4): every signal
//! is zero outside samples 0..N, and each filter is the convolution with its two-sided impulse
//! response restricted to 0..N. All O(N) time, O(1) extra memory beyond the output.
//!
//! The hot loops (Q's FIR, S_n P_n over several signals, and the blocked QR in `lsq`) are
//! compiled for baseline x86-64 and for AVX2 and AVX-512 (`multiversion`); the widest the
//! processor has runs. The results are bitwise the same whichever runs: lanes are explicit
//! arrays, sums run in the order the code states, and no multiply-add is fused (Rust never
//! contracts `a * b + c` into an FMA, whatever the target features).

use super::tf::DiscreteTf;

/// A proper discrete TF run sample by sample in direct form II transposed (zero initial state).
/// Used as the feedback controller C(z) in the closed loop (`u = step(e)`; C is biproper, so
/// u\[k\] depends on e\[k\], e[k-1], ...), and for S_n P_n.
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

    /// One sample: input e\[k\], returns output u\[k\].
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

/// One proper discrete TF run over several signals side by side (up to [`LANES_SP`] per pass, the
/// lanes vectorise), in direct form II transposed with the arithmetic of
/// [`ControllerState::run_into`], so each output is bitwise the one a single-signal run gives.
/// The state carries over between calls: a long signal can be filtered block by block.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneFilter {
    b: Vec<f64>,
    a: Vec<f64>,
    /// DF2T state per lane group: `s[g][i][lane]`.
    s: Vec<Vec<[f64; LANES_SP]>>,
    /// Zeros standing in for the missing lanes of the last group.
    zeros: Vec<f64>,
    /// Outputs of one group, lane-interleaved.
    ys: Vec<[f64; LANES_SP]>,
}

/// Signals filtered together in one pass of a [`LaneFilter`].
pub const LANES_SP: usize = 4;

impl LaneFilter {
    /// `lanes` signals through `tf` from zero state. Panics if `tf` is improper.
    pub fn new(tf: &DiscreteTf, lanes: usize) -> Self {
        let c = ControllerState::new(tf);
        let q = c.a.len() - 1;
        Self {
            s: vec![vec![[0.0; LANES_SP]; q.max(1)]; lanes.div_ceil(LANES_SP)],
            b: c.b,
            a: c.a,
            zeros: Vec::new(),
            ys: Vec::new(),
        }
    }

    /// Filters samples `start..start + len` of every input into `out` (column-major: signal j
    /// at `out[j * stride..j * stride + len]`), continuing from the state the previous call
    /// left.
    pub fn run_block(
        &mut self,
        inputs: &[&[f64]],
        start: usize,
        len: usize,
        out: &mut [f64],
        stride: usize,
    ) {
        assert_eq!(inputs.len().div_ceil(LANES_SP), self.s.len(), "lane count");
        self.zeros.resize(len, 0.0);
        self.ys.resize(len, [0.0; LANES_SP]);
        let q = self.a.len() - 1;
        for (g, state) in self.s.iter_mut().enumerate() {
            let lanes = &inputs[g * LANES_SP..inputs.len().min((g + 1) * LANES_SP)];
            let x: [&[f64]; LANES_SP] = std::array::from_fn(|l| {
                lanes
                    .get(l)
                    .map_or(&self.zeros[..len], |u| &u[start..start + len])
            });
            let ys = &mut self.ys[..len];
            let (b, a) = (&self.b, &self.a);
            match q {
                1 => lanes_fixed::<1>(b, a, state, x, ys),
                2 => lanes_fixed::<2>(b, a, state, x, ys),
                3 => lanes_fixed::<3>(b, a, state, x, ys),
                4 => lanes_fixed::<4>(b, a, state, x, ys),
                5 => lanes_fixed::<5>(b, a, state, x, ys),
                6 => lanes_fixed::<6>(b, a, state, x, ys),
                _ => {
                    // Any other order: lane by lane with the generic single-signal step.
                    for (l, xl) in x.iter().enumerate() {
                        let mut c = ControllerState {
                            b: b.clone(),
                            a: a.clone(),
                            s: state.iter().map(|s| s[l]).collect(),
                        };
                        for (y, &v) in ys.iter_mut().zip(xl.iter()) {
                            y[l] = c.step(v);
                        }
                        for (s, v) in state.iter_mut().zip(&c.s) {
                            s[l] = *v;
                        }
                    }
                }
            }
            for l in 0..lanes.len() {
                let o = &mut out[(g * LANES_SP + l) * stride..][..len];
                for (o, y) in o.iter_mut().zip(ys.iter()) {
                    *o = y[l];
                }
            }
        }
    }
}

/// `LaneFilter::run_block` for one group of lanes with the order Q known at compile time:
/// `ys[k][l]` is lane l's output at sample k. Compiled also for AVX2 (one register holds the
/// four lanes; with AVX-512 the compiler packs two samples' states into one register, and the
/// shuffles lengthen the recursion).
#[multiversion::multiversion(targets("x86_64+avx+avx2"))]
fn lanes_fixed<const Q: usize>(
    b: &[f64],
    a: &[f64],
    state: &mut [[f64; LANES_SP]],
    x: [&[f64]; LANES_SP],
    ys: &mut [[f64; LANES_SP]],
) {
    let len = ys.len();
    let x: [&[f64]; LANES_SP] = std::array::from_fn(|l| &x[l][..len]);
    let b0 = b[0];
    let bq: [f64; Q] = std::array::from_fn(|i| b[i + 1]);
    let aq: [f64; Q] = std::array::from_fn(|i| a[i + 1]);
    let mut s: [[f64; LANES_SP]; Q] = std::array::from_fn(|i| state[i]);
    for (k, yk) in ys.iter_mut().enumerate() {
        let xk: [f64; LANES_SP] = std::array::from_fn(|l| x[l][k]);
        let y: [f64; LANES_SP] = std::array::from_fn(|l| b0 * xk[l] + s[0][l]);
        for i in 0..Q - 1 {
            for l in 0..LANES_SP {
                s[i][l] = s[i + 1][l] + bq[i] * xk[l] - aq[i] * y[l];
            }
        }
        for l in 0..LANES_SP {
            s[Q - 1][l] = bq[Q - 1] * xk[l] - aq[Q - 1] * y[l];
        }
        *yk = y;
    }
    for (dst, src) in state.iter_mut().zip(&s) {
        *dst = *src;
    }
}

/// Symmetric FIR `h[0] + sum_{i>=1} h[i] (z^i + z^-i)` (`half` = h[0..=m]) applied with zero
/// values outside the trial: out\[k\] = sum_{|i|<=m, 0<=k-i<=N} h[|i|] u[k-i].
pub fn symmetric_fir_into(half: &[f64], u: &[f64], out: &mut [f64]) {
    assert_eq!(u.len(), out.len());
    symmetric_fir_range(half, u.len(), u, 0, 0, out);
}

/// Outputs computed together by the symmetric FIR's vectorised loop.
const FIR_LANES: usize = 8;

/// End of the samples a symmetric FIR of half-length m over n samples computes with the
/// interior formula `h0 u[k] + sum_i h_i (u[k-i] + u[k+i])`: k in m..end, groups of
/// FIR_LANES from m. Every other sample (edges, the remainder) uses the edge formula, which
/// adds the taps one by one and skips those outside the trial. Kept as it was, so that Q's
/// output stays bitwise the same.
fn fir_interior_end(n: usize, m: usize) -> usize {
    if n <= 2 * m {
        m
    } else {
        m + FIR_LANES * ((n - 2 * m) / FIR_LANES)
    }
}

/// Samples `k0..k0 + out.len()` of the symmetric FIR over a trial of `n` samples, from the
/// window `w` = u[w0..w0 + w.len()], which covers every tap inside 0..n of those samples.
/// Compiled also for AVX2 and AVX-512, picked at run time.
#[multiversion::multiversion(targets("x86_64+avx+avx2+avx512f", "x86_64+avx+avx2"))]
fn symmetric_fir_range(half: &[f64], n: usize, w: &[f64], w0: usize, k0: usize, out: &mut [f64]) {
    let m = half.len() - 1;
    let end = fir_interior_end(n, m);
    let at = |k: usize| w[k - w0];
    let edge = |k: usize| -> f64 {
        let mut acc = half[0] * at(k);
        for (i, &h) in half.iter().enumerate().skip(1) {
            if k >= i {
                acc += h * at(k - i);
            }
            if k + i < n {
                acc += h * at(k + i);
            }
        }
        acc
    };
    let k1 = k0 + out.len();
    let mut k = k0;
    while k < k1 {
        if k < m || k >= end {
            out[k - k0] = edge(k);
            k += 1;
            continue;
        }
        // Interior: 32, then 8 outputs at a time, accumulated in registers (the lane loops
        // vectorise; 32 make four independent chains of additions), then the rest one by one
        // with the same formula.
        let stop = k1.min(end);
        while k + 32 <= stop {
            let o = &mut out[k - k0..k - k0 + 32];
            o.copy_from_slice(&fir_interior::<32>(half, &w[k - m - w0..k + m + 32 - w0]));
            k += 32;
        }
        while k + FIR_LANES <= stop {
            let o = &mut out[k - k0..k - k0 + FIR_LANES];
            o.copy_from_slice(&fir_interior::<FIR_LANES>(
                half,
                &w[k - m - w0..k + m + FIR_LANES - w0],
            ));
            k += FIR_LANES;
        }
        while k < stop {
            let mut acc = half[0] * at(k);
            for (i, &h) in half.iter().enumerate().skip(1) {
                acc += h * (at(k - i) + at(k + i));
            }
            out[k - k0] = acc;
            k += 1;
        }
    }
}

/// W interior outputs of the symmetric FIR from their taps `seg` (W + 2m samples): fixed-length
/// windows for each tap, so the tap loop has no bounds checks.
#[inline(always)]
fn fir_interior<const W: usize>(half: &[f64], seg: &[f64]) -> [f64; W] {
    let m = half.len() - 1;
    let mut acc: [f64; W] = std::array::from_fn(|l| half[0] * seg[m + l]);
    let los = seg[..m + W - 1].windows(W).rev();
    let his = seg[m + 1..].windows(W);
    for ((&h, lo), hi) in half[1..].iter().zip(los).zip(his) {
        for l in 0..W {
            acc[l] += h * (lo[l] + hi[l]);
        }
    }
    acc
}

/// `Q(f + L e)` in one pass: L (`advance`, `fir`, `sections` as in [`advanced_iir_fir_into`])
/// streams block by block, f is added, and the symmetric FIR Q (`q_half`) follows `m` samples
/// behind, so only the output is ever a whole-trial buffer. Bitwise equal to
/// `symmetric_fir_into(q_half, f + advanced_iir_fir_into(e))`.
pub fn q_of_f_plus_l_e(
    advance: usize,
    fir: &[f64],
    sections: &[[f64; 2]],
    q_half: &[f64],
    f: &[f64],
    e: &[f64],
) -> Vec<f64> {
    assert_eq!(f.len(), e.len());
    let n = e.len();
    let m = q_half.len() - 1;
    let mut out = vec![0.0; n];
    let mut l = AdvancedIirFir::new(advance, fir, sections, e);
    // f + L e over samples w0..w0 + window.len().
    let mut window: Vec<f64> = Vec::with_capacity(IIR_BLOCK + 2 * m + FIR_LANES);
    let mut w0 = 0;
    let (mut c, mut next) = (0, 0);
    while c < n {
        let len = IIR_BLOCK.min(n - c);
        let old = window.len();
        window.resize(old + len, 0.0);
        l.next_block(&mut window[old..]);
        for (w, fk) in window[old..].iter_mut().zip(&f[c..c + len]) {
            *w += fk;
        }
        c += len;
        // Q's sample k needs f + L e up to k + m.
        let upto = if c == n { n } else { c.saturating_sub(m) };
        if upto > next {
            symmetric_fir_range(q_half, n, &window, w0, next, &mut out[next..upto]);
            next = upto;
        }
        let keep = next.saturating_sub(m);
        window.drain(..keep - w0);
        w0 = keep;
    }
    out
}

/// `z^advance * (sum_i fir[i] z^-i) / prod_s (1 + s[0] z^-1 + s[1] z^-2)` applied on a finite
/// trial, as the convolution of its two-sided impulse response with the zero-extended input,
/// restricted to 0..N. The causal pieces commute, so the FIR runs first over the zero-padded
/// input up to sample N + advance (w\[j\] = sum_i fir\[i\] u[j-i]), the IIR cascade then runs over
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
    let mut stream = AdvancedIirFir::new(advance, fir, sections, u);
    for block in out.chunks_mut(IIR_BLOCK) {
        stream.next_block(block);
    }
}

/// Samples per block of [`AdvancedIirFir`]: the FIR's output of a block stays in the L1 cache
/// for the IIR pass.
const IIR_BLOCK: usize = 1024;

/// [`advanced_iir_fir_into`] as a stream: the output a block at a time, in order, so that a
/// consumer can use each block while it is in the cache. Each output sample is computed by the
/// same operations in the same order whatever the blocks, so the result is bitwise that of
/// one call over the whole trial.
pub struct AdvancedIirFir<'a> {
    advance: usize,
    fir: &'a [f64],
    sections: &'a [[f64; 2]],
    u: &'a [f64],
    /// IIR states [y[k-1], y[k-2]] per section.
    st: Vec<[f64; 2]>,
    /// Next output sample.
    next: usize,
}

impl<'a> AdvancedIirFir<'a> {
    /// The stream of `u` through `fir` and `sections`, its output `advance` samples early.
    pub fn new(advance: usize, fir: &'a [f64], sections: &'a [[f64; 2]], u: &'a [f64]) -> Self {
        let mut s = Self {
            advance,
            fir,
            sections,
            u,
            st: vec![[0.0f64; 2]; sections.len()],
            next: 0,
        };
        // Head w[0..advance]: dropped from the output, but it feeds the IIR state.
        let mut head: Vec<f64> = (0..advance).map(|j| s.fir_at(j)).collect();
        iir_cascade_block(sections, &mut s.st, &mut head);
        s
    }

    /// w[j] with bounds checks (edges).
    fn fir_at(&self, j: usize) -> f64 {
        let mut acc = 0.0;
        for (i, &f) in self.fir.iter().enumerate() {
            if j >= i {
                acc += f * self.u.get(j - i).copied().unwrap_or(0.0);
            }
        }
        acc
    }

    /// Writes the next `o.len()` output samples (at most up to the end of the trial).
    pub fn next_block(&mut self, o: &mut [f64]) {
        let n = self.u.len();
        let c = self.next;
        let len = o.len();
        assert!(c + len <= n, "past the end of the trial");
        let (advance, fir, u) = (self.advance, self.fir, self.u);
        // out[k] = IIR(w)[k + advance]: the FIR over the block (vectorised where all taps
        // fall inside 0..n), then the IIR cascade over the block.
        let m = fir.len() - 1;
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
                        *o = self.fir_at(k + l + advance);
                    }
                }
            }
        }
        for k in (c..lo).chain(hi..c + len) {
            o[k - c] = self.fir_at(k + advance);
        }
        iir_cascade_block(self.sections, &mut self.st, o);
        self.next += len;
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

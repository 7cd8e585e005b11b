//! Householder QR of a tall [A | b] a block of rows at a time (TSQR, tall-skinny QR): the
//! triangular factor of the rows so far is stacked on the next block and reduced again, so the
//! rows pass once through a cache-sized buffer and are never stored whole. Same arithmetic
//! class as one Householder QR of the whole matrix (backward stable; the errors grow with the
//! condition number, not its square as with the normal equations), O(N k^2) time and O(k^2 +
//! block) memory for k columns.
//!
//! Written here rather than taken from nalgebra: nalgebra's QR needs the whole matrix in memory
//! (an N x k copy) and runs its reflectors with strided, non-vectorised loops, which made it
//! the slowest step of the learning update at N = 1e6.

/// Rows per block: k columns of this many f64 stay in the L1 cache.
pub const BLOCK: usize = 256;

/// Lanes of the vectorised sums (independent partial sums, added in a fixed order).
const LANES: usize = 8;

/// The reduction of [A | b] so far: R (k x k upper triangular, row-major) with
/// [A | b] = Q R for an orthogonal Q that is never formed.
#[derive(Clone, Debug)]
pub struct Tsqr {
    k: usize,
    r: Vec<f64>,
}

/// Sum of `a[i] * b[i]` in `LANES` partial sums (vectorises; a fixed order, so deterministic).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; LANES];
    let mut ca = a.chunks_exact(LANES);
    let mut cb = b.chunks_exact(LANES);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail += x * y;
    }
    // Pairwise over the lanes.
    let s4 = [
        acc[0] + acc[4],
        acc[1] + acc[5],
        acc[2] + acc[6],
        acc[3] + acc[7],
    ];
    (s4[0] + s4[2]) + (s4[1] + s4[3]) + tail
}

impl Tsqr {
    /// An empty reduction of `k` columns (R = 0).
    pub fn new(k: usize) -> Self {
        Self {
            k,
            r: vec![0.0; k * k],
        }
    }

    /// R[i][j].
    pub fn r(&self, i: usize, j: usize) -> f64 {
        self.r[i * self.k + j]
    }

    /// Reduces `m` more rows, given column-major in `block` (column j at `block[j * stride..]`,
    /// first `m` entries); the block is used as work space.
    pub fn push(&mut self, block: &mut [f64], stride: usize, m: usize) {
        assert!(m <= stride && block.len() >= self.k * stride);
        if m > 0 {
            reduce_block(&mut self.r, self.k, block, stride, m);
        }
    }
}

/// One TSQR step: R (k x k, row-major) and the block's m rows reduced to the new R. Compiled
/// also for AVX2 and AVX-512, bitwise the same results (see `design::filters`).
#[multiversion::multiversion(targets("x86_64+avx+avx2+avx512f", "x86_64+avx+avx2"))]
fn reduce_block(r: &mut [f64], k: usize, block: &mut [f64], stride: usize, m: usize) {
    for j in 0..k {
        // Householder reflector of (R[j][j], Y[:, j]) onto R[j][j]; R's rows below j are
        // zero in column j, so it touches only row j of R and the block.
        let (done, rest) = block.split_at_mut((j + 1) * stride);
        let v = &done[j * stride..j * stride + m];
        let sigma = dot(v, v);
        if sigma == 0.0 {
            continue;
        }
        let x0 = r[j * k + j];
        let norm = x0.hypot(sigma.sqrt());
        // alpha has the opposite sign of x0, so v0 = x0 - alpha has no cancellation.
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        let vtv = v0 * v0 + sigma;
        r[j * k + j] = alpha;
        for c in j + 1..k {
            let y = &mut rest[(c - j - 1) * stride..(c - j - 1) * stride + m];
            let w = v0 * r[j * k + c] + dot(v, y);
            let f = 2.0 * w / vtv;
            r[j * k + c] -= f * v0;
            for (yi, vi) in y.iter_mut().zip(v) {
                *yi -= f * vi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A reproducible pseudo-random matrix (LCG), rows x k, column-major.
    fn matrix(rows: usize, k: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..rows * k)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    fn reduce(a: &[f64], rows: usize, k: usize, block: usize) -> Tsqr {
        let mut t = Tsqr::new(k);
        let mut buf = vec![0.0; k * block];
        let mut start = 0;
        while start < rows {
            let m = block.min(rows - start);
            for j in 0..k {
                buf[j * block..j * block + m]
                    .copy_from_slice(&a[j * rows + start..j * rows + start + m]);
            }
            t.push(&mut buf, block, m);
            start += m;
        }
        t
    }

    /// R^T R = A^T A (to rounding) and R is upper triangular with |R| equal to nalgebra's
    /// Householder R (unique up to the signs of its rows): 1e-13 relative to ||A||^2, a few
    /// hundred ulps for these 1000-row sums.
    #[test]
    fn equals_one_householder_qr_up_to_row_signs() {
        let (rows, k) = (1000, 4);
        let a = matrix(rows, k, 7);
        let full = DMatrix::from_column_slice(rows, k, &a);
        let want = full.clone().qr().r();
        let scale = full.norm_squared();
        for block in [1, 7, 256, 2000] {
            let t = reduce(&a, rows, k, block);
            for i in 0..k {
                for j in 0..k {
                    let got = t.r(i, j);
                    if i > j {
                        assert_eq!(got, 0.0);
                        continue;
                    }
                    let diff = got.abs() - want[(i, j)].abs();
                    assert!(
                        diff.abs() < 1e-13 * scale.sqrt(),
                        "block {block} R[{i}][{j}]"
                    );
                }
            }
            let gram = full.transpose() * &full;
            for i in 0..k {
                for j in 0..k {
                    let rtr: f64 = (0..k).map(|l| t.r(l, i) * t.r(l, j)).sum();
                    assert!((rtr - gram[(i, j)]).abs() < 1e-13 * scale, "block {block}");
                }
            }
        }
    }

    #[test]
    fn zero_rows_leave_r_alone() {
        let mut t = Tsqr::new(2);
        let mut buf = vec![0.0; 2 * BLOCK];
        t.push(&mut buf, BLOCK, 0);
        t.push(&mut buf, BLOCK, 10);
        assert!(t.r.iter().all(|&x| x == 0.0));
    }
}

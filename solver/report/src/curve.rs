//! Preparing a curve's points for drawing: fewer points, the same picture.

/// At most about `2 * buckets` points with every bucket's minimum and maximum kept in order, so
/// spikes survive and files stay small.
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * buckets {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    for chunk in points.chunks(per) {
        let lo = chunk.iter().min_by(|a, b| a.1.total_cmp(&b.1));
        let hi = chunk.iter().max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some(&lo), Some(&hi)) = (lo, hi) {
            let pair = if lo.0 <= hi.0 { [lo, hi] } else { [hi, lo] };
            for q in pair {
                if out.last() != Some(&q) {
                    out.push(q);
                }
            }
        }
    }
    if let (Some(&last), Some(&end)) = (out.last(), points.last()) {
        if last != end {
            out.push(end);
        }
    }
    out
}

/// The points of the polyline `pts` that keep it within `tol` of itself where it is drawn
/// (`to_px` maps a point to the canvas): Douglas-Peucker, with an explicit stack. Written here
/// rather than taken from a geometry crate: these few lines are all the report needs. The first
/// and last points always stay; so does every spike wider than `tol`.
pub fn simplify(
    pts: &[(f64, f64)],
    tol: f64,
    to_px: impl Fn((f64, f64)) -> (f64, f64),
) -> Vec<(f64, f64)> {
    if pts.len() < 3 {
        return pts.to_vec();
    }
    let px: Vec<(f64, f64)> = pts.iter().map(|&q| to_px(q)).collect();
    let mut keep = vec![false; pts.len()];
    keep[0] = true;
    keep[pts.len() - 1] = true;
    let mut stack = vec![(0, pts.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (p, q) = (px[a], px[b]);
        let d = (q.0 - p.0, q.1 - p.1);
        let len = d.0.hypot(d.1);
        // The point farthest from the chord a-b (from a itself when a and b coincide).
        let (far, dist) = (a + 1..b)
            .map(|k| {
                let v = (px[k].0 - p.0, px[k].1 - p.1);
                let dist = if len > 0.0 {
                    (v.0 * d.1 - v.1 * d.0).abs() / len
                } else {
                    v.0.hypot(v.1)
                };
                (k, dist)
            })
            .fold((a, -1.0), |m, c| if c.1 > m.1 { c } else { m });
        if dist > tol {
            keep[far] = true;
            stack.push((a, far));
            stack.push((far, b));
        }
    }
    pts.iter()
        .zip(keep)
        .filter_map(|(q, k)| k.then_some(*q))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|k| (k as f64, if k == 5_003 { -9.0 } else { (k as f64).sin() }))
            .collect();
        let d = decimate(&pts, 100);
        assert!(d.len() <= 203, "{}", d.len());
        assert!(d.contains(&(5_003.0, -9.0)));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    /// Distance [px] from `q` to the polyline `line`.
    fn distance(q: (f64, f64), line: &[(f64, f64)]) -> f64 {
        line.windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let d = (b.0 - a.0, b.1 - a.1);
                let l2 = d.0 * d.0 + d.1 * d.1;
                let t = if l2 > 0.0 {
                    (((q.0 - a.0) * d.0 + (q.1 - a.1) * d.1) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (q.0 - a.0 - t * d.0).hypot(q.1 - a.1 - t * d.1)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn simplification_stays_within_its_tolerance_and_keeps_spikes() {
        // A smooth wave with one sample spike, 1000 px wide, 200 px tall.
        let pts: Vec<(f64, f64)> = (0..=3000)
            .map(|k| {
                let t = k as f64 / 3000.0;
                let spike = if k == 1234 { 0.5 } else { 0.0 };
                (t, (6.0 * t).sin() + spike)
            })
            .collect();
        let to_px = |(x, y): (f64, f64)| (x * 1000.0, y * 100.0);
        let s = simplify(&pts, 0.3, to_px);
        assert!(s.len() < 200, "{} points left", s.len());
        assert!(s.contains(&pts[1234]), "the spike stays");
        assert_eq!((s[0], s[s.len() - 1]), (pts[0], pts[3000]));
        let drawn: Vec<(f64, f64)> = s.iter().map(|&q| to_px(q)).collect();
        let worst = pts
            .iter()
            .map(|&q| distance(to_px(q), &drawn))
            .fold(0.0, f64::max);
        assert!(worst <= 0.3 + 1e-9, "{worst} px from the original");
    }
}

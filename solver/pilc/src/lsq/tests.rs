use super::*;

/// Deterministic uniform numbers in [-1, 1) (64-bit LCG, Knuth's constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Scale of column i in [`problem`]: 1e-3, 1, 1e3, ...
fn scale(i: usize) -> f64 {
    10f64.powi(3 * i as i32 - 3)
}

/// Random m x p columns with very different scales, and b.
fn problem(rng: &mut Lcg, m: usize, p: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let cols = (0..p)
        .map(|i| (0..m).map(|_| scale(i) * rng.next()).collect())
        .collect();
    let b = (0..m).map(|_| rng.next()).collect();
    (cols, b)
}

fn objective(cols: &[Vec<f64>], b: &[f64], theta: &[f64]) -> f64 {
    (0..b.len())
        .map(|k| {
            let fit: f64 = cols.iter().zip(theta).map(|(c, t)| c[k] * t).sum();
            (b[k] - fit).powi(2)
        })
        .sum()
}

/// Reference solution of the box-bounded LS: every assignment of each component to
/// free / lower / upper, reduced LS by SVD of the original (unscaled) free columns, the
/// feasible one with the lowest objective.
fn enumerate(cols: &[Vec<f64>], b: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let (p, m) = (cols.len(), b.len());
    let mut best: Option<(f64, Vec<f64>)> = None;
    'outer: for code in 0..3usize.pow(p as u32) {
        let mut theta = vec![0.0; p];
        let mut free = Vec::new();
        let mut c = code;
        for i in 0..p {
            match c % 3 {
                0 => free.push(i),
                1 if lo[i].is_finite() => theta[i] = lo[i],
                2 if hi[i].is_finite() => theta[i] = hi[i],
                _ => continue 'outer,
            }
            c /= 3;
        }
        let rhs = DVector::from_fn(m, |k, _| {
            b[k] - (0..p).map(|i| cols[i][k] * theta[i]).sum::<f64>()
        });
        if !free.is_empty() {
            let af = DMatrix::from_fn(m, free.len(), |k, j| cols[free[j]][k]);
            let x = af.svd(true, true).solve(&rhs, 0.0).unwrap();
            for (j, &i) in free.iter().enumerate() {
                theta[i] = x[j];
            }
        }
        if (0..p).any(|i| theta[i] < lo[i] || theta[i] > hi[i]) {
            continue;
        }
        let f = objective(cols, b, &theta);
        if best.as_ref().is_none_or(|(fb, _)| f < *fb) {
            best = Some((f, theta));
        }
    }
    best.unwrap().1
}

fn close(a: &[f64], b: &[f64], rel: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= rel * x.abs().max(y.abs()).max(1e-300))
}

#[test]
fn recovers_known_theta() {
    let mut rng = Lcg(1);
    let (cols, _) = problem(&mut rng, 3001, 3);
    // Each column contributes O(1) to b, so b's rounding errors do not dominate.
    let theta: Vec<f64> = [10.984, 73.225, 4.4755]
        .iter()
        .enumerate()
        .map(|(i, t)| t / scale(i))
        .collect();
    let b: Vec<f64> = (0..3001)
        .map(|k| (0..3).map(|i| cols[i][k] * theta[i]).sum())
        .collect();
    let e = least_squares(&cols, &b, &LsOptions::default()).unwrap();
    assert!(close(&e.theta, &theta, 1e-10), "{:?}", e.theta);
    assert_eq!(e.solver, "qr");
    assert!(e.residual_norm < 1e-10 * b.iter().map(|v| v * v).sum::<f64>().sqrt());
    assert!(
        e.cond >= 1.0 && e.cond < 1.2,
        "random columns are nearly orthogonal: {}",
        e.cond
    );
    for i in 0..3 {
        assert!((e.correlation[i][i] - 1.0).abs() < 1e-14);
    }
    assert!((e.shares.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    assert_eq!(e.active_bounds, vec![None; 3]);
    assert_eq!(e.rows_used, 3001);
}

#[test]
fn diagnostics_of_two_known_columns() {
    // Columns at 60 degrees: cosine 1/2, singular values sqrt(3/2), sqrt(1/2): cond sqrt(3).
    let cols = vec![vec![1.0, 0.0], vec![0.5, 0.75f64.sqrt()]];
    let e = least_squares(&cols, &[2.0, 0.0], &LsOptions::default()).unwrap();
    assert!((e.cond - 3f64.sqrt()).abs() < 1e-14);
    assert!((e.correlation[0][1] - 0.5).abs() < 1e-15);
    assert!((e.theta[0] - 2.0).abs() < 1e-14 && e.theta[1].abs() < 1e-14);
    assert!((e.shares[0] - 1.0).abs() < 1e-14);
    let e = least_squares(&cols, &[0.0, 0.0], &LsOptions::default()).unwrap();
    assert_eq!(
        (e.theta.clone(), e.shares.clone()),
        (vec![0.0, 0.0], vec![0.0, 0.0])
    );
}

#[test]
fn row_mask_ignores_rows() {
    let mut rng = Lcg(2);
    let (cols, _) = problem(&mut rng, 200, 3);
    // Each column contributes O(1) to b, so b's rounding errors do not dominate.
    let theta: Vec<f64> = [1.0, -2.0, 3.0]
        .iter()
        .enumerate()
        .map(|(i, t)| t / scale(i))
        .collect();
    let mut b: Vec<f64> = (0..200)
        .map(|k| (0..3).map(|i| cols[i][k] * theta[i]).sum())
        .collect();
    let mask: Vec<bool> = (0..200).map(|k| k % 7 != 3).collect();
    for k in (3..200).step_by(7) {
        b[k] += 1e3;
    }
    let opts = LsOptions {
        rows: Some(mask),
        ..Default::default()
    };
    let e = least_squares(&cols, &b, &opts).unwrap();
    assert!(close(&e.theta, &theta, 1e-10), "{:?}", e.theta);
    assert_eq!(e.rows_used, 200 - 29);
    let e_all = least_squares(&cols, &b, &LsOptions::default()).unwrap();
    assert!(!close(&e_all.theta, &theta, 1e-3));
    let bad = LsOptions {
        rows: Some(vec![true; 3]),
        ..Default::default()
    };
    assert!(matches!(
        least_squares(&cols, &b, &bad),
        Err(EstimateError::Dimension(_))
    ));
}

#[test]
fn rank_deficiency_names_the_columns() {
    let names = Some(vec!["J".to_string(), "D".to_string(), "Tc".to_string()]);
    let opts = LsOptions {
        names: names.clone(),
        ..Default::default()
    };
    let mut rng = Lcg(3);
    let (mut cols, b) = problem(&mut rng, 100, 3);
    let saved = cols[1].clone();
    cols[1] = vec![0.0; 100];
    match least_squares(&cols, &b, &opts) {
        Err(EstimateError::RankDeficient { columns, msg, .. }) => {
            assert_eq!(columns, vec![1]);
            assert!(msg.contains("column 1 (D) is zero"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    // Column 2 = 1e5 * column 0 (up to 1e-14): collinear, whatever the scales.
    cols[1] = saved;
    cols[2] = cols[0].iter().map(|v| 1e5 * v * (1.0 + 1e-14)).collect();
    match least_squares(&cols, &b, &opts) {
        Err(EstimateError::RankDeficient { columns, cond, msg }) => {
            assert_eq!(columns, vec![0, 2], "{msg}");
            assert!(cond > MAX_COND);
            assert!(msg.contains("column 0 (J), column 2 (Tc)"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    // The bounded path refuses it too.
    let opts = LsOptions {
        bounds: Some(Bounds {
            lower: vec![0.0; 3],
            upper: vec![1.0; 3],
        }),
        ..Default::default()
    };
    assert!(matches!(
        least_squares(&cols, &b, &opts),
        Err(EstimateError::RankDeficient { .. })
    ));
    // Fewer rows than columns.
    let short: Vec<Vec<f64>> = cols.iter().map(|c| c[..2].to_vec()).collect();
    assert!(least_squares(&short, &b[..2], &LsOptions::default()).is_err());
}

#[test]
fn non_finite_and_dimension_errors() {
    let cols = vec![vec![1.0, 2.0, 3.0], vec![1.0, f64::NAN, 0.0]];
    let e = least_squares(&cols, &[1.0, 2.0, 3.0], &LsOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "non-finite value in column 1 at row 1");
    let cols = vec![vec![1.0, 2.0, 3.0], vec![1.0, 0.0]];
    assert!(matches!(
        least_squares(&cols, &[1.0, 2.0, 3.0], &LsOptions::default()),
        Err(EstimateError::Dimension(_))
    ));
    assert!(least_squares(&[], &[1.0], &LsOptions::default()).is_err());
}

#[test]
fn bounded_equals_active_set_enumeration() {
    let mut rng = Lcg(4);
    let mut n_active = [0usize; 4];
    for trial in 0..300 {
        let p = 1 + trial % 3;
        let (cols, b) = problem(&mut rng, 40, p);
        let free = least_squares(&cols, &b, &LsOptions::default())
            .unwrap()
            .theta;
        // Boxes around the free solution, some cutting it off, some one-sided or absent.
        let (mut lo, mut hi) = (vec![0.0; p], vec![0.0; p]);
        for i in 0..p {
            let w = free[i].abs().max(1e-3);
            let c = free[i] + w * rng.next();
            let h = w * (0.5 + rng.next()).abs();
            lo[i] = if rng.next() < -0.8 {
                f64::NEG_INFINITY
            } else {
                c - h
            };
            hi[i] = if rng.next() < -0.8 {
                f64::INFINITY
            } else {
                c + h
            };
        }
        let opts = LsOptions {
            bounds: Some(Bounds {
                lower: lo.clone(),
                upper: hi.clone(),
            }),
            ..Default::default()
        };
        let e = least_squares(&cols, &b, &opts).unwrap();
        let exact = enumerate(&cols, &b, &lo, &hi);
        assert!(
            close(&e.theta, &exact, 1e-8),
            "trial {trial}: {:?} vs {exact:?}",
            e.theta
        );
        let finite = lo.iter().chain(&hi).any(|v| v.is_finite());
        assert!(e.solver.ends_with("polished") || !finite, "{}", e.solver);
        for i in 0..p {
            let on = match e.active_bounds[i] {
                Some(BoundSide::Lower) => e.theta[i] == lo[i],
                Some(BoundSide::Upper) => e.theta[i] == hi[i],
                Some(BoundSide::Fixed) => false,
                None => e.theta[i] > lo[i] && e.theta[i] < hi[i],
            };
            assert!(on, "trial {trial}: {:?}", e.active_bounds);
        }
        n_active[e.active_bounds.iter().filter(|a| a.is_some()).count()] += 1;
    }
    // The random boxes exercise every number of active bounds.
    assert!(n_active.iter().all(|&n| n > 0), "{n_active:?}");
}

#[test]
fn inactive_bounds_give_the_unbounded_solution() {
    let mut rng = Lcg(5);
    let (cols, b) = problem(&mut rng, 500, 3);
    let free = least_squares(&cols, &b, &LsOptions::default()).unwrap();
    let bounds = |lower: Vec<f64>, upper: Vec<f64>| LsOptions {
        bounds: Some(Bounds { lower, upper }),
        ..Default::default()
    };
    let lower: Vec<f64> = free.theta.iter().map(|t| t - 1e3 * t.abs()).collect();
    let upper: Vec<f64> = free.theta.iter().map(|t| t + 1e3 * t.abs()).collect();
    let e = least_squares(&cols, &b, &bounds(lower, upper)).unwrap();
    assert!(
        close(&e.theta, &free.theta, 1e-12),
        "{:?} {:?}",
        e.theta,
        free.theta
    );
    assert_eq!(e.active_bounds, vec![None; 3]);
    let inf = least_squares(
        &cols,
        &b,
        &bounds(vec![f64::NEG_INFINITY; 3], vec![f64::INFINITY; 3]),
    )
    .unwrap();
    assert!(close(&inf.theta, &free.theta, 1e-12));
    assert_eq!(inf.solver, "qr (no finite bounds)");
    // A fixed component: the others are the LS with it held.
    let t1 = 0.5 * free.theta[1];
    let e = least_squares(
        &cols,
        &b,
        &bounds(
            vec![f64::NEG_INFINITY, t1, f64::NEG_INFINITY],
            vec![f64::INFINITY, t1, f64::INFINITY],
        ),
    )
    .unwrap();
    let exact = enumerate(
        &cols,
        &b,
        &[f64::NEG_INFINITY, t1, f64::NEG_INFINITY],
        &[f64::INFINITY, t1, f64::INFINITY],
    );
    assert!(close(&e.theta, &exact, 1e-10));
    assert_eq!(e.active_bounds, vec![None, Some(BoundSide::Fixed), None]);
}

#[test]
fn infeasible_box_is_an_error() {
    let mut rng = Lcg(6);
    let (cols, b) = problem(&mut rng, 50, 3);
    let opts = |lower: Vec<f64>, upper: Vec<f64>| LsOptions {
        bounds: Some(Bounds { lower, upper }),
        names: Some(vec!["a".into(), "b".into(), "c".into()]),
        ..Default::default()
    };
    let e = least_squares(&cols, &b, &opts(vec![0.0, 2.0, 0.0], vec![1.0, 1.0, 1.0]));
    match e {
        Err(EstimateError::InfeasibleBounds {
            index,
            lower,
            upper,
            ..
        }) => {
            assert_eq!((index, lower, upper), (1, 2.0, 1.0));
        }
        other => panic!("{other:?}"),
    }
    let msg = least_squares(&cols, &b, &opts(vec![0.0, 2.0, 0.0], vec![1.0, 1.0, 1.0]))
        .unwrap_err()
        .to_string();
    assert_eq!(msg, "infeasible bounds on column 1 (b): lower 2 > upper 1");
    for (l, u) in [
        (f64::NAN, 1.0),
        (f64::INFINITY, f64::INFINITY),
        (0.0, f64::NEG_INFINITY),
    ] {
        assert!(matches!(
            least_squares(&cols, &b, &opts(vec![l, 0.0, 0.0], vec![u, 1.0, 1.0])),
            Err(EstimateError::InfeasibleBounds { index: 0, .. })
        ));
    }
    assert!(matches!(
        least_squares(&cols, &b, &opts(vec![0.0; 2], vec![1.0; 3])),
        Err(EstimateError::Dimension(_))
    ));
}

#[test]
fn a_million_rows() {
    let m = 1_000_000;
    let mut rng = Lcg(7);
    let (cols, _) = problem(&mut rng, m, 3);
    // Each column contributes O(1) to b, so b's rounding errors do not dominate.
    let theta: Vec<f64> = [1.0, 2.0, 3.0]
        .iter()
        .enumerate()
        .map(|(i, t)| t / scale(i))
        .collect();
    let b: Vec<f64> = (0..m)
        .map(|k| (0..3).map(|i| cols[i][k] * theta[i]).sum())
        .collect();
    let t0 = std::time::Instant::now();
    let e = least_squares(&cols, &b, &LsOptions::default()).unwrap();
    eprintln!("1e6 x 3 least squares: {:?}", t0.elapsed());
    assert!(close(&e.theta, &theta, 1e-10), "{:?}", e.theta);
}

#[test]
fn recovers_the_true_theta_from_the_proposed_regressor() {
    use crate::basis::BasisSet;
    use crate::reference::Reference;
    let theta = [10.984, 73.225, 4.4755];
    for n in 1..=6 {
        let sig = Reference::builtin(n).unwrap().sample(1e-3, 3000).unwrap();
        let cols = BasisSet::proposed()
            .columns(&sig, ballscrew_model::Params::default().x_mu)
            .unwrap();
        let b: Vec<f64> = (0..sig.len())
            .map(|k| (0..3).map(|i| cols[i][k] * theta[i]).sum())
            .collect();
        let opts = LsOptions {
            names: Some(BasisSet::proposed().parameter_names()),
            ..Default::default()
        };
        let e = least_squares(&cols, &b, &opts).unwrap();
        eprintln!(
            "ref{n}: unfiltered Psi cond {:.3}, friction share {:.3}",
            e.cond, e.shares[2]
        );
        assert!(close(&e.theta, &theta, 1e-10), "ref{n}: {:?}", e.theta);
    }
}

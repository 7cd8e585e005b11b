//! P-ILC basis functions Psi(r) (docs/protocol.md section 4, eqs. (16), (18), (19); the whole
//! set in docs/bases.md): a list per method (`BasisSet`), each entry a `BasisFn`.

mod functions;
mod set;

pub use functions::{BasisError, BasisFn, BasisSpecError, FN_NAMES};
pub use set::{Bases, BasisSet, EmptyBasisList};

/// Relative threshold below which r_dot counts as zero (rest): |r_dot| <= 1e-12 max|r_dot|.
pub const REST_REL_TOL: f64 = 1e-12;

/// Sign of r_dot with rest (|r_dot| <= 1e-12 max|r_dot|) as 0.
pub fn motion_sign(r_dot: &[f64]) -> Vec<f64> {
    let tol = REST_REL_TOL * r_dot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    r_dot
        .iter()
        .map(|&v| if v.abs() <= tol { 0.0 } else { v.signum() })
        .collect()
}

/// Friction basis function b_rf = sign(r_dot) min(2 x_r / x_mu - 1, 1) (eq. 18).
///
/// x_r is the travel since the last reversal: a reversal is at sample k when the nonzero sign
/// of r_dot differs from the last nonzero sign (rests in between do not count, nor does a start
/// from rest); from there x_r = |r - r[k-1]|. Before the first reversal x_r = x_mu/2 + |r - r\[0\]|,
/// so b_rf starts from 0.
pub fn b_rf(r: &[f64], r_dot: &[f64], x_mu: f64) -> Vec<f64> {
    assert!(x_mu > 0.0, "x_mu must be > 0");
    shaped_by_travel(r, r_dot, 0.5 * x_mu, |x_r| {
        (2.0 * x_r / x_mu - 1.0).min(1.0)
    })
}

/// The Dahl-shaped friction basis function: `b_dahl = sign(r_dot) (1 - 2 exp(-x_r / x_e))` with
/// `x_e = x_region / ln 40`, so it is within 5 % of +-1 after `x_region` of travel from a
/// reversal: the shape of the Dahl model (exponent 1) after a reversal from saturated friction,
/// where b_rf (17) is a ramp. x_r is b_rf's travel since the last reversal; before the first
/// it is `x_e ln 2 + |r - r[0]|`, so b_dahl starts from 0, as the Dahl model from T_f = 0.
pub fn b_dahl(r: &[f64], r_dot: &[f64], x_region: f64) -> Vec<f64> {
    assert!(x_region > 0.0, "x_region must be > 0");
    let (x_e, x_0) = dahl_constants(x_region);
    shaped_by_travel(r, r_dot, x_0, |x_r| 1.0 - 2.0 * (-x_r / x_e).exp())
}

/// `sign(r_dot) shape(x_r)` per sample, x_r the travel since the last reversal (b_rf's rule)
/// and `x_0 + |r - r[0]|` before the first.
fn shaped_by_travel(r: &[f64], r_dot: &[f64], x_0: f64, shape: impl Fn(f64) -> f64) -> Vec<f64> {
    assert_eq!(r.len(), r_dot.len(), "r and r_dot lengths differ");
    let sign = motion_sign(r_dot);
    let mut last = 0.0;
    let mut origin: Option<f64> = None; // r[k-1] at the last reversal
    sign.iter()
        .enumerate()
        .map(|(k, &s)| {
            if s != 0.0 {
                if last != 0.0 && s != last {
                    origin = Some(r[k - 1]);
                }
                last = s;
            }
            let x_r = match origin {
                Some(r0) => (r[k] - r0).abs(),
                None => x_0 + (r[k] - r[0]).abs(),
            };
            s * shape(x_r)
        })
        .collect()
}

/// `(x_e, x_e ln 2)` of [`b_dahl`] for `x_region` (the C export writes the same two doubles).
pub fn dahl_constants(x_region: f64) -> (f64, f64) {
    let x_e = x_region / 40f64.ln();
    (x_e, x_e * std::f64::consts::LN_2)
}

/// f = Psi theta (24).
pub fn feedforward(cols: &[Vec<f64>], theta: &[f64]) -> Vec<f64> {
    assert_eq!(
        cols.len(),
        theta.len(),
        "columns and theta differ in length"
    );
    let n = cols.first().map_or(0, Vec::len);
    (0..n)
        .map(|k| cols.iter().zip(theta).map(|(c, t)| c[k] * t).sum())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{RefSignal, Reference};

    const TS: f64 = 1e-3;
    const N: usize = 3000;
    fn xmu() -> f64 {
        ballscrew_model::Params::default().x_mu
    }

    fn sampled(n: u32) -> RefSignal {
        Reference::builtin(n).unwrap().sample(TS, N).unwrap()
    }

    #[test]
    fn names_units_and_serde() {
        assert_eq!(
            BasisSet::conventional().parameter_names(),
            ["J/(R K_T)", "D/(R K_T)"]
        );
        assert_eq!(
            BasisSet::proposed().parameter_units(),
            ["A s^2/m", "A s/m", "A"]
        );
        let toml_text = r#"
            conv-pilc = ["r_ddot", "r_dot"]
            prop-pilc = ["r_ddot", "r_dot", "b_rf", { fn = "b_rf", x_mu = 1e-5 },
                         { fn = "b_rf_sin", lambda = 2e-3 }, { fn = "column", name = "load" }]
        "#;
        let b: Bases = toml::from_str(toml_text).unwrap();
        assert_eq!(b.conv_pilc, BasisSet::conventional());
        let p = &b.prop_pilc;
        assert_eq!(
            p.parameter_names(),
            [
                "J/(R K_T)",
                "D/(R K_T)",
                "T_c/K_T",
                "T_c/K_T (2)",
                "k_rf_sin",
                "k_load"
            ]
        );
        assert_eq!(
            p.physical_indices(),
            [Some(0), Some(1), Some(2), None, None, None]
        );
        assert_eq!(p.parameter_units()[5], "A per unit of load");
        assert_eq!(p.user_columns(), ["load"]);
        // A round trip through TOML and JSON (summary.json keeps the settings).
        let back: Bases = toml::from_str(&toml::to_string(&b).unwrap()).unwrap();
        assert_eq!(back, b);
        let json = serde_json::to_string(&b).unwrap();
        assert!(
            json.contains(r#""r_ddot","r_dot","b_rf",{"fn":"b_rf","x_mu":0.00001}"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<Bases>(&json).unwrap(), b);
        assert_eq!(Bases::default().of(crate::method::Method::SIlc), None);
    }

    #[test]
    fn entry_errors_are_clear() {
        let err = |list: &str| {
            toml::from_str::<Bases>(&format!("prop-pilc = {list}"))
                .unwrap_err()
                .to_string()
        };
        for (list, says) in [
            (
                r#"["r_ddot", "jerk"]"#,
                "unknown basis function `jerk` (expected r_ddot, r_dot, b_rf, b_dahl, r_dddot",
            ),
            (
                r#"[{ fn = "b_rf_sin" }]"#,
                "basis function `b_rf_sin` needs `lambda`",
            ),
            (
                r#"[{ fn = "b_rf_cos", lambda = 0.0 }]"#,
                "`b_rf_cos`: lambda must be a positive number [m], got 0",
            ),
            (
                r#"[{ fn = "b_rf_sin", lambda = -1e-3 }]"#,
                "lambda must be a positive number [m], got -0.001",
            ),
            (
                r#"[{ fn = "b_rf", x_mu = -1e-6 }]"#,
                "`b_rf`: x_mu must be a positive number",
            ),
            (
                r#"[{ fn = "r_dot", lambda = 1e-3 }]"#,
                "`r_dot` has no setting `lambda` (it has none",
            ),
            (r#"[{ fn = "column" }]"#, "`column` needs `name`"),
            (r#"[{ fn = "b_rf", lamda = 1.0 }]"#, "unknown key `lamda`"),
            (r#"[{ lambda = 1.0 }]"#, "needs `fn`"),
            ("[]", "a bases list is empty"),
        ] {
            let e = err(list);
            assert!(e.contains(says), "{list}: {e}");
        }
        let e = toml::from_str::<Bases>("s-ilc = [\"r_dot\"]")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `s-ilc`"), "{e}");
    }

    #[test]
    fn ref1_shape_fig11c() {
        // Ref 1 moves up to 10 mm (t = 0.5 s), down to 0 (1 s), up (1.5 s), down (2 s).
        let sig = sampled(1);
        let b = b_rf(&sig.r, &sig.r_dot, xmu());
        assert_eq!(b[0], 0.0);
        // Rises from 0 and saturates at +1 once |r - r0| = x_mu/2 (t ~ 5 ms for Ref 1).
        let k_sat = sig.r.iter().position(|&r| r >= xmu() / 2.0).unwrap();
        assert_eq!(k_sat, 6);
        for (bk, rk) in b[1..k_sat].iter().zip(&sig.r[1..]) {
            assert!((bk - 2.0 * rk / xmu()).abs() < 1e-12 && *bk < 1.0);
        }
        assert!(b[k_sat..500].iter().all(|&v| v == 1.0));
        // r_dot = 0 at the turning points; after each, b goes monotonically from the old
        // level to the new one over x_mu of travel from the turning point.
        for (k_turn, from) in [(500, 1.0), (1000, -1.0), (1500, 1.0)] {
            assert_eq!(b[k_turn], 0.0);
            let step = 2.0 * (sig.r[k_turn + 1] - sig.r[k_turn]).abs() / xmu();
            assert!((b[k_turn + 1] - from * (1.0 - step)).abs() < 1e-12);
            let k_new = (k_turn + 1..k_turn + 500)
                .find(|&k| (sig.r[k] - sig.r[k_turn]).abs() >= xmu())
                .unwrap();
            assert!(
                b[k_new..k_turn + 500].iter().all(|&v| v == -from),
                "{k_turn}"
            );
            let ramp = &b[k_turn + 1..=k_new];
            assert!(
                ramp.windows(2).all(|w| (w[1] - w[0]) * from < 0.0),
                "{k_turn}"
            );
            assert!(ramp[..ramp.len() - 1].iter().all(|v| v.abs() < 1.0));
            eprintln!(
                "turn at {k_turn}: {} samples to reach {}",
                k_new - k_turn,
                -from
            );
        }
        // At rest from t = 2 s on.
        assert!(b[2000..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn zero_exactly_at_rest_and_continuous_across_reversals() {
        for n in 1..=6 {
            let sig = sampled(n);
            let b = b_rf(&sig.r, &sig.r_dot, xmu());
            let s = motion_sign(&sig.r_dot);
            let mut last: Option<usize> = None; // last sample in motion
            let (mut reversals, mut saturated) = (0, 0);
            for k in 0..=N {
                assert!(b[k].abs() <= 1.0);
                assert_eq!(b[k] == 0.0, s[k] == 0.0, "ref{n} k={k}");
                if s[k] == 0.0 {
                    continue;
                }
                if let Some(j) = last.filter(|&j| s[j] != s[k]) {
                    // At a reversal b restarts from the saturated old level -sign: continuous
                    // if b was saturated (not so after Ref 6's short strokes).
                    reversals += 1;
                    let step = 2.0 * (sig.r[k] - sig.r[k - 1]).abs() / xmu();
                    assert!((b[k] + s[k] * (1.0 - step)).abs() < 1e-12, "ref{n} k={k}");
                    saturated += usize::from(b[j].abs() == 1.0);
                }
                last = Some(k);
            }
            // Ref 1, 2, 3, 5: three reversals. Ref 4, 6: r_dot ~ sin x (5.5 - 6 sin^2 x),
            // x = 2 pi t, has 8 more sign changes, where sin^2 x = 11/12.
            let expect = [3, 3, 3, 11, 3, 11][n as usize - 1];
            assert_eq!(reversals, expect, "ref{n}");
            eprintln!("ref{n}: {reversals} reversals, {saturated} from saturated b_rf");
            if n <= 4 {
                assert_eq!(saturated, reversals, "ref{n}");
            }
        }
    }

    #[test]
    fn ref2_reversals_at_knots() {
        let sig = sampled(2);
        let b = b_rf(&sig.r, &sig.r_dot, xmu());
        // Every interior knot reverses the direction: up, down, up, down.
        for (k_knot, before, after) in [(800, 1.0, -1.0), (1400, -1.0, 1.0), (1900, 1.0, -1.0)] {
            assert_eq!(b[k_knot], 0.0, "rest at the knot {k_knot}");
            assert_eq!(b[k_knot - 1], before, "{k_knot}");
            // Right after the reversal b is still near the old friction level.
            assert!((b[k_knot + 1] - before).abs() < 1e-3, "{k_knot}");
            let k1 = (k_knot + 1..k_knot + 300).find(|&k| b[k] == after).unwrap();
            assert!((sig.r[k1] - sig.r[k_knot]).abs() >= xmu());
            assert!((sig.r[k1 - 1] - sig.r[k_knot]).abs() < xmu());
        }
    }

    #[test]
    fn knot_without_reversal_and_rest_between() {
        // Up, pause (rest for 0.5 s), up again, then down: the pause is not a reversal.
        let r = Reference::MinJerk {
            knots: vec![
                (0.0, 0.0),
                (1.0, 1e-3),
                (1.5, 1e-3),
                (2.0, 2e-3),
                (2.5, 0.0),
            ],
        };
        let sig = r.sample(TS, N).unwrap();
        let b = b_rf(&sig.r, &sig.r_dot, xmu());
        assert!(b[1000..=1500].iter().all(|&v| v == 0.0));
        assert_eq!(b[999], 1.0);
        assert_eq!(b[1501], 1.0, "moving on in the same direction keeps +1");
        // The reversal at k = 2001: b starts from the old level +1.
        assert!((b[2001] - (1.0 - 2.0 * (sig.r[2000] - sig.r[2001]) / xmu())).abs() < 1e-12);
        // A reversal across a rest: down, rest, up.
        let r = Reference::MinJerk {
            knots: vec![(0.0, 0.0), (1.0, -1e-3), (1.5, -1e-3), (2.0, 0.0)],
        };
        let sig = r.sample(TS, N).unwrap();
        let b = b_rf(&sig.r, &sig.r_dot, xmu());
        assert_eq!(b[999], -1.0);
        let dx = sig.r[1501] - sig.r[1500];
        assert!((b[1501] - (2.0 * dx / xmu() - 1.0)).abs() < 1e-12 && b[1501] < -0.99);
    }

    #[test]
    fn zero_reference_gives_zero() {
        let z = vec![0.0; 11];
        assert!(b_rf(&z, &z, xmu()).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn presets_give_the_paper_columns() {
        let sig = sampled(4);
        let c = BasisSet::conventional().columns(&sig, xmu()).unwrap();
        assert_eq!(c, vec![sig.r_ddot.clone(), sig.r_dot.clone()]);
        let p = BasisSet::proposed().columns(&sig, xmu()).unwrap();
        assert_eq!(p.len(), 3);
        assert_eq!(p[2], b_rf(&sig.r, &sig.r_dot, xmu()));
        let f = feedforward(&p, &[1.0, 2.0, 3.0]);
        assert_eq!(f[7], p[0][7] + 2.0 * p[1][7] + 3.0 * p[2][7]);
        let comp = BasisSet::proposed()
            .compensation(&p, &[1.0, 2.0, 3.0])
            .unwrap();
        assert_eq!(comp[7], 3.0 * p[2][7]);
        assert!(BasisSet::conventional()
            .compensation(&c, &[1.0, 2.0])
            .is_none());
    }
}

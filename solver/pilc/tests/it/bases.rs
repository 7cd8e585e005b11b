//! Every basis function against its definition on Ref. 1 (cosine) and Ref. 2 (minimum-jerk),
//! each computed here independently of `BasisFn::column`; the config errors of `[bases]`; and a
//! Case 1 run with a five-function list that learns.

use std::f64::consts::PI;

use pilc::basis::{b_rf, motion_sign, BasisFn, BasisSet};
use pilc::config::{Config, Method};
use pilc::plant::EmbeddedPlant;
use pilc::reference::{RefSignal, Reference};
use pilc::schedule::run_schedule;

const TS: f64 = 1e-3;
const N: usize = 3000;
const X_MU: f64 = 5e-6;

fn sampled(n: u32) -> RefSignal {
    Reference::builtin(n).unwrap().sample(TS, N).unwrap()
}

fn column(f: BasisFn, sig: &RefSignal) -> Vec<f64> {
    f.column(sig, X_MU).unwrap()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Largest |a - b| over the samples k where `keep(k)`, relative to the peak of |b|.
fn rel_diff(a: &[f64], b: &[f64], keep: impl Fn(usize) -> bool) -> f64 {
    let worst = (0..a.len())
        .filter(|&k| keep(k))
        .fold(0.0_f64, |m, k| m.max((a[k] - b[k]).abs()));
    worst / peak(b)
}

/// Samples of Ref. 2 whose 3-point stencil stays inside one minimum-jerk segment (the jerk
/// and snap jump at the knots, 0.8, 1.4, 1.9, 2.5 s, and at the start).
fn inside_segments(k: usize) -> bool {
    let knots = [0usize, 800, 1400, 1900, 2500];
    k > 0 && k < N && knots.iter().all(|&j| k.abs_diff(j) > 1)
}

/// Jerk and snap against central differences of the analytic r_ddot and r_dddot. Tolerance:
/// the truncation error h^2/6 of the central difference relative to the peak: for Ref. 1
/// (w = 2 pi) that is (2 pi h)^2 / 6 = 6.6e-6, for the quintic segments of Ref. 2 (shortest
/// 0.5 s) the jerk is quadratic in t and the difference of a cubic r_ddot exact to rounding;
/// 2e-5 bounds both.
#[test]
fn jerk_and_snap_are_the_derivatives_of_r_ddot() {
    for n in [1, 2] {
        let sig = sampled(n);
        let jerk = column(BasisFn::RDddot, &sig);
        let snap = column(BasisFn::RDdddot, &sig);
        let diff = |v: &[f64]| -> Vec<f64> {
            (0..v.len())
                .map(|k| match k {
                    0 => 0.0,
                    k if k == v.len() - 1 => 0.0,
                    k => (v[k + 1] - v[k - 1]) / (2.0 * TS),
                })
                .collect()
        };
        // Ref. 1 ends its motion at 2 s: keep samples whose stencil does not cross it.
        let keep = |k: usize| {
            if n == 1 {
                k > 0 && k < N && k.abs_diff(2000) > 1
            } else {
                inside_segments(k)
            }
        };
        let dj = rel_diff(&jerk, &diff(&sig.r_ddot), keep);
        let ds = rel_diff(&snap, &diff(&jerk), keep);
        eprintln!("ref{n}: jerk {dj:e}, snap {ds:e} from the central differences");
        assert!(dj < 2e-5 && ds < 2e-5, "ref{n}: {dj:e} {ds:e}");
        assert!(peak(&jerk) > 0.0 && peak(&snap) > 0.0);
    }
    // The definition in closed form for Ref. 1: r = a (1 - cos w t), jerk = -a w^3 sin w t.
    let sig = sampled(1);
    let (a, w) = (5e-3, 2.0 * PI);
    let jerk = column(BasisFn::RDddot, &sig);
    let snap = column(BasisFn::RDdddot, &sig);
    for k in [1, 137, 499, 1250, 1999] {
        let t = k as f64 * TS;
        assert!((jerk[k] + a * w.powi(3) * (w * t).sin()).abs() < 1e-12 * a * w.powi(3));
        assert!((snap[k] + a * w.powi(4) * (w * t).cos()).abs() < 1e-12 * a * w.powi(4));
    }
}

#[test]
fn sign_is_the_sign_of_r_dot_and_zero_at_rest() {
    for n in [1, 2] {
        let sig = sampled(n);
        let s = column(BasisFn::SignRDot, &sig);
        let tol = 1e-12 * peak(&sig.r_dot);
        for (k, (&v, &sk)) in sig.r_dot.iter().zip(&s).enumerate() {
            let want = if v.abs() <= tol { 0.0 } else { v.signum() };
            assert_eq!(sk, want, "ref{n} k={k}");
        }
        assert!(s.contains(&1.0) && s.contains(&-1.0) && s.contains(&0.0));
    }
}

/// b_rf_sin / b_rf_cos = b_rf * sin / cos(2 pi r / lambda), pointwise. The same operations in
/// the same order: equal to the last bit.
#[test]
fn periodic_terms_are_b_rf_times_the_wave_of_r() {
    let lambda = 2e-3;
    for n in [1, 2] {
        let sig = sampled(n);
        let b = b_rf(&sig.r, &sig.r_dot, X_MU);
        let sin = column(BasisFn::BRfSin { lambda, x_mu: None }, &sig);
        let cos = column(BasisFn::BRfCos { lambda, x_mu: None }, &sig);
        for k in 0..=N {
            let phase = 2.0 * PI * sig.r[k] / lambda;
            assert_eq!(sin[k], b[k] * phase.sin(), "ref{n} k={k}");
            assert_eq!(cos[k], b[k] * phase.cos(), "ref{n} k={k}");
        }
        // Ref. 1 travels 10 mm: five periods of 2 mm, so the terms take both signs.
        assert!(peak(&sin) > 0.9 && sin.iter().any(|&v| v < -0.9));
        // A b_rf with its own x_mu uses it.
        let own = column(BasisFn::BRf { x_mu: Some(2e-5) }, &sig);
        assert_eq!(own, b_rf(&sig.r, &sig.r_dot, 2e-5));
        assert_ne!(own, b);
        let own_sin = column(
            BasisFn::BRfSin {
                lambda,
                x_mu: Some(2e-5),
            },
            &sig,
        );
        assert_eq!(
            own_sin[700],
            own[700] * (2.0 * PI * sig.r[700] / lambda).sin()
        );
        assert_eq!(motion_sign(&sig.r_dot), column(BasisFn::SignRDot, &sig));
    }
}

/// b_dahl = s (1 - 2 exp(-x_r / x_e)), x_e = x_region / ln 40, against an implementation here
/// that finds the reversals from the sign changes of r_dot itself. The formula is the same
/// expression: equal to 1e-15 (the travel may round differently). Also its defining points:
/// 0 at the start (the Dahl model from T_f = 0), -0.95 after x_region of travel from a
/// reversal (the truth's 5 % criterion), and |b_dahl| <= 1 everywhere.
#[test]
fn b_dahl_is_the_dahl_shape_of_the_travel_since_the_last_reversal() {
    let x_region = 10e-6;
    let x_e = x_region / 40f64.ln();
    for n in [1, 2] {
        let sig = sampled(n);
        let got = column(
            BasisFn::BDahl {
                x_region: Some(x_region),
            },
            &sig,
        );
        let tol = 1e-12 * peak(&sig.r_dot);
        let (mut last, mut origin) = (0.0, None::<f64>);
        let mut reversals = 0;
        for (k, (&v, &g)) in sig.r_dot.iter().zip(&got).enumerate() {
            let s = if v.abs() <= tol { 0.0 } else { v.signum() };
            if s != 0.0 && last != 0.0 && s != last {
                origin = Some(sig.r[k - 1]);
                reversals += 1;
            }
            if s != 0.0 {
                last = s;
            }
            let x_r = match origin {
                Some(o) => (sig.r[k] - o).abs(),
                None => x_e * std::f64::consts::LN_2 + (sig.r[k] - sig.r[0]).abs(),
            };
            let want = s * (1.0 - 2.0 * (-x_r / x_e).exp());
            assert!((g - want).abs() <= 1e-15, "ref{n} k={k}: {g} vs {want}");
            assert!(g.abs() <= 1.0);
        }
        assert!(reversals > 0, "ref{n} reverses");
        assert_eq!(got[0], 0.0);
    }
    // The 5 % criterion of the Dahl truth: 0.95 after x_region from a reversal, in closed form.
    let r: Vec<f64> = (0..=30)
        .map(|k| k as f64 * 1e-6)
        .chain((0..=20).map(|k| 30e-6 - k as f64 * 1e-6))
        .collect();
    let mut r_dot: Vec<f64> = r.windows(2).map(|w| (w[1] - w[0]) / TS).collect();
    r_dot.push(-1e-3);
    let b = pilc::basis::b_dahl(&r, &r_dot, x_region);
    // The reversal is at sample 31 (r_dot turns negative); travel counts from r[30] = 30 um.
    let at = 31 + 10; // r = 20 um: 10 um of travel
    assert!((b[at] + 0.95).abs() < 1e-12, "{}", b[at]);
}

/// A user column of a CSV reference: the CSV values where the grid meets the table's rows,
/// linear interpolation between them, as r is sampled.
#[test]
fn user_column_is_the_csv_column_sampled_as_r() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("r.csv");
    // Rows every 2 ms: the grid (1 ms) meets every second one, halfway between the others.
    let mut text = String::from("t,r,load\n");
    let rows = 1501;
    for i in 0..rows {
        let t = 2e-3 * i as f64;
        let _ = std::fmt::Write::write_fmt(
            &mut text,
            format_args!("{t},{},{}\n", 1e-3 * (t * 2.0).sin(), 3.0 * t * t - 1.0),
        );
    }
    std::fs::write(&path, text).unwrap();
    let sig = Reference::Csv { path: path.clone() }.sample(TS, N).unwrap();
    let load = column(
        BasisFn::Column {
            name: "load".into(),
        },
        &sig,
    );
    for k in (0..=N).step_by(2) {
        let t = 1e-3 * k as f64;
        assert!((load[k] - (3.0 * t * t - 1.0)).abs() < 1e-12, "k={k}");
    }
    for k in (1..N).step_by(2) {
        assert!(
            (load[k] - 0.5 * (load[k - 1] + load[k + 1])).abs() < 1e-12,
            "k={k}"
        );
    }
    // A column the CSV does not have: a clear error naming what it has.
    let e = BasisFn::Column {
        name: "force".into(),
    }
    .column(&sig, X_MU)
    .unwrap_err()
    .to_string();
    assert!(e.contains("`force`") && e.contains("only load"), "{e}");
    // The learner refuses it before any trial, naming the reference.
    let toml = format!(
        "methods = [\"prop-pilc\"]\nschedule = [{{ reference = \"mine\", trials = 1 }}]\n\
         [references]\nmine = {{ kind = \"csv\", path = {path:?} }}\n\
         [bases]\nprop-pilc = [\"r_ddot\", {{ fn = \"column\", name = \"force\" }}]\n"
    );
    let config = Config::from_toml(&toml).unwrap();
    let e = pilc::error::chain(&pilc::learner::Learner::new(config).err().unwrap());
    assert!(
        e.contains("prop-pilc on reference `mine`") && e.contains("`force`"),
        "{e}"
    );
}

fn config_error(toml: &str) -> String {
    pilc::error::chain(&Config::from_toml(toml).unwrap_err())
}

#[test]
fn config_errors_are_clear() {
    for (toml, says) in [
        (
            "[bases]\nprop-pilc = [\"r_ddot\", \"jerk\"]",
            "unknown basis function `jerk` (expected r_ddot, r_dot, b_rf, b_dahl, r_dddot, \
             r_ddddot, sign_r_dot, b_rf_sin, b_rf_cos, column)",
        ),
        (
            "[bases]\nprop-pilc = [{ fn = \"b_rf_sin\" }]",
            "basis function `b_rf_sin` needs `lambda`",
        ),
        (
            "[bases]\nprop-pilc = [{ fn = \"b_rf_cos\", lambda = 0.0 }]",
            "lambda must be a positive number [m], got 0",
        ),
        (
            "[bases]\nprop-pilc = [{ fn = \"b_rf_sin\", lambda = -2e-3 }]",
            "lambda must be a positive number [m], got -0.002",
        ),
        ("[bases]\nconv-pilc = []", "a bases list is empty"),
        (
            "[bases]\nprop-pilc = [\"r_ddot\", { fn = \"column\", name = \"load\" }]",
            "[bases] prop-pilc has the user column `load`, but reference `ref1` is not a CSV \
             table and has no user column",
        ),
        (
            "methods = [\"prop-pilc\"]\n[estimator]\nbounds = { lower = [0, 0, 0], upper = [20, 100, 10] }\n\
             [bases]\nprop-pilc = [\"r_ddot\", \"r_dot\", \"b_rf\", \"r_dddot\"]",
            "estimator bounds have 3 lower and 3 upper values, but prop-pilc has 4 basis \
             functions (r_ddot, r_dot, b_rf, r_dddot): give one value per entry",
        ),
    ] {
        let e = config_error(toml);
        assert!(e.contains(says), "{toml}\n=> {e}");
    }
    // The same bounds fit a list of three, and a method that does not run is not checked.
    let fits = "methods = [\"prop-pilc\"]\n[estimator]\nbounds = { lower = [0.0, 0.0, 0.0], \
                upper = [20.0, 100.0, 10.0] }\n[bases]\nconv-pilc = [\"r_dot\"]";
    Config::from_toml(fits).unwrap();
}

/// The physical and nominal presets map by kind: free where a component may take either sign.
#[test]
fn bounds_presets_map_by_function_kind() {
    let toml = "[bases]\nprop-pilc = [\"r_dddot\", \"r_ddot\", \"b_rf\", \
                { fn = \"b_rf_sin\", lambda = 2e-3 }, \"sign_r_dot\"]";
    let config = Config::from_toml(toml).unwrap();
    let set = config.bases.of(Method::PropPilc).unwrap();
    let mut est = config.estimator.clone();
    est.bounds = Some(pilc::estimator::BoundsSpec::Preset("nominal:10".into()));
    let b = est
        .bounds_for(set, "prop-pilc", &config.nominal)
        .unwrap()
        .unwrap();
    let th = config.nominal.theta();
    assert_eq!(b.lower[0], f64::NEG_INFINITY);
    assert_eq!(b.lower[1], th[0] * 0.9);
    assert_eq!(b.upper[1], th[0] * 1.1);
    assert_eq!((b.lower[2], b.upper[2]), (0.0, f64::INFINITY));
    assert_eq!(b.lower[3], f64::NEG_INFINITY);
    assert_eq!(b.lower[4], 0.0);
}

/// Case 1 with prop-pilc = [r_ddot, r_dot, b_rf, b_rf_sin, b_rf_cos] on the ideal plant: theta
/// has five components named after the list, the first three near the truth, the periodic
/// ones near 0 (the plant's friction has no ripple), and the RMS not worse than the default
/// list's by more than 0.1 % in any trial (measured: at most 0.01 %, in trial 2: two more
/// columns fit a little more of the transient in f~).
#[test]
fn five_functions_learn_on_case_1() {
    let five = "methods = [\"prop-pilc\"]\n[bases]\nprop-pilc = [\"r_ddot\", \"r_dot\", \"b_rf\", \
                { fn = \"b_rf_sin\", lambda = 2e-3 }, { fn = \"b_rf_cos\", lambda = 2e-3 }]";
    let five = Config::from_toml(five).unwrap();
    let mut default = Config::case(1).unwrap();
    default.methods = vec![Method::PropPilc];
    let run = |c: &Config| {
        let mut plant = EmbeddedPlant::new(&c.plant).unwrap();
        run_schedule(c, &mut plant, |_| {}).unwrap().summary
    };
    let (s5, s3) = (run(&five), run(&default));
    assert!(s5.completed && s3.completed);
    assert_eq!(
        s5.method_parameters[&Method::PropPilc]
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>(),
        ["J/(R K_T)", "D/(R K_T)", "T_c/K_T", "k_rf_sin", "k_rf_cos"]
    );
    let truth = s5.theta_true.unwrap();
    for (t5, t3) in s5
        .trials(Method::PropPilc)
        .iter()
        .zip(s3.trials(Method::PropPilc))
    {
        let th = t5.theta_next.as_ref().unwrap();
        assert_eq!(th.len(), 5);
        eprintln!(
            "trial {}: RMS {:.4} um (default list {:.4} um), theta {th:.4?}",
            t5.trial,
            t5.rms_m * 1e6,
            t3.rms_m * 1e6
        );
        assert!(t5.rms_m <= 1.001 * t3.rms_m, "trial {}", t5.trial);
        // The three physical components stay where the default list puts them, the periodic
        // weights are below 1 % of the Coulomb level.
        let th3 = t3.theta_next.as_ref().unwrap();
        for k in 0..3 {
            assert!(
                (th[k] - th3[k]).abs() < 0.02 * th3[k].abs(),
                "{th:?} {th3:?}"
            );
        }
        assert!(
            th[3].abs() < 0.01 * truth[2] && th[4].abs() < 0.01 * truth[2],
            "{th:?}"
        );
    }
}

#[test]
fn presets_are_the_defaults() {
    let c = Config::case(1).unwrap();
    assert_eq!(
        c.bases.of(Method::ConvPilc),
        Some(&BasisSet::conventional())
    );
    assert_eq!(c.bases.of(Method::PropPilc), Some(&BasisSet::proposed()));
    // Written and read back through the config file.
    assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
}

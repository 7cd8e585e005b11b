//! The experiment-like effects (docs/protocol.md, "Experiment preset"), each against a check
//! that does not reuse the code under test: encoder quanta counted on the output, noise
//! recovered from the speed it causes, ripple fitted on the friction output, the resonance
//! measured by sine excitation, and the generic integrator against the rigid path.
use crate::common::*;
use ballscrew_model::{FrictionModel, Params, Plant, State, STATE_LEN};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Least squares `y ~ X c` (columns of X given), by nalgebra's SVD.
fn fit(cols: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let x = DMatrix::from_fn(y.len(), cols.len(), |r, c| cols[c][r]);
    let c = x
        .svd(true, true)
        .solve(&DVector::from_column_slice(y), 1e-14)
        .unwrap();
    c.iter().copied().collect()
}

/// A slow ramp (about 1 um/s, 10 samples per quantum): every output is an exact multiple
/// n q of q_enc, within q/2 of the true position, and successive distinct outputs are one
/// quantum apart (n + 1), so x moves in steps of exactly q.
#[test]
fn encoder_outputs_whole_quanta() {
    let q = 10e-9;
    let p = Params {
        q_enc: q,
        friction: FrictionModel::None,
        ..Params::default()
    };
    let mut plant = Plant::new(p).unwrap();
    // Steady speed R K_T i / D = 1e-6 m/s.
    let i = 1e-6 * p.d / (p.r * p.k_t);
    let mut prev: Option<f64> = None;
    let mut steps = 0;
    for _ in 0..5000 {
        plant.advance(i, 0.0, TS).unwrap();
        let x = plant.x();
        let n = (x / q).round();
        assert_eq!(x, n * q, "x = {x:e} is not a whole number of quanta");
        assert!((x - plant.x_true()).abs() <= 0.5 * q * (1.0 + 1e-9));
        if let Some(m) = prev {
            assert!(n == m || n == m + 1.0, "jump from {m} to {n} quanta");
            if n == m + 1.0 {
                steps += 1;
            }
        }
        prev = Some(n);
    }
    assert!(steps > 300, "the ramp crossed {steps} quanta");
    // Off: the output is the true position.
    let mut ideal = Plant::new(Params { q_enc: 0.0, ..p }).unwrap();
    ideal.advance(i, 0.0, 0.37).unwrap();
    assert_eq!(ideal.x(), ideal.x_true());
}

/// The current noise, recovered from the motion it causes: frictionless, D = 0, i = 0, so
/// over each step w gains exactly K_T n_k h / J (RK4 is exact for a constant acceleration; the
/// rounding is ~1e-14 of a sample). Over 1e5 samples the standard deviation is within 3 % of
/// noise_std (the estimate's own spread is 0.2 %) and the mean within 3 sigma / sqrt(n).
#[test]
fn current_noise_statistics() {
    let sd = 0.02;
    let p = Params {
        noise_std: sd,
        noise_seed: 7,
        t_c: 0.0,
        d: 0.0,
        ..Params::default()
    };
    let mut plant = Plant::new(p).unwrap();
    let n = 100_000;
    let mut samples = Vec::with_capacity(n);
    let mut v = plant.v();
    for _ in 0..n {
        plant.advance(0.0, 0.0, TS).unwrap();
        let v1 = plant.v();
        samples.push((v1 - v) / p.r * p.j / (p.k_t * TS));
        v = v1;
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let std = var.sqrt();
    assert!((std / sd - 1.0).abs() < 0.03, "std {std} vs {sd}");
    assert!(mean.abs() < 3.0 * sd / (n as f64).sqrt(), "mean {mean}");
    // Not a constant or a repeated value: successive samples are uncorrelated (|r| < 4/sqrt(n)).
    let lag1 = samples
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / ((n - 1) as f64 * var);
    assert!(
        lag1.abs() < 4.0 / (n as f64).sqrt(),
        "lag-1 correlation {lag1}"
    );
}

/// Closed loop on reference 1 for 3 s through the (quantised) output x: a PD law of 10 Hz
/// bandwidth, damping 0.7 (20 Hz, as `pd_run`, excites the 150 Hz mode of the experiment
/// preset into instability). Returns the true position at every 1 ms.
fn pd_10hz(p: Params) -> Vec<f64> {
    let mut plant = Plant::new(p).unwrap();
    let m = p.j / (p.r * p.k_t);
    let wn = 2.0 * PI * 10.0;
    let (kp, kd) = (m * wn * wn, 2.0 * 0.7 * wn * m);
    let mut xs = vec![];
    let mut e_prev = 0.0;
    for k in 0..N {
        let e = ref1(k as f64 * TS) - plant.x();
        let i = kp * e + kd * (e - e_prev) / TS;
        e_prev = e;
        plant.advance(i, 0.0, TS).unwrap();
        xs.push(plant.x_true());
    }
    let err = xs
        .iter()
        .enumerate()
        .map(|(k, x)| (x - ref1((k + 1) as f64 * TS)).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-3, "the loop does not track: max error {err:e} m");
    xs
}

/// x over a closed-loop trial of the experiment preset with the given seed.
fn experiment_trial(seed: i32) -> Vec<f64> {
    pd_10hz(Params {
        noise_seed: seed,
        ..Params::experiment()
    })
}

/// Reproducible bitwise for a seed, different for another; noise_std = 0 draws nothing.
#[test]
fn noise_is_seeded() {
    let a = experiment_trial(16);
    assert_eq!(a, experiment_trial(16));
    let b = experiment_trial(17);
    assert!(
        max_abs_diff(&a, &b) > 1e-8,
        "seeds 16 and 17 gave the same run"
    );
    let quiet = Params {
        noise_std: 0.0,
        ..Params::experiment()
    };
    assert_eq!(
        pd_10hz(quiet),
        pd_10hz(Params {
            noise_seed: 3,
            ..quiet
        })
    );
}

/// The seed's streams: stream 0 is the plant's default (a new plant draws from it), another
/// stream gives other noise, and a stream set before a reset survives it (it is an input,
/// not state) and repeats bitwise.
#[test]
fn noise_streams_are_independent_and_survive_a_reset() {
    let p = Params::experiment();
    let draws = |plant: &mut Plant| -> Vec<f64> {
        (0..200)
            .map(|_| {
                plant.advance(0.0, 0.0, TS).unwrap();
                plant.x_true()
            })
            .collect()
    };
    let mut fresh = Plant::new(p).unwrap();
    let stream0 = draws(&mut fresh);
    let mut plant = Plant::new(p).unwrap();
    plant.set_noise_stream(0);
    assert_eq!(draws(&mut plant), stream0);
    plant.set_noise_stream(1);
    plant.reset();
    assert_eq!(plant.noise_stream(), 1);
    let stream1 = draws(&mut plant);
    assert!(max_abs_diff(&stream0, &stream1) > 0.0);
    plant.reset();
    assert_eq!(draws(&mut plant), stream1);
}

/// A state saved mid-trial (branch, motor side and noise position) continues bitwise the same
/// in another plant; the array form rejects a noise position that is no whole word count.
#[test]
fn experiment_state_round_trip() {
    let p = Params::experiment();
    let mut plant = Plant::new(p).unwrap();
    for k in 0..700 {
        plant
            .advance(4.0 * (k as f64 * 0.01).sin(), 0.0, TS)
            .unwrap();
    }
    let st = *plant.state();
    assert!(st.noise_pos > 0.0 && st.th_m != st.th && st.branch.dir != 0.0);
    let a: [f64; STATE_LEN] = st.to_array();
    assert_eq!(State::from_array(&a).unwrap(), st);
    let mut other = Plant::new(p).unwrap();
    other.set_state(State::from_array(&a).unwrap());
    for _ in 0..300 {
        plant.advance(-2.0, 0.1, TS).unwrap();
        other.advance(-2.0, 0.1, TS).unwrap();
        assert_eq!(plant.state(), other.state());
        assert_eq!(plant.x(), other.x());
    }
    for bad in [-4.0, 2.5, 1e300] {
        let mut b = a;
        b[8] = bad;
        assert!(
            State::from_array(&b).is_err(),
            "accepted noise position {bad}"
        );
    }
    // A rejected step leaves the noise where it was.
    let before = *plant.state();
    assert!(plant.advance(f64::NAN, 0.0, TS).is_err());
    assert!(plant.advance(1.0, 0.0, -1.0).is_err());
    assert_eq!(*plant.state(), before);
}

/// Closed loop on a ramp at 1 mm/s over 5 mm (2.5 ripple wavelengths): once in region 2
/// (past 0.2 mm), T_f = T_c (1 + a sin(2 pi x / lambda)) point by point, and a least-squares
/// fit of T_f on [1, sin, cos] of 2 pi x / lambda gives the amplitude a within 1 % and no
/// cosine part.
#[test]
fn coulomb_ripple_follows_position() {
    let (a, lambda) = (0.08, 2e-3);
    let p = Params {
        ripple_amplitude: a,
        ripple_wavelength: lambda,
        ..Params::default()
    };
    let mut plant = Plant::new(p).unwrap();
    let m = p.j / (p.r * p.k_t);
    let wn = 2.0 * PI * 30.0;
    let (kp, kd) = (m * wn * wn, 2.0 * 0.7 * wn * m);
    let speed = 1e-3;
    let (mut xs, mut tfs) = (vec![], vec![]);
    let mut e_prev = 0.0;
    for k in 0..5000 {
        let t = k as f64 * TS;
        let e = speed * t - plant.x();
        let i = kp * e + kd * (e - e_prev) / TS + p.t_c / p.k_t;
        e_prev = e;
        plant.advance(i, 0.0, TS).unwrap();
        let x = plant.x();
        if x > 2e-4 {
            assert!(plant.v() > 0.0, "the ramp reversed at x = {x}");
            let expect = p.t_c * (1.0 + a * (2.0 * PI * x / lambda).sin());
            let tf = plant.friction_torque();
            assert!(
                (tf - expect).abs() < 1e-9 * p.t_c,
                "x = {x}: {tf} vs {expect}"
            );
            xs.push(x);
            tfs.push(tf);
        }
    }
    let ph: Vec<f64> = xs.iter().map(|x| 2.0 * PI * x / lambda).collect();
    let c = fit(
        &[
            vec![1.0; ph.len()],
            ph.iter().map(|v| v.sin()).collect(),
            ph.iter().map(|v| v.cos()).collect(),
        ],
        &tfs,
    );
    let amp = c[1].hypot(c[2]) / c[0];
    assert!((amp / a - 1.0).abs() < 0.01, "fitted amplitude {amp}");
    assert!((c[0] / p.t_c - 1.0).abs() < 0.01 && c[2].abs() < 0.01 * a * p.t_c);
}

/// |x/i| of the frictionless plant (T_c = 0, D = 0, so the rigid-body part is a pure double
/// integrator, removed by fitting [1, t] beside [sin, cos]) at `f` Hz, from 0.5 s of
/// simulation at 10 kHz; the fit window starts after 0.3 s, when the resonance's transient
/// (time constant 1/(zeta w_r) = 35 ms) has decayed below 2e-4.
fn gain(p: Params, f: f64) -> f64 {
    let mut plant = Plant::new(p).unwrap();
    let h = 1e-4;
    let (mut t, mut x) = (vec![], vec![]);
    for k in 0..5000 {
        let tk = k as f64 * h;
        plant.advance((2.0 * PI * f * tk).sin(), 0.0, h).unwrap();
        if k >= 3000 {
            t.push(tk + h);
            x.push(plant.x());
        }
    }
    let c = fit(
        &[
            vec![1.0; t.len()],
            t.clone(),
            t.iter().map(|t| (2.0 * PI * f * t).sin()).collect(),
            t.iter().map(|t| (2.0 * PI * f * t).cos()).collect(),
        ],
        &x,
    );
    c[2].hypot(c[3])
}

/// The resonance of the flexible drive train, measured: |x/i| over 120..180 Hz in 1 Hz steps
/// has its maximum at 150 Hz within 2 % (parabolic interpolation of the peak), stands at least
/// 5x above the rigid stage's gain there, and the rigid stage has no peak at all.
#[test]
fn resonance_at_f_res() {
    let flex = Params {
        t_c: 0.0,
        d: 0.0,
        noise_std: 0.0,
        q_enc: 0.0,
        ..Params::experiment()
    };
    let freqs: Vec<f64> = (120..=180).map(f64::from).collect();
    let g: Vec<f64> = freqs.iter().map(|&f| gain(flex, f)).collect();
    let k = (0..g.len()).max_by(|&a, &b| g[a].total_cmp(&g[b])).unwrap();
    assert!(k > 0 && k < g.len() - 1, "no interior peak: {g:?}");
    let (a, b, c) = (g[k - 1], g[k], g[k + 1]);
    let f_peak = freqs[k] + 0.5 * (a - c) / (a - 2.0 * b + c);
    assert!((f_peak / 150.0 - 1.0).abs() < 0.02, "peak at {f_peak} Hz");
    let rigid = Params { f_res: 0.0, ..flex };
    let g_rigid: Vec<f64> = freqs.iter().map(|&f| gain(rigid, f)).collect();
    assert!(b > 5.0 * g_rigid[k], "peak {b:e} vs rigid {:e}", g_rigid[k]);
    assert!(
        g_rigid.windows(2).all(|w| w[1] < w[0]),
        "rigid gain not falling"
    );
    // The rigid stage's gain is R K_T / (J w^2) to 1 % (D = 0): the fit measures what it should.
    let w = 2.0 * PI * 150.0;
    let want = rigid.r * rigid.k_t / (rigid.j * w * w);
    assert!(
        (g_rigid[30] / want - 1.0).abs() < 0.01,
        "{} vs {want}",
        g_rigid[30]
    );
}

/// The generic integrator with a vanishing ripple (a = 1e-12) reproduces the rigid path on
/// every friction law, open and closed loop, to 1e-12 m: same events, same branches.
#[test]
fn generic_path_matches_rigid_path() {
    for friction in FrictionModel::ALL {
        let p = params(friction, 2e-4);
        let tiny = Params {
            ripple_amplitude: 1e-12,
            ..p
        };
        for run in [sine_run, pd_run] {
            let d = max_abs_diff(&run(p), &run(tiny));
            assert!(d < 1e-12, "{friction:?}: {d:e} m");
        }
    }
}

/// A very stiff drive train (2 kHz, well damped) moves like the rigid stage: within 1e-7 m
/// over the closed-loop trial (the twist under ~10 N m is k^-1 T ~ 1e-7 rad, 2e-10 m).
#[test]
fn stiff_drive_train_is_rigid() {
    for friction in FrictionModel::ALL {
        let p = params(friction, 1e-5);
        let stiff = Params {
            j_m: 0.010,
            f_res: 2000.0,
            zeta_res: 0.5,
            ..p
        };
        let d = max_abs_diff(&pd_run(p), &pd_run(stiff));
        assert!(d < 1e-7, "{friction:?}: {d:e} m");
    }
}

/// Sub-step convergence on the experiment preset (noise on, seed fixed, closed loop through
/// the quantised encoder, 3 s): halving max_substep changes the true position by < 1e-9 m.
#[test]
fn experiment_substep_convergence() {
    let p = Params::experiment();
    let run = pd_10hz;
    let base = run(p);
    let half = run(Params {
        max_substep: p.max_substep / 2.0,
        ..p
    });
    let d = max_abs_diff(&base, &half);
    eprintln!(
        "experiment preset: halving max_substep {:e} changes x by {d:e} m",
        p.max_substep
    );
    assert!(d < 1e-9, "{d:e} m");
}

/// Validation of the new parameters.
#[test]
fn effect_parameters_are_validated() {
    assert!(Params::experiment().validate().is_ok());
    let d = Params::default();
    assert_eq!(
        (d.f_res, d.q_enc, d.noise_std, d.ripple_amplitude),
        (0.0, 0.0, 0.0, 0.0),
        "every effect is off by default"
    );
    let bad: [fn(&mut Params); 12] = [
        |p| p.q_enc = -1e-9,
        |p| p.q_enc = f64::NAN,
        |p| p.noise_std = -0.1,
        |p| p.zeta_res = -0.01,
        |p| p.f_res = -1.0,
        |p| p.f_res = f64::INFINITY,
        |p| p.j_m = p.j,
        |p| p.j_m = 0.0,
        |p| p.ripple_amplitude = 1.0,
        |p| p.ripple_amplitude = -0.1,
        |p| p.ripple_wavelength = 0.0,
        |p| p.ripple_wavelength = f64::NAN,
    ];
    for f in bad {
        let mut q = Params::experiment();
        f(&mut q);
        assert!(q.validate().is_err(), "accepted {q:?}");
        assert!(Plant::new(q).is_err());
    }
    // J_m is free while the drive train is rigid.
    assert!(Params { j_m: 1.0, ..d }.validate().is_ok());
    let t = Params::experiment().two_inertia().unwrap();
    assert_eq!((t.j_m, t.j_l), (0.010, 0.015 - 0.010));
}

//! Requirements on the plant (see the design notes in the crate's lib.rs).
use crate::common::*;
use ballscrew_model::{
    Branch, FrictionModel, Params, Plant, State, DEFAULT_MAX_SUBSTEP, STATE_LEN,
};

/// Without friction the plant is `J th'' + D th' = K_T i`. RK4 at the default
/// sub-step has a relative error ~ (h/tau)^4 ~ 2e-13 (tau = J/D = 0.15 s), and x reaches 4e-2 m,
/// so 1e-12 m holds with margin yet fails with a wrong equation or a step ~3x too coarse.
#[test]
fn no_friction_matches_closed_form() {
    let p = params(FrictionModel::None, DEFAULT_MAX_SUBSTEP);
    let mut plant = Plant::new(p).unwrap();
    let i = 1.0;
    let tau = p.j / p.d;
    let mut worst: f64 = 0.0;
    for k in 1..=N {
        plant.advance(i, 0.0, TS).unwrap();
        let t = k as f64 * TS;
        let th = p.k_t * i / p.d * (t - tau * (1.0 - (-t / tau).exp()));
        worst = worst.max((plant.x() - p.r * th).abs());
        assert_eq!(plant.friction_torque(), 0.0);
    }
    assert!(worst < 1e-12, "max |x - closed form| = {worst:e} m");
    assert!(
        plant.x() > 0.03,
        "the run moved the stage: x = {}",
        plant.x()
    );
}

/// After a reversal from saturated friction the Dahl friction is within 5 % of
/// `s T_c` from x_region = 10 um of travel on, and not yet within 5 % before 9 um (the bound is
/// `2 T_c 40^(-travel/x_region)`, 7.2 % at 9 um). A +-20 A square current (K_T i = 14.3 N m >> T_c)
/// makes each branch monotone over many x_region, sampled every 10 us. 1e-12 m of slack in the
/// travel covers rounding in x only.
#[test]
fn dahl_region_width() {
    let p = params(FrictionModel::Dahl, DEFAULT_MAX_SUBSTEP);
    let mut plant = Plant::new(p).unwrap();
    assert_eq!(plant.friction_torque(), 0.0, "friction starts from 0");
    let mut first = None;
    let (mut near, mut far, mut reversals) = (0, 0, 0);
    let mut x_rev = 0.0;
    let mut prev = *plant.state();
    for k in 0..40_000 {
        let i = if (k / 10_000) % 2 == 0 { -20.0 } else { 20.0 };
        plant.advance(i, 0.0, 1e-5).unwrap();
        let (b, tf) = (plant.state().branch, plant.friction_torque());
        first.get_or_insert(tf);
        if b.dir != prev.branch.dir && prev.branch.dir != 0.0 {
            // Reversal from saturated friction (0.1 s of sliding before it).
            assert!((b.t_f_rev - prev.branch.dir * p.t_c).abs() < 1e-12 * p.t_c);
            reversals += 1;
            x_rev = p.r * b.th_rev;
        }
        prev = *plant.state();
        if reversals == 0 {
            continue;
        }
        let travel = (plant.x() - x_rev).abs();
        let dev = (tf - b.dir * p.t_c).abs();
        if travel >= p.x_region + 1e-12 {
            assert!(
                dev <= 0.05 * p.t_c,
                "travel {travel:e}: |T_f - s T_c| = {dev}"
            );
            far += 1;
        } else if travel < 0.9 * p.x_region {
            assert!(
                dev > 0.05 * p.t_c,
                "travel {travel:e}: |T_f - s T_c| = {dev}"
            );
            near += 1;
        }
    }
    // The first 10 us at -20 A move the stage by ~1e-8 m: T_f starts from 0, far below T_c.
    assert!(first.unwrap().abs() < 0.01 * p.t_c, "first T_f {first:?}");
    assert_eq!(reversals, 3);
    assert!(
        near >= 30 && far >= 1000,
        "samples on both sides: {near} near, {far} far"
    );
}

/// The approx element has slope `2 T_c R / x_mu` after every reversal until it
/// saturates at exactly +-T_c. The slope is checked to 1e-9 relative.
#[test]
fn approx_slope_and_saturation() {
    let p = params(FrictionModel::Approx, DEFAULT_MAX_SUBSTEP);
    let k = p.approx_stiffness();
    let mut plant = Plant::new(p).unwrap();
    let (mut slopes, mut saturated) = (0, 0);
    for n in 0..30_000 {
        let t = n as f64 * 1e-4;
        plant
            .advance(
                6.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin(),
                0.0,
                1e-4,
            )
            .unwrap();
        let (st, tf) = (*plant.state(), plant.friction_torque());
        let b = st.branch;
        assert!(tf.abs() <= p.t_c);
        if tf.abs() == p.t_c {
            assert_eq!(tf, b.dir * p.t_c, "saturates in the direction of motion");
            saturated += 1;
        } else if (st.th - b.th_rev).abs() > 1e-5 {
            // th - th_rev carries rounding of th (< 1 rad): ~1e-16 / 1e-5 relative at most.
            let slope = (tf - b.t_f_rev) / (st.th - b.th_rev);
            assert!((slope / k - 1.0).abs() < 1e-9, "slope {slope} vs {k}");
            slopes += 1;
        }
    }
    assert!(
        slopes >= 20 && saturated >= 1000,
        "{slopes} pre-sliding, {saturated} saturated samples"
    );
}

/// The approx friction holds its value at rest. Exactly at equilibrium nothing
/// moves; after a saturated motion and a constant current below T_c/K_T the stage comes to rest
/// (elastic oscillation damped by D) with T_f = K_T i, not 0 or T_c.
#[test]
fn approx_holds_at_rest() {
    let p = params(FrictionModel::Approx, DEFAULT_MAX_SUBSTEP);
    let b = Branch {
        th_rev: 0.0,
        t_f_rev: 1.0,
        dir: 1.0,
    };
    let st = State {
        t: 0.0,
        th: 1e-4,
        w: 0.0,
        branch: b,
        th_m: 1e-4,
        ..State::initial()
    };
    let mut plant = Plant::with_state(p, st).unwrap();
    let tf = plant.friction_torque();
    assert!((tf - (1.0 + p.approx_stiffness() * 1e-4)).abs() < 1e-12);
    for _ in 0..1000 {
        plant.advance(0.0, -tf, TS).unwrap();
    }
    assert_eq!(
        (plant.state().th, plant.state().w, plant.friction_torque()),
        (st.th, 0.0, tf)
    );

    let mut plant = Plant::new(p).unwrap();
    for _ in 0..200 {
        plant.advance(6.0, 0.0, TS).unwrap();
    }
    assert_eq!(plant.friction_torque(), p.t_c);
    let i = -2.0;
    for _ in 0..20_000 {
        plant.advance(i, 0.0, TS).unwrap();
    }
    // Decay time constant 2J/D = 0.3 s: after ~18 s the oscillation is below 1e-20 of its start.
    assert!(plant.v().abs() < 1e-12, "v = {}", plant.v());
    assert!(
        (plant.friction_torque() - p.k_t * i).abs() < 1e-9,
        "T_f = {}",
        plant.friction_torque()
    );
}

/// Halving max_substep changes x by < 1e-9 m at every 1 ms sample over 3 s, for
/// runs with several reversals. Measured at 2e-4 s: ~4.6e-11 m (sine), ~1.2e-12 m (PD), a 20x margin.
#[test]
fn substep_convergence() {
    for f in [FrictionModel::Dahl, FrictionModel::Approx] {
        let h = DEFAULT_MAX_SUBSTEP;
        let ds = max_abs_diff(&sine_run(params(f, h)), &sine_run(params(f, h / 2.0)));
        let dp = max_abs_diff(&pd_run(params(f, h)), &pd_run(params(f, h / 2.0)));
        assert!(
            ds < 1e-9 && dp < 1e-9,
            "{}: sine {ds:e} m, pd {dp:e} m",
            f.name()
        );
        // The check has teeth: a 10x coarser step misses it.
        let dc = max_abs_diff(&sine_run(params(f, 1e-3)), &sine_run(params(f, 5e-4)));
        assert!(dc > 1e-9, "{}: coarse {dc:e} m", f.name());
    }
}

/// The sine run reverses several times and the PD run tracks within 0.1 mm and ends at rest.
#[test]
fn scenarios_exercise_reversals() {
    for f in [FrictionModel::Dahl, FrictionModel::Approx] {
        let xs = sine_run(params(f, DEFAULT_MAX_SUBSTEP));
        let turns = xs
            .windows(3)
            .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
            .count();
        assert!(turns >= 4, "{}: {turns} reversals", f.name());
        let xs = pd_run(params(f, DEFAULT_MAX_SUBSTEP));
        let err = (0..=N)
            .map(|k| (xs[k] - ref1(k as f64 * TS)).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-4, "{}: PD max error {err:e}", f.name());
        assert!(
            (xs[N] - xs[N - 10]).abs() < 1e-7,
            "{}: not at rest",
            f.name()
        );
    }
}

/// Exact landing on t + h, bad input rejected without touching the state.
#[test]
fn advance_lands_exactly_and_rejects_bad_input() {
    let mut plant = Plant::new(Params::default()).unwrap();
    for h in [1e-3, 3.7e-4, 1e-7, 0.0123] {
        let st = *plant.state();
        plant.advance(5.0, 0.1, h).unwrap();
        assert_eq!(plant.state().t, st.t + h);
    }
    let st = *plant.state();
    for (i, te, h) in [
        (f64::NAN, 0.0, 1e-3),
        (f64::INFINITY, 0.0, 1e-3),
        (1.0, f64::NEG_INFINITY, 1e-3),
        (1.0, f64::NAN, 1e-3),
        (1.0, 0.0, 0.0),
        (1.0, 0.0, -1e-3),
        (1.0, 0.0, f64::NAN),
        (1.0, 0.0, f64::INFINITY),
        (1.0, 0.0, 1e12),
    ] {
        assert!(
            plant.advance(i, te, h).is_err(),
            "accepted i={i}, T_ext={te}, h={h}"
        );
        assert_eq!(*plant.state(), st);
    }
    plant.reset();
    assert_eq!(*plant.state(), State::initial());
}

#[test]
fn state_round_trip() {
    let mut plant = Plant::new(Params::default()).unwrap();
    for _ in 0..300 {
        plant.advance(6.0, 0.0, TS).unwrap();
    }
    let st = *plant.state();
    assert_ne!(st.branch.dir, 0.0);
    let a: [f64; STATE_LEN] = st.to_array();
    assert_eq!(State::from_array(&a).unwrap(), st);
    for k in 0..STATE_LEN {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut b = a;
            b[k] = bad;
            assert!(State::from_array(&b).is_err());
        }
    }
    let mut b = a;
    b[STATE_LEN - 1] = 0.5;
    assert!(State::from_array(&b).is_err());
    // Restoring a state reproduces the continuation exactly.
    let mut other = Plant::new(Params::default()).unwrap();
    other.set_state(State::from_array(&a).unwrap());
    plant.advance(-3.0, 0.0, TS).unwrap();
    other.advance(-3.0, 0.0, TS).unwrap();
    assert_eq!(plant.state(), other.state());
}

#[test]
fn params_defaults_and_validation() {
    let p = Params::default();
    assert_eq!(
        (p.j, p.d, p.k_t, p.r, p.t_c),
        (0.015, 0.1, 0.715, 1.91e-3, 3.2)
    );
    assert_eq!(
        (p.x_region, p.x_mu, p.friction),
        (10e-6, 5e-6, FrictionModel::Dahl)
    );
    assert!(p.validate().is_ok());
    assert!((p.dahl_sigma() - 3.2 * 40f64.ln() / (10e-6 / 1.91e-3)).abs() < 1e-9);
    assert!((p.approx_stiffness() - 2.0 * 3.2 * 1.91e-3 / 5e-6).abs() < 1e-9);
    let bad: [fn(&mut Params); 13] = [
        |p| p.j = 0.0,
        |p| p.j = f64::NAN,
        |p| p.d = -0.1,
        |p| p.d = f64::INFINITY,
        |p| p.k_t = -1.0,
        |p| p.r = 0.0,
        |p| p.t_c = -1e-300,
        |p| p.t_c = f64::NAN,
        |p| p.t_c = f64::INFINITY,
        |p| p.x_region = -1e-6,
        |p| p.x_mu = f64::NAN,
        |p| p.max_substep = 0.0,
        |p| p.max_substep = f64::INFINITY,
    ];
    for f in bad {
        let mut q = Params::default();
        f(&mut q);
        assert!(q.validate().is_err(), "accepted {q:?}");
        assert!(Plant::new(q).is_err());
    }
    for q in [
        Params {
            d: 0.0,
            ..Params::default()
        },
        Params {
            t_c: 0.0,
            ..Params::default()
        },
    ] {
        assert!(q.validate().is_ok(), "rejected {q:?}");
    }
}

/// `T_c = 0` is a frictionless axis whatever the law: T_f = 0 at every step, and 1 A from rest
/// follows the closed form of `J th'' + D th' = K_T i` to 1e-12 m (the tolerance and its reason
/// as in `no_friction_matches_closed_form`).
#[test]
fn zero_coulomb_friction_is_frictionless_for_every_law() {
    for friction in FrictionModel::ALL {
        let p = Params {
            t_c: 0.0,
            ..params(friction, DEFAULT_MAX_SUBSTEP)
        };
        let mut plant = Plant::new(p).unwrap();
        let tau = p.j / p.d;
        let mut worst: f64 = 0.0;
        for k in 1..=N {
            plant.advance(1.0, 0.0, TS).unwrap();
            let t = k as f64 * TS;
            let th = p.k_t / p.d * (t - tau * (1.0 - (-t / tau).exp()));
            worst = worst.max((plant.x() - p.r * th).abs());
            assert_eq!(
                plant.friction_torque(),
                0.0,
                "{}: T_f at step {k}",
                friction.name()
            );
        }
        assert!(
            worst < 1e-12,
            "{}: max |x - closed form| = {worst:e} m",
            friction.name()
        );
        assert!(plant.x() > 0.03, "{}: the stage moved", friction.name());

        // With reversals too: the same trajectory as the frictionless law, bit for bit.
        let none = Params {
            friction: FrictionModel::None,
            ..p
        };
        assert_eq!(sine_run(p), sine_run(none), "{}", friction.name());
    }
}

#[test]
fn friction_model_indices_and_names() {
    for (k, m) in FrictionModel::ALL.into_iter().enumerate() {
        assert_eq!(FrictionModel::from_index(k as i64), Some(m));
        assert_eq!(m as i64, k as i64);
        assert_eq!(FrictionModel::from_name(m.name()), Some(m));
    }
    assert_eq!(FrictionModel::from_index(3), None);
    assert_eq!(FrictionModel::from_index(-1), None);
    let names: Vec<_> = FrictionModel::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(names, ["none", "dahl", "approx"]);
}

/// A tiny current that barely moves the stage, held long, must neither hang nor slow down badly
/// (chattering of w about 0 is capped per sub-step) and must stay finite.
#[test]
fn micro_motion_near_rest_is_cheap() {
    for f in [FrictionModel::Dahl, FrictionModel::Approx] {
        let mut plant = Plant::new(params(f, DEFAULT_MAX_SUBSTEP)).unwrap();
        let start = std::time::Instant::now();
        for k in 0..20_000 {
            let i = if k < 10 {
                1e-3
            } else {
                1e-12 * ((k % 7) as f64 - 3.0)
            };
            plant.advance(i, 0.0, TS).unwrap();
        }
        assert!(plant.x().is_finite() && plant.x().abs() < 1e-6);
        let el = start.elapsed().as_secs_f64();
        assert!(el < 5.0, "{}: 20 s of micro-motion took {el} s", f.name());
    }
}

use std::f64::consts::PI;

use nalgebra::Complex;

use super::*;

fn defaults() -> Design {
    Design::new(&NominalPlant::default(), &DesignSettings::default()).unwrap()
}

/// Deterministic pseudo-random sequence in [-1, 1) (LCG; no rand dependency).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    max_abs(&d) / max_abs(b)
}

/// Lifted product y = T u, T[i][j] = h(i - j) with h given at samples k0.. (zero elsewhere).
fn toeplitz_apply(k0: isize, h: &[f64], u: &[f64]) -> Vec<f64> {
    let n = u.len();
    let mut t = vec![vec![0.0; n]; n];
    for (i, row) in t.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let k = i as isize - j as isize - k0;
            if k >= 0 && (k as usize) < h.len() {
                *x = h[k as usize];
            }
        }
    }
    t.iter()
        .map(|row| row.iter().zip(u).map(|(a, b)| a * b).sum())
        .collect()
}

#[test]
fn zeros_are_classified_as_the_protocol_says() {
    let d = defaults();
    println!("{}", d.describe());
    assert_eq!(d.sp_zeros.len(), 3);
    let cancelled: Vec<_> = d.sp_zeros.iter().filter(|z| z.cancelled).collect();
    let other: Vec<_> = d.sp_zeros.iter().filter(|z| !z.cancelled).collect();
    assert_eq!(cancelled.len(), 2);
    assert!(cancelled.iter().any(|z| z.z == Complex::new(1.0, 0.0)));
    // The controller's Tustin pole (2 tau - Ts)/(2 tau + Ts) is a zero of S_n P_n.
    let tau = d.controller.tau;
    let pc = (2.0 * tau - d.settings.ts) / (2.0 * tau + d.settings.ts);
    // 1e-12: a simple, well-separated root, polished by Newton.
    assert!(cancelled.iter().any(|z| (z.z.re - pc).abs() < 1e-12));
    assert_eq!(other.len(), 1);
    assert!(other[0].z.re < -0.99 && other[0].z.im == 0.0);
    assert_eq!(d.zpetc.d, 1);
    assert_eq!(d.zpetc.advance, 2);
}

/// Condition number of evaluating p at e^{jw} in coefficient form: sum |p_i| / |p(e^{jw})|.
fn kappa(p: &Poly, w: f64) -> f64 {
    p.coeffs().iter().map(|c| c.abs()).sum::<f64>() / p.eval_c(Complex::from_polar(1.0, w)).norm()
}

#[test]
fn sp_times_l_is_zero_phase_with_unit_dc_gain() {
    let d = defaults();
    let m = d.settings.grid_points;
    let b1 = d.zpetc.bu_at_1;
    let (mut worst_im, mut worst_ref, mut worst_coef, mut worst_fact) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 1..=m {
        let w = PI * k as f64 / m as f64;
        // (a) S_n P_n with factored numerator, L from its realised pieces (as in eq. 12).
        let spl = d.sp_freq_response(w) * d.l_freq_response(w);
        worst_im = worst_im.max(spl.im.abs());
        let bu = d.zpetc.bu.eval_c(Complex::from_polar(1.0, w));
        worst_ref = worst_ref.max((spl.re - bu.norm_sqr() / (b1 * b1)).abs());
        // (b) both in plain coefficient form (S_n P_n as computed from P_n and C, L as one
        // rational function of z), and (c) the factored S_n P_n against the coefficient form:
        // errors measured in units of eps times the evaluation condition numbers.
        let kap = kappa(&d.sp.num, w) + kappa(&d.sp.den, w);
        let spl_c = d.sp.freq_response(w) * d.zpetc.tf.freq_response(w);
        let kap_l = kappa(&d.zpetc.tf.num, w) + kappa(&d.zpetc.tf.den, w);
        worst_coef = worst_coef.max(spl_c.im.abs() / ((kap + kap_l) * f64::EPSILON));
        let (f, c) = (d.sp_freq_response(w), d.sp.freq_response(w));
        worst_fact = worst_fact.max((f - c).norm() / c.norm() / (kap * f64::EPSILON));
    }
    println!(
        "max |Im SPL| = {worst_im:.3e}, max |Re SPL - |B_u|^2/B_u(1)^2| = {worst_ref:.3e}; \
         coefficient form, in eps * condition: |Im SPL| {worst_coef:.3}, factored vs coefficients {worst_fact:.3}"
    );
    // (a) 1e-12 (brief). |S_n P_n L| <= 1; the floor is the evaluation of A(z) (four clustered
    // closed-loop poles near 0.83: sum |a_i| / |A(1)| ~ 2e4) in the FIR of L and in the
    // denominator of S_n P_n by different routes, ~2e4 eps ~ 5e-12 at worst, measured ~7e-13.
    // A wrong advance, an uncancelled pole or a non-symmetric compensation gives O(1) errors.
    assert!(worst_im <= 1e-12, "{worst_im:e}");
    assert!(worst_ref <= 1e-12, "{worst_ref:e}");
    // (b), (c): the coefficient forms hold the zero at z = 1 only to round-off, so near DC the
    // error grows like eps/w; bounded by 10 eps times the condition numbers (measured < 1).
    assert!(worst_coef <= 10.0, "{worst_coef}");
    assert!(worst_fact <= 10.0, "{worst_fact}");
    // DC gain: 1 - S_n P_n L = O(w^2) analytically (B_u(z)B_u(1/z)/B_u(1)^2 at z = e^{jw}).
    // 1e-12 + w^2 at w = 1e-6, 1e-5; a wrong DC gain would be off by O(1).
    for w in [1e-6, 1e-5] {
        let spl = d.sp_freq_response(w) * d.l_freq_response(w);
        assert!(
            (spl - Complex::new(1.0, 0.0)).norm() < 1e-12 + w * w,
            "{spl}"
        );
    }
}

#[test]
fn continuous_closed_loop_has_four_poles_at_minus_w() {
    let d = defaults();
    let c = &d.controller.continuous;
    let p = d.plant.continuous_tf();
    let cl = &(&c.den * &p.den) + &(&c.num * &p.num);
    let cl = cl.scale(1.0 / cl.lead());
    let target = Poly::new(vec![d.controller.w, 1.0]).pow(4);
    assert_eq!(cl.degree(), 4);
    for (a, b) in cl.coeffs().iter().zip(target.coeffs()) {
        // 1e-9 relative (brief): a few roundings of products of O(w^4) numbers.
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
    }
}

#[test]
fn convergence_figure_matches_protocol() {
    let d = defaults();
    println!("max gain {} at {} Hz", d.max_gain, d.max_gain_freq_hz);
    // docs/protocol.md section 3 quotes 0.0223; +-0.001 (the README and the protocol give four digits).
    assert!((d.max_gain - 0.0223).abs() <= 1e-3, "{}", d.max_gain);
    assert!(d.converges());
    // Analytic cross-check: with B_u = z - z0, z0 = -rho, 1 - S_n P_n L = 4 rho sin^2(w/2)/(1+rho)^2
    // and Q = cos^(2 N_Q)(w/2), so max = 4 rho/(1+rho)^2 * (16/17)^16/17 at N_Q = 16 (grid
    // spacing 0.025 Hz around the maximum near 78 Hz: relative error << 1e-6).
    let rho = -d.zpetc.uncancelled[0].re;
    let exact = 4.0 * rho / (1.0 + rho).powi(2) * (16.0f64 / 17.0).powi(16) / 17.0;
    assert!(
        (d.max_gain - exact).abs() <= 1e-6 * exact,
        "{} vs {exact}",
        d.max_gain
    );
}

#[test]
fn discrete_closed_loop_is_stable() {
    let d = defaults();
    assert_eq!(d.sp_poles.len(), 4);
    for z in &d.sp_poles {
        assert!(z.norm() < 1.0, "{z}");
        // The 4-fold continuous pole maps to about e^{-w Ts}; the discrete ones are spread by
        // Tustin/ZOH mismatch and by the ill-conditioning of a multiple root: 0.1 is loose.
        assert!((z.norm() - (-d.controller.w * d.settings.ts).exp()).abs() < 0.1);
    }
    // Independent: the closed-loop impulse response decays (no pole on or outside the circle).
    let (_, h) = d.sp.impulse_response(2000);
    assert!(max_abs(&h[1900..]) < 1e-9 * max_abs(&h));
}

#[test]
fn finite_trial_filters_equal_the_lifted_toeplitz_product() {
    let d = defaults();
    let n1 = 61;
    let u = noise(n1, 7);
    // Impulse responses by long division of the TFs (independent of the filter realisations).
    let (k0, h) = d.sp.impulse_response(n1);
    let y = toeplitz_apply(k0, &h, &u);
    // 1e-12 relative (brief): sums of ~60 terms of O(1), differing only in rounding order.
    assert!(rel_err(&d.apply_sp(&u), &y) < 1e-12);

    let (k0, h) = d.zpetc.tf.impulse_response(n1 + 2 * d.zpetc.advance);
    assert_eq!(k0, -(d.zpetc.advance as isize));
    let y = toeplitz_apply(k0, &h, &u);
    let e = rel_err(&d.apply_l(&u), &y);
    println!("L vs Toeplitz: {e:e}");
    assert!(e < 1e-12);
    // L's impulse response from its pieces equals the long division.
    let (k1, hp) = d.impulse_response_l(h.len());
    assert_eq!(k1, k0);
    assert!(rel_err(&hp, &h) < 1e-12);

    // Q = (z + 1)^(2 N_Q) / (4^N_Q z^N_Q), long division.
    let nq = d.settings.n_q;
    let qtf = DiscreteTf::new(
        Poly::new(vec![1.0, 1.0])
            .pow(2 * nq)
            .scale(0.25f64.powi(nq as i32)),
        Poly::monomial(nq),
        d.settings.ts,
    );
    let (k0, h) = qtf.impulse_response(2 * nq + 1);
    assert_eq!(k0, -(nq as isize));
    assert!(rel_err(&h, &d.q_taps) < 1e-15);
    assert!((d.q_taps.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    let y = toeplitz_apply(k0, &h, &u);
    assert!(rel_err(&d.apply_q(&u), &y) < 1e-12);
    // Short trials (shorter than the Q window) too.
    for n in [1, 5, 33, 34] {
        let u = noise(n, 3);
        let y = toeplitz_apply(k0, &h, &u);
        assert!(rel_err(&d.apply_q(&u), &y) < 1e-12);
        let (k0l, hl) = d.zpetc.tf.impulse_response(n + 2 * d.zpetc.advance);
        assert!(rel_err(&d.apply_l(&u), &toeplitz_apply(k0l, &hl, &u)) < 1e-12);
    }
}

#[test]
fn zoh_matches_closed_form_and_sampled_step_response() {
    let d = defaults();
    let p = d.plant;
    let ts = d.settings.ts;
    let a = p.d / p.j;
    let g = p.r * p.k_t / p.d;
    // Closed-form ZOH of R K_T/(J s^2 + D s), q = e^{-a Ts}:
    // (b1 z + b0)/((z - 1)(z - q)), b1 = g (Ts - (1-q)/a), b0 = g ((1-q)/a - q Ts).
    let omq = -(-a * ts).exp_m1();
    let q = 1.0 - omq;
    let b1 = g * (ts - omq / a);
    let b0 = g * (omq / a - q * ts);
    let num = d.pn.num.coeffs();
    let den = d.pn.den.coeffs();
    // 1e-12 relative per coefficient: b1, b0 carry a cancellation of ~1/(a Ts) ~ 150 (~1e-14).
    assert!(
        (num[1] - b1).abs() <= 1e-12 * b1.abs(),
        "{} vs {b1}",
        num[1]
    );
    assert!(
        (num[0] - b0).abs() <= 1e-12 * b0.abs(),
        "{} vs {b0}",
        num[0]
    );
    assert!((den[1] + 1.0 + q).abs() <= 1e-12);
    assert!((den[0] - q).abs() <= 1e-12);

    let n = 3001;
    let y = d.pn.filter(&vec![1.0; n]);
    assert_eq!(y[0], 0.0);
    let (mut early, mut all) = (0.0f64, 0.0f64);
    for (k, &yk) in y.iter().enumerate().skip(1) {
        let t = k as f64 * ts;
        // x(t) = g (t - (1 - e^{-a t})/a), written with expm1 to limit cancellation.
        let x = g * ((a * t) + (-a * t).exp_m1()) / a;
        let e = ((yk - x) / x).abs();
        all = all.max(e);
        if k <= 300 {
            early = early.max(e);
        }
    }
    println!("ZOH step: worst relative error {early:e} (k <= 300), {all:e} (k <= 3000)");
    // 1e-12 relative (brief) over the first 300 samples. Over the whole 3001-sample trial the
    // discrete TF in coefficient form holds its integrator pole at z = 1 only to round-off
    // (1 - (1 + q) + q != 0 in f64: the pole moves by ~eps/(1 - q) ~ 2e-14), so the response
    // drifts by ~k * 2e-14 relative: 1e-10 there (measured ~8e-12).
    assert!(early < 1e-12, "{early:e}");
    assert!(all < 1e-10, "{all:e}");
}

#[test]
fn controller_state_equals_filtering_with_c() {
    let d = defaults();
    let e = noise(500, 11);
    let y = d.controller.discrete.filter(&e);
    let mut c = d.controller_state();
    let mut u: Vec<f64> = e.iter().map(|&x| c.step(x)).collect();
    // 1e-12 relative: DF2T vs direct form I, same coefficients, different rounding order; the
    // integrator accumulates ~sqrt(n) eps.
    assert!(rel_err(&u, &y) < 1e-12);
    c.reset();
    c.run_into(&e, &mut u);
    assert!(rel_err(&u, &y) < 1e-12);
    // Biproper: u[0] depends on e[0].
    assert!(y[0] != 0.0);
}

#[test]
fn tustin_matches_substitution() {
    let d = defaults();
    let ts = d.settings.ts;
    for k in 1..100 {
        let w = PI * k as f64 / 100.0 * 0.999;
        let z = Complex::from_polar(1.0, w);
        let s = (z - 1.0) / (z + 1.0) * (2.0 / ts);
        let a = d.controller.discrete.freq_response(w);
        let b = d.controller.continuous.eval(s);
        // 1e-12 relative: rational evaluation of the same function, two routes.
        assert!((a - b).norm() <= 1e-12 * b.norm(), "{a} vs {b}");
    }
}

#[test]
fn settings_serde_and_errors() {
    let s: DesignSettings = toml::from_str("n_q = 8\n").unwrap();
    assert_eq!(s.n_q, 8);
    assert_eq!(s.ts, 1e-3);
    assert!(toml::from_str::<DesignSettings>("nq = 8\n").is_err());
    // [nominal] spells J, D, K_T, R as [plant] does; the old lower-case keys still read.
    let p: NominalPlant = toml::from_str("J = 0.02\nK_T = 0.8\n").unwrap();
    assert_eq!((p.j, p.k_t, p.d), (0.02, 0.8, 0.1));
    let old: NominalPlant = toml::from_str("j = 0.02\nk_t = 0.8\n").unwrap();
    assert_eq!(old, p);
    assert!(toml::from_str::<NominalPlant>("Jm = 0.02\n").is_err());
    let back: DesignSettings = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);

    let low = DesignSettings {
        bandwidth_hz: 0.1,
        ..Default::default()
    };
    assert!(matches!(
        Design::new(&NominalPlant::default(), &low),
        Err(DesignError::TauNotPositive(_))
    ));
    let bad = NominalPlant {
        j: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        Design::new(&bad, &DesignSettings::default()),
        Err(DesignError::OutOfRange { name: "J", .. })
    ));
    // A lower Q order gives a larger figure (eq. 12 monotone in N_Q here).
    let q4 = DesignSettings {
        n_q: 4,
        ..Default::default()
    };
    let d4 = Design::new(&NominalPlant::default(), &q4).unwrap();
    assert!(d4.max_gain > defaults().max_gain);
    assert_eq!(d4.q_taps.len(), 9);
}

/// Timing of the finite-trial filters at N = 1e6 (run with --release -- --ignored --nocapture).
#[test]
#[ignore]
fn timing_1e6() {
    let d = defaults();
    let u = noise(1_000_001, 5);
    let mut out = vec![0.0; u.len()];
    for (name, f) in [
        (
            "sp",
            Design::apply_sp_into as fn(&Design, &[f64], &mut [f64]),
        ),
        ("l", Design::apply_l_into),
        ("q", Design::apply_q_into),
    ] {
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let t = std::time::Instant::now();
            f(&d, &u, &mut out);
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        println!("{name}: {best:.2} ms (best of 20)");
    }
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The one-pass learning step is bitwise the two-pass one, for trials shorter than Q, around
/// the block length and long ones (the per-sample formulas must not depend on the blocks).
#[test]
fn one_pass_learning_step_is_bitwise_the_two_pass_one() {
    let d = defaults();
    for n in [
        1, 2, 16, 33, 34, 40, 1023, 1024, 1040, 1041, 2100, 3001, 5000,
    ] {
        let e = noise(n, 1);
        let f = noise(n, 2);
        let le = d.apply_l(&e);
        let sum: Vec<f64> = f.iter().zip(&le).map(|(a, b)| a + b).collect();
        let want = d.apply_q(&sum);
        assert!(same_bits(&d.q_of_f_plus_l_e(&f, &e), &want), "n = {n}");
    }
}

/// L streamed in blocks of any size is bitwise L in one call.
#[test]
fn streamed_l_is_bitwise_one_call() {
    let d = defaults();
    let z = &d.zpetc;
    let e = noise(3001, 3);
    let want = d.apply_l(&e);
    for block in [1, 5, 64, 1000, 3001] {
        let mut s = filters::AdvancedIirFir::new(z.advance, &z.fir, &z.sections, &e);
        let mut got = vec![0.0; e.len()];
        for chunk in got.chunks_mut(block) {
            s.next_block(chunk);
        }
        assert!(same_bits(&got, &want), "block {block}");
    }
}

/// Several signals through a LaneFilter, block by block, are bitwise each one through
/// ControllerState: S_n P_n (order 4), C (order 2) and an order-8 filter (the generic path).
#[test]
fn lane_filter_is_bitwise_one_signal_at_a_time() {
    let d = defaults();
    let order8 = DiscreteTf::new(d.sp.num.pow(2), d.sp.den.pow(2), d.settings.ts);
    for tf in [&d.sp, &d.controller.discrete, &order8] {
        for lanes in [1, 3, 4, 5, 9] {
            let n = 777;
            let inputs: Vec<Vec<f64>> = (0..lanes).map(|l| noise(n, 10 + l as u64)).collect();
            let refs: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
            for block in [1, 100, 256] {
                let mut lf = filters::LaneFilter::new(tf, lanes);
                let mut got = vec![vec![0.0; n]; lanes];
                let mut buf = vec![0.0; lanes.div_ceil(4) * 4 * block];
                let mut start = 0;
                while start < n {
                    let len = block.min(n - start);
                    lf.run_block(&refs, start, len, &mut buf, block);
                    for (l, g) in got.iter_mut().enumerate() {
                        g[start..start + len].copy_from_slice(&buf[l * block..l * block + len]);
                    }
                    start += len;
                }
                for (l, g) in got.iter().enumerate() {
                    let mut want = vec![0.0; n];
                    ControllerState::new(tf).run_into(&inputs[l], &mut want);
                    assert!(
                        same_bits(g, &want),
                        "order {} lanes {lanes} block {block} lane {l}",
                        tf.den.degree()
                    );
                }
            }
        }
    }
}

//! Cost of one 1 ms advance. Run in release:
//! `cargo test --release -p ballscrew-model --test it speed -- --ignored --nocapture`.
use crate::common::*;
use ballscrew_model::{FrictionModel, Params, Plant, DEFAULT_MAX_SUBSTEP};
use std::f64::consts::PI;
use std::time::Instant;

#[derive(Clone, Copy, Debug)]
enum Scenario {
    /// PD closed loop on Ref 1 (5 mm, reversals, rest at the end).
    Pd,
    /// PD closed loop on Ref 5 (20 um: pre-sliding all the time, the slowest for Dahl).
    PdMicro,
    /// Open loop `6 A sin(2 pi 1.5 t)`.
    Sine,
}

/// ns per 1 ms advance: the median and the max over blocks of 50 consecutive steps (the clock is
/// too coarse to time one step), and the mean over everything.
fn time_runs(p: Params, sc: Scenario) -> (f64, f64, f64) {
    const BLOCK: usize = 50;
    let mut blocks = Vec::new();
    let (mut total, mut steps) = (0.0, 0);
    let m = p.j / (p.r * p.k_t);
    let wn = 2.0 * PI * 20.0;
    for _ in 0..20 {
        let mut plant = Plant::new(p).unwrap();
        let mut e_prev = 0.0;
        for b in 0..N / BLOCK {
            let t0 = Instant::now();
            for k in b * BLOCK..(b + 1) * BLOCK {
                let t = k as f64 * TS;
                let r = match sc {
                    Scenario::Pd => ref1(t),
                    Scenario::PdMicro => ref5(t),
                    Scenario::Sine => 0.0,
                };
                let i = if let Scenario::Sine = sc {
                    6.0 * (2.0 * PI * 1.5 * t).sin()
                } else {
                    let e = r - plant.x();
                    let i = m * wn * wn * e + 1.4 * wn * m * (e - e_prev) / TS;
                    e_prev = e;
                    i
                };
                plant.advance(i, 0.0, TS).unwrap();
            }
            let ns = t0.elapsed().as_nanos() as f64;
            total += ns;
            steps += BLOCK;
            blocks.push(ns / BLOCK as f64);
        }
        std::hint::black_box(plant.x());
    }
    blocks.sort_by(f64::total_cmp);
    (
        blocks[blocks.len() / 2],
        *blocks.last().unwrap(),
        total / steps as f64,
    )
}

#[test]
#[ignore]
fn advance_cost() {
    for f in FrictionModel::ALL {
        for h in [DEFAULT_MAX_SUBSTEP, 1e-4] {
            for sc in [Scenario::Pd, Scenario::PdMicro, Scenario::Sine] {
                let (med, max, mean) = time_runs(params(f, h), sc);
                println!(
                    "{:6} {:8} max_substep {h:e}: median {med:.0} ns, worst block {max:.0} ns, mean {mean:.0} ns",
                    f.name(),
                    format!("{sc:?}")
                );
            }
        }
    }
}

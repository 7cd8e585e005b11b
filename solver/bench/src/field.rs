//! The updates of the field's time-domain methods (norm-optimal, gradient, constrained ILC)
//! beside the S-ILC update, each O(N).

use pilc::config::Config;
use pilc::design::Design;
use pilc::ilc::{Constrained, Gradient, Limits, NormOptimal};

use crate::measure::time_median;
use crate::table::{ms, row};
use crate::BenchError;

/// A trial-like f and e of N + 1 samples.
fn signals(n1: usize) -> (Vec<f64>, Vec<f64>) {
    let w = 2.0 * std::f64::consts::PI * 3.0 / n1 as f64;
    let f = (0..n1).map(|k| 0.5 * (w * k as f64).sin()).collect();
    let e = (0..n1).map(|k| 1e-6 * (3.0 * w * k as f64).cos()).collect();
    (f, e)
}

/// The rows: each update's median time at N = 3e3, 1e5 and 1e6 (constrained: 3e3, with an
/// i_max that binds) beside the S-ILC update Q(f + L e).
pub fn field_updates(out: &mut String, config: &Config) -> Result<(), BenchError> {
    let d = Design::new(&config.nominal, &config.design)?;
    for (n, reps) in [(3_000usize, 51usize), (100_000, 11), (1_000_000, 5)] {
        let n1 = n + 1;
        let (f, e) = signals(n1);
        let t_silc = time_median(reps, || {
            std::hint::black_box(d.q_of_f_plus_l_e(&f, &e));
        });
        let no = NormOptimal::new(&d.sp, n1, 0.0, 1e-14);
        let t_no = time_median(reps, || {
            std::hint::black_box(no.update(&f, &e));
        });
        let g = Gradient::new(&d.sp, 1e11);
        let t_g = time_median(reps, || {
            std::hint::black_box(g.update(&f, &e));
        });
        for (what, t, target) in [
            (
                "no-ilc update (Riccati gains kept)",
                t_no,
                "<= 3x S-ILC at 1e6",
            ),
            (
                "gradient-ilc update (adjoint filter)",
                t_g,
                "<= 3x S-ILC at 1e6",
            ),
        ] {
            row(
                out,
                [
                    &format!("{what}, N = {n:.0e}"),
                    &ms(t),
                    &format!("S-ILC update {}", ms(t_silc)),
                    &format!("{:.2}x S-ILC", t / t_silc),
                    target,
                ],
            );
        }
        if n == 3_000 {
            let free = no.delta(&f, &e);
            let i = vec![0.0; n1];
            let c0 = Constrained::new(&d, n1, 0.0, 1e-14, Limits::default());
            let peak = c0
                .current_change(&free)
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let limits = Limits {
                i_max: Some(0.5 * peak),
                ..Limits::default()
            };
            let c = Constrained::new(&d, n1, 0.0, 1e-14, limits);
            let t_c = time_median(5, || {
                std::hint::black_box(c.delta(&f, &e, &i).ok());
            });
            row(
                out,
                [
                    "constrained-ilc update (Clarabel sparse QP, i_max binding), N = 3e3",
                    &ms(t_c),
                    &format!("S-ILC update {}", ms(t_silc)),
                    &format!("{:.0}x S-ILC", t_c / t_silc),
                    "<= 20 ms",
                ],
            );
        }
    }
    Ok(())
}

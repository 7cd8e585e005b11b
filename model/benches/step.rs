//! Cost of one 1 ms `Plant::advance` (default parameters, Dahl friction) on the inputs of
//! `ballscrew_model::step_inputs`, in one run: sliding at a constant 5 A (the friction saturated)
//! beside the reversal-heavy inputs, a 1 Hz 6 A sine and the Case 3 like micro-motion trial.
//! Each iteration is one step with the next current of its sequence; the micro-motion restarts
//! from the initial state with its sequence, the others run on.
//!
//! `cargo bench -p ballscrew-model --bench step`

#![allow(missing_docs)]

use ballscrew_model::step_inputs::{self, STEP};
use ballscrew_model::{Params, Plant};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("advance 1 ms");
    let inputs = [
        ("sliding 5 A", step_inputs::sliding(3000), false),
        ("sine 1 Hz 6 A", step_inputs::sine(3000), false),
        (
            "micro-motion (Case 3 trial 1)",
            step_inputs::micro_motion(),
            true,
        ),
    ];
    for (name, currents, restart) in &inputs {
        let mut plant = Plant::new(Params::default()).unwrap();
        let mut k = 0;
        group.bench_function(*name, |b| {
            b.iter(|| {
                if k == currents.len() {
                    k = 0;
                    if *restart {
                        plant.reset();
                    }
                }
                let r = plant.advance(currents[k], 0.0, black_box(STEP));
                k += 1;
                r
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The cost of one 1 ms plant step on each input of `ballscrew_model::step_inputs`: sliding at
//! 5 A (the Dahl friction saturated) beside the reversal-heavy 1 Hz 6 A sine and the Case 3 like
//! micro-motion, through the FMU as the learner steps it (set the current, fmi2DoStep, get the
//! outputs) and on the model alone. Each input's anchor is the sliding step of the same runner,
//! timed in the same interleaved rounds.

use std::cell::RefCell;
use std::hint::black_box;
use std::path::Path;

use ballscrew_model::step_inputs::{self, MICRO_MOTION_STEPS, STEP};
use ballscrew_model::{Params, Plant as Model};
use pilc::config::Config;
use pilc::plant::{FmuFile, FmuLog, Plant};

use crate::measure::interleaved;
use crate::table::row;
use crate::BenchError;

/// Rounds of the interleaved timing; each round steps every input through one block.
const ROUNDS: usize = 31;

/// The FMU's stop time \[s\]: far beyond every step the rounds take, so that the inputs that run
/// on need no reset.
const STOP_TIME: f64 = 1e6;

/// One input: its name, its currents \[A\], and whether it restarts from the initial state after
/// its last current (the micro-motion trial) or runs on (the sliding and the sine).
struct Input {
    name: &'static str,
    currents: Vec<f64>,
    restarts: bool,
}

fn inputs() -> [Input; 3] {
    let n = MICRO_MOTION_STEPS;
    [
        Input {
            name: "sliding 5 A",
            currents: step_inputs::sliding(n),
            restarts: false,
        },
        Input {
            name: "1 Hz 6 A sine",
            currents: step_inputs::sine(n),
            restarts: false,
        },
        Input {
            name: "micro-motion (Case 3 trial 1)",
            currents: step_inputs::micro_motion(),
            restarts: true,
        },
    ]
}

/// The step's rows of the table: through the FMU `fmu`, then on the model alone.
pub fn step_cost(out: &mut String, config: &Config, fmu: &Path) -> Result<(), BenchError> {
    let inputs = inputs();
    let file = FmuFile::open(fmu, &config.plant)?;
    let err = RefCell::new(None);
    let mut fmus = Vec::new();
    for _ in &inputs {
        fmus.push(file.instantiate(STOP_TIME, FmuLog::Problems)?);
    }
    let mut models = Vec::new();
    for _ in &inputs {
        models.push(Model::new(Params::default()).expect("the default parameters are valid"));
    }
    let mut runners: Vec<Box<dyn FnMut() + '_>> = Vec::new();
    for (input, plant) in inputs.iter().zip(&mut fmus) {
        let mut t = 0u64;
        let err = &err;
        runners.push(Box::new(move || {
            if let Err(e) = fmu_block(plant, input, &mut t) {
                err.borrow_mut().get_or_insert(e.into());
            }
        }));
    }
    for (input, model) in inputs.iter().zip(&mut models) {
        runners.push(Box::new(move || model_block(model, input)));
    }
    let mut refs: Vec<&mut dyn FnMut()> = runners.iter_mut().map(|r| &mut **r as _).collect();
    let t = interleaved(ROUNDS, &mut refs);
    drop(refs);
    drop(runners);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    let per_step = |s: f64| s / MICRO_MOTION_STEPS as f64 * 1e9;
    let (fmu_t, model_t) = t.split_at(inputs.len());
    for (what, times) in [
        (
            "through the FMU as pilc steps it (set i, fmi2DoStep, get x and T_f)",
            fmu_t,
        ),
        ("`Plant::advance`, the model alone", model_t),
    ] {
        let slide = per_step(times[0]);
        row(
            out,
            [
                &format!("1 ms step, {what}: {}", inputs[0].name),
                &format!("{slide:.1} ns"),
                "",
                "",
                "",
            ],
        );
        for (input, &ti) in inputs.iter().zip(times).skip(1) {
            let ns = per_step(ti);
            row(
                out,
                [
                    &format!("the same on the {}", input.name),
                    &format!("{ns:.1} ns"),
                    &format!("sliding {slide:.1} ns"),
                    &format!("{:.2}x", ns / slide),
                    "<= 1.2x",
                ],
            );
        }
    }
    Ok(())
}

/// Steps the FMU plant through `input`'s currents once; `t` counts its steps since the last
/// restart.
fn fmu_block(
    plant: &mut dyn Plant,
    input: &Input,
    t: &mut u64,
) -> Result<(), pilc::plant::PlantError> {
    if input.restarts {
        plant.reset()?;
        *t = 0;
    }
    for &i in &input.currents {
        plant.step(*t as f64 * STEP, STEP, i)?;
        black_box(plant.outputs()?);
        *t += 1;
    }
    Ok(())
}

/// Steps the model through `input`'s currents once.
fn model_block(model: &mut Model, input: &Input) {
    if input.restarts {
        model.reset();
    }
    for &i in &input.currents {
        model
            .advance(i, 0.0, black_box(STEP))
            .expect("the step inputs keep the default plant finite");
    }
    black_box(model.x());
}

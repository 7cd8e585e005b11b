//! Case 1 runs to time: in this process (serial on one plant, parallel from a plant source),
//! and as whole `pilc run` processes.

use std::cell::RefCell;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use pilc::config::Config;
use pilc::plant::{Plant, PlantSource};
use pilc::schedule::{run_parallel, run_schedule};

use crate::measure::median;
use crate::BenchError;

/// The serial run of `config` on `plant`, keeping the first error.
pub fn serial_run<'a>(
    config: &'a Config,
    plant: &'a mut dyn Plant,
    err: &'a RefCell<Option<BenchError>>,
) -> impl FnMut() + 'a {
    move || {
        if let Err(e) = run_schedule(config, plant, |_| {}) {
            err.borrow_mut().get_or_insert(e.into());
        }
    }
}

/// The parallel run of `config` on `source` with `jobs` workers, keeping the first error.
pub fn parallel_run<'a>(
    config: &'a Config,
    source: &'a dyn PlantSource,
    jobs: usize,
    err: &'a RefCell<Option<BenchError>>,
) -> impl FnMut() + 'a {
    move || {
        if let Err(e) = run_parallel(config, source, jobs, |_| {}, &Default::default()) {
            err.borrow_mut().get_or_insert(e.into());
        }
    }
}

/// Median wall time of the `pilc` executable `pilc` with each of `variants` (its arguments),
/// `reps` runs of each, the alternatives interleaved so that a change of load hits all alike.
pub fn process_times(
    pilc: &Path,
    variants: &[Vec<String>],
    reps: usize,
) -> Result<Vec<f64>, BenchError> {
    let mut times = vec![Vec::new(); variants.len()];
    for _ in 0..reps {
        for (k, args) in variants.iter().enumerate() {
            let t0 = Instant::now();
            let out =
                Command::new(pilc)
                    .args(args)
                    .output()
                    .map_err(|source| BenchError::Start {
                        program: pilc.to_path_buf(),
                        source,
                    })?;
            times[k].push(t0.elapsed().as_secs_f64());
            if !out.status.success() {
                return Err(BenchError::Process {
                    args: args.join(" "),
                    stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
                });
            }
        }
    }
    Ok(times.into_iter().map(median).collect())
}

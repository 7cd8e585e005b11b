//! `cargo xtask cross-check`: the FMI Cross-Check kit of the stage, laid out as the cross-check
//! repository wants it, `<target>/cross-check/fmus/2.0/cs/<platform>/<tool>/<version>/<model>/`:
//! the packaged FMU, `_in.csv` (the input), `_ref.csv` (the expected outputs), `_ref.opt` (the
//! experiment) and `ReadMe.md`. Every file is written atomically (temp file + rename).
//!
//! The input is continuous (piecewise linear, no two rows at one time): masters differ only at
//! input steps (fmpy 0.3.32 ends a communication interval at a step and takes the right value on a
//! point; fmi-sim 0.7 samples at communication points only and takes the left value), and with no
//! steps both sample the same input: the value interpolated at each communication point
//! `t_k = t0 + k h`, held by the FMU over `[t_k, t_k + h]` (fmpy's `Input.findEvents` finds no
//! event, so `simulateCS` never splits an interval; fmi-sim never does). The reference is the
//! `ballscrew_model::Plant` driven by that convention: `advance(i(t_k), 0, t_{k+1} - t_k)`, with
//! `i(t_k)` interpolated as fmpy's `Input.interpolate` does (fmi-sim's formula differs by an ulp).

use std::fs;
use std::path::{Path, PathBuf};

use ballscrew_model::{Params, Plant};

use crate::package::{package, platform_folder, target_dir, Toolchain};
use crate::Result;

/// The exporting tool's name in the kit path (the FMU's generationTool is `ballscrew-stage`).
pub const TOOL: &str = "ballscrew-stage";
const MODEL_IDENTIFIER: &str = "BallScrewStage";
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

const START: f64 = 0.0;
/// The FMU's DefaultExperiment: 3 s at 1 ms.
const STOP: f64 = 3.0;
const STEP: f64 = 1e-3;
/// Not used by the FMU (fixed-step RK4); the cross-check rules want a value.
const REL_TOL: f64 = 1e-4;

/// Motor current `i` \[A\]: rows `(time, i)`, linear in between, times strictly increasing (no
/// steps). A slow ramp starts the stage (presliding up to the breakaway at K_T i = T_c,
/// i = 4.48 A), a 3 ms ramp reverses it, a slow ramp (through presliding again) reverses it once
/// more, then two more 3 ms ramps. The steep ramps are centred where steps used to be. `T_ext`
/// stays 0.
const INPUT: &[(f64, f64)] = &[
    (0.0, 0.0),
    (0.3, 7.0),
    (0.799, 7.0),
    (0.802, -7.0),
    (1.3, -7.0),
    (1.7, 6.5),
    (2.199, 6.5),
    (2.202, -6.0),
    (2.599, -6.0),
    (2.602, 5.5),
    (3.0, 5.5),
];

/// Writes the kit; returns its folder.
pub fn run(args: &[String]) -> Result<Vec<PathBuf>> {
    if !args.is_empty() {
        return Err(format!("cross-check takes no arguments, got {args:?}"));
    }
    check_input(INPUT)?;
    let fmu = package(&crate::stage_spec(), Toolchain::Portable)?.fmi2;
    let dir = target_dir()?
        .join("cross-check/fmus/2.0/cs")
        .join(platform_folder()?)
        .join(TOOL)
        .join(VERSION)
        .join(MODEL_IDENTIFIER);
    fs::create_dir_all(&dir).map_err(|e| format!("create {}: {e}", dir.display()))?;

    let id = MODEL_IDENTIFIER;
    let fmu_bytes = fs::read(&fmu).map_err(|e| format!("read {}: {e}", fmu.display()))?;
    let in_csv = input_csv(INPUT);
    let ref_csv = reference_csv(&reference(INPUT)?);
    for (name, text) in [("_in.csv", &in_csv), ("_ref.csv", &ref_csv)] {
        // The cross-check rules cap CSV files at 1 MB.
        if text.len() >= 1_000_000 {
            return Err(format!(
                "{id}{name} would be {} bytes (>= 1 MB)",
                text.len()
            ));
        }
    }
    let opt =
        format!("StartTime,{START:?}\nStopTime,{STOP:?}\nStepSize,{STEP:?}\nRelTol,{REL_TOL:?}\n");
    write_atomic(&dir.join(format!("{id}.fmu")), &fmu_bytes)?;
    write_atomic(&dir.join(format!("{id}_in.csv")), in_csv.as_bytes())?;
    write_atomic(&dir.join(format!("{id}_ref.csv")), ref_csv.as_bytes())?;
    write_atomic(&dir.join(format!("{id}_ref.opt")), opt.as_bytes())?;
    write_atomic(&dir.join("ReadMe.md"), readme().as_bytes())?;
    Ok(vec![dir])
}

/// A continuous input over the whole run: finite values, the first row at START, the last at
/// STOP, and every row at least one communication step after the one before. So no step (two rows
/// at one time, where the masters differ) and no ramp so steep it is a step in all but name (the
/// masters see a ramp only through its samples at communication points).
fn check_input(rows: &[(f64, f64)]) -> Result<()> {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Err("empty input".into());
    };
    if first.0 != START || last.0 != STOP {
        return Err(format!(
            "input spans [{}, {}], not the run [{START}, {STOP}]",
            first.0, last.0
        ));
    }
    if let Some(r) = rows.iter().find(|r| !(r.0.is_finite() && r.1.is_finite())) {
        return Err(format!("input row {r:?} is not finite"));
    }
    for w in rows.windows(2) {
        // 1e-9 h of slack for decimal times (0.802 - 0.799 is a hair under 3 h).
        if w[1].0 - w[0].0 < STEP * (1.0 - 1e-9) {
            return Err(format!(
                "input rows at t = {} and {} are less than one step (h = {STEP}) apart: a \
                 discontinuity or near one",
                w[0].0, w[1].0
            ));
        }
    }
    Ok(())
}

/// The input at `time` as fmpy's `Input.interpolate` computes it for a table without steps:
/// first or last value outside the rows, else `w0 v0 + (1 - w0) v1` with
/// `w0 = (t1 - time) / (t1 - t0)` on the segment found by numpy's `searchsorted` (side 'left').
fn sample(rows: &[(f64, f64)], time: f64) -> f64 {
    let i1 = rows.partition_point(|r| r.0 < time);
    if i1 == 0 {
        return rows[0].1;
    }
    if i1 == rows.len() {
        return rows[i1 - 1].1;
    }
    let ((t0, v0), (t1, v1)) = (rows[i1 - 1], rows[i1]);
    let w0 = (t1 - time) / (t1 - t0);
    w0 * v0 + (1.0 - w0) * v1
}

/// `[t, x, v, T_f]` at every communication point `t_k = START + k STEP` (as both masters compute
/// it), from the plant with the default parameters: over `[t_k, t_{k+1}]` it holds the input
/// sampled at `t_k`, the step size being `t_{k+1} - t_k` as fmpy passes it (fmi-sim passes
/// STEP, an ulp or so away).
fn reference(rows: &[(f64, f64)]) -> Result<Vec<[f64; 4]>> {
    let mut plant = Plant::new(Params::default()).map_err(|e| e.0)?;
    let record = |p: &Plant, t: f64| [t, p.x(), p.v(), p.friction_torque()];
    let n = ((STOP - START) / STEP).round() as u64;
    let point = |k: u64| START + k as f64 * STEP;
    let mut out = vec![record(&plant, START)];
    for k in 0..n {
        let (t, next) = (point(k), point(k + 1));
        plant
            .advance(sample(rows, t), 0.0, next - t)
            .map_err(|e| format!("reference at t = {t}: {}", e.0))?;
        out.push(record(&plant, next));
    }
    Ok(out)
}

fn input_csv(rows: &[(f64, f64)]) -> String {
    let mut s = String::from("\"time\",\"i\",\"T_ext\",\"noise_stream\"\n");
    for (t, i) in rows {
        s += &format!("{t:?},{i:?},0.0,0.0\n");
    }
    s
}

fn reference_csv(rows: &[[f64; 4]]) -> String {
    let mut s = String::from("\"time\",\"x\",\"v\",\"T_f\"\n");
    for [t, x, v, tf] in rows {
        s += &format!("{t:?},{x:?},{v:?},{tf:?}\n");
    }
    s
}

fn readme() -> String {
    format!(
        "# {MODEL_IDENTIFIER} — FMI 2.0 Co-Simulation cross-check kit\n\
         \n\
         The ball-screw stage of this project (`model/`, exported by `fmu/`, tool `{TOOL}` \
         {VERSION}), laid out by the FMI Cross-Check rules. Written by `cargo xtask cross-check` \
         (`xtask/src/cross_check.rs`), which packages the FMU first.\n\
         \n\
         - `{MODEL_IDENTIFIER}.fmu`: the packaged FMU (`<target>/fmu/{MODEL_IDENTIFIER}.fmu`), \
         default parameters (Dahl friction).\n\
         - `{MODEL_IDENTIFIER}_in.csv`: motor current `i` [A], continuous: linear between rows, \
         no two rows at one time (no steps). A slow ramp starts the stage through the presliding \
         region (breakaway at 4.48 A); 3 ms ramps and a slow ramp reverse it four times. \
         `T_ext` = 0, `noise_stream` = 0 (no noise at the default parameters).\n\
         - `{MODEL_IDENTIFIER}_ref.csv`: `x` [m], `v` [m/s], `T_f` [N m] at every communication \
         point t_k = k h, computed with `ballscrew_model::Plant` (no FMU): the input interpolated \
         at t_k is held over [t_k, t_k + h], as a master holds what it sets before `fmi2DoStep`.\n\
         - `{MODEL_IDENTIFIER}_ref.opt`: StartTime {START:?} s, StopTime {STOP:?} s, StepSize \
         {STEP:?} s (the communication step), RelTol {REL_TOL:?} (unused: the FMU integrates with \
         fixed RK4 sub-steps).\n\
         \n\
         Regenerate: `cargo xtask cross-check` (prints this folder). Checked by \
         `tests/python/test_cross_check.py` (fmpy) and `tests/python/test_fmi_sim.py` (fmi-sim).\n\
         \n\
         Masters differ only at input steps, by up to one communication step. fmpy 0.3.32 ends an \
         interval at a step inside it (the new value applies from its exact time) and, at a step \
         on a communication point, takes the value after it; fmi-sim 0.7 sets the input at \
         communication points only and, on one, takes the value before the step: a step inside an \
         interval reaches the FMU at the next point, one on a point one step late. This kit's \
         input has no steps, so both masters set the same interpolated value at every point (up to an ulp) and \
         agree with this reference to rounding: fmpy 0.3.32 bit for bit, fmi-sim 0.7 within 4e-17 m \
         in `x`, 3e-16 m/s in `v`, 1e-12 N m in `T_f` (measured; the tests allow 1e-14 m, \
         1e-13 m/s, 1e-8 N m). With this input's 3 ms ramps made steps, \
         fmi-sim and fmpy differ by 5.7e-5 m in `x` (steps at k h + h/2) and 1.1e-4 m (steps on \
         communication points).\n"
    )
}

/// Writes `path` through a temp file in the same folder and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("file");
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let written = fs::write(&tmp, bytes)
        .and_then(|()| fs::File::open(&tmp)?.sync_all())
        .and_then(|()| fs::rename(&tmp, path));
    written.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        format!("write {}: {e}", path.display())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_follows_fmpy_interpolation() {
        let rows = [(0.0, 0.0), (1.0, 2.0), (1.5, 2.0), (2.0, -1.0)];
        assert_eq!(sample(&rows, -1.0), 0.0);
        assert_eq!(sample(&rows, 0.25), 0.5);
        assert_eq!(sample(&rows, 1.0), 2.0); // on a row: its value
        assert_eq!(sample(&rows, 1.75), 0.5);
        assert_eq!(sample(&rows, 3.0), -1.0);
    }

    #[test]
    fn input_is_continuous() {
        check_input(INPUT).unwrap();
        let ok = [(START, 0.0), (0.001, 1.0), (STOP, 1.0)];
        check_input(&ok).unwrap();
        // A step (two rows at one time) and a ramp shorter than a step are refused,
        for bad in [0.5, 0.5 + 0.9 * STEP] {
            let rows = [(START, 0.0), (0.5, 0.0), (bad, 1.0), (STOP, 1.0)];
            assert!(check_input(&rows).is_err(), "{rows:?} accepted");
        }
        // and so are decreasing times, a short span and a non-finite value.
        assert!(check_input(&[(START, 0.0), (0.5, 0.0), (0.4, 1.0), (STOP, 1.0)]).is_err());
        assert!(check_input(&[(START, 0.0), (2.0, 1.0)]).is_err());
        assert!(check_input(&[(START, 0.0), (1.0, f64::NAN), (STOP, 1.0)]).is_err());
        assert!(check_input(&[]).is_err());
    }

    #[test]
    fn reference_holds_the_sample_at_each_point() {
        let rows = [(START, 0.0), (0.0105, 10.0), (0.0135, -10.0), (STOP, -10.0)];
        let r = reference(&rows).unwrap();
        assert_eq!(r.len(), (STOP / STEP).round() as usize + 1);
        assert!(r
            .iter()
            .enumerate()
            .all(|(k, row)| row[0] == k as f64 * STEP));
        // Step k holds i(t_k): one plant step per interval, no split at the rows.
        let mut p = Plant::new(Params::default()).unwrap();
        for k in 0..20u32 {
            let t = f64::from(k) * STEP;
            p.advance(sample(&rows, t), 0.0, f64::from(k + 1) * STEP - t)
                .unwrap();
            assert_eq!(r[k as usize + 1][1], p.x(), "x at step {}", k + 1);
        }
        assert!((sample(&rows, 0.011) - 20.0 / 3.0).abs() < 1e-12);
    }
}

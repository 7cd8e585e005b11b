//! Open-loop trajectory of the stage for cross-tool tests.
//!
//! `trajectory --input in.csv --step 0.001 --stop 3.0 [--friction dahl|approx|none] [--output out.csv]`
//!
//! `in.csv` has header `time,i`: a piecewise-constant current; a row's value holds from its time on,
//! and of rows with the same time the later wins (as in fmpy). The value in force at a time `s` is
//! the last row with time <= s + 1e-12 (the first row before that).
//!
//! Two rows with the same time are an input event (a jump of the current), as for fmpy. Like fmpy
//! with an FMU that can handle variable communication step sizes, the communication interval
//! `[t_k, t_k + step)` is split at every event strictly inside it (not within fmpy's `isclose`, a
//! relative 1e-9, of `t_k` or `t_k + step`); each piece is advanced with the value in force at its
//! start, so the new value applies from the event's exact time on. Rows at other times are
//! sampled only at piece starts (fmpy interpolates between rows, equal for a piecewise-constant
//! input written as rows at both ends of each segment). Output, header `time,x,v,T_f`, has a row
//! at every `t_k = k step` up to `stop`.

use ballscrew_model::{FrictionModel, Params, Plant};
use std::io::Write;
use std::process::ExitCode;

struct Args {
    input: String,
    step: f64,
    stop: f64,
    friction: FrictionModel,
    output: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut input = None;
    let (mut step, mut stop, mut friction, mut output) = (None, None, FrictionModel::Dahl, None);
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        let num = |v: String| match v.parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
            _ => Err(format!("{flag} must be a finite number > 0, got {v:?}")),
        };
        match flag.as_str() {
            "--input" => input = Some(value()?),
            "--step" => step = Some(num(value()?)?),
            "--stop" => stop = Some(num(value()?)?),
            "--friction" => {
                let v = value()?;
                friction = FrictionModel::from_name(&v)
                    .ok_or_else(|| format!("--friction must be dahl, approx or none, got {v:?}"))?;
            }
            "--output" => output = Some(value()?),
            _ => return Err(format!("unknown argument {flag:?}")),
        }
    }
    Ok(Args {
        input: input.ok_or("--input is required")?,
        step: step.ok_or("--step is required")?,
        stop: stop.ok_or("--stop is required")?,
        friction,
        output,
    })
}

/// Rows `(time, i)` of the input file, times non-decreasing.
fn read_input(path: &str) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    match lines.next() {
        Some((_, h)) if h.split(',').map(str::trim).eq(["time", "i"]) => {}
        _ => return Err(format!("{path}: header must be `time,i`")),
    }
    let mut rows: Vec<(f64, f64)> = Vec::new();
    for (n, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = match f[..] {
            [t, i] => t.parse::<f64>().ok().zip(i.parse::<f64>().ok()),
            _ => None,
        };
        let (t, i) = parsed
            .filter(|(t, i)| t.is_finite() && i.is_finite())
            .ok_or_else(|| {
                format!(
                    "{path}:{}: expected two finite numbers, got {line:?}",
                    n + 1
                )
            })?;
        if rows.last().is_some_and(|&(tl, _)| t < tl) {
            return Err(format!("{path}:{}: time {t} decreases", n + 1));
        }
        rows.push((t, i));
    }
    if rows.is_empty() {
        return Err(format!("{path}: no data rows"));
    }
    Ok(rows)
}

/// Input events: the times shared by two consecutive rows (as fmpy's `Input.findEvents`), sorted.
fn input_events(rows: &[(f64, f64)]) -> Vec<f64> {
    let mut events: Vec<f64> = rows
        .windows(2)
        .filter(|w| w[0].0 == w[1].0)
        .map(|w| w[0].0)
        .collect();
    events.dedup();
    events
}

/// Python's `math.isclose` with its default tolerance (relative 1e-9), as fmpy compares times.
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

fn run(args: &Args) -> Result<(), String> {
    let rows = read_input(&args.input)?;
    let params = Params {
        friction: args.friction,
        ..Params::default()
    };
    let mut plant = Plant::new(params).map_err(|e| e.0)?;
    let n = (args.stop / args.step + 1e-9).floor() as u64;
    let mut out = String::from("time,x,v,T_f\n");
    let events = input_events(&rows);
    let mut row = 0;
    let mut event = 0;
    for k in 0..=n {
        let t = k as f64 * args.step;
        out.push_str(&format!(
            "{t},{},{},{}\n",
            plant.x(),
            plant.v(),
            plant.friction_torque()
        ));
        if k == n {
            break;
        }
        let end = (k + 1) as f64 * args.step;
        // Piece boundaries: t, the events strictly inside (t, end), end.
        let mut start = t;
        loop {
            while event < events.len() && (events[event] <= start || isclose(events[event], start))
            {
                event += 1;
            }
            let stop = match events.get(event) {
                Some(&e) if e < end && !isclose(e, end) => e,
                _ => end,
            };
            while row + 1 < rows.len() && rows[row + 1].0 <= start + 1e-12 {
                row += 1;
            }
            plant
                .advance(rows[row].1, 0.0, stop - start)
                .map_err(|e| e.0)?;
            if stop == end {
                break;
            }
            start = stop;
        }
    }
    match &args.output {
        Some(p) => std::fs::write(p, out).map_err(|e| format!("cannot write {p}: {e}")),
        None => std::io::stdout()
            .write_all(out.as_bytes())
            .map_err(|e| e.to_string()),
    }
}

fn main() -> ExitCode {
    match parse_args().and_then(|a| run(&a)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("trajectory: {e}");
            ExitCode::from(2)
        }
    }
}

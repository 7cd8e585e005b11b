//! The numpy anchor of the learning update: `scripts/bench_numpy.py`, built into the bench and
//! run with the project's python on the same inputs as pilc's update, writing them as raw
//! little-endian f64 and the design's filters as JSON.

use std::path::{Path, PathBuf};
use std::process::Command;

use pilc::design::Design;

/// The numpy anchor, run with the project's python.
const NUMPY_SCRIPT: &str = include_str!("../../../scripts/bench_numpy.py");

/// The inputs of one update for the script, and how often it repeats it.
pub struct NumpyCase<'a> {
    /// N: the trial has N + 1 samples.
    pub n: usize,
    /// Repetitions the median is taken over.
    pub reps: usize,
    /// The tracking error e.
    pub e: &'a [f64],
    /// The feedforward f.
    pub f: &'a [f64],
    /// The columns of Psi.
    pub psi: &'a [Vec<f64>],
}

/// The python of the project's venv: PILC_PYTHON, else `.venv/bin/python` in the current
/// folder or one above it.
fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("PILC_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let cwd = std::env::current_dir().ok()?;
    cwd.ancestors()
        .map(|d| d.join(".venv/bin/python"))
        .find(|p| p.is_file())
}

fn write_f64(path: &Path, v: &[f64]) -> std::io::Result<()> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes)
}

/// Design filters as bench_numpy.py reads them: S_n P_n and L in powers of z^-1, Q's taps; and
/// per case N, the repetitions and the number of columns.
fn design_json(d: &Design, cases: &[(usize, usize, usize)]) -> String {
    let coeffs = |tf: &pilc::design::DiscreteTf| {
        let q = tf.den.degree();
        let d0 = tf.den.lead();
        let b: Vec<f64> = (0..=q)
            .map(|i| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0)
            .collect();
        let a: Vec<f64> = (0..=q).map(|i| tf.den.coeffs()[q - i] / d0).collect();
        (b, a)
    };
    let (sp_b, sp_a) = coeffs(&d.sp);
    // 1 / prod (1 + a1 z^-1 + a2 z^-2), as one polynomial in z^-1.
    let mut l_den = vec![1.0];
    for s in &d.zpetc.sections {
        let mut next = vec![0.0; l_den.len() + 2];
        for (i, c) in l_den.iter().enumerate() {
            next[i] += c;
            next[i + 1] += c * s[0];
            next[i + 2] += c * s[1];
        }
        l_den = next;
    }
    let cases: Vec<serde_json::Value> = cases
        .iter()
        .map(|&(n, reps, p)| serde_json::json!({"n": n, "reps": reps, "p": p}))
        .collect();
    serde_json::json!({
        "sp_b": sp_b, "sp_a": sp_a,
        "l_advance": d.zpetc.advance, "l_fir": d.zpetc.fir, "l_den": l_den,
        "q_taps": d.q_taps,
        "cases": cases,
    })
    .to_string()
}

/// Why the numpy anchor did not run (the table says so in place of its figures).
#[derive(Debug, thiserror::Error)]
pub enum NumpyError {
    /// No Python to run it with.
    #[error("no .venv/bin/python (bash scripts/venv.sh makes it) and no PILC_PYTHON")]
    NoPython,
    /// Its input files could not be written.
    #[error("cannot write the inputs of bench_numpy.py")]
    Inputs(#[source] std::io::Error),
    /// Python could not be started.
    #[error("{}", python.display())]
    Start {
        /// The interpreter.
        python: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// The script failed; its standard error.
    #[error("bench_numpy.py failed: {0}")]
    Script(String),
    /// A line of its output is not JSON.
    #[error("bench_numpy.py printed a line that is not JSON")]
    Output(#[source] serde_json::Error),
}

/// Runs bench_numpy.py on `cases`: per case, (median \[s\], theta).
pub fn numpy_times(d: &Design, cases: &[NumpyCase]) -> Result<Vec<(f64, Vec<f64>)>, NumpyError> {
    let py = python().ok_or(NumpyError::NoPython)?;
    let dir = std::env::temp_dir().join(format!("pilc-bench-numpy-{}", std::process::id()));
    let io = NumpyError::Inputs;
    std::fs::create_dir_all(&dir).map_err(io)?;
    let result = (|| {
        let mut sizes = Vec::new();
        for c in cases {
            let n = c.n;
            write_f64(&dir.join(format!("n{n}_e.f64")), c.e).map_err(io)?;
            write_f64(&dir.join(format!("n{n}_f.f64")), c.f).map_err(io)?;
            for (i, col) in c.psi.iter().enumerate() {
                write_f64(&dir.join(format!("n{n}_psi{i}.f64")), col).map_err(io)?;
            }
            sizes.push((n, c.reps, c.psi.len()));
        }
        std::fs::write(dir.join("design.json"), design_json(d, &sizes)).map_err(io)?;
        let script = dir.join("bench_numpy.py");
        std::fs::write(&script, NUMPY_SCRIPT).map_err(io)?;
        // Older OpenBLAS builds need these on some processors and are slowed by them: a
        // current numpy runs without (they are left alone everywhere else). One BLAS thread,
        // as pilc's update has: on a busy machine a second one spins and slows numpy down
        // (1e4 rows: 12 ms with two threads against ~0.5 ms with one), an unfairly easy anchor.
        let out = Command::new(&py)
            .arg(&script)
            .arg(&dir)
            .env_remove("OPENBLAS_CORETYPE")
            .env_remove("OPENBLAS_L2_SIZE")
            .env("OPENBLAS_NUM_THREADS", "1")
            .env("OMP_NUM_THREADS", "1")
            .output()
            .map_err(|source| NumpyError::Start {
                python: py.clone(),
                source,
            })?;
        if !out.status.success() {
            return Err(NumpyError::Script(
                String::from_utf8_lossy(&out.stderr).trim().to_string(),
            ));
        }
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        text.lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).map_err(NumpyError::Output)?;
                let theta = v["theta"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default();
                Ok((v["median_s"].as_f64().unwrap_or(f64::NAN), theta))
            })
            .collect()
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}

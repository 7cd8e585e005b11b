//! `pilc.Session`: a learning session folder, the same as `pilc init` and `pilc step` write,
//! so that the CLI and Python can take turns on it. Each call opens the folder afresh.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use numpy::PyArray1;
use pilc::config::Method;
use pilc::run_folder::Staging;
use pilc::session::{feedforward_rel, Session, StepRequest};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::ConfigArgs;
use crate::errors::{self, IntoPy};
use crate::interrupt::{interruptible, pending_signal};

/// Makes the session folder `folder` (it must not exist, unless `overwrite`) for the
/// configuration; returns the folder.
#[pyfunction]
#[pyo3(signature = (folder, config_path=None, config_json=None, case=None, methods=None,
    overwrite=false))]
pub fn session_init(
    py: Python<'_>,
    folder: PathBuf,
    config_path: Option<PathBuf>,
    config_json: Option<String>,
    case: Option<u32>,
    methods: Option<Vec<String>>,
    overwrite: bool,
) -> PyResult<String> {
    let config = ConfigArgs {
        path: config_path,
        json: config_json,
        case,
        methods,
    }
    .load(1)?;
    let staging = Staging::begin(&folder, overwrite).py_err()?;
    py.detach(|| Session::init(config, staging.dir()))
        .py_err()?;
    if let Some(e) = pending_signal(py) {
        return Err(e);
    }
    Ok(staging.commit().py_err()?.display().to_string())
}

/// The session's state: `next_trial`, `methods`, `ts`, `next_reference` and `summary_json`
/// (None before the first step).
#[pyfunction]
pub fn session_info<'py>(py: Python<'py>, folder: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let session = Session::open(&folder).py_err()?;
    let info = PyDict::new(py);
    info.set_item("folder", session.dir.display().to_string())?;
    info.set_item("next_trial", session.state.next_trial)?;
    let methods: Vec<&str> = session.config().methods.iter().map(|m| m.name()).collect();
    info.set_item("methods", methods)?;
    info.set_item("ts", session.config().design.ts)?;
    let next = session
        .config()
        .reference_of_trial(session.state.next_trial)
        .map(|(name, _)| name.to_string());
    info.set_item("next_reference", next)?;
    let summary = session.summary.as_ref().map(pilc::run_folder::summary_json);
    info.set_item("summary_json", summary)?;
    Ok(info)
}

fn method_of(session: &Session, name: &str) -> PyResult<Method> {
    let m = Method::parse(name).py_err()?;
    if !session.config().methods.contains(&m) {
        return Err(errors::SessionError::new_err(format!(
            "{name} is not a method of the session {} (its methods: {})",
            session.dir.display(),
            session
                .config()
                .methods
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(m)
}

/// The feedforward file of `method` for the session's next trial: `t_s`, `r_m` and `f_A` as
/// numpy arrays.
#[pyfunction]
pub fn session_feedforward<'py>(
    py: Python<'py>,
    folder: PathBuf,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    // Opening checks the next trial's files against their digests.
    let session = Session::open(&folder).py_err()?;
    let m = method_of(&session, method)?;
    let path = session
        .dir
        .join(feedforward_rel(session.state.next_trial, m));
    let text = std::fs::read_to_string(&path).map_err(|e| {
        errors::SessionError::new_err(format!("cannot read {}: {e}", path.display()))
    })?;
    let columns = parse_columns(&text, 3)
        .map_err(|e| errors::SessionError::new_err(format!("{}: {e}", path.display())))?;
    let dict = PyDict::new(py);
    for (name, column) in ["t_s", "r_m", "f_A"].into_iter().zip(columns) {
        dict.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Ok(dict)
}

/// The numeric columns of a CSV with a header line and `n` columns.
fn parse_columns(text: &str, n: usize) -> Result<Vec<Vec<f64>>, String> {
    let mut columns = vec![Vec::new(); n];
    for (k, line) in text.lines().enumerate().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != n {
            return Err(format!("line {}: {} fields, not {n}", k + 1, fields.len()));
        }
        for (c, f) in columns.iter_mut().zip(fields) {
            c.push(
                f.trim()
                    .parse()
                    .map_err(|e| format!("line {}: {f:?}: {e}", k + 1))?,
            );
        }
    }
    Ok(columns)
}

/// A measured trial as a file for the session: `t_s,x_m`.
fn write_measured(path: &Path, t: &[f64], x: &[f64]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "t_s,x_m")?;
    for (t, x) in t.iter().zip(x) {
        // Rust's `{}` of an f64 is its shortest round-trip form.
        writeln!(out, "{t},{x}")?;
    }
    out.flush()
}

/// Learns from the measured trial of every method (`measured`: method, `x_m`, and `t_s` when
/// given, else the trial's grid) and writes the session's next version with its report; returns
/// each method's RMS of that trial [m].
#[pyfunction]
#[pyo3(signature = (folder, measured, reference=None, report=true))]
pub fn session_step<'py>(
    py: Python<'py>,
    folder: PathBuf,
    measured: Vec<(String, Vec<f64>, Option<Vec<f64>>)>,
    reference: Option<String>,
    report: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !folder.is_dir() {
        return Err(errors::SessionError::new_err(format!(
            "{} is not a pilc session: no such folder (Session.init makes one)",
            folder.display()
        )));
    }
    let files = tempfile::tempdir()
        .map_err(|e| errors::PilcError::new_err(format!("cannot make a temporary folder: {e}")))?;
    let ts = Session::open(&folder).py_err()?.config().design.ts;
    let mut request = StepRequest {
        measured: Vec::new(),
        reference,
    };
    for (name, x, t) in &measured {
        let m = Method::parse(name).py_err()?;
        let grid: Vec<f64>;
        let t = match t {
            Some(t) if t.len() == x.len() => t,
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "{name}: t_s has {} samples and x_m {}",
                    t.len(),
                    x.len()
                )))
            }
            None => {
                grid = (0..x.len()).map(|k| k as f64 * ts).collect();
                &grid
            }
        };
        let path = files.path().join(format!("{name}.csv"));
        write_measured(&path, t, x).map_err(|e| {
            errors::PilcError::new_err(format!("cannot write {}: {e}", path.display()))
        })?;
        request.measured.push((m, path));
    }
    let stop = AtomicBool::new(false);
    let (result, raised) = interruptible(
        py,
        &stop,
        |_, _| Ok(()),
        |_| -> PyResult<(Staging, BTreeMap<&'static str, f64>)> {
            // The lock first: no other step may change the session between reading and
            // replacing it.
            let staging = Staging::begin_update(&folder).py_err()?;
            let session = Session::open(&folder).py_err()?;
            let outcome = session.step(&request, staging.dir()).py_err()?;
            if report {
                pilc_report::write_report(staging.dir()).py_err()?;
            }
            let rms = outcome
                .records
                .iter()
                .map(|r| (r.method.name(), r.rms_m))
                .collect();
            Ok((staging, rms))
        },
    );
    if let Some(e) = raised {
        return Err(e);
    }
    let (staging, rms) = result?;
    if let Some(e) = pending_signal(py) {
        return Err(e);
    }
    staging.commit().py_err()?;
    let dict = PyDict::new(py);
    for (m, v) in rms {
        dict.set_item(m, v)?;
    }
    Ok(dict)
}

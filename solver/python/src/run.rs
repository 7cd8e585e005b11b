//! `pilc.run`: the schedule of one case against the plant, as `pilc run` runs it, with the
//! results kept in memory ([`RunResult`]) and, when asked, the same run folder written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use numpy::{PyArray1, PyArrayMethods};
use pilc::config::{Config, Method};
use pilc::plant::{run_source, FmuLog, PlantSource};
use pilc::run_folder::{summary_json, SignalFormat, Staging, Summary, TrialSeries};
use pilc::schedule::{run_parallel, RunOutput};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::ConfigArgs;
use crate::errors::{self, to_py, IntoPy};
use crate::fmu_cache;
use crate::interrupt::{interruptible, pending_signal};

/// The columns of a trial's signals, as in the trial CSV.
pub const SIGNAL_COLUMNS: [&str; 8] =
    ["t_s", "r_m", "x_m", "e_m", "f_A", "i_A", "T_f_Nm", "comp_A"];

/// The plants of a run: the embedded model, or the FMU at `fmu` (the last run's, when it is
/// the same file).
pub fn plant_source(
    plant: Option<&str>,
    fmu: Option<&Path>,
    config: &Config,
) -> PyResult<Box<dyn PlantSource>> {
    let file = match (plant, fmu) {
        (Some("embedded"), Some(_)) => {
            return Err(errors::ConfigError::new_err(
                "plant \"embedded\" and fmu contradict each other: the embedded model uses no FMU",
            ))
        }
        (Some("embedded"), None) => None,
        (Some("fmu") | None, Some(path)) => Some(fmu_cache::open(path, &config.plant).py_err()?),
        (Some("fmu") | None, None) => {
            return Err(errors::FmuError::new_err(
                "plant \"fmu\": no FMU given and none bundled with this pilc",
            ))
        }
        (Some(other), _) => {
            return Err(PyValueError::new_err(format!(
                "plant must be \"fmu\" or \"embedded\", not {other:?}"
            )))
        }
    };
    run_source(file, &config.plant, config.trial_length, FmuLog::Problems).py_err()
}

/// Runs the schedule of the configuration (see the Python wrapper `pilc.run`); `progress` is
/// called with the number of trials done (0 first) and the total.
#[pyfunction]
#[pyo3(signature = (config_path=None, config_json=None, case=None, fmu=None, plant=None,
    methods=None, out=None, overwrite=false, report=true, jobs=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    config_path: Option<PathBuf>,
    config_json: Option<String>,
    case: Option<u32>,
    fmu: Option<PathBuf>,
    plant: Option<String>,
    methods: Option<Vec<String>>,
    out: Option<PathBuf>,
    overwrite: bool,
    report: bool,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<RunResult> {
    let config = ConfigArgs {
        path: config_path,
        json: config_json,
        case,
        methods,
    }
    .load(1)?;
    let jobs = match jobs {
        Some(0) => return Err(PyValueError::new_err("jobs must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // The output folder is checked (free, writable, not locked) before the first trial.
    let staging = out
        .as_deref()
        .map(|dest| Staging::begin(dest, overwrite))
        .transpose()
        .py_err()?;
    let source = plant_source(plant.as_deref(), fmu.as_deref(), &config)?;
    let total = config.total_trials();
    let tell = |py: Python<'_>, done: usize| -> PyResult<()> {
        if let Some(f) = &progress {
            f.call1(py, (done, total))?;
        }
        Ok(())
    };
    tell(py, 0)?;
    let stop = AtomicBool::new(false);
    let (result, raised) = interruptible(py, &stop, tell, |tx| {
        let mut done = 0;
        run_parallel(
            &config,
            source.as_ref(),
            jobs,
            |_| {
                done += 1;
                let _ = tx.send(done);
            },
            &stop,
        )
    });
    if let Some(e) = raised {
        // Nothing is kept: the staging folder goes with `staging`.
        return Err(e);
    }
    let mut output = result.py_err()?;
    output.summary.signals = SignalFormat::Csv;
    if let Some(staging) = staging {
        write_folder(py, staging, &output, report)?;
    }
    RunResult::new(py, output)
}

/// Writes the run folder (and its report) into `staging` with the GIL released and puts it in
/// place, unless a signal came meanwhile (then nothing is left).
fn write_folder(
    py: Python<'_>,
    staging: Staging,
    output: &RunOutput,
    report: bool,
) -> PyResult<PathBuf> {
    py.detach(|| -> PyResult<()> {
        output.write(staging.dir()).py_err()?;
        if report {
            pilc_report::write_report(staging.dir()).py_err()?;
        }
        Ok(())
    })?;
    if let Some(e) = pending_signal(py) {
        return Err(e);
    }
    staging.commit().py_err()
}

/// The signals of one (method, trial) as numpy arrays, in [`SIGNAL_COLUMNS`] order, and
/// whether the trial had a compensation signal (else `comp_A` is NaN).
struct SignalArrays {
    arrays: Vec<Py<PyArray1<f64>>>,
    compensation: bool,
}

/// What a run produced: its summary and, per (method, trial), the signals as read-only numpy
/// arrays that own the vectors the trial loop filled (no copy).
#[pyclass(module = "pilc._native", frozen)]
pub struct RunResult {
    summary: Summary,
    summary_json: String,
    signals: BTreeMap<(Method, usize), SignalArrays>,
}

impl RunResult {
    fn new(py: Python<'_>, output: RunOutput) -> PyResult<Self> {
        let summary_json = summary_json(&output.summary);
        let mut signals = BTreeMap::new();
        for (key, s) in output.series {
            let n = s.len();
            let compensation = s.compensation.is_some();
            let comp = s.compensation.unwrap_or_else(|| vec![f64::NAN; n]);
            let columns = [s.t, s.r, s.x, s.e, s.f, s.i, s.t_f, comp];
            let arrays = columns
                .into_iter()
                .map(|v| {
                    let a = PyArray1::from_vec(py, v);
                    a.getattr("flags")?.setattr("writeable", false)?;
                    Ok(a.unbind())
                })
                .collect::<PyResult<Vec<_>>>()?;
            signals.insert(
                key,
                SignalArrays {
                    arrays,
                    compensation,
                },
            );
        }
        Ok(Self {
            summary: output.summary,
            summary_json,
            signals,
        })
    }

    fn method(&self, name: &str) -> PyResult<Method> {
        let m = Method::parse(name).py_err()?;
        if !self.summary.settings.methods.contains(&m) {
            return Err(errors::ConfigError::new_err(format!(
                "method {name} did not run (this run's methods: {})",
                self.summary
                    .settings
                    .methods
                    .iter()
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        Ok(m)
    }

    /// The run as [`RunOutput`] again (the signals copied back out of the arrays).
    fn output(&self, py: Python<'_>) -> PyResult<RunOutput> {
        let mut series = BTreeMap::new();
        for (&(m, j), signals) in &self.signals {
            let column = |k: usize| -> PyResult<Vec<f64>> {
                Ok(signals.arrays[k].bind(py).readonly().as_slice()?.to_vec())
            };
            let comp = column(7)?;
            series.insert(
                (m, j),
                TrialSeries {
                    t: column(0)?,
                    r: column(1)?,
                    x: column(2)?,
                    e: column(3)?,
                    f: column(4)?,
                    i: column(5)?,
                    t_f: column(6)?,
                    compensation: signals.compensation.then_some(comp),
                },
            );
        }
        Ok(RunOutput {
            summary: self.summary.clone(),
            series,
        })
    }
}

#[pymethods]
impl RunResult {
    /// summary.json's text.
    fn summary_json(&self) -> &str {
        &self.summary_json
    }

    /// RMS of the error of each trial of `method` [m].
    fn rms<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.method(method)?;
        let v = self.summary.trials(m).iter().map(|t| t.rms_m).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// The theta applied in each trial of `method`, trials x components (no components for
    /// S-ILC).
    fn theta<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyAny>> {
        let m = self.method(method)?;
        let rows = self.summary.trials(m);
        let k = self
            .summary
            .method_parameters
            .get(&m)
            .map_or(0, |p| p.len());
        let mut flat = Vec::with_capacity(rows.len() * k);
        for t in rows {
            match &t.theta_applied {
                Some(th) if th.len() == k => flat.extend_from_slice(th),
                _ => flat.extend(std::iter::repeat_n(f64::NAN, k)),
            }
        }
        Ok(PyArray1::from_vec(py, flat)
            .reshape([rows.len(), k])?
            .into_any())
    }

    /// The signals of `method`'s trial `trial` (1-based): a dict of column name to read-only
    /// numpy array, in the trial CSV's column order.
    fn signals<'py>(
        &self,
        py: Python<'py>,
        method: &str,
        trial: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = self.method(method)?;
        let signals = self.signals.get(&(m, trial)).ok_or_else(|| {
            PyValueError::new_err(format!(
                "{method} has no trial {trial} in this run (trials 1 to {})",
                self.summary.trials(m).len()
            ))
        })?;
        let dict = PyDict::new(py);
        for (name, a) in SIGNAL_COLUMNS.iter().zip(&signals.arrays) {
            dict.set_item(name, a.bind(py))?;
        }
        Ok(dict)
    }

    /// Writes the run folder `folder` with report.html and its figures (`report=False`: without
    /// them), as `pilc run --out folder` does.
    #[pyo3(signature = (folder, overwrite=false, report=true))]
    fn write(
        &self,
        py: Python<'_>,
        folder: PathBuf,
        overwrite: bool,
        report: bool,
    ) -> PyResult<String> {
        let output = self.output(py)?;
        let staging = Staging::begin(&folder, overwrite).map_err(|e| to_py(&e))?;
        let dir = write_folder(py, staging, &output, report)?;
        Ok(dir.display().to_string())
    }
}

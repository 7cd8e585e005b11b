//! Robustness studies: one base run, many variations of its settings, run in parallel on every
//! core of one machine and split into shards for many (a batch system such as Slurm runs the
//! shards; `merge` joins their tables into the one a single process gives).
//!
//! A sweep folder holds `sweep.json` (what was run: the spec, the runs, the shard),
//! `runs/run-<index>.csv` (each finished run's rows, written atomically as it finishes, so an
//! interrupted sweep resumes where it stopped) and `results.csv` (every row, in run order).

pub mod apply;
pub mod plants;
pub mod results;
pub mod spec;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::config::{Config, ConfigError};
use crate::method::Method;
use crate::run_folder::{write_atomic, Summary};
use apply::ApplyError;

pub use plants::{SweepPlant, SweepRunError};
pub use results::Row;
pub use spec::{RunPoint, SpecError, SweepSpec, Variation, VaryProblem};

/// Why a sweep cannot be expanded, run, resumed or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The spec is not valid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The base config cannot be read or is not valid.
    #[error("the sweep's base config")]
    Base(#[source] ConfigError),
    /// A file of the sweep folder cannot be read or written.
    #[error("cannot access {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The folder of a fresh sweep exists already.
    #[error("{} already exists: resume the sweep in it, or choose another folder", .0.display())]
    Exists(PathBuf),
    /// The folder to resume holds another sweep or shard.
    #[error("{} holds another sweep (or shard): only the same spec and shard can be resumed", .0.display())]
    OtherSweep(PathBuf),
    /// A `sweep.json` that does not parse.
    #[error("{}: not a sweep record", path.display())]
    Record {
        /// The file.
        path: PathBuf,
        /// Why it does not parse.
        #[source]
        source: serde_json::Error,
    },
    /// [`merge`] without folders.
    #[error("sweep merge needs at least one shard folder")]
    NoShards,
    /// A shard folder of another sweep than the first.
    #[error("{} is a shard of another sweep", .0.display())]
    ForeignShard(PathBuf),
    /// Two folders of the same shard.
    #[error("{} and {} are the same shard", .0.display(), .1.display())]
    SameShard(PathBuf, PathBuf),
    /// A shard whose runs have not all finished.
    #[error("{} is not complete ({finished} runs finished): resume it first", dir.display())]
    Incomplete {
        /// The shard folder.
        dir: PathBuf,
        /// Its finished runs.
        finished: usize,
    },
    /// Shards without a folder, `K/N` each.
    #[error("shards missing: {}", .0.join(", "))]
    MissingShards(Vec<String>),
}

/// A `K/N` that is no shard.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not of the form `K/N`.
    #[error("{0}: expected K/N, e.g. 0/4")]
    Form(String),
    /// K or N is no number.
    #[error("{0}: K and N must be whole numbers")]
    NotANumber(String),
    /// Not 0 <= K < N.
    #[error("{0}: needs 0 <= K < N")]
    Range(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `K/N`: the K-th of N shards (0-based), the runs whose index is K modulo N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard (0-based).
    pub k: usize,
    /// Of how many.
    pub n: usize,
}

impl FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::Form(s.to_string()))?;
        let number = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| ShardError::NotANumber(s.to_string()))
        };
        let (k, n) = (number(k)?, number(n)?);
        if n == 0 || k >= n {
            return Err(ShardError::Range(s.to_string()));
        }
        Ok(Shard { k, n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// The pilc that wrote it.
    pub pilc_version: String,
    /// A hash of what defines the runs (base config, methods, report trials, run points):
    /// resuming and merging refuse folders of another sweep.
    pub fingerprint: String,
    /// The shard this folder holds (None: the whole sweep).
    pub shard: Option<Shard>,
    /// Runs of the whole sweep.
    pub runs: usize,
    /// The varied settings, in the spec's order.
    pub varied: Vec<String>,
    /// The methods run.
    pub methods: Vec<Method>,
    /// The trials whose errors are reported.
    pub report_trials: Vec<usize>,
    /// Runs of this folder (its shard) that finished.
    pub finished: usize,
    /// Whether all of them did.
    pub complete: bool,
    /// The unit of each varied setting that has one (SI, as FMI names units: `N.m`).
    #[serde(default)]
    pub units: BTreeMap<String, String>,
}

/// A sweep, expanded.
pub struct Sweep {
    /// The base config every run varies.
    pub base: Config,
    /// The methods run.
    pub methods: Vec<Method>,
    /// The trials whose errors are reported.
    pub report_trials: Vec<usize>,
    /// The varied settings, in the spec's order.
    pub varied: Vec<String>,
    /// Every run, in index order.
    pub runs: Vec<RunPoint>,
}

impl Sweep {
    /// Expands `spec`; every run's config is checked before anything runs.
    pub fn new(spec: &SweepSpec) -> Result<Self, SweepError> {
        let mut base = match (&spec.case, &spec.config) {
            (_, Some(path)) => Config::from_file(path).map_err(SweepError::Base)?,
            (case, None) => {
                let n = case.unwrap_or(1);
                Config::case(n).ok_or(SweepError::Base(ConfigError::UnknownCase(n)))?
            }
        };
        if let Some(m) = &spec.methods {
            base.methods = m.clone();
        }
        base.validate().map_err(SweepError::Base)?;
        let report_trials = spec.report_trials.clone().unwrap_or_else(|| {
            let (b, a) = base.before_after();
            let mut t = vec![b, a, base.total_trials()];
            t.dedup();
            t
        });
        if let Some(j) = report_trials
            .iter()
            .find(|&&j| j == 0 || j > base.total_trials())
        {
            return Err(SpecError::ReportTrial {
                trial: *j,
                trials: base.total_trials(),
            }
            .into());
        }
        let runs = spec.runs()?;
        let varied = runs
            .first()
            .map(|r| r.values.iter().map(|(n, _)| n.clone()).collect())
            .unwrap_or_default();
        let sweep = Self {
            methods: base.methods.clone(),
            base,
            report_trials,
            varied,
            runs,
        };
        for p in &sweep.runs {
            sweep.config_of(p).map_err(|source| SpecError::Run {
                index: p.index,
                values: describe(p),
                source: Box::new(source),
            })?;
        }
        Ok(sweep)
    }

    /// The config of run `p`.
    pub fn config_of(&self, p: &RunPoint) -> Result<Config, ApplyError> {
        let mut c = apply::with_values(&self.base, &p.values)?;
        c.name = format!("{}-run{}", self.base.name, p.index);
        Ok(c)
    }

    /// How many runs of `shard` have their rows in `dir` already (a resumed sweep skips them).
    pub fn finished_in(&self, dir: &Path, shard: Option<Shard>) -> usize {
        self.shard_runs(shard)
            .iter()
            .filter(|p| run_file(dir, p.index).is_file())
            .count()
    }

    /// Checks that `dir` can be resumed as this sweep and shard (it holds this very sweep, or
    /// nothing yet) and says how many of the shard's runs it has finished, before anything is
    /// run or written.
    pub fn check_resume(&self, dir: &Path, shard: Option<Shard>) -> Result<usize, SweepError> {
        if !dir.exists() || is_empty_dir(dir) {
            return Ok(0);
        }
        self.check_record(dir, shard)?;
        Ok(self.finished_in(dir, shard))
    }

    /// `dir/sweep.json` is this sweep's and shard's.
    fn check_record(&self, dir: &Path, shard: Option<Shard>) -> Result<(), SweepError> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        let rec: SweepRecord =
            serde_json::from_str(&text).map_err(|source| SweepError::Record {
                path: path.clone(),
                source,
            })?;
        if rec.fingerprint != self.fingerprint() || rec.shard != shard {
            return Err(SweepError::OtherSweep(dir.to_path_buf()));
        }
        Ok(())
    }

    /// The runs of `shard` (all without one).
    pub fn shard_runs(&self, shard: Option<Shard>) -> Vec<&RunPoint> {
        self.runs
            .iter()
            .filter(|p| shard.is_none_or(|s| p.index % s.n == s.k))
            .collect()
    }

    fn fingerprint(&self) -> String {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        h.update(self.base.to_toml().as_bytes());
        h.update(format!(
            "{:?}{:?}{:?}",
            self.methods, self.report_trials, self.varied
        ));
        for p in &self.runs {
            for (_, v) in &p.values {
                h.update(v.to_bits().to_le_bytes());
            }
        }
        h.finalize()
            .iter()
            .take(12)
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    fn record(
        &self,
        shard: Option<Shard>,
        finished: usize,
        plant_units: &BTreeMap<String, String>,
    ) -> SweepRecord {
        let total = self.shard_runs(shard).len();
        let units = self
            .varied
            .iter()
            .filter_map(|name| {
                apply::unit_of(&self.base, name, plant_units).map(|u| (name.clone(), u))
            })
            .collect();
        SweepRecord {
            pilc_version: env!("CARGO_PKG_VERSION").to_string(),
            fingerprint: self.fingerprint(),
            shard,
            runs: self.runs.len(),
            varied: self.varied.clone(),
            methods: self.methods.clone(),
            report_trials: self.report_trials.clone(),
            finished,
            complete: finished == total,
            units,
        }
    }

    /// The rows of one run on a worker's plant; a run that cannot start is a row with its
    /// error.
    pub fn run_point<R: Runner>(
        &self,
        p: &RunPoint,
        runner: &R,
        worker: &mut R::Worker,
    ) -> Vec<Row> {
        let result = self
            .config_of(p)
            .map_err(|e| crate::error::chain(&e))
            .and_then(|c| runner.run(worker, &c).map_err(|e| crate::error::chain(&e)));
        match result {
            Ok(s) => results::rows_of(p, &self.methods, &self.report_trials, &s),
            Err(e) => results::failed_rows(p, &self.methods, &self.report_trials, e),
        }
    }

    /// Runs the runs of `shard` not yet in `dir` on every thread of the current rayon pool,
    /// each with the plant it keeps from run to run, taking the runs in index order; each
    /// run's rows are written as it finishes. Once `stop` is set no run starts (those under
    /// way finish). Then writes `results.csv` and `sweep.json`. `resume`: `dir` holds this
    /// sweep already.
    pub fn execute<R: Runner>(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        resume: bool,
        runner: &R,
        stop: &AtomicBool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SweepRecord, SweepError> {
        let plant_units = runner.parameter_units();
        self.open_folder(dir, shard, resume, &plant_units)?;
        let runs_dir = dir.join("runs");
        std::fs::create_dir_all(&runs_dir).map_err(io(&runs_dir))?;
        let todo: Vec<&RunPoint> = self
            .shard_runs(shard)
            .into_iter()
            .filter(|p| !run_file(dir, p.index).is_file())
            .collect();
        let total = todo.len();
        let (next, done) = (AtomicUsize::new(0), AtomicUsize::new(0));
        let failed = AtomicBool::new(false);
        let workers = rayon::current_num_threads().min(runner.max_workers());
        // A pool thread per worker, each with its own plant (an FMU instance is not `Send`,
        // so a worker keeps it instead of rayon's tasks, which move between threads).
        let outcomes = rayon::broadcast(|ctx| {
            if ctx.index() >= workers.max(1) {
                return Ok(());
            }
            let mut worker = runner.worker();
            while !stop.load(Ordering::SeqCst) && !failed.load(Ordering::SeqCst) {
                let Some(p) = todo.get(next.fetch_add(1, Ordering::SeqCst)) else {
                    break;
                };
                let rows = self.run_point(p, runner, &mut worker);
                let path = run_file(dir, p.index);
                if let Err(e) = write_atomic(&path, &results::csv_records(&rows)) {
                    failed.store(true, Ordering::SeqCst);
                    return Err(io(&path)(e));
                }
                progress(done.fetch_add(1, Ordering::SeqCst) + 1, total);
            }
            Ok(())
        });
        outcomes.into_iter().collect::<Result<(), SweepError>>()?;
        self.write_table(dir, shard, &plant_units)
    }

    /// `results.csv` and `sweep.json` from the run files in `dir`; `plant_units` are the
    /// plant's parameter units.
    pub fn write_table(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        plant_units: &BTreeMap<String, String>,
    ) -> Result<SweepRecord, SweepError> {
        let mut out = Vec::new();
        {
            let mut w = csv::Writer::from_writer(&mut out);
            w.write_record(results::header(&self.varied, &self.report_trials))
                .expect("in memory");
        }
        let mut finished = 0;
        for p in self.shard_runs(shard) {
            let path = run_file(dir, p.index);
            match std::fs::read(&path) {
                Ok(bytes) => {
                    out.extend_from_slice(&bytes);
                    finished += 1;
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(io(&path)(e)),
            }
        }
        let table = dir.join("results.csv");
        write_atomic(&table, &out).map_err(io(&table))?;
        let record = self.record(shard, finished, plant_units);
        let path = dir.join("sweep.json");
        let json = serde_json::to_string_pretty(&record).expect("serialises");
        write_atomic(&path, json.as_bytes()).map_err(io(&path))?;
        Ok(record)
    }

    /// A fresh folder (none yet, or an empty one), or with `resume` one of this very sweep and
    /// shard.
    fn open_folder(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        resume: bool,
        plant_units: &BTreeMap<String, String>,
    ) -> Result<(), SweepError> {
        let path = dir.join("sweep.json");
        match (dir.exists() && !is_empty_dir(dir), resume) {
            (false, _) => {
                std::fs::create_dir_all(dir).map_err(io(dir))?;
                // At once, so that a sweep killed before its first run ends can be resumed.
                let record = self.record(shard, 0, plant_units);
                let json = serde_json::to_string_pretty(&record).expect("serialises");
                write_atomic(&path, json.as_bytes()).map_err(io(&path))
            }
            (true, false) => Err(SweepError::Exists(dir.to_path_buf())),
            (true, true) => self.check_record(dir, shard),
        }
    }
}

/// Runs the config of one run to its summary, or says why it could not, on the plant a worker
/// thread keeps from run to run ([`SweepPlant`]).
pub trait Runner: Sync {
    /// What a worker keeps between its runs (its plant); it never leaves its thread.
    type Worker;
    /// A new worker's state.
    fn worker(&self) -> Self::Worker;
    /// Why a run could not finish; its chain of causes ([`crate::error::chain`]) is the text
    /// of the run's rows in `results.csv`.
    type Error: std::error::Error;
    /// Runs `config` to its summary, or says why it could not.
    fn run(&self, worker: &mut Self::Worker, config: &Config) -> Result<Summary, Self::Error>;
    /// How many workers may run at once.
    fn max_workers(&self) -> usize {
        usize::MAX
    }
    /// The unit of each plant parameter that declares one (none by default).
    fn parameter_units(&self) -> BTreeMap<String, String> {
        BTreeMap::new()
    }
}

/// Whether `dir` is a folder with nothing in it.
fn is_empty_dir(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|mut entries| entries.next().is_none())
}

fn run_file(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("run-{index:06}.csv"))
}

/// `name = value, ...` of a run point.
pub fn describe(p: &RunPoint) -> String {
    p.values
        .iter()
        .map(|(n, v)| format!("{n} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Joins the folders of the shards of one sweep into `out`: the table a single process gives.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<SweepRecord, SweepError> {
    let mut records = Vec::new();
    for d in shards {
        let path = d.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        let rec: SweepRecord =
            serde_json::from_str(&text).map_err(|source| SweepError::Record {
                path: path.clone(),
                source,
            })?;
        records.push((d.clone(), rec));
    }
    let Some((_, first)) = records.first() else {
        return Err(SweepError::NoShards);
    };
    let first = first.clone();
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    for (d, r) in &records {
        if r.fingerprint != first.fingerprint {
            return Err(SweepError::ForeignShard(d.clone()));
        }
        let k = r.shard.map_or(0, |s| s.k);
        if let Some(other) = seen.insert(k, d.clone()) {
            return Err(SweepError::SameShard(other, d.clone()));
        }
        if !r.complete {
            return Err(SweepError::Incomplete {
                dir: d.clone(),
                finished: r.finished,
            });
        }
    }
    let n = first.shard.map_or(1, |s| s.n);
    if seen.len() != n {
        let missing: Vec<String> = (0..n)
            .filter(|k| !seen.contains_key(k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        return Err(SweepError::MissingShards(missing));
    }
    let mut table = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut table);
        w.write_record(results::header(&first.varied, &first.report_trials))
            .expect("in memory");
    }
    let runs_out = out.join("runs");
    std::fs::create_dir_all(&runs_out).map_err(io(&runs_out))?;
    for index in 0..first.runs {
        let dir = &seen[&(index % n)];
        let path = run_file(dir, index);
        let bytes = std::fs::read(&path).map_err(io(&path))?;
        let copy = run_file(out, index);
        write_atomic(&copy, &bytes).map_err(io(&copy))?;
        table.extend_from_slice(&bytes);
    }
    let path = out.join("results.csv");
    write_atomic(&path, &table).map_err(io(&path))?;
    let rec = SweepRecord {
        shard: None,
        finished: first.runs,
        complete: true,
        ..first
    };
    let path = out.join("sweep.json");
    let json = serde_json::to_string_pretty(&rec).expect("serialises");
    write_atomic(&path, json.as_bytes()).map_err(io(&path))?;
    Ok(rec)
}

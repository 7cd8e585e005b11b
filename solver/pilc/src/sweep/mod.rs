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

use crate::config::{Config, ConfigError, Method};
use crate::run_folder::{write_atomic, Summary};

pub use plants::SweepPlant;
pub use results::Row;
pub use spec::{RunPoint, SpecError, SweepSpec, Variation};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error("the sweep's base config")]
    Base(#[source] ConfigError),
    #[error("cannot access {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}")]
    Folder(String),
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
    pub k: usize,
    pub n: usize,
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard {s}: expected K/N, e.g. 0/4"))?;
        let (k, n): (usize, usize) = (
            k.trim()
                .parse()
                .map_err(|_| format!("--shard {s}: K is not a number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("--shard {s}: N is not a number"))?,
        );
        if n == 0 || k >= n {
            return Err(format!("--shard {s}: needs 0 <= K < N"));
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
    pub pilc_version: String,
    /// A hash of what defines the runs (base config, methods, report trials, run points):
    /// resuming and merging refuse folders of another sweep.
    pub fingerprint: String,
    pub shard: Option<Shard>,
    pub runs: usize,
    pub varied: Vec<String>,
    pub methods: Vec<Method>,
    pub report_trials: Vec<usize>,
    /// Runs of this folder (its shard) that finished, and whether all did.
    pub finished: usize,
    pub complete: bool,
}

/// A sweep, expanded.
pub struct Sweep {
    pub base: Config,
    pub methods: Vec<Method>,
    pub report_trials: Vec<usize>,
    pub varied: Vec<String>,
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
            return Err(SpecError::Invalid(format!(
                "report_trials names trial {j}, the schedule has {}",
                base.total_trials()
            ))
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
            sweep.config_of(p).map_err(|e| {
                SpecError::Invalid(format!(
                    "run {} ({}): {}",
                    p.index,
                    describe(p),
                    crate::error::chain(&e)
                ))
            })?;
        }
        Ok(sweep)
    }

    /// The config of run `p`.
    pub fn config_of(&self, p: &RunPoint) -> Result<Config, ConfigError> {
        let mut c = apply::apply(&self.base, &p.values)?;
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

    fn record(&self, shard: Option<Shard>, finished: usize) -> SweepRecord {
        let total = self.shard_runs(shard).len();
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
            .and_then(|c| runner.run(worker, &c));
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
        self.open_folder(dir, shard, resume)?;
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
        self.write_table(dir, shard)
    }

    /// `results.csv` and `sweep.json` from the run files in `dir`.
    pub fn write_table(&self, dir: &Path, shard: Option<Shard>) -> Result<SweepRecord, SweepError> {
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
        let record = self.record(shard, finished);
        let path = dir.join("sweep.json");
        let json = serde_json::to_string_pretty(&record).expect("serialises");
        write_atomic(&path, json.as_bytes()).map_err(io(&path))?;
        Ok(record)
    }

    /// A fresh folder, or with `resume` one of this very sweep and shard.
    fn open_folder(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        resume: bool,
    ) -> Result<(), SweepError> {
        let path = dir.join("sweep.json");
        match (dir.exists(), resume) {
            (false, _) => {
                std::fs::create_dir_all(dir).map_err(io(dir))?;
                // At once, so that a sweep killed before its first run ends can be resumed.
                let json =
                    serde_json::to_string_pretty(&self.record(shard, 0)).expect("serialises");
                write_atomic(&path, json.as_bytes()).map_err(io(&path))
            }
            (true, false) => Err(SweepError::Folder(format!(
                "{} already exists: pass --resume to go on with it, or choose another --out",
                dir.display()
            ))),
            (true, true) => {
                let text = std::fs::read_to_string(&path).map_err(io(&path))?;
                let rec: SweepRecord = serde_json::from_str(&text)
                    .map_err(|e| SweepError::Folder(format!("{}: {e}", path.display())))?;
                if rec.fingerprint != self.fingerprint() || rec.shard != shard {
                    return Err(SweepError::Folder(format!(
                        "{} holds another sweep (or shard): --resume continues only the same spec",
                        dir.display()
                    )));
                }
                Ok(())
            }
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
    fn run(&self, worker: &mut Self::Worker, config: &Config) -> Result<Summary, String>;
    /// How many workers may run at once.
    fn max_workers(&self) -> usize {
        usize::MAX
    }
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
        let rec: SweepRecord = serde_json::from_str(&text)
            .map_err(|e| SweepError::Folder(format!("{}: {e}", path.display())))?;
        records.push((d.clone(), rec));
    }
    let Some((_, first)) = records.first() else {
        return Err(SweepError::Folder(
            "sweep merge needs at least one shard folder".into(),
        ));
    };
    let first = first.clone();
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    for (d, r) in &records {
        if r.fingerprint != first.fingerprint {
            return Err(SweepError::Folder(format!(
                "{} is a shard of another sweep",
                d.display()
            )));
        }
        let k = r.shard.map_or(0, |s| s.k);
        if let Some(other) = seen.insert(k, d.clone()) {
            return Err(SweepError::Folder(format!(
                "{} and {} are the same shard",
                other.display(),
                d.display()
            )));
        }
        if !r.complete {
            return Err(SweepError::Folder(format!(
                "{} is not complete ({} runs finished): resume it first",
                d.display(),
                r.finished
            )));
        }
    }
    let n = first.shard.map_or(1, |s| s.n);
    if seen.len() != n {
        let missing: Vec<String> = (0..n)
            .filter(|k| !seen.contains_key(k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        return Err(SweepError::Folder(format!(
            "shards missing: {}",
            missing.join(", ")
        )));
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

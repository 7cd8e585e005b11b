//! Writing a run folder. Every file is written atomically (a temporary file in the same folder,
//! then a rename), so a reader, or a run that was interrupted, sees either no file or the whole
//! of it; `summary.json` comes last, so a folder with a summary has all its trial files.
//!
//! Speed: the trial files are encoded and written on every core and streamed through a buffer
//! (never held whole in memory). [`write_run`] does not force them to the disk (fsync): on this
//! project's machine one fsync costs 1-3 ms, 31 of them 3x the 15 ms the Case 1 outputs may take,
//! and interruption safety comes from the renames. [`write_atomic`] (one file, e.g. the report's)
//! still does.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::parquet::write_trial_parquet;
use super::schema::{trial_csv_path, SignalFormat, Summary, TrialSeries, TRIAL_CSV_HEADER};
use super::{RunFolderError, WRITE_GATE};
use crate::method::Method;

/// Where the signals of `method`'s trial `trial` of a run of `total` trials go in `dir` in
/// `format` (None for [`SignalFormat::None`]); the Parquet file is named as the CSV, with its
/// own extension.
pub fn trial_signal_path(
    dir: &Path,
    method: Method,
    trial: usize,
    total: usize,
    format: SignalFormat,
) -> Option<PathBuf> {
    let csv = trial_csv_path(dir, method, trial, total);
    match format {
        SignalFormat::Csv => Some(csv),
        SignalFormat::Parquet => Some(csv.with_extension("parquet")),
        SignalFormat::None => None,
    }
}

/// The temporary name `path` is written under before its rename.
fn temporary(path: &Path) -> PathBuf {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    dir.join(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` so that a reader sees either the old file or the whole new one,
/// under [`WRITE_GATE`] from the temporary file's creation to its rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
    let staged = Staged::write(path, |w| w.write_all(bytes))?;
    let result = staged.sync().and_then(|()| staged.rename());
    if result.is_err() {
        staged.discard();
    }
    result
}

/// A file written (and closed) under its temporary name, not yet durable or visible.
struct Staged {
    path: PathBuf,
    tmp: PathBuf,
}

impl Staged {
    /// Writes the temporary file of `path` through a buffer with `fill`; removes it on error.
    fn write(
        path: &Path,
        fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    ) -> std::io::Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let staged = Self {
            path: path.to_path_buf(),
            tmp: temporary(path),
        };
        let result = File::create(&staged.tmp).and_then(|f| {
            let mut w = BufWriter::with_capacity(1 << 16, f);
            fill(&mut w)?;
            w.flush()
        });
        match result {
            Ok(()) => Ok(staged),
            Err(e) => {
                staged.discard();
                Err(e)
            }
        }
    }

    /// Flushes the file to disk (through a new handle: the writer is closed).
    fn sync(&self) -> std::io::Result<()> {
        File::open(&self.tmp)?.sync_all()
    }

    fn rename(&self) -> std::io::Result<()> {
        std::fs::rename(&self.tmp, &self.path)
    }

    fn discard(&self) {
        let _ = std::fs::remove_file(&self.tmp);
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunFolderError + '_ {
    move |source| RunFolderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `summary.json` as text.
pub fn summary_json(summary: &Summary) -> String {
    serde_json::to_string_pretty(summary).expect("a summary always serialises")
}

/// Bytes of CSV text gathered before one write: large enough that the writer's buffer is
/// bypassed (no second copy), small enough that a long trial is never held whole.
const CSV_CHUNK: usize = 1 << 18;

/// Writes the CSV of one trial to `out`: header [`TRIAL_CSV_HEADER`], numbers in their shortest
/// round-trip form (`zmij`: exact, as short as can be, and about twice as fast as `ryu`), an
/// empty compensation field where the method has none. The header goes through the `csv` crate
/// (it quotes what needs quoting); a number never needs quoting, so the rows are formatted
/// directly into chunks of `CSV_CHUNK` bytes, which is most of the speed.
pub fn write_trial_csv<W: Write>(series: &TrialSeries, out: W) -> std::io::Result<W> {
    let mut header = csv::Writer::from_writer(Vec::new());
    header.write_record(TRIAL_CSV_HEADER)?;
    let mut out = out;
    out.write_all(&header.into_inner().map_err(|e| e.into_error())?)?;
    let s = series;
    let mut buf = zmij::Buffer::new();
    let mut chunk = Vec::with_capacity(CSV_CHUNK + 512);
    for k in 0..s.len() {
        for v in [s.t[k], s.r[k], s.x[k], s.e[k], s.f[k], s.i[k], s.t_f[k]] {
            chunk.extend_from_slice(buf.format(v).as_bytes());
            chunk.push(b',');
        }
        if let Some(c) = &s.compensation {
            chunk.extend_from_slice(buf.format(c[k]).as_bytes());
        }
        chunk.push(b'\n');
        if chunk.len() >= CSV_CHUNK {
            out.write_all(&chunk)?;
            chunk.clear();
        }
    }
    out.write_all(&chunk)?;
    Ok(out)
}

/// The CSV of one trial, in memory (see [`write_trial_csv`]).
pub fn trial_csv(series: &TrialSeries) -> Vec<u8> {
    let bytes = Vec::with_capacity(series.len() * 160);
    write_trial_csv(series, bytes).expect("writing into memory cannot fail")
}

/// Writes `summary.json` and the signals of every trial in `series` into `dir` in the format
/// `summary.signals` names, the signals first.
pub fn write_run<'a>(
    dir: &Path,
    summary: &Summary,
    series: impl IntoIterator<Item = (&'a Method, usize, &'a TrialSeries)>,
) -> Result<(), RunFolderError> {
    write_run_as(dir, summary, series, summary.signals)
}

/// [`write_run`] with the signals in `format` (which the written `summary.json` records).
pub fn write_run_as<'a>(
    dir: &Path,
    summary: &Summary,
    series: impl IntoIterator<Item = (&'a Method, usize, &'a TrialSeries)>,
    format: SignalFormat,
) -> Result<(), RunFolderError> {
    // No file of the run is half-written while a second interrupt holds the gate.
    let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
    let total = summary.settings.total_trials();
    let jobs: Vec<(PathBuf, &TrialSeries)> = series
        .into_iter()
        .filter_map(|(m, j, s)| trial_signal_path(dir, *m, j, total, format).map(|p| (p, s)))
        .collect();
    let staged = write_all(&jobs, format)?;
    // Visible only once every one is whole.
    let result = staged
        .iter()
        .try_for_each(|s| s.rename().map_err(io_error(&s.path)));
    if result.is_err() {
        staged.iter().for_each(Staged::discard);
    }
    result?;
    let path = dir.join("summary.json");
    let json = if summary.signals == format {
        summary_json(summary)
    } else {
        summary_json(&Summary {
            signals: format,
            ..summary.clone()
        })
    };
    let staged = Staged::write(&path, |w| w.write_all(json.as_bytes())).map_err(io_error(&path))?;
    staged.rename().map_err(|e| {
        staged.discard();
        io_error(&path)(e)
    })
}

/// Encodes and writes every job to its temporary file, on every core; returns them unsynced.
/// On an error, removes what it wrote.
fn write_all(
    jobs: &[(PathBuf, &TrialSeries)],
    format: SignalFormat,
) -> Result<Vec<Staged>, RunFolderError> {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len())
        .max(1);
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, Result<Staged, RunFolderError>)>> = Mutex::new(Vec::new());
    let work = || loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        let Some((path, series)) = jobs.get(k) else {
            return;
        };
        let result = write_one(path, series, format);
        done.lock()
            .expect("no panic while holding it")
            .push((k, result));
    };
    std::thread::scope(|scope| {
        for _ in 1..workers {
            scope.spawn(work);
        }
        work();
    });
    let mut done = done.into_inner().expect("no panic while holding it");
    done.sort_by_key(|(k, _)| *k);
    let mut staged = Vec::with_capacity(done.len());
    let mut first_error = None;
    for (_, r) in done {
        match r {
            Ok(s) => staged.push(s),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match first_error {
        None => Ok(staged),
        Some(e) => {
            staged.iter().for_each(Staged::discard);
            Err(e)
        }
    }
}

/// One trial's file, written under its temporary name.
fn write_one(
    path: &Path,
    series: &TrialSeries,
    format: SignalFormat,
) -> Result<Staged, RunFolderError> {
    Staged::write(path, |w| match format {
        SignalFormat::Csv => write_trial_csv(series, w).map(drop),
        SignalFormat::Parquet => write_trial_parquet(series, w)
            .map(drop)
            .map_err(std::io::Error::other),
        SignalFormat::None => Ok(()),
    })
    .map_err(io_error(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows written directly are byte for byte what the `csv` crate writes for the same
    /// fields (as pilc wrote every row before), NaN, infinities and the empty field included.
    #[test]
    fn csv_rows_are_what_the_csv_crate_writes() {
        let v = [
            0.0,
            -0.0,
            1e-7,
            0.001,
            3.0,
            -2.5e300,
            f64::NAN,
            f64::INFINITY,
        ];
        let series = |comp: bool| TrialSeries {
            t: v.to_vec(),
            r: v.iter().rev().copied().collect(),
            x: v.iter().map(|x| x * 3.3).collect(),
            e: v.iter().map(|x| -x).collect(),
            f: v.to_vec(),
            i: v.to_vec(),
            t_f: v.to_vec(),
            compensation: comp.then(|| v.iter().map(|x| x / 7.0).collect()),
        };
        for comp in [true, false] {
            let s = series(comp);
            let mut w = csv::Writer::from_writer(Vec::new());
            w.write_record(TRIAL_CSV_HEADER).unwrap();
            let mut b = zmij::Buffer::new();
            for k in 0..s.len() {
                let mut row: Vec<String> =
                    [s.t[k], s.r[k], s.x[k], s.e[k], s.f[k], s.i[k], s.t_f[k]]
                        .iter()
                        .map(|&x| b.format(x).to_string())
                        .collect();
                row.push(
                    s.compensation
                        .as_ref()
                        .map_or(String::new(), |c| b.format(c[k]).to_string()),
                );
                w.write_record(&row).unwrap();
            }
            assert_eq!(trial_csv(&s), w.into_inner().unwrap());
        }
    }
}

//! Writing a run folder. Every file is written atomically (a temporary file in the same folder,
//! then a rename), so a reader sees either no file or the whole of it.

use std::io::Write as _;
use std::path::Path;

use super::schema::{Summary, TrialSeries, TRIAL_CSV_HEADER};
use super::{RunFolderError, WRITE_GATE};

/// Writes `bytes` to `path` so that a reader sees either the old file or the whole new one,
/// holding [`WRITE_GATE`] from the temporary file's creation to its rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let _gate = WRITE_GATE.lock().unwrap_or_else(|e| e.into_inner());
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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

/// The CSV of one trial (header [`TRIAL_CSV_HEADER`]; numbers in their shortest round-trip form,
/// an empty compensation field where the method has none).
pub fn trial_csv(series: &TrialSeries) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(series.len() * 160));
    let mut buf = ryu::Buffer::new();
    let mut fields: [Vec<u8>; 8] = Default::default();
    // Writing into memory cannot fail.
    w.write_record(TRIAL_CSV_HEADER).expect("in memory");
    let s = series;
    for k in 0..s.len() {
        let values = [s.t[k], s.r[k], s.x[k], s.e[k], s.f[k], s.i[k], s.t_f[k]];
        for (field, v) in fields.iter_mut().zip(values) {
            field.clear();
            field.extend_from_slice(buf.format(v).as_bytes());
        }
        fields[7].clear();
        if let Some(c) = &s.compensation {
            fields[7].extend_from_slice(buf.format(c[k]).as_bytes());
        }
        w.write_record(&fields).expect("in memory");
    }
    w.into_inner().expect("in memory")
}

/// Writes `summary.json` and the CSV of every trial in `series` into `dir`, the CSVs first.
pub fn write_run<'a>(
    dir: &Path,
    summary: &Summary,
    series: impl IntoIterator<Item = (&'a crate::config::Method, usize, &'a TrialSeries)>,
) -> Result<(), RunFolderError> {
    for (method, trial, s) in series {
        let path = summary.trial_csv_path(dir, *method, trial);
        write_atomic(&path, &trial_csv(s)).map_err(io_error(&path))?;
    }
    let path = dir.join("summary.json");
    write_atomic(&path, summary_json(summary).as_bytes()).map_err(io_error(&path))
}

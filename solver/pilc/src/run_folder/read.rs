//! Reading a run folder back, through the same types the writer wrote.

use std::path::{Path, PathBuf};

use std::collections::BTreeSet;

use super::parquet::read_trial_parquet;
use super::schema::SignalFormat;
use super::schema::{Summary, TrialSeries, SCHEMA_VERSION, TRIAL_CSV_HEADER};
use super::write::trial_signal_path;
use super::RunFolderError;
use crate::method::Method;

/// A run folder: its `summary.json`, and its trial CSVs on demand.
#[derive(Clone, Debug)]
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    /// Its `summary.json`.
    pub summary: Summary,
}

impl RunFolder {
    /// Reads `dir/summary.json` and checks that the folder holds exactly the trial CSVs it
    /// lists (none missing, none extra).
    pub fn open(dir: &Path) -> Result<Self, RunFolderError> {
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|source| RunFolderError::Io {
            path: path.clone(),
            source,
        })?;
        if let Err(source) = serde_json::from_str::<serde::de::IgnoredAny>(&text) {
            return Err(RunFolderError::NotJson {
                path,
                line: source.line(),
                column: source.column(),
                source,
            });
        }
        #[derive(serde::Deserialize)]
        struct Version {
            schema_version: Option<u32>,
        }
        let version = serde_json::from_str::<Version>(&text)
            .ok()
            .and_then(|v| v.schema_version);
        if version != Some(SCHEMA_VERSION) {
            return Err(RunFolderError::Version {
                path,
                found: version,
            });
        }
        let summary: Summary =
            serde_json::from_str(&text).map_err(|source| RunFolderError::Json {
                path: path.clone(),
                source,
            })?;
        if let Some(m) = summary
            .methods
            .keys()
            .find(|m| !summary.settings.methods.contains(m))
        {
            return Err(RunFolderError::MethodNotListed {
                path,
                method: m.name(),
            });
        }
        let folder = Self {
            dir: dir.to_path_buf(),
            summary,
        };
        folder.check_files()?;
        Ok(folder)
    }

    /// Where the signals of `method`'s trial `trial` are (None when the run wrote none).
    pub fn signal_path(&self, method: Method, trial: usize) -> Option<PathBuf> {
        let s = &self.summary;
        trial_signal_path(
            &self.dir,
            method,
            trial,
            s.settings.total_trials(),
            s.signals,
        )
    }

    /// The trial files the summary lists, and those the folder holds, are the same.
    fn check_files(&self) -> Result<(), RunFolderError> {
        let listed: BTreeSet<PathBuf> = self
            .summary
            .methods
            .iter()
            .flat_map(|(m, t)| t.trials.iter().map(move |t| (*m, t.trial)))
            .filter_map(|(m, j)| self.signal_path(m, j))
            .collect();
        let mut present = BTreeSet::new();
        for m in Method::ALL {
            let sub = self.dir.join(m.name());
            let Ok(entries) = std::fs::read_dir(&sub) else {
                continue;
            };
            for entry in entries {
                let entry = entry.map_err(|source| RunFolderError::Io {
                    path: sub.clone(),
                    source,
                })?;
                present.insert(entry.path());
            }
        }
        let relative = |v: std::collections::btree_set::Difference<'_, PathBuf>| -> Vec<PathBuf> {
            v.map(|p| p.strip_prefix(&self.dir).unwrap_or(p).to_path_buf())
                .collect()
        };
        let missing = relative(listed.difference(&present));
        let extra = relative(present.difference(&listed));
        if missing.is_empty() && extra.is_empty() {
            return Ok(());
        }
        Err(RunFolderError::FilesMismatch {
            dir: self.dir.clone(),
            missing,
            extra,
        })
    }

    /// The signals of one trial, if they were written (as CSV or Parquet: `summary.signals`).
    pub fn load_series(
        &self,
        method: Method,
        trial: usize,
    ) -> Result<Option<TrialSeries>, RunFolderError> {
        let Some(path) = self.signal_path(method, trial).filter(|p| p.is_file()) else {
            return Ok(None);
        };
        if self.summary.signals == SignalFormat::Parquet {
            return read_trial_parquet(&path)
                .map(Some)
                .map_err(|source| RunFolderError::Parquet { path, source });
        }
        let bytes = std::fs::read(&path).map_err(|source| RunFolderError::Io {
            path: path.clone(),
            source,
        })?;
        parse_trial_csv(&bytes)
            .map(Some)
            .map_err(|e| e.in_file(&path))
    }
}

/// What is wrong in a trial CSV (the reader adds the file).
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// Another header than [`TRIAL_CSV_HEADER`].
    #[error("the header is not {}", TRIAL_CSV_HEADER.join(","))]
    Header,
    /// A row that is not one of a trial.
    #[error("line {line}: {msg}")]
    Line {
        /// Its line (1-based).
        line: u64,
        /// What is wrong with it.
        msg: String,
    },
    /// Not CSV.
    #[error(transparent)]
    Csv(#[from] csv::Error),
}

impl CsvError {
    fn in_file(self, path: &Path) -> RunFolderError {
        RunFolderError::Csv {
            path: path.to_path_buf(),
            source: self,
        }
    }
}

/// Parses a trial CSV written by [`super::write::trial_csv`].
pub fn parse_trial_csv(bytes: &[u8]) -> Result<TrialSeries, CsvError> {
    let mut reader = csv::Reader::from_reader(bytes);
    if reader.headers()?.iter().ne(TRIAL_CSV_HEADER) {
        return Err(CsvError::Header);
    }
    let mut s = TrialSeries::default();
    let mut compensation = Vec::new();
    let mut compensation_missing = false;
    for record in reader.records() {
        let record = record?;
        let line = record.position().map_or(0, |p| p.line());
        let num = |k: usize| -> Result<f64, CsvError> {
            let field = record.get(k).unwrap_or("");
            field.trim().parse().map_err(|_| CsvError::Line {
                line,
                msg: format!("`{field}` is not a number ({})", TRIAL_CSV_HEADER[k]),
            })
        };
        for (k, column) in [
            &mut s.t, &mut s.r, &mut s.x, &mut s.e, &mut s.f, &mut s.i, &mut s.t_f,
        ]
        .into_iter()
        .enumerate()
        {
            column.push(num(k)?);
        }
        if record.get(7).is_none_or(|c| c.trim().is_empty()) {
            compensation_missing = true;
        } else {
            compensation.push(num(7)?);
        }
    }
    if !compensation_missing && !compensation.is_empty() {
        s.compensation = Some(compensation);
    } else if !compensation.is_empty() {
        return Err(CsvError::Line {
            line: 0,
            msg: "compensation is given on some rows only".into(),
        });
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_with_and_without_compensation() {
        let s = parse_trial_csv(
            b"t_s,r_m,x_m,e_m,f_A,i_A,T_f_Nm,comp_A\n0,1,2,3,4,5,6,7\n0.001,1,2,3,4,5,6,8\n",
        )
        .unwrap();
        assert_eq!(s.t, vec![0.0, 0.001]);
        assert_eq!(s.t_f, vec![6.0, 6.0]);
        assert_eq!(s.compensation, Some(vec![7.0, 8.0]));
        let s =
            parse_trial_csv(b"t_s,r_m,x_m,e_m,f_A,i_A,T_f_Nm,comp_A\n0,1,2,3,4,5,6,\n").unwrap();
        assert_eq!(s.compensation, None);
    }

    #[test]
    fn bad_csv_names_the_line() {
        let e = parse_trial_csv(
            b"t_s,r_m,x_m,e_m,f_A,i_A,T_f_Nm,comp_A\n0,1,2,3,4,5,6,\n0,1,x,3,4,5,6,\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = parse_trial_csv(b"t,r,x\n").unwrap_err();
        assert!(matches!(e, CsvError::Header), "{e}");
    }
}

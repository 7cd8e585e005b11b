//! `results.csv` and `sweep.json` of a sweep folder, read by their column names.

use std::collections::BTreeMap;
use std::path::Path;

use pilc::config::Method;
use pilc::sweep::SweepRecord;

use super::SweepPageError;

/// One row of `results.csv`: a run and a method.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// The run's index in the sweep.
    pub run: usize,
    /// The varied values, in the order of `sweep.json`'s `varied`.
    pub values: Vec<f64>,
    /// The method of the row.
    pub method: Method,
    /// `ok`, `stopped` (the run ended early: some columns empty) or `error` (it never ran).
    pub status: String,
    /// RMS error \[m\] after each reported trial (None: not reached).
    pub rms: Vec<Option<f64>>,
    /// Maximum error \[m\] after each reported trial (None: not reached).
    pub max: Vec<Option<f64>>,
    /// Whether the run bears out each of the paper's three claims (None: not decidable).
    pub claims: [Option<bool>; 3],
    /// The number of the run's warnings.
    pub warnings: usize,
    /// The run's error (empty if none).
    pub error: String,
}

/// A sweep folder's record and table.
#[derive(Clone, Debug)]
pub struct SweepTable {
    /// `sweep.json`: what was varied, how many runs, whether the sweep finished.
    pub record: SweepRecord,
    /// `results.csv`, row by row.
    pub rows: Vec<SweepRow>,
}

impl SweepTable {
    /// Reads `dir/sweep.json` and `dir/results.csv` (its columns by their names).
    pub fn read(dir: &Path) -> Result<Self, SweepPageError> {
        let path = dir.join("sweep.json");
        let read = |path: &Path| {
            std::fs::read(path).map_err(|source| SweepPageError::Read {
                path: path.to_path_buf(),
                source,
            })
        };
        let record: SweepRecord =
            serde_json::from_slice(&read(&path)?).map_err(|e| SweepPageError::Format {
                path: path.clone(),
                message: e.to_string(),
            })?;
        let path = dir.join("results.csv");
        let bytes = read(&path)?;
        let bad = |message: String| SweepPageError::Format {
            path: path.clone(),
            message,
        };
        let mut reader = csv::Reader::from_reader(bytes.as_slice());
        let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| bad(format!("no column `{name}`")))
        };
        let trials = &record.report_trials;
        let cols = Columns {
            run: col("run")?,
            values: record
                .varied
                .iter()
                .map(|n| col(n))
                .collect::<Result<_, _>>()?,
            method: col("method")?,
            status: col("status")?,
            rms: trials
                .iter()
                .map(|j| col(&format!("rms_m_{j}")))
                .collect::<Result<_, _>>()?,
            max: trials
                .iter()
                .map(|j| col(&format!("max_m_{j}")))
                .collect::<Result<_, _>>()?,
            claims: [col("claim_1")?, col("claim_2")?, col("claim_3")?],
            warnings: col("warnings")?,
            error: col("error")?,
        };
        let mut rows = Vec::new();
        for (k, rec) in reader.records().enumerate() {
            let rec = rec.map_err(|e| bad(e.to_string()))?;
            rows.push(cols.row(&rec).map_err(|source| SweepPageError::Row {
                path: path.clone(),
                line: k + 2,
                source,
            })?);
        }
        Ok(Self { record, rows })
    }

    /// The distinct values of varied setting `k`, increasing.
    pub(super) fn levels(&self, k: usize) -> Vec<f64> {
        let mut v: Vec<f64> = self.rows.iter().map(|r| r.values[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }

    /// (varied values, value) per run of method `m`, where `f` gives one.
    pub(super) fn per_run(
        &self,
        m: Method,
        f: impl Fn(&SweepRow) -> Option<f64>,
    ) -> Vec<(&[f64], f64)> {
        let rows = self.rows.iter().filter(|r| r.method == m);
        rows.filter_map(|r| f(r).filter(|v| v.is_finite()).map(|v| (&r.values[..], v)))
            .collect()
    }

    /// `a / b` per run, from the rows of methods `a` and `b` of each run.
    pub(super) fn ratio(&self, a: Method, b: Method, t: usize) -> Vec<(&[f64], f64)> {
        let of = |m| -> BTreeMap<usize, (&SweepRow, f64)> {
            let rows = self.rows.iter().filter(|r| r.method == m);
            rows.filter_map(|r| Some((r.run, (r, r.rms[t]?)))).collect()
        };
        let (num, den) = (of(a), of(b));
        num.iter()
            .filter_map(|(run, (r, x))| {
                let y = den.get(run)?.1;
                (y > 0.0).then(|| (&r.values[..], x / y))
            })
            .collect()
    }
}

/// A cell of `results.csv` that does not hold what its column needs.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// A number column holds something else.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A claim column holds neither `true` nor `false`.
    #[error("claim `{0}` is neither true nor false")]
    NotAClaim(String),
    /// A count column holds something else.
    #[error("`{0}` is not a whole number")]
    NotAWholeNumber(String),
    /// A varied value is missing.
    #[error("a varied value is empty")]
    EmptyValue,
    /// The method column names no method.
    #[error(transparent)]
    Method(#[from] pilc::method::UnknownMethod),
}

/// Where each field of a row is in `results.csv`.
struct Columns {
    run: usize,
    values: Vec<usize>,
    method: usize,
    status: usize,
    rms: Vec<usize>,
    max: Vec<usize>,
    claims: [usize; 3],
    warnings: usize,
    error: usize,
}

impl Columns {
    fn row(&self, rec: &csv::StringRecord) -> Result<SweepRow, CellError> {
        let cell = |i: usize| rec.get(i).unwrap_or("");
        let number = |i: usize| -> Result<Option<f64>, CellError> {
            match cell(i) {
                "" => Ok(None),
                s => s
                    .parse()
                    .map(Some)
                    .map_err(|_| CellError::NotANumber(s.to_string())),
            }
        };
        let numbers = |cols: &[usize]| -> Result<Vec<Option<f64>>, CellError> {
            cols.iter().map(|&i| number(i)).collect()
        };
        let claim = |i: usize| match cell(i) {
            "true" => Ok(Some(true)),
            "false" => Ok(Some(false)),
            "" => Ok(None),
            s => Err(CellError::NotAClaim(s.to_string())),
        };
        let whole = |i: usize| {
            cell(i)
                .parse::<usize>()
                .map_err(|_| CellError::NotAWholeNumber(cell(i).to_string()))
        };
        let values = self
            .values
            .iter()
            .map(|&i| number(i)?.ok_or(CellError::EmptyValue));
        Ok(SweepRow {
            run: whole(self.run)?,
            values: values.collect::<Result<_, _>>()?,
            method: Method::parse(cell(self.method))?,
            status: cell(self.status).to_string(),
            rms: numbers(&self.rms)?,
            max: numbers(&self.max)?,
            claims: [
                claim(self.claims[0])?,
                claim(self.claims[1])?,
                claim(self.claims[2])?,
            ],
            warnings: whole(self.warnings)?,
            error: cell(self.error).to_string(),
        })
    }
}

pub(super) fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// Bits of a value that sort as the value does (grouping runs by a setting's value).
pub(super) fn ordered(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

//! A measured trial as the machine writes it: header `t_s,x_m` and optionally more columns, one
//! row per sample on the trial's time grid. Read and checked before anything is learned.
//!
//! Columns pilc reads: `t_s` [s] and `x_m` [m] (required), `i_A` (the current the drive
//! applied) and `T_f_Nm` (a friction torque, when the machine is a simulation that knows it)
//! kept in the trial's record, and `r_m` and `f_A`: when the machine echoes the reference and
//! the feedforward it ran, they must be those of this trial and method, which tells a file of
//! another trial or method apart. Other columns are ignored (and named as such).

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::method::Method;
use crate::reference::TIME_TOL;

/// Largest difference [m] between an echoed `r_m` and the trial's reference (the 1 nm of the
/// time grid's 1e-9 s: far below any difference between two references, far above the
/// rounding of 10 significant digits).
const ECHO_TOL_R: f64 = 1e-9;
/// Largest difference [A] between an echoed `f_A` and the trial's feedforward (1 uA).
const ECHO_TOL_F: f64 = 1e-6;

/// What a measured file must match: the trial it claims to be.
pub struct Expected<'a> {
    /// The trial (1-based).
    pub trial: usize,
    /// Its method.
    pub method: Method,
    /// The sample time \[s\].
    pub ts: f64,
    /// The trial's reference and feedforward (N+1 samples each).
    pub r: &'a [f64],
    /// The feedforward the trial applied \[A\].
    pub f: &'a [f64],
}

/// A measured trial that passed every check.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The file (absolute).
    pub path: PathBuf,
    /// SHA-256 (hex) of its bytes.
    pub sha256: String,
    /// Position `x_m` \[m\], one per sample.
    pub x: Vec<f64>,
    /// Current `i_A` \[A\], when the file has it.
    pub i: Option<Vec<f64>>,
    /// Friction torque `T_f_Nm` [N m], when the file has it.
    pub t_f: Option<Vec<f64>>,
    /// Columns pilc does not read.
    pub ignored: Vec<String>,
}

/// Why a measured file is not the trial it claims to be.
#[derive(Debug, thiserror::Error)]
pub enum MeasuredError {
    /// The file cannot be read.
    #[error("cannot read it")]
    Io(#[source] std::io::Error),
    /// The file is not CSV.
    #[error("it is not CSV")]
    Csv(#[source] csv::Error),
    /// Another header than `t_s,x_m,...` (the header found).
    #[error(
        "the header must be `t_s,x_m` (time [s], position [m]; more columns such as `i_A` may \
         follow), found `{0}`"
    )]
    Header(String),
    /// A column named twice.
    #[error("the header names column `{0}` twice")]
    DuplicateColumn(String),
    /// A field that is no number.
    #[error("line {line}: `{field}` in column {column} is not a number")]
    NotANumber {
        /// Line of the file (1-based, the header is line 1).
        line: usize,
        /// The column.
        column: String,
        /// The field as written.
        field: String,
    },
    /// A NaN or infinite value.
    #[error("line {line}: {column} = {value} is not finite")]
    NonFinite {
        /// Line of the file (1-based, the header is line 1).
        line: usize,
        /// The column.
        column: String,
        /// The value read.
        value: f64,
    },
    /// Another number of rows than the trial has samples.
    #[error(
        "{rows} rows of data, but trial {trial} has {expected} samples (t = 0 to {t_end} s \
         every {ts} s)"
    )]
    Length {
        /// Rows of data in the file.
        rows: usize,
        /// Samples of the trial.
        expected: usize,
        /// The trial (1-based).
        trial: usize,
        /// The trial's last time \[s\].
        t_end: f64,
        /// The sample time \[s\].
        ts: f64,
    },
    /// A time off the trial's grid.
    #[error(
        "line {line}: t_s = {t} s is off the trial's time grid (sample {k} is at {expected} s; \
         tolerance {TIME_TOL:e} s)"
    )]
    Grid {
        /// Line of the file (1-based, the header is line 1).
        line: usize,
        /// The sample the line should be.
        k: usize,
        /// The time read \[s\].
        t: f64,
        /// The time of sample `k` \[s\].
        expected: f64,
    },
    /// An echoed `r_m` or `f_A` that is not the trial's: another trial's or method's file.
    #[error(
        "line {line}: {column} = {value}, but trial {trial} of {method} has {expected} there: \
         this file belongs to another trial or method"
    )]
    Echo {
        /// Line of the file (1-based, the header is line 1).
        line: usize,
        /// The column, `r_m` or `f_A`.
        column: &'static str,
        /// The value read.
        value: f64,
        /// The value the trial has there.
        expected: f64,
        /// The trial (1-based).
        trial: usize,
        /// The method.
        method: &'static str,
    },
}

/// SHA-256 of `bytes` in lower-case hex.
pub(super) fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Reads `path` and checks it against `exp`: header, length, time grid (within
/// [`TIME_TOL`]), finite values in every column read, and the echoed `r_m`/`f_A` if present.
pub fn read_measured(path: &Path, exp: &Expected) -> Result<Measured, MeasuredError> {
    let bytes = std::fs::read(path).map_err(MeasuredError::Io)?;
    let mut m = parse_measured(&bytes, exp)?;
    m.path = std::path::absolute(path).map_err(MeasuredError::Io)?;
    Ok(m)
}

/// [`read_measured`] on the bytes of a file.
pub fn parse_measured(bytes: &[u8], exp: &Expected) -> Result<Measured, MeasuredError> {
    let sha256 = sha256_hex(bytes);
    let text = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text);
    let header: Vec<String> = reader
        .headers()
        .map_err(MeasuredError::Csv)?
        .iter()
        .map(str::to_string)
        .collect();
    if let Some(dup) = header
        .iter()
        .enumerate()
        .find_map(|(k, h)| header[..k].contains(h).then_some(h))
    {
        return Err(MeasuredError::DuplicateColumn(dup.clone()));
    }
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(t_col), Some(x_col)) = (col("t_s"), col("x_m")) else {
        return Err(MeasuredError::Header(header.join(",")));
    };
    let read_cols = [
        ("t_s", Some(t_col)),
        ("x_m", Some(x_col)),
        ("i_A", col("i_A")),
        ("T_f_Nm", col("T_f_Nm")),
        ("r_m", col("r_m")),
        ("f_A", col("f_A")),
    ];
    let ignored = header
        .iter()
        .filter(|h| !read_cols.iter().any(|(n, _)| n == h))
        .cloned()
        .collect();
    let n1 = exp.r.len();
    let mut columns: Vec<Vec<f64>> = read_cols
        .iter()
        .map(|(_, c)| {
            if c.is_some() {
                Vec::with_capacity(n1)
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut rows = 0;
    for record in reader.records() {
        let record = record.map_err(MeasuredError::Csv)?;
        let line = record.position().map_or(rows + 2, |p| p.line() as usize);
        for ((name, c), out) in read_cols.iter().zip(&mut columns) {
            let Some(c) = *c else { continue };
            let field = record.get(c).unwrap_or("");
            let value: f64 = field.parse().map_err(|_| MeasuredError::NotANumber {
                line,
                column: name.to_string(),
                field: field.to_string(),
            })?;
            if !value.is_finite() {
                return Err(MeasuredError::NonFinite {
                    line,
                    column: name.to_string(),
                    value,
                });
            }
            out.push(value);
        }
        let k = rows;
        rows += 1;
        if k < n1 {
            let t = columns[0][k];
            let expected = k as f64 * exp.ts;
            if (t - expected).abs() > TIME_TOL {
                return Err(MeasuredError::Grid {
                    line,
                    k,
                    t,
                    expected,
                });
            }
            for (idx, column, want, tol) in
                [(4, "r_m", exp.r, ECHO_TOL_R), (5, "f_A", exp.f, ECHO_TOL_F)]
            {
                if let Some(&value) = columns[idx].get(k) {
                    if (value - want[k]).abs() > tol {
                        return Err(MeasuredError::Echo {
                            line,
                            column,
                            value,
                            expected: want[k],
                            trial: exp.trial,
                            method: exp.method.name(),
                        });
                    }
                }
            }
        }
    }
    if rows != n1 {
        return Err(MeasuredError::Length {
            rows,
            expected: n1,
            trial: exp.trial,
            t_end: (n1 - 1) as f64 * exp.ts,
            ts: exp.ts,
        });
    }
    let mut take = |k: usize| std::mem::take(&mut columns[k]);
    let x = take(1);
    let i = read_cols[2].1.map(|_| take(2));
    let t_f = read_cols[3].1.map(|_| take(3));
    Ok(Measured {
        path: PathBuf::new(),
        sha256,
        x,
        i,
        t_f,
        ignored,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: [f64; 3] = [0.0, 1e-6, 2e-6];
    const F: [f64; 3] = [0.0, 0.5, 1.0];

    fn exp() -> Expected<'static> {
        Expected {
            trial: 2,
            method: Method::PropPilc,
            ts: 1e-3,
            r: &R,
            f: &F,
        }
    }

    fn parse(text: &str) -> Result<Measured, MeasuredError> {
        parse_measured(text.as_bytes(), &exp())
    }

    #[test]
    fn reads_the_columns_it_knows() {
        let m = parse("t_s,x_m,i_A,note\n0,0,1,a\n0.001,1e-6,2,b\n0.002,2e-6,3,c\n").unwrap();
        assert_eq!(m.x, vec![0.0, 1e-6, 2e-6]);
        assert_eq!(m.i, Some(vec![1.0, 2.0, 3.0]));
        assert_eq!(m.t_f, None);
        assert_eq!(m.ignored, vec!["note".to_string()]);
        assert_eq!(m.sha256.len(), 64);
        // Any order, spaces, a byte-order mark and CRLF line ends.
        let m = parse("\u{feff}x_m , t_s\r\n0,0\r\n1e-6,0.001\r\n2e-6,0.002\r\n").unwrap();
        assert_eq!(m.x, vec![0.0, 1e-6, 2e-6]);
    }

    #[test]
    fn each_fault_has_its_error() {
        let cases = [
            ("t,x\n0,0\n", "the header must be `t_s,x_m`"),
            ("t_s,x_m,x_m\n0,0,0\n", "names column `x_m` twice"),
            (
                "t_s,x_m\n0,0\n0.001,abc\n0.002,0\n",
                "line 3: `abc` in column x_m",
            ),
            (
                "t_s,x_m\n0,0\n0.001,NaN\n0.002,0\n",
                "line 3: x_m = NaN is not finite",
            ),
            (
                "t_s,x_m\n0,0\n0.001,inf\n0.002,0\n",
                "x_m = inf is not finite",
            ),
            (
                "t_s,x_m\n0,0\n0.001,0\n",
                "2 rows of data, but trial 2 has 3 samples",
            ),
            (
                "t_s,x_m\n0,0\n0.001,0\n0.002,0\n0.003,0\n",
                "4 rows of data",
            ),
            (
                "t_s,x_m\n0,0\n0.0011,0\n0.002,0\n",
                "line 3: t_s = 0.0011 s is off the trial's time grid",
            ),
            (
                "t_s,x_m,r_m\n0,0,0\n0.001,0,1e-3\n0.002,0,2e-6\n",
                "line 3: r_m = 0.001, but trial 2 of prop-pilc",
            ),
            (
                "t_s,x_m,f_A\n0,0,0\n0.001,0,0.5\n0.002,0,1.5\n",
                "line 4: f_A = 1.5",
            ),
            ("t_s,x_m\n0,0\n0.001\n0.002,0\n", "not CSV"),
        ];
        for (text, needle) in cases {
            let e = parse(text).expect_err(text);
            let msg = crate::error::chain(&e);
            assert!(msg.contains(needle), "{text:?}: `{needle}` not in `{msg}`");
        }
        // Within the tolerances: accepted.
        parse("t_s,x_m,r_m,f_A\n0,0,0,0\n0.0010000000005,0,1.0000000005e-6,0.5000005\n0.002,0,2e-6,1\n")
            .unwrap();
    }
}

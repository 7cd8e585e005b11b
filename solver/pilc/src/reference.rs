//! Position references r(t) sampled at t = k*Ts, k = 0..=N (docs/protocol.md section 5).
//!
//! Built-in and configured references have analytic derivatives (up to the fourth, for the jerk
//! and snap basis functions); a reference read from a CSV file is interpolated linearly onto the
//! grid and differentiated by second-order finite differences: r_dot and r_ddot from r, jerk and
//! snap by the same differences from r_ddot (docs/protocol.md section 4). A CSV may carry user
//! columns beside `t,r`, sampled as r is (the `column` basis function).

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Tolerance \[s\] for comparing times (interval ends, knots, table range).
pub const TIME_TOL: f64 = 1e-9;

/// One term a * (1 - cos(2 pi f t)) of a [`Reference::Cosines`] reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CosTerm {
    /// Amplitude a \[m\]; the term peaks at 2a.
    pub amplitude_m: f64,
    /// Frequency f \[Hz\].
    pub freq_hz: f64,
}

/// A position reference. In TOML, e.g.
/// `{ kind = "cosines", t_end = 2.0, terms = [{ amplitude_m = 5e-3, freq_hz = 1.0 }] }`,
/// `{ kind = "min-jerk", knots = [[0.0, 0.0], [0.8, 8e-3]] }` or `{ kind = "csv", path = "r.csv" }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Reference {
    /// r = sum a (1 - cos(2 pi f t)) for t in [0, t_end] (closed), 0 after.
    Cosines {
        /// The cosine terms.
        terms: Vec<CosTerm>,
        /// End of the motion \[s\].
        t_end: f64,
    },
    /// Quintic minimum-jerk moves between knots (t \[s\], r \[m\]), at rest at every knot; r holds
    /// the first knot's value before it and the last knot's value after it.
    MinJerk {
        /// The knots (t \[s\], r \[m\]), t strictly increasing.
        knots: Vec<(f64, f64)>,
    },
    /// CSV file with header `t,r` (s, m) and optionally more named columns (`t,r,load`),
    /// strictly increasing t, covering the whole trial.
    /// A relative path is relative to the working directory (see [`Reference::with_base_dir`]).
    Csv {
        /// The CSV file.
        path: PathBuf,
    },
}

/// A sampled reference: n+1 samples of r \[m\], r_dot [m/s], r_ddot [m/s^2], jerk [m/s^3],
/// snap [m/s^4], and a CSV reference's user columns by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RefSignal {
    /// Position r \[m\].
    pub r: Vec<f64>,
    /// Velocity [m/s].
    pub r_dot: Vec<f64>,
    /// Acceleration [m/s^2].
    pub r_ddot: Vec<f64>,
    /// Jerk [m/s^3].
    pub r_dddot: Vec<f64>,
    /// Snap [m/s^4].
    pub r_ddddot: Vec<f64>,
    /// A CSV reference's user columns by name, sampled as r.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub columns: BTreeMap<String, Vec<f64>>,
}

impl RefSignal {
    /// n samples of rest at 0.
    pub fn zeros(n: usize) -> Self {
        Self {
            r: vec![0.0; n],
            r_dot: vec![0.0; n],
            r_ddot: vec![0.0; n],
            r_dddot: vec![0.0; n],
            r_ddddot: vec![0.0; n],
            columns: BTreeMap::new(),
        }
    }

    /// Number of samples (N+1).
    pub fn len(&self) -> usize {
        self.r.len()
    }

    /// Whether it has no samples.
    pub fn is_empty(&self) -> bool {
        self.r.is_empty()
    }
}

/// Why a reference cannot be sampled.
#[derive(Debug, thiserror::Error)]
pub enum RefError {
    /// The sample time is not a positive number.
    #[error("invalid reference: sample time {0} s is not > 0")]
    SampleTime(f64),
    /// A cosine reference's end time is not a number >= 0.
    #[error("invalid reference: t_end = {0} s is not >= 0")]
    EndTime(f64),
    /// A cosine term with a non-finite amplitude or frequency.
    #[error("invalid reference: non-finite cosine term {0:?}")]
    NonFiniteCosine(CosTerm),
    /// A minimum-jerk reference without knots.
    #[error("invalid reference: min-jerk reference without knots")]
    NoKnots,
    /// A minimum-jerk knot (t \[s\], position \[m\]) that is not finite.
    #[error("invalid reference: non-finite min-jerk knot {0:?}")]
    NonFiniteKnot((f64, f64)),
    /// Two minimum-jerk knots whose times do not increase.
    #[error(
        "invalid reference: min-jerk knot times must increase (by more than {TIME_TOL} s): \
         {earlier:?} then {later:?}"
    )]
    KnotsNotIncreasing {
        /// The earlier knot (t \[s\], position \[m\]).
        earlier: (f64, f64),
        /// The knot after it.
        later: (f64, f64),
    },
    /// A table reference with fewer samples than its derivatives need.
    #[error(
        "invalid reference: {}: a table reference needs at least 4 samples for its derivatives",
        path.display()
    )]
    TooFewSamples {
        /// The CSV file.
        path: PathBuf,
    },
    /// The CSV file cannot be read.
    #[error("cannot read reference file {}", path.display())]
    Io {
        /// The CSV file.
        path: PathBuf,
        /// Why reading failed.
        source: std::io::Error,
    },
    /// A line of the CSV file that is not a row of the table.
    #[error("{}:{line}: {msg}", path.display())]
    Csv {
        /// The CSV file.
        path: PathBuf,
        /// Its line (1-based).
        line: usize,
        /// What is wrong with it.
        msg: String,
    },
    /// The table does not cover the trial.
    #[error(
        "{}: the table covers t in [{t_first}, {t_last}] s but the trial needs [0, {t_end}] s; \
         extend the table or shorten the trial",
        path.display()
    )]
    OutOfRange {
        /// The CSV file.
        path: PathBuf,
        /// First time of the table \[s\].
        t_first: f64,
        /// Last time of the table \[s\].
        t_last: f64,
        /// End of the trial \[s\].
        t_end: f64,
    },
    /// A built-in name that does not exist.
    #[error("unknown reference {0:?}: expected ref1 .. ref6")]
    UnknownName(String),
}

const MM: f64 = 1e-3;
const UM: f64 = 1e-6;

fn cosines(terms: &[(f64, f64)], t_end: f64) -> Reference {
    Reference::Cosines {
        terms: terms
            .iter()
            .map(|&(amplitude_m, freq_hz)| CosTerm {
                amplitude_m,
                freq_hz,
            })
            .collect(),
        t_end,
    }
}

impl Reference {
    /// Ref 1..6 of docs/protocol.md section 5; None for any other number.
    pub fn builtin(n: u32) -> Option<Reference> {
        Some(match n {
            1 => cosines(&[(5.0 * MM, 1.0)], 2.0),
            2 => Reference::MinJerk {
                knots: [(0.0, 0.0), (0.8, 8.0), (1.4, 2.0), (1.9, 6.0), (2.5, 0.0)]
                    .iter()
                    .map(|&(t, r)| (t, r * MM))
                    .collect(),
            },
            3 => cosines(&[(0.5 * MM, 1.0)], 2.0),
            4 => cosines(&[(0.25 * MM, 1.0), (0.125 * MM, 3.0)], 2.0),
            5 => cosines(&[(20.0 * UM, 1.0)], 2.0),
            6 => cosines(&[(10.0 * UM, 1.0), (5.0 * UM, 3.0)], 2.0),
            _ => return None,
        })
    }

    /// Makes a relative CSV path relative to `dir` (e.g. the directory of a config file).
    pub fn with_base_dir(self, dir: &Path) -> Reference {
        match self {
            Reference::Csv { path } if path.is_relative() => Reference::Csv {
                path: dir.join(path),
            },
            other => other,
        }
    }

    /// The time \[s\] of a table (CSV) reference's last row, the end of the motion it describes;
    /// None for the analytic kinds, which are defined for every t.
    pub fn table_end(&self) -> Result<Option<f64>, RefError> {
        let Reference::Csv { path } = self else {
            return Ok(None);
        };
        let text = std::fs::read_to_string(path).map_err(|source| RefError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(parse_csv(&text, path)?.t.last().copied())
    }

    /// Samples t = k*ts, k = 0..=n.
    pub fn sample(&self, ts: f64, n: usize) -> Result<RefSignal, RefError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(RefError::SampleTime(ts));
        }
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * ts).collect();
        match self {
            Reference::Cosines { terms, t_end } => sample_cosines(terms, *t_end, &t),
            Reference::MinJerk { knots } => sample_min_jerk(knots, &t),
            Reference::Csv { path } => {
                let text = std::fs::read_to_string(path).map_err(|source| RefError::Io {
                    path: path.clone(),
                    source,
                })?;
                let table = parse_csv(&text, path)?;
                sample_table(&table, path, ts, &t)
            }
        }
    }
}

impl FromStr for Reference {
    type Err = RefError;

    /// Parses "ref1" .. "ref6" (case-insensitive; "ref 1", "ref-1", "ref_1" also accepted).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        lower
            .strip_prefix("ref")
            .map(|rest| rest.trim_start_matches([' ', '-', '_']))
            .and_then(|num| num.parse::<u32>().ok())
            .and_then(Reference::builtin)
            .ok_or_else(|| RefError::UnknownName(s.to_string()))
    }
}

fn sample_cosines(terms: &[CosTerm], t_end: f64, t: &[f64]) -> Result<RefSignal, RefError> {
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(RefError::EndTime(t_end));
    }
    if let Some(term) = terms
        .iter()
        .find(|c| !(c.amplitude_m.is_finite() && c.freq_hz.is_finite()))
    {
        return Err(RefError::NonFiniteCosine(term.clone()));
    }
    let mut sig = RefSignal::zeros(t.len());
    for (k, &tk) in t.iter().enumerate() {
        if tk > t_end + TIME_TOL {
            break;
        }
        for c in terms {
            let w = 2.0 * PI * c.freq_hz;
            let (s, co) = (w * tk).sin_cos();
            sig.r[k] += c.amplitude_m * (1.0 - co);
            sig.r_dot[k] += c.amplitude_m * w * s;
            sig.r_ddot[k] += c.amplitude_m * w * w * co;
            sig.r_dddot[k] -= c.amplitude_m * w * w * w * s;
            sig.r_ddddot[k] -= c.amplitude_m * w * w * w * w * co;
        }
    }
    Ok(sig)
}

/// Minimum-jerk profile s(tau) on [0, 1] and its first two derivatives.
fn min_jerk(tau: f64) -> (f64, f64, f64) {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

/// The third and fourth derivatives of the minimum-jerk profile.
fn min_jerk_high(tau: f64) -> (f64, f64) {
    (
        60.0 * (1.0 - 6.0 * tau + 6.0 * tau * tau),
        360.0 * (2.0 * tau - 1.0),
    )
}

fn sample_min_jerk(knots: &[(f64, f64)], t: &[f64]) -> Result<RefSignal, RefError> {
    if knots.is_empty() {
        return Err(RefError::NoKnots);
    }
    if let Some(k) = knots.iter().find(|k| !(k.0.is_finite() && k.1.is_finite())) {
        return Err(RefError::NonFiniteKnot(*k));
    }
    if let Some(w) = knots.windows(2).find(|w| w[1].0 <= w[0].0 + TIME_TOL) {
        return Err(RefError::KnotsNotIncreasing {
            earlier: w[0],
            later: w[1],
        });
    }
    let mut sig = RefSignal::zeros(t.len());
    let (first, last) = (knots[0], knots[knots.len() - 1]);
    let mut seg = 0;
    for (k, &tk) in t.iter().enumerate() {
        if tk <= first.0 {
            sig.r[k] = first.1;
            continue;
        }
        if tk >= last.0 {
            sig.r[k] = last.1;
            continue;
        }
        while tk > knots[seg + 1].0 {
            seg += 1;
        }
        let ((t0, r0), (t1, r1)) = (knots[seg], knots[seg + 1]);
        let dur = t1 - t0;
        let (s, sd, sdd) = min_jerk(((tk - t0) / dur).clamp(0.0, 1.0));
        let dr = r1 - r0;
        sig.r[k] = r0 + dr * s;
        sig.r_dot[k] = dr * sd / dur;
        sig.r_ddot[k] = dr * sdd / (dur * dur);
        let (s3, s4) = min_jerk_high(((tk - t0) / dur).clamp(0.0, 1.0));
        sig.r_dddot[k] = dr * s3 / (dur * dur * dur);
        sig.r_ddddot[k] = dr * s4 / (dur * dur * dur * dur);
    }
    Ok(sig)
}

/// A reference table (t [s], r [m], user columns by name) read from CSV.
#[derive(Debug, Clone, PartialEq)]
struct Table {
    t: Vec<f64>,
    r: Vec<f64>,
    /// The user columns, in the header's order.
    columns: Vec<(String, Vec<f64>)>,
}

/// Parses `t,r[,name...]` CSV: a header line starting `t,r` (spaces allowed) with optional
/// further column names, then one row per line. Blank lines and lines starting with `#` are
/// skipped. `path` only labels the errors.
fn parse_csv(text: &str, path: &Path) -> Result<Table, RefError> {
    let err = |line: usize, msg: String| RefError::Csv {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines
        .next()
        .ok_or_else(|| err(1, "empty file: expected the header `t,r`".into()))?;
    let fields: Vec<&str> = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(str::trim)
        .collect();
    if fields.len() < 2 || fields[..2] != ["t", "r"] {
        return Err(err(
            hline,
            format!("expected the header `t,r` (then any user columns), found `{header}`"),
        ));
    }
    let names = &fields[2..];
    let bad = |(k, n): &(usize, &&str)| {
        n.is_empty() || ["t", "r"].contains(*n) || names[..*k].contains(*n)
    };
    if let Some((_, n)) = names.iter().enumerate().find(bad) {
        return Err(err(
            hline,
            format!("header `{header}`: user column name `{n}` is empty or repeated"),
        ));
    }
    let width = fields.len();
    let mut table = Table {
        t: Vec::new(),
        r: Vec::new(),
        columns: names.iter().map(|n| (n.to_string(), Vec::new())).collect(),
    };
    let mut v = vec![0.0_f64; width];
    for (line, l) in lines {
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != width {
            return Err(err(
                line,
                format!(
                    "expected {width} fields `{}`, found {}",
                    header.trim_start_matches('\u{feff}'),
                    fields.len()
                ),
            ));
        }
        for (x, f) in v.iter_mut().zip(&fields) {
            *x = f
                .parse()
                .map_err(|_| err(line, format!("`{f}` is not a number")))?;
            if !x.is_finite() {
                return Err(err(line, format!("non-finite value `{f}`")));
            }
        }
        if let Some(&prev) = table.t.last() {
            if v[0] <= prev {
                return Err(err(
                    line,
                    format!("time {} s does not increase (previous {prev} s)", v[0]),
                ));
            }
        }
        table.t.push(v[0]);
        table.r.push(v[1]);
        for ((_, c), x) in table.columns.iter_mut().zip(&v[2..]) {
            c.push(*x);
        }
    }
    if table.t.len() < 2 {
        return Err(err(hline, "need at least two data rows".into()));
    }
    Ok(table)
}

fn sample_table(table: &Table, path: &Path, ts: f64, t: &[f64]) -> Result<RefSignal, RefError> {
    let (t_first, t_last) = (table.t[0], table.t[table.t.len() - 1]);
    let t_end = t[t.len() - 1];
    if t_first > TIME_TOL || t_last < t_end - TIME_TOL {
        return Err(RefError::OutOfRange {
            path: path.to_path_buf(),
            t_first,
            t_last,
            t_end,
        });
    }
    if t.len() < 4 {
        return Err(RefError::TooFewSamples {
            path: path.to_path_buf(),
        });
    }
    // Each grid time's segment and weight, shared by r and the user columns.
    let mut seg = 0;
    let at: Vec<(usize, f64)> = t
        .iter()
        .map(|&tk| {
            let tk = tk.clamp(t_first, t_last);
            while seg + 2 < table.t.len() && tk > table.t[seg + 1] {
                seg += 1;
            }
            let (t0, t1) = (table.t[seg], table.t[seg + 1]);
            (seg, ((tk - t0) / (t1 - t0)).clamp(0.0, 1.0))
        })
        .collect();
    let interpolate = |y: &[f64]| -> Vec<f64> {
        at.iter()
            .map(|&(seg, w)| y[seg] + w * (y[seg + 1] - y[seg]))
            .collect()
    };
    let r = interpolate(&table.r);
    let (r_dot, r_ddot) = differentiate(&r, ts);
    let (r_dddot, r_ddddot) = differentiate(&r_ddot, ts);
    let columns = table
        .columns
        .iter()
        .map(|(n, y)| (n.clone(), interpolate(y)))
        .collect();
    Ok(RefSignal {
        r,
        r_dot,
        r_ddot,
        r_dddot,
        r_ddddot,
        columns,
    })
}

/// Second-order finite differences: central inside, one-sided at the ends (needs >= 4 samples).
fn differentiate(r: &[f64], ts: f64) -> (Vec<f64>, Vec<f64>) {
    let n = r.len();
    let (h1, h2) = (1.0 / (2.0 * ts), 1.0 / (ts * ts));
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    for k in 1..n - 1 {
        d1[k] = (r[k + 1] - r[k - 1]) * h1;
        d2[k] = (r[k + 1] - 2.0 * r[k] + r[k - 1]) * h2;
    }
    let m = n - 1;
    d1[0] = (-3.0 * r[0] + 4.0 * r[1] - r[2]) * h1;
    d1[m] = (3.0 * r[m] - 4.0 * r[m - 1] + r[m - 2]) * h1;
    d2[0] = (2.0 * r[0] - 5.0 * r[1] + 4.0 * r[2] - r[3]) * h2;
    d2[m] = (2.0 * r[m] - 5.0 * r[m - 1] + 4.0 * r[m - 2] - r[m - 3]) * h2;
    (d1, d2)
}

impl fmt::Display for Reference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reference::Cosines { terms, t_end } => {
                write!(f, "cosines on [0, {t_end}] s:")?;
                for c in terms {
                    write!(f, " {} m @ {} Hz", c.amplitude_m, c.freq_hz)?;
                }
                Ok(())
            }
            Reference::MinJerk { knots } => write!(f, "min-jerk through {} knots", knots.len()),
            Reference::Csv { path } => write!(f, "table {}", path.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 1e-3;
    const N: usize = 3000;

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Checks the analytic derivatives against central differences of the next-lower one,
    /// skipping samples next to the listed kinks (where a derivative jumps).
    fn check_derivatives(sig: &RefSignal, kinks: &[usize], tol: f64) {
        for k in 1..sig.len() - 1 {
            if kinks.iter().any(|&j| k + 1 >= j && k <= j + 1) {
                continue;
            }
            let d1 = (sig.r[k + 1] - sig.r[k - 1]) / (2.0 * TS);
            let d2 = (sig.r_dot[k + 1] - sig.r_dot[k - 1]) / (2.0 * TS);
            assert!(
                (d1 - sig.r_dot[k]).abs() <= tol * max_abs(&sig.r_dot),
                "r_dot at {k}"
            );
            assert!(
                (d2 - sig.r_ddot[k]).abs() <= tol * max_abs(&sig.r_ddot),
                "r_ddot at {k}"
            );
        }
    }

    #[test]
    fn builtins_and_names() {
        for n in 1..=6 {
            let r = Reference::builtin(n).unwrap();
            assert_eq!(format!("ref{n}").parse::<Reference>().unwrap(), r);
            assert_eq!(format!("Ref {n}").parse::<Reference>().unwrap(), r);
        }
        assert!(Reference::builtin(0).is_none() && Reference::builtin(7).is_none());
        assert!("ref7".parse::<Reference>().is_err());
        assert!("cosine".parse::<Reference>().is_err());
    }

    #[test]
    fn every_builtin_starts_and_ends_at_rest() {
        for n in 1..=6 {
            let sig = Reference::builtin(n).unwrap().sample(TS, N).unwrap();
            assert_eq!(sig.len(), N + 1);
            let scale = max_abs(&sig.r);
            for k in [0, N] {
                assert!(sig.r[k].abs() <= 1e-12 * scale, "ref{n} r[{k}]");
                assert!(sig.r_dot[k].abs() <= 1e-12 * max_abs(&sig.r_dot), "ref{n}");
            }
        }
    }

    #[test]
    fn ref1_values_and_closed_interval() {
        let sig = Reference::builtin(1).unwrap().sample(TS, N).unwrap();
        assert!((sig.r[250] - 5e-3).abs() < 1e-15);
        assert!((sig.r[500] - 10e-3).abs() < 1e-15);
        assert!((sig.r[1500] - 10e-3).abs() < 1e-15);
        assert!(sig.r[1000].abs() < 1e-15);
        let w = 2.0 * PI;
        // t = 2 s belongs to the cosine branch: acceleration a w^2 there, 0 after.
        assert!((sig.r_ddot[2000] - 5e-3 * w * w).abs() < 1e-12);
        assert_eq!(
            (sig.r[2001], sig.r_dot[2001], sig.r_ddot[2001]),
            (0.0, 0.0, 0.0)
        );
        assert!(sig.r[2000].abs() < 1e-15 && sig.r_dot[2000].abs() < 1e-15);
        // 1e-9 s tolerance: a grid point a hair past t_end is still inside.
        let s = cosines(&[(1.0, 1.0)], 2.0 - 5e-10).sample(TS, N).unwrap();
        assert!(s.r_ddot[2000] > 1.0);
        let s = cosines(&[(1.0, 1.0)], 2.0 - 2e-9).sample(TS, N).unwrap();
        assert_eq!(s.r_ddot[2000], 0.0);
        check_derivatives(&sig, &[0, 2000], 1e-5);
        check_derivatives(
            &Reference::builtin(4).unwrap().sample(TS, N).unwrap(),
            &[0, 2000],
            1e-4,
        );
    }

    #[test]
    fn ref2_knots_continuity_derivatives() {
        let sig = Reference::builtin(2).unwrap().sample(TS, N).unwrap();
        for (t, r_mm) in [(0.0, 0.0), (0.8, 8.0), (1.4, 2.0), (1.9, 6.0), (2.5, 0.0)] {
            let k = (t / TS).round() as usize;
            assert!((sig.r[k] - r_mm * MM).abs() < 1e-15, "knot {t}");
            assert!(
                sig.r_dot[k].abs() < 1e-15 && sig.r_ddot[k].abs() < 1e-12,
                "knot {t}"
            );
        }
        // Midpoint of the first move: half way, peak velocity 15/8 * 8 mm / 0.8 s.
        assert!((sig.r[400] - 4e-3).abs() < 1e-15);
        assert!((sig.r_dot[400] - 15.0 / 8.0 * 8e-3 / 0.8).abs() < 1e-12);
        assert!(sig.r[2500..].iter().all(|&r| r == 0.0));
        // Continuity: the biggest step between samples is below max|r_dot| * Ts.
        for (x, dx) in [(&sig.r, &sig.r_dot), (&sig.r_dot, &sig.r_ddot)] {
            let jump = x
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(0.0, f64::max);
            assert!(jump <= 1.0001 * max_abs(dx) * TS);
        }
        check_derivatives(&sig, &[0, 800, 1400, 1900, 2500], 1e-4);
    }

    #[test]
    fn min_jerk_holds_outside_knots_and_validates() {
        let r = Reference::MinJerk {
            knots: vec![(0.5, 1.0), (1.5, 3.0)],
        };
        let sig = r.sample(0.25, 10).unwrap();
        assert_eq!(&sig.r[..3], &[1.0, 1.0, 1.0]);
        assert_eq!(sig.r[4], 2.0);
        assert!(sig.r[6..].iter().all(|&x| x == 3.0));
        let bad = Reference::MinJerk {
            knots: vec![(0.0, 0.0), (0.0, 1.0)],
        };
        assert!(matches!(
            bad.sample(TS, 10),
            Err(RefError::KnotsNotIncreasing { .. })
        ));
        assert!(Reference::MinJerk { knots: vec![] }.sample(TS, 10).is_err());
        assert!(Reference::builtin(1).unwrap().sample(0.0, 10).is_err());
    }

    #[test]
    fn toml_round_trip() {
        #[derive(Deserialize, Serialize)]
        struct Cfg {
            r: Vec<Reference>,
        }
        let text = r#"
            [[r]]
            kind = "cosines"
            t_end = 2.0
            terms = [{ amplitude_m = 5e-3, freq_hz = 1.0 }]
            [[r]]
            kind = "min-jerk"
            knots = [[0.0, 0.0], [0.8, 8e-3], [1.4, 2e-3], [1.9, 6e-3], [2.5, 0.0]]
            [[r]]
            kind = "csv"
            path = "r.csv"
        "#;
        let cfg: Cfg = toml::from_str(text).unwrap();
        assert_eq!(cfg.r[0], Reference::builtin(1).unwrap());
        if let (Reference::MinJerk { knots: a }, Some(Reference::MinJerk { knots: b })) =
            (&cfg.r[1], Reference::builtin(2))
        {
            assert!(a
                .iter()
                .zip(&b)
                .all(|(x, y)| x.0 == y.0 && (x.1 - y.1).abs() < 1e-18));
        } else {
            panic!("not min-jerk");
        }
        assert_eq!(
            cfg.r[2].clone().with_base_dir(Path::new("/cfg")),
            Reference::Csv {
                path: "/cfg/r.csv".into()
            }
        );
        let back: Cfg = toml::from_str(&toml::to_string(&cfg).unwrap()).unwrap();
        assert_eq!(back.r, cfg.r);
        assert!(toml::from_str::<Cfg>("[[r]]\nkind = \"sine\"\n").is_err());
    }

    fn csv_err(text: &str) -> String {
        parse_csv(text, Path::new("x.csv")).unwrap_err().to_string()
    }

    #[test]
    fn csv_errors_name_the_line() {
        assert!(csv_err("").contains("header"));
        assert!(csv_err("time,r\n0,0\n1,0\n").starts_with("x.csv:1:"));
        assert!(csv_err("t,r\n0,0\n1,a\n").starts_with("x.csv:3: `a` is not a number"));
        assert!(csv_err("t,r\n0,0\n1,0,2\n").starts_with("x.csv:3: expected 2 fields"));
        assert!(csv_err("t,r\n0,0\n1,NaN\n").starts_with("x.csv:3: non-finite"));
        assert!(csv_err("t,r\n0,0\n1,inf\n").starts_with("x.csv:3: non-finite"));
        assert!(
            csv_err("t,r\n0,0\n\n1,0\n1,0\n").starts_with("x.csv:5: time 1 s does not increase")
        );
        assert!(csv_err("t,r\n0,0\n").contains("at least two"));
        // Comments, blank lines, spaces and a BOM are fine.
        let t = parse_csv("\u{feff}t, r\n# c\n0, 1\n\n2 ,3\n", Path::new("x")).unwrap();
        assert_eq!((t.t, t.r), (vec![0.0, 2.0], vec![1.0, 3.0]));
    }

    #[test]
    fn csv_range_and_interpolation() {
        let p = Path::new("x.csv");
        let table = parse_csv("t,r\n0,0\n1,2\n3,0\n", p).unwrap();
        let t: Vec<f64> = (0..=6).map(|k| k as f64 * 0.5).collect();
        let s = sample_table(&table, p, 0.5, &t).unwrap();
        assert_eq!(s.r, vec![0.0, 1.0, 2.0, 1.5, 1.0, 0.5, 0.0]);
        assert_eq!(s.r_dot[1], 2.0);
        let t: Vec<f64> = (0..=7).map(|k| k as f64 * 0.5).collect();
        let e = sample_table(&table, p, 0.5, &t).unwrap_err().to_string();
        assert!(e.contains("extend the table"), "{e}");
        let late = parse_csv("t,r\n0.1,0\n5,0\n", p).unwrap();
        assert!(matches!(
            sample_table(&late, p, 0.5, &t),
            Err(RefError::OutOfRange { .. })
        ));
    }

    #[test]
    fn csv_of_ref1_reproduces_the_analytic_reference() {
        let exact = Reference::builtin(1).unwrap().sample(TS, N).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut text = String::from("t,r\n");
        for (k, r) in exact.r.iter().enumerate() {
            text += &format!("{:e},{:e}\n", k as f64 * TS, r);
        }
        std::fs::write(dir.path().join("ref1.csv"), text).unwrap();
        let table = Reference::Csv {
            path: "ref1.csv".into(),
        }
        .with_base_dir(dir.path())
        .sample(TS, N)
        .unwrap();
        let rel = |a: &[f64], b: &[f64], skip: &[usize]| {
            let err = (0..a.len())
                .filter(|k| !skip.contains(k))
                .map(|k| (a[k] - b[k]).abs())
                .fold(0.0, f64::max);
            err / max_abs(b)
        };
        assert!(rel(&table.r, &exact.r, &[]) < 1e-15);
        // Truncation errors O(Ts^2), relative to the maximum: (2 pi Ts)^2 / 6 = 6.6e-6 for
        // r_dot, (2 pi Ts)^2 / 12 = 3.3e-6 for r_ddot, 11/12 (2 pi Ts)^2 = 3.6e-5 for r_ddot at
        // k = 0 (one-sided)...
        assert!(rel(&table.r_dot, &exact.r_dot, &[2000]) < 7e-6);
        assert!(rel(&table.r_ddot, &exact.r_ddot, &[0, 2000]) < 3.5e-6);
        assert!(rel(&table.r_ddot, &exact.r_ddot, &[2000]) < 3.7e-5);
        // ...except at k = 2000, where the acceleration jumps from a w^2 to 0: the difference
        // quotients see half the jump (r_ddot) and a velocity of -a w^2 Ts / 4.
        let aw2 = exact.r_ddot[2000];
        assert!((table.r_ddot[2000] - aw2 / 2.0).abs() < 1e-3 * aw2);
        assert!((table.r_dot[2000] + aw2 * TS / 4.0).abs() < 1e-3 * aw2 * TS);
        let missing = Reference::Csv {
            path: dir.path().join("none.csv"),
        };
        assert!(matches!(missing.sample(TS, N), Err(RefError::Io { .. })));
    }
}

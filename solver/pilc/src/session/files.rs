//! The files a session hands to the machine and to people: the feedforward of each trial
//! (`trial<jj>/<method>.csv`), the feedback controller (`controller.json`) and the learned
//! parameters (`theta.json`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::design::Design;
use crate::method::Method;

/// Columns of a feedforward file: time \[s\], reference \[m\], feedforward to apply \[A\].
pub const FEEDFORWARD_HEADER: [&str; 3] = ["t_s", "r_m", "f_A"];

/// The controller file of a session.
pub const CONTROLLER_FILE: &str = "controller.json";

/// The parameter file of a session.
pub const THETA_FILE: &str = "theta.json";

/// Folder of trial `j`'s feedforward files: `trial01`, ..., `trial10`, ..., `trial100`. Never
/// renamed as the session grows.
pub fn trial_dir_name(j: usize) -> String {
    format!("trial{j:02}")
}

/// `trial<jj>/<method>.csv`, relative to the session folder.
pub fn feedforward_rel(j: usize, method: Method) -> PathBuf {
    Path::new(&trial_dir_name(j)).join(format!("{}.csv", method.name()))
}

/// The feedforward file as bytes: header [`FEEDFORWARD_HEADER`], one row per sample, numbers in
/// their shortest round-trip form (a reader gets the very doubles back).
pub fn feedforward_csv(ts: f64, r: &[f64], f: &[f64]) -> Vec<u8> {
    table_csv(ts, &[("r_m", r), ("f_A", f)])
}

/// A CSV of `t_s` (k ts) and the named columns, numbers in their shortest round-trip form.
pub fn table_csv(ts: f64, columns: &[(&str, &[f64])]) -> Vec<u8> {
    let n = columns.first().map_or(0, |c| c.1.len());
    assert!(
        columns.iter().all(|c| c.1.len() == n),
        "columns differ in length"
    );
    let mut out = Vec::with_capacity(n * 24 * (columns.len() + 1));
    out.extend_from_slice(b"t_s");
    for (name, _) in columns {
        out.push(b',');
        out.extend_from_slice(name.as_bytes());
    }
    out.push(b'\n');
    let mut buf = zmij::Buffer::new();
    for k in 0..n {
        out.extend_from_slice(buf.format(k as f64 * ts).as_bytes());
        for (_, c) in columns {
            out.push(b',');
            out.extend_from_slice(buf.format(c[k]).as_bytes());
        }
        out.push(b'\n');
    }
    out
}

/// Why bytes are no feedforward file of [`feedforward_csv`].
#[derive(Debug, thiserror::Error)]
pub enum FeedforwardFileError {
    /// Not CSV.
    #[error("not a CSV table")]
    Csv(#[from] csv::Error),
    /// Another header than [`FEEDFORWARD_HEADER`].
    #[error("the header is not {}", FEEDFORWARD_HEADER.join(","))]
    Header,
    /// An `f_A` field that is no number.
    #[error("`{0}` is not a number (f_A)")]
    NotANumber(String),
}

/// The `f_A` column of a feedforward file written by [`feedforward_csv`].
pub(super) fn parse_feedforward_csv(bytes: &[u8]) -> Result<Vec<f64>, FeedforwardFileError> {
    let mut reader = csv::Reader::from_reader(bytes);
    let header = reader.headers()?;
    if header.iter().ne(FEEDFORWARD_HEADER) {
        return Err(FeedforwardFileError::Header);
    }
    let mut f = Vec::new();
    for record in reader.records() {
        let record = record?;
        let field = record.get(2).unwrap_or("");
        f.push(
            field
                .parse()
                .map_err(|_| FeedforwardFileError::NotANumber(field.to_string()))?,
        );
    }
    Ok(f)
}

/// `controller.json`: the discrete feedback controller, so that the machine closes the same
/// loop as `pilc run`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerFile {
    /// How to run it.
    pub description: String,
    /// Sample time Ts \[s\]: the feedforward files' time step.
    pub ts_s: f64,
    /// Numerator of C(z) [A/m], descending powers of z (as long as `den`).
    pub num: Vec<f64>,
    /// Denominator of C(z), descending powers of z, `den[0] = 1`.
    pub den: Vec<f64>,
    /// The continuous PID it is the Tustin transform of:
    /// C(s) = (b2 s^2 + b1 s + b0) / (s (tau s + 1)).
    pub continuous: ContinuousPid,
}

/// The continuous controller of docs/protocol.md section 2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinuousPid {
    /// All four closed-loop poles at -2 pi bandwidth_hz.
    pub bandwidth_hz: f64,
    /// Derivative filter time constant \[s\].
    pub tau_s: f64,
    /// [A s^2/m].
    pub b2: f64,
    /// [A s/m].
    pub b1: f64,
    /// [A/m].
    pub b0: f64,
}

const CONTROLLER_DESCRIPTION: &str = "Per sample k (t = k ts_s): e[k] = r[k] - x[k] [m] with x[k] the \
     measured position; u[k] = num[0] e[k] + num[1] e[k-1] + num[2] e[k-2] - den[1] u[k-1] - den[2] \
     u[k-2] [A] (C(z) = num(z)/den(z), zero initial state at the start of every trial); the \
     current i[k] = u[k] + f[k], with f[k] from the trial's feedforward file, is held from k ts_s \
     to (k+1) ts_s.";

impl ControllerFile {
    /// The controller of `design`: C(z) and the continuous PID it comes from.
    pub fn of(design: &Design) -> Self {
        let c = &design.controller;
        let tf = &c.discrete;
        let q = tf.den.degree();
        let lead = tf.den.lead();
        // Descending powers of z, the numerator padded to the denominator's degree: the same
        // coefficients the closed loop runs (`design::ControllerState`).
        let num = (0..=q)
            .map(|i| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / lead)
            .collect();
        let den = (0..=q).map(|i| tf.den.coeffs()[q - i] / lead).collect();
        Self {
            description: CONTROLLER_DESCRIPTION.into(),
            ts_s: design.settings.ts,
            num,
            den,
            continuous: ContinuousPid {
                bandwidth_hz: design.settings.bandwidth_hz,
                tau_s: c.tau,
                b2: c.b2,
                b1: c.b1,
                b0: c.b0,
            },
        }
    }
}

/// A number with its name and unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedValue {
    /// The name.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The number.
    pub value: f64,
}

/// `theta.json`: what P-ILC has learned, for people and for other programs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaFile {
    /// theta was estimated from this trial (0: nothing learned yet, theta = 0).
    pub learned_from_trial: usize,
    /// ... and is the one the feedforward files of this trial apply.
    pub applied_in_trial: usize,
    /// Slope width of the friction basis function b_rf (eq. 18).
    pub x_mu: NamedValue,
    /// theta of each P-ILC method, every component named with its unit.
    pub methods: BTreeMap<Method, Vec<NamedValue>>,
}

impl ThetaFile {
    /// `theta.json` before trial `next_trial`: each P-ILC method's theta named by its bases.
    pub fn new(
        next_trial: usize,
        x_mu: f64,
        bases: &crate::basis::Bases,
        theta: &BTreeMap<Method, Vec<f64>>,
    ) -> Self {
        let methods = theta
            .iter()
            .filter_map(|(&m, th)| {
                let b = bases.of(m)?;
                let named = b
                    .parameter_names()
                    .into_iter()
                    .zip(b.parameter_units())
                    .zip(th)
                    .map(|((name, unit), &value)| NamedValue { name, unit, value })
                    .collect();
                Some((m, named))
            })
            .collect();
        Self {
            learned_from_trial: next_trial - 1,
            applied_in_trial: next_trial,
            x_mu: NamedValue {
                name: "x_mu".into(),
                unit: "m".into(),
                value: x_mu,
            },
            methods,
        }
    }
}

/// `value` as JSON text, with a final newline.
pub fn json_text<T: Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).expect("session files always serialise") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedforward_round_trip_is_exact() {
        let r = [0.0, 1.0 / 3.0, 1e-300, -2.5e-7];
        let f = [0.1, -0.0, std::f64::consts::PI, 7.0];
        let bytes = feedforward_csv(1e-3, &r, &f);
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert!(
            text.starts_with("t_s,r_m,f_A\n0.0,0.0,0.1\n0.001,"),
            "{text}"
        );
        let back = parse_feedforward_csv(&bytes).unwrap();
        assert_eq!(
            back.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            f.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        assert!(parse_feedforward_csv(b"t,r,f\n0,0,0\n").is_err());
    }

    #[test]
    fn trial_folders_sort_and_never_change() {
        assert_eq!(trial_dir_name(1), "trial01");
        assert_eq!(trial_dir_name(10), "trial10");
        assert_eq!(trial_dir_name(100), "trial100");
        assert_eq!(
            feedforward_rel(3, Method::PropPilc),
            Path::new("trial03/prop-pilc.csv")
        );
    }

    #[test]
    fn controller_file_is_the_loop_the_learner_closes() {
        let design = Design::new(&Default::default(), &Default::default()).unwrap();
        let c = ControllerFile::of(&design);
        assert_eq!(c.den[0], 1.0);
        assert_eq!(c.num.len(), 3);
        assert_eq!(c.den.len(), 3);
        // Direct form II transposed with the file's coefficients is the learner's controller
        // bit for bit; the direct form I of the description agrees to rounding.
        let mut state = design.controller_state();
        let (mut s0, mut s1) = (0.0, 0.0);
        let (mut e1, mut e2, mut u1, mut u2) = (0.0, 0.0, 0.0, 0.0);
        let mut peak: f64 = 0.0;
        for k in 0..200 {
            let e = ((k * 7919) % 13) as f64 * 1e-6 - 6e-6;
            let want = state.step(e);
            let u = c.num[0] * e + s0;
            s0 = s1 + c.num[1] * e - c.den[1] * u;
            s1 = c.num[2] * e - c.den[2] * u;
            assert_eq!(u.to_bits(), want.to_bits(), "sample {k}");
            let u_df1 =
                c.num[0] * e + c.num[1] * e1 + c.num[2] * e2 - c.den[1] * u1 - c.den[2] * u2;
            peak = peak.max(u.abs());
            // Rounding of a recursion with gains ~1e7 A/m: 1e-9 of the peak output.
            assert!(
                (u_df1 - u).abs() <= 1e-9 * peak,
                "sample {k}: {u_df1} vs {u}"
            );
            (e2, e1, u2, u1) = (e1, e, u1, u_df1);
        }
    }
}

//! Shared helpers of the cross-tool tests (the tests themselves live in `tests/tests/`).
//!
//! * where the packaged FMU is ([`fmu_path`]) and what its modelDescription.xml says ([`Vrs`]);
//! * the reference trajectory, computed with `ballscrew_model::Plant` directly ([`reference()`]);
//! * a thin binding of the FMI 2.0 C ABI of the packaged shared library ([`capi`]), used by the
//!   negative tests that the `fmi` crate cannot express (NULL pointers, bad states, raw bytes).
//!
//! Its public items are the tests' own vocabulary (the C ABI's functions and the fuzzer's
//! operations, named as the FMI standard names them), not an API for users: `missing_docs` is
//! off here, and the modules say what each part is.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};

use ballscrew_model::{FrictionModel, Params, Plant};
use fmi::fmi2::schema::Fmi2ModelDescription;

pub mod capi;
pub mod fuzz;

/// Communication step of every test \[s\] (docs/protocol.md: Ts = 1 ms).
pub const H: f64 = 1e-3;
/// Number of communication steps of a whole trial (3 s).
pub const N: usize = 3000;

/// Communication point k, computed as a master does it (`k * Ts`, not an accumulated sum).
pub fn t_k(k: usize) -> f64 {
    k as f64 * H
}

/// Motor current over step k \[A\]: 6 A * sin(2 pi 1.5 Hz t_k), held over the step. 6 A is above
/// T_c/K_T = 4.48 A, so the stage moves, and the sine reverses the motion four times in 3 s.
pub fn current(k: usize) -> f64 {
    6.0 * (2.0 * std::f64::consts::PI * 1.5 * t_k(k)).sin()
}

/// A small external torque [N m] for the tests that also drive `T_ext`.
pub fn ext_torque(k: usize) -> f64 {
    0.4 * (2.0 * std::f64::consts::PI * 0.7 * t_k(k)).cos()
}

/// Target directory of this build: the test binary is `<target>/<profile>/deps/<name>-<hash>`
/// (one level deeper with `--target <triple>`). The first ancestor that holds the packaged FMU
/// wins; otherwise `<target>` as for a host build.
pub fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.ancestors()
        .skip(1)
        .take(5)
        .find(|dir| dir.join("fmu").join(FMU_FILE).is_file())
        .or_else(|| exe.ancestors().nth(3))
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"))
}

/// File name of the packaged FMU.
pub const FMU_FILE: &str = "BallScrewStage.fmu";

/// The packaged FMU: `$BALLSCREW_FMU`, else `<target>/fmu/BallScrewStage.fmu`. Panics (the test
/// fails, it is not skipped) when it does not exist.
pub fn fmu_path() -> PathBuf {
    let path = match std::env::var_os("BALLSCREW_FMU") {
        Some(p) => PathBuf::from(p),
        None => target_dir().join("fmu").join(FMU_FILE),
    };
    assert!(
        path.is_file(),
        "FMU not found at {} — package it first with `cargo xtask fmu` (or set BALLSCREW_FMU)",
        path.display()
    );
    path
}

/// Unpacks the FMU with the `fmi` crate's importer (a temporary folder that lives as long as the
/// returned import).
pub fn import_fmu() -> fmi::fmi2::import::Fmi2Import {
    fmi::import::from_path(fmu_path()).expect("fmi::import::from_path of the packaged FMU")
}

/// Value references of every variable of the FMU, looked up by name in modelDescription.xml.
#[derive(Clone, Copy, Debug)]
pub struct Vrs {
    pub i: u32,
    pub t_ext: u32,
    pub x: u32,
    pub v: u32,
    pub t_f: u32,
    pub j: u32,
    pub d: u32,
    pub k_t: u32,
    pub r: u32,
    pub t_c: u32,
    pub x_region: u32,
    pub x_mu: u32,
    pub friction_model: u32,
    /// A value reference that no variable of any type has.
    pub unknown: u32,
}

impl Vrs {
    pub fn from_md(md: &Fmi2ModelDescription) -> Self {
        let vr = |name: &str| {
            md.model_variable_by_name(name)
                .unwrap_or_else(|e| panic!("variable `{name}` not in modelDescription.xml: {e}"))
                .value_reference
        };
        let max = md
            .model_variables
            .variables
            .iter()
            .map(|v| v.value_reference)
            .max()
            .unwrap_or(0);
        Vrs {
            i: vr("i"),
            t_ext: vr("T_ext"),
            x: vr("x"),
            v: vr("v"),
            t_f: vr("T_f"),
            j: vr("J"),
            d: vr("D"),
            k_t: vr("K_T"),
            r: vr("R"),
            t_c: vr("T_c"),
            x_region: vr("x_region"),
            x_mu: vr("x_mu"),
            friction_model: vr("friction_model"),
            unknown: max + 1000,
        }
    }
    pub fn outputs(&self) -> [u32; 3] {
        [self.x, self.v, self.t_f]
    }
}

/// One sample of the outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub x: f64,
    pub v: f64,
    pub t_f: f64,
}

impl Sample {
    pub fn from_array(a: [f64; 3]) -> Self {
        Sample {
            x: a[0],
            v: a[1],
            t_f: a[2],
        }
    }
}

/// Which inputs a run applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Scale of the current [`current`].
    pub gain: f64,
    /// Whether [`ext_torque`] is applied as `T_ext`.
    pub with_ext_torque: bool,
}

impl Default for Drive {
    fn default() -> Self {
        Drive {
            gain: 1.0,
            with_ext_torque: false,
        }
    }
}

impl Drive {
    pub fn i(&self, k: usize) -> f64 {
        self.gain * current(k)
    }
    pub fn t_ext(&self, k: usize) -> f64 {
        if self.with_ext_torque {
            ext_torque(k)
        } else {
            0.0
        }
    }
}

/// Protocol defaults with the given friction law.
pub fn params(friction: FrictionModel) -> Params {
    Params {
        friction,
        ..Params::default()
    }
}

/// Reference trajectory of samples 0..=n, computed with the plant crate directly.
pub fn reference(params: Params, drive: Drive, n: usize) -> Vec<Sample> {
    let mut plant = Plant::new(params).expect("valid parameters");
    let mut out = Vec::with_capacity(n + 1);
    let sample = |p: &Plant| Sample {
        x: p.x(),
        v: p.v(),
        t_f: p.friction_torque(),
    };
    out.push(sample(&plant));
    for k in 0..n {
        plant
            .advance(drive.i(k), drive.t_ext(k), H)
            .expect("plant step");
        out.push(sample(&plant));
    }
    out
}

/// Asserts two trajectories are equal bit for bit, naming the first sample that differs.
pub fn assert_bitwise_eq(what: &str, got: &[Sample], want: &[Sample]) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let same = g.x.to_bits() == w.x.to_bits()
            && g.v.to_bits() == w.v.to_bits()
            && g.t_f.to_bits() == w.t_f.to_bits();
        assert!(
            same,
            "{what}: first difference at sample {k} (t = {} s): got {g:?}, want {w:?} \
             (dx = {:e} m)",
            t_k(k),
            g.x - w.x
        );
    }
}

/// The trajectory really moves and reverses (guards against a test that passes on a dead plant).
pub fn assert_moves_and_reverses(what: &str, traj: &[Sample]) {
    let max_x = traj.iter().map(|s| s.x.abs()).fold(0.0, f64::max);
    assert!(
        max_x > 1e-4,
        "{what}: the stage barely moves (max |x| = {max_x:e} m)"
    );
    let mut reversals = 0;
    let mut last = 0.0;
    for s in traj {
        let sign = if s.v > 1e-9 {
            1.0
        } else if s.v < -1e-9 {
            -1.0
        } else {
            0.0
        };
        if sign != 0.0 && last != 0.0 && sign != last {
            reversals += 1;
        }
        if sign != 0.0 {
            last = sign;
        }
    }
    assert!(
        reversals >= 3,
        "{what}: only {reversals} reversals of the motion"
    );
}

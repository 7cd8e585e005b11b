//! The stage model with the fault injection (see the crate documentation).

mod table;

use crate::error::StageError;
use crate::stage::{Stage, StageSnapshot};
use fmu_export::model::vars::{DefaultExperiment, ModelInfo, Variable};
use fmu_export::model::{Discard, Model, StepEnd};

/// What goes wrong at `fault_time`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// Nothing: the stage itself.
    None = 0,
    /// fmi2DoStep returns fmi2Error.
    Error = 1,
    /// fmi2DoStep integrates half the step, then returns fmi2Discard.
    Discard = 2,
    /// Every output reads NaN.
    Nan = 3,
}

/// Why the fixture rejects a value, a step or a snapshot, or fails on purpose.
#[derive(Debug, thiserror::Error)]
pub enum FaultError {
    /// The stage's own reason.
    #[error(transparent)]
    Stage(#[from] StageError),
    /// The injected `error` fault.
    #[error("injected fault ({kind:?}) from fault_time = {time} s")]
    Injected {
        /// The fault.
        kind: FaultKind,
        /// Its time.
        time: f64,
    },
    /// `fault_run` that is not a count.
    #[error("{0} is not a run number (1, 2, ...)")]
    RunNumber(f64),
    /// `fault_kind` that is not one.
    #[error("{0} is not a fault kind (0 to 3)")]
    FaultKind(i32),
    /// A row of the stage without setter.
    #[error("{0} cannot be set")]
    NoSetter(&'static str),
    /// A snapshot flag that is neither 0 nor 1.
    #[error("invalid flag {0}")]
    Flag(f64),
    /// A snapshot fault kind that is none.
    #[error("invalid fault kind {0}")]
    SnapshotKind(f64),
    /// A snapshot fault time that is negative or not finite.
    #[error("invalid fault time {0}")]
    Time(f64),
}

impl FaultKind {
    /// The kind of an index, if it is one.
    pub fn from_index(v: i64) -> Option<Self> {
        [Self::None, Self::Error, Self::Discard, Self::Nan]
            .into_iter()
            .find(|k| *k as i64 == v)
    }
}

/// A communication point within 1 ns of fault_time counts as reaching it.
const TIME_TOL: f64 = 1e-9;

/// `fault_run` is a count (a Real variable: the glue has no Integer variables).
fn run_number(v: f64) -> Result<f64, FaultError> {
    if v.fract() == 0.0 && (1.0..=1e9).contains(&v) {
        Ok(v)
    } else {
        Err(FaultError::RunNumber(v))
    }
}

/// The stage with its fault parameters and the run count.
pub struct FaultyStage {
    pub(crate) stage: Stage,
    pub(crate) fault_time: f64,
    pub(crate) fault_kind: FaultKind,
    pub(crate) fault_run: f64,
    /// This run has reached fault_time (part of the snapshot).
    reached: bool,
    /// The fault is on in this run (part of the snapshot).
    active: bool,
    /// Runs that reached fault_time since instantiation: kept by `restore`, so that restoring
    /// an FMU state does not rewind it.
    runs: u32,
}

/// A complete copy of a [`FaultyStage`] but its run count.
#[derive(Clone, Debug)]
pub struct FaultySnapshot {
    stage: StageSnapshot,
    fault_time: f64,
    fault_kind: FaultKind,
    fault_run: f64,
    reached: bool,
    active: bool,
}

impl FaultyStage {
    /// Whether the outputs read NaN.
    pub(crate) fn nan_out(&self) -> bool {
        self.active && self.fault_kind == FaultKind::Nan
    }

    pub(crate) fn set_fault_run(&mut self, v: f64) -> Result<(), FaultError> {
        self.fault_run = run_number(v)?;
        Ok(())
    }

    /// Counts the run when communication point `t` reaches fault_time for the first time.
    fn check(&mut self, t: f64) {
        if !self.reached && t >= self.fault_time - TIME_TOL {
            self.reached = true;
            self.runs = self.runs.saturating_add(1);
            self.active =
                self.fault_kind != FaultKind::None && f64::from(self.runs) == self.fault_run;
        }
    }
}

impl Model for FaultyStage {
    const MODEL_IDENTIFIER: &'static str = crate::MODEL_IDENTIFIER;
    const GUID: &'static str = crate::GUID;
    const INFO: ModelInfo = ModelInfo {
        model_name: crate::MODEL_IDENTIFIER,
        description: "Test fixture: the ball-screw stage with a fault (fmi2Error, fmi2Discard or \
                      NaN outputs) from fault_time on",
        author: "ballscrew project",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: concat!("faulty-fmu ", env!("CARGO_PKG_VERSION"), " (Rust)"),
        units: &crate::stage::UNITS,
        enums: &table::ENUMS,
        experiment: DefaultExperiment {
            start_time: Stage::INFO.experiment.start_time,
            stop_time: Stage::INFO.experiment.stop_time,
            step_size: Stage::INFO.experiment.step_size,
        },
    };
    const SNAPSHOT_LEN: usize = Stage::SNAPSHOT_LEN + 5;
    type Snapshot = FaultySnapshot;
    type Error = FaultError;

    fn new() -> Self {
        FaultyStage {
            stage: Stage::new(),
            fault_time: 1.0,
            fault_kind: FaultKind::None,
            fault_run: 1.0,
            reached: false,
            active: false,
            runs: 0,
        }
    }

    fn variables() -> &'static [Variable<Self>] {
        &table::VARIABLES
    }

    fn exit_initialization(&mut self) -> Result<(), FaultError> {
        Ok(self.stage.exit_initialization()?)
    }

    fn do_step(&mut self, h: f64) -> Result<(), FaultError> {
        Ok(self.stage.do_step(h)?)
    }

    fn step(&mut self, t: f64, h: f64) -> Result<StepEnd, FaultError> {
        self.check(t);
        if self.active {
            let kind = self.fault_kind;
            let why = FaultError::Injected {
                kind,
                time: self.fault_time,
            };
            match kind {
                FaultKind::Error => return Err(why),
                FaultKind::Discard => {
                    self.stage.do_step(h / 2.0)?;
                    return Ok(StepEnd::Discard(Discard {
                        advanced: h / 2.0,
                        terminate: true,
                        reason: why.to_string(),
                    }));
                }
                FaultKind::None | FaultKind::Nan => {}
            }
        }
        self.stage.do_step(h)?;
        self.check(t + h);
        Ok(StepEnd::Complete)
    }

    fn snapshot(&self) -> FaultySnapshot {
        FaultySnapshot {
            stage: self.stage.snapshot(),
            fault_time: self.fault_time,
            fault_kind: self.fault_kind,
            fault_run: self.fault_run,
            reached: self.reached,
            active: self.active,
        }
    }

    fn restore(&mut self, s: &FaultySnapshot) -> Result<(), FaultError> {
        self.stage.restore(&s.stage)?;
        self.fault_time = s.fault_time;
        self.fault_kind = s.fault_kind;
        self.fault_run = s.fault_run;
        self.reached = s.reached;
        self.active = s.active;
        Ok(())
    }

    fn snapshot_to_f64(s: &FaultySnapshot, out: &mut [f64]) {
        let n = Stage::SNAPSHOT_LEN;
        Stage::snapshot_to_f64(&s.stage, &mut out[..n]);
        out[n..n + 5].copy_from_slice(&[
            s.fault_time,
            f64::from(s.fault_kind as i32),
            s.fault_run,
            f64::from(u8::from(s.reached)),
            f64::from(u8::from(s.active)),
        ]);
    }

    fn snapshot_from_f64(v: &[f64]) -> Result<FaultySnapshot, FaultError> {
        let n = Stage::SNAPSHOT_LEN;
        let flag = |x: f64| match x {
            0.0 => Ok(false),
            1.0 => Ok(true),
            other => Err(FaultError::Flag(other)),
        };
        let kind = Some(v[n + 1])
            .filter(|k| k.fract() == 0.0 && k.abs() < 1e6)
            .and_then(|k| FaultKind::from_index(k as i64))
            .ok_or(FaultError::SnapshotKind(v[n + 1]))?;
        if !(v[n] >= 0.0 && v[n].is_finite()) {
            return Err(FaultError::Time(v[n]));
        }
        Ok(FaultySnapshot {
            stage: Stage::snapshot_from_f64(&v[..n])?,
            fault_time: v[n],
            fault_kind: kind,
            fault_run: run_number(v[n + 2])?,
            reached: flag(v[n + 3])?,
            active: flag(v[n + 4])?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each step's end, or its error's message.
    fn run(m: &mut FaultyStage, steps: usize) -> Vec<Result<StepEnd, String>> {
        (0..steps)
            .map(|k| m.step(k as f64 * 0.1, 0.1).map_err(|e| e.to_string()))
            .collect()
    }

    #[test]
    fn faults_in_the_chosen_run_only() {
        let mut m = FaultyStage::new();
        m.fault_time = 0.3;
        m.fault_kind = FaultKind::Error;
        m.fault_run = 2.0;
        m.exit_initialization().unwrap();
        let start = m.snapshot();
        // Run 1 passes 0.3 s without a fault.
        assert!(run(&mut m, 6).iter().all(|r| r == &Ok(StepEnd::Complete)));
        m.restore(&start).unwrap();
        // Run 2: steps from 0, 0.1, 0.2 complete; the one from 0.3 fails.
        let r = run(&mut m, 4);
        assert!(r[..3].iter().all(|r| r == &Ok(StepEnd::Complete)), "{r:?}");
        assert!(
            r[3].as_ref().is_err_and(|e| e.contains("injected fault")),
            "{r:?}"
        );
        // Run 3 (after restoring the start again) is clean.
        m.restore(&start).unwrap();
        assert!(run(&mut m, 6).iter().all(|r| r == &Ok(StepEnd::Complete)));
    }

    #[test]
    fn discard_and_nan() {
        let mut m = FaultyStage::new();
        m.fault_time = 0.2;
        m.fault_kind = FaultKind::Discard;
        let r = run(&mut m, 3);
        let Ok(StepEnd::Discard(d)) = &r[2] else {
            panic!("{r:?}");
        };
        assert!(d.terminate && d.advanced == 0.05, "{d:?}");
        let mut m = FaultyStage::new();
        m.fault_time = 0.2;
        m.fault_kind = FaultKind::Nan;
        run(&mut m, 1);
        assert!(!m.nan_out());
        run(&mut m, 2); // the step from 0.1 ends at 0.2: from then on NaN
        assert!(m.nan_out());
    }

    #[test]
    fn snapshot_round_trip() {
        let mut m = FaultyStage::new();
        m.fault_kind = FaultKind::Nan;
        m.fault_time = 0.05;
        run(&mut m, 2);
        let mut v = vec![0.0; FaultyStage::SNAPSHOT_LEN];
        FaultyStage::snapshot_to_f64(&m.snapshot(), &mut v);
        let back = FaultyStage::snapshot_from_f64(&v).unwrap();
        let mut w = vec![0.0; FaultyStage::SNAPSHOT_LEN];
        FaultyStage::snapshot_to_f64(&back, &mut w);
        assert_eq!(v, w);
        v[Stage::SNAPSHOT_LEN + 1] = 4.0;
        assert!(FaultyStage::snapshot_from_f64(&v).is_err());
    }
}

//! How a call fails, and the reasons the shared glue gives.

use std::error::Error;

use crate::model::BoxError;

/// A failed call: logged as `function: error: its sources`.
#[derive(Debug)]
pub enum Fail {
    /// The instance goes to the error state.
    Error(BoxError),
    /// Error status, the instance stays as it was (unsupported functions and queries).
    Reject(BoxError),
}

impl<E: Error + Send + Sync + 'static> From<E> for Fail {
    fn from(e: E) -> Self {
        Fail::Error(Box::new(e))
    }
}

impl Fail {
    /// The same reason, leaving the instance as it was.
    pub fn rejected(self) -> Self {
        match self {
            Fail::Error(e) | Fail::Reject(e) => Fail::Reject(e),
        }
    }

    /// A reason that leaves the instance as it was.
    pub fn reject(e: impl Error + Send + Sync + 'static) -> Self {
        Fail::Reject(Box::new(e))
    }
}

/// The reasons of the shared glue (argument checks, the table, times, FMU states).
#[derive(Debug, thiserror::Error)]
pub enum GlueError {
    /// A NULL array with a non-zero length.
    #[error("argument {what} is NULL with {count} = {n}")]
    NullArray {
        /// The argument.
        what: &'static str,
        /// The name of its length argument.
        count: &'static str,
        /// Its length.
        n: usize,
    },
    /// A NULL pointer.
    #[error("argument {0} must not be NULL")]
    Null(&'static str),
    /// The instance name is missing.
    #[error("the instance name must not be NULL or empty")]
    NoName,
    /// No row of the table has this value reference.
    #[error("unknown value reference {0}")]
    UnknownValueReference(u32),
    /// A getter or setter of another type.
    #[error("variable {name} (value reference {vr}) is of type {is}, not {wanted}")]
    WrongType {
        /// The variable.
        name: &'static str,
        /// Its value reference.
        vr: u32,
        /// Its type.
        is: &'static str,
        /// The type of the call.
        wanted: &'static str,
    },
    /// A fixed parameter after initialization.
    #[error("fixed parameter {0} cannot be set after initialization")]
    FixedAfterInitialization(&'static str),
    /// An output, local or calculated parameter.
    #[error("variable {name} ({causality}) cannot be set")]
    NotSettable {
        /// The variable.
        name: &'static str,
        /// Its causality.
        causality: &'static str,
    },
    /// A row without setter.
    #[error("{0} cannot be set")]
    NoSetter(&'static str),
    /// NaN or infinite.
    #[error("{name}: value {value} is not finite")]
    NotFinite {
        /// The variable.
        name: &'static str,
        /// The value.
        value: f64,
    },
    /// Outside the row's min and max.
    #[error("{name}: value {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The variable.
        name: &'static str,
        /// The value.
        value: f64,
        /// Its min (or -inf).
        min: f64,
        /// Its max (or inf).
        max: f64,
    },
    /// A switch set to a value that is not an item.
    #[error("{name}: value {value} is not one of {items}")]
    NotAnItem {
        /// The switch.
        name: &'static str,
        /// The value.
        value: i64,
        /// Its items.
        items: String,
    },
    /// The model rejected the value (the model is as before the call).
    #[error("{name}")]
    Rejected {
        /// The variable.
        name: &'static str,
        /// The model's reason.
        #[source]
        source: BoxError,
    },
    /// A start time that is NaN or infinite.
    #[error("startTime {0} is not finite")]
    StartTime(f64),
    /// A stop time that is NaN, infinite or before the start.
    #[error("stopTime {0} is not finite or < startTime")]
    StopTime(f64),
    /// A communication point that is NaN or infinite.
    #[error("currentCommunicationPoint {0} is not finite")]
    CommunicationPoint(f64),
    /// A step size that is not positive and finite.
    #[error("communicationStepSize {0} is not positive and finite")]
    StepSize(f64),
    /// A step that does not start where the last one ended.
    #[error(
        "currentCommunicationPoint {t} does not continue the last step, which ended at {last}"
    )]
    Discontinuous {
        /// The communication point.
        t: f64,
        /// The end of the last step.
        last: f64,
    },
    /// `t + h` overflows.
    #[error("the step from {t} by {h} ends beyond the largest time")]
    EndsBeyond {
        /// The communication point.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// A step past the stop time.
    #[error("step to {end} goes past the stop time {stop}")]
    PastStop {
        /// The end of the step.
        end: f64,
        /// The stop time.
        stop: f64,
    },
    /// A model's discard that claims more than the step.
    #[error("the model discarded the step after advancing {advanced} s, not within [0, {h}] s")]
    Advanced {
        /// What the model claimed.
        advanced: f64,
        /// The step size.
        h: f64,
    },
    /// A function this FMU does not support.
    #[error("not supported: {0}")]
    Unsupported(&'static str),
    /// An FMU-state argument that is not one of ours.
    #[error("{0} is NULL or not a state of this FMU")]
    NotAState(&'static str),
    /// A serialization buffer that is too small.
    #[error("buffer of {size} bytes, the state needs {need}")]
    Buffer {
        /// Its size.
        size: usize,
        /// The size of the state.
        need: usize,
    },
}

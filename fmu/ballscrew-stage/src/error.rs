//! Why the stage rejects a value, a step or a snapshot. The plant's own reasons
//! (`ballscrew_model::ParamError`, `StepError`) carry their text, which is kept as it is.

use ballscrew_model::{ParamError, StepError};

/// An error of the stage binding: logged by the glue as the message of an fmi2Error.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// A parameter value the plant rejects on its own.
    #[error("{}", .0.0)]
    Param(ParamError),
    /// The parameters are inconsistent as a set (when initialization ends, or in a snapshot).
    #[error("invalid parameters: {}", .0.0)]
    Params(ParamError),
    /// The plant cannot be built from the parameters.
    #[error("{}", .0.0)]
    Plant(ParamError),
    /// The plant rejected the step.
    #[error("{}", .0.0)]
    Step(StepError),
    /// A snapshot's plant state the plant rejects.
    #[error("invalid plant state: {}", .0.0)]
    State(ParamError),
    /// `friction_model` set to a value that is no friction law.
    #[error("{0} is not a friction model (0, 1 or 2)")]
    FrictionModel(i32),
    /// A snapshot's friction law that is none.
    #[error("invalid friction model {0}")]
    SnapshotFriction(f64),
    /// `noise_stream` that is not a whole number in range.
    #[error("noise_stream must be a whole number in [0, 2^53], got {0}")]
    NoiseStream(f64),
    /// `noise_seed` that is not a whole number in range.
    #[error("noise_seed must be a whole number in [0, {max}], got {0}", max = i32::MAX)]
    NoiseSeed(f64),
}

//! FMU state snapshots (fmi2/fmi3 Get/SetFMUstate) and their serialized form, for either FMI
//! version's state machine.
//!
//! Layout, little-endian: magic (8 bytes, per FMI version) | version (u32) | payload length
//! (u32) | payload, where payload = GUID bytes | fsm, time, start time, stop defined (0/1), stop
//! time | model values, every number an f64. Deserialization checks size, magic, version,
//! length, GUID, and that every value is finite and valid.

use crate::model::{BoxError, Model};

/// The state machine of one FMI version's glue, as a snapshot stores it.
pub trait StateMachine: Copy + PartialEq + std::fmt::Debug + 'static {
    /// Written first in every live snapshot; cleared when freed (catches stale pointers).
    const LIVE_MAGIC: u64;
    /// First bytes of a serialized snapshot.
    const SERIAL_MAGIC: [u8; 8];
    /// Every state.
    const STATES: &'static [Self];
    /// The state's code: one bit per state, so that a call can name the states it allows.
    fn code(self) -> u8;
    /// The state of a code, if it is one.
    fn from_code(code: u8) -> Option<Self> {
        Self::STATES.iter().copied().find(|s| s.code() == code)
    }
}

/// Version of the serialized layout.
pub const SERIAL_VERSION: u32 = 1;
const HEADER: usize = 16;
const GLUE_VALUES: usize = 5;

/// Why a serialized state was not read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// Not as many bytes as a state of this FMU has.
    #[error("serialized state has {got} bytes, expected {expected}")]
    Size {
        /// The bytes given.
        got: usize,
        /// The bytes of a state.
        expected: usize,
    },
    /// Another FMI version's state, or no state at all.
    #[error("serialized state: wrong magic (not a state of this FMU)")]
    Magic,
    /// Another layout version.
    #[error("serialized state: version {0}, this FMU reads version {SERIAL_VERSION}")]
    Version(u32),
    /// The header's payload length disagrees with the size.
    #[error("serialized state: payload length {got}, expected {expected}")]
    Length {
        /// The length in the header.
        got: usize,
        /// The length of a state.
        expected: usize,
    },
    /// Saved by another FMU.
    #[error("serialized state: saved by an FMU with another GUID")]
    Guid,
    /// A NaN or an infinity.
    #[error("serialized state: value {0} is not finite")]
    NotFinite(usize),
    /// Not a state of the state machine.
    #[error("serialized state: invalid FMU state code {0}")]
    StateCode(f64),
    /// Neither 0 nor 1.
    #[error("serialized state: invalid stop-time flag {0}")]
    StopFlag(f64),
    /// The model rejected its values.
    #[error(transparent)]
    Model(BoxError),
}

/// Everything an instance is: its state-machine state, times and the model's data.
#[repr(C)]
pub struct Snapshot<M: Model, F: StateMachine> {
    /// [`StateMachine::LIVE_MAGIC`] while the snapshot lives.
    pub magic: u64,
    /// The state-machine state.
    pub fsm: F,
    /// The current time.
    pub time: f64,
    /// The start time of the experiment.
    pub start_time: f64,
    /// Its stop time, if defined.
    pub stop_time: Option<f64>,
    /// The model's data.
    pub model: M::Snapshot,
}

impl<M: Model, F: StateMachine> Snapshot<M, F> {
    /// A live snapshot of these glue values and of `model`.
    pub fn new(fsm: F, time: f64, start_time: f64, stop_time: Option<f64>, model: &M) -> Self {
        Snapshot {
            magic: F::LIVE_MAGIC,
            fsm,
            time,
            start_time,
            stop_time,
            model: model.snapshot(),
        }
    }

    /// Bytes of the serialized form.
    pub fn serialized_size() -> usize {
        HEADER + M::GUID.len() + 8 * (GLUE_VALUES + M::SNAPSHOT_LEN)
    }

    /// Writes exactly [`Snapshot::serialized_size`] bytes at the start of `out`.
    pub fn serialize(&self, out: &mut [u8]) {
        let payload = Self::serialized_size() - HEADER;
        out[..8].copy_from_slice(&F::SERIAL_MAGIC);
        out[8..12].copy_from_slice(&SERIAL_VERSION.to_le_bytes());
        out[12..16].copy_from_slice(&(payload as u32).to_le_bytes());
        let g = HEADER + M::GUID.len();
        out[HEADER..g].copy_from_slice(M::GUID.as_bytes());
        let mut values = vec![0.0; GLUE_VALUES + M::SNAPSHOT_LEN];
        values[0] = f64::from(self.fsm.code());
        values[1] = self.time;
        values[2] = self.start_time;
        values[3] = if self.stop_time.is_some() { 1.0 } else { 0.0 };
        values[4] = self.stop_time.unwrap_or(0.0);
        M::snapshot_to_f64(&self.model, &mut values[GLUE_VALUES..]);
        for (k, v) in values.iter().enumerate() {
            out[g + 8 * k..g + 8 * k + 8].copy_from_slice(&v.to_le_bytes());
        }
    }

    /// Reads [`Snapshot::serialize`]'s bytes back, checking every part.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, SnapshotError> {
        let size = Self::serialized_size();
        if bytes.len() != size {
            return Err(SnapshotError::Size {
                got: bytes.len(),
                expected: size,
            });
        }
        if bytes[..8] != F::SERIAL_MAGIC {
            return Err(SnapshotError::Magic);
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if version != SERIAL_VERSION {
            return Err(SnapshotError::Version(version));
        }
        let length = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
        if length != size - HEADER {
            return Err(SnapshotError::Length {
                got: length,
                expected: size - HEADER,
            });
        }
        let g = HEADER + M::GUID.len();
        if &bytes[HEADER..g] != M::GUID.as_bytes() {
            return Err(SnapshotError::Guid);
        }
        let values: Vec<f64> = bytes[g..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(SnapshotError::NotFinite(k));
        }
        let fsm = Some(values[0])
            .filter(|c| c.fract() == 0.0 && (0.0..=255.0).contains(c))
            .and_then(|c| F::from_code(c as u8))
            .ok_or(SnapshotError::StateCode(values[0]))?;
        let stop_time = match values[3] {
            0.0 => None,
            1.0 => Some(values[4]),
            other => return Err(SnapshotError::StopFlag(other)),
        };
        Ok(Snapshot {
            magic: F::LIVE_MAGIC,
            fsm,
            time: values[1],
            start_time: values[2],
            stop_time,
            model: M::snapshot_from_f64(&values[GLUE_VALUES..])
                .map_err(|e| SnapshotError::Model(Box::new(e)))?,
        })
    }
}

//! FMU states of the FMI 2.0 glue (fmi2Get/SetFMUstate): [`crate::snapshot`] with the FMI 2.0
//! state machine.

use super::instance::{Fsm, Instance};
use super::model::Model;
use crate::snapshot::{Snapshot, StateMachine};

pub const STATE_MAGIC: u64 = 0x4649_4d32_5354_4154; // "FIM2STAT"
pub const SERIAL_MAGIC: [u8; 8] = *b"RSFMI2ST";
pub use crate::snapshot::SERIAL_VERSION;

impl StateMachine for Fsm {
    const LIVE_MAGIC: u64 = STATE_MAGIC;
    const SERIAL_MAGIC: [u8; 8] = SERIAL_MAGIC;
    fn code(self) -> u8 {
        Fsm::code(self)
    }
    fn from_code(code: u8) -> Option<Self> {
        Fsm::from_code(code)
    }
}

pub type FmuState<M> = Snapshot<M, Fsm>;

impl<M: Model> Snapshot<M, Fsm> {
    pub fn capture(inst: &Instance<M>) -> Self {
        Snapshot::new(
            inst.fsm,
            inst.time,
            inst.start_time,
            inst.stop_time,
            &inst.model,
        )
    }

    /// Copies this state into the instance; on error the instance is unchanged.
    pub fn restore(&self, inst: &mut Instance<M>) -> Result<(), String> {
        inst.model.restore(&self.model)?;
        inst.fsm = self.fsm;
        inst.time = self.time;
        inst.start_time = self.start_time;
        inst.stop_time = self.stop_time;
        Ok(())
    }
}

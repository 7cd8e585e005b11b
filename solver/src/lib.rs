//! P-ILC learner: S-ILC, conventional and proposed projection-based ILC of a ball-screw stage,
//! trial by trial through an FMI 2.0 co-simulation FMU (PROTOCOL.md sections 2-7).

pub mod basis;
pub mod design;
pub mod estimate;
pub mod reference;

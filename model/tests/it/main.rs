//! The model crate's integration tests, one binary: the plant's requirements (`plant`), the
//! experiment-like effects (`effects`) and the cost of a step (`speed`, ignored by default).
#![allow(missing_docs)]

mod common;
mod effects;
mod plant;
mod speed;

//! Integration tests of BallScrewStage through its exported functions, in one binary: normal
//! use ([`sequence`]), bad input ([`errors`]), FMU states ([`state`]), the experiment-like
//! effects ([`experiment`]), FMI 3.0 ([`fmi3`]) and the model description ([`xml`]).
#![allow(missing_docs)]

mod common;
mod errors;
mod experiment;
mod fmi3;
mod sequence;
mod state;
mod xml;

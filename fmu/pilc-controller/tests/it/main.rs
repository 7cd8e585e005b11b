//! Integration tests of PilcController, in one binary: the controller closes pilc's loop
//! ([`closed_loop`]).
#![allow(missing_docs)]

mod closed_loop;

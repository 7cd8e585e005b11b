//! P-ILC: standard ILC (S-ILC), conventional and proposed projection-based ILC of a ball-screw
//! feed axis, trial by trial against a [`plant::Plant`] (an FMI 2.0 co-simulation FMU or the
//! embedded model). No terminal, CLI or plotting code: `pilc-cli` and `pilc-report` sit on top.
//! Defaults and equations: `docs/protocol.md`.
//!
//! A trial's data flows config → [`learner::Learner`] (design, references, bases, estimation)
//! → [`closed_loop::run_closed_loop`] through the plant → [`run_folder::Trial`] (its row of
//! `summary.json` and its signals) → [`run_folder`] on disk.
//!
//! ```no_run
//! use pilc::{config::Config, plant::EmbeddedPlant, schedule::run_schedule};
//! let config = Config::case(1).unwrap();
//! let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
//! let run = run_schedule(&config, &mut plant, |_| {}).unwrap();
//! println!("{} trials per method", run.summary.trials_done());
//! ```

pub mod basis;
pub mod checks;
pub mod claims;
pub mod closed_loop;
pub mod config;
pub mod design;
pub mod error;
pub mod estimator;
pub mod identify;
pub mod ilc;
pub mod learner;
pub mod lsq;
pub mod method;
pub mod plant;
pub mod reference;
pub mod run_folder;
pub mod schedule;
pub mod session;
pub mod sweep;
pub mod truth;

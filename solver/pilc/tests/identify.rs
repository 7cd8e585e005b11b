//! `pilc identify` on BallScrewStage (the embedded model and the FMU): the goals against
//! the Dahl truth, and what a failure keeps.

use std::sync::atomic::AtomicBool;

use pilc::config::Config;
use pilc::identify::{identify, IdentifySettings};
use pilc::plant::EmbeddedPlant;

#[test]
fn embedded_dahl_truth() {
    let config = Config::case(1).unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let run = identify(
        &mut plant,
        &config,
        &IdentifySettings::default(),
        &AtomicBool::new(false),
        |l| println!("{l}"),
    )
    .unwrap();
    let s = &run.summary;
    println!("{:?} {:?}", s.error, s.warnings);
    println!(
        "m {:?} c {:?} coulomb {:?} xr {:?}",
        s.m, s.c, s.coulomb, s.x_region_m
    );
    println!("{:?}", s.friction.as_ref().map(|f| &f.reversals));
    assert!(s.completed);
}

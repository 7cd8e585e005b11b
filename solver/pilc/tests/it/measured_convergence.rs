//! Eq. (12) on a measured frequency response (`Design::measured_convergence`) of a plant the
//! nominal model does not have: a drive-train mode.

use pilc::design::{measured_warning, Design, DesignSettings, NominalPlant};
use pilc::identify::resonance::zoh_response;

/// The experiment preset's drive train: the rigid nominal model in series with a 150 Hz
/// mode of damping ratio 0.03 (docs/protocol.md). Just below the mode, where the loop gain
/// C P is raised by the mode and |S P| peaks, |1 - S P L| is large while Q still passes
/// a few per cent: the figure passes 1 (the S-ILC growth the paper's experiment shows)
/// and the warning comes.
#[test]
fn a_resonance_raises_the_figure_at_the_mode() {
    let d = Design::new(&NominalPlant::default(), &DesignSettings::default()).unwrap();
    let [m, c] = d.plant.theta();
    let freq: Vec<f64> = (1..500).map(|k| k as f64).collect();
    let p = zoh_response(m, c, 150.0, 0.03, 1e-3, &freq);
    let got = d.measured_convergence(&freq, &p).unwrap();
    assert!(
        (120.0..=155.0).contains(&got.max_gain_freq_hz),
        "{got:?} (nominal {})",
        d.max_gain
    );
    assert!(got.max_gain > 1.0, "{got:?}");
    let w = measured_warning(&got, "id/identified.json").expect("a warning");
    assert!(w.contains("id/identified.json") && w.contains("Hz"), "{w}");
}

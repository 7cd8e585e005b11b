//! `pilc identify`: the paper's Section 2 on any plant, through the [`Plant`] trait.
//!
//! 1. **Frequency response** (Fig. 4). A closed loop with a low-bandwidth controller designed on
//!    `[nominal]` follows a constant-velocity ramp, so the motion never reverses and friction
//!    stays at its Coulomb level (a constant that only the DC line sees); a multisine is added
//!    to the current. From whole periods of the steady state, X/I at each line ([`frf`]), and
//!    the ZOH model of (1) fitted to it: `m = J/(R K_T)`, `c = D/(R K_T)` with their
//!    standard errors ([`fit`]). An excitation that reverses the motion is halved and run
//!    again.
//! 2. **Rolling friction** (Fig. 5). An ultra-low-speed back-and-forth motion under a
//!    controller designed on the fitted model; the current needed minus the rigid model is the
//!    friction `T_f/K_T` against position: its Coulomb level and the width of region 1
//!    ([`friction`]).
//!
//! A failure (divergence, an FMU error, an interrupt) ends the identification with what was
//! measured and identified until then, and the reason.

pub mod excitation;
pub mod experiment;
pub mod fit;
pub mod frf;
pub mod friction;
mod output;
pub mod resonance;

use std::sync::atomic::AtomicBool;
use std::time::{Instant, SystemTime};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use output::{nominal_toml, write_identification, FRF_CSV_HEADER, FRICTION_CSV_HEADER};

use crate::config::{Config, IdentifySettings, IdentifySettingsError};
use crate::design::{
    measured_warning, Design, DesignError, DesignSettings, MeasuredConvergence, NominalPlant,
};
use crate::plant::{Parameters, Plant, PlantError, PlantInfo};
use crate::run_folder::{StopReason, TrialSeries};
use experiment::StopCause;
use fit::RigidFit;
use frf::Frf;
use friction::FrictionAnalysis;
use resonance::ResonanceFit;

/// Version of `identified.json`.
pub const SCHEMA_VERSION: u32 = 1;

/// Halvings of the excitation tried when it reverses the motion.
const MAX_ATTEMPTS: usize = 4;

/// Why an identification cannot start (a failure during it ends it with what it had).
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// `[identify]` has a value the experiments cannot run with.
    #[error("invalid identification settings")]
    Settings(#[source] IdentifySettingsError),
    /// The controller of the FRF experiment cannot be designed.
    #[error("the identification controller cannot be designed on [nominal]")]
    Design(#[source] DesignError),
    /// The plant failed before the first experiment.
    #[error(transparent)]
    Plant(#[from] PlantError),
}

/// The excitation of the FRF experiment as it ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FrfExperiment {
    /// Current amplitude of each line \[A\].
    pub amplitude_a: f64,
    /// Runs needed (each after the one before reversed the motion, at half its amplitude).
    pub attempts: usize,
    /// Harmonics of 1/period excited.
    pub harmonics: Vec<usize>,
    /// The measured response at each line.
    pub response: Frf,
    /// The rigid model fitted to it, if the fit succeeded.
    pub fit: Option<RigidFit>,
}

/// `identified.json`: what was identified, from which plant, how, and how it ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Identification {
    /// Version of this file's format ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The pilc that wrote it.
    pub pilc_version: String,
    /// The plant identified.
    pub plant: PlantInfo,
    /// When it started (RFC 3339, UTC) and how long it took \[s\].
    pub started: String,
    /// How long it took \[s\].
    pub duration_s: f64,
    /// J/(R K_T) [A s^2/m] and its standard error.
    #[serde(rename = "m_A_s2_per_m")]
    pub m: Option<f64>,
    /// Standard error of `m` [A s^2/m].
    #[serde(rename = "m_std_A_s2_per_m")]
    pub m_std: Option<f64>,
    /// D/(R K_T) [A s/m] and its standard error.
    #[serde(rename = "c_A_s_per_m")]
    pub c: Option<f64>,
    /// Standard error of `c` [A s/m].
    #[serde(rename = "c_std_A_s_per_m")]
    pub c_std: Option<f64>,
    /// Coulomb level T_c/K_T \[A\] and its standard error over the strokes.
    #[serde(rename = "coulomb_A")]
    pub coulomb: Option<f64>,
    /// Standard error of the Coulomb level over the strokes \[A\].
    #[serde(rename = "coulomb_std_A")]
    pub coulomb_std: Option<f64>,
    /// Width of region 1 \[m\] (travel from a reversal to 95 % of the Coulomb level) and its
    /// standard error over the reversals.
    pub x_region_m: Option<f64>,
    /// Standard error of the width of region 1 over the reversals \[m\].
    pub x_region_std_m: Option<f64>,
    /// The slope width of the proposed basis written to `nominal.toml`: x_region / 2, the
    /// paper's ratio (region 1 of 10 um, x_mu = 5 um).
    pub x_mu_m: Option<f64>,
    /// K_T [N m/A] of `nominal.toml`: as given in `[identify]`, else 1.
    pub k_t: f64,
    /// R [m/rad] of `nominal.toml`: as given in `[identify]`, else 1.
    pub r: f64,
    /// The frequency-response experiment, when it ran to the end.
    pub frf: Option<FrfExperiment>,
    /// A vibration mode in the frequency response, when one fits it markedly better than the
    /// rigid model ([`resonance`]).
    #[serde(default)]
    pub resonance: Option<ResonanceFit>,
    /// Eq. (12) on the measured frequency response for the learning design on the identified
    /// model (`[design]` of the config with `nominal.toml`'s model).
    #[serde(default)]
    pub convergence_measured: Option<MeasuredConvergence>,
    /// The friction test's analysis, when it ran to the end.
    pub friction: Option<FrictionAnalysis>,
    /// The plant's own parameters, read back (empty when it has none).
    pub plant_parameters: Parameters,
    /// true when both experiments ran and everything was identified.
    pub completed: bool,
    /// Why it ended early, when it did.
    pub stopped: Option<StopReason>,
    /// The failure that ended it, when one did.
    pub error: Option<String>,
    /// What the user should know about the results.
    pub warnings: Vec<String>,
    /// Sample time of the experiments \[s\].
    pub ts: f64,
    /// The prior model the FRF controller was designed on (`[nominal]`).
    pub prior: NominalPlant,
    /// The `[identify]` settings it ran with.
    pub settings: IdentifySettings,
}

impl Identification {
    /// The identified model as `[nominal]`: J = m R K_T, D = c R K_T with the K_T and R of
    /// this identification.
    pub fn nominal(&self) -> Option<NominalPlant> {
        Some(NominalPlant {
            j: self.m? * self.r * self.k_t,
            d: self.c? * self.r * self.k_t,
            k_t: self.k_t,
            r: self.r,
        })
    }

    /// Records a signal that came after the last experiment, while the results were written:
    /// everything identified is kept (`completed` stays), `stopped` is
    /// [`StopReason::Interrupted`] and `error` says when it came. Returns whether it changed
    /// the summary (not for an identification that had stopped already).
    pub fn mark_interrupted_after_last_experiment(&mut self) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        self.stopped = Some(StopReason::Interrupted);
        self.error = Some(
            "interrupted after the last experiment (SIGINT or SIGTERM), while the results \
             were written; every experiment finished"
                .to_string(),
        );
        true
    }

    /// The text of `identified.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("an identification serialises")
    }
}

/// An identification: `identified.json` and the signals of its experiments.
pub struct IdentifyRun {
    /// What `identified.json` holds.
    pub summary: Identification,
    /// The FRF experiment's samples (of its last attempt, or as far as it got).
    pub frf_record: Option<TrialSeries>,
    /// The friction test's samples, as far as it got.
    pub friction_record: Option<TrialSeries>,
    /// Per-sample friction estimate of the friction test \[A\].
    pub friction_estimate: Option<Vec<f64>>,
    /// The configuration it ran with (for `nominal.toml`).
    pub config: Config,
}

/// Length \[s\] of the longest experiment (the stop time an FMU must accept).
pub fn longest_experiment(s: &IdentifySettings, ts: f64) -> f64 {
    let frf = (s.frf.settle_periods + s.frf.periods) as f64 * s.frf.period;
    let friction = excitation::back_and_forth(&s.friction, ts).r.len() as f64 * ts;
    frf.max(friction) + ts
}

fn design(
    model: &NominalPlant,
    base: &DesignSettings,
    bandwidth_hz: f64,
) -> Result<Design, DesignError> {
    let settings = DesignSettings {
        bandwidth_hz,
        // Only the controller is used: a coarse eq. (12) grid keeps the design cheap.
        grid_points: 2,
        ..base.clone()
    };
    Design::new(model, &settings)
}

/// The vibration mode and eq. (12) of the learning design (on the fitted model) on the
/// measured response.
fn examine_response(
    response: &Frf,
    rigid: &RigidFit,
    config: &Config,
    summary: &mut Identification,
    say: &mut dyn FnMut(&str),
) {
    let ts = config.design.ts;
    summary.resonance = resonance::fit_resonance(response, ts, rigid);
    if let Some(mode) = &summary.resonance {
        say(&format!(
            "  a vibration mode at {:.2} Hz, damping ratio {:.4} (RMS misfit {:.2e}, rigid {:.2e})",
            mode.frequency_hz,
            mode.damping_ratio,
            mode.rms_relative_misfit,
            mode.rigid_rms_relative_misfit
        ));
    }
    let learning = NominalPlant {
        j: rigid.m * summary.r * summary.k_t,
        d: rigid.c * summary.r * summary.k_t,
        k_t: summary.k_t,
        r: summary.r,
    };
    let Ok(design) = Design::new(&learning, &config.design) else {
        return; // the learner will say why when it is run on nominal.toml
    };
    let p: Vec<_> = (0..response.len()).map(|l| response.value(l)).collect();
    summary.convergence_measured = design.measured_convergence(&response.freq_hz, &p);
    if let Some(m) = &summary.convergence_measured {
        say(&format!(
            "  eq. (12) on the measured response, learning design on the fitted model: {:.4} at {:.1} Hz",
            m.max_gain, m.max_gain_freq_hz
        ));
        summary
            .warnings
            .extend(measured_warning(m, "this identification"));
    }
}

/// Why the identification ended early.
struct Failure {
    reason: String,
    interrupted: bool,
}

impl Failure {
    fn new(reason: String) -> Self {
        Failure {
            reason,
            interrupted: false,
        }
    }

    /// Experiment `name` stopped: its samples go into `slot`.
    fn keeping(name: &str, slot: &mut Option<TrialSeries>, s: Box<experiment::Stopped>) -> Self {
        let s = *s;
        *slot = Some(s.record);
        Failure {
            interrupted: matches!(s.reason, StopCause::Interrupted(_)),
            reason: format!("{name}: {}", crate::error::chain(&s.reason)),
        }
    }
}

/// Runs both experiments on `plant`. `config` gives `[nominal]` (the prior model of the FRF
/// controller), `[design] ts` and the divergence bound; `settings` the experiments. `stop`
/// ends the identification at the next sample (an interrupt); `say` gets one line per step.
/// Errors before the first experiment are `Err`; a failure during one ends the
/// identification with what it had, `completed: false` and the reason.
pub fn identify(
    plant: &mut dyn Plant,
    config: &Config,
    settings: &IdentifySettings,
    stop: &AtomicBool,
    mut say: impl FnMut(&str),
) -> Result<IdentifyRun, IdentifyError> {
    let started = SystemTime::now();
    let clock = Instant::now();
    let ts = config.design.ts;
    settings.validate(ts).map_err(IdentifyError::Settings)?;
    let prior_design = design(&config.nominal, &config.design, settings.frf.bandwidth_hz)
        .map_err(IdentifyError::Design)?;
    let parameters = plant.parameters()?;
    let summary = Identification {
        schema_version: SCHEMA_VERSION,
        pilc_version: env!("CARGO_PKG_VERSION").to_string(),
        plant: plant.describe(),
        started: humantime::format_rfc3339_millis(started).to_string(),
        duration_s: 0.0,
        m: None,
        m_std: None,
        c: None,
        c_std: None,
        coulomb: None,
        coulomb_std: None,
        x_region_m: None,
        x_region_std_m: None,
        x_mu_m: None,
        k_t: settings.k_t.unwrap_or(1.0),
        r: settings.r.unwrap_or(1.0),
        frf: None,
        resonance: None,
        convergence_measured: None,
        friction: None,
        plant_parameters: parameters,
        completed: false,
        stopped: None,
        error: None,
        warnings: Vec::new(),
        ts,
        prior: config.nominal,
        settings: settings.clone(),
    };
    let mut run = IdentifyRun {
        summary,
        frf_record: None,
        friction_record: None,
        friction_estimate: None,
        config: config.clone(),
    };
    let result = run_experiments(
        plant,
        config,
        settings,
        &prior_design,
        stop,
        &mut say,
        &mut run,
    );
    let summary = &mut run.summary;
    if let Err(f) = result {
        summary.stopped = Some(if f.interrupted {
            StopReason::Interrupted
        } else {
            StopReason::Error
        });
        summary.error = Some(f.reason);
    } else {
        summary.completed = true;
    }
    summary.duration_s = clock.elapsed().as_secs_f64();
    Ok(run)
}

fn run_experiments(
    plant: &mut dyn Plant,
    config: &Config,
    settings: &IdentifySettings,
    prior_design: &Design,
    stop: &AtomicBool,
    say: &mut dyn FnMut(&str),
    run: &mut IdentifyRun,
) -> Result<(), Failure> {
    let ts = config.design.ts;
    let bound = config.divergence_bound;
    // 1. Frequency response.
    let s = &settings.frf;
    let m_samples = (s.period / ts).round() as usize;
    let n = (s.settle_periods + s.periods) * m_samples + 1;
    let harmonics = excitation::harmonics(s);
    let unit = excitation::multisine(&harmonics, m_samples, n);
    let r = excitation::ramp(s.bias_velocity, s.period, ts, n);
    // The amplitude at which the excitation's speed, predicted with the prior model, is
    // velocity_share of the ramp's.
    let predicted = prior_design.apply_sp(&unit);
    let peak = predicted[m_samples..]
        .windows(2)
        .map(|w| ((w[1] - w[0]) / ts).abs())
        .fold(0.0, f64::max);
    let mut amplitude = s.velocity_share * s.bias_velocity / peak;
    say(&format!(
        "frequency response: {} lines {:.3}-{:.1} Hz, {} + {} periods of {} s on a ramp of {} m/s, \
         controller at {} Hz on [nominal]",
        harmonics.len(),
        harmonics[0] as f64 / s.period,
        *harmonics.last().unwrap_or(&0) as f64 / s.period,
        s.settle_periods,
        s.periods,
        s.period,
        s.bias_velocity,
        s.bandwidth_hz
    ));
    let mut attempt = 0;
    let record = loop {
        attempt += 1;
        let f: Vec<f64> = unit.iter().map(|u| amplitude * u).collect();
        let rec = experiment::run(plant, prior_design, &r, &f, bound, stop).map_err(|e| {
            Failure::keeping("the frequency-response experiment", &mut run.frf_record, e)
        })?;
        // The first period fades in; from then on the motion must go forward at every sample.
        let reversed = (m_samples..rec.x.len() - 1).find(|&k| rec.x[k + 1] <= rec.x[k]);
        match reversed {
            None => break rec,
            Some(k) if attempt < MAX_ATTEMPTS => {
                say(&format!(
                    "  the excitation ({amplitude:.4e} A per line) reversed the motion at t = {:.3} s: \
                     halving it",
                    k as f64 * ts
                ));
                amplitude *= 0.5;
            }
            Some(k) => {
                run.frf_record = Some(rec);
                return Err(Failure::new(format!(
                    "the frequency-response experiment reversed the motion at t = {:.3} s \
                             even at {amplitude:.4e} A per line ({attempt} attempts): if the loop \
                             itself oscillates, [nominal] (the prior its controller is designed \
                             on) is far from the plant or identify.frf.bandwidth_hz too high; \
                             else raise identify.frf.bias_velocity or lower velocity_share",
                    k as f64 * ts
                )));
            }
        }
    };
    let periodic: Vec<f64> = record.e.iter().map(|e| -e).collect();
    let response = frf::estimate(
        &periodic,
        &record.i,
        &harmonics,
        m_samples,
        s.settle_periods * m_samples,
        s.periods,
        ts,
    );
    run.frf_record = Some(record);
    let fitted = fit::fit_rigid(&response, ts, s.fit_max_hz);
    if let Ok(rigid) = &fitted {
        examine_response(&response, rigid, config, &mut run.summary, say);
    }
    run.summary.frf = Some(FrfExperiment {
        amplitude_a: amplitude,
        attempts: attempt,
        harmonics,
        response,
        fit: fitted.as_ref().ok().cloned(),
    });
    let rigid = fitted.map_err(|e| Failure::new(format!("fitting the rigid model: {e}")))?;
    if rigid.rms_relative_misfit > 0.05 {
        run.summary.warnings.push(format!(
            "the rigid model fits the frequency response to {:.1} % RMS only (a resonance in \
             the band? identify.frf.fit_max_hz limits the fit)",
            100.0 * rigid.rms_relative_misfit
        ));
    }
    run.summary.m = Some(rigid.m);
    run.summary.m_std = Some(rigid.m_std);
    run.summary.c = Some(rigid.c);
    run.summary.c_std = Some(rigid.c_std);
    say(&format!(
        "  m = J/(R K_T) = {:.6} +- {:.2e} A s^2/m, c = D/(R K_T) = {:.6} +- {:.2e} A s/m \
         (RMS misfit {:.2e}, amplitude {amplitude:.3e} A per line)",
        rigid.m, rigid.m_std, rigid.c, rigid.c_std, rigid.rms_relative_misfit
    ));
    // 2. Friction.
    let fs = &settings.friction;
    let identified = NominalPlant {
        j: rigid.m,
        d: rigid.c,
        k_t: 1.0,
        r: 1.0,
    };
    let test_design = design(&identified, &config.design, fs.bandwidth_hz).map_err(|e| {
        Failure::new(format!(
            "the friction test's controller cannot be designed on the fitted model: {e}"
        ))
    })?;
    let test = excitation::back_and_forth(fs, ts);
    say(&format!(
        "rolling friction: {} strokes of {} m at {} m/s, controller at {} Hz on the fitted model",
        fs.strokes, fs.stroke, fs.speed, fs.bandwidth_hz
    ));
    let zeros = vec![0.0; test.r.len()];
    let record = experiment::run(plant, &test_design, &test.r, &zeros, bound, stop)
        .map_err(|e| Failure::keeping("the friction test", &mut run.friction_record, e))?;
    let analysis = friction::analyse(&record.x, &record.i, ts, rigid.m, rigid.c, &test, fs);
    run.friction_estimate = Some(friction::friction_estimate(
        &record.x, &record.i, ts, rigid.m, rigid.c,
    ));
    run.friction_record = Some(record);
    let analysis = analysis.map_err(|e| Failure::new(format!("the friction test: {e}")))?;
    run.summary.coulomb = Some(analysis.coulomb_a);
    run.summary.coulomb_std = Some(analysis.coulomb_std_a);
    run.summary.x_region_m = Some(analysis.x_region_m);
    run.summary.x_region_std_m = Some(analysis.x_region_std_m);
    run.summary.x_mu_m = Some(0.5 * analysis.x_region_m);
    run.summary
        .warnings
        .extend(analysis.warnings.iter().cloned());
    say(&format!(
        "  T_c/K_T = {:.6} +- {:.2e} A, region 1 = {:.4e} +- {:.2e} m, x_mu = {:.4e} m",
        analysis.coulomb_a,
        analysis.coulomb_std_a,
        analysis.x_region_m,
        analysis.x_region_std_m,
        0.5 * analysis.x_region_m
    ));
    run.summary.friction = Some(analysis);
    Ok(())
}

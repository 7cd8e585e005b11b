//! Trial-by-trial learning (docs/protocol.md section 4): S-ILC, conventional and proposed P-ILC.
//!
//! ```text
//! S-ILC:  f_{j+1} = Q(f_j + L e_j)                                        (8)
//! P-ILC:  f~ = Q(f_j + L e_j)
//!         theta_{j+1} = argmin || S_n P_n f~ - S_n P_n Psi(r_j) theta ||  (23b)
//!         f_{j+1} = Psi(r_{j+1}) theta_{j+1}                              (24)
//! ```
//! Every step is a filter or a convolution: O(N) per trial in time and memory.

use std::collections::BTreeMap;

use crate::basis::{self, Basis};
use crate::closed_loop::{run_closed_loop, TrialError};
use crate::config::{Config, ConfigError, Method};
use crate::design::{Design, DesignError};
use crate::lsq::{self, Bounds, Estimate, EstimateError, LsOptions};
use crate::plant::{Plant, PlantError};
use crate::reference::{RefError, RefSignal};
use crate::run_folder::{Trial, TrialRecord, TrialSeries};

#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error("the controller and filter design failed")]
    Design(#[from] DesignError),
    #[error("reference `{name}`")]
    Reference {
        name: String,
        #[source]
        source: RefError,
    },
    #[error(
        "the learning filters do not converge: max |Q(1 - S_n P_n L)| = {0:.4} >= 1 (eq. 12); \
         change n_q or the controller, or pass --force to learn anyway"
    )]
    NotConvergent(f64),
    #[error(
        "reference `{reference}` needs {planned:.3} A from the nominal model alone, above \
         current_limit = {limit} A (a reference in mm instead of m?); raise current_limit or \
         pass --force"
    )]
    CurrentLimit {
        reference: String,
        planned: f64,
        limit: f64,
    },
    #[error("trial {trial} ({method})")]
    Trial {
        trial: usize,
        method: &'static str,
        #[source]
        source: TrialError,
    },
    /// A learning state handed to [`Learner::resume`] or a trial handed to
    /// [`Learner::learn_from`] that does not fit the configuration.
    #[error("{0}")]
    State(String),
    #[error("trial {trial} ({method}): cannot estimate theta on reference `{reference}`")]
    Estimate {
        trial: usize,
        method: &'static str,
        reference: String,
        #[source]
        source: EstimateError,
    },
}

/// Learning state of one method between trials: what it carries into the next trial.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodState {
    /// S-ILC: the feedforward of the next trial (N+1 samples; empty for P-ILC).
    pub f_next: Vec<f64>,
    /// P-ILC: theta of the next trial (empty for S-ILC).
    pub theta_next: Vec<f64>,
}

/// Share of the fitted signal below which a column's parameter is flagged as not excited.
const MIN_SHARE: f64 = 0.01;

pub struct Learner {
    config: Config,
    design: Design,
    states: BTreeMap<Method, MethodState>,
    next_trial: usize,
    /// Sampled references by name.
    signals: BTreeMap<String, RefSignal>,
    /// Box bounds on theta per basis, when the estimator has them.
    bounds: BTreeMap<Basis, Bounds>,
}

/// The basis functions of a P-ILC method; None for S-ILC.
pub fn basis_of(m: Method) -> Option<Basis> {
    match m {
        Method::SIlc => None,
        Method::ConvPilc => Some(Basis::Conventional),
        Method::PropPilc => Some(Basis::Proposed),
    }
}

fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt()
}

fn max_abs(e: &[f64]) -> f64 {
    e.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

impl Learner {
    /// Designs the controller and the learning filters and checks eq. (12).
    pub fn new(config: Config) -> Result<Self, LearnError> {
        config.validate()?;
        let design = Design::new(&config.nominal, &config.design)?;
        if design.max_gain >= 1.0 && !config.force {
            return Err(LearnError::NotConvergent(design.max_gain));
        }
        let n1 = config.n_samples() + 1;
        let mut signals = BTreeMap::new();
        for p in &config.schedule {
            if signals.contains_key(&p.reference) {
                continue;
            }
            let reference = config
                .reference(&p.reference)
                .ok_or_else(|| ConfigError::UnknownReference(p.reference.clone()))?;
            let sig = reference
                .sample(config.design.ts, n1 - 1)
                .map_err(|source| LearnError::Reference {
                    name: p.reference.clone(),
                    source,
                })?;
            signals.insert(p.reference.clone(), sig);
        }
        if !config.force {
            for (name, sig) in &signals {
                let planned = crate::checks::planned_current(&config.nominal, sig);
                if planned > config.current_limit {
                    return Err(LearnError::CurrentLimit {
                        reference: name.clone(),
                        planned,
                        limit: config.current_limit,
                    });
                }
            }
        }
        let states = config
            .methods
            .iter()
            .map(|&m| {
                let p = basis_of(m).map_or(0, |b| b.len());
                (
                    m,
                    MethodState {
                        f_next: vec![0.0; n1],
                        theta_next: vec![0.0; p],
                    },
                )
            })
            .collect();
        let mut bounds = BTreeMap::new();
        for basis in config.methods.iter().filter_map(|&m| basis_of(m)) {
            if let Some(b) = config.estimator.bounds_for(basis, &config.nominal)? {
                bounds.insert(basis, b);
            }
        }
        Ok(Self {
            config,
            design,
            states,
            next_trial: 1,
            signals,
            bounds,
        })
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The trial `run_trial` runs next (1-based).
    pub fn next_trial(&self) -> usize {
        self.next_trial
    }

    pub fn finished(&self) -> bool {
        self.next_trial > self.config.total_trials()
    }

    /// The sampled reference of a schedule entry.
    pub fn reference_signal(&self, name: &str) -> Option<&RefSignal> {
        self.signals.get(name)
    }

    /// Runs the next trial of every configured method on `plant`, then learns from it.
    pub fn run_trial(&mut self, plant: &mut dyn Plant) -> Result<Vec<Trial>, LearnError> {
        let methods = self.config.methods.clone();
        let mut out = Vec::with_capacity(methods.len());
        for m in methods {
            out.push(self.run_method_trial(plant, m)?);
        }
        self.end_trial();
        Ok(out)
    }

    /// Moves on to the next trial, once every method has learned from this one.
    pub fn end_trial(&mut self) {
        self.next_trial += 1;
    }

    fn run_method_trial(
        &mut self,
        plant: &mut dyn Plant,
        method: Method,
    ) -> Result<Trial, LearnError> {
        let (ref_name, f) = self.feedforward(method)?;
        let series = run_closed_loop(
            plant,
            &self.design,
            &self.signals[&ref_name].r,
            f,
            self.config.divergence_bound,
        )
        .map_err(|source| LearnError::Trial {
            trial: self.next_trial,
            method: method.name(),
            source,
        })?;
        self.learn_from(method, series)
    }

    /// The reference of the next trial: its name and its samples.
    fn next_reference(&self) -> Result<(String, &RefSignal), LearnError> {
        let j = self.next_trial;
        let (name, _) = self
            .config
            .reference_of_trial(j)
            .ok_or(ConfigError::NoSuchTrial(j))?;
        let sig = self
            .signals
            .get(name)
            .ok_or_else(|| ConfigError::UnknownReference(name.to_string()))?;
        Ok((name.to_string(), sig))
    }

    /// What `method` applies in the next trial: the name of its reference and the feedforward
    /// (S-ILC's learned signal, or Psi(r) theta for P-ILC).
    pub fn feedforward(&self, method: Method) -> Result<(String, Vec<f64>), LearnError> {
        let (ref_name, sig) = self.next_reference()?;
        let state = self.states.get(&method).ok_or_else(|| {
            LearnError::State(format!("method {} is not configured", method.name()))
        })?;
        let f = match basis_of(method) {
            None => state.f_next.clone(),
            Some(b) => basis::feedforward(
                &basis::regressor(b, sig, self.config.x_mu),
                &state.theta_next,
            ),
        };
        Ok((ref_name, f))
    }

    /// What `method` carries into the next trial.
    pub fn method_state(&self, method: Method) -> Option<&MethodState> {
        self.states.get(&method)
    }

    /// Continues a learning that was stopped before trial `next_trial` (a session on disk):
    /// `states` are what each configured method carries into that trial.
    pub fn resume(
        &mut self,
        next_trial: usize,
        states: BTreeMap<Method, MethodState>,
    ) -> Result<(), LearnError> {
        let n1 = self.config.n_samples() + 1;
        if next_trial == 0 {
            return Err(LearnError::State("trials count from 1".into()));
        }
        for &m in &self.config.methods {
            let s = states
                .get(&m)
                .ok_or_else(|| LearnError::State(format!("no state for {}", m.name())))?;
            let (f_len, theta_len) = basis_of(m).map_or((n1, 0), |b| (0, b.len()));
            if s.f_next.len() != f_len || s.theta_next.len() != theta_len {
                return Err(LearnError::State(format!(
                    "the state of {} has {} feedforward samples and {} parameters, expected {f_len} and {theta_len}",
                    m.name(),
                    s.f_next.len(),
                    s.theta_next.len()
                )));
            }
        }
        if let Some(m) = states.keys().find(|m| !self.config.methods.contains(m)) {
            return Err(LearnError::State(format!(
                "a state for {}, which is not configured",
                m.name()
            )));
        }
        self.states = states;
        self.next_trial = next_trial;
        Ok(())
    }

    /// Learns from the next trial of `method` run elsewhere (a machine): `series` holds its
    /// signals, with `r` and `f` as [`Learner::feedforward`] gave them and `x`, `e` measured.
    /// Updates the method's state and returns the trial's row and signals as `run_trial` does.
    /// Call it once per configured method, then [`Learner::end_trial`].
    pub fn learn_from(
        &mut self,
        method: Method,
        mut series: TrialSeries,
    ) -> Result<Trial, LearnError> {
        let j = self.next_trial;
        let (ref_name, sig) = self.next_reference()?;
        let state = self.states.get(&method).cloned().ok_or_else(|| {
            LearnError::State(format!("method {} is not configured", method.name()))
        })?;
        let n1 = sig.len();
        if [series.r.len(), series.e.len(), series.f.len()] != [n1; 3] {
            return Err(LearnError::State(format!(
                "trial {j} ({}): the signals do not have the trial's {n1} samples",
                method.name()
            )));
        }
        let x_mu = self.config.x_mu;
        let psi = basis_of(method).map(|b| basis::regressor(b, sig, x_mu));
        // f~ = Q(f_j + L e_j)
        let le = self.design.apply_l(&series.e);
        let sum: Vec<f64> = series.f.iter().zip(&le).map(|(a, b)| a + b).collect();
        let f_tilde = self.design.apply_q(&sum);

        let mut record = TrialRecord {
            trial: j,
            method,
            reference: ref_name.clone(),
            rms_m: rms(&series.e),
            max_m: max_abs(&series.e),
            theta_applied: None,
            theta_next: None,
            cond: None,
            estimate: None,
            warnings: Vec::new(),
        };
        let next = match psi {
            None => MethodState {
                f_next: f_tilde,
                theta_next: Vec::new(),
            },
            Some(cols) => {
                let basis = basis_of(method).expect("P-ILC has a basis");
                let est = self
                    .estimate(basis, &cols, &f_tilde, sig)
                    .map_err(|source| LearnError::Estimate {
                        trial: j,
                        method: method.name(),
                        reference: ref_name.clone(),
                        source,
                    })?;
                if method == Method::PropPilc {
                    let th3 = state.theta_next[2];
                    series.compensation = Some(cols[2].iter().map(|b| th3 * b).collect());
                }
                record.warnings = trust_warnings(basis, &est);
                record.theta_applied = Some(state.theta_next.clone());
                record.theta_next = Some(est.theta.clone());
                record.cond = Some(est.cond);
                let theta = est.theta.clone();
                record.estimate = Some(est);
                MethodState {
                    f_next: Vec::new(),
                    theta_next: theta,
                }
            }
        };
        self.states.insert(method, next);
        Ok(Trial { record, series })
    }

    /// theta_{j+1} = argmin || S_n P_n f~ - S_n P_n Psi theta ||  (23b), with the configured
    /// options (filtered regressor, motion rows, bounds).
    fn estimate(
        &self,
        basis: Basis,
        psi: &[Vec<f64>],
        f_tilde: &[f64],
        sig: &RefSignal,
    ) -> Result<Estimate, EstimateError> {
        let settings = &self.config.estimator;
        let cols: Vec<Vec<f64>> = psi
            .iter()
            .map(|c| {
                if settings.filtered {
                    self.design.apply_sp(&self.design.apply_q(c))
                } else {
                    self.design.apply_sp(c)
                }
            })
            .collect();
        let b = self.design.apply_sp(f_tilde);
        let names = basis.parameter_names().iter().map(|s| s.to_string());
        let opts = LsOptions {
            names: Some(names.collect()),
            rows: settings
                .motion_rows
                .then(|| crate::estimator::motion_rows(&sig.r_dot)),
            bounds: self.bounds.get(&basis).cloned(),
        };
        lsq::least_squares(&cols, &b, &opts)
    }
}

/// Flags estimates that are physically impossible or whose column the reference does not excite.
fn trust_warnings(basis: Basis, est: &Estimate) -> Vec<String> {
    let names = basis.parameter_names();
    let mut w = Vec::new();
    for (k, (&th, name)) in est.theta.iter().zip(names).enumerate() {
        if th < 0.0 {
            w.push(format!(
                "{name} = {th:.4e} is negative: physically impossible, the estimate cannot be trusted"
            ));
        }
        // Inertia and viscosity columns: the friction column is what micro-motion excites.
        if k < 2 && est.shares[k] < MIN_SHARE {
            w.push(format!(
                "{name}: its column carries only {} of the fitted signal (< {:.0} %): the reference does not excite it, the estimate cannot be trusted",
                crate::checks::percent_below(est.shares[k], MIN_SHARE),
                100.0 * MIN_SHARE
            ));
        }
    }
    w
}

//! Trial-by-trial learning (docs/protocol.md section 4): S-ILC, conventional and proposed P-ILC,
//! norm-optimal, gradient and constrained ILC, and hybrid P-ILC.
//!
//! ```text
//! S-ILC:  f_{j+1} = Q(f_j + L e_j)                                        (8)
//! P-ILC:  f~ = Q(f_j + L e_j)
//!         theta_{j+1} = argmin || S_n P_n f~ - S_n P_n Psi(r_j) theta ||  (23b)
//!         f_{j+1} = Psi(r_{j+1}) theta_{j+1}                              (24)
//! ```
//! The time-domain methods of the field run on a state-space model of S_n P_n ([`crate::ilc`]);
//! hybrid P-ILC combines P-ILC's theta with an S-ILC residual. Every step is a filter, a
//! convolution or a recursion over the trial: O(N) per trial in time and memory.

use std::collections::BTreeMap;

use crate::basis::{self, BasisError, BasisFn, BasisSet};
use crate::checks::MeasuredFrfError;
use crate::closed_loop::{run_closed_loop, TrialError};
use crate::config::{Config, ConfigError};
use crate::design::filters::LaneFilter;
use crate::design::{Design, DesignError};
use crate::estimator::ThetaAverage;
use crate::ilc::{self, Constrained, Gradient, NormOptimal};
use crate::lsq::{self, Bounds, Estimate, EstimateError, LsOptions, RowSource};
use crate::method::Method;
use crate::plant::{Plant, PlantError};
use crate::reference::{RefError, RefSignal};
use crate::run_folder::{Trial, TrialRecord, TrialSeries};

/// Why the learner cannot start, go on or learn from a trial.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The configuration is not valid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The plant failed outside a trial.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The controller or the learning filters cannot be designed.
    #[error("the controller and filter design failed")]
    Design(#[from] DesignError),
    /// A reference of the schedule cannot be sampled.
    #[error("reference `{name}`")]
    Reference {
        /// The reference's name.
        name: String,
        /// Why it cannot be sampled.
        #[source]
        source: RefError,
    },
    /// `measured_frf` is not usable.
    #[error(transparent)]
    MeasuredFrf(#[from] MeasuredFrfError),
    /// A method the configuration does not list.
    #[error("method {} is not configured", .0.name())]
    NotConfigured(Method),
    /// [`Learner::resume`] at trial 0.
    #[error("trials count from 1")]
    TrialZero,
    /// [`Learner::resume`] without the state of a configured method.
    #[error("no state for {}", .0.name())]
    NoState(Method),
    /// [`Learner::resume`] with a state of a method the configuration does not list.
    #[error("a state for {}, which is not configured", .0.name())]
    UnconfiguredState(Method),
    /// A state handed to [`Learner::resume`] of another size than the method's.
    #[error(
        "the state of {} has {f_len} feedforward samples and {theta_len} parameters, expected \
         {want_f} and {want_theta}",
        method.name()
    )]
    StateShape {
        /// The method.
        method: Method,
        /// Feedforward samples of the state.
        f_len: usize,
        /// Parameters of the state.
        theta_len: usize,
        /// Feedforward samples the method has.
        want_f: usize,
        /// Parameters the method has.
        want_theta: usize,
    },
    /// A trial handed to [`Learner::learn_from`] with another number of samples.
    #[error("trial {trial} ({}): the signals do not have the trial's {samples} samples", method.name())]
    TrialLength {
        /// The trial.
        trial: usize,
        /// Its method.
        method: Method,
        /// Samples a trial has.
        samples: usize,
    },
    /// Eq. (12) is not met and `force` is not set.
    #[error(
        "the learning filters do not converge: max |Q(1 - S_n P_n L)| = {0:.4} >= 1 (eq. 12); \
         change n_q or the controller, or set force to learn anyway"
    )]
    NotConvergent(f64),
    /// A reference needs more current than `current_limit` and `force` is not set.
    #[error(
        "reference `{reference}` needs {planned:.3} A from the nominal model alone, above \
         current_limit = {limit} A (a reference in mm instead of m?); raise current_limit or \
         set force"
    )]
    CurrentLimit {
        /// The reference.
        reference: String,
        /// Its largest rigid-body current from the nominal model \[A\].
        planned: f64,
        /// `current_limit` \[A\].
        limit: f64,
    },
    /// A basis function cannot give its column on a reference.
    #[error("{method} on reference `{reference}`")]
    Basis {
        /// The P-ILC method.
        method: &'static str,
        /// The reference.
        reference: String,
        /// Why the column is missing.
        #[source]
        source: BasisError,
    },
    /// A trial failed in the closed loop.
    #[error("trial {trial} ({method})")]
    Trial {
        /// The trial.
        trial: usize,
        /// Its method.
        method: &'static str,
        /// How it failed.
        #[source]
        source: TrialError,
    },
    /// The least squares of a P-ILC update failed.
    #[error("trial {trial} ({method}): cannot estimate theta on reference `{reference}`")]
    Estimate {
        /// The trial.
        trial: usize,
        /// Its method.
        method: &'static str,
        /// Its reference.
        reference: String,
        /// Why the estimate failed.
        #[source]
        source: EstimateError,
    },
}

/// Learning state of one method between trials: what it carries into the next trial. A
/// [`Learner`] makes the first one and each [`Learner::step`] the next, so that the methods can
/// run on different threads; a learning session on disk stores it between trials.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodState {
    /// S-ILC and the other time-domain methods: the feedforward of the next trial (N+1
    /// samples; empty for P-ILC). Hybrid P-ILC: its residual (empty when it has none).
    pub f_next: Vec<f64>,
    /// P-ILC: theta of the next trial (empty for S-ILC).
    pub theta_next: Vec<f64>,
    /// P-ILC with `estimator.average`: the mean of the estimates on the current reference.
    pub average: Option<ThetaAverage>,
    /// Hybrid P-ILC: the reference its residual was learned on (dropped on any other).
    pub residual_reference: Option<String>,
}

/// Share of the fitted signal below which a column's parameter is flagged as not excited.
const MIN_SHARE: f64 = 0.01;

/// The learning of every configured method over a schedule: the design, the sampled
/// references, each method's state between trials, and the trial it runs next.
pub struct Learner {
    config: Config,
    design: Design,
    states: BTreeMap<Method, MethodState>,
    next_trial: usize,
    /// Sampled references by name.
    signals: BTreeMap<String, RefSignal>,
    /// Box bounds on theta per P-ILC method, when the estimator has them.
    bounds: BTreeMap<Method, Bounds>,
    /// The updates of the time-domain methods configured (their gains depend on N alone).
    updates: Updates,
}

/// The precomputed updates of the norm-optimal, gradient and constrained methods.
#[derive(Default)]
struct Updates {
    no_ilc: Option<NormOptimal>,
    gradient: Option<Gradient>,
    constrained: Option<Constrained>,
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
        let mut bounds = BTreeMap::new();
        for &m in &config.methods {
            let Some(set) = config.bases.of(m) else {
                continue;
            };
            if let Some(b) = config
                .estimator
                .bounds_for(set, m.name(), &config.nominal)
                .map_err(ConfigError::from)?
            {
                bounds.insert(m, b);
            }
            // A user column the reference does not have: refused before any trial.
            for (name, sig) in &signals {
                for column in set.user_columns() {
                    if !sig.columns.contains_key(column) {
                        return Err(LearnError::Basis {
                            method: m.name(),
                            reference: name.clone(),
                            source: BasisError::MissingColumn {
                                name: column.to_string(),
                                available: sig.columns.keys().cloned().collect(),
                            },
                        });
                    }
                }
            }
        }
        let mut updates = Updates::default();
        let has = |m| config.methods.contains(&m);
        if has(Method::NoIlc) {
            let s = config.no_ilc;
            updates.no_ilc = Some(NormOptimal::new(&design.sp, n1, s.rho_f, s.rho_df));
        }
        if has(Method::GradientIlc) {
            let beta = match config.gradient_ilc.beta {
                crate::config::Beta::Value(b) => b,
                crate::config::Beta::Auto(_) => 1.0 / ilc::sigma_max_squared(&design.sp, n1).sigma2,
            };
            updates.gradient = Some(Gradient::new(&design.sp, beta));
        }
        if has(Method::ConstrainedIlc) {
            let s = config.constrained_ilc;
            updates.constrained =
                Some(Constrained::new(&design, n1, s.rho_f, s.rho_df, s.limits()));
        }
        let mut learner = Self {
            config,
            design,
            states: BTreeMap::new(),
            next_trial: 1,
            signals,
            bounds,
            updates,
        };
        for &m in &learner.config.methods {
            let s = learner.initial_state(m);
            learner.states.insert(m, s);
        }
        Ok(learner)
    }

    /// The configuration it learns with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The controller and learning filters, designed on `[nominal]`.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The trial `run_trial` runs next (1-based).
    pub fn next_trial(&self) -> usize {
        self.next_trial
    }

    /// Whether every trial of the schedule has run.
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
        let j = self.next_trial;
        let mut out = Vec::with_capacity(methods.len());
        for m in methods {
            let (trial, next) = self.step(plant, m, j, &self.states[&m])?;
            self.states.insert(m, next);
            out.push(trial);
        }
        self.end_trial();
        Ok(out)
    }

    /// Moves on to the next trial, once every method has learned from this one.
    pub fn end_trial(&mut self) {
        self.next_trial += 1;
    }

    /// The basis functions of `method` (None for the methods that learn a time signal alone).
    pub fn basis_of(&self, method: Method) -> Option<&BasisSet> {
        self.config.bases.of(method)
    }

    /// Psi(r) of `method` on the reference `ref_name` (None for S-ILC).
    fn regressor(
        &self,
        method: Method,
        ref_name: &str,
        sig: &RefSignal,
    ) -> Result<Option<Vec<Vec<f64>>>, LearnError> {
        self.basis_of(method)
            .map(|set| set.columns(sig, self.config.x_mu))
            .transpose()
            .map_err(|source| LearnError::Basis {
                method: method.name(),
                reference: ref_name.to_string(),
                source,
            })
    }

    /// The state of `method` before its first trial.
    pub fn initial_state(&self, method: Method) -> MethodState {
        match self.basis_of(method) {
            None => MethodState {
                f_next: vec![0.0; self.config.n_samples() + 1],
                theta_next: Vec::new(),
                average: None,
                residual_reference: None,
            },
            Some(b) => MethodState {
                f_next: Vec::new(),
                theta_next: vec![0.0; b.len()],
                average: None,
                residual_reference: None,
            },
        }
    }

    /// The feedforward `state` gives on reference `ref_name` (regressor `psi`): the learned
    /// signal, Psi(r) theta, or for hybrid P-ILC Psi(r) theta plus the residual when it was
    /// learned on this reference.
    fn compose(state: &MethodState, ref_name: &str, psi: &Option<Vec<Vec<f64>>>) -> Vec<f64> {
        match psi {
            None => state.f_next.clone(),
            Some(cols) => {
                let mut f = basis::feedforward(cols, &state.theta_next);
                if state.residual_reference.as_deref() == Some(ref_name) {
                    f.iter_mut().zip(&state.f_next).for_each(|(f, r)| *f += r);
                }
                f
            }
        }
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
        let state = self
            .states
            .get(&method)
            .ok_or_else(|| LearnError::NotConfigured(method))?;
        let psi = self.regressor(method, &ref_name, sig)?;
        let f = Self::compose(state, &ref_name, &psi);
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
            return Err(LearnError::TrialZero);
        }
        for &m in &self.config.methods {
            let s = states.get(&m).ok_or(LearnError::NoState(m))?;
            let (f_len, theta_len) = self.basis_of(m).map_or((n1, 0), |b| (0, b.len()));
            // Hybrid P-ILC has a residual of N + 1 samples, or none.
            let f_len = match (m, s.f_next.len()) {
                (Method::HybridPilc, n) if n == n1 => n1,
                _ => f_len,
            };
            if s.f_next.len() != f_len || s.theta_next.len() != theta_len {
                return Err(LearnError::StateShape {
                    method: m,
                    f_len: s.f_next.len(),
                    theta_len: s.theta_next.len(),
                    want_f: f_len,
                    want_theta: theta_len,
                });
            }
        }
        if let Some(m) = states.keys().find(|m| !self.config.methods.contains(m)) {
            return Err(LearnError::UnconfiguredState(*m));
        }
        self.states = states;
        self.next_trial = next_trial;
        Ok(())
    }

    /// Learns from the next trial of `method` run elsewhere (a machine): `series` holds its
    /// signals, with `r` and `f` as [`Learner::feedforward`] gave them and `x`, `e` measured.
    /// Updates the method's state and returns the trial's row and signals as `run_trial` does.
    /// Call it once per configured method, then [`Learner::end_trial`].
    pub fn learn_from(&mut self, method: Method, series: TrialSeries) -> Result<Trial, LearnError> {
        let j = self.next_trial;
        let (ref_name, sig) = self.next_reference()?;
        let state = self
            .states
            .get(&method)
            .cloned()
            .ok_or_else(|| LearnError::NotConfigured(method))?;
        let n1 = sig.len();
        if [series.r.len(), series.e.len(), series.f.len()] != [n1; 3] {
            return Err(LearnError::TrialLength {
                trial: j,
                method,
                samples: n1,
            });
        }
        let psi = self.regressor(method, &ref_name, sig)?;
        let (trial, next) = self.learn(method, j, &state, &ref_name, psi, series)?;
        self.states.insert(method, next);
        Ok(trial)
    }

    /// Trial `j` of `method` from `state` on `plant` (reset first), and the state for trial
    /// j + 1. Depends on nothing else, so methods (and plants) can run on any thread: the
    /// results are bitwise those of [`Learner::run_trial`].
    pub fn step(
        &self,
        plant: &mut dyn Plant,
        method: Method,
        j: usize,
        state: &MethodState,
    ) -> Result<(Trial, MethodState), LearnError> {
        let (ref_name, _) = self
            .config
            .reference_of_trial(j)
            .ok_or(ConfigError::NoSuchTrial(j))?;
        let ref_name = ref_name.to_string();
        let sig = &self.signals[&ref_name];
        let psi = self.regressor(method, &ref_name, sig)?;
        let f = Self::compose(state, &ref_name, &psi);
        plant.set_trial(j);
        let series = run_closed_loop(plant, &self.design, &sig.r, f, self.config.divergence_bound)
            .map_err(|source| LearnError::Trial {
                trial: j,
                method: method.name(),
                source,
            })?;

        self.learn(method, j, state, &ref_name, psi, series)
    }

    /// What trial `j` of `method`, run from `state` on reference `ref_name` (with P-ILC's
    /// regressor `psi`), gives: its row and the state for trial j + 1.
    fn learn(
        &self,
        method: Method,
        j: usize,
        state: &MethodState,
        ref_name: &str,
        psi: Option<Vec<Vec<f64>>>,
        series: TrialSeries,
    ) -> Result<(Trial, MethodState), LearnError> {
        let sig = &self.signals[ref_name];
        if !method.learns_a_signal() || method == Method::SIlc {
            return self.learn_ilc_or_pilc(method, j, state, ref_name, sig, psi, series);
        }
        let mut record = TrialRecord {
            trial: j,
            method,
            reference: ref_name.to_string(),
            rms_m: rms(&series.e),
            max_m: max_abs(&series.e),
            theta_applied: None,
            theta_next: None,
            cond: None,
            estimate: None,
            warnings: Vec::new(),
        };
        let u = &self.updates;
        let f_next = match method {
            Method::NoIlc => u
                .no_ilc
                .as_ref()
                .expect("configured")
                .update(&series.f, &series.e),
            Method::GradientIlc => u
                .gradient
                .as_ref()
                .expect("configured")
                .update(&series.f, &series.e),
            _ => {
                let c = u.constrained.as_ref().expect("configured");
                let solved = match series.i.len() == series.f.len() {
                    true => c
                        .delta(&series.f, &series.e, &series.i)
                        .map_err(|e| e.to_string()),
                    false => {
                        Err("the trial has no current i, which the i_max bound needs".to_string())
                    }
                };
                match solved {
                    Ok(df) => series.f.iter().zip(&df).map(|(f, d)| f + d).collect(),
                    Err(why) => {
                        record
                            .warnings
                            .push(format!("{why}; the feedforward is kept"));
                        series.f.clone()
                    }
                }
            }
        };
        let next = MethodState {
            f_next,
            theta_next: Vec::new(),
            average: None,
            residual_reference: None,
        };
        Ok((Trial { record, series }, next))
    }

    /// [`Learner::learn`] for S-ILC, P-ILC and hybrid P-ILC.
    #[allow(clippy::too_many_arguments)]
    fn learn_ilc_or_pilc(
        &self,
        method: Method,
        j: usize,
        state: &MethodState,
        ref_name: &str,
        sig: &RefSignal,
        psi: Option<Vec<Vec<f64>>>,
        mut series: TrialSeries,
    ) -> Result<(Trial, MethodState), LearnError> {
        let f_tilde = learning_step(&self.design, &series.f, &series.e);

        let mut record = TrialRecord {
            trial: j,
            method,
            reference: ref_name.to_string(),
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
                average: None,
                residual_reference: None,
            },
            Some(cols) => {
                let set = self.basis_of(method).expect("P-ILC has a basis");
                let hybrid = method == Method::HybridPilc;
                series.compensation = set.compensation(&cols, &state.theta_next);
                record.theta_applied = Some(state.theta_next.clone());
                // Hybrid P-ILC learns theta only from a trial that Psi theta drove alone (no
                // residual): there f~ is exactly P-ILC's. With a residual applied, e no longer
                // says what Psi theta alone would do, and theta is kept.
                let residual_applied = hybrid
                    && !state.f_next.is_empty()
                    && state.residual_reference.as_deref() == Some(ref_name);
                let (theta, average) = match residual_applied {
                    true => (state.theta_next.clone(), state.average.clone()),
                    false => {
                        let est =
                            self.estimate(method, set, &cols, &f_tilde, sig)
                                .map_err(|source| LearnError::Estimate {
                                    trial: j,
                                    method: method.name(),
                                    reference: ref_name.to_string(),
                                    source,
                                })?;
                        record.warnings = trust_warnings(set, &est);
                        let settings = &self.config.estimator;
                        let average = settings.average.then(|| {
                            ThetaAverage::next(
                                state.average.as_ref(),
                                ref_name,
                                &est.theta,
                                settings.average_skip,
                            )
                        });
                        let theta = average.as_ref().map_or(&est.theta, |a| &a.mean).clone();
                        record.cond = Some(est.cond);
                        record.estimate = Some(est);
                        (theta, average)
                    }
                };
                record.theta_next = Some(theta.clone());
                // Hybrid P-ILC's residual: what the S-ILC step on the whole feedforward adds
                // to Psi theta_next, learned from every trial but the first (its error, from no
                // feedforward at all, is left to theta alone).
                let (f_next, residual_reference) = match hybrid && j > 1 {
                    true => {
                        let fit = basis::feedforward(&cols, &theta);
                        let res = f_tilde.iter().zip(&fit).map(|(t, p)| t - p).collect();
                        (res, Some(ref_name.to_string()))
                    }
                    false => (Vec::new(), None),
                };
                MethodState {
                    f_next,
                    theta_next: theta,
                    average,
                    residual_reference,
                }
            }
        };
        Ok((Trial { record, series }, next))
    }

    /// theta_{j+1} = argmin || S_n P_n f~ - S_n P_n Psi theta ||  (23b), with the configured
    /// options (filtered regressor, motion rows, bounds).
    fn estimate(
        &self,
        method: Method,
        set: &BasisSet,
        psi: &[Vec<f64>],
        f_tilde: &[f64],
        sig: &RefSignal,
    ) -> Result<Estimate, EstimateError> {
        let settings = &self.config.estimator;
        let filtered: Vec<Vec<f64>> = match settings.filtered {
            true => psi.iter().map(|c| self.design.apply_q(c)).collect(),
            false => Vec::new(),
        };
        let cols: Vec<&[f64]> = match settings.filtered {
            true => filtered.iter().map(Vec::as_slice).collect(),
            false => psi.iter().map(Vec::as_slice).collect(),
        };
        let opts = LsOptions {
            names: Some(set.parameter_names()),
            rows: settings
                .motion_rows
                .then(|| crate::estimator::motion_rows(&sig.r_dot)),
            bounds: self.bounds.get(&method).cloned(),
        };
        sp_least_squares(&self.design, &cols, f_tilde, &opts)
    }
}

/// Flags estimates that are physically impossible (a negative inertia, viscosity, Coulomb level)
/// or whose inertia or viscosity column the reference does not excite.
fn trust_warnings(set: &BasisSet, est: &Estimate) -> Vec<String> {
    let names = set.parameter_names();
    let mut w = Vec::new();
    for (k, ((&th, name), f)) in est.theta.iter().zip(names).zip(set.functions()).enumerate() {
        let signed = matches!(
            f,
            BasisFn::RDdot
                | BasisFn::RDot
                | BasisFn::BRf { .. }
                | BasisFn::BDahl { .. }
                | BasisFn::SignRDot
        );
        if signed && th < 0.0 {
            w.push(format!(
                "{name} = {th:.4e} is negative: physically impossible, the estimate cannot be trusted"
            ));
        }
        // Inertia and viscosity columns: the friction column is what micro-motion excites.
        if matches!(f, BasisFn::RDdot | BasisFn::RDot) && est.shares[k] < MIN_SHARE {
            w.push(format!(
                "{name}: its column carries only {} of the fitted signal (< {:.0} %): the reference does not excite it, the estimate cannot be trusted",
                crate::checks::percent_below(est.shares[k], MIN_SHARE),
                100.0 * MIN_SHARE
            ));
        }
    }
    w
}

/// P-ILC's learning update on one trial's signals alone: f~ = Q(f + L e) (8), then
/// theta = argmin || S_n P_n f~ - S_n P_n Psi theta || (23b) over the columns `psi` of Psi, as a
/// [`Learner`] computes it with the estimator's default settings (Psi unfiltered, every row, no
/// bounds; the parameters unnamed). O(N) in time and memory. For checking or timing the update
/// against another implementation of it; a run learns through [`Learner::run_trial`] or
/// [`Learner::learn_from`].
pub fn pilc_update(
    design: &Design,
    f: &[f64],
    e: &[f64],
    psi: &[&[f64]],
) -> Result<Estimate, EstimateError> {
    let f_tilde = learning_step(design, f, e);
    sp_least_squares(design, psi, &f_tilde, &LsOptions::default())
}

/// The learning filter step, eq. (8): f~ = Q(f + L e) (S-ILC's next feedforward, and what P-ILC
/// projects).
pub(crate) fn learning_step(design: &Design, f: &[f64], e: &[f64]) -> Vec<f64> {
    design.q_of_f_plus_l_e(f, e)
}

/// eq. (23b): theta = argmin || S_n P_n f~ - S_n P_n X theta || over the columns X (Psi, or
/// Q Psi with the filtered estimator). S_n P_n runs over the columns and f~ side by side, a
/// block at a time, straight into the blocked QR: no filtered signal is ever stored whole.
pub(crate) fn sp_least_squares(
    design: &Design,
    cols: &[&[f64]],
    f_tilde: &[f64],
    opts: &LsOptions,
) -> Result<Estimate, EstimateError> {
    let n = f_tilde.len();
    if let Some((i, c)) = cols.iter().enumerate().find(|(_, c)| c.len() != n) {
        return Err(EstimateError::Dimension(format!(
            "column {i} has {} rows, f~ has {n}",
            c.len()
        )));
    }
    let mut inputs = cols.to_vec();
    inputs.push(f_tilde);
    let mut rows = SpRows {
        filter: LaneFilter::new(&design.sp, inputs.len()),
        inputs,
    };
    lsq::least_squares_rows(&mut rows, opts)
}

/// The rows of [S_n P_n X | S_n P_n f~], filtered as the least squares asks for them.
struct SpRows<'a> {
    /// X's columns, then f~.
    inputs: Vec<&'a [f64]>,
    filter: LaneFilter,
}

impl RowSource for SpRows<'_> {
    fn columns(&self) -> usize {
        self.inputs.len() - 1
    }

    fn rows(&self) -> usize {
        self.inputs[0].len()
    }

    fn fill(&mut self, start: usize, len: usize, out: &mut [f64], stride: usize) {
        self.filter.run_block(&self.inputs, start, len, out, stride);
    }
}

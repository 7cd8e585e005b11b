//! How P-ILC estimates theta between trials. The paper's (23b) is the default; the options go
//! beyond it (the paper ends with "the estimation method ... should be reconsidered").

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::basis::{motion_sign, BasisFn, BasisSet};
use crate::design::NominalPlant;
use crate::lsq::Bounds;

/// A value of `[estimator]` (or of its command-line form) that is not allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimatorError {
    /// An option of [`EstimatorSettings::parse_options`] that does not exist.
    #[error("unknown estimator `{0}` (expected paper, motion-rows, filtered, average)")]
    UnknownOption(String),
    /// `bounds` names no preset.
    #[error("unknown bounds `{0}` (expected physical or nominal:P with P >= 0 in %)")]
    UnknownBounds(String),
    /// Explicit bounds with another count than the method's basis functions.
    #[error(
        "estimator bounds have {lower} lower and {upper} upper values, but {method} has {count} \
         basis functions ({functions}): give one value per entry"
    )]
    BoundsCount {
        /// Lower bounds given.
        lower: usize,
        /// Upper bounds given.
        upper: usize,
        /// The P-ILC method.
        method: String,
        /// Its basis functions.
        count: usize,
        /// Its list in words.
        functions: String,
    },
    /// A lower bound above its upper bound (or a NaN bound).
    #[error("estimator bounds: lower {lower} > upper {upper} for {parameter}")]
    BoundsOrder {
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
        /// The component of theta they bound.
        parameter: String,
    },
}

/// Box bounds on theta.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum BoundsSpec {
    /// `"physical"` (r_ddot, r_dot, b_rf and sign_r_dot components >= 0, the others free) or
    /// `"nominal:P"` (also inertia and viscosity within +-P % of the nominal model's).
    Preset(String),
    /// Explicit bounds, one per entry of each P-ILC method's bases list (original units; use a
    /// large number for "none").
    Explicit {
        /// Lower bound of each component.
        lower: Vec<f64>,
        /// Upper bound of each component.
        upper: Vec<f64>,
    },
}

/// `[estimator]`: how P-ILC estimates theta from a trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorSettings {
    /// Fit only the samples where the reference moves (rest phases carry a holding friction that
    /// no basis function describes).
    pub motion_rows: bool,
    /// Pass the regressor through the same Q as the S-ILC update: min ||S_n P_n f~ - S_n P_n Q Psi theta||.
    pub filtered: bool,
    /// Box bounds on theta, solved as a QP with Clarabel.
    pub bounds: Option<BoundsSpec>,
    /// Apply the mean of the estimates over the trials on the current reference instead of the
    /// last estimate alone ([`ThetaAverage`]): noise in the error averages out as 1/trials.
    pub average: bool,
    /// With `average`: the first trials on each reference whose estimates are used as they are
    /// and left out of the mean (they start from a feedforward learned elsewhere or none).
    pub average_skip: usize,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        Self {
            motion_rows: false,
            filtered: false,
            bounds: None,
            average: false,
            average_skip: 1,
        }
    }
}

/// The running mean of P-ILC's estimates over the trials on one reference (`average`). It is
/// a stochastic approximation with gain 1/n: when the S-ILC step gives
/// `f~ = Psi theta* + w_j` with w_j noise independent from trial to trial (L inverting the
/// loop), each estimate is theta* plus the projected noise, and their mean keeps theta* while
/// the noise variance falls as 1/n. O(p) state per method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ThetaAverage {
    /// The reference the trials ran on.
    pub reference: String,
    /// Trials seen on it (skipped ones included).
    pub trials: usize,
    /// Estimates in the mean.
    pub averaged: usize,
    /// The mean (or, while skipping, the last estimate).
    pub mean: Vec<f64>,
}

impl ThetaAverage {
    /// The average after a trial on `reference` that estimated `theta`, from the one before
    /// (`None` or another reference: a new average).
    pub fn next(prev: Option<&ThetaAverage>, reference: &str, theta: &[f64], skip: usize) -> Self {
        let prev = prev.filter(|a| a.reference == reference && a.mean.len() == theta.len());
        let trials = prev.map_or(0, |a| a.trials) + 1;
        if trials <= skip {
            return ThetaAverage {
                reference: reference.to_string(),
                trials,
                averaged: 0,
                mean: theta.to_vec(),
            };
        }
        let (averaged, mean) = match prev.filter(|a| a.averaged > 0) {
            None => (1, theta.to_vec()),
            Some(a) => {
                let n = (a.averaged + 1) as f64;
                let mean = a
                    .mean
                    .iter()
                    .zip(theta)
                    .map(|(m, t)| m + (t - m) / n)
                    .collect();
                (a.averaged + 1, mean)
            }
        };
        ThetaAverage {
            reference: reference.to_string(),
            trials,
            averaged,
            mean,
        }
    }
}

impl EstimatorSettings {
    /// Parses the CLI form: `paper`, or a comma list of `motion-rows`, `filtered` and
    /// `average`.
    pub fn parse_options(&mut self, s: &str) -> Result<(), EstimatorError> {
        for part in s.split(',').map(str::trim) {
            match part {
                "paper" => {
                    self.motion_rows = false;
                    self.filtered = false;
                    self.average = false;
                }
                "motion-rows" => self.motion_rows = true,
                "filtered" => self.filtered = true,
                "average" => self.average = true,
                other => return Err(EstimatorError::UnknownOption(other.to_string())),
            }
        }
        Ok(())
    }

    /// A short name for tables: `paper`, `filtered,motion-rows+nominal:30`, ...
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if self.filtered {
            parts.push("filtered");
        }
        if self.motion_rows {
            parts.push("motion-rows");
        }
        if self.average {
            parts.push("average");
        }
        let mut s = if parts.is_empty() {
            "paper".to_string()
        } else {
            parts.join(",")
        };
        match &self.bounds {
            Some(BoundsSpec::Preset(p)) => s += &format!("+{p}"),
            Some(BoundsSpec::Explicit { .. }) => s += "+bounds",
            None => {}
        }
        s
    }

    /// The numeric bounds for the bases list `set` of P-ILC method `method` (named in
    /// messages), or None when unbounded. Presets map by function kind.
    pub fn bounds_for(
        &self,
        set: &BasisSet,
        method: &str,
        nominal: &NominalPlant,
    ) -> Result<Option<Bounds>, EstimatorError> {
        let n = set.len();
        let b = match &self.bounds {
            None => return Ok(None),
            Some(BoundsSpec::Explicit { lower, upper }) => {
                if lower.len() != n || upper.len() != n {
                    return Err(EstimatorError::BoundsCount {
                        lower: lower.len(),
                        upper: upper.len(),
                        method: method.to_string(),
                        count: n,
                        functions: set.describe(),
                    });
                }
                Bounds {
                    lower: lower.clone(),
                    upper: upper.clone(),
                }
            }
            Some(BoundsSpec::Preset(p)) => {
                let pct = match p.as_str() {
                    "physical" => None,
                    _ => Some(
                        p.strip_prefix("nominal:")
                            .and_then(|v| v.parse().ok())
                            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
                            .ok_or_else(|| EstimatorError::UnknownBounds(p.clone()))?,
                    ),
                };
                let theta_n = nominal.theta();
                let mut lower = vec![f64::NEG_INFINITY; n];
                let mut upper = vec![f64::INFINITY; n];
                for (k, f) in set.functions().iter().enumerate() {
                    match (f, pct) {
                        (BasisFn::RDdot | BasisFn::RDot, Some(pct)) => {
                            let i = f.physical_index().expect("inertia or viscosity");
                            lower[k] = theta_n[i] * (1.0 - pct / 100.0);
                            upper[k] = theta_n[i] * (1.0 + pct / 100.0);
                        }
                        (
                            BasisFn::RDdot
                            | BasisFn::RDot
                            | BasisFn::BRf { .. }
                            | BasisFn::BDahl { .. }
                            | BasisFn::SignRDot,
                            _,
                        ) => lower[k] = 0.0,
                        _ => {}
                    }
                }
                Bounds { lower, upper }
            }
        };
        // NaN bounds fail this too.
        let ordered = |k: usize| {
            b.lower[k]
                .partial_cmp(&b.upper[k])
                .is_some_and(|o| o.is_le())
        };
        if let Some(k) = (0..n).find(|&k| !ordered(k)) {
            return Err(EstimatorError::BoundsOrder {
                lower: b.lower[k],
                upper: b.upper[k],
                parameter: set.parameter_names()[k].clone(),
            });
        }
        Ok(Some(b))
    }

    /// Checks the settings for the bases list of every P-ILC method (`lists`: name and list).
    pub fn validate<'a>(
        &self,
        lists: impl IntoIterator<Item = (&'a str, &'a BasisSet)>,
        nominal: &NominalPlant,
    ) -> Result<(), EstimatorError> {
        for (method, set) in lists {
            self.bounds_for(set, method, nominal)?;
        }
        Ok(())
    }
}

/// Rows where the reference moves: |r_dot| above [`REST_REL_TOL`](crate::basis::REST_REL_TOL)
/// of its maximum (where [`motion_sign`] is not 0).
pub fn motion_rows(r_dot: &[f64]) -> Vec<bool> {
    motion_sign(r_dot).iter().map(|&s| s != 0.0).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The average of estimates `theta* + noise` (seeded normal noise, sigma = 1 per
    /// component): after the skipped first trial it is exactly their arithmetic mean (to
    /// 1e-12: the running update rounds differently from a sum), its error over 400 trials
    /// is within 4 sigma/sqrt(400) of 0, and a reference change starts a new average.
    #[test]
    fn averaging_estimates_with_known_theta() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let truth = [10.0, 70.0, 4.5];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut avg: Option<ThetaAverage> = None;
        let mut kept = Vec::new();
        for trial in 1..=401 {
            let theta: Vec<f64> = truth
                .iter()
                .map(|t| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    t + z
                })
                .collect();
            let next = ThetaAverage::next(avg.as_ref(), "ref1", &theta, 1);
            if trial == 1 {
                assert_eq!((next.averaged, &next.mean), (0, &theta), "skipped");
            } else {
                kept.push(theta);
                let n = kept.len() as f64;
                for k in 0..3 {
                    let mean = kept.iter().map(|t| t[k]).sum::<f64>() / n;
                    assert!((next.mean[k] - mean).abs() < 1e-12 * mean.abs());
                }
            }
            avg = Some(next);
        }
        let avg = avg.unwrap();
        assert_eq!((avg.trials, avg.averaged), (401, 400));
        for (m, t) in avg.mean.iter().zip(truth) {
            assert!((m - t).abs() < 4.0 / 20.0, "{m} vs {t}");
        }
        let fresh = ThetaAverage::next(Some(&avg), "ref2", &[1.0, 2.0, 3.0], 0);
        assert_eq!((fresh.trials, fresh.averaged), (1, 1));
        assert_eq!(fresh.mean, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn presets_and_errors() {
        let nom = NominalPlant::default();
        let mut s = EstimatorSettings {
            bounds: Some(BoundsSpec::Preset("nominal:30".into())),
            ..Default::default()
        };
        let (prop, conv) = (BasisSet::proposed(), BasisSet::conventional());
        let b = s.bounds_for(&prop, "prop-pilc", &nom).unwrap().unwrap();
        let th_j = nom.j / (nom.r * nom.k_t);
        assert!((b.lower[0] - 0.7 * th_j).abs() < 1e-12 && (b.upper[0] - 1.3 * th_j).abs() < 1e-12);
        assert_eq!((b.lower[2], b.upper[2]), (0.0, f64::INFINITY));
        s.bounds = Some(BoundsSpec::Preset("physical".into()));
        let b = s.bounds_for(&conv, "conv-pilc", &nom).unwrap().unwrap();
        assert_eq!(b.lower, vec![0.0, 0.0]);
        s.bounds = Some(BoundsSpec::Preset("nominal:x".into()));
        assert!(s.bounds_for(&prop, "prop-pilc", &nom).is_err());
        s.bounds = Some(BoundsSpec::Explicit {
            lower: vec![0.0, 5.0, 0.0],
            upper: vec![1.0, 4.0, 1.0],
        });
        let e = s
            .bounds_for(&prop, "prop-pilc", &nom)
            .unwrap_err()
            .to_string();
        assert!(e.contains("lower 5 > upper 4"), "{e}");
        // One value per list entry: three values do not fit the two of conv-pilc.
        let e = s
            .bounds_for(&conv, "conv-pilc", &nom)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("have 3 lower and 3 upper values, but conv-pilc has 2 basis functions (r_ddot, r_dot)"),
            "{e}"
        );
        assert!(s.parse_options("filtered,motion-rows").is_ok());
        assert_eq!(s.label(), "filtered,motion-rows+bounds");
        assert!(s.parse_options("magic").is_err());
    }

    #[test]
    fn motion_rows_mark_moving_samples() {
        assert_eq!(
            motion_rows(&[0.0, 1.0, -2.0, 1e-20, 0.0]),
            vec![false, true, true, false, false]
        );
    }
}

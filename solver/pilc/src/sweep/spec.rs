//! A sweep's spec (`SPEC.toml`): the base run, the methods, and the settings it varies — grids,
//! ranges with a count, and seeded random samples — expanded into a list of run points.

use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

use super::apply::ApplyError;
use crate::method::Method;

/// ```toml
/// case = 1                       # or: config = "my.toml" (relative to the spec)
/// methods = ["s-ilc", "conv-pilc", "prop-pilc"]
/// report_trials = [5, 6, 10]     # the trials whose RMS and max go into results.csv
/// samples = 0                    # random draws (needs a random variation)
/// seed = 1
///
/// [vary]
/// T_c = [2.0, 2.5, 3.2, 4.0]                         # a grid
/// x_region = { from = 5e-6, to = 20e-6, count = 4 }  # a range: count values, ends included
/// "nominal.J" = { uniform = [0.012, 0.018] }         # seeded random samples
/// D = { normal = [0.1, 0.02], min = 0.05, max = 0.15 }
/// ```
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// A built-in case as the base ...
    pub case: Option<u32>,
    /// ... or a config file (relative to the spec's folder).
    pub config: Option<PathBuf>,
    /// Methods to run (default: the base's).
    pub methods: Option<Vec<Method>>,
    /// Trials whose RMS and max error are reported (default: before and after the first
    /// reference change, and the last: 5, 6, 10 for Case 1).
    pub report_trials: Option<Vec<usize>>,
    /// Number of random draws when some variation is random.
    #[serde(default)]
    pub samples: usize,
    /// Seed of the random draws (the same seed, the same runs).
    #[serde(default)]
    pub seed: u64,
    /// Varied settings, in order: a config key (`x_mu`, `design.n_q`, `nominal.J`, ...) or a
    /// plant parameter (`T_c`, `x_region`, any FMU parameter).
    pub vary: toml::Table,
}

/// How one setting varies.
#[derive(Clone, Debug, PartialEq)]
pub enum Variation {
    /// These values (a list, or a range with a count).
    Grid(Vec<f64>),
    /// Uniform in [low, high).
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal, redrawn until within [min, max].
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
        /// Smallest value drawn.
        min: f64,
        /// Largest value drawn.
        max: f64,
    },
}

impl Variation {
    fn is_random(&self) -> bool {
        !matches!(self, Variation::Grid(_))
    }
}

/// One run of the sweep: its index (stable across machines and shards) and the varied values.
#[derive(Clone, Debug, PartialEq)]
pub struct RunPoint {
    /// Its index (the position in the product of the grids, then the draw).
    pub index: usize,
    /// Each varied setting and its value, in the spec's order.
    pub values: Vec<(String, f64)>,
}

/// Why a sweep spec cannot be read or expanded.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The spec file cannot be read.
    #[error("cannot read sweep spec {}", path.display())]
    Read {
        /// The spec file.
        path: PathBuf,
        /// Why reading failed.
        #[source]
        source: std::io::Error,
    },
    /// The spec is no valid TOML of a sweep spec.
    #[error("sweep spec {}: {message}", path.display())]
    Parse {
        /// The spec file.
        path: PathBuf,
        /// The TOML reader's message.
        message: String,
    },
    /// A `[vary]` entry that is no variation.
    #[error("sweep spec: vary.{name}: {problem}")]
    Vary {
        /// The varied setting.
        name: String,
        /// What is wrong with its entry.
        problem: VaryProblem,
    },
    /// Both `case` and `config`.
    #[error("sweep spec: give case or config, not both")]
    CaseAndConfig,
    /// `[vary]` is empty.
    #[error("sweep spec: [vary] names no setting")]
    NothingVaried,
    /// A random variation without `samples`.
    #[error("sweep spec: a random variation needs samples = N (the number of draws)")]
    NoSamples,
    /// `samples` without a random variation.
    #[error("sweep spec: samples is set but no variation is random")]
    SamplesWithoutRandom,
    /// `report_trials` names a trial the schedule does not have.
    #[error("sweep spec: report_trials names trial {trial}, the schedule has {trials}")]
    ReportTrial {
        /// The trial named.
        trial: usize,
        /// Trials of the schedule.
        trials: usize,
    },
    /// The config of a run is not valid.
    #[error("sweep spec: run {index} ({values})")]
    Run {
        /// The run's index.
        index: usize,
        /// Its values, `name = value, ...`.
        values: String,
        /// Why its config is not valid.
        #[source]
        source: Box<ApplyError>,
    },
}

/// What is wrong with one `[vary]` entry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VaryProblem {
    /// `[]`.
    #[error("an empty grid")]
    EmptyGrid,
    /// Neither a list nor a table.
    #[error("expected a list of numbers or a table")]
    NotListOrTable,
    /// A range without `from`, `to` or `count`.
    #[error("a range needs from, to and count")]
    IncompleteRange,
    /// A range of fewer than two values with different ends.
    #[error("count must be >= 2 (or 1 with from = to)")]
    RangeCount,
    /// `uniform` that is no pair.
    #[error("uniform = [low, high]")]
    UniformForm,
    /// `uniform` with low >= high.
    #[error("uniform needs low < high")]
    UniformOrder,
    /// `normal` that is no pair.
    #[error("normal = [mean, std]")]
    NormalForm,
    /// `normal` without its bounds.
    #[error("normal needs min and max (the draws are bounded)")]
    NormalBounds,
    /// `normal` with std <= 0 or the mean outside its bounds.
    #[error("normal needs std > 0 and min <= mean <= max")]
    NormalValues,
    /// A table of no known form.
    #[error("expected [values], {{ from, to, count }}, {{ uniform }} or {{ normal, min, max }}")]
    UnknownForm,
    /// A key its form does not have.
    #[error("unknown key `{0}`")]
    UnknownKey(String),
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn numbers(v: &toml::Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(number).collect()
}

/// Parses one `[vary]` entry.
fn variation(name: &str, v: &toml::Value) -> Result<Variation, SpecError> {
    let bad = |problem| SpecError::Vary {
        name: name.to_string(),
        problem,
    };
    if let Some(values) = numbers(v) {
        if values.is_empty() {
            return Err(bad(VaryProblem::EmptyGrid));
        }
        return Ok(Variation::Grid(values));
    }
    let t = v
        .as_table()
        .ok_or_else(|| bad(VaryProblem::NotListOrTable))?;
    let get = |k: &str| t.get(k).and_then(number);
    let keys: Vec<&str> = t.keys().map(String::as_str).collect();
    let var = match keys.as_slice() {
        k if k.iter().any(|k| ["from", "to", "count"].contains(k)) => {
            let (from, to, count) = (
                get("from"),
                get("to"),
                t.get("count").and_then(|c| c.as_integer()),
            );
            let (Some(from), Some(to), Some(count)) = (from, to, count) else {
                return Err(bad(VaryProblem::IncompleteRange));
            };
            if count < 1 || (count == 1 && from != to) {
                return Err(bad(VaryProblem::RangeCount));
            }
            let n = count as usize;
            Variation::Grid(
                (0..n)
                    // The ends exactly as given.
                    .map(|k| match k {
                        0 => from,
                        k if k == n - 1 => to,
                        k => from + (to - from) * k as f64 / (n - 1) as f64,
                    })
                    .collect(),
            )
        }
        k if k.contains(&"uniform") => {
            let lh = t.get("uniform").and_then(numbers).filter(|v| v.len() == 2);
            let [low, high] = lh.as_deref().ok_or_else(|| bad(VaryProblem::UniformForm))? else {
                unreachable!("two values checked")
            };
            if low.partial_cmp(high) != Some(std::cmp::Ordering::Less) {
                return Err(bad(VaryProblem::UniformOrder));
            }
            Variation::Uniform {
                low: *low,
                high: *high,
            }
        }
        k if k.contains(&"normal") => {
            let ms = t.get("normal").and_then(numbers).filter(|v| v.len() == 2);
            let [mean, std] = ms.as_deref().ok_or_else(|| bad(VaryProblem::NormalForm))? else {
                unreachable!("two values checked")
            };
            let (min, max) = (get("min"), get("max"));
            let (Some(min), Some(max)) = (min, max) else {
                return Err(bad(VaryProblem::NormalBounds));
            };
            if !(*std > 0.0 && min < max && (min..=max).contains(mean)) {
                return Err(bad(VaryProblem::NormalValues));
            }
            Variation::Normal {
                mean: *mean,
                std: *std,
                min,
                max,
            }
        }
        _ => return Err(bad(VaryProblem::UnknownForm)),
    };
    let allowed: &[&str] = match &var {
        Variation::Grid(_) => &["from", "to", "count"],
        Variation::Uniform { .. } => &["uniform"],
        Variation::Normal { .. } => &["normal", "min", "max"],
    };
    if let Some(k) = keys.iter().find(|k| !allowed.contains(k)) {
        return Err(bad(VaryProblem::UnknownKey(k.to_string())));
    }
    Ok(var)
}

impl SweepSpec {
    /// Reads and checks a spec file; a relative `config` is taken relative to its folder.
    pub fn from_file(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut spec: SweepSpec = toml::from_str(&text).map_err(|e| SpecError::Parse {
            path: path.to_path_buf(),
            message: e.message().trim_end().to_string(),
        })?;
        if let Some(c) = &spec.config {
            spec.config = Some(path.parent().unwrap_or(Path::new(".")).join(c));
        }
        spec.variations()?;
        Ok(spec)
    }

    /// The varied settings, in the spec's order.
    pub fn variations(&self) -> Result<Vec<(String, Variation)>, SpecError> {
        if self.case.is_some() && self.config.is_some() {
            return Err(SpecError::CaseAndConfig);
        }
        if self.vary.is_empty() {
            return Err(SpecError::NothingVaried);
        }
        let vars: Vec<(String, Variation)> = self
            .vary
            .iter()
            .map(|(k, v)| variation(k, v).map(|var| (k.clone(), var)))
            .collect::<Result<_, _>>()?;
        let random = vars.iter().any(|(_, v)| v.is_random());
        if random && self.samples == 0 {
            return Err(SpecError::NoSamples);
        }
        if !random && self.samples > 0 {
            return Err(SpecError::SamplesWithoutRandom);
        }
        Ok(vars)
    }

    /// Every run: the product of the grids (the first setting varying slowest), each combined
    /// with `samples` random draws when there are random settings. A run's random values depend
    /// only on the seed and its index, never on threads or shards.
    pub fn runs(&self) -> Result<Vec<RunPoint>, SpecError> {
        let vars = self.variations()?;
        let grids: Vec<(usize, &Vec<f64>)> = vars
            .iter()
            .enumerate()
            .filter_map(|(k, (_, v))| match v {
                Variation::Grid(g) => Some((k, g)),
                _ => None,
            })
            .collect();
        let draws = self.samples.max(1);
        let combos: usize = grids.iter().map(|(_, g)| g.len()).product();
        let mut out = Vec::with_capacity(combos * draws);
        for combo in 0..combos {
            // Mixed-radix digits of `combo`, the last grid fastest.
            let mut rest = combo;
            let mut picks = vec![0usize; grids.len()];
            for (slot, (_, g)) in picks.iter_mut().zip(&grids).rev() {
                *slot = rest % g.len();
                rest /= g.len();
            }
            for _ in 0..draws {
                let index = out.len();
                let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
                rng.set_stream(index as u64);
                let values = vars
                    .iter()
                    .enumerate()
                    .map(|(k, (name, v))| {
                        let value = match v {
                            Variation::Grid(g) => {
                                let slot =
                                    grids.iter().position(|(gk, _)| *gk == k).expect("a grid");
                                g[picks[slot]]
                            }
                            Variation::Uniform { low, high } => rng.random_range(*low..*high),
                            Variation::Normal {
                                mean,
                                std,
                                min,
                                max,
                            } => {
                                let normal = Normal::new(*mean, *std).expect("std > 0 checked");
                                loop {
                                    let x = normal.sample(&mut rng);
                                    if (*min..=*max).contains(&x) {
                                        break x;
                                    }
                                }
                            }
                        };
                        (name.clone(), value)
                    })
                    .collect();
                out.push(RunPoint { index, values });
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> SweepSpec {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn grids_multiply_in_order() {
        let s = spec("case = 1\n[vary]\nT_c = [2.0, 3.0]\nx_region = { from = 5e-6, to = 20e-6, count = 4 }\n");
        let runs = s.runs().unwrap();
        assert_eq!(runs.len(), 8);
        assert_eq!(
            runs[0].values,
            vec![("T_c".into(), 2.0), ("x_region".into(), 5e-6)]
        );
        assert_eq!(runs[1].values[1].1, 10e-6);
        assert_eq!(runs[3].values[1].1, 20e-6);
        assert_eq!(runs[4].values[0].1, 3.0);
        assert!(runs.iter().enumerate().all(|(k, r)| r.index == k));
    }

    #[test]
    fn random_draws_are_seeded_bounded_and_per_run() {
        let s = spec(
            "case = 1\nsamples = 50\nseed = 7\n[vary]\nT_c = [2.0, 3.0]\n\"nominal.J\" = { uniform = [0.012, 0.018] }\nD = { normal = [0.1, 0.02], min = 0.08, max = 0.11 }\n",
        );
        let a = s.runs().unwrap();
        assert_eq!(a.len(), 100);
        assert_eq!(a, s.runs().unwrap(), "the same seed gives the same runs");
        for r in &a {
            let j = r.values[1].1;
            let d = r.values[2].1;
            assert!(
                (0.012..0.018).contains(&j) && (0.08..=0.11).contains(&d),
                "{r:?}"
            );
        }
        let mean: f64 = a.iter().map(|r| r.values[1].1).sum::<f64>() / 100.0;
        assert!((mean - 0.015).abs() < 0.001, "uniform mean {mean}");
        let mut other = s.clone();
        other.seed = 8;
        assert_ne!(other.runs().unwrap(), a);
    }

    #[test]
    fn bad_specs_say_why() {
        for (text, needle) in [
            ("case = 1\n[vary]\n", "names no setting"),
            ("case = 1\n[vary]\nT_c = []\n", "empty grid"),
            (
                "case = 1\n[vary]\nT_c = { from = 1.0, to = 2.0 }\n",
                "from, to and count",
            ),
            (
                "case = 1\n[vary]\nT_c = { uniform = [2.0, 1.0] }\nsamples = 3\n",
                "",
            ),
            (
                "case = 1\n[vary]\nT_c = { uniform = [1.0, 2.0] }\n",
                "needs samples",
            ),
            (
                "case = 1\nsamples = 4\n[vary]\nT_c = [1.0]\n",
                "no variation is random",
            ),
            (
                "case = 1\nconfig = \"x.toml\"\n[vary]\nT_c = [1.0]\n",
                "not both",
            ),
            (
                "case = 1\n[vary]\nT_c = { from = 1.0, to = 2.0, count = 3, step = 1 }\n",
                "unknown key `step`",
            ),
        ] {
            let r: Result<SweepSpec, _> = toml::from_str(text);
            let e = match r {
                Ok(s) => s.runs().unwrap_err().to_string(),
                Err(e) => e.to_string(),
            };
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}

//! `[plant.variables]`: which variables of the plant are the current the learner drives, the
//! position it tracks and the friction torque it reports, and how their declared units convert
//! to A, m and N m (through the model description's `UnitDefinitions`, or an explicit
//! `scale`). BallScrewStage's names are the defaults.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model_description::{Causality, Kind, ModelDescription};

/// A variable by name, or by name with the factor that takes its values to SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(
    untagged,
    expecting = "a variable name, or a table { name = \"...\", scale = ... }"
)]
pub enum VariableSpec {
    /// Just the name: the declared unit converts it.
    Name(String),
    /// The name with its own factor.
    Table(VariableTable),
}

/// `{ name = "...", scale = ... }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VariableTable {
    /// The variable's name.
    pub name: String,
    /// SI value = scale * FMU value; replaces the conversion of the declared unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
}

impl VariableSpec {
    /// The variable's name.
    pub fn name(&self) -> &str {
        match self {
            VariableSpec::Name(n) => n,
            VariableSpec::Table(t) => &t.name,
        }
    }

    fn scale(&self) -> Option<f64> {
        match self {
            VariableSpec::Name(_) => None,
            VariableSpec::Table(t) => t.scale,
        }
    }
}

/// The three variables a trial uses; a key left out is BallScrewStage's name.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct VariableMap {
    /// Real input the learner drives \[A\] (default `i`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current: Option<VariableSpec>,
    /// Real output it tracks \[m\] (default `x`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<VariableSpec>,
    /// Real output of the friction torque [N m], for Fig. 12(j)-(k) (default `T_f`, and
    /// optional: without it the trial CSVs leave the column empty).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<VariableSpec>,
    /// Real input set to the trial number - 1 before every trial (default `noise_stream`,
    /// BallScrewStage's choice of noise sequence, and optional), so that a plant restarted for
    /// every trial can still draw independent noise in each.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trial: Option<VariableSpec>,
}

/// What each of the three is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The current the learner drives \[A\].
    Current,
    /// The position it tracks \[m\].
    Position,
    /// The friction torque [N m].
    Friction,
    /// The trial-number input.
    Trial,
}

impl Quantity {
    /// Its key under `[plant.variables]`.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::Current => "current",
            Quantity::Position => "position",
            Quantity::Friction => "friction",
            Quantity::Trial => "trial",
        }
    }

    /// BallScrewStage's name for it.
    pub fn default_name(self) -> &'static str {
        match self {
            Quantity::Current => "i",
            Quantity::Position => "x",
            Quantity::Friction => "T_f",
            Quantity::Trial => "noise_stream",
        }
    }

    fn causality(self) -> Causality {
        match self {
            Quantity::Current | Quantity::Trial => Causality::Input,
            _ => Causality::Output,
        }
    }

    /// The SI unit and its base-unit exponents (kg, m, s, A, K, mol, cd, rad).
    fn si(self) -> (&'static str, &'static str, [i32; 8]) {
        match self {
            Quantity::Current => ("A", "a current", [0, 0, 0, 1, 0, 0, 0, 0]),
            Quantity::Position => ("m", "a length", [0, 1, 0, 0, 0, 0, 0, 0]),
            Quantity::Friction => ("N m", "a torque", [1, 2, -2, 0, 0, 0, 0, 0]),
            Quantity::Trial => ("1", "a number", [0; 8]),
        }
    }
}

/// One mapped variable: its value reference and `SI = factor * value + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The variable's name.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// SI value per plant value.
    pub factor: f64,
    /// SI value at plant value 0.
    pub offset: f64,
}

impl Channel {
    /// A plant value in SI units.
    pub fn to_si(&self, v: f64) -> f64 {
        self.factor * v + self.offset
    }

    /// An SI value in the plant's unit.
    pub fn from_si(&self, v: f64) -> f64 {
        (v - self.offset) / self.factor
    }
}

/// The variables of a plant as a trial uses them.
#[derive(Clone, Debug, PartialEq)]
pub struct Mapping {
    /// The current input \[A\].
    pub current: Channel,
    /// The position output \[m\].
    pub position: Channel,
    /// The friction-torque output [N m], when the plant has one.
    pub friction: Option<Channel>,
    /// The trial-number input, when the plant has one.
    pub trial: Option<Channel>,
}

/// Why `[plant.variables]` does not fit the plant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VariableError {
    /// The plant has neither a Real input nor a Real output.
    #[error(
        "the FMU has no Real input and no Real output: pilc drives a current input [A] and \
         tracks a position output [m]"
    )]
    NoRealInputOrOutput,
    /// One quantity's variable does not fit.
    #[error("[plant.variables] {key}: {problem}")]
    Channel {
        /// The key under `[plant.variables]`: `current`, `position`, `friction`, `trial`.
        key: &'static str,
        /// What is wrong with its variable.
        problem: Box<ChannelProblem>,
    },
}

/// What is wrong with the variable of one quantity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelProblem {
    /// The plant has no variable of that name.
    #[error("the FMU has no variable `{name}`{}; {listing}", if *default {
        format!(" (BallScrewStage's name, the default): name its {key} in [plant.variables] {key} = \"...\"")
    } else {
        String::new()
    })]
    Missing {
        /// The variable looked for.
        name: String,
        /// Whether it is the default name (nothing was given).
        default: bool,
        /// The quantity's key.
        key: &'static str,
        /// The variables it could be: `its Real inputs: ...`.
        listing: String,
    },
    /// Not a Real variable.
    #[error("`{name}` is {article} {kind} variable, not a Real")]
    NotReal {
        /// The variable.
        name: String,
        /// `a` or `an`.
        article: &'static str,
        /// Its type.
        kind: &'static str,
    },
    /// The wrong causality (an output where an input is needed, ...).
    #[error("`{name}` has causality {has}, not {wants}")]
    Causality {
        /// The variable.
        name: String,
        /// Its causality.
        has: &'static str,
        /// The causality the quantity needs.
        wants: &'static str,
    },
    /// `scale` is zero or not finite.
    #[error("scale must be a finite non-zero number, got {0}")]
    BadScale(f64),
    /// A unit the model description does not define, and no `scale`.
    #[error(
        "`{name}` is in `{unit}`, which the model description's UnitDefinitions does not \
         define: give its factor to {si}, {key} = {{ name = \"{name}\", scale = ... }}"
    )]
    UndefinedUnit {
        /// The variable.
        name: String,
        /// Its unit.
        unit: String,
        /// The SI unit of the quantity.
        si: &'static str,
        /// The quantity's key.
        key: &'static str,
    },
    /// A unit of another dimension than the quantity's.
    #[error(
        "`{name}` is in `{unit}` (base units {base}), not {what} ({si}): map the right \
         variable, or give its factor to {si} with {key} = {{ name = \"{name}\", scale = ... }}"
    )]
    WrongDimension {
        /// The variable.
        name: String,
        /// Its unit.
        unit: String,
        /// The unit's base units.
        base: String,
        /// The quantity in words (`a length`).
        what: &'static str,
        /// Its SI unit.
        si: &'static str,
        /// The quantity's key.
        key: &'static str,
    },
}

fn listing(md: &ModelDescription, causality: Causality) -> String {
    let names: Vec<String> = md
        .variables
        .iter()
        .filter(|v| v.causality == causality)
        .filter_map(|v| match &v.kind {
            Kind::Real { unit } => Some(match unit {
                Some(u) => format!("{} [{u}]", v.name),
                None => v.name.clone(),
            }),
            _ => None,
        })
        .collect();
    if names.is_empty() {
        format!("it has no Real {}", causality.name())
    } else {
        format!("its Real {}s: {}", causality.name(), names.join(", "))
    }
}

fn channel(
    md: &ModelDescription,
    q: Quantity,
    spec: Option<&VariableSpec>,
) -> Result<Option<Channel>, VariableError> {
    let key = q.key();
    let bad = |problem| VariableError::Channel {
        key,
        problem: Box::new(problem),
    };
    let name = spec.map_or(q.default_name(), |s| s.name());
    let Some(var) = md.variable(name) else {
        if spec.is_none() && matches!(q, Quantity::Friction | Quantity::Trial) {
            return Ok(None);
        }
        return Err(bad(ChannelProblem::Missing {
            name: name.to_string(),
            default: spec.is_none(),
            key,
            listing: listing(md, q.causality()),
        }));
    };
    let Kind::Real { unit } = &var.kind else {
        let kind = var.kind.name();
        return Err(bad(ChannelProblem::NotReal {
            name: name.to_string(),
            article: if matches!(kind, "Integer" | "Enumeration") {
                "an"
            } else {
                "a"
            },
            kind,
        }));
    };
    if var.causality != q.causality() {
        return Err(bad(ChannelProblem::Causality {
            name: name.to_string(),
            has: var.causality.name(),
            wants: q.causality().name(),
        }));
    }
    let (si, what, exponents) = q.si();
    let (factor, offset) = match (spec.and_then(VariableSpec::scale), unit) {
        (Some(scale), _) => {
            if !(scale.is_finite() && scale != 0.0) {
                return Err(bad(ChannelProblem::BadScale(scale)));
            }
            (scale, 0.0)
        }
        (None, None) => (1.0, 0.0),
        (None, Some(u)) => {
            let Some(base) = md.base_unit(u) else {
                return Err(bad(ChannelProblem::UndefinedUnit {
                    name: name.to_string(),
                    unit: u.clone(),
                    si,
                    key,
                }));
            };
            if base.exponents != exponents {
                return Err(bad(ChannelProblem::WrongDimension {
                    name: name.to_string(),
                    unit: u.clone(),
                    base: base.describe(),
                    what,
                    si,
                    key,
                }));
            }
            (base.factor, base.offset)
        }
    };
    Ok(Some(Channel {
        name: name.to_string(),
        value_reference: var.value_reference,
        factor,
        offset,
    }))
}

/// Checks the variables of `map` against `md` and returns how to read and write them.
pub fn resolve(md: &ModelDescription, map: &VariableMap) -> Result<Mapping, VariableError> {
    let real = |c: Causality| {
        md.variables
            .iter()
            .any(|v| v.causality == c && matches!(v.kind, Kind::Real { .. }))
    };
    if !real(Causality::Input) && !real(Causality::Output) {
        return Err(VariableError::NoRealInputOrOutput);
    }
    let current = channel(md, Quantity::Current, map.current.as_ref())?.expect("required");
    let position = channel(md, Quantity::Position, map.position.as_ref())?.expect("required");
    let friction = channel(md, Quantity::Friction, map.friction.as_ref())?;
    let trial = channel(md, Quantity::Trial, map.trial.as_ref())?;
    Ok(Mapping {
        current,
        position,
        friction,
        trial,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md(vars: &str, units: &str) -> ModelDescription {
        ModelDescription::parse(&format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="T" guid="g">
<UnitDefinitions>{units}</UnitDefinitions><ModelVariables>{vars}</ModelVariables>
</fmiModelDescription>"#
        ))
        .unwrap()
    }

    const AXIS: &str = r#"
<ScalarVariable name="drive.iq" valueReference="0" causality="input"><Real unit="mA"/></ScalarVariable>
<ScalarVariable name="table.position" valueReference="1" causality="output"><Real unit="mm"/></ScalarVariable>
<ScalarVariable name="angle" valueReference="2" causality="output"><Real unit="rad"/></ScalarVariable>
<ScalarVariable name="count" valueReference="0" causality="output"><Integer/></ScalarVariable>
<ScalarVariable name="k" valueReference="3" causality="parameter"><Real unit="um"/></ScalarVariable>"#;
    const UNITS: &str = r#"<Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
<Unit name="mA"><BaseUnit A="1" factor="0.001"/></Unit><Unit name="rad"><BaseUnit rad="1"/></Unit>"#;

    fn map(current: &str, position: &str) -> VariableMap {
        VariableMap {
            current: Some(VariableSpec::Name(current.into())),
            position: Some(VariableSpec::Name(position.into())),
            friction: None,
            trial: None,
        }
    }

    #[test]
    fn converts_declared_units_to_si() {
        let m = resolve(&md(AXIS, UNITS), &map("drive.iq", "table.position")).unwrap();
        assert_eq!(m.position.to_si(5.0), 5e-3);
        assert_eq!(m.current.from_si(2.0), 2000.0);
        assert!(m.friction.is_none(), "the default T_f is optional");
    }

    #[test]
    fn an_explicit_scale_overrides_the_unit() {
        let mut v = map("drive.iq", "angle");
        v.position = Some(VariableSpec::Table(VariableTable {
            name: "angle".into(),
            scale: Some(1.91e-3),
        }));
        let m = resolve(&md(AXIS, UNITS), &v).unwrap();
        assert_eq!(m.position.to_si(1.0), 1.91e-3);
    }

    #[test]
    fn each_mistake_is_one_error_naming_it() {
        let d = md(AXIS, UNITS);
        let err = |v: VariableMap| resolve(&d, &v).unwrap_err().to_string();
        let e = err(map("drive.iq", "angle"));
        assert!(
            e.contains("`angle` is in `rad` (base units rad), not a length"),
            "{e}"
        );
        let e = err(map("drive.iq", "count"));
        assert!(
            e.contains("`count` is an Integer variable, not a Real"),
            "{e}"
        );
        let e = err(map("table.position", "table.position"));
        assert!(e.contains("has causality output, not input"), "{e}");
        let e = err(map("drive.iq", "nope"));
        assert!(
            e.contains("no variable `nope`") && e.contains("table.position [mm]"),
            "{e}"
        );
        let e = err(VariableMap::default());
        assert!(
            e.contains("no variable `i` (BallScrewStage's name, the default)"),
            "{e}"
        );
        let e = err(map("drive.iq", "k"));
        assert!(e.contains("causality parameter, not output"), "{e}");
        let mut v = map("drive.iq", "table.position");
        v.friction = Some(VariableSpec::Name("T_f".into()));
        assert!(err(v).contains("friction: the FMU has no variable `T_f`"));
        let undefined = md(AXIS, "");
        let e = resolve(&undefined, &map("drive.iq", "angle"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`rad`, which the model description's UnitDefinitions does not define"),
            "{e}"
        );
    }

    #[test]
    fn no_real_input_or_output_at_all() {
        let d = md(
            r#"<ScalarVariable name="n" valueReference="0" causality="output"><Integer/></ScalarVariable>"#,
            "",
        );
        let e = resolve(&d, &VariableMap::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("the FMU has no Real input and no Real output"),
            "{e}"
        );
    }
}

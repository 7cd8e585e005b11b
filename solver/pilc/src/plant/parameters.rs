//! `[plant.parameters]`: any Real, Integer, Boolean or Enumeration variable of the plant set by
//! name before it is initialised, typed and checked against its model description first (an
//! enumeration by item name). `[plant] J = ...` and the other keys of BallScrewStage arrive
//! here too, under the FMU's names.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model_description::{Causality, Kind, ModelDescription};

/// A value as the config writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(
    untagged,
    expecting = "a number, true or false, or the name of an enumeration item"
)]
pub enum ParamValue {
    /// `true` or `false`.
    Boolean(bool),
    /// A whole number.
    Integer(i64),
    /// A number with a fraction or an exponent.
    Real(f64),
    /// An enumeration item's name.
    Name(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Boolean(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Real(r) => write!(f, "{r}"),
            ParamValue::Name(n) => write!(f, "\"{n}\""),
        }
    }
}

/// One parameter the config sets: the table it is under, the variable name and the value.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Where the config sets it: `[plant]`, `[plant.parameters]`, `[plant.fmu_parameters]` or
    /// `[plant] preset`.
    pub table: &'static str,
    /// The plant's variable name.
    pub name: String,
    /// The value as the config writes it.
    pub value: ParamValue,
}

/// Why an [`Entry`] cannot be written to the plant: `{table} {name}: {problem}`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{table} {name}: {problem}")]
pub struct ParameterError {
    /// The entry's table.
    pub table: &'static str,
    /// The entry's variable name.
    pub name: String,
    /// What is wrong with it.
    pub problem: Box<ParameterProblem>,
}

/// What is wrong with a parameter the config sets, said of its variable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterProblem {
    /// The plant has no variable of that name; `owner` names the plant (`the FMU`).
    #[error("{owner} has no such variable")]
    NoSuchVariable {
        /// The model description's owner, e.g. `the FMU`.
        owner: &'static str,
    },
    /// Neither a parameter nor an input.
    #[error("`{name}` has causality {causality}: only parameters and inputs can be set")]
    NotSettable {
        /// The variable.
        name: String,
        /// Its causality.
        causality: &'static str,
    },
    /// A constant.
    #[error("`{0}` is a constant")]
    Constant(String),
    /// A value of the wrong type for the variable.
    #[error("{value} is not {want} (`{name}` is {article} {kind})")]
    WrongType {
        /// The value as written.
        value: ParamValue,
        /// What it should be, e.g. `an integer`.
        want: &'static str,
        /// The variable.
        name: String,
        /// `a` or `an`.
        article: &'static str,
        /// The variable's type.
        kind: &'static str,
    },
    /// An Enumeration item that does not exist.
    #[error("`{name}` has no item {value}; its items: {items}")]
    NoSuchItem {
        /// The variable.
        name: String,
        /// The value as written.
        value: ParamValue,
        /// Its items, `name (value), ...`.
        items: String,
    },
    /// A String variable.
    #[error("`{0}` is a String, which pilc does not set")]
    StringVariable(String),
    /// A variable of a type pilc does not set (FMI 3.0's Float32, UInt8, ..., arrays).
    #[error("`{name}` is {kind}, which pilc does not set (it sets Float64, Int32, Boolean and Enumeration scalars)")]
    OtherType {
        /// The variable.
        name: String,
        /// Its type, e.g. `Float32` or `an array`.
        kind: &'static str,
    },
    /// The variable is the current input the learner drives.
    #[error("`{0}` is the current the learner drives")]
    DrivenCurrent(String),
}

/// A value typed for its FMI setter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Typed {
    /// For fmi2SetReal.
    Real(f64),
    /// For fmi2SetInteger (an Enumeration too).
    Integer(i32),
    /// For fmi2SetBoolean.
    Boolean(bool),
}

/// A parameter ready to be written: (name, value reference, value).
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The variable.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// The value.
    pub value: Typed,
}

fn integer(v: &ParamValue) -> Option<i32> {
    match *v {
        ParamValue::Integer(i) => i32::try_from(i).ok(),
        ParamValue::Real(r) if r.fract() == 0.0 && r.abs() <= f64::from(i32::MAX) => Some(r as i32),
        _ => None,
    }
}

fn item_names(items: &[(String, i32)]) -> String {
    items
        .iter()
        .map(|(n, v)| format!("{n} ({v})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The value of item `name` of an Enumeration variable that shares the value reference of the
/// Integer variable `vr` (an Integer with an Enumeration alias).
fn alias_item(md: &ModelDescription, vr: u32, name: &str) -> Option<i32> {
    md.variables.iter().find_map(|v| match &v.kind {
        Kind::Enumeration { items } if v.value_reference == vr => items
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, value)| *value),
        _ => None,
    })
}

fn typed(
    md: &ModelDescription,
    name: &str,
    value: &ParamValue,
) -> Result<Setting, ParameterProblem> {
    let var = md
        .variable(name)
        .ok_or(ParameterProblem::NoSuchVariable { owner: md.owner })?;
    if !matches!(var.causality, Causality::Parameter | Causality::Input) {
        return Err(ParameterProblem::NotSettable {
            name: name.to_string(),
            causality: var.causality.name(),
        });
    }
    if var.variability == "constant" {
        return Err(ParameterProblem::Constant(name.to_string()));
    }
    let wrong = |want: &'static str| ParameterProblem::WrongType {
        value: value.clone(),
        want,
        name: name.to_string(),
        article: if matches!(var.kind, Kind::Integer | Kind::Enumeration { .. }) {
            "an"
        } else {
            "a"
        },
        kind: var.kind.name(),
    };
    let value = match (&var.kind, value) {
        (Kind::Real { .. }, ParamValue::Real(r)) if r.is_finite() => Typed::Real(*r),
        (Kind::Real { .. }, ParamValue::Integer(i)) => Typed::Real(*i as f64),
        (Kind::Real { .. }, _) => return Err(wrong("a finite number")),
        (Kind::Integer, ParamValue::Name(item)) => Typed::Integer(
            alias_item(md, var.value_reference, item)
                .ok_or_else(|| wrong("an integer, nor an item of an enumeration alias"))?,
        ),
        (Kind::Integer, v) => Typed::Integer(integer(v).ok_or_else(|| wrong("an integer"))?),
        (Kind::Boolean, ParamValue::Boolean(b)) => Typed::Boolean(*b),
        (Kind::Boolean, _) => return Err(wrong("true or false")),
        (Kind::Enumeration { items }, v) => {
            let found = match v {
                ParamValue::Name(n) => items.iter().find(|(item, _)| item == n),
                v => {
                    let i = integer(v).ok_or_else(|| wrong("an integer or an item's name"))?;
                    items.iter().find(|(_, value)| *value == i)
                }
            };
            match found {
                Some((_, value)) => Typed::Integer(*value),
                None => {
                    return Err(ParameterProblem::NoSuchItem {
                        name: name.to_string(),
                        value: v.clone(),
                        items: item_names(items),
                    })
                }
            }
        }
        (Kind::String, _) => return Err(ParameterProblem::StringVariable(name.to_string())),
        (Kind::Other(kind), _) => {
            return Err(ParameterProblem::OtherType {
                name: name.to_string(),
                kind,
            })
        }
    };
    Ok(Setting {
        name: name.to_string(),
        value_reference: var.value_reference,
        value,
    })
}

/// Types every entry by its variable in `md`; the first problem is the error, prefixed with
/// the table and the name (`[plant.parameters] steps: ...`). `reserved` is the value reference
/// of the current the learner drives, which no parameter may set.
pub fn resolve(
    md: &ModelDescription,
    entries: &[Entry],
    reserved: Option<(&str, u32)>,
) -> Result<Vec<Setting>, ParameterError> {
    entries
        .iter()
        .map(|e| {
            let s = typed(md, &e.name, &e.value);
            let s = s.and_then(|s| match reserved {
                Some((current, vr))
                    if matches!(s.value, Typed::Real(_)) && s.value_reference == vr =>
                {
                    Err(ParameterProblem::DrivenCurrent(current.to_string()))
                }
                _ => Ok(s),
            });
            s.map_err(|problem| ParameterError {
                table: e.table,
                name: e.name.clone(),
                problem: Box::new(problem),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="T" guid="g">
<TypeDefinitions><SimpleType name="Law"><Enumeration><Item name="tanh" value="1"/><Item name="exponential" value="2"/></Enumeration></SimpleType></TypeDefinitions>
<ModelVariables>
<ScalarVariable name="inertia" valueReference="4" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
<ScalarVariable name="law" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Law" start="1"/></ScalarVariable>
<ScalarVariable name="on" valueReference="0" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
<ScalarVariable name="steps" valueReference="1" causality="parameter" variability="fixed"><Integer start="3"/></ScalarVariable>
<ScalarVariable name="mode" valueReference="7" causality="parameter" variability="fixed"><Integer start="1"/></ScalarVariable>
<ScalarVariable name="mode_name" valueReference="7" causality="calculatedParameter" variability="fixed"><Enumeration declaredType="Law"/></ScalarVariable>
<ScalarVariable name="pos" valueReference="5" causality="output"><Real/></ScalarVariable>
</ModelVariables></fmiModelDescription>"#;

    fn one(name: &str, v: ParamValue) -> Result<Typed, String> {
        // The message, as the user reads it.
        let md = ModelDescription::parse(XML).unwrap();
        let e = Entry {
            table: "[plant.parameters]",
            name: name.into(),
            value: v,
        };
        resolve(&md, &[e], None)
            .map(|s| s[0].value)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn every_type_by_its_declaration() {
        assert_eq!(one("inertia", ParamValue::Real(0.5)), Ok(Typed::Real(0.5)));
        assert_eq!(one("inertia", ParamValue::Integer(2)), Ok(Typed::Real(2.0)));
        assert_eq!(one("steps", ParamValue::Integer(4)), Ok(Typed::Integer(4)));
        assert_eq!(one("steps", ParamValue::Real(4.0)), Ok(Typed::Integer(4)));
        assert_eq!(
            one("on", ParamValue::Boolean(false)),
            Ok(Typed::Boolean(false))
        );
        assert_eq!(
            one("law", ParamValue::Name("exponential".into())),
            Ok(Typed::Integer(2))
        );
        assert_eq!(one("law", ParamValue::Integer(1)), Ok(Typed::Integer(1)));
        // An Integer with an Enumeration alias on its value reference takes the item's name.
        assert_eq!(
            one("mode", ParamValue::Name("exponential".into())),
            Ok(Typed::Integer(2))
        );
    }

    #[test]
    fn each_mistake_names_the_parameter() {
        let e = one("nope", ParamValue::Real(1.0)).unwrap_err();
        assert_eq!(e, "[plant.parameters] nope: the FMU has no such variable");
        let e = one("steps", ParamValue::Real(2.5)).unwrap_err();
        assert!(
            e.contains("steps: 2.5 is not an integer (`steps` is an Integer)"),
            "{e}"
        );
        let e = one("law", ParamValue::Name("dahl".into())).unwrap_err();
        assert!(
            e.contains("`law` has no item \"dahl\"; its items: tanh (1), exponential (2)"),
            "{e}"
        );
        let e = one("on", ParamValue::Integer(1)).unwrap_err();
        assert!(e.contains("1 is not true or false"), "{e}");
        let e = one("inertia", ParamValue::Name("big".into())).unwrap_err();
        assert!(
            e.contains("\"big\" is not a finite number (`inertia` is a Real)"),
            "{e}"
        );
        let e = one("pos", ParamValue::Real(1.0)).unwrap_err();
        assert!(e.contains("causality output"), "{e}");
        let e = one("steps", ParamValue::Integer(1 << 40)).unwrap_err();
        assert!(e.contains("is not an integer"), "{e}");
    }
}

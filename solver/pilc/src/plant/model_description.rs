//! What pilc needs from an FMU's `modelDescription.xml` that the `fmi` crate's schema does not
//! keep (it drops a Real's `unit`, the enumeration items and the unit factors): each
//! variable's type, causality and unit, `UnitDefinitions` (base units, factor, offset), the
//! items of each enumeration type, and the co-simulation capabilities, from FMI 2.0's
//! `ScalarVariable`s or FMI 3.0's typed variable elements (`fmi3`); and what the FMU is, from
//! the root (`head`). Read with quick-xml's serde support; everything else in the file is
//! ignored.

mod fmi3;
mod head;

use std::collections::BTreeMap;

use serde::Deserialize;

use super::flat::Flat;
pub use head::{CoSimulation, FmiVersion, Head};

/// Exponents of the SI base units, in the order of FMI 2.0's `BaseUnit` attributes.
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit as FMI 2.0 defines it: `value_in_base_units = factor * value + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    /// Exponents of [`BASE_UNITS`], in their order.
    pub exponents: [i32; 8],
    /// Multiplies a value to give it in base units.
    pub factor: f64,
    /// Added after the factor (a temperature in degrees Celsius, say).
    pub offset: f64,
}

impl BaseUnit {
    /// `m^1` and so on: the base units with non-zero exponents, e.g. `kg m2 s-2`, or `1`.
    pub fn describe(&self) -> String {
        let parts: Vec<String> = BASE_UNITS
            .iter()
            .zip(self.exponents)
            .filter(|(_, e)| *e != 0)
            .map(|(u, e)| {
                if e == 1 {
                    u.to_string()
                } else {
                    format!("{u}{e}")
                }
            })
            .collect();
        if parts.is_empty() {
            "1".into()
        } else {
            parts.join(" ")
        }
    }
}

/// A variable's `causality` (FMI 2.0; FMI 3.0's structural parameters count as parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer between steps.
    Input,
    /// Computed by the FMU, read by the importer.
    Output,
    /// Set before initialisation, constant during the simulation.
    Parameter,
    /// Computed from parameters during initialisation.
    CalculatedParameter,
    /// Internal to the FMU (FMI's default).
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    /// The attribute's spelling, e.g. `calculatedParameter`.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// A variable's type, with what pilc uses of it.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// `unit`: its own, or that of its declared type.
    Real {
        /// The unit name, when one is declared.
        unit: Option<String>,
    },
    /// A 32-bit integer.
    Integer,
    /// True or false.
    Boolean,
    /// Text (pilc sets none).
    String,
    /// The items (name, value) of its declared type.
    Enumeration {
        /// Each item's name and value, in declaration order.
        items: Vec<(String, i32)>,
    },
    /// A type pilc neither sets nor reads (FMI 3.0: `Float32`, `UInt8`, ..., or `an array`).
    Other(&'static str),
}

impl Kind {
    /// The element's name, e.g. `Real`.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Real { .. } => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
            Kind::Enumeration { .. } => "Enumeration",
            Kind::Other(name) => name,
        }
    }
}

/// One variable (FMI 2.0: a `ScalarVariable`).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its `valueReference`.
    pub value_reference: u32,
    /// Its causality.
    pub causality: Causality,
    /// `constant`, `fixed`, `tunable`, `discrete` or `continuous` (FMI's default: continuous).
    pub variability: String,
    /// Its type.
    pub kind: Kind,
}

/// The model description as pilc reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    /// Who has these variables, for messages: "the FMU" or "the embedded model".
    pub owner: &'static str,
    /// Every variable, in file order.
    pub variables: Vec<Variable>,
    /// Unit name -> its base units.
    pub units: BTreeMap<String, BaseUnit>,
    /// `canGetAndSetFMUstate` (FMI 3.0: `canGetAndSetFMUState`) of its co-simulation
    /// capabilities.
    pub can_get_and_set_fmu_state: bool,
    /// `DefaultExperiment stepSize`, when given.
    pub default_step: Option<f64>,
}

// The XML, as serde sees it (attributes are `@name`).
#[derive(Deserialize)]
struct XmlRoot {
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<XmlCoSimulation>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: Option<XmlUnits>,
    #[serde(rename = "TypeDefinitions")]
    type_definitions: Option<XmlTypes>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<XmlDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<XmlVariables>,
}

#[derive(Deserialize)]
struct XmlCoSimulation {
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: Option<bool>,
}

#[derive(Deserialize)]
struct XmlDefaultExperiment {
    #[serde(rename = "@stepSize")]
    step_size: Option<f64>,
}

#[derive(Deserialize)]
struct XmlUnits {
    #[serde(rename = "Unit", default)]
    units: Vec<XmlUnit>,
}

#[derive(Deserialize)]
struct XmlUnit {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "BaseUnit")]
    base_unit: Option<XmlBaseUnit>,
}

#[derive(Deserialize, Default)]
struct XmlBaseUnit {
    #[serde(rename = "@kg")]
    kg: Option<i32>,
    #[serde(rename = "@m")]
    m: Option<i32>,
    #[serde(rename = "@s")]
    s: Option<i32>,
    #[serde(rename = "@A")]
    a: Option<i32>,
    #[serde(rename = "@K")]
    k: Option<i32>,
    #[serde(rename = "@mol")]
    mol: Option<i32>,
    #[serde(rename = "@cd")]
    cd: Option<i32>,
    #[serde(rename = "@rad")]
    rad: Option<i32>,
    #[serde(rename = "@factor")]
    factor: Option<f64>,
    #[serde(rename = "@offset")]
    offset: Option<f64>,
}

#[derive(Deserialize)]
struct XmlTypes {
    #[serde(rename = "SimpleType", default)]
    types: Vec<XmlSimpleType>,
}

#[derive(Deserialize)]
struct XmlSimpleType {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "Real")]
    real: Option<XmlReal>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<XmlEnumeration>,
}

#[derive(Deserialize)]
struct XmlEnumeration {
    #[serde(rename = "Item", default)]
    items: Vec<XmlItem>,
}

#[derive(Deserialize)]
struct XmlItem {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i32,
}

#[derive(Deserialize)]
struct XmlVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<XmlVariable>,
}

#[derive(Deserialize)]
struct XmlVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "Real")]
    real: Option<XmlReal>,
    #[serde(rename = "Integer")]
    integer: Option<XmlTyped>,
    #[serde(rename = "Boolean")]
    boolean: Option<XmlTyped>,
    #[serde(rename = "String")]
    string: Option<XmlTyped>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<XmlTyped>,
}

#[derive(Deserialize)]
struct XmlReal {
    /// The unit name, when one is declared.
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
}

#[derive(Deserialize)]
struct XmlTyped {
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
}

impl From<XmlBaseUnit> for BaseUnit {
    fn from(b: XmlBaseUnit) -> Self {
        let e = [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad].map(|v| v.unwrap_or(0));
        BaseUnit {
            exponents: e,
            factor: b.factor.unwrap_or(1.0),
            offset: b.offset.unwrap_or(0.0),
        }
    }
}

/// Why a text is no `modelDescription.xml` pilc can use.
#[derive(Debug, thiserror::Error)]
pub enum ModelDescriptionError {
    /// The text is no XML of a model description (its parser's message, once).
    #[error(transparent)]
    Xml(Flat<quick_xml::DeError>),
    /// The root has no `fmiVersion`.
    #[error("its root element has no fmiVersion attribute")]
    NoVersion,
    /// An `fmiVersion` pilc does not know.
    #[error("fmiVersion \"{0}\" is none of 1.0, 2.0 and 3.0")]
    UnknownVersion(String),
    /// A variable declares none of Real, Integer, Boolean, String or Enumeration.
    #[error("variable {0} has no type element")]
    Untyped(String),
}

/// A `causality` attribute (FMI's default: local).
fn causality(attribute: Option<&str>) -> Causality {
    match attribute.unwrap_or("local") {
        "input" => Causality::Input,
        "output" => Causality::Output,
        "parameter" | "structuralParameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "independent" => Causality::Independent,
        _ => Causality::Local,
    }
}

fn xml<'de, T: Deserialize<'de>>(text: &'de str) -> Result<T, ModelDescriptionError> {
    quick_xml::de::from_str(text).map_err(|e| ModelDescriptionError::Xml(Flat(e)))
}

fn units(u: Option<XmlUnits>) -> BTreeMap<String, BaseUnit> {
    u.map(|u| u.units)
        .unwrap_or_default()
        .into_iter()
        .map(|u| (u.name, u.base_unit.unwrap_or_default().into()))
        .collect()
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml` of FMI 2.0 or 3.0 (by its `fmiVersion`).
    pub fn parse(text: &str) -> Result<Self, ModelDescriptionError> {
        if Head::parse(text)?.version == FmiVersion::V3 {
            let mut root: fmi3::XmlRoot3 = xml(text)?;
            return Ok(Self {
                owner: "the FMU",
                variables: root.variables(),
                units: units(root.unit_definitions),
                can_get_and_set_fmu_state: root
                    .co_simulation
                    .and_then(|c| c.can_get_and_set_fmu_state)
                    .unwrap_or(false),
                default_step: root.default_experiment.and_then(|d| d.step_size),
            });
        }
        let root: XmlRoot = xml(text)?;
        let units = units(root.unit_definitions);
        let mut type_units = BTreeMap::new();
        let mut enums = BTreeMap::new();
        for t in root.type_definitions.map(|t| t.types).unwrap_or_default() {
            if let Some(r) = t.real {
                type_units.insert(t.name.clone(), r.unit);
            }
            if let Some(e) = t.enumeration {
                enums.insert(
                    t.name,
                    e.items
                        .into_iter()
                        .map(|i| (i.name, i.value))
                        .collect::<Vec<_>>(),
                );
            }
        }
        let mut variables = Vec::new();
        for v in root
            .model_variables
            .map(|m| m.variables)
            .unwrap_or_default()
        {
            let causality = causality(v.causality.as_deref());
            let declared = |t: Option<String>| t.unwrap_or_default();
            let kind = if let Some(r) = v.real {
                let unit = r.unit.or_else(|| {
                    r.declared_type
                        .as_ref()
                        .and_then(|t| type_units.get(t).cloned().flatten())
                });
                Kind::Real { unit }
            } else if v.integer.is_some() {
                Kind::Integer
            } else if v.boolean.is_some() {
                Kind::Boolean
            } else if v.string.is_some() {
                Kind::String
            } else if let Some(e) = v.enumeration {
                let items = enums
                    .get(&declared(e.declared_type))
                    .cloned()
                    .unwrap_or_default();
                Kind::Enumeration { items }
            } else {
                return Err(ModelDescriptionError::Untyped(v.name));
            };
            variables.push(Variable {
                name: v.name,
                value_reference: v.value_reference,
                causality,
                variability: v.variability.unwrap_or_else(|| "continuous".into()),
                kind,
            });
        }
        Ok(Self {
            owner: "the FMU",
            variables,
            units,
            can_get_and_set_fmu_state: root
                .co_simulation
                .and_then(|c| c.can_get_and_set_fmu_state)
                .unwrap_or(false),
            default_step: root.default_experiment.and_then(|d| d.step_size),
        })
    }

    /// The unit of each parameter that declares one, by the parameter's name.
    pub fn parameter_units(&self) -> BTreeMap<String, String> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .filter_map(|v| match &v.kind {
                Kind::Real { unit: Some(u) } if u != "1" => Some((v.name.clone(), u.clone())),
                _ => None,
            })
            .collect()
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The base units of a unit name: from `UnitDefinitions`, else (for an FMU that leaves
    /// them out) the SI names pilc knows, else None.
    pub fn base_unit(&self, unit: &str) -> Option<BaseUnit> {
        if let Some(b) = self.units.get(unit) {
            return Some(*b);
        }
        let (m, a, kg, s) = (1, 3, 0, 2);
        let unit_of = |index: &[(usize, i32)], factor: f64| {
            let mut exponents = [0; 8];
            for &(i, e) in index {
                exponents[i] = e;
            }
            Some(BaseUnit {
                exponents,
                factor,
                offset: 0.0,
            })
        };
        match unit {
            "m" => unit_of(&[(m, 1)], 1.0),
            "mm" => unit_of(&[(m, 1)], 1e-3),
            "um" => unit_of(&[(m, 1)], 1e-6),
            "nm" => unit_of(&[(m, 1)], 1e-9),
            "A" => unit_of(&[(a, 1)], 1.0),
            "mA" => unit_of(&[(a, 1)], 1e-3),
            "N.m" | "N m" | "Nm" => unit_of(&[(kg, 1), (m, 2), (s, -2)], 1.0),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="T" guid="{x}">
  <CoSimulation modelIdentifier="T" canGetAndSetFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Law"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType>
    <SimpleType name="Pos"><Real unit="mm"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment stopTime="1" stepSize="0.0005"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real unit="A" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real declaredType="Pos"/></ScalarVariable>
    <ScalarVariable name="law" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Law" start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="0" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="1" causality="parameter" variability="fixed"><Integer start="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    #[test]
    fn reads_types_units_items_and_capabilities() {
        let md = ModelDescription::parse(XML).unwrap();
        assert!(md.can_get_and_set_fmu_state);
        assert_eq!(md.default_step, Some(5e-4));
        let y = md.variable("y").unwrap();
        assert_eq!(y.causality, Causality::Output);
        assert_eq!(
            y.kind,
            Kind::Real {
                unit: Some("mm".into())
            },
            "unit of the declared type"
        );
        let mm = md.base_unit("mm").unwrap();
        assert_eq!(mm.factor, 1e-3);
        assert_eq!(mm.describe(), "m");
        assert_eq!(md.base_unit("degC").unwrap().offset, 273.15);
        assert_eq!(md.base_unit("rad").unwrap().describe(), "rad");
        assert_eq!(
            md.variable("law").unwrap().kind,
            Kind::Enumeration {
                items: vec![("a".into(), 1), ("b".into(), 2)]
            }
        );
        assert_eq!(md.variable("on").unwrap().kind, Kind::Boolean);
        assert_eq!(md.variable("n").unwrap().kind, Kind::Integer);
        assert_eq!(md.variable("u").unwrap().variability, "continuous");
        // Known SI names without UnitDefinitions.
        assert_eq!(md.base_unit("A").unwrap().describe(), "A");
        assert!(md.base_unit("furlong").is_none());
    }
}

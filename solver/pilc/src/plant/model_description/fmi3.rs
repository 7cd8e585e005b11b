//! The variables of an FMI 3.0 model description: one element per variable, named by its type
//! (`Float64`, `Int32`, `Enumeration`, ...), and one per declared type (`Float64Type`,
//! `EnumerationType`, ...). pilc drives scalar Float64 variables and sets scalar Int32,
//! Boolean and Enumeration ones; every other type (and every array) is [`Kind::Other`].

use std::collections::BTreeMap;

use serde::de::IgnoredAny;
use serde::Deserialize;

use super::{causality, Kind, Variable, XmlDefaultExperiment, XmlItem, XmlUnits};

#[derive(Deserialize)]
pub(super) struct XmlRoot3 {
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<XmlCoSimulation3>,
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: Option<XmlUnits>,
    #[serde(rename = "TypeDefinitions")]
    type_definitions: Option<XmlTypes3>,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<XmlDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<XmlVariables3>,
}

#[derive(Deserialize)]
pub(super) struct XmlCoSimulation3 {
    /// FMI 3.0 spells it with a capital S.
    #[serde(rename = "@canGetAndSetFMUState")]
    pub can_get_and_set_fmu_state: Option<bool>,
}

#[derive(Deserialize)]
struct XmlTypes3 {
    #[serde(rename = "$value", default)]
    types: Vec<XmlType3>,
}

/// A declared type: its name, a Float's unit, an Enumeration's items.
#[derive(Deserialize)]
struct XmlTypeBody {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "Item", default)]
    items: Vec<XmlItem>,
}

#[derive(Deserialize)]
#[allow(clippy::enum_variant_names, reason = "FMI 3.0's element names")]
enum XmlType3 {
    Float32Type(XmlTypeBody),
    Float64Type(XmlTypeBody),
    Int8Type(XmlTypeBody),
    UInt8Type(XmlTypeBody),
    Int16Type(XmlTypeBody),
    UInt16Type(XmlTypeBody),
    Int32Type(XmlTypeBody),
    UInt32Type(XmlTypeBody),
    Int64Type(XmlTypeBody),
    UInt64Type(XmlTypeBody),
    BooleanType(XmlTypeBody),
    StringType(XmlTypeBody),
    BinaryType(XmlTypeBody),
    EnumerationType(XmlTypeBody),
    ClockType(XmlTypeBody),
}

#[derive(Deserialize)]
struct XmlVariables3 {
    #[serde(rename = "$value", default)]
    variables: Vec<XmlVariable3>,
}

/// One variable element, whatever its type.
#[derive(Deserialize)]
struct XmlBody {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
    /// An array's dimensions (none for a scalar).
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<IgnoredAny>,
}

#[derive(Deserialize)]
enum XmlVariable3 {
    Float32(XmlBody),
    Float64(XmlBody),
    Int8(XmlBody),
    UInt8(XmlBody),
    Int16(XmlBody),
    UInt16(XmlBody),
    Int32(XmlBody),
    UInt32(XmlBody),
    Int64(XmlBody),
    UInt64(XmlBody),
    Boolean(XmlBody),
    String(XmlBody),
    Binary(XmlBody),
    Enumeration(XmlBody),
    Clock(XmlBody),
}

impl XmlVariable3 {
    fn split(self) -> (&'static str, XmlBody) {
        use XmlVariable3::*;
        match self {
            Float32(b) => ("Float32", b),
            Float64(b) => ("Float64", b),
            Int8(b) => ("Int8", b),
            UInt8(b) => ("UInt8", b),
            Int16(b) => ("Int16", b),
            UInt16(b) => ("UInt16", b),
            Int32(b) => ("Int32", b),
            UInt32(b) => ("UInt32", b),
            Int64(b) => ("Int64", b),
            UInt64(b) => ("UInt64", b),
            Boolean(b) => ("Boolean", b),
            String(b) => ("String", b),
            Binary(b) => ("Binary", b),
            Enumeration(b) => ("Enumeration", b),
            Clock(b) => ("Clock", b),
        }
    }
}

impl XmlType3 {
    fn body(self) -> XmlTypeBody {
        use XmlType3::*;
        match self {
            Float32Type(b) | Float64Type(b) | Int8Type(b) | UInt8Type(b) | Int16Type(b)
            | UInt16Type(b) | Int32Type(b) | UInt32Type(b) | Int64Type(b) | UInt64Type(b)
            | BooleanType(b) | StringType(b) | BinaryType(b) | EnumerationType(b)
            | ClockType(b) => b,
        }
    }
}

impl XmlRoot3 {
    /// Every variable, in file order.
    pub(super) fn variables(&mut self) -> Vec<Variable> {
        let mut type_units = BTreeMap::new();
        let mut enums = BTreeMap::new();
        for t in self
            .type_definitions
            .take()
            .map(|t| t.types)
            .unwrap_or_default()
        {
            let enumeration = matches!(t, XmlType3::EnumerationType(_));
            let t = t.body();
            if enumeration {
                let items = t.items.into_iter().map(|i| (i.name, i.value)).collect();
                enums.insert(t.name, items);
            } else {
                type_units.insert(t.name, t.unit);
            }
        }
        let declared = self.model_variables.take().map(|m| m.variables);
        declared
            .unwrap_or_default()
            .into_iter()
            .map(|v| {
                let (type_name, v) = v.split();
                let kind = if !v.dimensions.is_empty() {
                    Kind::Other("an array")
                } else {
                    match type_name {
                        "Float64" => Kind::Real {
                            unit: v.unit.or_else(|| {
                                v.declared_type
                                    .as_ref()
                                    .and_then(|t| type_units.get(t).cloned().flatten())
                            }),
                        },
                        "Int32" => Kind::Integer,
                        "Boolean" => Kind::Boolean,
                        "String" => Kind::String,
                        "Enumeration" => Kind::Enumeration {
                            items: v
                                .declared_type
                                .as_ref()
                                .and_then(|t| enums.get(t).cloned())
                                .unwrap_or_default(),
                        },
                        other => Kind::Other(other),
                    }
                };
                Variable {
                    name: v.name,
                    value_reference: v.value_reference,
                    causality: causality(v.causality.as_deref()),
                    // FMI 3.0's default is continuous for Float variables, discrete for the
                    // others; pilc only tells constants apart.
                    variability: v.variability.unwrap_or_else(|| {
                        if type_name.starts_with("Float") {
                            "continuous".into()
                        } else {
                            "discrete".into()
                        }
                    }),
                    kind,
                }
            })
            .collect()
    }
}

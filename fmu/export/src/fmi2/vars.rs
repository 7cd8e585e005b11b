//! Descriptors a model binding fills in: its variable table and its modelDescription metadata.
//! The glue dispatches get/set through the table and writes modelDescription.xml from it.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
        }
    }
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

pub type Setter<M, T> = fn(&mut M, T) -> Result<(), String>;

/// Type-specific part of a variable, with its accessors.
pub enum Kind<M> {
    Real {
        unit: Option<&'static str>,
        display_unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
        get: fn(&M) -> f64,
        set: Option<Setter<M, f64>>,
    },
    /// A switch: an integer whose values are the items of the enumeration type `declared_type`
    /// of [`ModelInfo::enums`]; set only to one of them. FMI 2.0 declares it twice on one value
    /// reference (the standard makes Integer/Enumeration one base data type, so the two are
    /// aliases): an `Integer` under the row's name, with min/max the item range and the items in
    /// its description, which every master can set (libcosim ignores FMI 2.0 Enumerations), and
    /// an `Enumeration` named [`enum_alias_name`], a calculatedParameter without start value,
    /// that gives the items their names. FMI 3.0 declares one `Enumeration` under the row's name.
    Switch {
        declared_type: &'static str,
        get: fn(&M) -> i32,
        set: Option<Setter<M, i32>>,
    },
}

/// The name of the FMI 2.0 Enumeration alias of switch `name` (see [`Kind::Switch`]).
pub fn enum_alias_name(name: &str) -> String {
    format!("{name}_enum")
}

/// One row of the variable table. The start value written to modelDescription.xml is read with
/// `get` from a fresh instance (`Model::new`), so the XML cannot disagree with the behaviour.
pub struct Variable<M> {
    pub name: &'static str,
    pub vr: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind<M>,
    /// For outputs: value references this output depends on (empty = no direct feedthrough).
    pub depends_on: &'static [u32],
}

impl<M> Variable<M> {
    /// Whether modelDescription.xml carries a start value for this variable.
    pub fn has_start(&self) -> bool {
        match self.initial {
            Some(Initial::Calculated) => false,
            Some(_) => true,
            None => matches!(self.causality, Causality::Input | Causality::Parameter),
        }
    }
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            Kind::Real { .. } => "Real",
            Kind::Switch { .. } => "Integer",
        }
    }
}

/// SI base-unit exponents and factor/offset of a unit (`<BaseUnit>`).
#[derive(Clone, Copy, Debug, Default)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

impl BaseUnit {
    /// A coherent SI unit (factor 1, offset 0) with all exponents zero; set them with `..`.
    pub const SI: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };
}

pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
}

pub struct UnitDef {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display: &'static [DisplayUnit],
}

pub struct EnumItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [EnumItem],
}

impl EnumType {
    /// The smallest and the largest item value.
    pub fn range(&self) -> (i32, i32) {
        let values = self.items.iter().map(|i| i.value);
        (values.clone().min().unwrap_or(0), values.max().unwrap_or(0))
    }
    /// `0 = none, 1 = dahl, 2 = approx`: the items for a description.
    pub fn listing(&self) -> String {
        let items: Vec<String> = self
            .items
            .iter()
            .map(|i| format!("{} = {}", i.value, i.name))
            .collect();
        items.join(", ")
    }
}

pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Model-level metadata of modelDescription.xml.
pub struct ModelInfo {
    pub model_name: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub generation_tool: &'static str,
    pub units: &'static [UnitDef],
    pub enums: &'static [EnumType],
    pub experiment: DefaultExperiment,
}

impl ModelInfo {
    /// The enumeration type `name` of [`ModelInfo::enums`]. Panics if there is none: a switch
    /// must name a declared type (the model crate's tests write its XML, which checks this).
    pub fn enum_type(&self, name: &str) -> &EnumType {
        self.enums
            .iter()
            .find(|t| t.name == name)
            .unwrap_or_else(|| panic!("no enumeration type {name} in ModelInfo::enums"))
    }
}

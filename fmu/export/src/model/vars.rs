//! Descriptors a model binding fills in: its variable table and its modelDescription metadata.
//! Both glues dispatch get/set through the table and write modelDescription.xml from it.

use super::Model;

/// The `causality` attribute of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before initialization ends (or while running when tunable).
    Parameter,
    /// Computed from parameters; never set.
    CalculatedParameter,
    /// Set by the master at any communication point.
    Input,
    /// Read by the master.
    Output,
    /// Internal, readable.
    Local,
}

/// The `variability` attribute of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed once initialization ends.
    Fixed,
    /// Changes only when the master sets it.
    Tunable,
    /// Changes only at communication points.
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

/// The `initial` attribute of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess the model may change during initialization.
    Approx,
    /// The model computes it; no start value.
    Calculated,
}

impl Causality {
    /// The attribute value as written in modelDescription.xml.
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
    /// The attribute value as written in modelDescription.xml.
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
    /// The attribute value as written in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// Sets a variable of the model; `Err` rejects the value (the model is unchanged).
pub type Setter<M, T> = fn(&mut M, T) -> Result<(), <M as Model>::Error>;

/// Type-specific part of a variable, with its accessors.
pub enum Kind<M: Model> {
    /// A real number (FMI 2.0 `Real`, FMI 3.0 `Float64`).
    Real {
        /// Its unit, one of [`ModelInfo::units`].
        unit: Option<&'static str>,
        /// The unit a tool shows it in, one of the unit's [`DisplayUnit`]s.
        display_unit: Option<&'static str>,
        /// Smallest value a setter accepts.
        min: Option<f64>,
        /// Largest value a setter accepts.
        max: Option<f64>,
        /// Reads it.
        get: fn(&M) -> f64,
        /// Sets it (None: read-only).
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
        /// The name of its [`EnumType`].
        declared_type: &'static str,
        /// Reads it.
        get: fn(&M) -> i32,
        /// Sets it, to an item value only (None: read-only).
        set: Option<Setter<M, i32>>,
    },
}

/// The name of the FMI 2.0 Enumeration alias of switch `name` (see [`Kind::Switch`]).
pub fn enum_alias_name(name: &str) -> String {
    format!("{name}_enum")
}

/// One row of the variable table. The start value written to modelDescription.xml is read with
/// `get` from a fresh instance (`Model::new`), so the XML cannot disagree with the behaviour.
pub struct Variable<M: Model> {
    /// Its name in modelDescription.xml.
    pub name: &'static str,
    /// Its value reference.
    pub vr: u32,
    /// Its description in modelDescription.xml.
    pub description: &'static str,
    /// Its causality.
    pub causality: Causality,
    /// Its variability.
    pub variability: Variability,
    /// Its `initial` attribute (None: the default of its causality and variability).
    pub initial: Option<Initial>,
    /// Its type, with the accessors.
    pub kind: Kind<M>,
    /// For outputs: value references this output depends on (empty = no direct feedthrough).
    pub depends_on: &'static [u32],
}

impl<M: Model> Variable<M> {
    /// Whether modelDescription.xml carries a start value for this variable.
    pub fn has_start(&self) -> bool {
        match self.initial {
            Some(Initial::Calculated) => false,
            Some(_) => true,
            None => matches!(self.causality, Causality::Input | Causality::Parameter),
        }
    }
}

/// SI base-unit exponents and factor/offset of a unit (`<BaseUnit>`).
#[derive(Clone, Copy, Debug, Default)]
pub struct BaseUnit {
    /// Exponent of the kilogram.
    pub kg: i32,
    /// Exponent of the metre.
    pub m: i32,
    /// Exponent of the second.
    pub s: i32,
    /// Exponent of the ampere.
    pub a: i32,
    /// Exponent of the kelvin.
    pub k: i32,
    /// Exponent of the mole.
    pub mol: i32,
    /// Exponent of the candela.
    pub cd: i32,
    /// Exponent of the radian.
    pub rad: i32,
    /// The unit's value in base units is `factor * value + offset`.
    pub factor: f64,
    /// See `factor`.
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

/// A unit a tool may show a value in (`<DisplayUnit>`): `factor` times the value.
pub struct DisplayUnit {
    /// Its name.
    pub name: &'static str,
    /// The displayed value is `factor` times the value in the unit.
    pub factor: f64,
}

/// A unit of [`ModelInfo::units`] (`<Unit>`).
pub struct UnitDef {
    /// Its name, as variables name it.
    pub name: &'static str,
    /// Its SI form.
    pub base: BaseUnit,
    /// The units it may be shown in.
    pub display: &'static [DisplayUnit],
}

/// One item of an [`EnumType`].
pub struct EnumItem {
    /// Its name.
    pub name: &'static str,
    /// Its value, as the switch holds it.
    pub value: i32,
    /// Its description.
    pub description: &'static str,
}

/// An enumeration type of [`ModelInfo::enums`], the values of a [`Kind::Switch`].
pub struct EnumType {
    /// Its name, as switches declare it.
    pub name: &'static str,
    /// Its description.
    pub description: &'static str,
    /// Its items.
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

/// `<DefaultExperiment>`: the run a tool proposes \[s\].
pub struct DefaultExperiment {
    /// Start time.
    pub start_time: f64,
    /// Stop time.
    pub stop_time: f64,
    /// Communication step size.
    pub step_size: f64,
}

/// Model-level metadata of modelDescription.xml.
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `author`.
    pub author: &'static str,
    /// `version`.
    pub version: &'static str,
    /// `generationTool`.
    pub generation_tool: &'static str,
    /// `<UnitDefinitions>`.
    pub units: &'static [UnitDef],
    /// The enumeration types of the switches.
    pub enums: &'static [EnumType],
    /// `<DefaultExperiment>`.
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

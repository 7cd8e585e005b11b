//! The FMI 2.0 modelDescription.xml, written with quick-xml from a model's
//! [`ModelInfo`](crate::model::vars::ModelInfo) and variable table: each switch an `Integer`
//! and its `Enumeration` alias ([`Kind::Switch`]).

use crate::model::vars::{enum_alias_name, Causality, Initial, Kind, Variable};
use crate::model::Model;
use crate::xml::{
    document, root, switch_description, with_real_attributes, write_categories_and_experiment,
    write_types, write_units, W,
};
use std::io;

/// One `<ScalarVariable>`: a row of the table, or the Enumeration alias of a switch row.
pub struct Scalar<M: Model> {
    /// The row.
    pub var: &'static Variable<M>,
    /// The alias of a [`Kind::Switch`] (see there).
    pub alias: bool,
}

/// Every `<ScalarVariable>` in the order written (each switch followed by its alias).
pub fn scalars<M: Model>() -> Vec<Scalar<M>> {
    let mut out = Vec::new();
    for var in M::variables() {
        out.push(Scalar { var, alias: false });
        if matches!(var.kind, Kind::Switch { .. }) {
            out.push(Scalar { var, alias: true });
        }
    }
    out
}

fn write_variable<M: Model>(w: &mut W, sc: &Scalar<M>, fresh: &M) -> io::Result<()> {
    let v = sc.var;
    let vr = v.vr.to_string();
    let (name, description, causality, initial) = match &v.kind {
        Kind::Switch { declared_type, .. } if sc.alias => (
            enum_alias_name(v.name),
            format!(
                "{} by the item names of {declared_type}: an alias of {} (same value \
                 reference), which is the variable to set",
                v.name, v.name
            ),
            Causality::CalculatedParameter.as_str(),
            Some(Initial::Calculated),
        ),
        Kind::Switch { declared_type, .. } => (
            v.name.to_string(),
            switch_description(v, declared_type),
            v.causality.as_str(),
            v.initial,
        ),
        Kind::Real { .. } => (
            v.name.to_string(),
            v.description.to_string(),
            v.causality.as_str(),
            v.initial,
        ),
    };
    let mut el = w
        .create_element("ScalarVariable")
        .with_attribute(("name", name.as_str()))
        .with_attribute(("valueReference", vr.as_str()))
        .with_attribute(("description", description.as_str()))
        .with_attribute(("causality", causality))
        .with_attribute(("variability", v.variability.as_str()));
    if let Some(initial) = initial {
        el = el.with_attribute(("initial", initial.as_str()));
    }
    el.write_inner_content(|w| {
        match &v.kind {
            Kind::Real { .. } => {
                with_real_attributes(w.create_element("Real"), v, fresh).write_empty()?;
            }
            Kind::Switch { declared_type, .. } if sc.alias => {
                w.create_element("Enumeration")
                    .with_attribute(("declaredType", *declared_type))
                    .write_empty()?;
            }
            Kind::Switch {
                declared_type, get, ..
            } => {
                let (lo, hi) = M::INFO.enum_type(declared_type).range();
                let mut el = w
                    .create_element("Integer")
                    .with_attribute(("min", lo.to_string().as_str()))
                    .with_attribute(("max", hi.to_string().as_str()));
                if v.has_start() {
                    el = el.with_attribute(("start", get(fresh).to_string().as_str()));
                }
                el.write_empty()?;
            }
        }
        Ok(())
    })?;
    Ok(())
}

/// `<Unknown>` rows (1-based index in ModelVariables, dependencies as indices).
fn unknowns<M: Model>(
    scalars: &[Scalar<M>],
    filter: impl Fn(&Scalar<M>) -> bool,
) -> Vec<(String, String)> {
    let index = |vr: u32| {
        scalars
            .iter()
            .position(|s| s.var.vr == vr && !s.alias)
            .map(|k| (k + 1).to_string())
            .expect("dependency on a value reference that is not in the table")
    };
    scalars
        .iter()
        .enumerate()
        .filter(|(_, s)| filter(s))
        .map(|(k, s)| {
            // An alias depends on the variable it is an alias of.
            let deps: Vec<String> = if s.alias {
                vec![index(s.var.vr)]
            } else {
                s.var.depends_on.iter().map(|&r| index(r)).collect()
            };
            ((k + 1).to_string(), deps.join(" "))
        })
        .collect()
}

fn write_unknowns(w: &mut W, element: &str, rows: &[(String, String)]) -> io::Result<()> {
    if rows.is_empty() {
        return Ok(()); // an empty element is invalid
    }
    w.create_element(element).write_inner_content(|w| {
        for (index, deps) in rows {
            w.create_element("Unknown")
                .with_attribute(("index", index.as_str()))
                .with_attribute(("dependencies", deps.as_str()))
                .write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

fn write_all<M: Model>(w: &mut W) -> io::Result<()> {
    let fresh = M::new();
    root::<M>(w, "2.0", "guid")
        .with_attribute(("numberOfEventIndicators", "0"))
        .write_inner_content(|w| {
            w.create_element("CoSimulation")
                .with_attribute(("modelIdentifier", M::MODEL_IDENTIFIER))
                .with_attribute(("needsExecutionTool", "false"))
                .with_attribute(("canHandleVariableCommunicationStepSize", "true"))
                .with_attribute(("canInterpolateInputs", "false"))
                .with_attribute(("maxOutputDerivativeOrder", "0"))
                .with_attribute(("canRunAsynchronuously", "false"))
                .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
                .with_attribute(("canNotUseMemoryManagementFunctions", "true"))
                .with_attribute(("canGetAndSetFMUstate", "true"))
                .with_attribute(("canSerializeFMUstate", "true"))
                .with_attribute(("providesDirectionalDerivative", "false"))
                .write_empty()?;
            write_units::<M>(w)?;
            write_types::<M>(w, "SimpleType", Some("Enumeration"))?;
            write_categories_and_experiment::<M>(w)?;
            let scalars = scalars::<M>();
            w.create_element("ModelVariables")
                .write_inner_content(|w| {
                    for sc in &scalars {
                        write_variable(w, sc, &fresh)?;
                    }
                    Ok(())
                })?;
            let outputs = unknowns(&scalars, |s| {
                !s.alias && s.var.causality == Causality::Output
            });
            let initial = unknowns(&scalars, |s| {
                s.alias
                    || (s.var.causality == Causality::Output
                        && matches!(s.var.initial, Some(Initial::Approx | Initial::Calculated)))
            });
            w.create_element("ModelStructure")
                .write_inner_content(|w| {
                    write_unknowns(w, "Outputs", &outputs)?;
                    write_unknowns(w, "InitialUnknowns", &initial)
                })?;
            Ok(())
        })?;
    Ok(())
}

/// The complete FMI 2.0 modelDescription.xml of model `M`.
pub fn model_description<M: Model>() -> String {
    document(write_all::<M>)
}

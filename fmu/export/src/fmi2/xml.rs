//! modelDescription.xml, written with quick-xml from a model's [`ModelInfo`] and variable table.

use super::instance::CATEGORIES;
use super::model::Model;
use super::vars::{enum_alias_name, Causality, Initial, Kind, Variable};
use quick_xml::Writer;
use std::io;

/// An `xs:double` that reads back to the same f64 (shortest round-trip form).
pub fn real(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() > 12 {
        format!("{v:e}")
    } else {
        plain
    }
}

pub(crate) type W = Writer<Vec<u8>>;

pub(crate) fn write_units<M: Model>(w: &mut W) -> io::Result<()> {
    if M::INFO.units.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions")
        .write_inner_content(|w| {
            for u in M::INFO.units {
                w.create_element("Unit")
                    .with_attribute(("name", u.name))
                    .write_inner_content(|w| {
                        let b = &u.base;
                        let mut el = w.create_element("BaseUnit");
                        for (name, e) in [
                            ("kg", b.kg),
                            ("m", b.m),
                            ("s", b.s),
                            ("A", b.a),
                            ("K", b.k),
                            ("mol", b.mol),
                            ("cd", b.cd),
                            ("rad", b.rad),
                        ] {
                            if e != 0 {
                                el = el.with_attribute((name, e.to_string().as_str()));
                            }
                        }
                        if b.factor != 1.0 {
                            el = el.with_attribute(("factor", real(b.factor).as_str()));
                        }
                        if b.offset != 0.0 {
                            el = el.with_attribute(("offset", real(b.offset).as_str()));
                        }
                        el.write_empty()?;
                        for d in u.display {
                            w.create_element("DisplayUnit")
                                .with_attribute(("name", d.name))
                                .with_attribute(("factor", real(d.factor).as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_types<M: Model>(w: &mut W) -> io::Result<()> {
    if M::INFO.enums.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for t in M::INFO.enums {
                w.create_element("SimpleType")
                    .with_attribute(("name", t.name))
                    .with_attribute(("description", t.description))
                    .write_inner_content(|w| {
                        w.create_element("Enumeration").write_inner_content(|w| {
                            for item in t.items {
                                w.create_element("Item")
                                    .with_attribute(("name", item.name))
                                    .with_attribute(("value", item.value.to_string().as_str()))
                                    .with_attribute(("description", item.description))
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// One `<ScalarVariable>`: a row of the table, or the Enumeration alias of a switch row.
pub struct Scalar<M: 'static> {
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

/// The description of a switch: the row's, then its items.
pub fn switch_description<M: Model>(var: &Variable<M>, declared_type: &str) -> String {
    let items = M::INFO.enum_type(declared_type).listing();
    format!("{} ({items})", var.description)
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
            Kind::Real {
                unit,
                display_unit,
                min,
                max,
                get,
                ..
            } => {
                let mut el = w.create_element("Real");
                for (name, value) in [("unit", unit), ("displayUnit", display_unit)] {
                    if let Some(value) = value {
                        el = el.with_attribute((name, *value));
                    }
                }
                for (name, value) in [("min", min), ("max", max)] {
                    if let Some(value) = value {
                        el = el.with_attribute((name, real(*value).as_str()));
                    }
                }
                if v.has_start() {
                    el = el.with_attribute(("start", real(get(fresh)).as_str()));
                }
                el.write_empty()?;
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
    let info = &M::INFO;
    let fresh = M::new();
    w.write_event(quick_xml::events::Event::Decl(
        quick_xml::events::BytesDecl::new("1.0", Some("UTF-8"), None),
    ))?;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "2.0"))
        .with_attribute(("modelName", info.model_name))
        .with_attribute(("guid", M::GUID))
        .with_attribute(("description", info.description))
        .with_attribute(("author", info.author))
        .with_attribute(("version", info.version))
        .with_attribute(("generationTool", info.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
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
            write_types::<M>(w)?;
            w.create_element("LogCategories").write_inner_content(|w| {
                for (name, description) in CATEGORIES {
                    w.create_element("Category")
                        .with_attribute(("name", name))
                        .with_attribute(("description", description))
                        .write_empty()?;
                }
                Ok(())
            })?;
            let e = &info.experiment;
            w.create_element("DefaultExperiment")
                .with_attribute(("startTime", real(e.start_time).as_str()))
                .with_attribute(("stopTime", real(e.stop_time).as_str()))
                .with_attribute(("stepSize", real(e.step_size).as_str()))
                .write_empty()?;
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

/// The complete modelDescription.xml of model `M`.
pub fn model_description<M: Model>() -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_all::<M>(&mut w).expect("writing to a Vec cannot fail");
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8");
    s.push('\n');
    s
}

//! The FMI 3.0 modelDescription.xml, written with quick-xml from the same [`ModelInfo`] and
//! variable table as the FMI 2.0 one: a Real is a `Float64`, a switch an `Enumeration` of its
//! declared type, plus the independent variable `time` that FMI 3.0 requires. The unit
//! definitions have the same form in both versions.

use super::api::time_vr;
use crate::fmi2::instance::CATEGORIES;
use crate::fmi2::vars::{Causality, Initial, Kind, Variable};
use crate::fmi2::xml::{real, switch_description, write_units};
use crate::fmi2::Model;
use quick_xml::Writer;
use std::io;

type W = Writer<Vec<u8>>;

fn write_types<M: Model>(w: &mut W) -> io::Result<()> {
    if M::INFO.enums.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for t in M::INFO.enums {
                w.create_element("EnumerationType")
                    .with_attribute(("name", t.name))
                    .with_attribute(("description", t.description))
                    .write_inner_content(|w| {
                        for item in t.items {
                            w.create_element("Item")
                                .with_attribute(("name", item.name))
                                .with_attribute(("value", item.value.to_string().as_str()))
                                .with_attribute(("description", item.description))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_variable<M: Model>(w: &mut W, v: &Variable<M>, fresh: &M) -> io::Result<()> {
    let vr = v.vr.to_string();
    let (element, description) = match &v.kind {
        Kind::Real { .. } => ("Float64", v.description.to_string()),
        Kind::Switch { declared_type, .. } => ("Enumeration", switch_description(v, declared_type)),
    };
    let mut el = w
        .create_element(element)
        .with_attribute(("name", v.name))
        .with_attribute(("valueReference", vr.as_str()))
        .with_attribute(("description", description.as_str()))
        .with_attribute(("causality", v.causality.as_str()))
        .with_attribute(("variability", v.variability.as_str()));
    if let Some(initial) = v.initial {
        el = el.with_attribute(("initial", initial.as_str()));
    }
    match &v.kind {
        Kind::Real {
            unit,
            display_unit,
            min,
            max,
            get,
            ..
        } => {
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
        }
        Kind::Switch {
            declared_type, get, ..
        } => {
            el = el.with_attribute(("declaredType", *declared_type));
            if v.has_start() {
                el = el.with_attribute(("start", get(fresh).to_string().as_str()));
            }
        }
    }
    el.write_empty()?;
    Ok(())
}

fn write_all<M: Model>(w: &mut W) -> io::Result<()> {
    let info = &M::INFO;
    let fresh = M::new();
    w.write_event(quick_xml::events::Event::Decl(
        quick_xml::events::BytesDecl::new("1.0", Some("UTF-8"), None),
    ))?;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "3.0"))
        .with_attribute(("modelName", info.model_name))
        .with_attribute(("instantiationToken", M::GUID))
        .with_attribute(("description", info.description))
        .with_attribute(("author", info.author))
        .with_attribute(("version", info.version))
        .with_attribute(("generationTool", info.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
        .write_inner_content(|w| {
            w.create_element("CoSimulation")
                .with_attribute(("modelIdentifier", M::MODEL_IDENTIFIER))
                .with_attribute(("needsExecutionTool", "false"))
                .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
                .with_attribute(("canGetAndSetFMUState", "true"))
                .with_attribute(("canSerializeFMUState", "true"))
                .with_attribute(("providesDirectionalDerivatives", "false"))
                .with_attribute(("providesAdjointDerivatives", "false"))
                .with_attribute(("providesPerElementDependencies", "false"))
                .with_attribute(("canHandleVariableCommunicationStepSize", "true"))
                .with_attribute(("maxOutputDerivativeOrder", "0"))
                .with_attribute(("providesIntermediateUpdate", "false"))
                .with_attribute(("mightReturnEarlyFromDoStep", "false"))
                .with_attribute(("canReturnEarlyAfterIntermediateUpdate", "false"))
                .with_attribute(("hasEventMode", "false"))
                .with_attribute(("providesEvaluateDiscreteStates", "false"))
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
            w.create_element("ModelVariables")
                .write_inner_content(|w| {
                    w.create_element("Float64")
                        .with_attribute(("name", "time"))
                        .with_attribute(("valueReference", time_vr::<M>().to_string().as_str()))
                        .with_attribute(("description", "Simulation time"))
                        .with_attribute(("causality", "independent"))
                        .with_attribute(("variability", "continuous"))
                        .with_attribute(("unit", "s"))
                        .write_empty()?;
                    for v in M::variables() {
                        write_variable(w, v, &fresh)?;
                    }
                    Ok(())
                })?;
            w.create_element("ModelStructure")
                .write_inner_content(|w| {
                    let vars = M::variables();
                    let outputs = vars.iter().filter(|v| v.causality == Causality::Output);
                    for (element, initial_only) in [("Output", false), ("InitialUnknown", true)] {
                        for v in outputs.clone() {
                            if initial_only
                                && !matches!(v.initial, Some(Initial::Approx | Initial::Calculated))
                            {
                                continue;
                            }
                            let deps: Vec<String> =
                                v.depends_on.iter().map(|d| d.to_string()).collect();
                            w.create_element(element)
                                .with_attribute(("valueReference", v.vr.to_string().as_str()))
                                .with_attribute(("dependencies", deps.join(" ").as_str()))
                                .write_empty()?;
                        }
                    }
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

/// The complete FMI 3.0 modelDescription.xml of model `M`.
pub fn model_description<M: Model>() -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_all::<M>(&mut w).expect("writing to a Vec cannot fail");
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8");
    s.push('\n');
    s
}

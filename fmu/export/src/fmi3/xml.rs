//! The FMI 3.0 modelDescription.xml, written with quick-xml from the same
//! [`ModelInfo`](crate::model::vars::ModelInfo) and variable table as the FMI 2.0 one: a Real
//! is a `Float64`, a switch an `Enumeration` of its declared type, plus the independent
//! variable `time` that FMI 3.0 requires.

use super::time_vr;
use crate::model::vars::{Causality, Initial, Kind, Variable};
use crate::model::Model;
use crate::xml::{
    document, root, switch_description, with_real_attributes, write_categories_and_experiment,
    write_types, write_units, W,
};
use std::io;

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
        Kind::Real { .. } => el = with_real_attributes(el, v, fresh),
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
    let fresh = M::new();
    root::<M>(w, "3.0", "instantiationToken").write_inner_content(|w| {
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
        write_types::<M>(w, "EnumerationType", None)?;
        write_categories_and_experiment::<M>(w)?;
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
    document(write_all::<M>)
}

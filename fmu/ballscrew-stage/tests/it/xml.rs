//! modelDescription.xml: well-formed, consistent with the table and the model; documentation.

use crate::common::*;
use ballscrew_model::{FrictionModel, Params};
use ballscrew_stage::stage::{Stage, VARIABLES};
use fmu_export::model::vars::{Causality, Kind};
use fmu_export::model::Model;
use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};
use std::collections::HashMap;

#[derive(Debug, Clone)]
struct El {
    path: String,
    attrs: HashMap<String, String>,
}

/// Every element (start or empty) with its slash path; fails on malformed XML.
fn parse(xml: &str) -> Vec<El> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        let ev = reader.read_event().expect("well-formed XML");
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name: String = AsRef::<str>::as_ref(&e.name()).to_string();
        stack.push(name);
        let attrs = e
            .attributes()
            .map(|a| {
                let a = a.unwrap();
                let key: String = AsRef::<str>::as_ref(&a.key).to_string();
                (
                    key,
                    a.normalized_value(XmlVersion::Explicit1_0)
                        .unwrap()
                        .into_owned(),
                )
            })
            .collect();
        out.push(El {
            path: stack.join("/"),
            attrs,
        });
        if empty {
            stack.pop();
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    out
}

fn find<'a>(els: &'a [El], path: &str) -> Vec<&'a El> {
    els.iter().filter(|e| e.path == path).collect()
}

#[test]
fn model_description_matches_table_and_model() {
    let xml = fmu_export::fmi2::xml::model_description::<Stage>();
    let els = parse(&xml);
    let root = &find(&els, "fmiModelDescription")[0].attrs;
    assert_eq!(root["fmiVersion"], "2.0");
    assert_eq!(root["guid"], GUID);
    assert_eq!(root["modelName"], "BallScrewStage");
    assert!(root.contains_key("generationTool"));
    let cs = &find(&els, "fmiModelDescription/CoSimulation")[0].attrs;
    assert_eq!(cs["modelIdentifier"], MODEL_IDENTIFIER);
    for flag in [
        "canHandleVariableCommunicationStepSize",
        "canGetAndSetFMUstate",
        "canSerializeFMUstate",
    ] {
        assert_eq!(cs[flag], "true", "{flag}");
    }
    let ex = &find(&els, "fmiModelDescription/DefaultExperiment")[0].attrs;
    assert_eq!(
        (
            ex["startTime"].as_str(),
            ex["stopTime"].as_str(),
            ex["stepSize"].as_str()
        ),
        ("0", "3", "0.001")
    );
    let cats: Vec<&str> = find(&els, "fmiModelDescription/LogCategories/Category")
        .iter()
        .map(|e| e.attrs["name"].as_str())
        .collect();
    assert!(
        cats.contains(&"logEvents") && cats.contains(&"logStatusError"),
        "{cats:?}"
    );

    // Units: every referenced unit and display unit is defined.
    let units: Vec<&El> = find(&els, "fmiModelDescription/UnitDefinitions/Unit");
    let unit_names: Vec<&str> = units.iter().map(|u| u.attrs["name"].as_str()).collect();
    let m = find(&els, "fmiModelDescription/UnitDefinitions/Unit/BaseUnit");
    assert_eq!(m.len(), units.len());
    let display: Vec<&str> = find(&els, "fmiModelDescription/UnitDefinitions/Unit/DisplayUnit")
        .iter()
        .map(|d| d.attrs["name"].as_str())
        .collect();
    assert!(display.contains(&"mm") && display.contains(&"um"));

    // Variables: the table's rows in order (names, value references, causality, start as a
    // fresh model), the switch friction_model as an Integer followed by its Enumeration alias.
    let svs = find(&els, "fmiModelDescription/ModelVariables/ScalarVariable");
    assert_eq!(
        svs.len(),
        VARIABLES.len() + 1,
        "the table's rows and one alias"
    );
    let reals = find(
        &els,
        "fmiModelDescription/ModelVariables/ScalarVariable/Real",
    );
    let integers = find(
        &els,
        "fmiModelDescription/ModelVariables/ScalarVariable/Integer",
    );
    let enums = find(
        &els,
        "fmiModelDescription/ModelVariables/ScalarVariable/Enumeration",
    );
    assert_eq!((integers.len(), enums.len()), (1, 1));
    assert_eq!(reals.len() + 1, VARIABLES.len());
    let mut r = reals.iter();
    let fresh = Stage::new();
    // The rows in table order, the alias (right after friction_model) left out.
    let rows: Vec<&&El> = svs
        .iter()
        .filter(|sv| sv.attrs["name"] != "friction_model_enum")
        .collect();
    assert_eq!(rows.len(), VARIABLES.len());
    for (sv, var) in rows.iter().zip(VARIABLES.iter()) {
        assert_eq!(sv.attrs["name"], var.name);
        assert_eq!(sv.attrs["valueReference"], var.vr.to_string());
        assert_eq!(sv.attrs["causality"], var.causality.as_str());
        assert_eq!(sv.attrs["variability"], var.variability.as_str());
        assert!(!sv.attrs["description"].is_empty());
        match &var.kind {
            Kind::Real { unit, get, .. } => {
                let t = &r.next().unwrap().attrs;
                let u = t.get("unit").map(String::as_str);
                assert_eq!(u, *unit);
                // Every unit is defined; a ratio (zeta_res, ripple_amplitude, noise_seed) has none.
                if let Some(u) = u {
                    assert!(unit_names.contains(&u), "{:?}", unit);
                }
                if let Some(d) = t.get("displayUnit") {
                    assert!(display.contains(&d.as_str()));
                }
                match t.get("start") {
                    Some(s) => assert_eq!(
                        s.parse::<f64>().unwrap().to_bits(),
                        get(&fresh).to_bits(),
                        "{}",
                        var.name
                    ),
                    None => assert_eq!(var.causality, Causality::Output),
                }
            }
            Kind::Switch { .. } => {
                assert_eq!(var.name, "friction_model");
                let t = &integers[0].attrs;
                assert_eq!((t["min"].as_str(), t["max"].as_str()), ("0", "2"));
                assert_eq!(t["start"], "1", "dahl");
                assert!(!t.contains_key("declaredType"));
                assert!(
                    sv.attrs["description"].contains("(0 = none, 1 = dahl, 2 = approx)"),
                    "{}",
                    sv.attrs["description"]
                );
            }
        }
    }
    let k_switch = svs
        .iter()
        .position(|sv| sv.attrs["name"] == "friction_model")
        .unwrap();
    let alias = &svs[k_switch + 1].attrs;
    assert_eq!(alias["name"], "friction_model_enum");
    assert_eq!(alias["valueReference"], "13", "an alias of friction_model");
    assert_eq!(alias["causality"], "calculatedParameter");
    assert_eq!(alias["variability"], "fixed");
    assert_eq!(alias["initial"], "calculated");
    assert_eq!(enums[0].attrs["declaredType"], "FrictionModel");
    assert!(
        !enums[0].attrs.contains_key("start"),
        "a calculated alias has no start"
    );
    // The protocol defaults, by name.
    let start = |name: &str| {
        let k = svs.iter().position(|s| s.attrs["name"] == name).unwrap();
        let vr: u32 = svs[k].attrs["valueReference"].parse().unwrap();
        let real = VARIABLES.iter().position(|v| v.vr == vr).unwrap();
        let idx = VARIABLES[..real]
            .iter()
            .filter(|v| matches!(v.kind, Kind::Real { .. }))
            .count();
        reals[idx].attrs["start"].parse::<f64>().unwrap()
    };
    let p = Params::default();
    assert_eq!(
        [
            start("J"),
            start("D"),
            start("K_T"),
            start("R"),
            start("T_c"),
            start("x_region"),
            start("x_mu")
        ],
        [0.015, 0.1, 0.715, 1.91e-3, 3.2, 10e-6, 5e-6]
    );
    assert_eq!(start("max_substep"), p.max_substep);
    for name in ["J", "K_T", "R", "T_c", "x_region", "x_mu", "D"] {
        let k = svs.iter().position(|s| s.attrs["name"] == name).unwrap();
        let idx = VARIABLES[..k]
            .iter()
            .filter(|v| matches!(v.kind, Kind::Real { .. }))
            .count();
        assert_eq!(reals[idx].attrs["min"], "0", "{name}");
        assert_eq!(svs[k].attrs["initial"], "exact");
        assert_eq!(svs[k].attrs["variability"], "fixed");
    }

    // Enumeration type items agree with the model.
    let items = find(
        &els,
        "fmiModelDescription/TypeDefinitions/SimpleType/Enumeration/Item",
    );
    assert_eq!(items.len(), 3);
    for it in items {
        let v: i64 = it.attrs["value"].parse().unwrap();
        assert_eq!(
            FrictionModel::from_index(v).unwrap().name(),
            it.attrs["name"]
        );
    }

    // ModelStructure: the three outputs, no feedthrough; no empty elements; no Derivatives.
    let outputs = find(&els, "fmiModelDescription/ModelStructure/Outputs/Unknown");
    let initial = find(
        &els,
        "fmiModelDescription/ModelStructure/InitialUnknowns/Unknown",
    );
    let out_idx: Vec<usize> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k + 1)
        .collect();
    assert_eq!(out_idx.len(), 3);
    let idx = |list: &[&El]| -> Vec<usize> {
        list.iter()
            .map(|u| u.attrs["index"].parse().unwrap())
            .collect()
    };
    assert_eq!(idx(&outputs), out_idx);
    assert!(outputs.iter().all(|u| u.attrs["dependencies"].is_empty()));
    // The initial unknowns: the outputs, and the alias (index 15), calculated from
    // friction_model (index 14).
    assert_eq!(idx(&initial), [&out_idx[..], &[15]].concat());
    assert!(initial[..3]
        .iter()
        .all(|u| u.attrs["dependencies"].is_empty()));
    assert_eq!(initial[3].attrs["dependencies"], "14");
    assert!(find(&els, "fmiModelDescription/ModelStructure/Derivatives").is_empty());
    assert!(
        !xml.contains("<Derivatives/>")
            && !xml.contains("<InitialUnknowns/>")
            && !xml.contains("<Outputs/>")
    );
}

#[test]
fn table_value_references_are_positions_and_unique() {
    for (k, v) in VARIABLES.iter().enumerate() {
        assert_eq!(v.vr as usize, k, "{}", v.name);
    }
    let mut names: Vec<&str> = VARIABLES.iter().map(|v| v.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), VARIABLES.len());
    assert_eq!(Stage::variables().len(), VARIABLES.len());
}

#[test]
fn guid_format() {
    let g = GUID.as_bytes();
    assert_eq!(g.len(), 38);
    assert!(g[0] == b'{' && g[37] == b'}');
    let groups: Vec<usize> = GUID[1..37].split('-').map(str::len).collect();
    assert_eq!(groups, [8, 4, 4, 4, 12]);
    assert!(GUID[1..37]
        .chars()
        .all(|c| c == '-' || c.is_ascii_hexdigit()));
    assert_eq!(<Stage as Model>::GUID, GUID);
}

#[test]
fn documentation_lists_every_variable_and_model() {
    let html = ballscrew_stage::doc::index_html();
    for v in VARIABLES.iter() {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{}",
            v.name
        );
    }
    for m in ["none", "dahl", "approx"] {
        assert!(html.contains(&format!("<code>{m}</code>")), "{m}");
    }
    assert!(html.contains("J dw/dt = K_T i - D w - T_f - T_ext"));
    assert!(html.contains(GUID));
}

/// The page and the README name every master the FMU was run against, with its test, and the
/// test exists.
#[test]
fn documentation_and_readme_list_the_masters_and_their_tests() {
    let html = ballscrew_stage::doc::index_html();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    for (master, fmi, _, test) in ballscrew_stage::doc::MASTERS {
        assert!(
            std::path::Path::new(&format!("{root}/{test}")).is_file(),
            "{test}"
        );
        assert!(
            html.contains(&format!("<code>{test}</code>")),
            "page: {test}"
        );
        assert!(
            html.contains(&fmu_export::doc::esc(master)),
            "page: {master}"
        );
        assert!(
            readme.contains(test),
            "README does not name {test} ({master}, FMI {fmi})"
        );
    }
    assert!(html.contains("FMI 2.0 and FMI 3.0 Co-Simulation"));
}

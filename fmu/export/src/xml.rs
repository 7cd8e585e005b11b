//! The parts of modelDescription.xml that FMI 2.0 and FMI 3.0 write alike, with quick-xml from
//! a model's [`ModelInfo`](crate::model::vars::ModelInfo) and variable table: numbers, the root
//! element's attributes, units, enumeration items, log categories, the default experiment and
//! the attributes of a real variable.

use crate::log::CATEGORIES;
use crate::model::vars::{EnumType, Kind, Variable};
use crate::model::Model;
use quick_xml::writer::ElementWriter;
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

/// The writer of a model description.
pub(crate) type W = Writer<Vec<u8>>;

/// The description of a switch: the row's, then its items.
pub fn switch_description<M: Model>(var: &Variable<M>, declared_type: &str) -> String {
    let items = M::INFO.enum_type(declared_type).listing();
    format!("{} ({items})", var.description)
}

/// The whole document: the XML declaration, then `body`, indented by two, ending in a newline.
pub(crate) fn document(body: impl FnOnce(&mut W) -> io::Result<()>) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(quick_xml::events::Event::Decl(
        quick_xml::events::BytesDecl::new("1.0", Some("UTF-8"), None),
    ))
    .and_then(|()| body(&mut w))
    .expect("writing to a Vec cannot fail");
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8");
    s.push('\n');
    s
}

/// `<fmiModelDescription>` with `fmiVersion`, `modelName`, the GUID under `guid_attribute` and
/// the model's description, author, version, generation tool and naming convention.
pub(crate) fn root<'a, M: Model>(
    w: &'a mut W,
    fmi_version: &'a str,
    guid_attribute: &'a str,
) -> ElementWriter<'a, Vec<u8>> {
    let info = &M::INFO;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", fmi_version))
        .with_attribute(("modelName", info.model_name))
        .with_attribute((guid_attribute, M::GUID))
        .with_attribute(("description", info.description))
        .with_attribute(("author", info.author))
        .with_attribute(("version", info.version))
        .with_attribute(("generationTool", info.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
}

/// `<UnitDefinitions>` (the same form in both versions), if the model has units.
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

/// `<TypeDefinitions>` with one `type_element` per enumeration type (its items inside
/// `items_element`, or directly when None), if the model has any.
pub(crate) fn write_types<M: Model>(
    w: &mut W,
    type_element: &str,
    items_element: Option<&str>,
) -> io::Result<()> {
    if M::INFO.enums.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for t in M::INFO.enums {
                w.create_element(type_element)
                    .with_attribute(("name", t.name))
                    .with_attribute(("description", t.description))
                    .write_inner_content(|w| match items_element {
                        Some(element) => {
                            w.create_element(element)
                                .write_inner_content(|w| write_items(w, t))?;
                            Ok(())
                        }
                        None => write_items(w, t),
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_items(w: &mut W, t: &EnumType) -> io::Result<()> {
    for item in t.items {
        w.create_element("Item")
            .with_attribute(("name", item.name))
            .with_attribute(("value", item.value.to_string().as_str()))
            .with_attribute(("description", item.description))
            .write_empty()?;
    }
    Ok(())
}

/// `<LogCategories>` and `<DefaultExperiment>`, which follow the types in both versions.
pub(crate) fn write_categories_and_experiment<M: Model>(w: &mut W) -> io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for (name, description) in CATEGORIES {
            w.create_element("Category")
                .with_attribute(("name", name))
                .with_attribute(("description", description))
                .write_empty()?;
        }
        Ok(())
    })?;
    let e = &M::INFO.experiment;
    w.create_element("DefaultExperiment")
        .with_attribute(("startTime", real(e.start_time).as_str()))
        .with_attribute(("stopTime", real(e.stop_time).as_str()))
        .with_attribute(("stepSize", real(e.step_size).as_str()))
        .write_empty()?;
    Ok(())
}

/// The attributes of a [`Kind::Real`] variable's element: unit, display unit, min, max and,
/// when it has one, the start value of `fresh`.
pub(crate) fn with_real_attributes<'a, M: Model>(
    mut el: ElementWriter<'a, Vec<u8>>,
    var: &Variable<M>,
    fresh: &M,
) -> ElementWriter<'a, Vec<u8>> {
    let Kind::Real {
        unit,
        display_unit,
        min,
        max,
        get,
        ..
    } = &var.kind
    else {
        return el;
    };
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
    if var.has_start() {
        el = el.with_attribute(("start", real(get(fresh)).as_str()));
    }
    el
}

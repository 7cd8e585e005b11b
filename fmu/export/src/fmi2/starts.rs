//! FMUs that share one library and differ only in their start values (a generic controller,
//! and a copy per user with that user's values): the values live in the copy's
//! modelDescription.xml, with a GUID derived from the library's and from them, and the library
//! reads them there at fmi2Instantiate ([`model_from_description`]), so that the XML and the
//! behaviour cannot disagree whatever the master sets.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quick_xml::events::attributes::Attribute;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::QName;
use quick_xml::{Reader, Writer};
use sha2::{Digest, Sha256};

use super::model::Model;
use super::vars::Kind;

/// The model description's file name, at the root of an unpacked FMU (beside `resources/`).
pub const MODEL_DESCRIPTION: &str = "modelDescription.xml";

/// The resources folder of fmi2Instantiate's `fmuResourceLocation`: a `file:` URI
/// (`file:///abs/path`, `file://localhost/abs/path` or `file:/abs/path`, percent-encoded).
pub fn resources_dir(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // An authority: empty or localhost.
        let slash = r.find('/')?;
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &r[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' {
            let hex = std::str::from_utf8(bytes.get(k + 1..k + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    let path = String::from_utf8(out).ok()?;
    path.starts_with('/').then(|| PathBuf::from(path))
}

/// The GUID of an FMU of library GUID `base` whose start values differ from the library's in
/// `changed`: `base` itself when nothing changed, otherwise a UUID (version 8) of SHA-256 over
/// `base` and each changed name with its value's bits.
pub fn derived_guid(base: &str, changed: &BTreeMap<String, f64>) -> String {
    if changed.is_empty() {
        return base.to_string();
    }
    let mut h = Sha256::new();
    h.update(base.as_bytes());
    for (name, v) in changed {
        h.update((name.len() as u64).to_le_bytes());
        h.update(name.as_bytes());
        h.update(v.to_bits().to_le_bytes());
    }
    crate::build::uuid_v8(&h.finalize())
}

fn xml_err(e: impl std::fmt::Display) -> String {
    format!("{MODEL_DESCRIPTION}: {e}")
}

fn attr(e: &BytesStart, key: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(xml_err)?;
        if a.key.as_ref() == key {
            let v = a.normalized_value(Default::default()).map_err(xml_err)?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

/// The `guid` of a model description and the start value of each `Real` variable that has one.
pub fn read_starts(xml: &str) -> Result<(String, BTreeMap<String, f64>), String> {
    let mut reader = Reader::from_str(xml);
    let mut guid = None;
    let mut current: Option<String> = None;
    let mut starts = BTreeMap::new();
    loop {
        match reader.read_event().map_err(xml_err)? {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                "fmiModelDescription" => guid = attr(&e, "guid")?,
                "ScalarVariable" => current = attr(&e, "name")?,
                "Real" => {
                    if let (Some(name), Some(s)) = (&current, attr(&e, "start")?) {
                        let v: f64 = s
                            .trim()
                            .parse()
                            .map_err(|_| xml_err(format!("{name}: start `{s}` is not a number")))?;
                        starts.insert(name.clone(), v);
                    }
                }
                _ => {}
            },
            Event::End(e) if e.name().as_ref() == "ScalarVariable" => current = None,
            Event::Eof => break,
            _ => {}
        }
    }
    Ok((guid.ok_or_else(|| xml_err("no guid"))?, starts))
}

/// The model description `xml` of a generic FMU (its GUID the library's) with the start values
/// `values` (Real variables by name, each of which must have a start value) and the GUID derived
/// from those that differ. Everything else is kept byte for byte.
pub fn with_starts(xml: &str, values: &BTreeMap<String, f64>) -> Result<String, String> {
    let (base, old) = read_starts(xml)?;
    if let Some(name) = values.keys().find(|n| !old.contains_key(*n)) {
        return Err(xml_err(format!(
            "no Real variable `{name}` with a start value"
        )));
    }
    if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(format!("{name}: start value {v} is not finite"));
    }
    let changed: BTreeMap<String, f64> = values
        .iter()
        .filter(|(n, v)| old[*n].to_bits() != v.to_bits())
        .map(|(n, v)| (n.clone(), *v))
        .collect();
    let guid = derived_guid(&base, &changed);
    let mut reader = Reader::from_str(xml);
    let mut writer = Writer::new(Vec::with_capacity(xml.len()));
    let mut current: Option<String> = None;
    loop {
        let event = reader.read_event().map_err(xml_err)?;
        // The element with attribute `key` set to `value` and the others as they were (raw).
        let replace =
            |e: &BytesStart, key: &str, value: &str| -> Result<BytesStart<'static>, String> {
                let mut out = BytesStart::new(e.name().as_ref().to_string());
                for a in e.attributes() {
                    let a = a.map_err(xml_err)?;
                    if a.key.as_ref() == key {
                        out.push_attribute((key, value));
                    } else {
                        out.push_attribute(Attribute {
                            key: QName(a.key.as_ref()),
                            value: a.value.clone(),
                        });
                    }
                }
                Ok(out)
            };
        let out = match &event {
            Event::Start(e) | Event::Empty(e) => {
                let is_empty = matches!(event, Event::Empty(_));
                let new = match e.name().as_ref() {
                    "fmiModelDescription" => Some(replace(e, "guid", &guid)?),
                    "ScalarVariable" => {
                        current = attr(e, "name")?;
                        None
                    }
                    "Real" => match current.as_ref().and_then(|n| values.get(n)) {
                        Some(v) => Some(replace(e, "start", &super::xml::real(*v))?),
                        None => None,
                    },
                    _ => None,
                };
                match new {
                    Some(n) if is_empty => Event::Empty(n),
                    Some(n) => Event::Start(n),
                    None => event.clone(),
                }
            }
            Event::End(e) if e.name().as_ref() == "ScalarVariable" => {
                current = None;
                event.clone()
            }
            Event::Eof => break,
            _ => event.clone(),
        };
        writer.write_event(out).map_err(xml_err)?;
    }
    String::from_utf8(writer.into_inner()).map_err(xml_err)
}

/// The model [`Model::instantiate`] gives for an FMU whose start values are in its
/// modelDescription.xml: a fresh model with every Real start value of that file (beside
/// `resources`), accepted only when the file's GUID is the one derived from them and the master
/// passed it.
pub fn model_from_description<M: Model>(guid: &str, resources: Option<&Path>) -> Result<M, String> {
    let dir = resources.ok_or_else(|| {
        format!(
            "no file: resource location; {} takes its start values from the FMU's {MODEL_DESCRIPTION}",
            M::MODEL_IDENTIFIER
        )
    })?;
    let path = dir
        .parent()
        .ok_or_else(|| format!("resource location {} has no parent", dir.display()))?
        .join(MODEL_DESCRIPTION);
    let xml = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let (xml_guid, starts) = read_starts(&xml).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut model = M::new();
    let mut changed = BTreeMap::new();
    for v in M::variables() {
        let Kind::Real { get, set, .. } = &v.kind else {
            continue;
        };
        if !v.has_start() {
            continue;
        }
        let start = *starts
            .get(v.name)
            .ok_or_else(|| format!("{}: {} has no start value", path.display(), v.name))?;
        if start.to_bits() == get(&model).to_bits() {
            continue;
        }
        let set = set.ok_or_else(|| format!("{}: {} cannot be set", path.display(), v.name))?;
        if !start.is_finite() {
            return Err(format!(
                "{}: {} = {start} is not finite",
                path.display(),
                v.name
            ));
        }
        set(&mut model, start).map_err(|e| format!("{}: {}: {e}", path.display(), v.name))?;
        changed.insert(v.name.to_string(), start);
    }
    let expected = derived_guid(M::GUID, &changed);
    if xml_guid != expected {
        return Err(format!(
            "{}: its guid {xml_guid} is not the one of its start values ({expected}): the file \
             was edited or comes from another library; export the FMU again",
            path.display()
        ));
    }
    if guid != expected {
        return Err(format!(
            "wrong GUID \"{guid}\", this FMU has \"{expected}\""
        ));
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris() {
        let p = |s: &str| resources_dir(s).map(|p| p.display().to_string());
        assert_eq!(
            p("file:///tmp/a%20b/resources").as_deref(),
            Some("/tmp/a b/resources")
        );
        assert_eq!(
            p("file://localhost/x/resources").as_deref(),
            Some("/x/resources")
        );
        assert_eq!(p("file:/x/resources/").as_deref(), Some("/x/resources/"));
        assert_eq!(p("http://host/x"), None);
        assert_eq!(p("file://host/x"), None);
        assert_eq!(p("file:///x%2"), None);
    }

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{base}" description="a &amp; b">
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="parameter"><Real start="1.5"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
"#;

    #[test]
    fn rewrites_start_values_and_the_guid() {
        let (guid, starts) = read_starts(XML).unwrap();
        assert_eq!(guid, "{base}");
        assert_eq!(starts.len(), 2);
        let values = BTreeMap::from([("k".to_string(), 1.0 / 3.0), ("z".to_string(), 1.5)]);
        let out = with_starts(XML, &values).unwrap();
        let (guid, starts) = read_starts(&out).unwrap();
        assert_eq!(starts["k"].to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(starts["z"], 1.5);
        let changed = BTreeMap::from([("k".to_string(), 1.0 / 3.0)]);
        assert_eq!(guid, derived_guid("{base}", &changed));
        assert_ne!(guid, "{base}");
        // Everything else is kept.
        assert!(out.contains(r#"description="a &amp; b""#), "{out}");
        assert!(
            out.contains(r#"<Real unit="A" start="3.333333333333333e-1"/>"#),
            "{out}"
        );
        assert_eq!(out.lines().count(), XML.lines().count());
        // The same values: the same description.
        assert_eq!(with_starts(XML, &BTreeMap::new()).unwrap(), XML);
        assert!(with_starts(XML, &BTreeMap::from([("y".to_string(), 1.0)])).is_err());
        assert!(with_starts(XML, &BTreeMap::from([("k".to_string(), f64::NAN)])).is_err());
    }
}

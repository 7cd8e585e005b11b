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

use crate::model::vars::Kind;
use crate::model::{BoxError, Model};
use crate::xml::real;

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

/// Why a model description was not read or rewritten.
#[derive(Debug, thiserror::Error)]
pub enum StartsError {
    /// Not well-formed.
    #[error("{MODEL_DESCRIPTION}")]
    Xml(#[from] quick_xml::Error),
    /// A malformed attribute.
    #[error("{MODEL_DESCRIPTION}")]
    Attribute(#[from] quick_xml::events::attributes::AttrError),
    /// Writing the rewritten one failed.
    #[error("{MODEL_DESCRIPTION}")]
    Write(#[from] std::io::Error),
    /// The rewritten one is not UTF-8.
    #[error("{MODEL_DESCRIPTION}")]
    Utf8(#[from] std::string::FromUtf8Error),
    /// A start value that is not a number.
    #[error("{MODEL_DESCRIPTION}: {name}: start `{value}` is not a number")]
    NotANumber {
        /// The variable.
        name: String,
        /// Its start attribute.
        value: String,
        /// Why it does not parse.
        #[source]
        source: std::num::ParseFloatError,
    },
    /// No `guid` attribute.
    #[error("{MODEL_DESCRIPTION}: no guid")]
    NoGuid,
    /// A value for a variable that has no Real start value.
    #[error("{MODEL_DESCRIPTION}: no Real variable `{0}` with a start value")]
    NoStart(String),
    /// A start value that is NaN or infinite.
    #[error("{name}: start value {value} is not finite")]
    NotFinite {
        /// The variable.
        name: String,
        /// The value.
        value: f64,
    },
}

/// Why [`model_from_description`] made no model (the file is the FMU's modelDescription.xml).
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The resource location is not a `file:` URI.
    #[error(
        "no file: resource location; {0} takes its start values from the FMU's {MODEL_DESCRIPTION}"
    )]
    NoResources(&'static str),
    /// The resources folder is `/`.
    #[error("resource location {} has no parent", .0.display())]
    NoParent(PathBuf),
    /// The file cannot be read.
    #[error("cannot read {path}", path = .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is malformed.
    #[error("{path}", path = .path.display())]
    Starts {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: StartsError,
    },
    /// A Real variable with a start value in the table has none in the file.
    #[error("{path}: {name} has no start value", path = .path.display())]
    NoStart {
        /// The file.
        path: PathBuf,
        /// The variable.
        name: &'static str,
    },
    /// A start value that differs from the model's but cannot be set.
    #[error("{path}: {name} cannot be set", path = .path.display())]
    NoSetter {
        /// The file.
        path: PathBuf,
        /// The variable.
        name: &'static str,
    },
    /// A start value that is NaN or infinite.
    #[error("{path}: {name} = {value} is not finite", path = .path.display())]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// The variable.
        name: &'static str,
        /// The value.
        value: f64,
    },
    /// The model rejected a start value.
    #[error("{path}: {name}", path = .path.display())]
    Rejected {
        /// The file.
        path: PathBuf,
        /// The variable.
        name: &'static str,
        /// The model's reason.
        #[source]
        source: BoxError,
    },
    /// The file's GUID is not the one of its start values.
    #[error("{path}: its guid {found} is not the one of its start values ({expected}): the file \
         was edited or comes from another library; export the FMU again", path = .path.display())]
    Edited {
        /// The file.
        path: PathBuf,
        /// Its GUID.
        found: String,
        /// The GUID of its start values.
        expected: String,
    },
    /// The master passed another GUID.
    #[error("wrong GUID \"{given}\", this FMU has \"{expected}\"")]
    WrongGuid {
        /// The GUID the master passed.
        given: String,
        /// The FMU's.
        expected: String,
    },
}

fn attr(e: &BytesStart, key: &str) -> Result<Option<String>, StartsError> {
    for a in e.attributes() {
        let a = a?;
        if a.key.as_ref() == key {
            let v = a.normalized_value(Default::default())?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

/// The `guid` of a model description and the start value of each `Real` variable that has one.
pub fn read_starts(xml: &str) -> Result<(String, BTreeMap<String, f64>), StartsError> {
    let mut reader = Reader::from_str(xml);
    let mut guid = None;
    let mut current: Option<String> = None;
    let mut starts = BTreeMap::new();
    loop {
        match reader.read_event()? {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                "fmiModelDescription" => guid = attr(&e, "guid")?,
                "ScalarVariable" => current = attr(&e, "name")?,
                "Real" => {
                    if let (Some(name), Some(s)) = (&current, attr(&e, "start")?) {
                        let v: f64 =
                            s.trim().parse().map_err(|source| StartsError::NotANumber {
                                name: name.clone(),
                                value: s.clone(),
                                source,
                            })?;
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
    Ok((guid.ok_or(StartsError::NoGuid)?, starts))
}

/// The model description `xml` of a generic FMU (its GUID the library's) with the start values
/// `values` (Real variables by name, each of which must have a start value) and the GUID derived
/// from those that differ. Everything else is kept byte for byte.
pub fn with_starts(xml: &str, values: &BTreeMap<String, f64>) -> Result<String, StartsError> {
    let (base, old) = read_starts(xml)?;
    if let Some(name) = values.keys().find(|n| !old.contains_key(*n)) {
        return Err(StartsError::NoStart(name.clone()));
    }
    if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(StartsError::NotFinite {
            name: name.clone(),
            value: *v,
        });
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
        let event = reader.read_event()?;
        // The element with attribute `key` set to `value` and the others as they were (raw).
        let replace =
            |e: &BytesStart, key: &str, value: &str| -> Result<BytesStart<'static>, StartsError> {
                let mut out = BytesStart::new(e.name().as_ref().to_string());
                for a in e.attributes() {
                    let a = a?;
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
                        Some(v) => Some(replace(e, "start", &real(*v))?),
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
        writer.write_event(out)?;
    }
    Ok(String::from_utf8(writer.into_inner())?)
}

/// The model [`Model::instantiate`] gives for an FMU whose start values are in its
/// modelDescription.xml: a fresh model with every Real start value of that file (beside
/// `resources`), accepted only when the file's GUID is the one derived from them and the master
/// passed it.
pub fn model_from_description<M: Model>(
    guid: &str,
    resources: Option<&Path>,
) -> Result<M, DescriptionError> {
    let dir = resources.ok_or(DescriptionError::NoResources(M::MODEL_IDENTIFIER))?;
    let path = dir
        .parent()
        .ok_or_else(|| DescriptionError::NoParent(dir.to_path_buf()))?
        .join(MODEL_DESCRIPTION);
    let xml = std::fs::read_to_string(&path).map_err(|source| DescriptionError::Read {
        path: path.clone(),
        source,
    })?;
    let (xml_guid, starts) = read_starts(&xml).map_err(|source| DescriptionError::Starts {
        path: path.clone(),
        source,
    })?;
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
            .ok_or_else(|| DescriptionError::NoStart {
                path: path.clone(),
                name: v.name,
            })?;
        if start.to_bits() == get(&model).to_bits() {
            continue;
        }
        let set = set.ok_or_else(|| DescriptionError::NoSetter {
            path: path.clone(),
            name: v.name,
        })?;
        if !start.is_finite() {
            return Err(DescriptionError::NotFinite {
                path,
                name: v.name,
                value: start,
            });
        }
        set(&mut model, start).map_err(|e| DescriptionError::Rejected {
            path: path.clone(),
            name: v.name,
            source: Box::new(e),
        })?;
        changed.insert(v.name.to_string(), start);
    }
    let expected = derived_guid(M::GUID, &changed);
    if xml_guid != expected {
        return Err(DescriptionError::Edited {
            path,
            found: xml_guid,
            expected,
        });
    }
    if guid != expected {
        return Err(DescriptionError::WrongGuid {
            given: guid.to_string(),
            expected,
        });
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

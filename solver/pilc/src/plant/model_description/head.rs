//! What an FMU is, from the root of its `modelDescription.xml`: the FMI version, its
//! interfaces, its identity and log categories. Read before anything is unpacked or loaded, so
//! that an FMU pilc cannot drive is named for what it is.

use serde::de::IgnoredAny;
use serde::Deserialize;

use super::ModelDescriptionError;
use crate::plant::flat::Flat;

/// The FMI standard of a model description, by its `fmiVersion`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 1.0.
    V1,
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

impl FmiVersion {
    /// Its name, e.g. `FMI 2.0`.
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::V1 => "FMI 1.0",
            FmiVersion::V2 => "FMI 2.0",
            FmiVersion::V3 => "FMI 3.0",
        }
    }

    /// The version of an `fmiVersion` attribute (`2.0`, `3.0`, `3.0.1`, ...), by its major
    /// number.
    pub fn of(attribute: &str) -> Option<Self> {
        match attribute.trim().split('.').next() {
            Some("1") => Some(FmiVersion::V1),
            Some("2") => Some(FmiVersion::V2),
            Some("3") => Some(FmiVersion::V3),
            _ => None,
        }
    }
}

/// The co-simulation interface an FMU declares.
#[derive(Clone, Debug, PartialEq)]
pub struct CoSimulation {
    /// `modelIdentifier`: the library's file name without its suffix.
    pub model_identifier: String,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub once_per_process: bool,
}

/// The root of a model description.
#[derive(Clone, Debug, PartialEq)]
pub struct Head {
    /// Its version.
    pub version: FmiVersion,
    /// `modelName`.
    pub model_name: String,
    /// `guid` (FMI 1.0, 2.0) or `instantiationToken` (FMI 3.0).
    pub guid: String,
    /// `generationTool`, when given.
    pub generation_tool: Option<String>,
    /// Its `CoSimulation` element (FMI 2.0, 3.0), if any.
    pub co_simulation: Option<CoSimulation>,
    /// Whether it declares Model Exchange (FMI 2.0, 3.0; for FMI 1.0: no `Implementation`).
    pub model_exchange: bool,
    /// Whether it declares Scheduled Execution (FMI 3.0).
    pub scheduled_execution: bool,
    /// The names of its `LogCategories`.
    pub log_categories: Vec<String>,
}

#[derive(Deserialize)]
struct XmlHead {
    #[serde(rename = "@fmiVersion")]
    fmi_version: Option<String>,
    #[serde(rename = "@modelName", default)]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: Option<String>,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<XmlCs>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<IgnoredAny>,
    #[serde(rename = "ScheduledExecution")]
    scheduled_execution: Option<IgnoredAny>,
    /// FMI 1.0: present for co-simulation FMUs only.
    #[serde(rename = "Implementation")]
    implementation: Option<IgnoredAny>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<XmlLogCategories>,
}

#[derive(Deserialize)]
struct XmlCs {
    #[serde(rename = "@modelIdentifier", default)]
    model_identifier: String,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: Option<bool>,
}

#[derive(Deserialize)]
struct XmlLogCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<XmlCategory>,
}

#[derive(Deserialize)]
struct XmlCategory {
    #[serde(rename = "@name")]
    name: String,
}

impl Head {
    /// Reads the root of the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, ModelDescriptionError> {
        let root: XmlHead =
            quick_xml::de::from_str(xml).map_err(|e| ModelDescriptionError::Xml(Flat(e)))?;
        let attribute = root.fmi_version.ok_or(ModelDescriptionError::NoVersion)?;
        let version =
            FmiVersion::of(&attribute).ok_or(ModelDescriptionError::UnknownVersion(attribute))?;
        let guid = match version {
            FmiVersion::V3 => root.instantiation_token,
            FmiVersion::V1 | FmiVersion::V2 => root.guid,
        };
        let (co_simulation, model_exchange) = match version {
            // FMI 1.0 has one interface per FMU: co-simulation when `Implementation` is there.
            FmiVersion::V1 => (None, root.implementation.is_none()),
            FmiVersion::V2 | FmiVersion::V3 => (
                root.co_simulation.map(|cs| CoSimulation {
                    model_identifier: cs.model_identifier,
                    once_per_process: cs.once_per_process.unwrap_or(false),
                }),
                root.model_exchange.is_some(),
            ),
        };
        Ok(Self {
            version,
            model_name: root.model_name,
            guid: guid.unwrap_or_default(),
            generation_tool: root.generation_tool,
            co_simulation,
            model_exchange,
            scheduled_execution: root.scheduled_execution.is_some(),
            log_categories: root
                .log_categories
                .map(|c| c.categories.into_iter().map(|c| c.name).collect())
                .unwrap_or_default(),
        })
    }

    /// What the FMU is when pilc cannot drive it (no co-simulation interface of FMI 2.0 or
    /// 3.0), e.g. `an FMI 2.0 FMU for Model Exchange only`; None when pilc can.
    pub fn unsupported(&self) -> Option<String> {
        if self.version == FmiVersion::V1 {
            let interface = if self.model_exchange {
                "Model Exchange"
            } else {
                "Co-Simulation"
            };
            return Some(format!("an FMI 1.0 FMU ({interface})"));
        }
        if self.co_simulation.is_some() {
            return None;
        }
        let offered: Vec<&str> = [
            (self.model_exchange, "Model Exchange"),
            (self.scheduled_execution, "Scheduled Execution"),
        ]
        .into_iter()
        .filter_map(|(has, name)| has.then_some(name))
        .collect();
        let version = self.version.name();
        Some(if offered.is_empty() {
            format!("an {version} FMU that declares no interface")
        } else {
            format!("an {version} FMU for {} only", offered.join(" and "))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(root: &str, children: &str) -> Head {
        Head::parse(&format!(
            "<fmiModelDescription {root}>{children}</fmiModelDescription>"
        ))
        .unwrap()
    }

    #[test]
    fn names_what_an_fmu_is() {
        let me = head(
            r#"fmiVersion="2.0" modelName="M" guid="g""#,
            r#"<ModelExchange modelIdentifier="M"/>"#,
        );
        assert_eq!(
            me.unsupported().as_deref(),
            Some("an FMI 2.0 FMU for Model Exchange only")
        );
        let v1 = head(r#"fmiVersion="1.0" modelName="M" guid="g""#, "");
        assert_eq!(
            v1.unsupported().as_deref(),
            Some("an FMI 1.0 FMU (Model Exchange)")
        );
        let cs3 = head(
            r#"fmiVersion="3.0" modelName="M" instantiationToken="t""#,
            r#"<CoSimulation modelIdentifier="M" canBeInstantiatedOnlyOncePerProcess="true"/>"#,
        );
        assert_eq!(cs3.unsupported(), None);
        assert_eq!(cs3.version, FmiVersion::V3);
        assert_eq!(cs3.guid, "t");
        assert!(cs3.co_simulation.unwrap().once_per_process);
        assert_eq!(FmiVersion::of("3.0.1"), Some(FmiVersion::V3));
    }
}

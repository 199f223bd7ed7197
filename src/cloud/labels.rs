//! Label names: a JSON object mapping label numbers to names, `{"1": "apple", "2": "table"}`.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde_json::Value;

use super::{CloudError, LabelledCloud};

/// Names for segment labels; a label without one is called `label_<n>`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LabelNames {
    names: BTreeMap<u32, String>,
    /// The file the names came from, for errors.
    file: String,
}

/// The entries of a JSON object in file order, duplicates kept (a map would drop them silently).
struct Entries(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EntriesVisitor;
        impl<'de> Visitor<'de> for EntriesVisitor {
            type Value = Entries;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object mapping label numbers to names")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Entries, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry::<String, Value>()? {
                    entries.push(entry);
                }
                Ok(Entries(entries))
            }
        }
        deserializer.deserialize_map(EntriesVisitor)
    }
}

impl LabelNames {
    /// Parses a label-name JSON text; `file` names it in errors.
    ///
    /// Keys must be label numbers in plain decimal (`"12"`, not `"012"` or `"+12"`), values
    /// non-empty strings, and neither may repeat (names identify objects).
    pub fn from_json_str(s: &str, file: &str) -> Result<Self, CloudError> {
        let Entries(entries) = serde_json::from_str(s).map_err(|e| {
            // The location goes in front, like every other error, not after the message too.
            let message = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            CloudError::LabelsJson {
                file: file.to_owned(),
                line: e.line().max(1),
                column: e.column().max(1),
                message: message.strip_suffix(&suffix).unwrap_or(&message).to_owned(),
            }
        })?;
        let mut names: BTreeMap<u32, String> = BTreeMap::new();
        // Which label each name went to: a map, not a scan of `names`, for 10^5 labels.
        let mut labels_of: std::collections::HashMap<String, u32> =
            std::collections::HashMap::new();
        for (key, value) in entries {
            let label = key
                .parse::<u32>()
                .ok()
                .filter(|label| label.to_string() == key)
                .ok_or_else(|| CloudError::BadLabelKey {
                    file: file.to_owned(),
                    key: key.clone(),
                })?;
            let name = match value {
                Value::String(name) if !name.trim().is_empty() => name,
                other => {
                    return Err(CloudError::BadLabelName {
                        file: file.to_owned(),
                        key,
                        found: describe(&other),
                    });
                }
            };
            if names.contains_key(&label) {
                return Err(CloudError::DuplicateLabelKey {
                    file: file.to_owned(),
                    key,
                });
            }
            if let Some(&first) = labels_of.get(&name) {
                return Err(CloudError::DuplicateLabelName {
                    file: file.to_owned(),
                    name,
                    first,
                    second: label,
                });
            }
            labels_of.insert(name.clone(), label);
            names.insert(label, name);
        }
        Ok(Self {
            names,
            file: file.to_owned(),
        })
    }

    /// Names made in memory (by a segmenter, say); `origin` is what errors call their source.
    pub fn new(names: BTreeMap<u32, String>, origin: &str) -> Self {
        Self {
            names,
            file: origin.to_owned(),
        }
    }

    /// The label-name file for these names: one JSON object, labels ascending, one per line.
    pub fn to_json(&self) -> String {
        let entries: Vec<String> = self
            .names
            .iter()
            .map(|(label, name)| {
                let key = serde_json::to_string(&label.to_string()).unwrap_or_default();
                let value = serde_json::to_string(name).unwrap_or_default();
                format!("  {key}: {value}")
            })
            .collect();
        if entries.is_empty() {
            return "{}\n".to_owned();
        }
        format!("{{\n{}\n}}\n", entries.join(",\n"))
    }

    /// Reads a label-name JSON file.
    pub fn from_path(path: &Path) -> Result<Self, CloudError> {
        let file = path.display().to_string();
        let text = crate::limits::read_json(path, crate::limits::LABELS).map_err(|source| {
            CloudError::Io {
                file: file.clone(),
                source,
            }
        })?;
        Self::from_json_str(&text, &file)
    }

    /// The name of `label`: its given name, or `label_<n>`.
    pub fn name(&self, label: u32) -> String {
        self.names
            .get(&label)
            .cloned()
            .unwrap_or_else(|| format!("label_{label}"))
    }

    /// The labels that have names, ascending, with their names.
    pub fn named(&self) -> &BTreeMap<u32, String> {
        &self.names
    }

    /// Checks that every named label has points in `cloud` (read from `cloud_file`).
    ///
    /// This check lives here rather than in the readers because only the pairing of a cloud with a
    /// label-name file makes a missing segment an error: a name for a segment that is not there
    /// means the files do not belong together, or a label number is wrong.
    pub fn check_segments(
        &self,
        cloud: &LabelledCloud,
        cloud_file: &str,
    ) -> Result<(), CloudError> {
        let present: std::collections::BTreeSet<u32> = cloud.labels.iter().copied().collect();
        match self
            .names
            .iter()
            .find(|(label, _)| !present.contains(label))
        {
            Some((&label, name)) => Err(CloudError::EmptySegment {
                file: self.file.clone(),
                label,
                name: name.clone(),
                cloud: cloud_file.to_owned(),
            }),
            None => Ok(()),
        }
    }
}

/// What a JSON value is, for messages.
fn describe(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "an empty string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

//! Label names: a JSON object mapping label numbers to names, `{"1": "apple", "2": "table"}`.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use jsonc_parser::CollectOptions;
use jsonc_parser::ast;
use jsonc_parser::common::Ranged;

use super::{CloudError, LabelledCloud, Location};

/// Names for segment labels; a label without one is called `label_<n>`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LabelNames {
    names: BTreeMap<u32, String>,
    /// Where each label's key is in the file (empty for names made in memory), for errors.
    places: BTreeMap<u32, Location>,
    /// The file the names came from, for errors.
    file: String,
}

/// Line and column (1-based, in characters) of byte offsets asked for in ascending order, so
/// that locating every entry of a one-line file of 10^5 labels stays linear.
struct Cursor<'t> {
    text: &'t str,
    offset: usize,
    line: usize,
    column: usize,
}

impl<'t> Cursor<'t> {
    fn new(text: &'t str) -> Self {
        Self {
            text,
            offset: 0,
            line: 1,
            column: 1,
        }
    }

    /// Where `offset` is; an offset before the last one asked for starts again from the top.
    fn at(&mut self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        if offset < self.offset {
            *self = Self::new(self.text);
        }
        for c in self.text.get(self.offset..offset).unwrap_or("").chars() {
            if c == '\n' {
                self.line += 1;
                self.column = 1;
            } else {
                self.column += 1;
            }
        }
        self.offset = offset;
        Location::Line {
            line: self.line,
            column: self.column,
        }
    }
}

impl LabelNames {
    /// Parses a label-name JSON text; `file` names it in errors, each with its line:column.
    ///
    /// Keys must be label numbers in plain decimal (`"12"`, not `"012"` or `"+12"`), values
    /// non-empty strings, and neither may repeat (names identify objects). The text is read by
    /// `jsonc-parser` in strict mode, as scene files are: unlike serde_json it keeps the byte range
    /// of every key and value, which the errors point at.
    pub fn from_json_str(s: &str, file: &str) -> Result<Self, CloudError> {
        let mut cursor = Cursor::new(s);
        let bad_json =
            |cursor: &mut Cursor, offset: usize, message: String| CloudError::LabelsJson {
                file: file.to_owned(),
                at: cursor.at(offset),
                message,
            };
        let root = jsonc_parser::parse_to_ast(
            s,
            &CollectOptions::default(),
            &secc_model::limits::strict_json(),
        )
        .map_err(|e| {
            let message = e.kind().to_string();
            bad_json(&mut cursor, e.range().start, lowercase_first(&message))
        })?
        .value;
        let object = match root {
            Some(ast::Value::Object(object)) => object,
            Some(other) => {
                let found = describe(&other);
                return Err(bad_json(
                    &mut cursor,
                    other.range().start,
                    format!("expected an object mapping label numbers to names, found {found}"),
                ));
            }
            None => {
                return Err(bad_json(
                    &mut cursor,
                    s.len(),
                    "the file holds no JSON value".to_owned(),
                ));
            }
        };
        let mut names: BTreeMap<u32, String> = BTreeMap::new();
        let mut places: BTreeMap<u32, Location> = BTreeMap::new();
        // Which label each name went to: a map, not a scan of `names`, for 10^5 labels.
        let mut labels_of: HashMap<String, u32> = HashMap::new();
        for property in &object.properties {
            let key = property.name.as_str();
            let at = cursor.at(property.name.range().start);
            let label = key
                .parse::<u32>()
                .ok()
                .filter(|label| label.to_string() == key)
                .ok_or_else(|| CloudError::BadLabelKey {
                    file: file.to_owned(),
                    at,
                    key: key.to_owned(),
                })?;
            let name = match &property.value {
                ast::Value::StringLit(name) if !name.value.trim().is_empty() => {
                    name.value.to_string()
                }
                other => {
                    return Err(CloudError::BadLabelName {
                        file: file.to_owned(),
                        at: cursor.at(other.range().start),
                        key: key.to_owned(),
                        found: describe(other),
                    });
                }
            };
            if let Some(&first_at) = places.get(&label) {
                return Err(CloudError::DuplicateLabelKey {
                    file: file.to_owned(),
                    at,
                    key: key.to_owned(),
                    first_at,
                });
            }
            if let Some(&first) = labels_of.get(&name) {
                return Err(CloudError::DuplicateLabelName {
                    file: file.to_owned(),
                    at,
                    name,
                    first,
                    first_at: places[&first],
                    second: label,
                });
            }
            labels_of.insert(name.clone(), label);
            names.insert(label, name);
            places.insert(label, at);
        }
        Ok(Self {
            names,
            places,
            file: file.to_owned(),
        })
    }

    /// Names made in memory (by a segmenter, say); `origin` is what errors call their source.
    pub fn new(names: BTreeMap<u32, String>, origin: &str) -> Self {
        Self {
            names,
            places: BTreeMap::new(),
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
        let text =
            secc_model::limits::read_json(path, secc_model::limits::LABELS).map_err(|source| {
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

    /// Where `label` is named, for messages: `file:line:column`, or the file (or origin) alone
    /// when the names were not read from a file or `label` has no entry.
    pub fn place(&self, label: u32) -> String {
        match self.places.get(&label) {
            Some(at) => format!("{}:{at}", self.file),
            None => self.file.clone(),
        }
    }

    /// Where `label` is named, as a place: its key's line and column in the label-name file,
    /// or the file (or origin) alone, as [`LabelNames::place`] says it.
    pub fn loc(&self, label: u32) -> secc_model::loc::Loc {
        match self.places.get(&label) {
            Some(Location::Line { line, column }) => {
                secc_model::loc::Loc::line_column(&self.file, *line, *column)
            }
            _ => secc_model::loc::Loc::file(&self.file),
        }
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
                place: self.place(label),
                label,
                name: name.clone(),
                cloud: cloud_file.to_owned(),
            }),
            None => Ok(()),
        }
    }
}

/// What a JSON value is, for messages.
fn describe(value: &ast::Value) -> &'static str {
    match value {
        ast::Value::NullKeyword(_) => "null",
        ast::Value::BooleanLit(_) => "a boolean",
        ast::Value::NumberLit(_) => "a number",
        ast::Value::StringLit(_) => "an empty string",
        ast::Value::Array(_) => "an array",
        ast::Value::Object(_) => "an object",
    }
}

/// `Trailing comma` -> `trailing comma`: the message follows a colon.
fn lowercase_first(message: &str) -> String {
    let mut chars = message.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

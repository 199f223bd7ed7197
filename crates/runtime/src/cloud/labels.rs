//! Label names: a JSON object mapping label numbers to names, `{"1": "apple", "2": "table"}`.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use std::ops::Range;
use std::sync::Arc;

use jsonc_parser::CollectOptions;
use jsonc_parser::ast;
use jsonc_parser::common::Ranged;
use secc_model::loc::{Loc, line_column_of};

use super::{CloudError, CloudErrorKind, LabelledCloud};

/// Names for segment labels; a label without one is called `label_<n>`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LabelNames {
    names: BTreeMap<u32, String>,
    /// Where each label's key is in `text` (empty for names made in memory), for errors.
    places: BTreeMap<u32, Range<usize>>,
    /// The text the names were read from, shared with the errors that draw it.
    text: Option<Arc<str>>,
    /// The file the names came from, for errors.
    file: String,
}

impl LabelNames {
    /// Parses a label-name JSON text; `file` names it in errors, each placed in the text.
    ///
    /// Keys must be label numbers in plain decimal (`"12"`, not `"012"` or `"+12"`), values
    /// non-empty strings, and neither may repeat (names identify objects). The text is read by
    /// `jsonc-parser` in strict mode, as scene files are: unlike serde_json it keeps the byte range
    /// of every key and value, which the errors point at.
    pub fn from_json_str(s: &str, file: &str) -> Result<Self, CloudError> {
        let text: Arc<str> = Arc::from(s);
        let error = |kind: CloudErrorKind, span: Range<usize>| {
            CloudError::new(kind, Loc::in_text(file, text.clone(), span))
        };
        let bad_json = |span: Range<usize>, message: String| {
            error(CloudErrorKind::LabelsJson { message }, span)
        };
        let root = jsonc_parser::parse_to_ast(
            s,
            &CollectOptions::default(),
            &secc_model::limits::strict_json(),
        )
        .map_err(|e| {
            let message = e.kind().to_string();
            bad_json(e.range().start..e.range().end, lowercase_first(&message))
        })?
        .value;
        let object = match root {
            Some(ast::Value::Object(object)) => object,
            Some(other) => {
                let found = describe(&other);
                return Err(bad_json(
                    span_of(&other),
                    format!("expected an object mapping label numbers to names, found {found}"),
                ));
            }
            None => {
                return Err(bad_json(
                    s.len()..s.len(),
                    "the file holds no JSON value".to_owned(),
                ));
            }
        };
        let mut names: BTreeMap<u32, String> = BTreeMap::new();
        let mut places: BTreeMap<u32, Range<usize>> = BTreeMap::new();
        // Which label each name went to: a map, not a scan of `names`, for 10^5 labels.
        let mut labels_of: HashMap<String, u32> = HashMap::new();
        // Line and column of an earlier key, for the message: computed only for an error.
        let line_column = |span: &Range<usize>| line_column_of(s, span.start);
        for property in &object.properties {
            let key = property.name.as_str();
            let at = span_of(&property.name);
            let label = key
                .parse::<u32>()
                .ok()
                .filter(|label| label.to_string() == key)
                .ok_or_else(|| {
                    let kind = CloudErrorKind::BadLabelKey {
                        key: key.to_owned(),
                    };
                    error(kind, at.clone())
                })?;
            let name = match &property.value {
                ast::Value::StringLit(name) if !name.value.trim().is_empty() => {
                    name.value.to_string()
                }
                other => {
                    let kind = CloudErrorKind::BadLabelName {
                        key: key.to_owned(),
                        found: describe(other),
                    };
                    return Err(error(kind, span_of(other)));
                }
            };
            if let Some(first_at) = places.get(&label) {
                let (first_line, first_column) = line_column(first_at);
                let kind = CloudErrorKind::DuplicateLabelKey {
                    key: key.to_owned(),
                    first_line,
                    first_column,
                };
                return Err(error(kind, at));
            }
            if let Some(&first) = labels_of.get(&name) {
                let (first_line, first_column) = line_column(&places[&first]);
                let kind = CloudErrorKind::DuplicateLabelName {
                    name,
                    first,
                    first_line,
                    first_column,
                    second: label,
                };
                return Err(error(kind, at));
            }
            labels_of.insert(name.clone(), label);
            names.insert(label, name);
            places.insert(label, at);
        }
        Ok(Self {
            names,
            places,
            text: Some(text),
            file: file.to_owned(),
        })
    }

    /// Names made in memory (by a segmenter, say); `origin` is what errors call their source.
    pub fn new(names: BTreeMap<u32, String>, origin: &str) -> Self {
        Self {
            names,
            places: BTreeMap::new(),
            text: None,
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
        let text = secc_model::limits::read_json(path, secc_model::limits::LABELS)
            .map_err(|source| CloudError::new(CloudErrorKind::Io { source }, Loc::file(&file)))?;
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
        self.loc(label).to_string()
    }

    /// Where `label` is named: its key in the label-name file's text, or the file (or origin)
    /// alone when the names were not read from a file or `label` has no entry.
    pub fn loc(&self, label: u32) -> Loc {
        match (self.places.get(&label), &self.text) {
            (Some(span), Some(text)) => Loc::in_text(&self.file, text.clone(), span.clone()),
            _ => Loc::file(&self.file),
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
            Some((&label, name)) => {
                let kind = CloudErrorKind::EmptySegment {
                    label,
                    name: name.clone(),
                    cloud: cloud_file.to_owned(),
                };
                Err(CloudError::new(kind, self.loc(label)))
            }
            None => Ok(()),
        }
    }
}

/// The byte range of a JSON node.
fn span_of(node: &impl Ranged) -> Range<usize> {
    let range = node.range();
    range.start..range.end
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

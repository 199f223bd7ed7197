//! Expectations an ontology's author writes next to it (`secc test CASES.json`): in this scene,
//! with this main, this action must be permitted, denied (at this layer) or unknown, perhaps
//! with these objects bound.
//!
//! ```json
//! {"ontology": "kitchen.sec",
//!  "cases": [{"scene": "scenes/kitchen.json", "main": "cup", "action": "wipe", "expect": "permitted"},
//!            {"scene": "scenes/kitchen.json", "main": "soup", "action": "push", "expect": "denied", "layer": "knowledge"}]}
//! ```
//!
//! Paths are relative to the cases file. This module reads the file and judges one verdict
//! against one case; loading scenes and printing is the caller's (the CLI's) part.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use secc_model::loc::{Loc, Located};

use serde::Deserialize;

use super::{ActionVerdict, Stage, VerdictKind};

/// A cases file, read.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseFile {
    /// The ontology the cases are about, resolved against the file's folder (`None`: the
    /// shipped one).
    pub ontology: Option<PathBuf>,
    /// The cases, in file order.
    pub cases: Vec<Case>,
}

/// One expectation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// What to call it in the output (default: `main action`).
    #[serde(default)]
    pub name: Option<String>,
    /// The scene file or cloud, resolved against the cases file's folder.
    pub scene: PathBuf,
    /// The label-name file of a labelled cloud, resolved like `scene`.
    #[serde(default)]
    pub labels: Option<PathBuf>,
    /// The main object's id.
    pub main: String,
    /// The action: its identifier or display name.
    pub action: String,
    /// The primary object, fixed as `secc afford --primary` fixes it.
    #[serde(default)]
    pub primary: Option<String>,
    /// The secondary object, fixed likewise.
    #[serde(default)]
    pub secondary: Option<String>,
    /// The verdict expected.
    pub expect: Expect,
    /// For a denial, where it must come from.
    #[serde(default)]
    pub layer: Option<Layer>,
    /// Objects the verdict's binding must hold, by role reference: `{"primary": "board",
    /// "support(main)": "table"}`.
    #[serde(default)]
    pub binding: BTreeMap<String, String>,
}

impl Case {
    /// How the output names the case.
    pub fn title(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{} {}", self.action, self.main))
    }
}

/// A verdict a case expects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Expect {
    /// `"permitted"`.
    Permitted,
    /// `"denied"`.
    Denied,
    /// `"unknown"`: the scene does not state what the action needs to know.
    Unknown,
}

impl Expect {
    fn kind(self) -> VerdictKind {
        match self {
            Expect::Permitted => VerdictKind::Permitted,
            Expect::Denied => VerdictKind::Denied,
            Expect::Unknown => VerdictKind::Unknown,
        }
    }
}

/// Where a denial comes from: `1`, `2` or `"knowledge"` (a need stated false, or a veto).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(try_from = "serde_json::Value")]
pub enum Layer {
    /// Layer 1: binding, the SEC's first column, `require`, the tool.
    One,
    /// Layer 2: topologies.
    Two,
    /// Object knowledge.
    Knowledge,
}

impl TryFrom<serde_json::Value> for Layer {
    type Error = String;
    fn try_from(value: serde_json::Value) -> Result<Self, String> {
        match value {
            serde_json::Value::Number(n) if n.as_u64() == Some(1) => Ok(Layer::One),
            serde_json::Value::Number(n) if n.as_u64() == Some(2) => Ok(Layer::Two),
            serde_json::Value::String(s) if s == "knowledge" => Ok(Layer::Knowledge),
            other => Err(format!("`layer` is 1, 2 or \"knowledge\", not {other}")),
        }
    }
}

impl Layer {
    fn of(stage: Stage) -> Layer {
        match stage.layer() {
            Some(1) => Layer::One,
            Some(_) => Layer::Two,
            None => Layer::Knowledge,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Layer::One => "at layer 1",
            Layer::Two => "at layer 2",
            Layer::Knowledge => "by knowledge",
        }
    }
}

/// The file layout: `ontology` is optional.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    ontology: Option<PathBuf>,
    cases: Vec<Case>,
}

/// Why a cases file could not be read: a cause at a place in it.
pub type CaseFileError = Located<CaseFileErrorKind>;

/// What can be wrong with a cases file: one variant a cause.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CaseFileErrorKind {
    /// The file could not be read.
    #[error("cannot read the cases file: {source}")]
    #[diagnostic(code(cases_io), help("{}", secc_model::limits::hint(.source)))]
    Io {
        /// The file, as given.
        file: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a cases file.
    #[error("{message}")]
    #[diagnostic(
        code(cases_bad_file),
        help(
            "a cases file is `{{\"cases\": [{{\"scene\": \"s.json\", \"main\": \"cup\", \"action\": \"push\", \"expect\": \"permitted\"}}]}}`; see docs/authoring.md, \"Test it\""
        )
    )]
    Json {
        /// What is wrong, as the JSON reader says it (without its position).
        message: String,
    },
    /// A case gives a `layer` but does not expect a denial.
    #[error("`cases[{index}]` gives a `layer` but does not expect `denied`")]
    #[diagnostic(
        code(cases_layer_without_denial),
        help("a layer says where a denial comes from: drop it, or expect `denied`")
    )]
    LayerWithoutDenial {
        /// The case, from 0.
        index: usize,
    },

    /// The file lists no case: a test that tests nothing would pass.
    #[error("no cases")]
    #[diagnostic(code(cases_empty), help("add a case to `cases`"))]
    Empty,
}

impl CaseFile {
    /// Reads a cases file; its paths are resolved against its folder.
    // The error is a place (`Loc`) and a cause, returned once per file: not worth a box.
    #[allow(clippy::result_large_err)]
    pub fn from_path(path: &Path) -> Result<CaseFile, CaseFileError> {
        let file = path.display().to_string();
        let text =
            secc_model::limits::read_json(path, secc_model::limits::SCENE).map_err(|source| {
                Located::new(
                    CaseFileErrorKind::Io {
                        file: file.clone(),
                        source,
                    },
                    Loc::file(&file),
                )
            })?;
        let base = path.parent().unwrap_or(Path::new(""));
        CaseFile::from_json_str(&text, &file, base)
    }

    /// Parses a cases file's text; `file` names it in errors, `base` is the folder its paths
    /// are relative to.
    #[allow(clippy::result_large_err)]
    pub fn from_json_str(text: &str, file: &str, base: &Path) -> Result<CaseFile, CaseFileError> {
        // Shared by the error's place, so the renderer draws the value in the file's lines.
        let shared = || Arc::<str>::from(text);
        // A value found again in the text, or (never for a file serde accepted) the file.
        let place = |span: Option<std::ops::Range<usize>>| match span {
            Some(span) => Loc::in_text(file, shared(), span),
            None => Loc::file(file),
        };
        let raw: RawFile = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let offset = offset_of(text, e.line(), e.column());
            Located::new(
                CaseFileErrorKind::Json {
                    message: message.strip_suffix(&suffix).unwrap_or(&message).to_owned(),
                },
                Loc::in_text(file, shared(), offset..offset),
            )
        })?;
        if raw.cases.is_empty() {
            let span = span_at(text, &[Step::Key("cases")]);
            return Err(Located::new(
                CaseFileErrorKind::Empty,
                place(span).with_path("cases"),
            ));
        }
        if let Some(index) = raw
            .cases
            .iter()
            .position(|c| c.layer.is_some() && c.expect != Expect::Denied)
        {
            let steps = [Step::Key("cases"), Step::Index(index), Step::Key("layer")];
            return Err(Located::new(
                CaseFileErrorKind::LayerWithoutDenial { index },
                place(span_at(text, &steps)).with_path(format!("cases[{index}].layer")),
            ));
        }
        let at = |p: PathBuf| if p.is_absolute() { p } else { base.join(p) };
        Ok(CaseFile {
            ontology: raw.ontology.map(at),
            cases: raw
                .cases
                .into_iter()
                .map(|mut case| {
                    case.scene = at(case.scene);
                    case.labels = case.labels.map(at);
                    case
                })
                .collect(),
        })
    }
}

/// The byte offset of serde_json's 1-based `line` and `column` (a column counts bytes; 0 is
/// before the line's first byte, as serde_json reports an error at a line's end).
fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1)).min(text.len())
}

/// One step of a path into a JSON document.
enum Step<'s> {
    Key(&'s str),
    Index(usize),
}

/// The byte range of the value at `steps` in `text`, read again with byte ranges (serde_json
/// keeps none) once serde has accepted it; `None` if it is not there.
fn span_at(text: &str, steps: &[Step<'_>]) -> Option<std::ops::Range<usize>> {
    use jsonc_parser::ast::Value;
    use jsonc_parser::common::Ranged;
    let parsed = jsonc_parser::parse_to_ast(
        text,
        &jsonc_parser::CollectOptions::default(),
        &secc_model::limits::strict_json(),
    )
    .ok()?;
    let mut value = parsed.value.as_ref()?;
    for step in steps {
        value = match (step, value) {
            (Step::Key(key), Value::Object(object)) => &object.get(key)?.value,
            (Step::Index(i), Value::Array(array)) => array.elements.get(*i)?,
            _ => return None,
        };
    }
    let range = value.range();
    Some(range.start..range.end)
}

/// How a verdict measured up to its case.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Judgement {
    /// It is what the case expects.
    Passed,
    /// It is not: what differs, in words (`expected permitted, got denied at layer 2`).
    Failed(String),
}

/// Judges `verdict` (of `case.action` on `case.main`) against `case`.
pub fn judge(case: &Case, verdict: &ActionVerdict<'_>) -> Judgement {
    let kind = verdict.kind();
    let got = match verdict.denial() {
        Some(denial) => format!("denied {}", Layer::of(denial.stage()).describe()),
        None => kind.name().to_owned(),
    };
    if kind != case.expect.kind() {
        return Judgement::Failed(format!("expected {}, got {got}", case.expect.kind().name()));
    }
    if let Some(layer) = case.layer {
        let stage = verdict.denial().map(|d| Layer::of(d.stage()));
        if stage != Some(layer) {
            return Judgement::Failed(format!("expected denied {}, got {got}", layer.describe()));
        }
    }
    let bound: BTreeMap<String, String> = verdict.bound_ids();
    for (role, object) in &case.binding {
        match bound.get(role) {
            Some(found) if found == object => {}
            Some(found) => {
                return Judgement::Failed(format!(
                    "expected {role} `{object}`, got {role} `{found}`"
                ));
            }
            None => {
                return Judgement::Failed(format!(
                    "expected {role} `{object}`, but the verdict binds no {role}"
                ));
            }
        }
    }
    Judgement::Passed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> CaseFileError {
        CaseFile::from_json_str(text, "c.json", Path::new("")).expect_err("refused")
    }

    #[test]
    fn a_bad_field_is_placed_where_serde_stopped() {
        let err = error("{\"cases\": [\n  {\"scene\": \"s.json\", \"expcet\": 1}]}");
        assert!(
            matches!(&err.kind, CaseFileErrorKind::Json { message } if message.starts_with("unknown field `expcet`")),
            "{err:?}"
        );
        assert_eq!(err.at.line(), Some(2));
        // Where serde stopped: line 2 column 30, the closing quote of the key.
        assert!(
            err.one_line()
                .starts_with("c.json:2:30: unknown field `expcet`"),
            "{}",
            err.one_line()
        );
        // The message is the cause alone: the place is `at`'s.
        assert!(!err.to_string().contains("line"), "{err}");
    }

    #[test]
    fn an_empty_list_and_a_stray_layer_are_placed_at_their_values() {
        let err = error("{\"cases\":\n  []}");
        assert!(matches!(err.kind, CaseFileErrorKind::Empty));
        assert_eq!(err.one_line(), "c.json:2:3: no cases");
        assert_eq!(err.at.path.as_deref(), Some("cases"));
        assert_eq!(err.at.span, Some(12..14));

        let case = r#"{"scene": "s.json", "main": "cup", "action": "push", "expect": "#;
        let text = format!(
            "{{\"cases\": [\n{case}\"denied\", \"layer\": 1}},\n{case}\"permitted\", \"layer\": 2}}]}}"
        );
        let err = error(&text);
        assert!(matches!(
            err.kind,
            CaseFileErrorKind::LayerWithoutDenial { index: 1 }
        ));
        let column = case.len() + r#""permitted", "layer": "#.len() + 1;
        assert_eq!(
            err.one_line(),
            format!("c.json:3:{column}: `cases[1]` gives a `layer` but does not expect `denied`")
        );
        assert_eq!(err.at.path.as_deref(), Some("cases[1].layer"));
    }

    #[test]
    fn an_unreadable_file_names_itself() {
        let err = CaseFile::from_path(Path::new("no/such/cases.json")).expect_err("no file");
        assert!(matches!(err.kind, CaseFileErrorKind::Io { .. }));
        assert_eq!(err.at, Loc::file("no/such/cases.json"));
        let code = miette::Diagnostic::code(&err).map(|c| c.to_string());
        assert_eq!(code.as_deref(), Some("cases_io"));
    }
}

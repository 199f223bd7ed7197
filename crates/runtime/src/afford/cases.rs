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

/// Why a cases file could not be read.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum CaseFileError {
    /// The file could not be read.
    #[error("cannot read `{file}`: {source}")]
    #[diagnostic(code(secc::cases::io), help("{}", secc_model::limits::hint(.source)))]
    Io {
        /// The file.
        file: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a cases file.
    #[error("{file}:{line}:{column}: {message}")]
    #[diagnostic(
        code(secc::cases::bad_file),
        help(
            "a cases file is `{{\"cases\": [{{\"scene\": \"s.json\", \"main\": \"cup\", \"action\": \"push\", \"expect\": \"permitted\"}}]}}`; see docs/authoring.md, \"Test it\""
        )
    )]
    Json {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A case gives a `layer` but does not expect a denial.
    #[error("{file}: `cases[{index}]` gives a `layer` but does not expect `denied`")]
    #[diagnostic(
        code(secc::cases::layer_without_denial),
        help("a layer says where a denial comes from: drop it, or expect `denied`")
    )]
    LayerWithoutDenial {
        /// The file.
        file: String,
        /// The case, from 0.
        index: usize,
    },

    /// The file lists no case: a test that tests nothing would pass.
    #[error("{file}: no cases")]
    #[diagnostic(code(secc::cases::empty), help("add a case to `cases`"))]
    Empty {
        /// The file.
        file: String,
    },
}

impl CaseFile {
    /// Reads a cases file; its paths are resolved against its folder.
    pub fn from_path(path: &Path) -> Result<CaseFile, CaseFileError> {
        let file = path.display().to_string();
        let text =
            secc_model::limits::read_json(path, secc_model::limits::SCENE).map_err(|source| {
                CaseFileError::Io {
                    file: file.clone(),
                    source,
                }
            })?;
        let base = path.parent().unwrap_or(Path::new(""));
        CaseFile::from_json_str(&text, &file, base)
    }

    /// Parses a cases file's text; `file` names it in errors, `base` is the folder its paths
    /// are relative to.
    pub fn from_json_str(text: &str, file: &str, base: &Path) -> Result<CaseFile, CaseFileError> {
        let raw: RawFile = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            CaseFileError::Json {
                file: file.to_owned(),
                line: e.line().max(1),
                column: e.column().max(1),
                message: message.strip_suffix(&suffix).unwrap_or(&message).to_owned(),
            }
        })?;
        if raw.cases.is_empty() {
            return Err(CaseFileError::Empty {
                file: file.to_owned(),
            });
        }
        if let Some(index) = raw
            .cases
            .iter()
            .position(|c| c.layer.is_some() && c.expect != Expect::Denied)
        {
            return Err(CaseFileError::LayerWithoutDenial {
                file: file.to_owned(),
                index,
            });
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

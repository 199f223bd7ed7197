//! Every error of secc, the front end's and the runtime's, is rendered here: for people with
//! miette's graphical handler and secc's one theme ([`human`], feature `render`; the caller
//! decides colour and width: the CLI from the terminal and `NO_COLOR`, snapshots with
//! neither), and for machines as one JSON object ([`json`]).

use crate::loc::Loc;

/// How to draw a diagnostic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// ANSI colours (a terminal that did not ask for `NO_COLOR`).
    pub color: bool,
    /// Line width to wrap at.
    pub width: usize,
}

impl Style {
    /// No colour, 100 columns: files, pipes, snapshots.
    pub const PLAIN: Style = Style {
        color: false,
        width: 100,
    };
}

/// Renders one diagnostic, with its labelled source when it has one.
#[cfg(feature = "render")]
pub fn human(diagnostic: &dyn miette::Diagnostic, style: Style) -> String {
    let theme = if style.color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    // Links as text (`bad_cell (docs/errors.md#bad_cell)`): the target is a path in secc's
    // tree, not a web address a terminal could open.
    let handler = miette::GraphicalReportHandler::new_themed(theme)
        .with_width(style.width)
        .with_links(false);
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = handler.render_report(&mut out, diagnostic);
    out
}

/// One error as a JSON object for editors and CI: `code`, `severity`, `message`, `help`,
/// `docs` (its section of `docs/errors.md`), and the place: `file`, `line`, `column` (1-based,
/// `null` when the place has none) and `path` (into the input's structure, or `null`).
pub fn json(diagnostic: &dyn miette::Diagnostic, at: Option<&Loc>) -> serde_json::Value {
    let code = diagnostic.code().map(|c| c.to_string());
    let severity = match diagnostic.severity() {
        Some(miette::Severity::Warning) => "warning",
        Some(miette::Severity::Advice) => "advice",
        _ => "error",
    };
    serde_json::json!({
        "code": code,
        "severity": severity,
        "message": diagnostic.to_string(),
        "help": diagnostic.help().map(|h| h.to_string()),
        "docs": diagnostic.url().map(|u| u.to_string()),
        "file": at.map(|a| a.file.clone()),
        "line": at.and_then(Loc::line),
        "column": at.and_then(Loc::column),
        "path": at.and_then(|a| a.path.clone()),
    })
}

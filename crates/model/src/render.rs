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

/// [`human`], for an error at `at`: when the error draws no source of its own (its place has no
/// text: a file that could not be read, a byte of binary data, a command-line flag), the place
/// is written before the message (`cloud.pcd (at point 12, field x): not a finite number`), so
/// every rendered error says where it is, exactly once.
#[cfg(feature = "render")]
pub fn human_at(diagnostic: &dyn miette::Diagnostic, at: Option<&Loc>, style: Style) -> String {
    match at {
        Some(at) if diagnostic.labels().is_none() => human(&Placed { diagnostic, at }, style),
        _ => human(diagnostic, style),
    }
}

/// A diagnostic with its place written before its message.
#[cfg(feature = "render")]
struct Placed<'a> {
    diagnostic: &'a dyn miette::Diagnostic,
    at: &'a Loc,
}

#[cfg(feature = "render")]
impl std::fmt::Debug for Placed<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self.diagnostic, f)
    }
}

#[cfg(feature = "render")]
impl std::fmt::Display for Placed<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.diagnostic)
    }
}

#[cfg(feature = "render")]
impl std::error::Error for Placed<'_> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.diagnostic.source()
    }
}

#[cfg(feature = "render")]
impl miette::Diagnostic for Placed<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.diagnostic.code()
    }

    fn severity(&self) -> Option<miette::Severity> {
        self.diagnostic.severity()
    }

    fn help<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.diagnostic.help()
    }

    fn url<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.diagnostic.url()
    }

    fn related<'b>(&'b self) -> Option<Box<dyn Iterator<Item = &'b dyn miette::Diagnostic> + 'b>> {
        self.diagnostic.related()
    }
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

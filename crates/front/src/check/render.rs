//! A report's diagnostics for people (through `secc_model::render`, feature `render`) and
//! for machines (JSON).

use super::Diagnostic;
#[cfg(feature = "render")]
use super::Report;
#[cfg(feature = "render")]
pub use secc_model::render::Style;

/// [`Report`]'s diagnostics rendered one at a time: `emit` gets each, so a report of thousands
/// is never held whole (`secc check` writes each to standard error as it comes).
#[cfg(feature = "render")]
pub fn human_each(report: &Report, style: Style, mut emit: impl FnMut(&str)) {
    for d in &report.diagnostics {
        emit(&secc_model::render::human(d, style));
    }
}

/// All of a report's diagnostics rendered in one string (snapshots, tests).
#[cfg(feature = "render")]
pub fn human(report: &Report, style: Style) -> String {
    let mut out = String::new();
    human_each(report, style, |text| out.push_str(text));
    out
}

/// One diagnostic as a JSON object for editors and CI: `secc_model::render::json`, the shape
/// of every error of secc, placed at the diagnostic's line and column.
pub fn json(d: &Diagnostic) -> serde_json::Value {
    let (line, column) = d.line_column();
    let at = secc_model::loc::Loc::line_column(d.file.name.to_string(), line, column);
    secc_model::render::json(d, Some(&at))
}

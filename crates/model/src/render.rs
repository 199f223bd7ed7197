//! Diagnostics for people: miette's graphical handler with secc's one theme. Every error of
//! secc (the front end's and the runtime's) renders here; the caller decides colour and width
//! (the CLI from the terminal and `NO_COLOR`, snapshots with neither).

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

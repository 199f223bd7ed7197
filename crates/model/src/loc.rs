//! Where in an input a problem is, and the one error shape of the runtime: [`Located`], a cause
//! (`kind`, one enum variant a cause with its code and help) at a place ([`Loc`]).
//!
//! The message text never carries the place. Rendered, the place is shown exactly once: when it
//! has text, miette draws it (the file, line and column above the source with the value
//! underlined); when it has none (an unreadable file, binary data, a flag),
//! [`render::human_at`](crate::render::human_at) writes it before the message. `--format json`
//! gives it as fields. For one line of plain text (a log, a test) [`Located::one_line`] writes
//! `file:line:column: message`.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

/// A place in an input: a file (or another named input, such as `--main` or `stdin`), with,
/// when known, a line and column, a byte range of its text, and a path into its structure
/// (a JSON path `objects[3].on`, a header field `FIELDS`, a message `#12 on /points`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    /// The input as the user named it.
    pub file: String,
    /// 1-based line and column (in characters) of the place; `None` for the input as a whole or
    /// a place with no line (a byte of binary data, a message of a bag).
    pub line_column: Option<(usize, usize)>,
    /// Where in the input's structure, when it has one.
    pub path: Option<String>,
    /// The byte range of the value in `text` (empty at a point).
    pub span: Option<Range<usize>>,
    /// The input's text, so the renderer can draw the value in its lines. Shared, not copied,
    /// between the errors of one file.
    pub text: Option<Arc<str>>,
}

impl Loc {
    /// The input as a whole.
    pub fn file(file: impl Into<String>) -> Loc {
        Loc {
            file: file.into(),
            ..Loc::default()
        }
    }

    /// A line and column (1-based) of `file`.
    pub fn line_column(file: impl Into<String>, line: usize, column: usize) -> Loc {
        Loc {
            line_column: Some((line, column)),
            ..Loc::file(file)
        }
    }

    /// The byte range `span` of `text` (the whole of `file`): line and column computed from it.
    pub fn in_text(file: impl Into<String>, text: Arc<str>, span: Range<usize>) -> Loc {
        let start = span.start.min(text.len());
        let (line, column) = line_column_of(&text, start);
        let end = span.end.clamp(start, text.len());
        Loc {
            line_column: Some((line, column)),
            span: Some(start..end),
            text: Some(text),
            ..Loc::file(file)
        }
    }

    /// This place with a path into the input's structure.
    pub fn with_path(mut self, path: impl Into<String>) -> Loc {
        self.path = Some(path.into());
        self
    }

    /// 1-based line, when the place has one.
    pub fn line(&self) -> Option<usize> {
        self.line_column.map(|(l, _)| l)
    }

    /// 1-based column, when the place has one.
    pub fn column(&self) -> Option<usize> {
        self.line_column.map(|(_, c)| c)
    }
}

/// `file`, `file:line:column`, and ` (at `path`)` when the place has a path but no line.
impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.file)?;
        match (&self.line_column, &self.path) {
            (Some((line, column)), _) => write!(f, ":{line}:{column}"),
            (None, Some(path)) => write!(f, " (at {path})"),
            (None, None) => Ok(()),
        }
    }
}

/// 1-based line and column (in characters) of byte `offset` of `text` (clamped to a char
/// boundary at or before it).
pub fn line_column_of(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// Where a code is explained: `docs/errors.md#code` (built into the binary: `secc explain code`).
fn docs_url(code: &str) -> String {
    format!("docs/errors.md#{code}")
}

/// A cause at a place: the shape of every runtime error. `K` is a stage's enum of causes (one
/// variant a cause, each with its code and help); `at` is where.
#[derive(Debug)]
pub struct Located<K> {
    /// What is wrong.
    pub kind: K,
    /// Where.
    pub at: Loc,
}

impl<K> Located<K> {
    /// `kind` at `at`.
    pub fn new(kind: K, at: Loc) -> Located<K> {
        Located { kind, at }
    }
}

impl<K: fmt::Display> Located<K> {
    /// `file:line:column: message` on one line, for logs and tests.
    pub fn one_line(&self) -> String {
        format!("{}: {}", self.at, self.kind)
    }
}

impl<K: fmt::Display> fmt::Display for Located<K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.kind.fmt(f)
    }
}

impl<K: std::error::Error> std::error::Error for Located<K> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.kind.source()
    }
}

impl<K: miette::Diagnostic + Send + Sync> miette::Diagnostic for Located<K> {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.kind.code()
    }

    fn severity(&self) -> Option<miette::Severity> {
        self.kind.severity()
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.kind.help()
    }

    /// The code's section of `docs/errors.md`, unless the cause names another page.
    fn url<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.kind.url().or_else(|| {
            let code = self.kind.code()?.to_string();
            Some(Box::new(docs_url(&code)))
        })
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        // A place with text is drawn in it; one without has no source to draw (the renderer
        // writes the place before the message instead: `render::human_at`).
        self.span_and_text()
            .map(|_| self as &dyn miette::SourceCode)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let (span, _) = self.span_and_text()?;
        let label = self.at.path.as_ref().map(|p| format!("at `{p}`"));
        let span = miette::SourceSpan::from(span.start..span.end);
        Some(Box::new(std::iter::once(
            miette::LabeledSpan::new_with_span(label, span),
        )))
    }
}

impl<K> Located<K> {
    fn span_and_text(&self) -> Option<(&Range<usize>, &Arc<str>)> {
        Some((self.at.span.as_ref()?, self.at.text.as_ref()?))
    }
}

/// The text of the place, named after its file so the renderer's header reads `file:line:col`.
impl<K: Send + Sync> miette::SourceCode for Located<K> {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let text: &str = self.at.text.as_deref().unwrap_or_default();
        let contents = text.read_span(span, context_lines_before, context_lines_after)?;
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.at.file.clone(),
            contents.data(),
            *contents.span(),
            contents.line(),
            contents.column(),
            contents.line_count(),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_characters() {
        let text = "ab\ncé d\n";
        assert_eq!(line_column_of(text, 0), (1, 1));
        assert_eq!(line_column_of(text, 3), (2, 1));
        // `é` is two bytes: `d` is at byte 7, the fourth character of line 2.
        assert_eq!(line_column_of(text, 7), (2, 4));
        // Inside `é`: the character it belongs to.
        assert_eq!(line_column_of(text, 5), (2, 2));
        assert_eq!(line_column_of(text, 99), (3, 1));
    }

    #[test]
    fn a_place_reads_as_file_line_column() {
        let text: Arc<str> = Arc::from("{\n  \"on\": 3\n}");
        let at = Loc::in_text("s.json", text, 10..11).with_path("objects[0].on");
        assert_eq!(at.to_string(), "s.json:2:9");
        assert_eq!(
            Loc::file("c.pcd").with_path("DATA").to_string(),
            "c.pcd (at DATA)"
        );
        assert_eq!(Loc::line_column("t.pcd", 4, 10).to_string(), "t.pcd:4:10");
    }
}

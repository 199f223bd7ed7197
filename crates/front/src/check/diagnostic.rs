//! Every problem `secc check` can report: one variant a cause, its code registered here once
//! (the `code(...)` attribute), documented in `docs/errors.md`, with a fixture
//! `tests/data/fail/<code>.sec`. A test keeps the three in step.

use miette::{LabeledSpan, NamedSource, SourceSpan};
use std::sync::Arc;

/// A problem in an ontology file.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CheckError {
    /// The text does not follow the grammar.
    #[error("syntax error: {message}")]
    #[diagnostic(code(syntax))]
    Syntax {
        /// What was expected and found.
        message: String,
        /// Where.
        #[label("here")]
        span: SourceSpan,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// An `include` names a file that cannot be read, or includes itself.
    #[error("cannot include `{path}`: {reason}")]
    #[diagnostic(
        code(include_error),
        help("give a path relative to this file, and do not include a file from itself")
    )]
    Include {
        /// The path as written.
        path: String,
        /// Why.
        reason: String,
        /// The path string.
        #[label("this file")]
        span: SourceSpan,
    },

    /// A file given to secc that cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(code(unreadable_file), help("{hint}"))]
    Unreadable {
        /// The path.
        path: String,
        /// Why.
        reason: String,
        /// What to do about it (from the kind of failure: a missing file, a folder, too large,
        /// not UTF-8, ...).
        hint: &'static str,
    },

    /// A file given to secc that is not UTF-8 text (see [`secc_model::limits::NotUtf8`]).
    #[error(
        "`{path}` is not UTF-8 text: byte 0x{byte:02X} (byte offset {offset}) starts no character"
    )]
    #[diagnostic(
        code(not_utf8),
        help(
            "save the file as UTF-8; secc reads the language only in UTF-8 (ASCII is UTF-8), with or without a byte-order mark"
        )
    )]
    NotUtf8 {
        /// The path.
        path: String,
        /// The first bad byte.
        byte: u8,
        /// Its byte offset.
        offset: usize,
        /// It, in the text with the bad bytes replaced by U+FFFD.
        #[label("not UTF-8")]
        span: SourceSpan,
    },

    /// A name that is not declared.
    #[error("unknown {kind} `{name}`")]
    #[diagnostic(code(unknown_name))]
    UnknownName {
        /// `role`, `property`, `category`, ...
        kind: &'static str,
        /// The name.
        name: String,
        /// Where.
        #[label("not declared")]
        span: SourceSpan,
        /// A suggestion.
        #[help]
        help: Option<String>,
    },

    /// Two declarations of the same name.
    #[error("{kind} `{name}` is declared twice")]
    #[diagnostic(code(duplicate_name))]
    Duplicate {
        /// `role`, `action`, ...
        kind: &'static str,
        /// The name.
        name: String,
        /// The second declaration.
        #[label("declared again here")]
        span: SourceSpan,
        /// The first one, when in the same file.
        #[label("first declared here")]
        first: Option<SourceSpan>,
        /// Where the first one is.
        #[help]
        help: Option<String>,
    },

    /// A clause an action needs is missing.
    #[error("action `{action}` has no `{clause}` clause")]
    #[diagnostic(code(missing_clause))]
    MissingClause {
        /// The action.
        action: String,
        /// The clause.
        clause: &'static str,
        /// The action's name.
        #[label("add `{clause}` to this action")]
        span: SourceSpan,
        /// An example of the clause.
        #[help]
        help: String,
    },

    /// A clause given twice where one is allowed.
    #[error("`{clause}` is given twice")]
    #[diagnostic(code(duplicate_clause), help("merge the two into one clause"))]
    DuplicateClause {
        /// The clause.
        clause: String,
        /// The second one.
        #[label("again here")]
        span: SourceSpan,
        /// The first one.
        #[label("first here")]
        first: SourceSpan,
    },

    /// A role used in an action that does not bind it.
    #[error("action `{action}` does not bind role `{role}`")]
    #[diagnostic(code(unbound_role))]
    UnboundRole {
        /// The action.
        action: String,
        /// The role.
        role: String,
        /// Where it is used.
        #[label("used here")]
        span: SourceSpan,
        /// The fix.
        #[help]
        help: String,
    },

    /// A role the robot brings, used where only scene objects make sense.
    #[error("`{role}` is brought by the robot, so it cannot appear in {place}")]
    #[diagnostic(
        code(robot_role),
        help("name a role bound to a scene object (`main`, `primary`, ...)")
    )]
    RobotRole {
        /// The role.
        role: String,
        /// `a topology`, `a need`, `a veto`, ...
        place: &'static str,
        /// Where.
        #[label("a robot role")]
        span: SourceSpan,
    },

    /// A SEC cell that is not T, N or A.
    #[error("`{cell}` is not a SEC cell")]
    #[diagnostic(code(bad_cell))]
    BadCell {
        /// The word.
        cell: String,
        /// Where.
        #[label("expected T, N or A")]
        span: SourceSpan,
        /// The fix.
        #[help]
        help: String,
    },

    /// A SEC row with another number of cells than the first row.
    #[error("row `{row}` has {found} cells, the first row has {expected}")]
    #[diagnostic(
        code(ragged_sec),
        help(
            "every row of a SEC has one cell per keyframe: give each row the same number of cells"
        )
    )]
    RaggedSec {
        /// The row's pair.
        row: String,
        /// Its cells.
        found: usize,
        /// The first row's.
        expected: usize,
        /// The row.
        #[label("{found} cells")]
        span: SourceSpan,
        /// The first row.
        #[label("{expected} cells")]
        first: SourceSpan,
    },

    /// Two consecutive keyframes that are equal in every row.
    #[error("keyframes {left} and {right} are identical")]
    #[diagnostic(
        code(repeated_keyframe),
        help("a keyframe is a moment when some relation changes: delete one of the two columns")
    )]
    RepeatedKeyframe {
        /// The first column (1-based).
        left: usize,
        /// The second column (1-based).
        right: usize,
        /// The second column's cells.
        #[label(collection, "repeats the column before")]
        cells: Vec<LabeledSpan>,
    },

    /// A SEC row between a role and itself.
    #[error("`{role}` is related to itself")]
    #[diagnostic(code(self_relation), help("a relation is between two different roles"))]
    SelfRelation {
        /// The role.
        role: String,
        /// The row or constraint.
        #[label("the same role twice")]
        span: SourceSpan,
    },

    /// Two SEC rows for the same pair of roles.
    #[error("two rows for `{row}`")]
    #[diagnostic(
        code(duplicate_row),
        help("keep one row per pair of roles (order does not matter)")
    )]
    DuplicateRow {
        /// The pair.
        row: String,
        /// The second row.
        #[label("again here")]
        span: SourceSpan,
        /// The first row.
        #[label("first here")]
        first: SourceSpan,
    },

    /// A SEC row that breaks the definition of one of its roles.
    #[error("row `{row}` breaks the definition of `{role}`: it must be `{pattern}`")]
    #[diagnostic(code(row_breaks_role))]
    RowBreaksRole {
        /// The row's pair.
        row: String,
        /// The role whose rule fails.
        role: String,
        /// The failing pattern.
        pattern: String,
        /// The cells that break it.
        #[label("breaks `{pattern}`")]
        span: SourceSpan,
        /// The rule and the fix.
        #[help]
        help: String,
    },

    /// The first column of the SEC says the opposite of a `require`.
    #[error("the precondition of row `{row}` contradicts `{constraint}`")]
    #[diagnostic(code(require_contradicts_sec))]
    RequireContradictsSec {
        /// The row's pair.
        row: String,
        /// The constraint.
        constraint: String,
        /// The first cell.
        #[label("the precondition")]
        cell: SourceSpan,
        /// The constraint.
        #[label("the constraint")]
        span: SourceSpan,
        /// Why and the fix.
        #[help]
        help: String,
    },

    /// Constraints that cannot all hold.
    #[error("`{first_text}` and `{second_text}` cannot both hold")]
    #[diagnostic(code(contradicting_constraints))]
    ContradictingConstraints {
        /// One constraint.
        first_text: String,
        /// The other.
        second_text: String,
        /// The other's span.
        #[label("this")]
        span: SourceSpan,
        /// The first's span.
        #[label("contradicts this")]
        first: SourceSpan,
        /// Why.
        #[help]
        help: String,
    },

    /// A word of a fixed vocabulary that is not in it.
    #[error("unknown {kind} `{word}`")]
    #[diagnostic(code(unknown_word))]
    UnknownWord {
        /// `pattern`, `topology`, `transform`, ...
        kind: &'static str,
        /// The word.
        word: String,
        /// Where.
        #[label("not a {kind}")]
        span: SourceSpan,
        /// The vocabulary, and a suggestion.
        #[help]
        help: String,
    },

    /// A primitive written with the wrong arguments.
    #[error("{message}")]
    #[diagnostic(code(bad_primitive))]
    BadPrimitive {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("here")]
        span: SourceSpan,
        /// The right form.
        #[help]
        help: String,
    },

    /// A role's definition that cannot work.
    #[error("{message}")]
    #[diagnostic(code(bad_role))]
    BadRole {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("here")]
        span: SourceSpan,
        /// The fix.
        #[help]
        help: String,
    },

    /// An action that does not bind `main`.
    #[error("action `{action}` does not bind `main`")]
    #[diagnostic(
        code(no_main),
        help("every action acts on a main object: add `main` to `roles`")
    )]
    NoMain {
        /// The action.
        action: String,
        /// Its `roles` clause.
        #[label("no `main` here")]
        span: SourceSpan,
    },

    /// The file, with what it includes, declares nothing: no role, no action.
    #[error("the ontology is empty: it declares no role and no action")]
    #[diagnostic(
        code(empty_ontology),
        severity(Warning),
        help(
            "declare roles and actions (docs/language.md), or include the shipped ontology and add \
             your actions to it"
        )
    )]
    EmptyOntology {
        /// The start of the file.
        #[label("nothing declared")]
        span: SourceSpan,
    },

    /// A role the action binds but never uses.
    #[error("role `{role}` is bound but never used")]
    #[diagnostic(
        code(unused_role),
        severity(Warning),
        help(
            "use it in a SEC row, a constraint, a topology, a need, a veto or a primitive, or remove it \
             from `roles`"
        )
    )]
    UnusedRole {
        /// The role.
        role: String,
        /// Where it is bound.
        #[label("bound here")]
        span: SourceSpan,
    },
}

/// The source of one file, shared by its diagnostics.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The name given to the compiler (usually the path).
    pub name: String,
    /// The text.
    pub text: Arc<String>,
    /// Byte offset of the start of every line, for line numbers in O(log n).
    line_starts: Arc<Vec<usize>>,
}

impl SourceFile {
    /// A file from its name and text.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text: String = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        SourceFile {
            name: name.into(),
            text: Arc::new(text),
            line_starts: Arc::new(line_starts),
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&start| start <= offset);
        let start = self
            .line_starts
            .get(line.saturating_sub(1))
            .copied()
            .unwrap_or(0);
        let column = self
            .text
            .get(start..offset)
            .map_or(0, |s| s.chars().count())
            + 1;
        (line, column)
    }
}

/// A [`CheckError`] with the file it is about: what `secc check` reports.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// The file.
    pub file: SourceFile,
    /// The problem.
    pub error: CheckError,
    named: NamedSource<IndexedSource>,
}

/// A file's text with its line index, as miette reads it: a label's context is found from the
/// index, so rendering a diagnostic costs its few lines, not a scan of the file from its start
/// (10,000 diagnostics in one file rendered in quadratic time otherwise).
#[derive(Debug, Clone)]
struct IndexedSource {
    text: Arc<String>,
    line_starts: Arc<Vec<usize>>,
}

/// A line longer than this is shown as a window around the label rather than whole: a SEC row of
/// 10^5 columns would otherwise be reprinted by every diagnostic on it, and miette's renderer
/// cannot pad to a column past 65,535.
const LONG_LINE: usize = 1024;

/// How much of a long line is shown on each side of a label's start.
const WINDOW: usize = 160;

impl IndexedSource {
    /// The line holding byte `offset`.
    fn line_of(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= offset).max(1) - 1
    }

    /// Where line `line` starts and where the next begins (its end, newline included).
    fn line_bounds(&self, line: usize) -> (usize, usize) {
        let start = self.line_starts[line];
        let end = self
            .line_starts
            .get(line + 1)
            .copied()
            .unwrap_or(self.text.len());
        (start, end)
    }

    /// The largest char boundary at or before `at`.
    fn floor_boundary(&self, mut at: usize) -> usize {
        while !self.text.is_char_boundary(at) {
            at -= 1;
        }
        at
    }

    /// The smallest char boundary at or after `at`.
    fn ceil_boundary(&self, mut at: usize) -> usize {
        while !self.text.is_char_boundary(at) {
            at += 1;
        }
        at
    }
}

impl miette::SourceCode for IndexedSource {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let offset = span.offset().min(self.text.len());
        let end = (span.offset() + span.len()).clamp(offset, self.text.len());
        let line = self.line_of(offset);
        let end_line = self.line_of(end.saturating_sub(1).max(offset));
        let first = line.saturating_sub(context_lines_before);
        let last = (end_line + context_lines_after).min(self.line_starts.len() - 1);
        let column = offset - self.line_starts[line];
        let long = (first..=last).any(|l| {
            let (start, stop) = self.line_bounds(l);
            stop - start > LONG_LINE
        });
        let (start, stop, first, last) = if long {
            // One window of the label's first line; a label running past it is cut.
            let (line_start, line_end) = self.line_bounds(line);
            let start = self.floor_boundary(offset.saturating_sub(WINDOW).max(line_start));
            let stop = (end.max(offset + 1) + WINDOW).min(offset + 2 * WINDOW);
            let stop = self.ceil_boundary(stop.min(line_end));
            (start, stop, line, line)
        } else if context_lines_before == 0 {
            // miette asks with no context for the label's own line and column.
            (offset, self.line_bounds(last).1, line, last)
        } else {
            (
                self.line_starts[first],
                self.line_bounds(last).1,
                first,
                last,
            )
        };
        let data = &self.text.as_bytes()[start..stop];
        // As miette's own readers do: `column` is the label's (in bytes), and the line count
        // runs from the file's start to the end of the data.
        let line_count = last + usize::from(data.ends_with(b"\n"));
        Ok(Box::new(miette::MietteSpanContents::new(
            data,
            SourceSpan::new(start.into(), stop - start),
            first,
            column,
            line_count,
        )))
    }
}

impl Diagnostic {
    /// A problem in a file.
    pub fn new(file: &SourceFile, error: CheckError) -> Self {
        Diagnostic {
            named: NamedSource::new(
                file.name.clone(),
                IndexedSource {
                    text: file.text.clone(),
                    line_starts: file.line_starts.clone(),
                },
            ),
            file: file.clone(),
            error,
        }
    }

    /// Whether it is a warning rather than an error.
    pub fn is_warning(&self) -> bool {
        miette::Diagnostic::severity(&self.error) == Some(miette::Severity::Warning)
    }

    /// Its stable code (`bad_cell`).
    pub fn code(&self) -> String {
        miette::Diagnostic::code(&self.error)
            .map(|c| c.to_string())
            .unwrap_or_default()
    }

    /// Whether the file itself could not be read as text (missing, a folder, too large, not
    /// UTF-8): an I/O problem, which the CLI answers with exit 2, not a problem of the language.
    pub fn is_unreadable(&self) -> bool {
        matches!(
            self.error,
            CheckError::Unreadable { .. } | CheckError::NotUtf8 { .. }
        )
    }

    /// Where its code is explained: `docs/errors.md#bad_cell`, in secc's source tree; the
    /// installed binary prints the same section with `secc explain bad_cell`.
    pub fn docs(&self) -> String {
        format!("docs/errors.md#{}", self.code())
    }

    /// Its help text.
    pub fn help(&self) -> Option<String> {
        miette::Diagnostic::help(&self.error).map(|h| h.to_string())
    }

    /// The byte offset of its first label.
    pub fn offset(&self) -> usize {
        miette::Diagnostic::labels(&self.error)
            .and_then(|mut labels| labels.next())
            .map_or(0, |l| l.offset())
    }

    /// 1-based line and column of its first label.
    pub fn line_column(&self) -> (usize, usize) {
        self.file.line_column(self.offset())
    }
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.error.code()
    }
    fn severity(&self) -> Option<miette::Severity> {
        self.error.severity()
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.error.help()
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.error.labels()
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.named)
    }
    fn url<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(self.docs()))
    }
}

/// All diagnostics of a compilation: what [`crate::compile_str`] returns on failure.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Errors and warnings, in the order of the source.
    pub diagnostics: Vec<Diagnostic>,
}

impl Report {
    /// How many errors (not warnings).
    pub fn error_count(&self) -> usize {
        self.diagnostics.iter().filter(|d| !d.is_warning()).count()
    }

    /// How many warnings.
    pub fn warning_count(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_warning()).count()
    }
}

impl std::fmt::Display for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for d in &self.diagnostics {
            let (line, column) = d.line_column();
            writeln!(f, "{}:{line}:{column}: [{}] {}", d.file.name, d.code(), d)?;
        }
        Ok(())
    }
}

impl std::error::Error for Report {}

/// Converts a byte span to miette's.
pub(crate) fn span(s: crate::syntax::ast::Span) -> SourceSpan {
    SourceSpan::new(s.start.into(), s.len())
}

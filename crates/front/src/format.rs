//! `secc fmt`: one canonical layout for an ontology file, every comment kept where it was.
//!
//! The syntax tree gives the structure; comments are not in it (the grammar skips them), so
//! they are recovered from the text: a small lexer ([`lex`]) splits the source into code
//! tokens, doc comments and comments, the layout turns the tree into output lines that each
//! know the source bytes of their first and last token, and every comment is then anchored to
//! the line of the code token before it (a comment trailing code) or after it (a comment on a
//! line of its own). `docs/language.md`, "Formatting", describes the layout.

use crate::check::{Report, SourceFile};
use crate::syntax::{self, ast::*};
use std::path::Path;

/// The widest line `primitives { ... }` may make before it takes one line per primitive.
const WIDTH: usize = 100;
/// Spaces per block level.
const INDENT: usize = 4;

/// Formats an ontology file in the canonical layout (`docs/language.md`, "Formatting").
///
/// `file_name` names the file in diagnostics. Includes are not followed: formatting is per
/// file. A file with syntax errors is not formatted; the report holds the same syntax
/// diagnostics [`compile_str`](crate::compile_str) gives. The result is a fixed point
/// (formatting it again changes nothing) and compiles to the same ontology as `source`, only
/// source lines differing.
///
/// ```
/// let messy = "role primary{main   primary:starts T,becomes N}// joins\n\n\n";
/// let tidy = secc_front::format_str(messy, "messy.sec").expect("it parses");
/// assert_eq!(tidy, "role primary {\n    main primary : starts T, becomes N\n} // joins\n");
/// ```
pub fn format_str(source: &str, file_name: &str) -> Result<String, Report> {
    let (file, errors) = syntax::parse_recovering(source);
    if !errors.is_empty() {
        let root = SourceFile::new(file_name, source);
        return Err(Report {
            diagnostics: crate::compile::syntax_diagnostics(&root, errors),
        });
    }
    let tokens = Tokens::new(source);
    let lines = Layout {
        source,
        tokens: &tokens,
    }
    .file(&file);
    Ok(render(source, &tokens, &lines))
}

/// An ontology file's text and its formatted text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Formatted {
    /// The text as read.
    pub original: String,
    /// The text in the canonical layout.
    pub formatted: String,
}

impl Formatted {
    /// Whether the file is already in the canonical layout.
    pub fn is_formatted(&self) -> bool {
        self.original == self.formatted
    }
}

/// Reads and formats an ontology file; an unreadable file is reported as `secc check` reports
/// it.
pub fn format_path(path: &Path) -> Result<Formatted, Report> {
    let original = crate::compile::read_source(path)?;
    let formatted = format_str(&original, &path.display().to_string())?;
    Ok(Formatted {
        original,
        formatted,
    })
}

/// What a token of the source is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// Part of the syntax tree: a name, a word, a string, punctuation.
    Code,
    /// `/// text`: in the tree, documents the item after it.
    Doc,
    /// `//! text`: in the tree, documents the file.
    FileDoc,
    /// `// text`: not in the tree.
    Comment,
}

/// A token: what it is and its bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Token {
    kind: Kind,
    start: usize,
    end: usize,
}

/// The characters of names and vocabulary words (the grammar's `word`, a superset of `ident`).
fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b"_-?.*#+".contains(&b)
}

/// Splits a source that parses into tokens. Only their kinds and bounds matter, so
/// punctuation is one token a character.
fn lex(source: &str) -> Vec<Token> {
    let bytes = source.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let start = i;
        let kind = match b {
            b' ' | b'\t' | b'\n' | b'\r' => {
                i += 1;
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = line_end(bytes, i);
                comment_kind(&bytes[start + 2..])
            }
            b'"' => {
                i = string_end(bytes, i);
                Kind::Code
            }
            _ if is_word(b) => {
                while bytes.get(i).is_some_and(|&b| is_word(b)) {
                    i += 1;
                }
                Kind::Code
            }
            _ => {
                i += source[i..].chars().next().map_or(1, char::len_utf8);
                Kind::Code
            }
        };
        tokens.push(Token {
            kind,
            start,
            end: i,
        });
    }
    tokens
}

/// What `//` followed by `rest` is, as the grammar decides: `//!` and `///` are documentation,
/// `////` is a comment again.
fn comment_kind(rest: &[u8]) -> Kind {
    match rest {
        [b'!', ..] => Kind::FileDoc,
        [b'/', b'/', ..] => Kind::Comment,
        [b'/', ..] => Kind::Doc,
        _ => Kind::Comment,
    }
}

/// The end of the line that `from` is on (before its `\n` or `\r`).
fn line_end(bytes: &[u8], from: usize) -> usize {
    bytes[from..]
        .iter()
        .position(|&b| b == b'\n' || b == b'\r')
        .map_or(bytes.len(), |n| from + n)
}

/// One past the `"` that closes the string opening at `from` (`\"` and `\\` escape).
fn string_end(bytes: &[u8], from: usize) -> usize {
    let mut i = from + 1;
    while let Some(&b) = bytes.get(i) {
        match b {
            b'\\' => i += 2,
            b'"' => return i + 1,
            b'\n' => return i,
            _ => i += 1,
        }
    }
    bytes.len()
}

/// The tokens of a source, split into those of the tree (code and docs) and the comments, each
/// in source order, so positions are found by binary search.
struct Tokens {
    tree: Vec<Token>,
    comments: Vec<Token>,
}

impl Tokens {
    fn new(source: &str) -> Tokens {
        let (comments, tree) = lex(source)
            .into_iter()
            .partition(|t| t.kind == Kind::Comment);
        Tokens { tree, comments }
    }

    /// The last tree token that ends at or before `pos`.
    fn before(&self, pos: usize) -> Option<Token> {
        let n = self.tree.partition_point(|t| t.end <= pos);
        n.checked_sub(1).map(|i| self.tree[i])
    }

    /// The first tree token that starts at or after `pos`.
    fn after(&self, pos: usize) -> Option<Token> {
        let n = self.tree.partition_point(|t| t.start < pos);
        self.tree.get(n).copied()
    }

    /// The first tree token inside `from..to` whose text is `text`.
    fn find(&self, source: &str, from: usize, to: usize, text: &str) -> Option<Token> {
        let n = self.tree.partition_point(|t| t.start < from);
        self.tree[n..]
            .iter()
            .take_while(|t| t.end <= to)
            .find(|t| &source[t.start..t.end] == text)
            .copied()
    }

    /// The `///` lines right before the tree token at `pos` (comments between them allowed).
    fn docs_before(&self, pos: usize) -> &[Token] {
        let end = self.tree.partition_point(|t| t.start < pos);
        let start = self.tree[..end]
            .iter()
            .rposition(|t| t.kind != Kind::Doc)
            .map_or(0, |i| i + 1);
        &self.tree[start..end]
    }

    /// Whether a comment lies inside `from..to`.
    fn comment_within(&self, from: usize, to: usize) -> bool {
        let n = self.comments.partition_point(|t| t.start < from);
        self.comments.get(n).is_some_and(|c| c.end <= to)
    }
}

/// One line of the output, before comments are merged in.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Line {
    /// Block level.
    depth: usize,
    /// The text, without indentation.
    text: String,
    /// The first byte of its first token in the source: comments on their own line before
    /// that token go before this line.
    first: usize,
    /// One past its last token in the source: a comment after that token on the same source
    /// line trails this line.
    last: usize,
    /// Opens a block (`{` ends it): no blank line after it.
    opens: bool,
    /// A lone `}`: no blank line before it, and comments before it are inside the block.
    closes: bool,
}

impl Line {
    fn new(depth: usize, text: String, first: usize, last: usize) -> Line {
        Line {
            depth,
            text,
            first,
            last,
            opens: false,
            closes: false,
        }
    }
}

/// Turns the syntax tree into [`Line`]s.
struct Layout<'a> {
    source: &'a str,
    tokens: &'a Tokens,
}

impl Layout<'_> {
    fn file(&self, file: &File) -> Vec<Line> {
        let mut lines: Vec<Line> = self
            .tokens
            .tree
            .iter()
            .filter(|t| t.kind == Kind::FileDoc)
            .map(|t| self.verbatim(0, *t))
            .collect();
        for include in &file.includes {
            let first = self
                .tokens
                .before(include.span.start)
                .map_or(include.span.start, |t| t.start);
            let text = format!("include {}", self.text(include.span));
            lines.push(Line::new(0, text, first, include.span.end));
        }
        for item in &file.items {
            lines.extend(self.item(item));
        }
        lines
    }

    /// The source text of a span.
    fn text(&self, span: Span) -> &str {
        &self.source[span.start..span.end]
    }

    /// A doc comment as written, trailing whitespace trimmed.
    fn verbatim(&self, depth: usize, t: Token) -> Line {
        let text = self.source[t.start..t.end].trim_end().to_string();
        Line::new(depth, text, t.start, t.end)
    }

    /// The `///` lines before the tree token at `pos`.
    fn docs(&self, depth: usize, pos: usize) -> Vec<Line> {
        self.tokens
            .docs_before(pos)
            .iter()
            .map(|t| self.verbatim(depth, *t))
            .collect()
    }

    /// One end of the last tree token inside `span`.
    fn last_end(&self, span: Span) -> usize {
        self.tokens
            .before(span.end)
            .map_or(span.end, |t| t.end.max(span.start))
    }

    /// A line that is all of `span`.
    fn line(&self, depth: usize, text: String, span: Span) -> Line {
        Line::new(depth, text, span.start, self.last_end(span))
    }

    fn item(&self, item: &Item) -> Vec<Line> {
        let span = match item {
            Item::Role(r) => r.span,
            Item::Property(p) => p.span,
            Item::Tool(t) => t.span,
            Item::Category(c) => c.span,
            Item::Action(a) => a.span,
        };
        let mut lines = self.docs(0, span.start);
        match item {
            Item::Role(r) => lines.extend(self.role(r)),
            Item::Property(p) => {
                lines.push(self.line(0, format!("property {}", p.name.name), span))
            }
            Item::Tool(t) => lines.push(self.line(0, format!("tool {}", t.name.name), span)),
            Item::Category(c) => lines.extend(self.category(c)),
            Item::Action(a) => lines.extend(self.action(a)),
        }
        lines
    }

    /// `head { inner }`: `{}` on the head's line when nothing (not even a comment) is inside,
    /// otherwise the head and `{`, the inner lines one level deeper, and `}` on lines of their
    /// own. The block is all of `span`; its `{` is the first after `after`.
    fn block(&self, depth: usize, head: String, after: usize, span: Span) -> Block {
        let (first, end) = (span.start, span);
        let open = self.tokens.find(self.source, after, end.end, "{");
        let close = self.tokens.before(end.end);
        match (open, close) {
            (Some(open), Some(close)) if close.start > open.start => Block {
                depth,
                head,
                first,
                open,
                close,
                commented: self.tokens.comment_within(open.end, close.start),
            },
            // The grammar guarantees both braces; without them, keep the head and what follows.
            _ => Block {
                depth,
                head,
                first,
                open: Token {
                    kind: Kind::Code,
                    start: first,
                    end: first,
                },
                close: Token {
                    kind: Kind::Code,
                    start: end.end,
                    end: end.end,
                },
                commented: false,
            },
        }
    }

    fn role(&self, role: &RoleDecl) -> Vec<Line> {
        let mut head = format!("role {}", role.name.name);
        if let Some(param) = &role.param {
            head.push_str(&format!("({})", param.name));
        }
        for m in &role.modifiers {
            head.push(' ');
            head.push_str(&m.name);
        }
        let has_body = self
            .tokens
            .find(self.source, role.name.span.end, role.span.end, "{")
            .is_some();
        if !has_body {
            return vec![self.line(0, head, role.span)];
        }
        let rules = role
            .rules
            .iter()
            .map(|rule| {
                let patterns: Vec<String> = rule.patterns.iter().map(pattern).collect();
                let text = format!(
                    "{} {} : {}",
                    term(&rule.a),
                    term(&rule.b),
                    patterns.join(", ")
                );
                self.line(1, text, rule.span)
            })
            .collect();
        self.block(0, head, role.name.span.end, role.span)
            .lines(rules)
    }

    fn category(&self, category: &CategoryDecl) -> Vec<Line> {
        let mut subs = Vec::new();
        for (_, sub) in &category.subcategories {
            subs.extend(self.docs(1, sub.span.start));
            subs.push(self.line(1, sub.name.clone(), sub.span));
        }
        let head = format!("category {}", category.name.name);
        self.block(0, head, category.name.span.end, category.span)
            .lines(subs)
    }

    fn action(&self, action: &ActionDecl) -> Vec<Line> {
        let head = format!(
            "action {} {}",
            action.ident.name,
            self.text(action.name.span)
        );
        let mut clauses = Vec::new();
        for clause in &action.clauses {
            clauses.extend(self.clause(clause));
        }
        self.block(0, head, action.name.span.end, action.span)
            .lines(clauses)
    }

    fn clause(&self, clause: &Clause) -> Vec<Line> {
        let span = clause.span();
        let line = |text: String| vec![self.line(1, text, span)];
        match clause {
            Clause::Category {
                category,
                subcategory,
                ..
            } => line(format!("category {} / {}", category.name, subcategory.name)),
            Clause::Roles { roles, .. } => line(format!("roles {}", names(roles, " "))),
            Clause::Sec { rows, .. } => {
                let rows = sec_rows(rows)
                    .into_iter()
                    .zip(rows)
                    .map(|(text, row)| self.line(2, text, row.span))
                    .collect();
                self.block(1, "sec".into(), span.start, span).lines(rows)
            }
            Clause::Require { constraints, .. } => {
                let list: Vec<String> = constraints.iter().map(constraint).collect();
                line(format!("require {}", list.join(", ")))
            }
            Clause::Topology { role, cases, .. } => {
                line(format!("topology {}: {}", role.text(), names(cases, " ")))
            }
            Clause::Needs { needs, .. } => line(format!("needs {}", need_list(needs))),
            Clause::Forbids { forbids, .. } => line(format!("forbids {}", need_list(forbids))),
            Clause::Uses { tool, .. } => line(format!("uses {}", tool.name)),
            Clause::Primitives { primitives, .. } => {
                let block = self.block(1, "primitives".into(), span.start, span);
                let texts: Vec<String> = primitives.iter().map(primitive).collect();
                let one_line = format!("primitives {{ {} }}", texts.join(" "));
                let fits = INDENT + one_line.chars().count() <= WIDTH;
                if fits && !texts.is_empty() && !block.commented {
                    return vec![Line::new(1, one_line, span.start, block.close.end)];
                }
                let lines = texts
                    .into_iter()
                    .zip(primitives)
                    .map(|(text, p)| self.line(2, text, p.span))
                    .collect();
                block.lines(lines)
            }
        }
    }
}

/// A block being laid out: its head line up to `{`, and where its braces stand.
struct Block {
    depth: usize,
    head: String,
    first: usize,
    open: Token,
    close: Token,
    /// A comment lies between the braces.
    commented: bool,
}

impl Block {
    /// The block's lines around `inner` (see [`Layout::block`]).
    fn lines(self, inner: Vec<Line>) -> Vec<Line> {
        if inner.is_empty() && !self.commented {
            let text = format!("{} {{}}", self.head);
            return vec![Line::new(self.depth, text, self.first, self.close.end)];
        }
        let mut head = Line::new(
            self.depth,
            format!("{} {{", self.head),
            self.first,
            self.open.end,
        );
        head.opens = true;
        let mut close = Line::new(self.depth, "}".into(), self.close.start, self.close.end);
        close.closes = true;
        let mut lines = vec![head];
        lines.extend(inner);
        lines.push(close);
        lines
    }
}

fn names(words: &[Ident], separator: &str) -> String {
    let words: Vec<&str> = words.iter().map(|w| w.name.as_str()).collect();
    words.join(separator)
}

fn term(t: &TermAst) -> String {
    match t {
        TermAst::Any(_) => "*".into(),
        TermAst::Ref(r) => r.text(),
    }
}

fn pattern(p: &PatternAst) -> String {
    match &p.operand {
        Some(cell) => format!("{} {}", p.keyword.name, cell.name),
        None => p.keyword.name.clone(),
    }
}

fn constraint(c: &ConstraintAst) -> String {
    match &c.kind {
        ConstraintKind::Call { name, negated } => format!(
            "{}{}({}, {})",
            if *negated { "not " } else { "" },
            name.name,
            c.a.text(),
            c.b.text()
        ),
        ConstraintKind::Compare { equal } => format!(
            "{} {} {}",
            c.a.text(),
            if *equal { "==" } else { "!=" },
            c.b.text()
        ),
    }
}

fn need_list(needs: &[NeedAst]) -> String {
    let needs: Vec<String> = needs
        .iter()
        .map(|n| format!("{}({})", n.property.name, n.role.text()))
        .collect();
    needs.join(", ")
}

fn primitive(p: &PrimitiveAst) -> String {
    match &p.transform {
        Some(t) => format!("{}({}, {})", p.name.name, p.object.text(), t.name),
        None => format!("{}({})", p.name.name, p.object.text()),
    }
}

/// The rows of a `sec { }` block as a grid: the pairs padded so every `:` is in one column,
/// each column of cells as wide as its widest cell.
fn sec_rows(rows: &[SecRowAst]) -> Vec<String> {
    let pairs: Vec<String> = rows
        .iter()
        .map(|r| format!("{} {}", r.a.text(), r.b.text()))
        .collect();
    let pair_width = pairs.iter().map(|p| p.chars().count()).max().unwrap_or(0);
    let mut widths: Vec<usize> = Vec::new();
    for row in rows {
        for (i, cell) in row.cells.iter().enumerate() {
            let width = cell.name.chars().count();
            match widths.get_mut(i) {
                Some(w) => *w = (*w).max(width),
                None => widths.push(width),
            }
        }
    }
    pairs
        .iter()
        .zip(rows)
        .map(|(pair, row)| {
            let cells: Vec<String> = row
                .cells
                .iter()
                .zip(&widths)
                .map(|(cell, &w)| format!("{:<w$}", cell.name))
                .collect();
            format!("{pair:<pair_width$} : {}", cells.join(" "))
                .trim_end()
                .to_string()
        })
        .collect()
}

/// Where a comment goes in the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Anchor {
    /// On its own line before this line.
    Before(usize),
    /// At the end of this line.
    Trailing(usize),
    /// On its own line at the end of the file.
    End,
}

/// The index of the line whose tokens include the one starting at `pos`.
fn line_at(lines: &[Line], pos: usize) -> usize {
    lines.partition_point(|l| l.first <= pos).saturating_sub(1)
}

/// Where `comment` goes: after the line of the code before it when it shares that code's
/// source line and that code ends an output line; otherwise on its own line before the line of
/// the code after it (or, for a comment inside a construct the layout joins onto one line,
/// before that line).
fn anchor(source: &str, tokens: &Tokens, lines: &[Line], comment: Token) -> Anchor {
    let code_before = tokens
        .before(comment.start)
        .filter(|t| !source[t.end..comment.start].contains('\n'));
    if let Some(before) = code_before {
        let i = line_at(lines, before.start);
        return match lines.get(i) {
            Some(line) if line.last == before.end => Anchor::Trailing(i),
            _ => Anchor::Before(i),
        };
    }
    match tokens.after(comment.end) {
        Some(next) if !lines.is_empty() => Anchor::Before(line_at(lines, next.start)),
        _ => Anchor::End,
    }
}

/// Whether the source has a blank line right before `pos` (only whitespace between).
fn blank_before(source: &str, pos: usize) -> bool {
    let gap = &source[..pos];
    let trimmed = gap.trim_end_matches([' ', '\t', '\r', '\n']);
    gap[trimmed.len()..].matches('\n').count() >= 2 && !trimmed.is_empty()
}

/// One output line with what the blank-line rule needs.
struct Out {
    depth: usize,
    text: String,
    blank_before: bool,
    opens: bool,
    closes: bool,
}

/// The lines with the comments merged in, as text.
fn render(source: &str, tokens: &Tokens, lines: &[Line]) -> String {
    let mut before: Vec<Vec<Token>> = vec![Vec::new(); lines.len()];
    let mut trailing: Vec<Option<Token>> = vec![None; lines.len()];
    let mut end = Vec::new();
    for &comment in &tokens.comments {
        match anchor(source, tokens, lines, comment) {
            Anchor::Before(i) => before[i].push(comment),
            Anchor::Trailing(i) => trailing[i] = Some(comment),
            Anchor::End => end.push(comment),
        }
    }
    let comment_text = |c: &Token| source[c.start..c.end].trim_end().to_string();
    let own_line = |depth: usize, c: &Token| Out {
        depth,
        text: comment_text(c),
        blank_before: blank_before(source, c.start),
        opens: false,
        closes: false,
    };
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        // A comment before a `}` belongs to the block the `}` closes.
        let depth = line.depth + usize::from(line.closes);
        out.extend(before[i].iter().map(|c| own_line(depth, c)));
        let mut text = line.text.clone();
        if let Some(c) = &trailing[i] {
            text.push(' ');
            text.push_str(&comment_text(c));
        }
        out.push(Out {
            depth: line.depth,
            text,
            blank_before: blank_before(source, line.first),
            opens: line.opens,
            closes: line.closes,
        });
    }
    out.extend(end.iter().map(|c| own_line(0, c)));
    join(&out)
}

/// The output lines as a file: indented, blank lines kept only between lines of one block
/// (never first in a block, before a `}`, or at the start of the file), one newline at the end.
fn join(out: &[Out]) -> String {
    let mut text = String::new();
    let mut previous_opens = true;
    for line in out {
        if line.blank_before && !previous_opens && !line.closes {
            text.push('\n');
        }
        let indented = format!("{:width$}{}", "", line.text, width = INDENT * line.depth);
        text.push_str(indented.trim_end());
        text.push('\n');
        previous_opens = line.opens;
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(source: &str) -> String {
        format_str(source, "test.sec").expect("parses")
    }

    #[test]
    fn lexes_comments_docs_and_strings_apart() {
        let source = "//! f\n/// d\n//// c\naction a \"x // y\" { // t\n}";
        let kinds: Vec<Kind> = lex(source).iter().map(|t| t.kind).collect();
        use Kind::*;
        assert_eq!(
            kinds,
            [FileDoc, Doc, Comment, Code, Code, Code, Code, Comment, Code]
        );
    }

    #[test]
    fn a_comment_inside_a_joined_list_moves_above_it() {
        let source = "action a \"a\" {\n    require touching(main, primary), // why\n        \
                      not touching(main, secondary)\n}\n";
        assert_eq!(
            fmt(source),
            "action a \"a\" {\n    // why\n    require touching(main, primary), not \
             touching(main, secondary)\n}\n"
        );
    }

    #[test]
    fn primitives_with_a_comment_inside_take_a_line_each() {
        let source = "action a \"a\" { primitives { grasp(main) // hold\n move(home) } }";
        assert_eq!(
            fmt(source),
            "action a \"a\" {\n    primitives {\n        grasp(main) // hold\n        \
             move(home)\n    }\n}\n"
        );
    }

    #[test]
    fn blank_lines_are_kept_once_and_never_at_block_edges() {
        let source = "\n\nrole a {\n\n  a b : changes\n\n\n  a c : changes\n\n}\n\n\ntool t\n\n";
        assert_eq!(
            fmt(source),
            "role a {\n    a b : changes\n\n    a c : changes\n}\n\ntool t\n"
        );
    }

    #[test]
    fn empty_blocks_stay_on_one_line_unless_commented() {
        assert_eq!(fmt("role a {   }"), "role a {}\n");
        assert_eq!(fmt("role a { // c\n }"), "role a { // c\n}\n");
        assert_eq!(fmt("role a {\n // c\n }"), "role a {\n    // c\n}\n");
        assert_eq!(fmt("role a robot"), "role a robot\n");
    }

    #[test]
    fn a_comment_inside_a_head_moves_above_it() {
        let source = "/// Doc.\naction // why\n a \"a\" { needs // which\n liquid(main) }\n";
        assert_eq!(
            fmt(source),
            "/// Doc.\n// why\naction a \"a\" {\n    // which\n    needs liquid(main)\n}\n"
        );
    }

    #[test]
    fn crlf_lines_and_comments_before_the_file_doc() {
        let source = "// first\r\n//! File.\r\n\r\n\r\ntool  t // t\r\n";
        assert_eq!(fmt(source), "// first\n//! File.\n\ntool t // t\n");
    }

    #[test]
    fn an_empty_file_stays_empty() {
        assert_eq!(fmt(""), "");
        assert_eq!(fmt("\n\n  \n"), "");
        assert_eq!(fmt("// only\n\n"), "// only\n");
    }
}

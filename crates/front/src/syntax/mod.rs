//! Text -> syntax tree. pest stays inside this module: its pairs become the owned, spanned
//! [`ast`] at once, and its errors become a [`SyntaxError`] in human words.

pub mod ast;

use ast::*;
use grammar::{Rule, SecParser};
use pest::Parser as _;
use pest::iterators::{Pair, Pairs};

mod grammar {
    #![allow(
        missing_docs,
        reason = "pest_derive generates the items; the grammar file documents them"
    )]
    #[derive(pest_derive::Parser)]
    #[grammar = "../../../grammar/sec.pest"]
    pub(super) struct SecParser;
}

/// A file that does not follow the grammar.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    /// Where the parser stopped.
    pub span: Span,
    /// What it expected there, in human words.
    pub expected: Vec<String>,
    /// What it found there.
    pub found: String,
    /// Advice for a common slip the line shows (commas in a list, a SEC row without `:`), when
    /// there is one.
    pub help: Option<String>,
}

impl SyntaxError {
    /// The message: `expected a SEC cell (T, N or A) or `}`, found `X``.
    pub fn message(&self) -> String {
        let expected = match self.expected.as_slice() {
            [] => "something else".to_string(),
            [one] => one.clone(),
            [init @ .., last] => format!("{} or {}", init.join(", "), last),
        };
        format!("expected {expected}, found {}", self.found)
    }
}

/// Parses a whole ontology file.
pub fn parse(text: &str) -> Result<File, SyntaxError> {
    let (file, mut errors) = parse_recovering(text);
    if errors.is_empty() {
        Ok(file)
    } else {
        Err(errors.remove(0))
    }
}

/// Parses a whole file, one top-level declaration at a time: after a syntax error it resumes at
/// the next line that starts (in column 1) with `role`, `property`, `tool`, `category`, `action`
/// or `///`, so one run reports the syntax errors of every declaration. Returns what parsed, and
/// the errors in source order.
///
/// Parsing item by item also keeps pest's token queue the size of one declaration, not of the
/// file, which is what keeps large ontologies linear.
pub fn parse_recovering(text: &str) -> (File, Vec<SyntaxError>) {
    let mut errors = Vec::new();
    let mut file = File {
        doc: Vec::new(),
        includes: Vec::new(),
        items: Vec::new(),
        broken: Vec::new(),
        broken_include: false,
    };
    let whole = Src { text, base: 0 };
    let pos = match parse_rule(Rule::header, whole) {
        Ok(header) => {
            let end = header.as_span().end();
            if let Err(e) = build_header(whole, header, &mut file) {
                errors.push(e);
            }
            end
        }
        Err(e) => {
            errors.push(e);
            file.broken_include = true;
            resume_after(text, 0)
        }
    };
    // A large file is cut at lines that start a declaration and its chunks are parsed on all
    // cores; each chunk is parsed exactly as the whole file would be, and the results are joined
    // in source order, so the outcome does not depend on the cut.
    let bounds = chunk_bounds(text, pos);
    let parts: Vec<Parsed> = if bounds.len() > 2 {
        use rayon::prelude::*;
        bounds
            .par_windows(2)
            .map(|w| parse_items(text, w[0], w[1]))
            .collect()
    } else {
        vec![parse_items(text, pos, text.len())]
    };
    for mut part in parts {
        file.items.append(&mut part.items);
        file.broken.append(&mut part.broken);
        file.broken_include |= part.broken_include;
        errors.append(&mut part.errors);
    }
    (file, errors)
}

/// Below this many bytes a file is parsed on one thread (a chunk costs a thread hand-off).
const PARALLEL_FROM: usize = 64 * 1024;

/// Where to cut `text[from..]` into chunks: about four per thread, each cut moved to the next
/// line that starts a declaration (`role`, `property`, `tool`, `category`, `action`, or the first
/// `///` line above one). `[from, ..., text.len()]`; just the two ends for a small file.
fn chunk_bounds(text: &str, from: usize) -> Vec<usize> {
    let mut bounds = vec![from];
    let size = text.len().saturating_sub(from);
    if size >= PARALLEL_FROM {
        let chunks = 4 * rayon::current_num_threads().max(1);
        let step = size / chunks;
        for i in 1..chunks {
            let cut = declaration_start(text, from + i * step);
            if cut > *bounds.last().unwrap_or(&from) && cut < text.len() {
                bounds.push(cut);
            }
        }
    }
    bounds.push(text.len());
    bounds
}

/// The first line start at or after `at` that begins a declaration, with its doc lines.
fn declaration_start(text: &str, at: usize) -> usize {
    const STARTS: [&str; 5] = ["role ", "property ", "tool ", "category ", "action "];
    let mut line = text[..at.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let mut previous_is_doc = line > 0
        && text[..line - 1]
            .rsplit('\n')
            .next()
            .is_some_and(|l| l.starts_with("///"));
    while line < text.len() {
        let rest = &text[line..];
        let is_doc = rest.starts_with("///");
        if line >= at && !previous_is_doc && (is_doc || STARTS.iter().any(|s| rest.starts_with(s)))
        {
            return line;
        }
        previous_is_doc = is_doc;
        match rest.find('\n') {
            Some(n) => line += n + 1,
            None => break,
        }
    }
    text.len()
}

/// What [`parse_items`] found in a stretch of a file.
struct Parsed {
    items: Vec<Item>,
    /// The names of the declarations that did not parse.
    broken: Vec<String>,
    /// Whether an `include` line did not parse.
    broken_include: bool,
    errors: Vec<SyntaxError>,
}

/// Parses the declarations in `text[start..end]` one at a time, resuming after syntax errors.
fn parse_items(text: &str, start: usize, end: usize) -> Parsed {
    let text = &text[..end];
    let mut items = Vec::new();
    let mut broken = Vec::new();
    let mut broken_include = false;
    let mut errors = Vec::new();
    let mut pos = start;
    while pos < text.len() {
        let rest = Src {
            text: &text[pos..],
            base: pos,
        };
        // Whitespace and comments up to the next declaration; `gap` always matches.
        pos += parse_rule(Rule::gap, rest).map_or(0, |gap| gap.as_span().end());
        if pos >= text.len() {
            break;
        }
        let rest = Src {
            text: &text[pos..],
            base: pos,
        };
        match parse_rule(Rule::item, rest).and_then(|item| {
            let end = item.as_span().end();
            build_item(rest, item).map(|built| (built, end))
        }) {
            Ok((item, end)) => {
                items.push(item);
                pos += end.max(1);
            }
            Err(e) => {
                let at = e.span.start;
                errors.push(e);
                broken.extend(declared_name(rest.text));
                broken_include |= rest.text.starts_with("include");
                pos = resume_after(text, at);
            }
        }
    }
    Parsed {
        items,
        broken,
        broken_include,
        errors,
    }
}

/// The name a declaration that did not parse meant to declare: `wipe` of `action wipe "wipe" {`
/// (after its doc lines), if its first line gets that far.
fn declared_name(declaration: &str) -> Option<String> {
    const KEYWORDS: [&str; 5] = ["role", "property", "tool", "category", "action"];
    let line = declaration
        .lines()
        .map(str::trim_start)
        .find(|line| !line.starts_with("///"))?;
    let mut words = line.split_whitespace();
    let keyword = words.next()?;
    let name: String = words
        .next()?
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    (KEYWORDS.contains(&keyword) && !name.is_empty()).then_some(name)
}

/// Held while pest's process-wide error detail is on (see [`parse_rule`]).
static DETAIL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Parses one rule at the start of `source` (not necessarily to its end).
fn parse_rule(rule: Rule, source: Src<'_>) -> Result<Pair<'_, Rule>, SyntaxError> {
    match SecParser::parse(rule, source.text) {
        Ok(mut pairs) => pairs
            .next()
            .ok_or_else(|| internal(source, 0, "a declaration")),
        Err(_) => {
            // pest tracks the literal tokens it expected only with error detail on, which slows
            // every parse; so parse again with it on, only for a declaration that fails. The
            // flag is process-wide: it is on only while this lock is held, so no caller is left
            // with slow parses, and a failure never reparses while another turned it off.
            // (A parse of another thread in that window is slower, never different.)
            let _detail = DETAIL
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            pest::set_error_detail(true);
            let reparsed = SecParser::parse(rule, source.text);
            pest::set_error_detail(false);
            Err(match reparsed {
                Err(e) => syntax_error(source, &e),
                Ok(_) => internal(source, 0, "a declaration"),
            })
        }
    }
}

/// Where to resume after a syntax error at byte `at`: the next line that starts a declaration.
fn resume_after(text: &str, at: usize) -> usize {
    const STARTS: [&str; 6] = ["role ", "property ", "tool ", "category ", "action ", "///"];
    let mut line_start = text[..at.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    loop {
        let Some(next) = text[line_start..].find('\n') else {
            return text.len();
        };
        line_start += next + 1;
        if STARTS.iter().any(|s| text[line_start..].starts_with(s)) {
            return line_start;
        }
    }
}

/// The human name of a grammar rule, for "expected ..." messages.
fn rule_name(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::ident | Rule::ident_line => "a name",
        Rule::word | Rule::word_line => "a word",
        Rule::string | Rule::string_text => "a display name in double quotes",
        Rule::doc | Rule::file_doc | Rule::doc_text => "a doc comment",
        Rule::include => "`include`",
        Rule::role_decl => "`role`",
        Rule::property_decl => "`property`",
        Rule::tool_decl => "`tool`",
        Rule::category_decl => "`category`",
        Rule::action_decl => "`action`",
        Rule::role_param => "a parameter `(name)`",
        Rule::robot => "`robot`",
        Rule::moved => "`moved`",
        Rule::role_body => "a rule block `{ ... }`",
        Rule::row_rule => "a row rule (`hand main : starts N`)",
        Rule::term | Rule::role_ref => "a role",
        Rule::any => "`*`",
        Rule::pattern => "a pattern (`starts T`, `once N`, `changes`, ...)",
        Rule::subcategory => "a sub-category name",
        Rule::category_clause
        | Rule::roles_clause
        | Rule::sec_clause
        | Rule::require_clause
        | Rule::topology_clause
        | Rule::needs_clause
        | Rule::forbids_clause
        | Rule::uses_clause
        | Rule::primitives_clause => {
            "a clause (`category`, `roles`, `sec`, `require`, `topology`, `needs`, `forbids`, \
             `uses`, `primitives`)"
        }
        Rule::sec_row => "a SEC row (`main primary : T T N`)",
        Rule::cells => "the row's cells (T, N or A)",
        Rule::constraint | Rule::call | Rule::comparison => {
            "a constraint (`touching(a, b)`, `same_support(a, b)`, `a == b`, `a != b`)"
        }
        Rule::not => "`not`",
        Rule::comparator => "`==` or `!=`",
        Rule::need => "a need (`liquid(main)`)",
        Rule::primitive => "a primitive (`move(main, approach)`, `grasp(main)`, ...)",
        Rule::EOI => "the end of the file",
        Rule::header | Rule::gap => return None,
        Rule::item => "a declaration (`role`, `property`, `tool`, `category`, `action`)",
        Rule::clause
        | Rule::role_modifier
        | Rule::file
        | Rule::WHITESPACE
        | Rule::COMMENT
        | Rule::inline
        | Rule::rest_of_line => return None,
    })
}

fn syntax_error(src: Src<'_>, error: &pest::error::Error<Rule>) -> SyntaxError {
    let source = src.text;
    let mut position = match error.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let attempts = error.parse_attempts();
    // pest reports where the failing rule began; the literal it tried furthest along is where a
    // reader has to look (`main primary T T`: the missing `:` before the first `T`). There, only
    // those literals were expected.
    let further = attempts
        .as_ref()
        .filter(|a| !a.expected_tokens().is_empty())
        .map(|a| a.max_position)
        .filter(|&p| p > position);
    if let Some(p) = further {
        position = p;
    }
    let mut expected: Vec<String> = Vec::new();
    if let (None, pest::error::ErrorVariant::ParsingError { positives, .. }) =
        (further, &error.variant)
    {
        expected.extend(
            positives
                .iter()
                .filter_map(|&r| rule_name(r))
                .map(String::from),
        );
    }
    if let Some(attempts) = attempts {
        for token in attempts.expected_tokens() {
            // pest does not export the token type; its Display is the literal itself, and
            // character ranges (`a..z`) and built-in rules are covered by the rule names.
            let token = token.to_string();
            let is_range = token.chars().count() == 4 && token.contains("..");
            // Comment markers and the characters inside names and words are never what a
            // reader was about to write; the rule names above cover names and words.
            let noise = [
                "//", "///", "////", "//!", "_", "-", "?", ".", "#", "+", "\\", "\"",
            ];
            if token != "BUILTIN_RULE"
                && !is_range
                && !token.trim().is_empty()
                && !noise.contains(&token.as_str())
            {
                expected.push(format!("`{token}`"));
            }
        }
    }
    // Clause keywords come both as a rule and as literals: keep the rule's summary only.
    let clause = rule_name(Rule::sec_clause).unwrap_or_default();
    if expected.iter().any(|e| e == clause) {
        const KEYWORDS: [&str; 9] = [
            "`category`",
            "`roles`",
            "`sec`",
            "`require`",
            "`topology`",
            "`needs`",
            "`forbids`",
            "`uses`",
            "`primitives`",
        ];
        expected.retain(|e| !KEYWORDS.contains(&e.as_str()));
    }
    expected.sort();
    expected.dedup();
    let (found, len) = found_at(source, position);
    let help = slip_help(source, position, &found);
    SyntaxError {
        span: Span {
            start: src.base + position,
            end: src.base + position + len,
        },
        expected,
        found,
        help,
    }
}

/// Help for the slips people make most (`docs/errors.md`, `syntax`), from the line at
/// `position`: commas in a line-based list, `:` missing from a SEC row or a row rule.
fn slip_help(source: &str, position: usize, found: &str) -> Option<String> {
    let at = position.min(source.len());
    let start = source[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = source[at..].find('\n').map_or(source.len(), |i| at + i);
    let line = source[start..end].trim();
    let first = line.split_whitespace().next().unwrap_or_default();
    let spaced = |list: &str| {
        list.replace(',', " ")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    if found == "`,`" {
        return match first {
            "roles" | "topology" | "uses" => Some(format!(
                "a `{first}` list ends at the end of its line and separates its words with spaces, not commas: `{}`",
                spaced(line)
            )),
            _ if line.contains(':') && !line.contains('(') => Some(format!(
                "SEC cells are separated by spaces, not commas: `{}`",
                spaced(line)
            )),
            _ => None,
        };
    }
    // `hand main N T N`: three or more words, no colon, inside a block (perhaps opened on the
    // same line: `sec { hand main N T N }`).
    let row = line.rsplit('{').next().unwrap_or(line);
    let words: Vec<&str> = row.trim_end_matches('}').split_whitespace().collect();
    let is_keyword = words.first().is_some_and(|w| {
        [
            "role", "action", "category", "property", "tool", "include", "roles", "topology",
            "uses",
        ]
        .contains(w)
    });
    if !row.contains(':') && words.len() >= 3 && !is_keyword && !row.contains('(') {
        return Some(format!(
            "a SEC row (or a role's row rule) puts `:` between the pair and the rest: `{} {} : {}`",
            words[0],
            words[1],
            words[2..].join(" ")
        ));
    }
    None
}

/// Describes the token at a byte position: `` `word` ``, `the end of the file`, `a new line`.
fn found_at(source: &str, position: usize) -> (String, usize) {
    let rest = source.get(position..).unwrap_or("");
    let Some(first) = rest.chars().next() else {
        return ("the end of the file".to_string(), 0);
    };
    if first == '\n' || first == '\r' {
        return ("the end of the line".to_string(), 1);
    }
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let len = if is_word(first) {
        rest.find(|c: char| !is_word(c)).unwrap_or(rest.len())
    } else {
        first.len_utf8()
    };
    (format!("`{}`", &rest[..len]), len)
}

fn internal(source: Src<'_>, position: usize, rule: &str) -> SyntaxError {
    // The grammar guarantees the shape of every pair; reaching this is a bug in this module,
    // reported as a syntax error rather than a panic.
    let (found, len) = found_at(source.text, position);
    SyntaxError {
        span: Span {
            start: source.base + position,
            end: source.base + position + len,
        },
        expected: vec![format!("{rule} (internal error in secc: please report)")],
        found,
        help: None,
    }
}

fn span_of(source: Src<'_>, pair: &Pair<'_, Rule>) -> Span {
    let s = pair.as_span();
    Span {
        start: source.base + s.start(),
        end: source.base + s.end(),
    }
}

/// The text pest is parsing (one declaration at a time) and where it starts in the file, so
/// every span is a byte offset into the whole file.
#[derive(Clone, Copy)]
struct Src<'i> {
    text: &'i str,
    base: usize,
}

/// The children of a pair, taken one rule at a time.
struct Children<'i> {
    source: Src<'i>,
    end: usize,
    pairs: Pairs<'i, Rule>,
}

impl<'i> Children<'i> {
    fn of(source: Src<'i>, pair: Pair<'i, Rule>) -> Self {
        let end = pair.as_span().end();
        Children {
            source,
            end,
            pairs: pair.into_inner(),
        }
    }

    /// The next child, which must be `rule`.
    fn expect(&mut self, rule: Rule) -> Result<Pair<'i, Rule>, SyntaxError> {
        match self.pairs.next() {
            Some(p) if p.as_rule() == rule => Ok(p),
            Some(p) => Err(internal(
                self.source,
                p.as_span().start(),
                &format!("{rule:?}"),
            )),
            None => Err(internal(self.source, self.end, &format!("{rule:?}"))),
        }
    }

    /// The next child if it is `rule`.
    fn optional(&mut self, rule: Rule) -> Option<Pair<'i, Rule>> {
        match self.pairs.peek() {
            Some(p) if p.as_rule() == rule => self.pairs.next(),
            _ => None,
        }
    }

    /// All following children that are `rule`.
    fn many(&mut self, rule: Rule) -> Vec<Pair<'i, Rule>> {
        let mut out = Vec::new();
        while let Some(p) = self.optional(rule) {
            out.push(p);
        }
        out
    }

    fn rest(self) -> Pairs<'i, Rule> {
        self.pairs
    }
}

fn ident(source: Src<'_>, pair: Pair<'_, Rule>) -> Ident {
    Ident {
        name: pair.as_str().to_string(),
        span: span_of(source, &pair),
    }
}

fn docs(pairs: Vec<Pair<'_, Rule>>) -> Vec<String> {
    pairs
        .into_iter()
        .map(|p| {
            let text = p.into_inner().next().map(|t| t.as_str()).unwrap_or("");
            // `/// text` documents "text": drop the one space after the slashes.
            text.strip_prefix(' ')
                .unwrap_or(text)
                .trim_end()
                .to_string()
        })
        .collect()
}

fn build_header(
    source: Src<'_>,
    header: Pair<'_, Rule>,
    file: &mut File,
) -> Result<(), SyntaxError> {
    let mut c = Children::of(source, header);
    file.doc = docs(c.many(Rule::file_doc));
    for inc in c.many(Rule::include) {
        let string = Children::of(source, inc).expect(Rule::string)?;
        let text = string_text(source, string.clone())?;
        file.includes.push(Include {
            path: text.name,
            span: span_of(source, &string),
        });
    }
    Ok(())
}

fn build_item(source: Src<'_>, item: Pair<'_, Rule>) -> Result<Item, SyntaxError> {
    let mut ic = Children::of(source, item);
    let doc = docs(ic.many(Rule::doc));
    let Some(pair) = ic.rest().next() else {
        return Err(internal(source, 0, "declaration"));
    };
    Ok(match pair.as_rule() {
        Rule::role_decl => Item::Role(build_role(source, pair, doc)?),
        Rule::property_decl => Item::Property(PropertyDecl {
            doc,
            span: span_of(source, &pair),
            name: ident(source, Children::of(source, pair).expect(Rule::ident)?),
        }),
        Rule::tool_decl => Item::Tool(ToolDecl {
            doc,
            span: span_of(source, &pair),
            name: ident(source, Children::of(source, pair).expect(Rule::ident)?),
        }),
        Rule::category_decl => Item::Category(build_category(source, pair, doc)?),
        Rule::action_decl => Item::Action(build_action(source, pair, doc)?),
        _ => return Err(internal(source, pair.as_span().start(), "declaration")),
    })
}

fn string_text(source: Src<'_>, string: Pair<'_, Rule>) -> Result<Ident, SyntaxError> {
    let span = span_of(source, &string);
    let raw = Children::of(source, string).expect(Rule::string_text)?;
    Ok(Ident {
        name: raw.as_str().replace("\\\"", "\"").replace("\\\\", "\\"),
        span,
    })
}

fn build_role(
    source: Src<'_>,
    pair: Pair<'_, Rule>,
    doc: Vec<String>,
) -> Result<RoleDecl, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let name = ident(source, c.expect(Rule::ident)?);
    let param = match c.optional(Rule::role_param) {
        Some(p) => Some(ident(source, Children::of(source, p).expect(Rule::ident)?)),
        None => None,
    };
    let mut modifiers = Vec::new();
    while let Some(m) = c.optional(Rule::robot).or_else(|| c.optional(Rule::moved)) {
        modifiers.push(ident(source, m));
    }
    let mut rules = Vec::new();
    if let Some(body) = c.optional(Rule::role_body) {
        for rule in Children::of(source, body).many(Rule::row_rule) {
            rules.push(build_rule(source, rule)?);
        }
    }
    Ok(RoleDecl {
        doc,
        name,
        param,
        modifiers,
        rules,
        span,
    })
}

fn build_rule(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<Rule_, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let a = build_term(source, c.expect(Rule::term)?)?;
    let b = build_term(source, c.expect(Rule::term)?)?;
    let mut patterns = Vec::new();
    for p in c.many(Rule::pattern) {
        let span = span_of(source, &p);
        let mut pc = Children::of(source, p);
        let keyword = ident(source, pc.expect(Rule::ident)?);
        let operand = pc.optional(Rule::word).map(|p| ident(source, p));
        patterns.push(PatternAst {
            keyword,
            operand,
            span,
        });
    }
    Ok(Rule_ {
        a,
        b,
        patterns,
        span,
    })
}

/// `ast::Rule`, renamed here because pest's generated enum is also called `Rule`.
type Rule_ = ast::Rule;

fn build_term(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<TermAst, SyntaxError> {
    let mut c = Children::of(source, pair);
    if let Some(any) = c.optional(Rule::any) {
        return Ok(TermAst::Any(span_of(source, &any)));
    }
    Ok(TermAst::Ref(build_role_ref(
        source,
        c.expect(Rule::role_ref)?,
    )?))
}

fn build_role_ref(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<RoleRefAst, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let first = ident(source, c.expect(Rule::ident)?);
    Ok(match c.optional(Rule::ident) {
        Some(inner) => RoleRefAst {
            function: Some(first),
            role: ident(source, inner),
            span,
        },
        None => RoleRefAst {
            function: None,
            role: first,
            span,
        },
    })
}

fn build_category(
    source: Src<'_>,
    pair: Pair<'_, Rule>,
    doc: Vec<String>,
) -> Result<CategoryDecl, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let name = ident(source, c.expect(Rule::ident)?);
    let mut subcategories = Vec::new();
    for sub in c.many(Rule::subcategory) {
        let mut sc = Children::of(source, sub);
        let doc = docs(sc.many(Rule::doc));
        subcategories.push((doc, ident(source, sc.expect(Rule::ident)?)));
    }
    Ok(CategoryDecl {
        doc,
        name,
        subcategories,
        span,
    })
}

fn build_action(
    source: Src<'_>,
    pair: Pair<'_, Rule>,
    doc: Vec<String>,
) -> Result<ActionDecl, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let id = ident(source, c.expect(Rule::ident)?);
    let name = string_text(source, c.expect(Rule::string)?)?;
    let mut clauses = Vec::new();
    for clause in c.rest() {
        clauses.push(build_clause(source, clause)?);
    }
    Ok(ActionDecl {
        doc,
        ident: id,
        name,
        clauses,
        span,
    })
}

fn build_clause(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<Clause, SyntaxError> {
    let span = span_of(source, &pair);
    let rule = pair.as_rule();
    let mut c = Children::of(source, pair);
    Ok(match rule {
        Rule::category_clause => Clause::Category {
            category: ident(source, c.expect(Rule::ident)?),
            subcategory: ident(source, c.expect(Rule::ident)?),
            span,
        },
        Rule::roles_clause => {
            let line = c.expect(Rule::ident_line)?;
            Clause::Roles {
                roles: line.into_inner().map(|p| ident(source, p)).collect(),
                span,
            }
        }
        Rule::sec_clause => {
            let mut rows = Vec::new();
            for row in c.many(Rule::sec_row) {
                let span = span_of(source, &row);
                let mut rc = Children::of(source, row);
                let a = build_role_ref(source, rc.expect(Rule::role_ref)?)?;
                let b = build_role_ref(source, rc.expect(Rule::role_ref)?)?;
                let cells = rc
                    .expect(Rule::cells)?
                    .into_inner()
                    .map(|p| ident(source, p))
                    .collect();
                rows.push(SecRowAst { a, b, cells, span });
            }
            Clause::Sec { rows, span }
        }
        Rule::require_clause => {
            let mut constraints = Vec::new();
            for constraint in c.many(Rule::constraint) {
                constraints.push(build_constraint(source, constraint)?);
            }
            let span = ending_at(span, constraints.last().map(|c| c.span));
            Clause::Require { constraints, span }
        }
        Rule::topology_clause => {
            let role = build_role_ref(source, c.expect(Rule::role_ref)?)?;
            let cases = c
                .expect(Rule::word_line)?
                .into_inner()
                .map(|p| ident(source, p))
                .collect();
            Clause::Topology { role, cases, span }
        }
        Rule::needs_clause => {
            let mut needs = Vec::new();
            for need in c.many(Rule::need) {
                needs.push(build_need(source, need)?);
            }
            let span = ending_at(span, needs.last().map(|n| n.span));
            Clause::Needs { needs, span }
        }
        Rule::forbids_clause => {
            let mut forbids = Vec::new();
            for need in c.many(Rule::need) {
                forbids.push(build_need(source, need)?);
            }
            let span = ending_at(span, forbids.last().map(|n| n.span));
            Clause::Forbids { forbids, span }
        }
        Rule::uses_clause => Clause::Uses {
            tool: ident(source, c.expect(Rule::ident)?),
            span,
        },
        Rule::primitives_clause => {
            let mut primitives = Vec::new();
            for prim in c.many(Rule::primitive) {
                let span = span_of(source, &prim);
                let mut pc = Children::of(source, prim);
                let name = ident(source, pc.expect(Rule::ident)?);
                let object = build_role_ref(source, pc.expect(Rule::role_ref)?)?;
                let transform = pc.optional(Rule::ident).map(|p| ident(source, p));
                primitives.push(PrimitiveAst {
                    name,
                    object,
                    transform,
                    span,
                });
            }
            Clause::Primitives { primitives, span }
        }
        _ => return Err(internal(source, span.start, "clause")),
    })
}

/// The span of a clause that ends in a comma-separated list, up to its last item: pest counts the
/// whitespace and comments it skipped while looking for one more `,` as part of the pair, so the
/// pair's own span runs on to the next clause.
fn ending_at(span: Span, last: Option<Span>) -> Span {
    match last {
        Some(last) => Span {
            start: span.start,
            end: last.end,
        },
        None => span,
    }
}

/// `liquid(main)`, in `needs` and in `forbids`.
fn build_need(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<NeedAst, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let property = ident(source, c.expect(Rule::ident)?);
    let role = build_role_ref(source, c.expect(Rule::role_ref)?)?;
    Ok(NeedAst {
        property,
        role,
        span,
    })
}

fn build_constraint(source: Src<'_>, pair: Pair<'_, Rule>) -> Result<ConstraintAst, SyntaxError> {
    let span = span_of(source, &pair);
    let mut c = Children::of(source, pair);
    let negated = c.optional(Rule::not).is_some();
    if let Some(call) = c.optional(Rule::call) {
        let mut cc = Children::of(source, call);
        let name = ident(source, cc.expect(Rule::ident)?);
        let a = build_role_ref(source, cc.expect(Rule::role_ref)?)?;
        let b = build_role_ref(source, cc.expect(Rule::role_ref)?)?;
        return Ok(ConstraintAst {
            kind: ConstraintKind::Call { name, negated },
            a,
            b,
            span,
        });
    }
    let mut cc = Children::of(source, c.expect(Rule::comparison)?);
    let a = build_role_ref(source, cc.expect(Rule::role_ref)?)?;
    let equal = cc.expect(Rule::comparator)?.as_str() == "==";
    let b = build_role_ref(source, cc.expect(Rule::role_ref)?)?;
    Ok(ConstraintAst {
        kind: ConstraintKind::Compare { equal },
        a,
        b,
        span,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_sketch_of_an_action() {
        let src = r#"
/// Lift the main off the primary.
action put_on_top "put on top" {
    category without_main_support / primary_is_secondary_support
    roles hand main primary secondary
    sec {
        hand main      : N T T T N
        main primary   : T T N N N // it leaves the primary
        main secondary : N N N T T
    }
    require touching(main, primary), not touching(main, secondary), primary != support(main)
    topology main: single neighbour
    primitives { move(main, approach) grasp(main) move(home) }
}
"#;
        let file = parse(src).expect("parses");
        let Item::Action(action) = &file.items[0] else {
            panic!("not an action")
        };
        assert_eq!(action.name.name, "put on top");
        assert_eq!(action.doc, vec!["Lift the main off the primary."]);
        let Clause::Sec { rows, .. } = &action.clauses[2] else {
            panic!("not a sec")
        };
        assert_eq!(rows.len(), 3);
        let cells: Vec<_> = rows[1].cells.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(cells, ["T", "T", "N", "N", "N"]);
        let Clause::Require { constraints, .. } = &action.clauses[3] else {
            panic!("not a require")
        };
        assert_eq!(constraints.len(), 3);
        assert!(matches!(
            constraints[1].kind,
            ConstraintKind::Call { negated: true, .. }
        ));
    }

    /// A file large enough to be cut into chunks: `n` actions, every `broken`-th one with a
    /// syntax error.
    fn large(n: usize, broken: usize) -> String {
        let mut text = String::from("//! large\n");
        for i in 0..n {
            let roles = if broken > 0 && i % broken == 0 {
                "hand, main"
            } else {
                "hand main"
            };
            text.push_str(&format!(
                "/// Action {i}.\n/// Two doc lines.\naction a{i} \"a {i}\" {{\n    category c / s\n    roles {roles}\n    sec {{\n        hand main : N T N\n    }}\n    primitives {{ move(main, push) move(home) }}\n}}\n\n"
            ));
        }
        text
    }

    #[test]
    fn chunked_parsing_equals_parsing_on_one_thread() {
        for broken in [0, 7] {
            let text = large(2000, broken);
            assert!(chunk_bounds(&text, 0).len() > 2, "the file is cut");
            let (file, errors) = parse_recovering(&text);
            let one_thread = parse_items(&text, "//! large\n".len(), text.len());
            let items = one_thread.items;
            assert_eq!(file.items, items);
            assert_eq!(errors, one_thread.errors);
            assert_eq!(file.broken, one_thread.broken);
            assert_eq!(
                items.len(),
                2000 - if broken > 0 {
                    2000_usize.div_ceil(broken)
                } else {
                    0
                }
            );
        }
    }

    #[test]
    fn parses_moved_roles_vetoes_and_tools() {
        let src = r#"
/// Cuts.
tool knife
role load moved { main load : changes }
role odd robot moved moved
action cut "cut" {
    forbids rigid(main),
            liquid(support(main))
    uses knife
}
"#;
        let file = parse(src).expect("parses");
        let [
            Item::Tool(tool),
            Item::Role(load),
            Item::Role(odd),
            Item::Action(cut),
        ] = file.items.as_slice()
        else {
            panic!("not a tool, two roles and an action: {:?}", file.items)
        };
        assert_eq!(
            (tool.name.name.as_str(), tool.doc.clone()),
            ("knife", vec!["Cuts.".into()])
        );
        assert!(load.modifier("moved").is_some() && load.modifier("robot").is_none());
        assert_eq!(load.rules.len(), 1);
        let words: Vec<&str> = odd.modifiers.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(words, ["robot", "moved", "moved"]);
        let [Clause::Forbids { forbids, span }, Clause::Uses { tool, .. }] = cut.clauses.as_slice()
        else {
            panic!("not forbids and uses: {:?}", cut.clauses)
        };
        let vetoes: Vec<String> = forbids
            .iter()
            .map(|f| format!("{}({})", f.property.name, f.role.text()))
            .collect();
        assert_eq!(vetoes, ["rigid(main)", "liquid(support(main))"]);
        // The clause ends at its last veto, not at the next clause.
        assert!(src[span.start..span.end].ends_with("liquid(support(main))"));
        assert_eq!(tool.name, "knife");
    }

    #[test]
    fn uses_takes_its_tool_on_the_same_line() {
        let err = parse("action a \"a\" {\n    uses\n    knife\n}").unwrap_err();
        assert_eq!(err.found, "the end of the line", "{}", err.message());
    }

    #[test]
    fn syntax_errors_speak_human() {
        let err = parse("action a \"a\" { sec { main primary T T } }").unwrap_err();
        let message = err.message();
        assert!(message.contains("`:`"), "{message}");
        assert!(!message.contains("role_ref"), "{message}");
    }
}

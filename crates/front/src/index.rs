//! What an editor asks about an ontology file, answered without a protocol: every declaration
//! (with its file, span and documentation) and every use of a name, built from the syntax trees
//! of a file and its includes; then pure queries by byte offset (hover, definition, completion)
//! and the symbols of a file. `secc lsp` (`src/cli/lsp/`) is a thin layer over this module.
//!
//! The index uses the syntax tree and the model's vocabularies (cells, topologies, transforms,
//! patterns, primitives); it never runs the checker, so a half-typed file still answers: the
//! parser keeps every declaration that parsed.

use crate::check::SourceFile;
use crate::syntax::ast::{self, Clause, Item, RoleRefAst, Span};
use secc_model::ontology::{Cell, Pattern, Primitive, Topology, Transform};
use std::path::PathBuf;

/// The kinds of things an ontology declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DeclKind {
    /// `role`, also the derived role `support(of)`.
    Role,
    /// `property`.
    Property,
    /// `tool`.
    Tool,
    /// `category`.
    Category,
    /// A sub-category inside a `category`.
    Subcategory,
    /// `action`.
    Action,
}

impl DeclKind {
    /// The kind in words, as hovers and completions show it.
    pub fn word(self) -> &'static str {
        match self {
            DeclKind::Role => "role",
            DeclKind::Property => "property",
            DeclKind::Tool => "tool kind",
            DeclKind::Category => "category",
            DeclKind::Subcategory => "sub-category",
            DeclKind::Action => "action",
        }
    }
}

/// What a name stands for: its kind and name, and for a sub-category its category (two
/// categories may have sub-categories of the same name).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Name {
    /// The kind.
    pub kind: DeclKind,
    /// The name as written.
    pub name: String,
    /// The category of a sub-category.
    pub parent: Option<String>,
}

impl Name {
    fn new(kind: DeclKind, name: &str) -> Name {
        Name {
            kind,
            name: name.to_string(),
            parent: None,
        }
    }
}

/// A declaration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decl {
    /// What it declares.
    pub name: Name,
    /// The file it is in (an index into the index's files).
    pub file: usize,
    /// Its name in that file.
    pub span: Span,
    /// The whole declaration as far as the syntax tree knows it (from its name to its last part).
    pub extent: Span,
    /// Its hover text (Markdown): kind, name, documentation, and what defines it.
    pub hover: String,
}

/// What a word in the source stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A declared name (or one that should be declared).
    Decl(Name),
    /// A SEC cell or the cell of a pattern.
    Cell(Cell),
    /// A topology case.
    Topology(Topology),
    /// A transform of `move`.
    Transform(Transform),
    /// A primitive's name (`move`, `grasp`, `release`).
    Primitive(&'static str),
    /// A pattern keyword of a row rule (`starts`, `changes`, ...).
    Pattern(&'static str),
    /// The path of an `include`, resolved as the compiler resolves it.
    Include(PathBuf),
}

/// A word of the source and what it stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Occurrence {
    /// The file it is in.
    pub file: usize,
    /// Where.
    pub span: Span,
    /// What it stands for.
    pub target: Target,
}

/// The answer to a hover.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Hover {
    /// Markdown.
    pub markdown: String,
    /// The word hovered.
    pub span: Span,
}

/// Where something is defined.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Definition {
    /// A declaration: its file (an index into the index's files) and name span.
    Decl {
        /// The file.
        file: usize,
        /// The declared name.
        span: Span,
    },
    /// A whole file (the target of an `include`).
    File(PathBuf),
}

/// What kind of word a completion offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CompletionKind {
    /// A declaration or clause keyword.
    Keyword,
    /// A declared name.
    Decl(DeclKind),
    /// A SEC cell.
    Cell,
    /// A topology case.
    Topology,
    /// A transform.
    Transform,
    /// A pattern keyword of a row rule.
    Pattern,
    /// A primitive's name.
    Primitive,
    /// `*` in a row rule.
    AnyRole,
}

/// One completion.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Completion {
    /// The word to insert.
    pub label: String,
    /// What it is.
    pub kind: CompletionKind,
    /// One line about it.
    pub detail: String,
    /// More about it (Markdown), possibly empty.
    pub documentation: String,
}

/// A declaration as an outline shows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Symbol {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: DeclKind,
    /// The whole declaration.
    pub extent: Span,
    /// Its name.
    pub span: Span,
}

/// Declarations and uses of names of one ontology file and its includes.
#[derive(Debug, Clone)]
pub struct Index {
    /// Included files first, the root last (the compiler's order).
    files: Vec<SourceFile>,
    decls: Vec<Decl>,
    occurrences: Vec<Occurrence>,
}

impl Index {
    /// Indexes `text`, the file `file_name`, and the files it includes (read from disk relative
    /// to `file_name`, as the compiler reads them).
    pub fn build(text: &str, file_name: &str) -> Index {
        let loaded = crate::compile::load_for_editor(text, file_name);
        let mut builder = Builder::default();
        for (fi, (file, ast)) in loaded.iter().enumerate() {
            builder.file(fi, file, ast);
        }
        Index {
            files: loaded.into_iter().map(|(file, _)| file).collect(),
            decls: builder.decls,
            occurrences: builder.occurrences,
        }
    }

    /// The root file's index.
    pub fn root(&self) -> usize {
        self.files.len().saturating_sub(1)
    }

    /// A file by index.
    pub fn file(&self, file: usize) -> Option<&SourceFile> {
        self.files.get(file)
    }

    /// Every declaration, included files first.
    pub fn decls(&self) -> &[Decl] {
        &self.decls
    }

    /// The first declaration of a name (the one the checker keeps).
    pub fn find(&self, name: &Name) -> Option<&Decl> {
        self.decls.iter().find(|d| d.name == *name)
    }

    /// The declaration an occurrence names: the one it is the name of (a second declaration of
    /// a name is still itself), else the first of its name.
    fn resolve(&self, occurrence: &Occurrence) -> Option<&Decl> {
        let Target::Decl(name) = &occurrence.target else {
            return None;
        };
        self.decls
            .iter()
            .find(|d| d.file == occurrence.file && d.span == occurrence.span)
            .or_else(|| self.find(name))
    }

    /// The word at byte `offset` of `file`, touching it at either end; the narrower of two
    /// candidates, and one the offset is inside rather than just after.
    pub fn occurrence_at(&self, file: usize, offset: usize) -> Option<&Occurrence> {
        self.occurrences
            .iter()
            .filter(|o| o.file == file && o.span.start <= offset && offset <= o.span.end)
            .min_by_key(|o| (offset == o.span.end, o.span.len()))
    }

    /// The hover text of the word at `offset`.
    pub fn hover(&self, file: usize, offset: usize) -> Option<Hover> {
        let occurrence = self.occurrence_at(file, offset)?;
        let markdown = match &occurrence.target {
            Target::Decl(name) => match self.resolve(occurrence) {
                Some(decl) => decl.hover.clone(),
                None => format!(
                    "`{}`: no {} of this name is declared",
                    name.name,
                    name.kind.word()
                ),
            },
            Target::Cell(cell) => format!("SEC cell `{}`: {}", cell.symbol(), cell.meaning()),
            Target::Topology(t) => format!("topology `{}`: {}", t.keyword(), t.meaning()),
            Target::Transform(t) => format!("transform `{}`: {}", t.keyword(), t.meaning()),
            Target::Primitive(p) => format!("primitive {}", Primitive::meaning(p).unwrap_or(p)),
            Target::Pattern(p) => format!("pattern {}", Pattern::meaning(p).unwrap_or(p)),
            Target::Include(path) => format!("includes `{}`", path.display()),
        };
        Some(Hover {
            markdown,
            span: occurrence.span,
        })
    }

    /// Where the word at `offset` is defined.
    pub fn definition(&self, file: usize, offset: usize) -> Option<Definition> {
        let occurrence = self.occurrence_at(file, offset)?;
        match &occurrence.target {
            Target::Decl(_) => self.resolve(occurrence).map(|d| Definition::Decl {
                file: d.file,
                span: d.span,
            }),
            Target::Include(path) => Some(Definition::File(path.clone())),
            _ => None,
        }
    }

    /// The declarations of `file`, in source order.
    pub fn symbols(&self, file: usize) -> Vec<Symbol> {
        self.decls
            .iter()
            .filter(|d| d.file == file)
            .map(|d| Symbol {
                name: d.name.name.clone(),
                kind: d.name.kind,
                extent: d.extent,
                span: d.span,
            })
            .collect()
    }

    /// What may be written at byte `offset` of `file`, from what surrounds it.
    pub fn completions(&self, file: usize, offset: usize) -> Vec<Completion> {
        let Some(source) = self.files.get(file) else {
            return Vec::new();
        };
        let mut out = match completion_context(&source.text, offset) {
            Context::Nothing => Vec::new(),
            Context::Declaration => keywords(Item::KEYWORDS.iter().chain(&["include"])),
            Context::Clause => keywords(Clause::KEYWORDS.iter()),
            Context::Decl(kind) => self.declared(kind, None),
            Context::Subcategory(category) => self.declared(DeclKind::Subcategory, Some(&category)),
            Context::MoveObject => {
                let mut roles = self.declared(DeclKind::Role, None);
                let home = Transform::Home;
                roles.push(word(
                    home.keyword(),
                    CompletionKind::Transform,
                    home.meaning(),
                ));
                roles
            }
            Context::RuleTerm => {
                let mut roles = self.declared(DeclKind::Role, None);
                roles.push(word("*", CompletionKind::AnyRole, "any role"));
                roles
            }
            Context::Cell => Cell::ALL
                .iter()
                .map(|c| word(&c.symbol().to_string(), CompletionKind::Cell, c.meaning()))
                .collect(),
            Context::Topology => Topology::ALL
                .iter()
                .map(|t| word(t.keyword(), CompletionKind::Topology, t.meaning()))
                .collect(),
            Context::Transform => Transform::ALL
                .iter()
                // `home` is the object of `move(home)`, never a transform.
                .filter(|t| **t != Transform::Home)
                .map(|t| word(t.keyword(), CompletionKind::Transform, t.meaning()))
                .collect(),
            Context::Pattern => keywords(Pattern::KEYWORDS.iter())
                .into_iter()
                .map(|c| Completion {
                    kind: CompletionKind::Pattern,
                    ..c
                })
                .collect(),
            Context::Primitive => Primitive::KEYWORDS
                .iter()
                .map(|p| {
                    let meaning = Primitive::meaning(p).unwrap_or("");
                    word(p, CompletionKind::Primitive, meaning)
                })
                .collect(),
        };
        // A name declared twice (an error the checker reports) is offered once.
        let mut seen = std::collections::HashSet::new();
        out.retain(|c| seen.insert(c.label.clone()));
        out
    }

    /// Completions for the declared names of one kind (of one category, for sub-categories).
    fn declared(&self, kind: DeclKind, parent: Option<&str>) -> Vec<Completion> {
        self.decls
            .iter()
            .filter(|d| {
                d.name.kind == kind && (parent.is_none() || d.name.parent.as_deref() == parent)
            })
            .map(|d| Completion {
                label: d.name.name.clone(),
                kind: CompletionKind::Decl(kind),
                detail: kind.word().to_string(),
                documentation: d.hover.clone(),
            })
            .collect()
    }
}

fn word(label: &str, kind: CompletionKind, detail: &str) -> Completion {
    Completion {
        label: label.to_string(),
        kind,
        detail: detail.to_string(),
        documentation: String::new(),
    }
}

fn keywords<'a>(words: impl Iterator<Item = &'a &'static str>) -> Vec<Completion> {
    words
        .map(|w| word(w, CompletionKind::Keyword, "keyword"))
        .collect()
}

/// Collects declarations and occurrences, one file at a time.
#[derive(Default)]
struct Builder {
    decls: Vec<Decl>,
    occurrences: Vec<Occurrence>,
}

impl Builder {
    fn file(&mut self, fi: usize, file: &SourceFile, ast: &ast::File) {
        for include in &ast.includes {
            // A built-in ontology (`secc:paper`) is named as it is written, not as a path.
            let path = match include.path.starts_with(crate::compile::BUILTIN_PREFIX) {
                true => std::path::PathBuf::from(&include.path),
                false => crate::compile::include_path(&file.name, &include.path),
            };
            self.occur(fi, include.span, Target::Include(path));
        }
        for item in &ast.items {
            match item {
                Item::Role(role) => self.role(fi, file, role),
                Item::Property(p) => self.simple(fi, DeclKind::Property, &p.doc, &p.name),
                Item::Tool(t) => self.simple(fi, DeclKind::Tool, &t.doc, &t.name),
                Item::Category(c) => self.category(fi, c),
                Item::Action(a) => self.action(fi, a),
            }
        }
    }

    fn occur(&mut self, file: usize, span: Span, target: Target) {
        self.occurrences.push(Occurrence { file, span, target });
    }

    /// A declaration, and its name as an occurrence of itself (hovering a declared name shows
    /// its documentation too).
    fn declare(&mut self, file: usize, name: Name, span: Span, extent: Span, hover: String) {
        self.occur(file, span, Target::Decl(name.clone()));
        self.decls.push(Decl {
            name,
            file,
            span,
            extent,
            hover,
        });
    }

    fn name_use(&mut self, file: usize, kind: DeclKind, ident: &ast::Ident) {
        self.occur(file, ident.span, Target::Decl(Name::new(kind, &ident.name)));
    }

    /// `main`, or `support(main)`: `support` is the derived role, `main` a role.
    fn role_ref(&mut self, file: usize, r: &RoleRefAst) {
        if let Some(function) = &r.function {
            self.name_use(file, DeclKind::Role, function);
        }
        self.name_use(file, DeclKind::Role, &r.role);
    }

    fn cell(&mut self, file: usize, w: &ast::Word) {
        if let Some(cell) = Cell::from_symbol(&w.name) {
            self.occur(file, w.span, Target::Cell(cell));
        }
    }

    fn simple(&mut self, file: usize, kind: DeclKind, doc: &[String], name: &ast::Ident) {
        let hover = heading(kind.word(), &name.name, doc, &[]);
        self.declare(
            file,
            Name::new(kind, &name.name),
            name.span,
            name.span,
            hover,
        );
    }

    fn role(&mut self, fi: usize, file: &SourceFile, role: &ast::RoleDecl) {
        let mut title = role.name.name.clone();
        if let Some(param) = &role.param {
            title = format!("{title}({})", param.name);
        }
        for m in &role.modifiers {
            title = format!("{title} {}", m.name);
        }
        // The row rules as written are what defines a role.
        let rules: Vec<&str> = role
            .rules
            .iter()
            .filter_map(|r| file.text.get(r.span.start..r.span.end))
            .collect();
        let mut hover = heading("role", &title, &role.doc, &[]);
        if !rules.is_empty() {
            hover.push_str(&format!("\n\n```sec\n{}\n```", rules.join("\n")));
        }
        let extent = role.rules.iter().fold(role.name.span, |s, r| s.to(r.span));
        let name = Name::new(DeclKind::Role, &role.name.name);
        self.declare(fi, name, role.name.span, extent, hover);
        let param = role.param.as_ref().map(|p| p.name.as_str());
        for rule in &role.rules {
            for term in [&rule.a, &rule.b] {
                match term {
                    ast::TermAst::Any(_) => {}
                    // The parameter of `support(of)` names no role.
                    ast::TermAst::Ref(r) if Some(r.role.name.as_str()) == param => {
                        if let Some(function) = &r.function {
                            self.name_use(fi, DeclKind::Role, function);
                        }
                    }
                    ast::TermAst::Ref(r) => self.role_ref(fi, r),
                }
            }
            for pattern in &rule.patterns {
                let keyword = &pattern.keyword;
                if let Some(k) = Pattern::KEYWORDS.iter().find(|k| **k == keyword.name) {
                    self.occur(fi, keyword.span, Target::Pattern(k));
                }
                if let Some(operand) = &pattern.operand {
                    self.cell(fi, operand);
                }
            }
        }
    }

    fn category(&mut self, fi: usize, category: &ast::CategoryDecl) {
        let subs: Vec<String> = category
            .subcategories
            .iter()
            .map(|(_, s)| format!("`{}`", s.name))
            .collect();
        let extra = if subs.is_empty() {
            Vec::new()
        } else {
            vec![format!("sub-categories: {}", subs.join(", "))]
        };
        let hover = heading("category", &category.name.name, &category.doc, &extra);
        let extent = category
            .subcategories
            .iter()
            .fold(category.name.span, |s, (_, sub)| s.to(sub.span));
        let name = Name::new(DeclKind::Category, &category.name.name);
        self.declare(fi, name, category.name.span, extent, hover);
        for (doc, sub) in &category.subcategories {
            let of = format!("of category `{}`", category.name.name);
            let hover = heading("sub-category", &sub.name, doc, &[of]);
            let name = Name {
                parent: Some(category.name.name.clone()),
                ..Name::new(DeclKind::Subcategory, &sub.name)
            };
            self.declare(fi, name, sub.span, sub.span, hover);
        }
    }

    fn action(&mut self, fi: usize, action: &ast::ActionDecl) {
        let name = Name::new(DeclKind::Action, &action.ident.name);
        let hover = action_hover(action);
        self.declare(fi, name, action.ident.span, action.span, hover);
        for clause in &action.clauses {
            self.clause(fi, clause);
        }
    }

    fn clause(&mut self, fi: usize, clause: &Clause) {
        match clause {
            Clause::Category {
                category,
                subcategory,
                ..
            } => {
                self.name_use(fi, DeclKind::Category, category);
                let name = Name {
                    parent: Some(category.name.clone()),
                    ..Name::new(DeclKind::Subcategory, &subcategory.name)
                };
                self.occur(fi, subcategory.span, Target::Decl(name));
            }
            Clause::Roles { roles, .. } => {
                for role in roles {
                    self.name_use(fi, DeclKind::Role, role);
                }
            }
            Clause::Sec { rows, .. } => {
                for row in rows {
                    self.role_ref(fi, &row.a);
                    self.role_ref(fi, &row.b);
                    for cell in &row.cells {
                        self.cell(fi, cell);
                    }
                }
            }
            Clause::Require { constraints, .. } => {
                for c in constraints {
                    self.role_ref(fi, &c.a);
                    self.role_ref(fi, &c.b);
                }
            }
            Clause::Topology { role, cases, .. } => {
                self.role_ref(fi, role);
                for case in cases {
                    if let Some(t) = Topology::from_keyword(&case.name) {
                        self.occur(fi, case.span, Target::Topology(t));
                    }
                }
            }
            Clause::Needs { needs: list, .. } | Clause::Forbids { forbids: list, .. } => {
                for need in list {
                    self.name_use(fi, DeclKind::Property, &need.property);
                    self.role_ref(fi, &need.role);
                }
            }
            Clause::Uses { tool, .. } => self.name_use(fi, DeclKind::Tool, tool),
            Clause::Primitives { primitives, .. } => {
                for p in primitives {
                    self.primitive(fi, p);
                }
            }
        }
    }

    fn primitive(&mut self, fi: usize, p: &ast::PrimitiveAst) {
        if let Some(keyword) = Primitive::KEYWORDS.iter().find(|k| **k == p.name.name) {
            self.occur(fi, p.name.span, Target::Primitive(keyword));
        }
        let home = p.name.name == "move"
            && p.transform.is_none()
            && p.object.function.is_none()
            && p.object.role.name == Transform::Home.keyword();
        if home {
            self.occur(fi, p.object.span, Target::Transform(Transform::Home));
        } else {
            self.role_ref(fi, &p.object);
        }
        if let Some(t) = p.transform.as_ref() {
            if let Some(transform) = Transform::from_keyword(&t.name) {
                self.occur(fi, t.span, Target::Transform(transform));
            }
        }
    }
}

/// The title `**kind** `name``, then the documentation, then `extra` paragraphs.
fn heading(kind: &str, name: &str, doc: &[String], extra: &[String]) -> String {
    titled(format!("**{kind}** `{name}`"), doc, extra)
}

/// `title`, the documentation, then `extra` paragraphs, each paragraph once and none empty.
fn titled(title: String, doc: &[String], extra: &[String]) -> String {
    let mut out = title;
    for paragraph in std::iter::once(doc.join("\n")).chain(extra.iter().cloned()) {
        if !paragraph.is_empty() {
            out.push_str("\n\n");
            out.push_str(&paragraph);
        }
    }
    out
}

/// An action's hover: its display name, category, documentation and SEC as an aligned grid.
fn action_hover(action: &ast::ActionDecl) -> String {
    let mut extra = Vec::new();
    let mut sec = None;
    for clause in &action.clauses {
        match clause {
            Clause::Category {
                category,
                subcategory,
                ..
            } => extra.push(format!(
                "category `{}` / `{}`",
                category.name, subcategory.name
            )),
            Clause::Sec { rows, .. } => sec = Some(sec_grid(rows)),
            _ => {}
        }
    }
    extra.extend(sec);
    let title = format!(
        "**action** `{}` \"{}\"",
        action.ident.name, action.name.name
    );
    titled(title, &action.doc, &extra)
}

/// SEC rows with the pairs padded to one width, so the cells line up as in the paper.
fn sec_grid(rows: &[ast::SecRowAst]) -> String {
    let pairs: Vec<String> = rows
        .iter()
        .map(|r| format!("{} {}", r.a.text(), r.b.text()))
        .collect();
    let width = pairs.iter().map(|p| p.chars().count()).max().unwrap_or(0);
    let lines: Vec<String> = rows
        .iter()
        .zip(&pairs)
        .map(|(row, pair)| {
            let cells: Vec<&str> = row.cells.iter().map(|c| c.name.as_str()).collect();
            format!("{pair:<width$} : {}", cells.join(" "))
        })
        .collect();
    format!("```sec\n{}\n```", lines.join("\n"))
}

/// What kind of word fits at a place of the source.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Context {
    /// Nothing we can offer.
    Nothing,
    /// A declaration keyword at the top level.
    Declaration,
    /// A clause keyword at the start of a line inside an action.
    Clause,
    /// A declared name of this kind.
    Decl(DeclKind),
    /// A sub-category of this category.
    Subcategory(String),
    /// One end of a row rule: a role or `*`.
    RuleTerm,
    /// A SEC cell.
    Cell,
    /// A topology case.
    Topology,
    /// The transform of `move`.
    Transform,
    /// The first argument of `move`: a role, or `home`.
    MoveObject,
    /// A pattern keyword of a row rule.
    Pattern,
    /// A primitive's name.
    Primitive,
}

/// What fits at byte `offset` of `text`, from the blocks open there and the line before it.
/// Works on the text, not the syntax tree: the line being typed rarely parses.
fn completion_context(text: &str, offset: usize) -> Context {
    let offset = floor_boundary(text, offset);
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = &before[line_start..];
    // On a line like `sec { main primary : T`, what counts is after the last brace.
    let line = line.rfind(['{', '}']).map_or(line, |i| &line[i + 1..]);
    let blocks = open_blocks(text, offset);
    match blocks.last().map(String::as_str) {
        None if is_word(line) => Context::Declaration,
        None => Context::Nothing,
        Some("action") => action_line(line),
        Some("sec") if line.contains(':') => Context::Cell,
        Some("sec") => Context::Decl(DeclKind::Role),
        Some("primitives") => primitive_line(line),
        Some("role") => rule_line(line),
        Some(_) => Context::Nothing,
    }
}

/// A line inside an action (outside its `sec` and `primitives` blocks).
fn action_line(line: &str) -> Context {
    let line = line.trim_start();
    let keyword_end = line.find(|c: char| !is_word_char(c)).unwrap_or(line.len());
    let (keyword, rest) = line.split_at(keyword_end);
    if rest.is_empty() {
        return Context::Clause;
    }
    match keyword {
        "category" => match rest.split_once('/') {
            Some((category, _)) => Context::Subcategory(category.trim().to_string()),
            None => Context::Decl(DeclKind::Category),
        },
        "roles" | "require" => Context::Decl(DeclKind::Role),
        "topology" if rest.contains(':') => Context::Topology,
        "topology" => Context::Decl(DeclKind::Role),
        "uses" => Context::Decl(DeclKind::Tool),
        "needs" | "forbids" if in_parentheses(rest) => Context::Decl(DeclKind::Role),
        "needs" | "forbids" => Context::Decl(DeclKind::Property),
        // A continuation line of `require`, `needs` or `forbids`: inside `(...)` a role.
        _ if in_parentheses(line) => Context::Decl(DeclKind::Role),
        _ => Context::Nothing,
    }
}

/// A line inside `primitives { ... }`.
fn primitive_line(line: &str) -> Context {
    let Some(open) = line.rfind('(').filter(|&i| !line[i..].contains(')')) else {
        return Context::Primitive;
    };
    let name = last_word(&line[..open]);
    match (name, line[open..].contains(',')) {
        ("move", true) => Context::Transform,
        ("move", false) => Context::MoveObject,
        (_, true) => Context::Nothing,
        (_, false) => Context::Decl(DeclKind::Role),
    }
}

/// A row rule inside `role ... { ... }`: `a b : pattern C, pattern C`.
fn rule_line(line: &str) -> Context {
    match line.split_once(':') {
        None => Context::RuleTerm,
        Some((_, patterns)) => {
            let last = patterns.rsplit(',').next().unwrap_or("").trim_start();
            if last.contains([' ', '\t']) {
                Context::Cell
            } else {
                Context::Pattern
            }
        }
    }
}

/// The blocks open at `offset`, outermost first: the declaration's keyword (`role`,
/// `category`, `action`) for the outer one, the word before the brace (`sec`, `primitives`)
/// for inner ones. Scanning starts at the declaration around `offset`, so an unclosed brace
/// further up does not change the answer; comments and strings are skipped.
fn open_blocks(text: &str, offset: usize) -> Vec<String> {
    let start = declaration_start(text, offset);
    let Some(scanned) = text.get(start..offset) else {
        return Vec::new();
    };
    let keyword: String = scanned.chars().take_while(|c| is_word_char(*c)).collect();
    let mut blocks: Vec<String> = Vec::new();
    let mut chars = scanned.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '/' if chars.peek().is_some_and(|(_, n)| *n == '/') => {
                while chars.peek().is_some_and(|(_, n)| *n != '\n') {
                    chars.next();
                }
            }
            '"' => {
                while let Some((_, n)) = chars.next() {
                    match n {
                        '\\' => {
                            chars.next();
                        }
                        '"' | '\n' => break,
                        _ => {}
                    }
                }
            }
            '{' if blocks.is_empty() => blocks.push(keyword.clone()),
            '{' => blocks.push(last_word(&scanned[..i]).to_string()),
            '}' => {
                blocks.pop();
            }
            _ => {}
        }
    }
    blocks
}

/// The start of the line that begins the declaration holding `offset` (a line starting in
/// column 1 with a declaration keyword), or 0.
fn declaration_start(text: &str, offset: usize) -> usize {
    let mut end = floor_boundary(text, offset);
    loop {
        let line_start = text[..end].rfind('\n').map_or(0, |i| i + 1);
        let line = &text[line_start..];
        let starts = Item::KEYWORDS.iter().any(|k| {
            line.strip_prefix(k)
                .is_some_and(|rest| rest.starts_with([' ', '\t']))
        });
        if starts || line_start == 0 {
            return line_start;
        }
        end = line_start - 1;
    }
}

/// The last word of `text`, before trailing whitespace.
fn last_word(text: &str) -> &str {
    let text = text.trim_end();
    // After the last char that is not part of a word, which may be several bytes long.
    let start = text
        .char_indices()
        .rev()
        .find(|(_, c)| !is_word_char(*c))
        .map_or(0, |(i, c)| i + c.len_utf8());
    &text[start..]
}

/// Whether the last `(` of `text` is still open.
fn in_parentheses(text: &str) -> bool {
    text.rfind('(')
        .is_some_and(|open| !text[open..].contains(')'))
}

fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether `text` is a (possibly empty) word, nothing else: a keyword being typed.
fn is_word(text: &str) -> bool {
    text.chars().all(is_word_char)
}

/// The largest char boundary at or before `at`, within `text`.
fn floor_boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
/// The robot's hand.
role hand robot {
    hand * : starts N, ends N
}
/// What a role rests on.
role support(of) {
    of support(of) : always T
}
/// The object acted on.
role main {}
/// Flows.
property liquid
tool knife
/// Table 1, first row.
category with_main_support {
    /// Hand and main.
    hand_main_support
}
/// Push it.
action push \"push\" {
    category with_main_support / hand_main_support
    roles hand main
    sec {
        hand main          : N T N
        main support(main) : T T T
    }
    needs liquid(main)
    uses knife
    topology main: single
    primitives { move(main, approach) move(home) }
}
";

    fn index() -> Index {
        Index::build(TEXT, "/nonexistent/test.sec")
    }

    /// The offset of the `nth` (0-based) `needle`, plus `shift`.
    fn at(needle: &str, nth: usize, shift: usize) -> usize {
        TEXT.match_indices(needle)
            .nth(nth)
            .map_or(usize::MAX, |(i, _)| i)
            + shift
    }

    fn hover(offset: usize) -> String {
        let index = index();
        index
            .hover(index.root(), offset)
            .map(|h| h.markdown)
            .unwrap_or_default()
    }

    fn labels(offset: usize) -> Vec<String> {
        let index = index();
        index
            .completions(index.root(), offset)
            .into_iter()
            .map(|c| c.label)
            .collect()
    }

    #[test]
    fn hover_on_a_role_shows_its_doc_and_rules() {
        let text = hover(at("hand main    ", 0, 1));
        assert!(text.starts_with("**role** `hand robot`"), "{text}");
        assert!(text.contains("The robot's hand."), "{text}");
        assert!(
            text.contains("```sec\nhand * : starts N, ends N\n```"),
            "{text}"
        );
    }

    #[test]
    fn hover_on_support_is_the_derived_role_and_its_argument_a_role() {
        let support = hover(at("support(main)", 0, 2));
        assert!(support.starts_with("**role** `support(of)`"), "{support}");
        let main = hover(at("support(main)", 0, 9));
        assert!(main.contains("The object acted on."), "{main}");
    }

    #[test]
    fn hover_on_an_action_shows_its_sec_aligned() {
        let text = hover(at("push \"", 0, 1));
        assert!(text.starts_with("**action** `push` \"push\""), "{text}");
        assert!(text.contains("category `with_main_support` / `hand_main_support`"));
        assert!(text.contains("hand main          : N T N\nmain support(main) : T T T"));
    }

    #[test]
    fn hover_on_words_of_the_vocabularies() {
        assert!(hover(at(": N T N", 0, 4)).contains("the two objects touch"));
        assert!(hover(at("single", 0, 0)).contains("touches only its support"));
        assert!(hover(at("starts N", 0, 1)).contains("the row begins with C"));
        assert!(hover(at("approach", 0, 0)).contains("pre-contact pose"));
        assert!(hover(at("home", 0, 0)).contains("home pose"));
        assert!(hover(at("liquid(main)", 0, 0)).contains("Flows."));
        assert!(hover(at("hand_main_support\n", 1, 0)).contains("Hand and main."));
        assert!(hover(at("knife\n", 1, 0)).contains("**tool kind** `knife`"));
    }

    #[test]
    fn the_parameter_of_a_derived_role_is_no_role() {
        assert_eq!(hover(at("of support(of)", 0, 0)), "");
    }

    #[test]
    fn definition_of_a_used_name_is_its_declaration() {
        let index = index();
        let used = at("roles hand main", 0, 12);
        let declared = at("role main", 0, 5);
        assert_eq!(
            index.definition(index.root(), used),
            Some(Definition::Decl {
                file: index.root(),
                span: Span {
                    start: declared,
                    end: declared + 4
                }
            })
        );
        assert_eq!(index.definition(index.root(), at("N T N", 0, 0)), None);
    }

    #[test]
    fn completion_by_context() {
        assert_eq!(labels(at(": N T N", 0, 2)), ["T", "N", "A"]);
        assert_eq!(labels(at("single", 0, 0)), ["single", "neighbour", "tower"]);
        assert!(labels(at("approach", 0, 0)).contains(&"lift".to_string()));
        assert_eq!(labels(at("roles", 0, 0)), Clause::KEYWORDS);
        assert_eq!(labels(at("roles hand", 0, 6)), ["hand", "support", "main"]);
        assert_eq!(labels(at("liquid(main)", 0, 0)), ["liquid"]);
        assert_eq!(
            labels(at("liquid(main)", 0, 7)),
            ["hand", "support", "main"]
        );
        assert_eq!(labels(at("uses knife", 0, 5)), ["knife"]);
        assert_eq!(
            labels(at("with_main_support /", 0, 19)),
            ["hand_main_support"]
        );
        assert_eq!(
            labels(at("property", 0, 0)),
            ["role", "property", "tool", "category", "action", "include"]
        );
        assert_eq!(labels(at("move(main", 0, 0)), Primitive::KEYWORDS);
        assert_eq!(
            labels(at("move(main", 0, 5)),
            ["hand", "support", "main", "home"]
        );
        assert_eq!(labels(at("starts N", 0, 7)), ["T", "N", "A"]);
        assert_eq!(labels(at("starts N", 0, 0)), Pattern::KEYWORDS);
        assert!(labels(at("hand * :", 0, 0)).contains(&"*".to_string()));
        assert_eq!(
            labels(at("hand_main_support\n}", 0, 0)),
            Vec::<String>::new()
        );
    }

    #[test]
    fn symbols_are_the_declarations_in_order() {
        let index = index();
        let names: Vec<String> = index
            .symbols(index.root())
            .into_iter()
            .map(|s| s.name)
            .collect();
        assert_eq!(
            names,
            [
                "hand",
                "support",
                "main",
                "liquid",
                "knife",
                "with_main_support",
                "hand_main_support",
                "push"
            ]
        );
    }

    #[test]
    fn a_half_typed_file_still_answers() {
        let text = format!("{TEXT}\naction broken \"b\" {{\n    roles ");
        let index = Index::build(&text, "/nonexistent/test.sec");
        let labels: Vec<String> = index
            .completions(index.root(), text.len())
            .into_iter()
            .map(|c| c.label)
            .collect();
        assert_eq!(labels, ["hand", "support", "main"]);
    }

    #[test]
    fn every_line_prefix_of_the_shipped_ontology_answers() {
        // What an editor sees while the file is typed from the top: never a panic, and names
        // declared above the cursor are offered.
        let shipped = include_str!("../../../ontology.sec");
        let ends = shipped.match_indices('\n').map(|(i, _)| i + 1);
        for end in ends.step_by(7) {
            let text = &shipped[..end];
            let index = Index::build(text, "/nonexistent/ontology.sec");
            let _ = index.completions(index.root(), end);
            let _ = index.hover(index.root(), end.saturating_sub(2));
            let _ = index.symbols(index.root());
        }
    }

    #[test]
    fn every_offset_of_the_shipped_ontology_answers() {
        let shipped = include_str!("../../../ontology.sec");
        let index = Index::build(shipped, "/nonexistent/ontology.sec");
        let mut hovers = 0;
        for offset in 0..=shipped.len() + 1 {
            hovers += usize::from(index.hover(index.root(), offset).is_some());
            let _ = index.definition(index.root(), offset);
            let _ = index.completions(index.root(), offset);
        }
        assert!(
            hovers > shipped.len() / 4,
            "only {hovers} offsets have a hover"
        );
    }

    #[test]
    fn no_offset_panics() {
        let text =
            "role é {\n  é é : 𝄞\n}\naction a \"𝄞\" { sec { a b : T\n}\nprimitives { é( ©move(a, é";
        let index = Index::build(text, "/nonexistent/x.sec");
        for offset in 0..=text.len() + 2 {
            let _ = index.hover(index.root(), offset);
            let _ = index.definition(index.root(), offset);
            let _ = index.completions(index.root(), offset);
        }
    }
}

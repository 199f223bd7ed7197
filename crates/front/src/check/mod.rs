//! Syntax tree -> diagnostics and, when there are no errors, the compiled [`Ontology`].
//!
//! Checking never stops at the first problem: every declaration and clause is checked and all
//! problems are reported together. Names are resolved here, so lowering to the model happens in
//! the same pass.

mod diagnostic;
mod explain;
pub mod render;
mod resolve;

pub use diagnostic::{CheckError, Diagnostic, Report, SourceFile};
pub use explain::{codes, explain};

use crate::syntax::ast::{self, Clause, ConstraintKind, Item, Span};
use diagnostic::span;
use resolve::Names;
use secc_model::ontology::*;
use secc_model::suggest::closest;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// Checks parsed files (included files first, the root last) as one ontology named after the
/// root. Returns the ontology when there are no errors, and every diagnostic (warnings too).
pub fn check(files: &[(SourceFile, ast::File)]) -> (Option<Ontology>, Vec<Diagnostic>) {
    let mut cx = Context::default();
    let names = cx.declare(files);
    let roles = cx.lower_roles(files, &names);
    let properties = cx.lower_properties(files, &names);
    let tools = cx.lower_tools(files, &names);
    let categories = cx.lower_categories(files, &names);
    // Actions are checked independently of each other (in parallel: this is most of the
    // checker's time on large ontologies), each into its own diagnostics, joined in source order.
    let decls: Vec<(usize, &SourceFile, &ast::ActionDecl)> = files
        .iter()
        .enumerate()
        .flat_map(|(fi, (file, ast))| {
            ast.items.iter().filter_map(move |item| match item {
                Item::Action(decl) => Some((fi, file, decl)),
                _ => None,
            })
        })
        .collect();
    let role_files = std::mem::take(&mut cx.role_files);
    let check_one = |&(file_index, file, decl): &(usize, &SourceFile, &ast::ActionDecl)| {
        let mut local = Context {
            diagnostics: Vec::new(),
            role_files: role_files.clone(),
        };
        // The declaration index is the id: dense whenever there is no error, which is
        // the only case an ontology is produced in.
        let index = names
            .index("action", &decl.ident.name)
            .unwrap_or(usize::MAX);
        let id = ActionId(u32::try_from(index).unwrap_or(u32::MAX));
        let first = names.span("action", &decl.ident.name) == Some((file_index, decl.ident.span));
        let action = ActionCheck::new(&mut local, file, file_index, &names, &roles, decl)
            .run(id, &categories)
            .filter(|_| first);
        (action, local.diagnostics)
    };
    // Threads pay off only for large ontologies (waking them costs more than 34 actions).
    let checked: Vec<(Option<Action>, Vec<Diagnostic>)> = if decls.len() >= PARALLEL_ACTIONS {
        use rayon::prelude::*;
        decls.par_iter().map(check_one).collect()
    } else {
        decls.iter().map(check_one).collect()
    };
    let mut actions = Vec::new();
    for (action, mut diagnostics) in checked {
        actions.extend(action);
        cx.diagnostics.append(&mut diagnostics);
    }
    let errors = cx.diagnostics.iter().any(|d| !d.is_warning());
    let ontology = (!errors).then(|| {
        let root = files
            .last()
            .map(|(f, a)| (f.name.clone(), a.doc.join("\n")));
        let (source, doc) = root.unwrap_or_default();
        let by_name = name_index(&actions);
        Ontology {
            source: source.into(),
            doc: doc.into(),
            roles: roles.into(),
            properties: properties.into(),
            tools: tools.into(),
            categories: categories.into(),
            actions: actions.into(),
            by_name: by_name.into(),
        }
    });
    let mut diagnostics = cx.diagnostics;
    // Source order within each file, files in the order they were read.
    let order: Vec<&str> = files.iter().map(|(f, _)| f.name.as_str()).collect();
    diagnostics.sort_by_key(|d| (order.iter().position(|n| *n == d.file.name), d.offset()));
    (ontology, diagnostics)
}

/// The first declaration of every name of one kind, in declaration order, with its file:
/// duplicates were reported by `Context::declare` and are left out of the model.
fn first_declarations<'f, T>(
    files: &'f [(SourceFile, ast::File)],
    names: &Names,
    kind: &str,
    pick: impl Fn(&'f Item) -> Option<(&'f T, &'f ast::Ident)>,
) -> Vec<(&'f SourceFile, &'f T)> {
    let mut out = Vec::new();
    for (file, ast) in files {
        for (decl, name) in ast.items.iter().filter_map(&pick) {
            if names.index(kind, &name.name) == Some(out.len()) {
                out.push((file, decl));
            }
        }
    }
    out
}

/// From this many actions on, they are checked on all cores.
const PARALLEL_ACTIONS: usize = 256;

/// Identifiers and display names, sorted, each naming its action once.
fn name_index(actions: &[Action]) -> Vec<NameEntry> {
    let mut entries: BTreeMap<String, ActionId> = BTreeMap::new();
    for action in actions {
        entries.entry(action.ident.to_string()).or_insert(action.id);
        entries.entry(action.name.to_string()).or_insert(action.id);
    }
    entries
        .into_iter()
        .map(|(name, action)| NameEntry {
            name: name.into(),
            action,
        })
        .collect()
}

#[derive(Default)]
struct Context {
    diagnostics: Vec<Diagnostic>,
    /// The file each role is declared in, by role id (shared by the actions' checks).
    role_files: std::sync::Arc<Vec<String>>,
}

fn doc_text(lines: &[String]) -> Text {
    Cow::Owned(lines.join("\n"))
}

fn line_of(file: &SourceFile, s: Span) -> u32 {
    u32::try_from(file.line_column(s.start).0).unwrap_or(u32::MAX)
}

fn cell_of(word: &ast::Word) -> Option<Cell> {
    Cell::from_symbol(&word.name)
}

/// Help for a word that is not a cell.
fn cell_help(word: &str) -> String {
    let upper = word.to_ascii_uppercase();
    match Cell::from_symbol(&upper) {
        Some(_) => format!("cells are upper case: did you mean `{upper}`?"),
        None if word.len() > 1 && word.chars().all(|c| "TNAtna".contains(c)) => {
            "separate cells with spaces: one cell per keyframe".to_string()
        }
        None => "a cell is T (touching), N (not touching) or A (absent)".to_string(),
    }
}

impl Context {
    fn report(&mut self, file: &SourceFile, error: CheckError) {
        self.diagnostics.push(Diagnostic::new(file, error));
    }

    /// Collects every declared name, reporting duplicates.
    fn declare(&mut self, files: &[(SourceFile, ast::File)]) -> Names {
        let mut names = Names::default();
        for (fi, (file, ast)) in files.iter().enumerate() {
            for item in &ast.items {
                let (kind, ident) = match item {
                    Item::Role(r) => ("role", &r.name),
                    Item::Property(p) => ("property", &p.name),
                    Item::Tool(t) => ("tool", &t.name),
                    Item::Category(c) => ("category", &c.name),
                    Item::Action(a) => ("action", &a.ident),
                };
                if let Some((first_file, first_span)) =
                    names.declare(kind, &ident.name, fi, ident.span)
                {
                    let (first, help) = if first_file == fi {
                        (Some(span(first_span)), None)
                    } else {
                        let (f, _) = &files[first_file];
                        let (line, col) = f.line_column(first_span.start);
                        (
                            None,
                            Some(format!("first declared at {}:{line}:{col}", f.name)),
                        )
                    };
                    self.report(
                        file,
                        CheckError::Duplicate {
                            kind,
                            name: ident.name.clone(),
                            span: span(ident.span),
                            first,
                            help: help.or_else(|| Some(format!("rename one of the two {kind}s"))),
                        },
                    );
                }
                match item {
                    Item::Action(a) => {
                        names.declare("display name", &a.name.name, fi, a.name.span);
                    }
                    Item::Role(r) if r.param.is_some() => names.declare_derived(&r.name.name),
                    _ => {}
                }
            }
        }
        names
    }

    fn lower_roles(&mut self, files: &[(SourceFile, ast::File)], names: &Names) -> Vec<Role> {
        let mut roles = Vec::new();
        let decls = first_declarations(files, names, "role", |item| match item {
            Item::Role(r) => Some((r, &r.name)),
            _ => None,
        });
        for (file, decl) in decls {
            let id = RoleId(u32::try_from(roles.len()).unwrap_or(u32::MAX));
            self.role_modifiers(file, decl);
            let rules = self.lower_rules(file, names, decl, id);
            std::sync::Arc::make_mut(&mut self.role_files).push(file.name.clone());
            roles.push(Role {
                id,
                name: decl.name.name.clone().into(),
                doc: doc_text(&decl.doc),
                robot: decl.modifier("robot").is_some(),
                moved: decl.modifier("moved").is_some(),
                derived: decl.param.is_some(),
                rules: rules.into(),
                line: line_of(file, decl.name.span),
            });
        }
        roles
    }

    /// Reports the modifiers that cannot work: a repeated one, `robot` with `moved`, and either
    /// on a derived role.
    fn role_modifiers(&mut self, file: &SourceFile, decl: &ast::RoleDecl) {
        for (i, m) in decl.modifiers.iter().enumerate() {
            if decl.modifiers[..i].iter().any(|first| first.name == m.name) {
                self.report(
                    file,
                    CheckError::BadRole {
                        message: format!("`{}` is written twice", m.name),
                        span: span(m.span),
                        help: format!("write `{}` once", m.name),
                    },
                );
            }
        }
        if decl.param.is_some() {
            for (word, help) in [
                (
                    "robot",
                    "remove `robot`: a derived role is found in the scene",
                ),
                (
                    "moved",
                    "remove `moved`: a derived role is found in the scene, never bound",
                ),
            ] {
                if let Some(m) = decl.modifier(word) {
                    self.report(
                        file,
                        CheckError::BadRole {
                            message: format!(
                                "derived role `{}` cannot be a {word} role",
                                decl.name.name
                            ),
                            span: span(m.span),
                            help: help.into(),
                        },
                    );
                }
            }
            return;
        }
        if let (Some(_), Some(moved)) = (decl.modifier("robot"), decl.modifier("moved")) {
            self.report(
                file,
                CheckError::BadRole {
                    message: format!(
                        "role `{}` cannot be both a robot role and a moved role",
                        decl.name.name
                    ),
                    span: span(moved.span),
                    help: "a robot role is never bound to a scene object, so `moved` says nothing \
                           about it: remove `moved`, or `robot`"
                        .into(),
                },
            );
        }
    }

    fn lower_rules(
        &mut self,
        file: &SourceFile,
        names: &Names,
        decl: &ast::RoleDecl,
        id: RoleId,
    ) -> Vec<RowRule> {
        if decl.param.is_some() && decl.name.name != "support" {
            self.report(
                file,
                CheckError::BadRole {
                    message: format!("unknown derived role `{}`", decl.name.name),
                    span: span(decl.name.span),
                    help: "the only derived role secc can find in a scene is `support(of)`, \
                           the object a role rests on"
                        .into(),
                },
            );
        }
        let mut rules = Vec::new();
        for rule in &decl.rules {
            let a = self.lower_term(file, names, decl, &rule.a);
            let b = self.lower_term(file, names, decl, &rule.b);
            let patterns = self.lower_patterns(file, &rule.patterns);
            let (Some(a), Some(b), Some(patterns)) = (a, b, patterns) else {
                continue;
            };
            let defines = |t: Term| match decl.param {
                Some(_) => t == Term::DerivedOfParam,
                None => t == Term::Ref(RoleRef::Role(id)),
            };
            if !defines(a) && !defines(b) {
                let role = match &decl.param {
                    Some(p) => format!("{}({})", decl.name.name, p.name),
                    None => decl.name.name.clone(),
                };
                self.report(
                    file,
                    CheckError::BadRole {
                        message: format!("this rule does not involve `{role}`"),
                        span: span(rule.a.span().to(rule.b.span())),
                        help: format!(
                            "a rule in `role {}` defines it: one of its two ends must be `{role}`",
                            decl.name.name
                        ),
                    },
                );
                continue;
            }
            rules.push(RowRule {
                a,
                b,
                patterns: patterns.into(),
                line: line_of(file, rule.span),
            });
        }
        rules
    }

    fn lower_term(
        &mut self,
        file: &SourceFile,
        names: &Names,
        decl: &ast::RoleDecl,
        term: &ast::TermAst,
    ) -> Option<Term> {
        let r = match term {
            ast::TermAst::Any(_) => return Some(Term::Any),
            ast::TermAst::Ref(r) => r,
        };
        if let Some(param) = &decl.param {
            match &r.function {
                None if r.role.name == param.name => return Some(Term::Param),
                Some(f) if f.name == decl.name.name && r.role.name == param.name => {
                    return Some(Term::DerivedOfParam);
                }
                _ => {}
            }
        }
        self.resolve_ref(file, names, r).map(Term::Ref)
    }

    fn lower_patterns(
        &mut self,
        file: &SourceFile,
        patterns: &[ast::PatternAst],
    ) -> Option<Vec<Pattern>> {
        // Every pattern keyword but `changes` takes a cell.
        let with_cell = &Pattern::KEYWORDS[..6];
        let mut out = Vec::new();
        let mut ok = true;
        for p in patterns {
            let keyword = p.keyword.name.as_str();
            let cell = p.operand.as_ref().map(|w| (w, cell_of(w)));
            let pattern = match (keyword, cell) {
                ("changes", None) => Some(Pattern::Changes),
                ("changes", Some((w, _))) => {
                    self.report(
                        file,
                        CheckError::BadRole {
                            message: "`changes` takes no cell".into(),
                            span: span(w.span),
                            help: "write `changes` alone, or `becomes T` for a change to T".into(),
                        },
                    );
                    None
                }
                (k, None) if with_cell.contains(&k) => {
                    self.report(
                        file,
                        CheckError::BadRole {
                            message: format!("`{k}` needs a cell"),
                            span: span(p.span),
                            help: format!("write it with a cell on the same line: `{k} T`"),
                        },
                    );
                    None
                }
                (k, Some((w, None))) if with_cell.contains(&k) => {
                    self.report(
                        file,
                        CheckError::BadCell {
                            cell: w.name.clone(),
                            span: span(w.span),
                            help: cell_help(&w.name),
                        },
                    );
                    None
                }
                (k, Some((_, Some(c)))) => match k {
                    "starts" => Some(Pattern::Starts(c)),
                    "ends" => Some(Pattern::Ends(c)),
                    "always" => Some(Pattern::Always(c)),
                    "never" => Some(Pattern::Never(c)),
                    "once" => Some(Pattern::Once(c)),
                    "becomes" => Some(Pattern::Becomes(c)),
                    _ => None,
                },
                _ => None,
            };
            match pattern {
                Some(p) => out.push(p),
                None => {
                    ok = false;
                    if !Pattern::KEYWORDS.contains(&keyword) {
                        self.unknown_word(file, "pattern", &p.keyword, &Pattern::KEYWORDS);
                    }
                }
            }
        }
        ok.then_some(out)
    }

    fn unknown_word(
        &mut self,
        file: &SourceFile,
        kind: &'static str,
        word: &ast::Ident,
        vocabulary: &[&str],
    ) {
        let list = vocabulary
            .iter()
            .map(|w| format!("`{w}`"))
            .collect::<Vec<_>>()
            .join(", ");
        let help = match closest(&word.name, vocabulary.iter().copied()) {
            // The American spelling is the slip people make most; say why it is wrong.
            Some("neighbour") if word.name.eq_ignore_ascii_case("neighbor") => {
                format!("secc spells it `neighbour`, as the paper does; a {kind} is one of {list}")
            }
            Some(s) => format!("did you mean `{s}`? a {kind} is one of {list}"),
            None => format!("a {kind} is one of {list}"),
        };
        self.report(
            file,
            CheckError::UnknownWord {
                kind,
                word: word.name.clone(),
                span: span(word.span),
                help,
            },
        );
    }

    fn unknown_name(
        &mut self,
        file: &SourceFile,
        kind: &'static str,
        ident: &ast::Ident,
        names: &Names,
    ) {
        let help = closest(&ident.name, names.all(kind))
            .map(|s| format!("did you mean `{s}`?"))
            .or_else(|| {
                Some(match kind {
                    // Declarations are global: the slip is a missing one, never its order.
                    "role" => format!(
                        "declare it: `role {} {{ ... }}`, in this file or an included one (declarations may come in any order)",
                        ident.name
                    ),
                    _ => format!("declare it: `{kind} {}`", ident.name),
                })
            });
        self.report(
            file,
            CheckError::UnknownName {
                kind,
                name: ident.name.clone(),
                span: span(ident.span),
                help,
            },
        );
    }

    /// `main` or `support(main)` to a [`RoleRef`], reporting unknown names.
    fn resolve_ref(
        &mut self,
        file: &SourceFile,
        names: &Names,
        r: &ast::RoleRefAst,
    ) -> Option<RoleRef> {
        let role = names.role(&r.role.name);
        if role.is_none() {
            self.unknown_name(file, "role", &r.role, names);
        }
        match &r.function {
            None => role.map(RoleRef::Role),
            Some(f) if names.is_derived(&f.name) => role.map(RoleRef::Support),
            Some(f) => {
                let help = if names.role(&f.name).is_some() {
                    format!(
                        "`{}` is a role, not a derived role: write `support({})`",
                        f.name, r.role.name
                    )
                } else {
                    "the derived role is `support(role)`: the object a role rests on".to_string()
                };
                self.report(
                    file,
                    CheckError::UnknownName {
                        kind: "derived role",
                        name: f.name.clone(),
                        span: span(f.span),
                        help: Some(help),
                    },
                );
                None
            }
        }
    }

    fn lower_properties(
        &mut self,
        files: &[(SourceFile, ast::File)],
        names: &Names,
    ) -> Vec<Property> {
        let mut out = Vec::new();
        let decls = first_declarations(files, names, "property", |item| match item {
            Item::Property(p) => Some((p, &p.name)),
            _ => None,
        });
        for (file, p) in decls {
            out.push(Property {
                id: PropertyId(u32::try_from(out.len()).unwrap_or(u32::MAX)),
                name: p.name.name.clone().into(),
                doc: doc_text(&p.doc),
                line: line_of(file, p.name.span),
            });
        }
        out
    }

    fn lower_tools(&mut self, files: &[(SourceFile, ast::File)], names: &Names) -> Vec<ToolKind> {
        let mut out = Vec::new();
        let decls = first_declarations(files, names, "tool", |item| match item {
            Item::Tool(t) => Some((t, &t.name)),
            _ => None,
        });
        for (file, t) in decls {
            out.push(ToolKind {
                id: ToolId(u32::try_from(out.len()).unwrap_or(u32::MAX)),
                name: t.name.name.clone().into(),
                doc: doc_text(&t.doc),
                line: line_of(file, t.name.span),
            });
        }
        out
    }

    fn lower_categories(
        &mut self,
        files: &[(SourceFile, ast::File)],
        names: &Names,
    ) -> Vec<Category> {
        let mut out = Vec::new();
        let decls = first_declarations(files, names, "category", |item| match item {
            Item::Category(c) => Some((c, &c.name)),
            _ => None,
        });
        for (file, c) in decls {
            let mut subs: Vec<(Text, Text)> = Vec::new();
            let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
            for (doc, sub) in &c.subcategories {
                if let Some(first) = seen.insert(&sub.name, sub.span) {
                    self.report(
                        file,
                        CheckError::Duplicate {
                            kind: "sub-category",
                            name: sub.name.clone(),
                            span: span(sub.span),
                            first: Some(span(first)),
                            help: Some("remove one of the two".into()),
                        },
                    );
                    continue;
                }
                subs.push((sub.name.clone().into(), doc_text(doc)));
            }
            out.push(Category {
                name: c.name.name.clone().into(),
                doc: doc_text(&c.doc),
                subcategories: subs.into(),
                line: line_of(file, c.name.span),
            });
        }
        out
    }
}

/// The checks of one action, and its lowering.
struct ActionCheck<'a> {
    cx: &'a mut Context,
    file: &'a SourceFile,
    file_index: usize,
    names: &'a Names,
    roles: &'a [Role],
    decl: &'a ast::ActionDecl,
    /// The roles the action binds, with where.
    bound: Vec<(RoleId, Span)>,
    /// How often each bound role is used.
    uses: BTreeMap<RoleId, usize>,
}

/// A constraint with where it stands.
#[derive(Clone, Copy)]
struct Located {
    constraint: Constraint,
    span: Span,
}

impl<'a> ActionCheck<'a> {
    fn new(
        cx: &'a mut Context,
        file: &'a SourceFile,
        file_index: usize,
        names: &'a Names,
        roles: &'a [Role],
        decl: &'a ast::ActionDecl,
    ) -> Self {
        ActionCheck {
            cx,
            file,
            file_index,
            names,
            roles,
            decl,
            bound: Vec::new(),
            uses: BTreeMap::new(),
        }
    }

    fn report(&mut self, error: CheckError) {
        self.cx.report(self.file, error);
    }

    fn name(&self) -> String {
        self.decl.ident.name.clone()
    }

    fn ref_text(&self, r: RoleRef) -> String {
        text::ref_text(self.roles, r)
    }

    /// The one clause of a kind, reporting duplicates and (when `required`) absence.
    fn single(
        &mut self,
        keyword: &'static str,
        required: bool,
        example: &str,
    ) -> Option<&'a Clause> {
        let mut found: Option<&'a Clause> = None;
        for clause in &self.decl.clauses {
            if clause.keyword() != keyword {
                continue;
            }
            match found {
                Some(first) => self.report(CheckError::DuplicateClause {
                    clause: keyword.to_string(),
                    span: span(clause.span()),
                    first: span(first.span()),
                }),
                None => found = Some(clause),
            }
        }
        if found.is_none() && required {
            self.report(CheckError::MissingClause {
                action: self.name(),
                clause: keyword,
                span: span(self.decl.ident.span),
                help: format!("for example `{example}`"),
            });
        }
        found
    }

    fn run(&mut self, id: ActionId, categories: &[Category]) -> Option<Action> {
        let before = self.cx.diagnostics.len();
        let category = self.category(categories);
        self.bind_roles();
        let sec = self.sec();
        let require = self.require();
        if let Some(sec) = &sec {
            self.sec_against_require(sec, &require);
        }
        let topologies = self.topologies();
        let needs = self.knowledge("needs", "a need");
        self.single("forbids", false, "forbids liquid(main)");
        let forbids = self.knowledge("forbids", "a veto");
        self.needs_against_forbids(&needs, &forbids, &require);
        let tool = self.tool();
        let primitives = self.primitives();
        self.unused_roles();
        let failed = self.cx.diagnostics[before..]
            .iter()
            .any(|d| !d.is_warning());
        if failed {
            // Keep ids dense: a failed or duplicate action yields no entry, and any error means
            // no ontology is produced at all.
            return None;
        }
        let (category, subcategory) = category?;
        let (sec, _) = sec?;
        Some(Action {
            id,
            ident: self.decl.ident.name.clone().into(),
            name: self.decl.name.name.clone().into(),
            doc: doc_text(&self.decl.doc),
            category: category.into(),
            subcategory: subcategory.into(),
            roles: self
                .bound
                .iter()
                .map(|(r, _)| *r)
                .collect::<Vec<_>>()
                .into(),
            sec,
            require: require
                .into_iter()
                .map(|l| l.constraint)
                .collect::<Vec<_>>()
                .into(),
            topologies: topologies.into(),
            needs: needs.into_iter().map(|(n, _)| n).collect::<Vec<_>>().into(),
            forbids: forbids
                .into_iter()
                .map(|(n, _)| n)
                .collect::<Vec<_>>()
                .into(),
            tool,
            primitives: primitives.into(),
            line: line_of(self.file, self.decl.ident.span),
        })
    }

    fn category(&mut self, categories: &[Category]) -> Option<(String, String)> {
        let Some(Clause::Category {
            category,
            subcategory,
            ..
        }) = self.single(
            "category",
            true,
            "category with_main_support / with_primary",
        )
        else {
            return None;
        };
        let Some(cat) = categories.iter().find(|c| c.name == category.name) else {
            self.cx
                .unknown_name(self.file, "category", category, self.names);
            return None;
        };
        if !cat
            .subcategories
            .iter()
            .any(|(s, _)| *s == subcategory.name)
        {
            let subs: Vec<&str> = cat.subcategories.iter().map(|(s, _)| s.as_ref()).collect();
            let help = match closest(&subcategory.name, subs.iter().copied()) {
                Some(s) => Some(format!("did you mean `{s}`?")),
                None => Some(format!("`{}` has: {}", cat.name, subs.join(", "))),
            };
            self.report(CheckError::UnknownName {
                kind: "sub-category",
                name: subcategory.name.clone(),
                span: span(subcategory.span),
                help,
            });
            return None;
        }
        Some((category.name.clone(), subcategory.name.clone()))
    }

    fn bind_roles(&mut self) {
        let Some(Clause::Roles {
            roles,
            span: clause_span,
        }) = self.single("roles", true, "roles hand main primary")
        else {
            return;
        };
        for ident in roles {
            let Some(id) = self.names.role(&ident.name) else {
                self.cx.unknown_name(self.file, "role", ident, self.names);
                continue;
            };
            if self.roles.get(id.0 as usize).is_some_and(|r| r.derived) {
                self.report(CheckError::BadRole {
                    message: format!("derived role `{}` cannot be bound", ident.name),
                    span: span(ident.span),
                    help: "write `support(main)` where you use it; it is found in the scene".into(),
                });
                continue;
            }
            if let Some((_, first)) = self.bound.iter().find(|(r, _)| *r == id) {
                let first = *first;
                self.report(CheckError::Duplicate {
                    kind: "role",
                    name: ident.name.clone(),
                    span: span(ident.span),
                    first: Some(span(first)),
                    help: Some("list each role once".into()),
                });
                continue;
            }
            self.bound.push((id, ident.span));
        }
        if self
            .names
            .role("main")
            .is_some_and(|main| !self.bound.iter().any(|(r, _)| *r == main))
        {
            self.report(CheckError::NoMain {
                action: self.name(),
                span: span(*clause_span),
            });
        }
    }

    /// Resolves a role reference used in the action: declared, and bound by it.
    fn use_ref(&mut self, r: &ast::RoleRefAst) -> Option<RoleRef> {
        let resolved = self.cx.resolve_ref(self.file, self.names, r)?;
        let base = resolved.base();
        if self.bound.iter().any(|(b, _)| *b == base) {
            *self.uses.entry(base).or_default() += 1;
            return Some(resolved);
        }
        let role = r.role.name.clone();
        self.report(CheckError::UnboundRole {
            action: self.name(),
            role: role.clone(),
            span: span(r.role.span),
            help: format!("add `{role}` to the action's `roles`"),
        });
        None
    }

    fn is_robot(&self, r: RoleRef) -> bool {
        matches!(r, RoleRef::Role(id) if self.roles.get(id.0 as usize).is_some_and(|r| r.robot))
    }

    fn sec(&mut self) -> Option<(Sec, Vec<&'a ast::SecRowAst>)> {
        let Some(Clause::Sec { rows, .. }) = self.single("sec", true, "sec { hand main : N T N }")
        else {
            return None;
        };
        let mut out: Vec<SecRow> = Vec::new();
        let mut asts: Vec<&'a ast::SecRowAst> = Vec::new();
        let mut ok = true;
        let width = rows.first().map_or(0, |r| r.cells.len());
        for row in rows {
            let a = self.use_ref(&row.a);
            let b = self.use_ref(&row.b);
            let mut cells = Vec::new();
            for word in &row.cells {
                match cell_of(word) {
                    Some(c) => cells.push(c),
                    None => {
                        ok = false;
                        self.report(CheckError::BadCell {
                            cell: word.name.clone(),
                            span: span(word.span),
                            help: cell_help(&word.name),
                        });
                    }
                }
            }
            if row.cells.len() != width {
                ok = false;
                let first = rows.first().map_or(row.span, |r| r.span);
                self.report(CheckError::RaggedSec {
                    row: format!("{} {}", row.a.text(), row.b.text()),
                    found: row.cells.len(),
                    expected: width,
                    span: span(row.span),
                    first: span(first),
                });
            }
            let (Some(a), Some(b)) = (a, b) else {
                ok = false;
                continue;
            };
            if a == b {
                ok = false;
                self.report(CheckError::SelfRelation {
                    role: row.a.text(),
                    span: span(row.a.span.to(row.b.span)),
                });
                continue;
            }
            if let Some(i) = out
                .iter()
                .position(|r| (r.a, r.b) == (a, b) || (r.a, r.b) == (b, a))
            {
                ok = false;
                self.report(CheckError::DuplicateRow {
                    row: format!("{} {}", row.a.text(), row.b.text()),
                    span: span(row.span),
                    first: span(asts[i].span),
                });
                continue;
            }
            if cells.len() == row.cells.len() {
                self.row_against_roles(a, b, row, &cells);
            }
            out.push(SecRow {
                a,
                b,
                cells: cells.into(),
                line: line_of(self.file, row.span),
            });
            asts.push(row);
        }
        if !ok {
            return None;
        }
        self.repeated_keyframes(&out, &asts);
        let keyframes = u32::try_from(width).unwrap_or(u32::MAX);
        Some((
            Sec {
                rows: out.into(),
                keyframes,
            },
            asts,
        ))
    }

    /// Checks a row against the rules that define its roles.
    fn row_against_roles(&mut self, a: RoleRef, b: RoleRef, row: &ast::SecRowAst, cells: &[Cell]) {
        for applied in rules_for(self.roles, a, b) {
            for &pattern in applied.rule.patterns.iter() {
                if pattern.matches(cells) {
                    continue;
                }
                let bad = offending_cells(pattern, cells, &row.cells);
                let rule_text = format!(
                    "{}: {}",
                    self.term_text(applied.role, applied.rule.a, applied.rule.b),
                    applied
                        .rule
                        .patterns
                        .iter()
                        .map(|p| p.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                self.report(CheckError::RowBreaksRole {
                    row: format!("{} {}", row.a.text(), row.b.text()),
                    role: applied.role.name.to_string(),
                    pattern: pattern.to_string(),
                    span: span(bad),
                    help: format!(
                        "`{}` is defined at {}:{} by `{rule_text}`: change the cells, or bind another role",
                        applied.role.name,
                        self.cx.role_files.get(applied.role.id.0 as usize).map_or("?", String::as_str),
                        applied.rule.line
                    ),
                });
            }
        }
    }

    fn term_text(&self, role: &Role, a: Term, b: Term) -> String {
        let t = |t: Term| match t {
            Term::Ref(r) => self.ref_text(r),
            Term::Any => "*".to_string(),
            Term::Param => "of".to_string(),
            Term::DerivedOfParam => format!("{}(of)", role.name),
        };
        format!("{} {}", t(a), t(b))
    }

    fn repeated_keyframes(&mut self, rows: &[SecRow], asts: &[&ast::SecRowAst]) {
        let width = rows.first().map_or(0, |r| r.cells.len());
        for k in 1..width {
            if rows.iter().all(|r| r.cells[k] == r.cells[k - 1]) {
                let cells = asts
                    .iter()
                    .map(|row| miette::LabeledSpan::underline(span(row.cells[k].span)))
                    .collect();
                self.report(CheckError::RepeatedKeyframe {
                    left: k,
                    right: k + 1,
                    cells,
                });
            }
        }
    }

    fn require(&mut self) -> Vec<Located> {
        let mut out: Vec<Located> = Vec::new();
        for clause in &self.decl.clauses {
            let Clause::Require { constraints, .. } = clause else {
                continue;
            };
            for c in constraints {
                let a = self.use_ref(&c.a);
                let b = self.use_ref(&c.b);
                let (relation, holds) = match &c.kind {
                    ConstraintKind::Compare { equal } => (Some(Relation::Same), *equal),
                    ConstraintKind::Call { name, negated } => {
                        let relation = match name.name.as_str() {
                            "touching" => Some(Relation::Touching),
                            "same_support" => Some(Relation::SameSupport),
                            _ => {
                                self.cx.unknown_word(
                                    self.file,
                                    "relation",
                                    name,
                                    &["touching", "same_support"],
                                );
                                None
                            }
                        };
                        (relation, !negated)
                    }
                };
                let (Some(a), Some(b), Some(relation)) = (a, b, relation) else {
                    continue;
                };
                for r in [a, b] {
                    if self.is_robot(r) {
                        self.report(CheckError::RobotRole {
                            role: self.ref_text(r),
                            place: "a constraint",
                            span: span(c.span),
                        });
                    }
                }
                if a == b {
                    self.report(CheckError::SelfRelation {
                        role: self.ref_text(a),
                        span: span(c.span),
                    });
                    continue;
                }
                out.push(Located {
                    constraint: Constraint {
                        relation,
                        a,
                        b,
                        holds,
                        line: line_of(self.file, c.span),
                    },
                    span: c.span,
                });
            }
        }
        self.contradictions(&out);
        out
    }

    fn constraint_text(&self, c: &Constraint) -> String {
        text::constraint_text(self.roles, c)
    }

    /// Constraints that cannot all hold, once `==` is taken into account.
    fn contradictions(&mut self, constraints: &[Located]) {
        let classes = Equalities::of(constraints.iter().map(|l| &l.constraint));
        for (i, later) in constraints.iter().enumerate() {
            let l = classes.normal(&later.constraint);
            // An object touches its own support, and is not its own support.
            let base = if classes.same(l.b, support_of(l.a)) {
                l.a
            } else {
                l.b
            };
            let on_support =
                classes.same(l.a, support_of(l.b)) || classes.same(l.b, support_of(l.a));
            // The fact, about `base` and its support as they read.
            let fact = |relation, holds| {
                let base = self.ref_text(base);
                text::relation_text(relation, holds, &base, &text::support_text(&base))
            };
            let implied = match (l.relation, l.holds, on_support) {
                (Relation::Touching, false, true) => Some((
                    fact(Relation::Touching, true),
                    "an object always touches its support",
                )),
                (Relation::Same, true, true) => Some((
                    fact(Relation::Same, false),
                    "an object is never its own support",
                )),
                _ => None,
            };
            if let Some((fact, why)) = implied {
                let equality = constraints
                    .iter()
                    .find(|c| c.constraint.relation == Relation::Same && c.constraint.holds)
                    .map_or(later.span, |c| c.span);
                self.report(CheckError::ContradictingConstraints {
                    first_text: self.constraint_text(&later.constraint),
                    second_text: fact,
                    span: span(later.span),
                    first: span(equality),
                    help: format!("{why}, and the `==` constraints make these the same objects"),
                });
                continue;
            }
            for earlier in &constraints[..i] {
                let e = classes.normal(&earlier.constraint);
                let same_pair = (e.a, e.b) == (l.a, l.b) || (e.a, e.b) == (l.b, l.a);
                let contradicts = (same_pair && e.relation == l.relation && e.holds != l.holds)
                    || (l.relation == Relation::Same && !l.holds && classes.same(l.a, l.b));
                if contradicts {
                    self.report(CheckError::ContradictingConstraints {
                        first_text: self.constraint_text(&earlier.constraint),
                        second_text: self.constraint_text(&later.constraint),
                        span: span(later.span),
                        first: span(earlier.span),
                        help: "remove or negate one of them".into(),
                    });
                    break;
                }
            }
        }
    }

    /// A first SEC column that says the opposite of a `require` (touching only).
    fn sec_against_require(
        &mut self,
        (sec, asts): &(Sec, Vec<&ast::SecRowAst>),
        require: &[Located],
    ) {
        let classes = Equalities::of(require.iter().map(|l| &l.constraint));
        for (row, ast_row) in sec.rows.iter().zip(asts) {
            let Some(first) = row.at(Keyframe(0)) else {
                continue;
            };
            let cell_span = ast_row.cells.first().map_or(ast_row.span, |c| c.span);
            let (a, b) = (classes.find(row.a), classes.find(row.b));
            // Only on the error paths: most rows agree with the constraints.
            let row_text = || format!("{} {}", ast_row.a.text(), ast_row.b.text());
            if first == Cell::N
                && (classes.same(a, support_of(b)) || classes.same(b, support_of(a)))
            {
                if let Some(l) = require
                    .iter()
                    .find(|l| l.constraint.relation == Relation::Same)
                {
                    self.report(CheckError::RequireContradictsSec {
                        row: row_text(),
                        constraint: self.constraint_text(&l.constraint),
                        cell: span(cell_span),
                        span: span(l.span),
                        help: "with this constraint one of the two rests on the other, so they touch: \
                               start the row with T"
                            .into(),
                    });
                }
                continue;
            }
            for l in require {
                let c = classes.normal(&l.constraint);
                let same_pair = (c.a, c.b) == (a, b) || (c.a, c.b) == (b, a);
                if c.relation != Relation::Touching || !same_pair || first == Cell::A {
                    continue;
                }
                if (first == Cell::T) != c.holds {
                    let want = if c.holds { 'T' } else { 'N' };
                    self.report(CheckError::RequireContradictsSec {
                        row: row_text(),
                        constraint: self.constraint_text(&l.constraint),
                        cell: span(cell_span),
                        span: span(l.span),
                        help: format!("start the row with {want}, or change the constraint"),
                    });
                }
            }
        }
    }

    fn topologies(&mut self) -> Vec<TopologyRule> {
        let mut out: Vec<TopologyRule> = Vec::new();
        let mut seen: Vec<(RoleRef, Span)> = Vec::new();
        for clause in &self.decl.clauses {
            let Clause::Topology {
                role,
                cases,
                span: clause_span,
            } = clause
            else {
                continue;
            };
            let Some(r) = self.use_ref(role) else {
                continue;
            };
            if self.is_robot(r) {
                self.report(CheckError::RobotRole {
                    role: self.ref_text(r),
                    place: "a topology",
                    span: span(role.span),
                });
                continue;
            }
            if let Some((_, first)) = seen.iter().find(|(s, _)| *s == r) {
                let first = *first;
                self.report(CheckError::DuplicateClause {
                    clause: format!("topology {}", self.ref_text(r)),
                    span: span(*clause_span),
                    first: span(first),
                });
                continue;
            }
            seen.push((r, *clause_span));
            let mut permitted = Vec::new();
            let vocabulary: Vec<&str> = Topology::ALL.iter().map(|t| t.keyword()).collect();
            for word in cases {
                match Topology::from_keyword(&word.name) {
                    Some(t) if !permitted.contains(&t) => permitted.push(t),
                    Some(_) => {}
                    None => self
                        .cx
                        .unknown_word(self.file, "topology", word, &vocabulary),
                }
            }
            permitted.sort();
            out.push(TopologyRule {
                role: r,
                permitted: permitted.into(),
                line: line_of(self.file, *clause_span),
            });
        }
        out
    }

    /// The needs (`keyword` is `needs`) or the vetoes (`forbids`) of every such clause: declared
    /// properties of scene objects the action binds, each with the text it lowers from.
    fn knowledge(&mut self, keyword: &str, place: &'static str) -> Vec<(Need, &'a ast::NeedAst)> {
        let mut out = Vec::new();
        for clause in &self.decl.clauses {
            let written = match clause {
                Clause::Needs { needs, .. } if keyword == "needs" => needs,
                Clause::Forbids { forbids, .. } if keyword == "forbids" => forbids,
                _ => continue,
            };
            for need in written {
                let property = self.names.index("property", &need.property.name);
                if property.is_none() {
                    self.cx
                        .unknown_name(self.file, "property", &need.property, self.names);
                }
                let Some(r) = self.use_ref(&need.role) else {
                    continue;
                };
                if self.is_robot(r) {
                    self.report(CheckError::RobotRole {
                        role: self.ref_text(r),
                        place,
                        span: span(need.role.span),
                    });
                    continue;
                }
                if let Some(p) = property {
                    let lowered = Need {
                        property: PropertyId(u32::try_from(p).unwrap_or(u32::MAX)),
                        role: r,
                        line: line_of(self.file, need.span),
                    };
                    out.push((lowered, need));
                }
            }
        }
        out
    }

    /// A property the action both needs and forbids for one object, also when the `==`
    /// constraints make two roles one object.
    fn needs_against_forbids(
        &mut self,
        needs: &[(Need, &ast::NeedAst)],
        forbids: &[(Need, &ast::NeedAst)],
        require: &[Located],
    ) {
        if forbids.is_empty() {
            return;
        }
        let classes = Equalities::of(require.iter().map(|l| &l.constraint));
        for (veto, veto_ast) in forbids {
            let Some((need, need_ast)) = needs
                .iter()
                .find(|(n, _)| n.property == veto.property && classes.same(n.role, veto.role))
            else {
                continue;
            };
            let property = &veto_ast.property.name;
            let why = format!(
                "an object that has `{property}` vetoes the action, and one that lacks it does \
                 not meet the need: remove one of the two"
            );
            let help = if need.role == veto.role {
                why
            } else {
                format!(
                    "the `==` constraints make `{}` and `{}` the same object; {why}",
                    need_ast.role.text(),
                    veto_ast.role.text()
                )
            };
            self.report(CheckError::ContradictingConstraints {
                first_text: format!("needs {property}({})", need_ast.role.text()),
                second_text: format!("forbids {property}({})", veto_ast.role.text()),
                span: span(veto_ast.span),
                first: span(need_ast.span),
                help,
            });
        }
    }

    /// The kind of tool of the `uses` clause: declared, and given once.
    fn tool(&mut self) -> Option<ToolId> {
        self.single("uses", false, "uses knife");
        let mut first = None;
        for clause in &self.decl.clauses {
            let Clause::Uses { tool, .. } = clause else {
                continue;
            };
            match self.names.index("tool", &tool.name) {
                Some(i) => {
                    first.get_or_insert(ToolId(u32::try_from(i).unwrap_or(u32::MAX)));
                }
                None => self.cx.unknown_name(self.file, "tool", tool, self.names),
            }
        }
        first
    }

    fn primitives(&mut self) -> Vec<Primitive> {
        let Some(Clause::Primitives { primitives, .. }) = self.single(
            "primitives",
            true,
            "primitives { move(main, approach) grasp(main) move(home) }",
        ) else {
            return Vec::new();
        };
        let transforms: Vec<&str> = Transform::ALL
            .iter()
            .map(|t| t.keyword())
            .filter(|t| *t != "home")
            .collect();
        let mut out = Vec::new();
        for p in primitives {
            let is_home = p.object.function.is_none() && p.object.role.name == "home";
            let primitive = match (p.name.name.as_str(), &p.transform) {
                ("move", None) if is_home => Some(Primitive::Home),
                ("move", None) => {
                    self.report(CheckError::BadPrimitive {
                        message: "`move` needs a transform".into(),
                        span: span(p.span),
                        help: format!(
                            "write `move({}, approach)`, or `move(home)`",
                            p.object.text()
                        ),
                    });
                    None
                }
                ("move", Some(t)) => {
                    let object = self.primitive_object(p);
                    let transform =
                        Transform::from_keyword(&t.name).filter(|t| *t != Transform::Home);
                    if transform.is_none() {
                        self.cx.unknown_word(self.file, "transform", t, &transforms);
                    }
                    object
                        .zip(transform)
                        .map(|(object, transform)| Primitive::Move { object, transform })
                }
                (kind @ ("grasp" | "release"), None) => {
                    let object = self.primitive_object(p);
                    object.map(|o| {
                        if kind == "grasp" {
                            Primitive::Grasp(o)
                        } else {
                            Primitive::Release(o)
                        }
                    })
                }
                (kind @ ("grasp" | "release"), Some(t)) => {
                    self.report(CheckError::BadPrimitive {
                        message: format!("`{kind}` takes no transform"),
                        span: span(t.span),
                        help: format!("write `{kind}({})`", p.object.text()),
                    });
                    None
                }
                _ => {
                    self.cx
                        .unknown_word(self.file, "primitive", &p.name, &Primitive::KEYWORDS);
                    None
                }
            };
            out.extend(primitive);
        }
        out
    }

    fn primitive_object(&mut self, p: &ast::PrimitiveAst) -> Option<RoleRef> {
        let r = self.use_ref(&p.object)?;
        if self.is_robot(r) {
            self.report(CheckError::RobotRole {
                role: self.ref_text(r),
                place: "a primitive",
                span: span(p.object.span),
            });
            return None;
        }
        Some(r)
    }

    fn unused_roles(&mut self) {
        for (role, at) in self.bound.clone() {
            if self.uses.get(&role).copied().unwrap_or(0) == 0 {
                let name = self.ref_text(RoleRef::Role(role));
                self.report(CheckError::UnusedRole {
                    role: name,
                    span: span(at),
                });
            }
        }
        let _ = self.file_index;
    }
}

/// `support(x)` of a plain role, the plain role itself for a support (no `support(support(x))`).
fn support_of(r: RoleRef) -> RoleRef {
    RoleRef::Support(r.base())
}

/// The spans of the cells that break a pattern.
fn offending_cells(pattern: Pattern, cells: &[Cell], words: &[ast::Word]) -> Span {
    let all = words
        .first()
        .map(|f| f.span)
        .zip(words.last().map(|l| l.span));
    let whole = all.map_or(Span::default(), |(f, l)| f.to(l));
    let at = |i: usize| words.get(i).map_or(whole, |w| w.span);
    match pattern {
        Pattern::Starts(_) => at(0),
        Pattern::Ends(_) => at(words.len().saturating_sub(1)),
        Pattern::Always(c) => cells.iter().position(|&x| x != c).map_or(whole, at),
        Pattern::Never(c) => cells.iter().position(|&x| x == c).map_or(whole, at),
        Pattern::Becomes(c) if cells.first() == Some(&c) => at(0),
        Pattern::Becomes(_) => at(words.len().saturating_sub(1)),
        Pattern::Once(_) | Pattern::Changes => whole,
    }
}

/// Equivalence classes of role references under the `==` constraints.
struct Equalities {
    parent: BTreeMap<RoleRef, RoleRef>,
}

impl Equalities {
    fn of<'c>(constraints: impl Iterator<Item = &'c Constraint>) -> Self {
        let mut e = Equalities {
            parent: BTreeMap::new(),
        };
        for c in constraints {
            if c.relation == Relation::Same && c.holds {
                let (a, b) = (e.find(c.a), e.find(c.b));
                if a != b {
                    e.parent.insert(a.max(b), a.min(b));
                }
            }
        }
        e
    }

    fn find(&self, mut r: RoleRef) -> RoleRef {
        while let Some(&p) = self.parent.get(&r) {
            r = p;
        }
        r
    }

    fn same(&self, a: RoleRef, b: RoleRef) -> bool {
        self.find(a) == self.find(b)
    }

    fn normal(&self, c: &Constraint) -> Constraint {
        Constraint {
            a: self.find(c.a),
            b: self.find(c.b),
            ..*c
        }
    }
}

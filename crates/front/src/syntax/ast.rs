//! The syntax tree of an ontology file: owned, with a byte span on every node the checker may
//! need to point at.

/// A byte range in the source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// Its length in bytes.
    pub fn len(self) -> usize {
        self.end - self.start
    }

    /// Whether it covers no byte.
    pub fn is_empty(self) -> bool {
        self.start == self.end
    }
}

/// A name with where it stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it stands.
    pub span: Span,
}

/// A word of a fixed vocabulary (a cell, a topology case), checked by the checker.
pub type Word = Ident;

/// A whole file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct File {
    /// Its `//!` documentation, one entry a line.
    pub doc: Vec<String>,
    /// Its `include "..."` directives.
    pub includes: Vec<Include>,
    /// Its declarations, in order.
    pub items: Vec<Item>,
    /// The names of declarations that did not parse (`wipe` of a broken `action wipe ...`), so
    /// the checker does not report their uses as undeclared.
    pub broken: Vec<String>,
    /// Whether an `include` did not parse: the file then lacks names it meant to import, and
    /// checking it would report their every use.
    pub broken_include: bool,
}

/// `include "path"`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Include {
    /// The path as written.
    pub path: String,
    /// Where the path string stands.
    pub span: Span,
}

/// A top-level declaration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Item {
    /// `role ...`.
    Role(RoleDecl),
    /// `property ...`.
    Property(PropertyDecl),
    /// `tool ...`.
    Tool(ToolDecl),
    /// `category ...`.
    Category(CategoryDecl),
    /// `action ...`.
    Action(ActionDecl),
}

impl Item {
    /// The keywords that start a declaration.
    pub const KEYWORDS: [&'static str; 5] = ["role", "property", "tool", "category", "action"];
}

/// `role name(param)? modifier* { rules }`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RoleDecl {
    /// Its `///` lines.
    pub doc: Vec<String>,
    /// Its name.
    pub name: Ident,
    /// The parameter of a derived role.
    pub param: Option<Ident>,
    /// Its modifiers (`robot`, `moved`) as written, in order, repeats included: the checker
    /// refuses the combinations that cannot work.
    pub modifiers: Vec<Ident>,
    /// Its row rules.
    pub rules: Vec<Rule>,
    /// The whole declaration, from its keyword (without its `///` lines).
    pub span: Span,
}

impl RoleDecl {
    /// The first modifier written with this word (`robot`, `moved`).
    pub fn modifier(&self, word: &str) -> Option<&Ident> {
        self.modifiers.iter().find(|m| m.name == word)
    }
}

/// One end of a rule's pair.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TermAst {
    /// `*`.
    Any(Span),
    /// A role or `support(role)`.
    Ref(RoleRefAst),
}

impl TermAst {
    /// Where it stands.
    pub fn span(&self) -> Span {
        match self {
            TermAst::Any(span) => *span,
            TermAst::Ref(r) => r.span,
        }
    }
}

/// `a b : pattern, pattern`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// One end.
    pub a: TermAst,
    /// The other end.
    pub b: TermAst,
    /// Its patterns.
    pub patterns: Vec<PatternAst>,
    /// The whole rule.
    pub span: Span,
}

/// `starts N`, `changes`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PatternAst {
    /// The keyword.
    pub keyword: Ident,
    /// Its cell, if written.
    pub operand: Option<Word>,
    /// The whole pattern.
    pub span: Span,
}

/// `main` or `support(main)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RoleRefAst {
    /// `support` in `support(main)`.
    pub function: Option<Ident>,
    /// The role.
    pub role: Ident,
    /// The whole reference.
    pub span: Span,
}

impl RoleRefAst {
    /// How it reads in the source.
    pub fn text(&self) -> String {
        match &self.function {
            Some(f) => format!("{}({})", f.name, self.role.name),
            None => self.role.name.clone(),
        }
    }
}

/// `property name`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PropertyDecl {
    /// Its `///` lines.
    pub doc: Vec<String>,
    /// Its name.
    pub name: Ident,
    /// The whole declaration, from its keyword (without its `///` lines).
    pub span: Span,
}

/// `tool name`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ToolDecl {
    /// Its `///` lines.
    pub doc: Vec<String>,
    /// Its name.
    pub name: Ident,
    /// The whole declaration, from its keyword (without its `///` lines).
    pub span: Span,
}

/// `category name { sub ... }`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CategoryDecl {
    /// Its `///` lines.
    pub doc: Vec<String>,
    /// Its name.
    pub name: Ident,
    /// Its sub-categories with their `///` lines.
    pub subcategories: Vec<(Vec<String>, Ident)>,
    /// The whole declaration, from its keyword (without its `///` lines).
    pub span: Span,
}

/// `action ident "name" { clauses }`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ActionDecl {
    /// Its `///` lines.
    pub doc: Vec<String>,
    /// Its identifier.
    pub ident: Ident,
    /// Its display name (without quotes) and where the string stands.
    pub name: Ident,
    /// Its clauses, in source order.
    pub clauses: Vec<Clause>,
    /// The whole declaration.
    pub span: Span,
}

/// A part of an action.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Clause {
    /// `category cat / sub`.
    Category {
        /// The category.
        category: Ident,
        /// The sub-category.
        subcategory: Ident,
        /// The clause.
        span: Span,
    },
    /// `roles a b c`.
    Roles {
        /// The roles.
        roles: Vec<Ident>,
        /// The clause.
        span: Span,
    },
    /// `sec { rows }`.
    Sec {
        /// The rows.
        rows: Vec<SecRowAst>,
        /// The clause.
        span: Span,
    },
    /// `require c, c`.
    Require {
        /// The constraints.
        constraints: Vec<ConstraintAst>,
        /// The clause.
        span: Span,
    },
    /// `topology role: cases`.
    Topology {
        /// The role.
        role: RoleRefAst,
        /// The cases.
        cases: Vec<Word>,
        /// The clause.
        span: Span,
    },
    /// `needs p(role), ...`.
    Needs {
        /// The needs.
        needs: Vec<NeedAst>,
        /// The clause.
        span: Span,
    },
    /// `forbids p(role), ...`: each veto is written like a need.
    Forbids {
        /// The vetoes.
        forbids: Vec<NeedAst>,
        /// The clause.
        span: Span,
    },
    /// `uses tool`.
    Uses {
        /// The kind of tool.
        tool: Ident,
        /// The clause.
        span: Span,
    },
    /// `primitives { ... }`.
    Primitives {
        /// The primitives.
        primitives: Vec<PrimitiveAst>,
        /// The clause.
        span: Span,
    },
}

impl Clause {
    /// The keywords that start a clause, in the order docs/language.md lists them.
    pub const KEYWORDS: [&'static str; 9] = [
        "category",
        "roles",
        "sec",
        "require",
        "topology",
        "needs",
        "forbids",
        "uses",
        "primitives",
    ];

    /// The keyword that starts it.
    pub fn keyword(&self) -> &'static str {
        match self {
            Clause::Category { .. } => "category",
            Clause::Roles { .. } => "roles",
            Clause::Sec { .. } => "sec",
            Clause::Require { .. } => "require",
            Clause::Topology { .. } => "topology",
            Clause::Needs { .. } => "needs",
            Clause::Forbids { .. } => "forbids",
            Clause::Uses { .. } => "uses",
            Clause::Primitives { .. } => "primitives",
        }
    }

    /// Where it stands.
    pub fn span(&self) -> Span {
        match self {
            Clause::Category { span, .. }
            | Clause::Roles { span, .. }
            | Clause::Sec { span, .. }
            | Clause::Require { span, .. }
            | Clause::Topology { span, .. }
            | Clause::Needs { span, .. }
            | Clause::Forbids { span, .. }
            | Clause::Uses { span, .. }
            | Clause::Primitives { span, .. } => *span,
        }
    }
}

/// `a b : cells`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SecRowAst {
    /// One end.
    pub a: RoleRefAst,
    /// The other end.
    pub b: RoleRefAst,
    /// The cells as written.
    pub cells: Vec<Word>,
    /// The whole row.
    pub span: Span,
}

/// What a constraint asserts, as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `name(a, b)` or `not name(a, b)`.
    Call {
        /// `touching`, `same_support`, ...
        name: Ident,
        /// Written with `not`.
        negated: bool,
    },
    /// `a == b` (`equal`) or `a != b`.
    Compare {
        /// `==` rather than `!=`.
        equal: bool,
    },
}

/// A constraint.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConstraintAst {
    /// What it asserts.
    pub kind: ConstraintKind,
    /// Its first argument.
    pub a: RoleRefAst,
    /// Its second argument.
    pub b: RoleRefAst,
    /// The whole constraint.
    pub span: Span,
}

/// `property(role)`: a need, or a veto of `forbids`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NeedAst {
    /// The property.
    pub property: Ident,
    /// The role.
    pub role: RoleRefAst,
    /// The whole need.
    pub span: Span,
}

/// `name(object, transform?)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrimitiveAst {
    /// `move`, `grasp`, `release`.
    pub name: Ident,
    /// The object (`home` in `move(home)`).
    pub object: RoleRefAst,
    /// The transform, for `move`.
    pub transform: Option<Ident>,
    /// The whole primitive.
    pub span: Span,
}

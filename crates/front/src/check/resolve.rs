//! Declared names (suggestions for unknown ones: `secc_model::suggest`).

use crate::syntax::ast::Span;
use secc_model::ontology::RoleId;
use std::collections::{BTreeMap, HashMap};

/// Every declared name by kind (`role`, `property`, `category`, `action`, `display name`), with
/// its declaration index within the kind and where it stands.
#[derive(Default)]
pub(super) struct Names {
    by_kind: BTreeMap<&'static str, BTreeMap<String, (usize, usize, Span)>>,
    /// Roles again, hashed: the checker looks one up for every role reference.
    roles: HashMap<String, RoleId>,
    derived: Vec<String>,
}

impl Names {
    /// Declares a name; returns the first declaration's file and span if it is a duplicate.
    pub(super) fn declare(
        &mut self,
        kind: &'static str,
        name: &str,
        file: usize,
        span: Span,
    ) -> Option<(usize, Span)> {
        let table = self.by_kind.entry(kind).or_default();
        if let Some(&(_, f, s)) = table.get(name) {
            return Some((f, s));
        }
        let index = table.len();
        table.insert(name.to_string(), (index, file, span));
        if kind == "role" {
            let id = RoleId(u32::try_from(index).unwrap_or(u32::MAX));
            self.roles.insert(name.to_string(), id);
        }
        None
    }

    /// Marks a declared role as derived (`support(of)`).
    pub(super) fn declare_derived(&mut self, name: &str) {
        self.derived.push(name.to_string());
    }

    /// The declaration index of a name of a kind.
    pub(super) fn index(&self, kind: &str, name: &str) -> Option<usize> {
        self.by_kind.get(kind)?.get(name).map(|&(i, _, _)| i)
    }

    /// Where the first declaration of a name of a kind is: its file and span.
    pub(super) fn span(&self, kind: &str, name: &str) -> Option<(usize, Span)> {
        self.by_kind
            .get(kind)?
            .get(name)
            .map(|&(_, file, span)| (file, span))
    }

    /// A role's id.
    pub(super) fn role(&self, name: &str) -> Option<RoleId> {
        self.roles.get(name).copied()
    }

    /// Whether a name is a derived role.
    pub(super) fn is_derived(&self, name: &str) -> bool {
        self.derived.iter().any(|d| d == name)
    }

    /// All names of a kind.
    pub(super) fn all(&self, kind: &str) -> impl Iterator<Item = &str> {
        self.by_kind
            .get(kind)
            .into_iter()
            .flat_map(|t| t.keys().map(String::as_str))
    }
}

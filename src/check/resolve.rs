//! Declared names, and "did you mean" suggestions.

use crate::ontology::RoleId;
use crate::syntax::ast::Span;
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

/// The candidate closest to `word`, if close enough to be what was meant.
pub(super) fn suggest<'a>(
    word: &str,
    candidates: impl Iterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .filter(|c| *c != word)
        .map(|c| (distance(&word.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c)
}

/// Edit distance where swapping two neighbouring letters counts once (`mian` -> `main`).
fn distance(a: &str, b: &str) -> usize {
    strsim::osa_distance(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_nearest_name() {
        let names = ["main", "primary", "secondary"];
        assert_eq!(suggest("secondry", names.into_iter()), Some("secondary"));
        assert_eq!(suggest("mian", names.into_iter()), Some("main"));
        assert_eq!(suggest("table", names.into_iter()), None);
    }
}

//! How a role reference, a constraint and a primitive read in the DSL: the one place that
//! writes them, for the compiled JSON, the checker's diagnostics, the verdicts' reasons and the
//! planner's steps alike.

use super::model::{Constraint, Ontology, Primitive, Relation, Role, RoleId, RoleRef, Transform};
use std::fmt;

/// How the support of the role reference that reads `of` reads: `support(main)`.
pub fn support_text(of: &str) -> String {
    format!("support({of})")
}

/// How a role reference reads, by the names of `roles` (indexed by id; `?` for an id it does
/// not have): `main`, `support(main)`.
pub fn ref_text(roles: &[Role], r: RoleRef) -> String {
    let name = |id: RoleId| {
        roles
            .get(id.0 as usize)
            .map_or("?", |role| role.name.as_ref())
    };
    match r {
        RoleRef::Role(id) => name(id).to_string(),
        RoleRef::Support(id) => support_text(name(id)),
    }
}

/// How a relation between two role references reads, given how they read: `a == b`,
/// `a != b`, `touching(a, b)`, `not same_support(a, b)`.
pub fn relation_text(relation: Relation, holds: bool, a: &str, b: &str) -> String {
    let not = if holds { "" } else { "not " };
    match relation {
        Relation::Same if holds => format!("{a} == {b}"),
        Relation::Same => format!("{a} != {b}"),
        Relation::Touching => format!("{not}touching({a}, {b})"),
        Relation::SameSupport => format!("{not}same_support({a}, {b})"),
    }
}

/// How a constraint reads, by the names of `roles`: `primary == support(main)`,
/// `not touching(main, secondary)`.
pub fn constraint_text(roles: &[Role], c: &Constraint) -> String {
    relation_text(
        c.relation,
        c.holds,
        &ref_text(roles, c.a),
        &ref_text(roles, c.b),
    )
}

/// How a primitive reads, by the names of `roles`: `move(main, approach)`, `grasp(main)`,
/// `move(home)`.
pub fn primitive_text(roles: &[Role], p: &Primitive) -> String {
    let name = |r: RoleRef| ref_text(roles, r);
    match *p {
        Primitive::Move { object, transform } => NamedPrimitive::Move {
            role: &name(object),
            transform,
        }
        .to_string(),
        Primitive::Home => NamedPrimitive::Home.to_string(),
        Primitive::Grasp(r) => NamedPrimitive::Grasp(&name(r)).to_string(),
        Primitive::Release(r) => NamedPrimitive::Release(&name(r)).to_string(),
    }
}

/// A primitive with its role reference already written out (a plan's step keeps only the
/// name); its `Display` is how the primitive reads in the DSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NamedPrimitive<'a> {
    /// `move(role, transform)`.
    Move {
        /// How the role reference reads.
        role: &'a str,
        /// The transform.
        transform: Transform,
    },
    /// `move(home)`.
    Home,
    /// `grasp(role)`.
    Grasp(&'a str),
    /// `release(role)`.
    Release(&'a str),
}

impl fmt::Display for NamedPrimitive<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NamedPrimitive::Move { role, transform } => write!(f, "move({role}, {transform})"),
            NamedPrimitive::Home => f.write_str("move(home)"),
            NamedPrimitive::Grasp(role) => write!(f, "grasp({role})"),
            NamedPrimitive::Release(role) => write!(f, "release({role})"),
        }
    }
}

impl Ontology {
    /// How a constraint reads in the DSL ([`constraint_text`]).
    pub fn constraint_text(&self, c: &Constraint) -> String {
        constraint_text(&self.roles, c)
    }

    /// How a primitive reads in the DSL ([`primitive_text`]).
    pub fn primitive_text(&self, p: &Primitive) -> String {
        primitive_text(&self.roles, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn role(id: u32, name: &'static str) -> Role {
        Role {
            id: RoleId(id),
            name: name.into(),
            doc: "".into(),
            robot: false,
            moved: false,
            derived: false,
            rules: (&[][..]).into(),
            line: 0,
        }
    }

    #[test]
    fn constraints_and_primitives_read_as_the_dsl_writes_them() {
        let roles = [role(0, "main"), role(1, "primary")];
        let (main, primary) = (RoleRef::Role(RoleId(0)), RoleRef::Role(RoleId(1)));
        let c = |relation, a, b, holds| Constraint {
            relation,
            a,
            b,
            holds,
            line: 0,
        };
        let support = RoleRef::Support(RoleId(0));
        let texts = [
            c(Relation::Same, primary, support, true),
            c(Relation::Same, primary, support, false),
            c(Relation::Touching, main, primary, true),
            c(Relation::Touching, main, primary, false),
            c(Relation::SameSupport, main, primary, true),
            c(Relation::SameSupport, main, primary, false),
        ]
        .map(|c| constraint_text(&roles, &c));
        assert_eq!(
            texts,
            [
                "primary == support(main)",
                "primary != support(main)",
                "touching(main, primary)",
                "not touching(main, primary)",
                "same_support(main, primary)",
                "not same_support(main, primary)",
            ]
        );
        let primitives = [
            Primitive::Move {
                object: support,
                transform: Transform::PlaceOnTop,
            },
            Primitive::Home,
            Primitive::Grasp(main),
            Primitive::Release(RoleRef::Role(RoleId(9))),
        ]
        .map(|p| primitive_text(&roles, &p));
        assert_eq!(
            primitives,
            [
                "move(support(main), place_on_top)",
                "move(home)",
                "grasp(main)",
                "release(?)",
            ]
        );
    }
}

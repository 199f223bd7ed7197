//! Per-action work done once per ontology: which roles are bound to scene objects, which rows
//! and constraints layer 1 checks, and in which order roles are bound for each shape of query.

use secc_model::ontology::{Action, Cell, Constraint, Ontology, Relation, RoleId, RoleRef};

use super::AffordError;

/// At most this many roles of one action are bound to scene objects.
pub const MAX_BOUND: usize = 8;

/// A role reference inside a prepared action: a binding slot, or the support of its object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Slot {
    pub index: u8,
    pub support: bool,
}

/// A layer-1 test between two slots.
#[derive(Clone, Copy, Debug)]
pub(super) enum Test {
    /// The first cell of a SEC row: T touching, N not touching.
    Row {
        a: Slot,
        b: Slot,
        cell: Cell,
        row: usize,
    },
    /// A `require` constraint.
    Require { a: Slot, b: Slot, constraint: usize },
}

impl Test {
    pub(super) fn slots(self) -> (Slot, Slot) {
        match self {
            Test::Row { a, b, .. } | Test::Require { a, b, .. } => (a, b),
        }
    }
}

/// Where the candidates of a role come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Source {
    /// The object the query gives (0 main, 1 primary, 2 secondary).
    Given(usize),
    /// Exactly the object of another slot (`primary == support(main)`).
    Same(Slot),
    /// The objects touching the object of another slot.
    Touching(Slot),
    /// The objects resting on the object of another slot (`main == support(load)`, or the
    /// siblings of `x` for `same_support(r, x)` with a support slot).
    RestingOn(Slot),
    /// The main's neighbourhood: what touches it, its supports, what touches those.
    Near,
}

/// One binding step: bind `slot` from `source`, then run `tests` (all of whose slots are bound).
#[derive(Clone, Debug)]
pub(super) struct Step {
    pub slot: u8,
    pub source: Source,
    pub tests: Vec<Test>,
}

/// A topology rule or a need, on a slot.
#[derive(Clone, Copy, Debug)]
pub(super) struct OnSlot {
    pub slot: Slot,
    /// Index into the action's `topologies` or `needs`.
    pub index: usize,
}

/// An action, prepared for matching.
#[derive(Clone, Debug)]
pub(super) struct Prepared {
    /// The roles bound to scene objects, in the action's declaration order; slot = position.
    pub roles: Vec<RoleId>,
    /// Slots whose support must exist (some rule uses `support(role)`).
    pub needs_support: u16,
    /// Slots each slot may share its object with (a `==` constraint between them).
    pub may_equal: [u16; MAX_BOUND],
    /// Binding plans, by which of primary (bit 0) and secondary (bit 1) the query gives.
    pub plans: [Vec<Step>; 4],
    pub topologies: Vec<OnSlot>,
    pub needs: Vec<OnSlot>,
    /// The action's vetoes (`forbids`), on slots; `index` into the action's `forbids`.
    pub forbids: Vec<OnSlot>,
    /// Slots of roles the action moves (`role ... moved`): never a root.
    pub moved: u16,
}

/// The roles the query fills, as found in the ontology.
#[derive(Clone, Copy, Debug)]
pub(super) struct QueryRoles {
    pub main: RoleId,
    pub primary: Option<RoleId>,
    pub secondary: Option<RoleId>,
}

impl QueryRoles {
    pub fn find(ontology: &Ontology) -> Result<QueryRoles, AffordError> {
        let id = |name: &str| ontology.role_named(name).map(|r| r.id);
        Ok(QueryRoles {
            main: id("main").ok_or_else(|| AffordError::MissingRole {
                role: "main".into(),
            })?,
            primary: id("primary"),
            secondary: id("secondary"),
        })
    }

    fn given(self, mask: usize) -> [Option<RoleId>; 3] {
        [
            Some(self.main),
            self.primary.filter(|_| mask & 1 != 0),
            self.secondary.filter(|_| mask & 2 != 0),
        ]
    }
}

/// Prepares one action.
pub(super) fn prepare(
    ontology: &Ontology,
    action: &Action,
    query: QueryRoles,
) -> Result<Prepared, AffordError> {
    let roles = bound_roles(ontology, action);
    if roles.len() > MAX_BOUND {
        return Err(AffordError::TooManyRoles {
            action: action.ident.to_string(),
            line: action.line,
            count: roles.len(),
            max: MAX_BOUND,
        });
    }
    if !roles.contains(&query.main) {
        return Err(AffordError::ActionWithoutMain {
            action: action.ident.to_string(),
            line: action.line,
        });
    }
    let resolver = Resolver {
        ontology,
        action,
        roles: &roles,
    };

    let mut tests = Vec::new();
    let mut implied_supports = 0u16;
    for (row, sec_row) in action.sec.rows.iter().enumerate() {
        let (Some(a), Some(b)) = (
            resolver.slot(sec_row.a, sec_row.line)?,
            resolver.slot(sec_row.b, sec_row.line)?,
        ) else {
            continue;
        };
        // `r`–`support(r)` starting with T holds by construction (resting implies touching);
        // the support must still exist, which `implied_supports` records.
        let implied = a.index == b.index && a.support != b.support;
        match sec_row.cells.first() {
            Some(&Cell::T) if implied => implied_supports |= 1 << a.index,
            Some(&cell) if cell != Cell::A => tests.push(Test::Row { a, b, cell, row }),
            _ => {}
        }
    }
    let mut may_equal = [0u16; MAX_BOUND];
    for (constraint, c) in action.require.iter().enumerate() {
        let (Some(a), Some(b)) = (resolver.slot(c.a, c.line)?, resolver.slot(c.b, c.line)?) else {
            continue;
        };
        if c.relation == Relation::Same && c.holds && !a.support && !b.support {
            may_equal[usize::from(a.index)] |= 1 << b.index;
            may_equal[usize::from(b.index)] |= 1 << a.index;
        }
        tests.push(Test::Require { a, b, constraint });
    }
    let topologies = on_slots(
        &resolver,
        action.topologies.iter().map(|t| (t.role, t.line)),
    )?;
    let needs = on_slots(&resolver, action.needs.iter().map(|n| (n.role, n.line)))?;
    let forbids = on_slots(&resolver, action.forbids.iter().map(|n| (n.role, n.line)))?;
    let moved = roles
        .iter()
        .enumerate()
        .filter(|(_, r)| ontology.role(**r).moved)
        .fold(0u16, |mask, (i, _)| mask | (1 << i));

    let mut needs_support = implied_supports;
    let mut mark = |slot: Slot| {
        if slot.support {
            needs_support |= 1 << slot.index;
        }
    };
    tests.iter().for_each(|t| {
        let (a, b) = t.slots();
        // `same_support` reads both supports itself and fails when one is missing.
        let reads_support_itself = matches!(t, Test::Require { constraint, .. }
            if action.require[*constraint].relation == Relation::SameSupport);
        if !reads_support_itself {
            mark(a);
            mark(b);
        }
    });
    topologies
        .iter()
        .chain(&needs)
        .chain(&forbids)
        .for_each(|o| mark(o.slot));
    for p in action.primitives.iter() {
        if let Some(r) = primitive_ref(p) {
            if let Some(slot) = resolver.slot(r, action.line)? {
                mark(slot);
            }
        }
    }

    let plans = [0, 1, 2, 3].map(|mask| plan(action, &roles, &tests, query.given(mask)));
    Ok(Prepared {
        roles,
        needs_support,
        may_equal,
        plans,
        topologies,
        needs,
        forbids,
        moved,
    })
}

/// The role a primitive acts on, if any.
pub(super) fn primitive_ref(p: &secc_model::ontology::Primitive) -> Option<RoleRef> {
    use secc_model::ontology::Primitive;
    match *p {
        Primitive::Move { object, .. } => Some(object),
        Primitive::Grasp(r) | Primitive::Release(r) => Some(r),
        Primitive::Home => None,
    }
}

/// The action's roles that are bound to scene objects: not brought by the robot, not derived,
/// and not absent at the start (a role every SEC row of which starts with `A` is created by the
/// action, e.g. a piece cut off).
fn bound_roles(ontology: &Ontology, action: &Action) -> Vec<RoleId> {
    action
        .roles
        .iter()
        .copied()
        .filter(|&r| {
            let role = ontology.role(r);
            let mut rows = action
                .sec
                .rows
                .iter()
                .filter(|row| row.a.base() == r || row.b.base() == r)
                .peekable();
            let absent =
                rows.peek().is_some() && rows.all(|row| row.cells.first() == Some(&Cell::A));
            !role.robot && !role.derived && !absent
        })
        .collect()
}

struct Resolver<'a> {
    ontology: &'a Ontology,
    action: &'a Action,
    roles: &'a [RoleId],
}

impl Resolver<'_> {
    /// The slot of a role reference; `None` for roles that are never bound (robot, absent);
    /// an error for a role the action does not list.
    fn slot(&self, r: RoleRef, line: u32) -> Result<Option<Slot>, AffordError> {
        let base = r.base();
        if let Some(index) = self.roles.iter().position(|&x| x == base) {
            return Ok(Some(Slot {
                index: index as u8,
                support: matches!(r, RoleRef::Support(_)),
            }));
        }
        let role = self.ontology.role(base);
        if role.robot || self.action.binds(base) {
            return Ok(None);
        }
        Err(AffordError::RoleNotBound {
            action: self.action.ident.to_string(),
            role: self.ontology.ref_name(r),
            line,
        })
    }
}

fn on_slots(
    resolver: &Resolver<'_>,
    refs: impl Iterator<Item = (RoleRef, u32)>,
) -> Result<Vec<OnSlot>, AffordError> {
    let mut out = Vec::new();
    for (index, (r, line)) in refs.enumerate() {
        if let Some(slot) = resolver.slot(r, line)? {
            out.push(OnSlot { slot, index });
        }
    }
    Ok(out)
}

/// The binding order and candidate sources for one shape of query: the main first, then the
/// given roles, then each remaining role anchored to a bound one by the strongest relation
/// (`==`, then touching, then same support), the unanchored ones last.
fn plan(
    action: &Action,
    roles: &[RoleId],
    tests: &[Test],
    given: [Option<RoleId>; 3],
) -> Vec<Step> {
    let mut bound = 0u16;
    let mut steps: Vec<Step> = Vec::with_capacity(roles.len());
    let mut push = |slot: usize, source: Source, bound: &mut u16| {
        let before = *bound;
        *bound |= 1 << slot;
        let tests = tests
            .iter()
            .copied()
            .filter(|t| {
                let (a, b) = t.slots();
                let mask = (1u16 << a.index) | (1u16 << b.index);
                mask & *bound == mask && mask & before != mask
            })
            .collect();
        steps.push(Step {
            slot: slot as u8,
            source,
            tests,
        });
    };
    for (which, role) in given.iter().enumerate() {
        if let Some(slot) = role.and_then(|r| roles.iter().position(|&x| x == r)) {
            push(slot, Source::Given(which), &mut bound);
        }
    }
    while let Some((slot, source)) = next_step(action, roles.len(), tests, bound) {
        push(slot, source, &mut bound);
    }
    steps
}

fn next_step(action: &Action, count: usize, tests: &[Test], bound: u16) -> Option<(usize, Source)> {
    let unbound = (0..count).filter(|&s| bound & (1 << s) == 0);
    let mut best: Option<(u8, usize, Source)> = None;
    for slot in unbound {
        let (rank, source) = anchor(action, tests, slot as u8, bound);
        if best.is_none_or(|(r, _, _)| rank < r) {
            best = Some((rank, slot, source));
        }
    }
    best.map(|(_, slot, source)| (slot, source))
}

/// The best candidate source for `slot` given the bound slots, and its rank (lower is better).
fn anchor(action: &Action, tests: &[Test], slot: u8, bound: u16) -> (u8, Source) {
    let is_bound = |s: Slot| bound & (1 << s.index) != 0;
    let mut best = (4u8, Source::Near);
    let mut offer = |rank: u8, source: Source| {
        if rank < best.0 {
            best = (rank, source);
        }
    };
    for t in tests {
        let (a, b) = t.slots();
        let (mine, other) = if a.index == slot && b.index != slot {
            (a, b)
        } else if b.index == slot && a.index != slot {
            (b, a)
        } else {
            continue;
        };
        if !is_bound(other) {
            continue;
        }
        match *t {
            Test::Require { constraint, .. } => {
                let c: &Constraint = &action.require[constraint];
                match (c.relation, c.holds, mine.support) {
                    (Relation::Same, true, false) => offer(0, Source::Same(other)),
                    (Relation::Same, true, true) => offer(1, Source::RestingOn(other)),
                    (Relation::Touching, true, false) => offer(2, Source::Touching(other)),
                    (Relation::SameSupport, true, false) => offer(
                        3,
                        Source::RestingOn(Slot {
                            index: other.index,
                            support: true,
                        }),
                    ),
                    _ => {}
                }
            }
            Test::Row { cell: Cell::T, .. } if !mine.support => offer(2, Source::Touching(other)),
            Test::Row { .. } => {}
        }
    }
    best
}

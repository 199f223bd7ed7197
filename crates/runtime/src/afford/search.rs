//! The binding search: bind roles one by one (candidates from the main's neighbourhood), run
//! each layer-1 test as soon as its roles are bound, then layer 2 and the knowledge needs.
//!
//! The first binding that passes everything wins. Otherwise the verdict comes from the best
//! failed binding: unknown beats denied (a missing fact could still allow the action), and
//! among equals the one that passed most steps (bindings, tests, rules), the first found on ties.

use crate::scene::{ObjectIndex, Scene};
use secc_model::ontology::{Action, Cell, Ontology, Relation, Topology};

use super::prepare::{Prepared, Slot, Source, Step, Test};
use super::supports::SupportForest;
use super::topology::subgraphs;
use super::verdict::{Binding, Denial, MissingKnowledge, Outcome};

/// What the engine derives once per scene and every query on it shares (also across threads):
/// for each property of the ontology, the objects whose attributes list it, sorted. Made by
/// [`Engine::facts`](super::Engine::facts).
#[derive(Clone, Debug)]
pub struct SceneFacts {
    stated: Vec<Vec<ObjectIndex>>,
    /// `within[m]`: the objects whose subgraphs (layer 2) are all among the cases of mask `m`
    /// (bit 0 single, 1 neighbour, 2 tower), sorted. An object's subgraphs do not depend on the
    /// binding, so a topology rule can be met by listing, not by trying every candidate.
    within: [Vec<ObjectIndex>; 8],
    /// The support forest, for the main's chain of supports.
    supports: SupportForest,
}

/// The bit of a topology case in a mask.
fn topology_bit(t: Topology) -> u8 {
    match t {
        Topology::Single => 1,
        Topology::Neighbour => 2,
        Topology::Tower => 4,
    }
}

impl SceneFacts {
    pub(super) fn new(ontology: &Ontology, scene: &Scene) -> SceneFacts {
        let mut within: [Vec<ObjectIndex>; 8] = Default::default();
        for o in scene.indices() {
            let mask = subgraphs(scene, o).fold(0u8, |m, g| m | topology_bit(g.topology));
            for (m, list) in within.iter_mut().enumerate() {
                if mask & !(m as u8) == 0 {
                    list.push(o);
                }
            }
        }
        SceneFacts {
            within,
            supports: SupportForest::new(scene),
            stated: ontology
                .properties
                .iter()
                .map(|p| {
                    scene
                        .indices()
                        .filter(|&o| scene.object(o).has(&p.name) == Some(true))
                        .collect()
                })
                .collect(),
        }
    }
}

/// The main's neighbourhood, in a fixed order without repeats: what touches it, its chain of
/// supports, what touches each support. It is walked lazily, because on a floor holding
/// thousands of tables the last part is every table, and most searches stop at the first
/// candidate.
#[derive(Clone, Copy, Debug)]
struct Near<'a> {
    scene: &'a Scene,
    supports: &'a SupportForest,
    main: ObjectIndex,
    /// How many supports the main has: the chain is `support_below(main, 0..height)`.
    height: usize,
}

impl<'a> Near<'a> {
    fn new(scene: &'a Scene, supports: &'a SupportForest, main: ObjectIndex) -> Near<'a> {
        Near {
            scene,
            supports,
            main,
            height: supports.depth(main),
        }
    }

    /// Segment `k` of the order: `neighbours(main)`, the chain, then `neighbours(s)` for each `s`
    /// in the chain (`None` past the last). The chain is given by its length only.
    fn segment(&self, k: usize) -> Option<Segment<'a>> {
        match k {
            0 => Some(Segment::Objects(self.scene.neighbours(self.main))),
            1 => Some(Segment::Chain),
            k => {
                let s = self.supports.support_below(self.main, k - 2)?;
                Some(Segment::Objects(self.scene.neighbours(s)))
            }
        }
    }

    /// Where `o` first occurs: (segment, position in it); segment 1 is the chain.
    fn position(&self, o: ObjectIndex) -> Option<(usize, usize)> {
        if o == self.main || o.is_world() {
            return None;
        }
        if let Ok(i) = self.scene.neighbours(self.main).binary_search(&o) {
            return Some((0, i));
        }
        if self.supports.is_under(o, self.main) {
            return Some((1, self.height - 1 - self.supports.depth(o)));
        }
        // The first support of the chain that `o` touches: found from `o`'s side when it has
        // fewer neighbours than the chain has supports, else by walking the chain.
        let neighbours = self.scene.neighbours(o);
        let first = if neighbours.len() <= self.height {
            neighbours
                .iter()
                .filter(|&&s| self.supports.is_under(s, self.main))
                .map(|&s| self.height - 1 - self.supports.depth(s))
                .min()
        } else {
            let mut chain = self.scene.support_of(self.main);
            (0..self.height).find(|_| {
                let s = chain.expect("the chain has `height` supports");
                chain = self.scene.support_of(s);
                neighbours.binary_search(&s).is_ok()
            })
        }?;
        let s = self.supports.support_below(self.main, first)?;
        let i = self.scene.neighbours(s).binary_search(&o).ok()?;
        Some((first + 2, i))
    }

    /// The `(segment, index)` after `at`, skipping what an earlier segment held.
    fn next(&self, mut at: (usize, usize)) -> Option<((usize, usize), ObjectIndex)> {
        loop {
            let (seg, i) = at;
            let item = match self.segment(seg)? {
                Segment::Objects(items) => items.get(i).copied(),
                Segment::Chain => self.supports.support_below(self.main, i),
            };
            let Some(o) = item else {
                at = (seg + 1, 0);
                continue;
            };
            at = (seg, i + 1);
            if self.position(o) == Some((seg, i)) {
                return Some((at, o));
            }
        }
    }
}

/// One segment of a [`Near`] order.
enum Segment<'a> {
    Objects(&'a [ObjectIndex]),
    /// The main's supports, nearest first.
    Chain,
}

/// The best outcome so far, kept small (the list of missing knowledge is rebuilt at the end
/// from the binding): it is replaced often during a search.
struct Best {
    class: u8,
    progress: u32,
    binding: Binding,
    denial: Option<Denial>,
}

/// The candidates of one step, without borrowing the search.
#[derive(Clone)]
enum Candidates<'a> {
    One(ObjectIndex),
    Slice(&'a [ObjectIndex]),
    Near(Near<'a>),
}

impl Candidates<'_> {
    /// The candidate after cursor `at` (0 to start), and the next cursor.
    fn next(&self, at: (usize, usize)) -> Option<((usize, usize), ObjectIndex)> {
        match self {
            Candidates::One(o) => (at.1 == 0).then_some(((0, 1), *o)),
            Candidates::Slice(s) => s.get(at.1).map(|&o| ((0, at.1 + 1), o)),
            Candidates::Near(near) => near.next(at),
        }
    }

    /// Where `o` comes in the candidate order (`None`: not a candidate).
    fn position(&self, o: ObjectIndex) -> Option<(usize, usize)> {
        match self {
            Candidates::One(x) => (*x == o).then_some((0, 0)),
            Candidates::Slice(s) => s.binary_search(&o).ok().map(|i| (0, i)),
            Candidates::Near(near) => near.position(o),
        }
    }

    fn contains(&self, o: ObjectIndex) -> bool {
        self.position(o).is_some()
    }
}

/// What a step walks: all its candidates, or only those listed as able to beat the best so
/// far (in candidate order).
enum Walk<'a> {
    All(Candidates<'a>),
    Listed(Vec<ObjectIndex>),
}

impl Walk<'_> {
    /// The candidate after cursor `at` (0 to start), and the next cursor.
    fn next(&self, at: (usize, usize)) -> Option<((usize, usize), ObjectIndex)> {
        match self {
            Walk::All(all) => all.next(at),
            Walk::Listed(s) => s.get(at.1).map(|&o| ((0, at.1 + 1), o)),
        }
    }
}

pub(super) struct Search<'a> {
    ontology: &'a Ontology,
    scene: &'a Scene,
    action: &'a Action,
    prepared: &'a Prepared,
    steps: &'a [Step],
    /// The query's main, primary and secondary objects.
    given: [Option<ObjectIndex>; 3],
    facts: &'a SceneFacts,
    binding: Binding,
    best: Option<Best>,
    /// Slots whose object the query fixes: their layer-2 result is the same in every binding.
    fixed: u16,
    /// Bindings and layer-1 tests of a complete binding: the progress every binding that
    /// passes layer 1 reaches before layer 2.
    layer1: u32,
    /// The first topology rule (position in `prepared.topologies`) on a fixed slot that fails,
    /// whatever the other roles are bound to.
    fixed_fails: Option<u32>,
    /// Whether subtrees that cannot beat the best binding are skipped.
    prune: bool,
    /// Candidates tried so far (bounded by [`SEARCH_LIMIT`]).
    tried: u64,
}

/// The most candidate bindings one verdict tries: past it the verdict is undecided rather
/// than the search running on (a user action with many free roles that fails on its last
/// constraint has a number of bindings exponential in its roles). The shipped ontology on
/// the crowded benchmark scenes never comes near it.
pub const SEARCH_LIMIT: u64 = 1_000_000;

const PERMITTED: u8 = 3;
const UNKNOWN_LAYERS_PASS: u8 = 2;
const UNKNOWN: u8 = 1;
const DENIED: u8 = 0;

impl<'a> Search<'a> {
    pub fn new(
        ontology: &'a Ontology,
        scene: &'a Scene,
        action: &'a Action,
        prepared: &'a Prepared,
        steps: &'a [Step],
        given: [Option<ObjectIndex>; 3],
        facts: &'a SceneFacts,
    ) -> Self {
        Search {
            ontology,
            scene,
            action,
            prepared,
            steps,
            given,
            facts,
            binding: Binding::new(&prepared.roles, prepared.needs_support),
            best: None,
            fixed: steps
                .iter()
                .filter(|s| matches!(s.source, Source::Given(_)))
                .fold(0, |mask, s| mask | (1 << s.slot)),
            layer1: steps.iter().map(|s| 1 + s.tests.len() as u32).sum(),
            fixed_fails: None,
            prune: true,
            tried: 0,
        }
    }

    /// Turns the pruning of hopeless subtrees on or off (the verdict is the same either way).
    pub fn pruning(mut self, prune: bool) -> Self {
        self.prune = prune;
        self
    }

    /// The first topology rule on a fixed slot that fails (see `fixed_fails`).
    fn first_fixed_failure(&self) -> Option<u32> {
        let given_object = |slot: Slot| {
            let step = self.steps.iter().find(|s| s.slot == slot.index)?;
            let Source::Given(which) = step.source else {
                return None;
            };
            let o = self.given[which]?;
            if slot.support {
                self.scene.ground(o)
            } else {
                Some(o)
            }
        };
        self.prepared
            .topologies
            .iter()
            .position(|rule| {
                // Only a fixed slot has a given object.
                given_object(rule.slot).is_some_and(|o| {
                    let action_rule = &self.action.topologies[rule.index];
                    subgraphs(self.scene, o).any(|g| !action_rule.permits(g.topology))
                })
            })
            .map(|i| i as u32)
    }

    /// The best (class, progress) any completion of the current partial binding could record:
    /// an upper bound, so that a subtree that cannot beat the best so far is skipped without
    /// changing the verdict (records replace the best only when strictly better).
    fn bound(&self) -> (u8, u32) {
        self.bound_assuming(None)
    }

    /// [`Search::bound`], with the needs of the unbound slot `unstated` taken as not stated
    /// true (the bound of every candidate for it that the scene does not describe so).
    fn bound_assuming(&self, unstated: Option<u8>) -> (u8, u32) {
        let stated = &self.facts.stated;
        let mut unbound_needs = false;
        let mut unknown = false;
        let mut known_false = false;
        let mut lost = 0;
        let mut class = PERMITTED;
        for need in &self.prepared.needs {
            let property = self.action.needs[need.index].property;
            let Some(object) = self.bound_object(need.slot) else {
                unbound_needs = true;
                // A need no object is stated to meet is not met, whatever is bound.
                let nobody = stated.get(property.0 as usize).is_some_and(Vec::is_empty);
                if nobody || unstated == Some(need.slot.index) {
                    lost += 1;
                    class = class.min(UNKNOWN_LAYERS_PASS);
                }
                continue;
            };
            let property = &self.ontology.property(property).name;
            match self.scene.object(object).has(property) {
                Some(true) => {}
                Some(false) => {
                    lost += 1;
                    known_false = true;
                    class = class.min(UNKNOWN);
                }
                None => {
                    lost += 1;
                    class = class.min(UNKNOWN_LAYERS_PASS);
                    unknown = true;
                }
            }
        }
        if let Some(rule) = self.fixed_fails {
            // Layer 2 fails: unknown at best, and only while some need could be missing.
            let missing = (unbound_needs || unknown) && !known_false;
            let class = if missing { UNKNOWN } else { DENIED };
            return (class, self.layer1 + rule);
        }
        let vetoed = self.prepared.forbids.iter().any(|f| {
            self.bound_object(f.slot).is_some_and(|o| {
                let property = &self
                    .ontology
                    .property(self.action.forbids[f.index].property)
                    .name;
                self.scene.object(o).has(property) == Some(true)
            })
        });
        if vetoed {
            class = class.min(UNKNOWN);
        }
        let full =
            self.layer1 + (self.prepared.topologies.len() + self.prepared.needs.len()) as u32;
        // A need stated false (or a veto) denies every binding that keeps this object, whatever
        // else is unknown or fails.
        if known_false || vetoed {
            return (DENIED, full - lost);
        }
        (class, full - lost)
    }

    /// Whether nothing below the current partial binding can replace the best so far.
    fn cannot_beat(&self) -> bool {
        self.prune
            && self
                .best
                .as_ref()
                .is_some_and(|b| self.bound() <= (b.class, b.progress))
    }

    /// When only some candidates of the step could replace the best so far, those (in the
    /// order `all` gives them): the ones stated to meet every need of the step's role, when a
    /// candidate that is not would be no better; the ones whose subgraphs every topology rule
    /// on the role permits, when a candidate that fails one would be no better. `None` when
    /// every candidate could, or when listing would cost more than walking `all`.
    fn only_promising(&self, step: &Step, all: &Candidates<'a>) -> Option<Vec<ObjectIndex>> {
        const MAX_LISTED: usize = 1024;
        if !self.prune {
            return None;
        }
        let best = self.best.as_ref()?;
        let best = (best.class, best.progress);
        let stated = &self.facts.stated;
        let mut lists: Vec<&Vec<ObjectIndex>> = Vec::new();
        let needs: Vec<&Vec<ObjectIndex>> = self
            .prepared
            .needs
            .iter()
            .filter(|n| n.slot.index == step.slot && !n.slot.support)
            .map(|n| &stated[self.action.needs[n.index].property.0 as usize])
            .collect();
        if !needs.is_empty() && self.bound_assuming(Some(step.slot)) <= best {
            lists.extend(needs);
        }
        // The first rule on this role: a candidate failing it records no more than this.
        let rules = self.prepared.topologies.iter().enumerate();
        let mut mask = 7u8;
        let mut first = None;
        for (i, rule) in rules.filter(|(_, r)| r.slot.index == step.slot && !r.slot.support) {
            first.get_or_insert(i);
            let permitted = &self.action.topologies[rule.index].permitted;
            mask &= permitted.iter().fold(0u8, |m, &t| m | topology_bit(t));
        }
        if let Some(i) = first {
            let class = if self.prepared.needs.is_empty() {
                DENIED
            } else {
                UNKNOWN
            };
            if (class, self.layer1 + i as u32) <= best {
                lists.push(&self.facts.within[usize::from(mask)]);
            }
        }
        let shortest = lists.iter().min_by_key(|l| l.len())?;
        if shortest.len() > MAX_LISTED {
            return None;
        }
        let mut listed: Vec<ObjectIndex> = shortest
            .iter()
            .copied()
            .filter(|&o| lists.iter().all(|l| l.binary_search(&o).is_ok()) && all.contains(o))
            .collect();
        if let Candidates::Near(near) = all {
            listed.sort_by_key(|&o| near.position(o));
        }
        Some(listed)
    }

    /// The object of a slot reference if its slot is bound, or determined by a bound one (a
    /// slot bound as `Same` another: `container == support(load)`).
    fn bound_object(&self, slot: Slot) -> Option<ObjectIndex> {
        if self.binding.slot(slot.index).is_none() {
            let step = self.steps.iter().find(|s| s.slot == slot.index)?;
            let Source::Same(anchor) = step.source else {
                return None;
            };
            let o = self.bound_object(anchor)?;
            return if slot.support {
                self.scene.ground(o)
            } else {
                Some(o)
            };
        }
        self.object(slot)
    }

    /// Runs the search: the verdict's outcome, and how many candidates it tried.
    pub fn run(mut self) -> (Outcome, u64) {
        let outcome = self.decide();
        (outcome, self.tried)
    }

    fn decide(&mut self) -> Outcome {
        // A scene that lists the robot's tools decides whether it has the one the action uses;
        // one that lists none leaves the paper's assumption: it does.
        if let (Some(tool), Some(tools)) = (self.action.tool, self.scene.tools()) {
            let name = &self.ontology.tool(tool).name;
            if !tools.iter().any(|t| t.name == name.as_ref()) {
                return Outcome::Denied {
                    binding: self.binding,
                    denial: Denial::NoTool { tool },
                };
            }
        }
        self.fixed_fails = self.first_fixed_failure();
        let _ = self.step(0, 0);
        if self.tried > SEARCH_LIMIT && self.best.as_ref().is_none_or(|b| b.class != PERMITTED) {
            let binding = self.best.take().map_or(self.binding, |b| b.binding);
            return Outcome::Undecided {
                binding,
                tried: self.tried,
            };
        }
        let Some(best) = self.best.take() else {
            // Unreachable: the main's step always records something; deny rather than panic.
            let denial = Denial::NoCandidate {
                role: self.prepared.roles[0],
                near: self.main(),
            };
            return Outcome::Denied {
                binding: self.binding,
                denial,
            };
        };
        self.binding = best.binding;
        match (best.class, best.denial) {
            (PERMITTED, _) => Outcome::Permitted {
                binding: best.binding,
            },
            (UNKNOWN | UNKNOWN_LAYERS_PASS, layers) => Outcome::Unknown {
                binding: best.binding,
                missing: self.missing(),
                layers,
            },
            (_, denial) => Outcome::Denied {
                binding: best.binding,
                denial: denial.unwrap_or(Denial::NoCandidate {
                    role: self.prepared.roles[0],
                    near: self.main(),
                }),
            },
        }
    }

    fn main(&self) -> ObjectIndex {
        self.given[0].unwrap_or(ObjectIndex(0))
    }

    /// Binds step `depth` and below. Returns whether the search can stop (see
    /// [`Search::finish`]).
    fn step(&mut self, depth: usize, progress: u32) -> bool {
        let Some(step) = self.steps.get(depth) else {
            return self.finish(progress);
        };
        let all = self.candidates(step.source);
        let first = self.only_promising(step, &all);
        let mut listed = first.is_some();
        let mut candidates = match first {
            Some(list) => Walk::Listed(list),
            None => Walk::All(all.clone()),
        };
        // The best when the candidates were last narrowed: a better one may narrow them more.
        let mut narrowed_at = self.best.as_ref().map(|b| (b.class, b.progress));
        let mut narrowings = 0;
        let mut at = (0, 0);
        let mut tried = false;
        while let Some((next, c)) = candidates.next(at) {
            at = next;
            // The world is what roots stand on, never a role's object.
            if c.is_world() || self.held_elsewhere(step.slot, c) {
                continue;
            }
            tried = true;
            if self.cannot_beat() {
                break;
            }
            if self.try_candidate(step, c, depth, progress) {
                return true;
            }
            // A new best may leave only a few candidates able to beat it: list those that
            // come after `c` (a few times at most, so listing never dominates).
            let now = self.best.as_ref().map(|b| (b.class, b.progress));
            if !listed && now != narrowed_at && narrowings < 4 && !self.cannot_beat() {
                narrowed_at = now;
                narrowings += 1;
                if let Some(list) = self.only_promising(step, &all) {
                    let after = all.position(c);
                    let rest = list
                        .into_iter()
                        .filter(|&o| all.position(o) > after)
                        .collect();
                    candidates = Walk::Listed(rest);
                    at = (0, 0);
                    listed = true;
                }
            }
        }
        if !tried {
            let denial = Denial::NoCandidate {
                role: self.prepared.roles[usize::from(step.slot)],
                near: self.main(),
            };
            self.fail(progress, denial);
        }
        false
    }

    fn try_candidate(&mut self, step: &Step, c: ObjectIndex, depth: usize, progress: u32) -> bool {
        self.tried += 1;
        if self.tried > SEARCH_LIMIT {
            // Stop everything: the verdict is undecided (see `run`).
            return true;
        }
        self.binding.set(step.slot, c);
        let mut progress = progress + 1;
        let found = 'check: {
            // Every object stands on something (a root on the world), but a root is part of the
            // world itself (a table, the floor): never the object acted on, nor any other role
            // the action moves.
            let moved = self.prepared.moved & (1 << step.slot) != 0;
            if (moved || Some(c) == self.given[0]) && self.scene.is_root(c) {
                let role = self.prepared.roles[usize::from(step.slot)];
                // A root cannot play the role at all: what is unknown about it is moot, so this is
                // a denial, never an unknown.
                let denial = Denial::NoSupport { role, object: c };
                self.record(DENIED, progress, Some(denial));
                break 'check false;
            }
            for &test in &step.tests {
                if let Err(denial) = self.test(test) {
                    self.fail(progress, denial);
                    break 'check false;
                }
                progress += 1;
            }
            // With this candidate bound, nothing below may be able to beat the best so far.
            if self.cannot_beat() {
                break 'check false;
            }
            self.step(depth + 1, progress)
        };
        self.binding.unset(step.slot);
        found
    }

    fn candidates(&mut self, source: Source) -> Candidates<'a> {
        let scene = self.scene;
        match source {
            Source::Given(which) => Candidates::One(self.given[which].unwrap_or(ObjectIndex(0))),
            Source::Same(slot) => match self.object(slot) {
                Some(o) => Candidates::One(o),
                None => self.near(),
            },
            Source::Touching(slot) => match self.object(slot) {
                Some(o) => Candidates::Slice(scene.neighbours(o)),
                None => self.near(),
            },
            Source::RestingOn(slot) => match self.object(slot) {
                Some(o) => Candidates::Slice(scene.resting_on(o)),
                None => self.near(),
            },
            Source::Near => self.near(),
        }
    }

    fn near(&self) -> Candidates<'a> {
        Candidates::Near(Near::new(self.scene, &self.facts.supports, self.main()))
    }

    /// Whether another slot already holds `c`, and no `==` lets the two share it.
    fn held_elsewhere(&self, slot: u8, c: ObjectIndex) -> bool {
        let may_equal = self.prepared.may_equal[usize::from(slot)];
        (0..self.prepared.roles.len() as u8)
            .any(|t| t != slot && may_equal & (1 << t) == 0 && self.binding.slot(t) == Some(c))
    }

    /// The object of a slot reference: the role's object or what it stands on (the world for a
    /// root).
    fn object(&self, slot: Slot) -> Option<ObjectIndex> {
        let o = self.binding.slot(slot.index)?;
        if slot.support {
            self.scene.ground(o)
        } else {
            Some(o)
        }
    }

    fn role_ref(&self, slot: Slot) -> secc_model::ontology::RoleRef {
        let role = self.prepared.roles[usize::from(slot.index)];
        if slot.support {
            secc_model::ontology::RoleRef::Support(role)
        } else {
            secc_model::ontology::RoleRef::Role(role)
        }
    }

    fn test(&self, test: Test) -> Result<(), Denial> {
        let scene = self.scene;
        let (sa, sb) = match test {
            Test::Row { a, b, .. } | Test::Require { a, b, .. } => (a, b),
        };
        let resolve = |s: Slot| {
            self.object(s).ok_or_else(|| Denial::NoSupport {
                role: self.prepared.roles[usize::from(s.index)],
                object: self.binding.slot(s.index).unwrap_or(ObjectIndex(0)),
            })
        };
        let (oa, ob) = (resolve(sa)?, resolve(sb)?);
        match test {
            Test::Row { cell, row, .. } => {
                let touching = scene.touching(oa, ob);
                if touching == (cell == Cell::T) {
                    Ok(())
                } else {
                    let sec_row = &self.action.sec.rows[row];
                    Err(Denial::Row {
                        a: self.role_ref(sa),
                        b: self.role_ref(sb),
                        objects: [oa, ob],
                        expected: cell,
                        line: sec_row.line,
                    })
                }
            }
            Test::Require { constraint, .. } => {
                let c = self.action.require[constraint];
                let holds = match c.relation {
                    Relation::Touching => scene.touching(oa, ob),
                    Relation::Same => oa == ob,
                    Relation::SameSupport => match (scene.ground(oa), scene.ground(ob)) {
                        (Some(x), Some(y)) => x == y,
                        _ => false,
                    },
                };
                if holds == c.holds {
                    Ok(())
                } else {
                    Err(Denial::Constraint {
                        constraint: c,
                        objects: [oa, ob],
                    })
                }
            }
        }
    }

    /// Every need whose role is bound: its property, role, object and what the scene says
    /// (`Some(true)` listed, `Some(false)` known absent, `None` unknown).
    fn needs(&self) -> impl Iterator<Item = (MissingKnowledge, Option<bool>)> + '_ {
        self.prepared.needs.iter().filter_map(|need| {
            let object = self.object(need.slot)?;
            let property = self.action.needs[need.index].property;
            let known = self
                .scene
                .object(object)
                .has(&self.ontology.property(property).name);
            let role = self.role_ref(need.slot);
            Some((
                MissingKnowledge {
                    property,
                    role,
                    object,
                },
                known,
            ))
        })
    }

    /// The first `forbids` the scene states: the object's attributes list the property.
    fn veto(&self) -> Option<Denial> {
        self.prepared.forbids.iter().find_map(|f| {
            let object = self.object(f.slot)?;
            let property = self.action.forbids[f.index].property;
            let stated = self
                .scene
                .object(object)
                .has(&self.ontology.property(property).name);
            (stated == Some(true)).then(|| Denial::Veto {
                property,
                role: self.role_ref(f.slot),
                object,
            })
        })
    }

    fn missing(&self) -> Vec<MissingKnowledge> {
        self.needs()
            .filter(|(_, known)| known.is_none())
            .map(|(m, _)| m)
            .collect()
    }

    fn any_missing(&self) -> bool {
        self.needs().any(|(_, known)| known.is_none())
    }

    /// Whether the scene states something that denies the binding whatever else is unknown: a
    /// need stated false, or a vetoed property stated true, on a bound object.
    fn stated_against(&self) -> bool {
        self.needs().any(|(_, known)| known == Some(false)) || self.veto().is_some()
    }

    /// Keeps the current binding if it beats the best so far.
    fn record(&mut self, class: u8, progress: u32, denial: Option<Denial>) {
        if self
            .best
            .as_ref()
            .is_none_or(|b| (class, progress) > (b.class, b.progress))
        {
            self.best = Some(Best {
                class,
                progress,
                binding: self.binding,
                denial,
            });
        }
    }

    /// Records a failed partial binding.
    fn fail(&mut self, progress: u32, denial: Denial) {
        let class = if self.any_missing() && !self.stated_against() {
            UNKNOWN
        } else {
            DENIED
        };
        self.record(class, progress, Some(denial));
    }

    /// Layer 2 and knowledge for a complete binding. True when the search can stop: the binding
    /// is permitted, or a fixed object fails layer 2 and every need is on a fixed object, so
    /// every other binding would get the same kind of verdict (this keeps objects carrying a
    /// tower from enumerating every primary and secondary near them).
    fn finish(&mut self, mut progress: u32) -> bool {
        let mut layer2 = None;
        let mut doomed = false;
        for rule in &self.prepared.topologies {
            let Some(o) = self.object(rule.slot) else {
                continue;
            };
            let action_rule = &self.action.topologies[rule.index];
            if let Some(bad) = subgraphs(self.scene, o).find(|g| !action_rule.permits(g.topology)) {
                layer2 = Some(Denial::Topology {
                    role: self.role_ref(rule.slot),
                    object: o,
                    found: bad.topology,
                    neighbour: bad.neighbour,
                    support: self.scene.support_of(o),
                    rule: rule.index,
                });
                let fixed = |slot: Slot| self.fixed & (1 << slot.index) != 0;
                // What sets the class (needs, vetoes) is the same in every binding too.
                doomed = fixed(rule.slot)
                    && self.prepared.needs.iter().all(|n| fixed(n.slot))
                    && self.prepared.forbids.iter().all(|f| fixed(f.slot));
                break;
            }
            progress += 1;
        }
        // A veto the scene states is a definite no, whatever else is unknown.
        if layer2.is_none() {
            if let Some(veto) = self.veto() {
                self.record(DENIED, progress, Some(veto));
                return false;
            }
        }
        let mut knowledge = None;
        let mut unknown = false;
        if layer2.is_none() {
            for (need, known) in self.needs() {
                match known {
                    Some(true) => progress += 1,
                    Some(false) => {
                        knowledge.get_or_insert(Denial::Knowledge {
                            property: need.property,
                            role: need.role,
                            object: need.object,
                        });
                    }
                    None => unknown = true,
                }
            }
        } else {
            unknown = self.any_missing() && !self.stated_against();
        }
        // Needs are all required: one the scene states false decides, whatever else is unknown.
        if let Some(denial) = knowledge.take() {
            self.record(DENIED, progress, Some(denial));
            return doomed;
        }
        if unknown {
            let class = if layer2.is_none() {
                UNKNOWN_LAYERS_PASS
            } else {
                UNKNOWN
            };
            self.record(class, progress, layer2);
            return doomed;
        }
        if let Some(denial) = layer2 {
            self.record(DENIED, progress, Some(denial));
            return doomed;
        }
        self.record(PERMITTED, progress, None);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::Near;
    use crate::afford::supports::SupportForest;
    use crate::scene::{ObjectIndex, Scene};

    /// The neighbourhood as it is defined: neighbours of the main, its chain of supports
    /// walked one by one, then the neighbours of each support; each object where it first
    /// occurs, with its (segment, index).
    fn by_definition(scene: &Scene, main: ObjectIndex) -> Vec<((usize, usize), ObjectIndex)> {
        let chain: Vec<ObjectIndex> =
            std::iter::successors(scene.support_of(main), |&s| scene.support_of(s)).collect();
        let mut segments = vec![scene.neighbours(main).to_vec(), chain.clone()];
        segments.extend(chain.iter().map(|&s| scene.neighbours(s).to_vec()));
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        for (k, segment) in segments.iter().enumerate() {
            for (i, &o) in segment.iter().enumerate() {
                if o != main && seen.insert(o) {
                    out.push(((k, i), o));
                }
            }
        }
        out
    }

    /// Towers up to 40 deep, crowded supports, side contacts between random objects (so some
    /// objects touch more things than the main has supports, some fewer).
    fn random_scene(seed: u64, n: usize) -> Scene {
        let mut state = seed;
        let mut next = move |below: usize| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 33) as usize) % below.max(1)
        };
        let mut on: Vec<Option<usize>> = vec![None];
        for i in 1..n {
            on.push(match next(10) {
                0 => None,
                1..=6 => Some(i - 1),
                _ => Some(next(i)),
            });
        }
        let objects: Vec<String> = on
            .iter()
            .enumerate()
            .map(|(i, s)| match s {
                Some(s) => format!(r#"{{"id": "o{i}", "on": "o{s}"}}"#),
                None => format!(r#"{{"id": "o{i}"}}"#),
            })
            .collect();
        let mut pairs = std::collections::BTreeSet::new();
        for _ in 0..n / 2 {
            let (a, b) = (next(n), next(n));
            let (a, b) = (a.min(b), a.max(b));
            if a != b && on[b] != Some(a) && on[a] != Some(b) {
                pairs.insert((a, b));
            }
        }
        // One object touching many: more neighbours than any chain is long.
        for b in (2..n).step_by(3).take(60) {
            if on[b] != Some(1) && on[1] != Some(b) {
                pairs.insert((1, b));
            }
        }
        let touches: Vec<String> = pairs
            .iter()
            .map(|(a, b)| format!(r#"["o{a}", "o{b}"]"#))
            .collect();
        let json = format!(
            r#"{{"name": "near", "objects": [{}], "touches": [{}]}}"#,
            objects.join(", "),
            touches.join(", ")
        );
        Scene::from_json_str(&json, "near.json").unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_neighbourhood_walk_follows_its_definition() {
        for seed in 1..=6 {
            let scene = random_scene(seed, 300);
            let supports = SupportForest::new(&scene);
            for main in scene.indices() {
                let near = Near::new(&scene, &supports, main);
                let expected = by_definition(&scene, main);
                let mut objects = Vec::new();
                let mut at = (0, 0);
                while let Some((next, o)) = near.next(at) {
                    objects.push(o);
                    at = next;
                }
                let defined: Vec<ObjectIndex> = expected.iter().map(|&(_, o)| o).collect();
                assert_eq!(objects, defined, "seed {seed}, main {main:?}");
                for &(place, o) in &expected {
                    assert_eq!(near.position(o), Some(place), "{o:?} around {main:?}");
                }
                assert_eq!(near.position(main), None);
                assert_eq!(near.position(ObjectIndex::WORLD), None);
                let outside = scene.indices().find(|o| *o != main && !defined.contains(o));
                if let Some(o) = outside {
                    assert_eq!(near.position(o), None, "{o:?} is not around {main:?}");
                }
            }
        }
    }
}

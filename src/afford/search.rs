//! The binding search: bind roles one by one (candidates from the main's neighbourhood), run
//! each layer-1 test as soon as its roles are bound, then layer 2 and the knowledge needs.
//!
//! The first binding that passes everything wins. Otherwise the verdict comes from the best
//! failed binding: unknown beats denied (a missing fact could still allow the action), and
//! among equals the one that passed most steps (bindings, tests, rules), the first found on ties.

use crate::ontology::{Action, Cell, Ontology, Relation};
use crate::scene::{ObjectIndex, Scene};

use super::prepare::{Prepared, Slot, Source, Step, Test};
use super::topology::subgraphs;
use super::verdict::{Binding, Denial, MissingKnowledge, Outcome};

/// Scratch space reused across searches: the main's neighbourhood and a visited stamp per
/// object (so collecting it costs no hashing).
#[derive(Debug, Default)]
pub(super) struct Workspace {
    near_of: Option<ObjectIndex>,
    near: Vec<ObjectIndex>,
    stamp: Vec<u32>,
    generation: u32,
}

impl Workspace {
    /// The main's neighbourhood, in a fixed order: what touches it, its chain of supports, what
    /// touches each support. Computed once per main.
    fn near(&mut self, scene: &Scene, main: ObjectIndex) -> &[ObjectIndex] {
        if self.near_of == Some(main) {
            return &self.near;
        }
        if self.stamp.len() != scene.len() {
            self.stamp = vec![0; scene.len()];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
        self.near.clear();
        self.near_of = Some(main);
        let generation = self.generation;
        let stamp = &mut self.stamp;
        let near = &mut self.near;
        let mut add = |o: ObjectIndex| {
            if o != main && stamp[o.get()] != generation {
                stamp[o.get()] = generation;
                near.push(o);
            }
        };
        scene.neighbours(main).iter().copied().for_each(&mut add);
        let mut support = scene.support_of(main);
        let mut chain = Vec::new();
        while let Some(s) = support {
            add(s);
            chain.push(s);
            support = scene.support_of(s);
        }
        for s in chain {
            scene.neighbours(s).iter().copied().for_each(&mut add);
        }
        &self.near
    }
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
enum Candidates<'a> {
    One(ObjectIndex),
    Slice(&'a [ObjectIndex]),
    Near,
}

pub(super) struct Search<'a, 'w> {
    ontology: &'a Ontology,
    scene: &'a Scene,
    action: &'a Action,
    prepared: &'a Prepared,
    steps: &'a [Step],
    /// The query's main, primary and secondary objects.
    given: [Option<ObjectIndex>; 3],
    workspace: &'w mut Workspace,
    binding: Binding,
    best: Option<Best>,
    /// Slots whose object the query fixes: their layer-2 result is the same in every binding.
    fixed: u16,
}

const PERMITTED: u8 = 3;
const UNKNOWN_LAYERS_PASS: u8 = 2;
const UNKNOWN: u8 = 1;
const DENIED: u8 = 0;

impl<'a, 'w> Search<'a, 'w> {
    pub fn new(
        ontology: &'a Ontology,
        scene: &'a Scene,
        action: &'a Action,
        prepared: &'a Prepared,
        steps: &'a [Step],
        given: [Option<ObjectIndex>; 3],
        workspace: &'w mut Workspace,
    ) -> Self {
        Search {
            ontology,
            scene,
            action,
            prepared,
            steps,
            given,
            workspace,
            binding: Binding::new(&prepared.roles, prepared.needs_support),
            best: None,
            fixed: steps
                .iter()
                .filter(|s| matches!(s.source, Source::Given(_)))
                .fold(0, |mask, s| mask | (1 << s.slot)),
        }
    }

    /// Runs the search and returns the verdict's outcome.
    pub fn run(mut self) -> Outcome {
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
        self.step(0, 0);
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

    /// Binds step `depth` and below; true when the search can stop (see [`Search::finish`]).
    fn step(&mut self, depth: usize, progress: u32) -> bool {
        let Some(step) = self.steps.get(depth) else {
            return self.finish(progress);
        };
        let candidates = self.candidates(step.source);
        let count = match &candidates {
            Candidates::One(_) => 1,
            Candidates::Slice(s) => s.len(),
            Candidates::Near => self.workspace.near.len(),
        };
        let mut tried = false;
        for i in 0..count {
            let c = match &candidates {
                Candidates::One(o) => *o,
                Candidates::Slice(s) => s[i],
                Candidates::Near => self.workspace.near[i],
            };
            // The world is what roots stand on, never a role's object.
            if c.is_world() || self.taken(step.slot, c) {
                continue;
            }
            tried = true;
            if self.try_candidate(step, c, depth, progress) {
                return true;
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

    fn near(&mut self) -> Candidates<'a> {
        let main = self.main();
        self.workspace.near(self.scene, main);
        Candidates::Near
    }

    /// Whether `c` is already another role's object (and no `==` lets them share it).
    fn taken(&self, slot: u8, c: ObjectIndex) -> bool {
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

    fn role_ref(&self, slot: Slot) -> crate::ontology::RoleRef {
        let role = self.prepared.roles[usize::from(slot.index)];
        if slot.support {
            crate::ontology::RoleRef::Support(role)
        } else {
            crate::ontology::RoleRef::Role(role)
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
        let class = if self.any_missing() { UNKNOWN } else { DENIED };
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
                doomed = fixed(rule.slot) && self.prepared.needs.iter().all(|n| fixed(n.slot));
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
            unknown = self.any_missing();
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

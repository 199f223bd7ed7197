//! Verdicts as data (which layer, which objects, which relation) and the sentences built from
//! them; JSON through serde.

use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::scene::{ObjectIndex, Scene};
use secc_model::ontology::{
    Action, Cell, Constraint, Ontology, Primitive, PropertyId, Relation, RoleId, RoleRef, Topology,
};

use super::prepare::MAX_BOUND;

/// Which scene object each bound role of an action got (possibly partial, for denials).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    roles: [RoleId; MAX_BOUND],
    objects: [ObjectIndex; MAX_BOUND],
    /// Slots bound so far.
    bound: u16,
    /// Slots whose support the action uses (shown as `support(role)`).
    supports: u16,
    count: u8,
}

impl Binding {
    pub(super) fn new(roles: &[RoleId], supports: u16) -> Binding {
        let mut all = [RoleId(0); MAX_BOUND];
        all[..roles.len()].copy_from_slice(roles);
        Binding {
            roles: all,
            objects: [ObjectIndex(0); MAX_BOUND],
            bound: 0,
            supports,
            count: roles.len() as u8,
        }
    }

    pub(super) fn set(&mut self, slot: u8, object: ObjectIndex) {
        self.objects[usize::from(slot)] = object;
        self.bound |= 1 << slot;
    }

    pub(super) fn unset(&mut self, slot: u8) {
        self.bound &= !(1 << slot);
    }

    pub(super) fn slot(&self, slot: u8) -> Option<ObjectIndex> {
        (self.bound & (1 << slot) != 0).then(|| self.objects[usize::from(slot)])
    }

    /// The bound roles and their objects, in the action's role order.
    pub fn iter(&self) -> impl Iterator<Item = (RoleId, ObjectIndex)> + '_ {
        (0..self.count)
            .filter(|&s| self.bound & (1 << s) != 0)
            .map(|s| (self.roles[usize::from(s)], self.objects[usize::from(s)]))
    }

    /// The object bound to a role.
    pub fn get(&self, role: RoleId) -> Option<ObjectIndex> {
        let slot = self.roles[..usize::from(self.count)]
            .iter()
            .position(|&r| r == role)?;
        self.slot(slot as u8)
    }

    /// The object a role reference names: the role's object, or what it stands on (the world,
    /// [`ObjectIndex::WORLD`], for a root).
    pub fn resolve(&self, scene: &Scene, role: RoleRef) -> Option<ObjectIndex> {
        match role {
            RoleRef::Role(r) => self.get(r),
            RoleRef::Support(r) => self.get(r).and_then(|o| scene.ground(o)),
        }
    }

    /// The bound role references with their objects: each role, then `support(role)` where the
    /// action uses it.
    pub fn refs<'s>(
        &'s self,
        scene: &'s Scene,
    ) -> impl Iterator<Item = (RoleRef, ObjectIndex)> + 's {
        (0..self.count)
            .filter(|&s| self.bound & (1 << s) != 0)
            .flat_map(move |s| {
                let (role, object) = (self.roles[usize::from(s)], self.objects[usize::from(s)]);
                let support = (self.supports & (1 << s) != 0)
                    .then(|| scene.ground(object))
                    .flatten()
                    .map(|o| (RoleRef::Support(role), o));
                std::iter::once((RoleRef::Role(role), object)).chain(support)
            })
    }
}

/// Where a denial comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// No object could be bound to a role (layer 1: the SEC's roles).
    Binding,
    /// Layer 1: the first SEC column, or a `require` constraint.
    Layer1,
    /// Layer 2: the topologies around an object.
    Layer2,
    /// Object knowledge: a needed property the scene says the object lacks.
    Knowledge,
}

impl Stage {
    /// The ontology layer, for binding and layers 1–2; `None` for knowledge.
    pub fn layer(self) -> Option<u8> {
        match self {
            Stage::Binding | Stage::Layer1 => Some(1),
            Stage::Layer2 => Some(2),
            Stage::Knowledge => None,
        }
    }

    /// Its JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Binding => "binding",
            Stage::Layer1 => "layer1",
            Stage::Layer2 => "layer2",
            Stage::Knowledge => "knowledge",
        }
    }
}

/// Why an action cannot be done, as data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Denial {
    /// The main rests on nothing: it stands on the world and is taken for part of it (a table,
    /// the floor), which the robot does not act on.
    NoSupport {
        /// The role.
        role: RoleId,
        /// Its object.
        object: ObjectIndex,
    },
    /// No object near the main can play a role.
    NoCandidate {
        /// The role.
        role: RoleId,
        /// The main object the search started from.
        near: ObjectIndex,
    },
    /// The first cell of a SEC row does not hold.
    Row {
        /// One role of the row.
        a: RoleRef,
        /// The other.
        b: RoleRef,
        /// Their objects.
        objects: [ObjectIndex; 2],
        /// The cell the row starts with (T or N).
        expected: Cell,
        /// The row's line in the ontology source.
        line: u32,
    },
    /// A `require` constraint does not hold.
    Constraint {
        /// The constraint.
        constraint: Constraint,
        /// The objects of its two arguments.
        objects: [ObjectIndex; 2],
    },
    /// A subgraph around an object is not permitted.
    Topology {
        /// The role whose object it is.
        role: RoleRef,
        /// The object.
        object: ObjectIndex,
        /// The case found.
        found: Topology,
        /// The neighbour that makes the subgraph (none for single).
        neighbour: Option<ObjectIndex>,
        /// The object's support.
        support: Option<ObjectIndex>,
        /// Index of the rule in the action's topologies.
        rule: usize,
    },
    /// The scene says the object has a property the action forbids (`forbids liquid(main)`).
    Veto {
        /// The property.
        property: PropertyId,
        /// The role it is forbidden on.
        role: RoleRef,
        /// Its object.
        object: ObjectIndex,
    },
    /// The scene lists the robot's tools, and the kind the action uses is not among them.
    NoTool {
        /// The tool kind.
        tool: secc_model::ontology::ToolId,
    },
    /// The scene lists the object's attributes, and the needed property is not among them.
    Knowledge {
        /// The property.
        property: PropertyId,
        /// The role that needs it.
        role: RoleRef,
        /// Its object.
        object: ObjectIndex,
    },
}

impl Denial {
    /// The stage it belongs to.
    pub fn stage(&self) -> Stage {
        match self {
            Denial::NoSupport { .. } | Denial::NoCandidate { .. } => Stage::Binding,
            Denial::Row { .. } | Denial::Constraint { .. } | Denial::NoTool { .. } => Stage::Layer1,
            Denial::Topology { .. } => Stage::Layer2,
            Denial::Knowledge { .. } | Denial::Veto { .. } => Stage::Knowledge,
        }
    }
}

/// A property an action needs that the scene does not state either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MissingKnowledge {
    /// The property.
    pub property: PropertyId,
    /// The role that needs it.
    pub role: RoleRef,
    /// Its object (which has no `attributes` list).
    pub object: ObjectIndex,
}

/// The result for one action.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every layer passes for this binding.
    Permitted {
        /// The binding.
        binding: Binding,
    },
    /// No binding passes; this one got furthest.
    Denied {
        /// The binding (partial if a role could not be bound).
        binding: Binding,
        /// Why.
        denial: Denial,
    },
    /// The action needs knowledge the scene does not give.
    Unknown {
        /// The binding.
        binding: Binding,
        /// What is missing.
        missing: Vec<MissingKnowledge>,
        /// What layers 1–2 found for this binding: `None` if they pass.
        layers: Option<Denial>,
    },
    /// The search tried [`SEARCH_LIMIT`](super::SEARCH_LIMIT) candidate bindings without
    /// finding a permitted one or running out of candidates: undecided, reported as unknown.
    Undecided {
        /// The best binding found so far.
        binding: Binding,
        /// How many candidates were tried.
        tried: u64,
    },
}

/// The three answers of Table 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum VerdictKind {
    /// ✓: the robot can do it.
    Permitted,
    /// -: it cannot.
    Denied,
    /// n: not decidable without object knowledge.
    Unknown,
}

impl VerdictKind {
    /// Table 2's symbol: `✓`, `-` or `n`.
    pub fn symbol(self) -> char {
        match self {
            VerdictKind::Permitted => '✓',
            VerdictKind::Denied => '-',
            VerdictKind::Unknown => 'n',
        }
    }

    /// Its JSON name.
    pub fn name(self) -> &'static str {
        match self {
            VerdictKind::Permitted => "permitted",
            VerdictKind::Denied => "denied",
            VerdictKind::Unknown => "unknown",
        }
    }
}

/// A primitive of layer 3 with its role bound to an object (none for robot roles).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoundPrimitive {
    /// The primitive as the ontology has it.
    pub primitive: Primitive,
    /// The object its role is bound to; `None` for `move(home)` and roles the robot brings.
    pub object: Option<ObjectIndex>,
}

/// The verdict on one action, with what it needs to explain itself.
#[derive(Clone, Debug)]
pub struct ActionVerdict<'a> {
    ontology: &'a Ontology,
    scene: &'a Scene,
    action: &'a Action,
    outcome: Outcome,
    tried: u64,
}

impl<'a> ActionVerdict<'a> {
    pub(super) fn new(
        ontology: &'a Ontology,
        scene: &'a Scene,
        action: &'a Action,
        outcome: Outcome,
        tried: u64,
    ) -> Self {
        ActionVerdict {
            ontology,
            scene,
            action,
            outcome,
            tried,
        }
    }

    /// How many candidate objects the binding search tried for this verdict: its work. Pruning
    /// and the early stops keep it far below the number of bindings (see `docs/afford.md`); it
    /// is not part of the verdict's text or JSON.
    pub fn bindings_tried(&self) -> u64 {
        self.tried
    }

    /// The action.
    pub fn action(&self) -> &'a Action {
        self.action
    }

    /// The structured result.
    pub fn outcome(&self) -> &Outcome {
        &self.outcome
    }

    /// Permitted, denied or unknown.
    pub fn kind(&self) -> VerdictKind {
        match self.outcome {
            Outcome::Permitted { .. } => VerdictKind::Permitted,
            Outcome::Denied { .. } => VerdictKind::Denied,
            Outcome::Unknown { .. } | Outcome::Undecided { .. } => VerdictKind::Unknown,
        }
    }

    /// Table 2's symbol: `✓`, `-` or `n`.
    pub fn symbol(&self) -> char {
        self.kind().symbol()
    }

    /// The binding the verdict is about.
    pub fn binding(&self) -> &Binding {
        match &self.outcome {
            Outcome::Permitted { binding }
            | Outcome::Denied { binding, .. }
            | Outcome::Unknown { binding, .. }
            | Outcome::Undecided { binding, .. } => binding,
        }
    }

    /// The bound objects by role reference, as the DSL and the scene write them:
    /// `{"main": "apple", "support(main)": "table"}`.
    pub fn bound_ids(&self) -> std::collections::BTreeMap<String, String> {
        self.binding()
            .refs(self.scene)
            .map(|(r, o)| (self.ontology.ref_name(r), self.scene.id(o).to_owned()))
            .collect()
    }

    /// The denial, for denied verdicts.
    pub fn denial(&self) -> Option<&Denial> {
        match &self.outcome {
            Outcome::Denied { denial, .. } => Some(denial),
            _ => None,
        }
    }

    /// Layer 3: the action's primitives with every role bound to an object (permitted only).
    pub fn primitives(&self) -> Option<Vec<BoundPrimitive>> {
        let Outcome::Permitted { binding } = &self.outcome else {
            return None;
        };
        Some(
            self.action
                .primitives
                .iter()
                .map(|&primitive| BoundPrimitive {
                    primitive,
                    object: super::prepare::primitive_ref(&primitive)
                        .and_then(|r| binding.resolve(self.scene, r)),
                })
                .collect(),
        )
    }

    /// The verdict in one sentence, e.g. "cut: denied at layer 2: `apple` (main) touches
    /// `yellow_pedestal`, which shares its support `green_plate` (neighbour); cut permits only
    /// single".
    pub fn reason(&self) -> String {
        let name = &self.action.name;
        match &self.outcome {
            Outcome::Permitted { binding } => {
                let parts: Vec<String> = binding
                    .refs(self.scene)
                    .map(|(r, o)| format!("{} {}", self.ontology.ref_name(r), self.obj(o)))
                    .collect();
                format!(
                    "{name}: permitted with {}{}",
                    parts.join(", "),
                    self.tool_note()
                )
            }
            Outcome::Denied { denial, .. } => match denial.stage().layer() {
                Some(layer) => format!("{name}: denied at layer {layer}: {}", self.detail(denial)),
                None => format!("{name}: denied by knowledge: {}", self.detail(denial)),
            },
            Outcome::Unknown {
                missing, layers, ..
            } => {
                let needs: Vec<String> = missing
                    .iter()
                    .map(|m| {
                        format!(
                            "`{}` on {} ({})",
                            self.ontology.property(m.property).name,
                            self.obj(m.object),
                            self.ontology.ref_name(m.role)
                        )
                    })
                    .collect();
                let found = match layers {
                    None => "layers 1 and 2 pass".to_string(),
                    Some(d) => format!(
                        "besides, layer {} denies: {}",
                        d.stage().layer().unwrap_or(1),
                        self.detail(d)
                    ),
                };
                format!(
                    "{name}: unknown: needs {}, and the scene does not say; {found}",
                    join_and(&needs)
                )
            }
            Outcome::Undecided { tried, .. } => format!(
                "{name}: unknown: the search stopped at its limit after trying {tried} candidate \
                 bindings, without finding one that passes or ruling them all out"
            ),
        }
    }

    fn obj(&self, o: ObjectIndex) -> String {
        format!("`{}`", self.scene.id(o))
    }

    /// For an action that uses a tool: whether the robot's is assumed or listed by the scene.
    fn tool_note(&self) -> String {
        let Some(tool) = self.action.tool else {
            return String::new();
        };
        let name = &self.ontology.tool(tool).name;
        match self.scene.tools() {
            None => format!("; the robot's `{name}` is assumed (the scene lists no `tools`)"),
            Some(_) => format!("; with the robot's `{name}`"),
        }
    }

    fn role(&self, r: RoleRef) -> String {
        self.ontology.ref_name(r)
    }

    fn detail(&self, denial: &Denial) -> String {
        match *denial {
            Denial::NoSupport { role, object } => format!(
                "{} ({}) rests on nothing: it stands on the world and is taken for part of it (a \
                 table, the floor), which the robot does not move",
                self.obj(object),
                self.ontology.role(role).name,
            ),
            Denial::Veto {
                property,
                role,
                object,
            } => format!(
                "{} ({}) is `{}`, which {} rules out",
                self.obj(object),
                self.role(role),
                self.ontology.property(property).name,
                self.action.name
            ),
            Denial::NoTool { tool } => {
                let have: Vec<String> = self
                    .scene
                    .tools()
                    .unwrap_or_default()
                    .iter()
                    .map(|t| format!("`{}`", t.name))
                    .collect();
                format!(
                    "{} uses a tool the robot does not have: `{}` (the scene's `tools`: {})",
                    self.action.name,
                    self.ontology.tool(tool).name,
                    if have.is_empty() {
                        "none".to_string()
                    } else {
                        have.join(", ")
                    }
                )
            }
            Denial::NoCandidate { role, near } => format!(
                "no object near {} can be the {}",
                self.obj(near),
                self.ontology.role(role).name
            ),
            Denial::Row {
                a,
                b,
                objects,
                expected,
                line,
            } => {
                let relation = if expected == Cell::T {
                    "does not touch"
                } else {
                    "touches"
                };
                format!(
                    "{} ({}) {relation} {} ({}), but the SEC row {}–{} (line {line}) starts with {expected}",
                    self.obj(objects[0]),
                    self.role(a),
                    self.obj(objects[1]),
                    self.role(b),
                    self.role(a),
                    self.role(b)
                )
            }
            Denial::Constraint {
                constraint,
                objects,
            } => self.constraint_detail(constraint, objects),
            Denial::Topology {
                role,
                object,
                found,
                neighbour,
                support,
                rule,
            } => {
                let subject = format!("{} ({})", self.obj(object), self.role(role));
                let case = match (found, neighbour, support) {
                    (Topology::Single, _, Some(s)) => {
                        format!("{subject} touches only its support {}", self.obj(s))
                    }
                    (Topology::Single, _, None) => format!("{subject} touches nothing"),
                    (Topology::Neighbour, Some(n), Some(s)) => {
                        format!(
                            "{subject} touches {}, which shares its support {}",
                            self.obj(n),
                            self.obj(s)
                        )
                    }
                    (Topology::Tower, Some(n), Some(s)) => {
                        format!(
                            "{subject} touches {}, which does not touch its support {}",
                            self.obj(n),
                            self.obj(s)
                        )
                    }
                    (_, Some(n), _) => {
                        format!("{subject} touches {} and rests on nothing", self.obj(n))
                    }
                    (_, None, _) => subject,
                };
                let permitted: Vec<String> = self.action.topologies[rule]
                    .permitted
                    .iter()
                    .map(|t| t.keyword().to_string())
                    .collect();
                let permitted = if permitted.is_empty() {
                    "no topology".to_string()
                } else {
                    format!("only {}", join_and(&permitted))
                };
                format!(
                    "{case} ({found}); {} permits {permitted} for {}",
                    self.action.name,
                    self.role(role)
                )
            }
            Denial::Knowledge {
                property,
                role,
                object,
            } => format!(
                "needs `{}` on {} ({}), and the scene lists {} without it",
                self.ontology.property(property).name,
                self.obj(object),
                self.role(role),
                self.obj(object)
            ),
        }
    }

    fn constraint_detail(&self, c: Constraint, objects: [ObjectIndex; 2]) -> String {
        let (a, b) = (
            format!("{} ({})", self.obj(objects[0]), self.role(c.a)),
            format!("{} ({})", self.obj(objects[1]), self.role(c.b)),
        );
        let rule = self.ontology.constraint_text(&c);
        let found = match (c.relation, c.holds) {
            (Relation::Touching, true) => format!("{a} does not touch {b}"),
            (Relation::Touching, false) => format!("{a} touches {b}"),
            (Relation::Same, true) => format!("{a} is not {b}"),
            (Relation::Same, false) => format!(
                "{} is both {} and {}",
                self.obj(objects[0]),
                self.role(c.a),
                self.role(c.b)
            ),
            (Relation::SameSupport, true) => {
                let rests = |o: ObjectIndex| match self.scene.support_of(o) {
                    Some(s) => format!("rests on {}", self.obj(s)),
                    None => "rests on nothing".to_string(),
                };
                format!("{a} {} and {b} {}", rests(objects[0]), rests(objects[1]))
            }
            (Relation::SameSupport, false) => {
                let on = self
                    .scene
                    .support_of(objects[0])
                    .map(|s| self.obj(s))
                    .unwrap_or_default();
                format!("{a} and {b} both rest on {on}")
            }
        };
        format!("{found}; {} requires {rule}", self.action.name)
    }
}

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// The answers for one query: the JSON document `secc afford --json` prints.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AffordReport<'a> {
    /// The scene's name.
    pub scene: &'a str,
    /// The main object's id.
    pub main: &'a str,
    /// The primary object's id, if the query gives one.
    pub primary: Option<&'a str>,
    /// The secondary object's id, if the query gives one.
    pub secondary: Option<&'a str>,
    /// One verdict per action, in ontology order.
    pub verdicts: Vec<ActionVerdict<'a>>,
}

/// How much a verdict's JSON says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// What a program acts on: `action`, `verdict`, `layer` and `stage`, `binding`, and the
    /// structured `denial` or `missing` (about 230 bytes a verdict instead of 790).
    Compact,
    /// Also the display `name`, the English `reason` and a permitted verdict's bound
    /// `primitives` (the plain `Serialize` of a verdict).
    Full,
}

/// A verdict serialised with a [`Detail`].
pub struct VerdictJson<'v, 'a>(pub &'v ActionVerdict<'a>, pub Detail);

/// A report serialised with a [`Detail`], and the scene's `up` when it came from a cloud.
pub struct ReportJson<'r, 'a> {
    /// The report.
    pub report: &'r AffordReport<'a>,
    /// How much each verdict says.
    pub detail: Detail,
    /// Written as `"up": [x, y, z]` after `secondary` when given.
    pub up: Option<[f64; 3]>,
}

impl Serialize for ReportJson<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = self.report;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("scene", r.scene)?;
        map.serialize_entry("main", r.main)?;
        map.serialize_entry("primary", &r.primary)?;
        map.serialize_entry("secondary", &r.secondary)?;
        if let Some(up) = &self.up {
            map.serialize_entry("up", up)?;
        }
        let verdicts: Vec<VerdictJson<'_, '_>> = r
            .verdicts
            .iter()
            .map(|v| VerdictJson(v, self.detail))
            .collect();
        map.serialize_entry("verdicts", &verdicts)?;
        map.end()
    }
}

impl Serialize for ActionVerdict<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        VerdictJson(self, Detail::Full).serialize(serializer)
    }
}

impl Serialize for VerdictJson<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (v, full) = (self.0, self.1 == Detail::Full);
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("action", v.action.ident.as_ref())?;
        if full {
            map.serialize_entry("name", v.action.name.as_ref())?;
        }
        map.serialize_entry("verdict", v.kind().name())?;
        match &v.outcome {
            Outcome::Permitted { .. } => {}
            Outcome::Denied { denial, .. } => {
                map.serialize_entry("layer", &denial.stage().layer())?;
                map.serialize_entry("stage", denial.stage().name())?;
            }
            Outcome::Unknown { .. } => {}
            Outcome::Undecided { tried, .. } => map.serialize_entry("search_limit", tried)?,
        }
        if full {
            map.serialize_entry("reason", &v.reason())?;
        }
        map.serialize_entry("binding", &BindingView(v))?;
        match &v.outcome {
            Outcome::Permitted { .. } if !full => {}
            Outcome::Permitted { .. } => {
                let primitives: Vec<PrimitiveView<'_, '_>> = v
                    .primitives()
                    .unwrap_or_default()
                    .into_iter()
                    .map(|p| PrimitiveView(v, p))
                    .collect();
                map.serialize_entry("primitives", &primitives)?;
            }
            Outcome::Denied { denial, .. } => {
                map.serialize_entry("denial", &DenialView(v, denial))?
            }
            Outcome::Unknown {
                missing, layers, ..
            } => {
                let missing: Vec<MissingView<'_, '_>> =
                    missing.iter().map(|m| MissingView(v, *m)).collect();
                map.serialize_entry("missing", &missing)?;
                map.serialize_entry("layers", &layers.as_ref().map(|d| DenialView(v, d)))?;
            }
            Outcome::Undecided { .. } => {}
        }
        map.end()
    }
}

/// A role reference as the DSL writes it (`main`, `support(main)`), serialised without
/// building a string: there are tens of them a verdict.
struct RefName<'o>(&'o Ontology, RoleRef);

impl Serialize for RefName<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let name = self.0.role(self.1.base()).name.as_ref();
        match self.1 {
            RoleRef::Role(_) => serializer.serialize_str(name),
            RoleRef::Support(_) => {
                // Short names fit on the stack; longer ones are rare.
                let mut buf = [0u8; 64];
                let text = format_support(&mut buf, name);
                match text {
                    Some(t) => serializer.serialize_str(t),
                    None => serializer.serialize_str(&format!("support({name})")),
                }
            }
        }
    }
}

/// `support(name)` written into `buf`, if it fits.
fn format_support<'b>(buf: &'b mut [u8; 64], name: &str) -> Option<&'b str> {
    let len = name.len() + "support()".len();
    let out = buf.get_mut(..len)?;
    out[..8].copy_from_slice(b"support(");
    out[8..len - 1].copy_from_slice(name.as_bytes());
    out[len - 1] = b')';
    std::str::from_utf8(out).ok()
}

/// `{"main": "apple", "support(main)": "green_plate", ...}` in role order.
struct BindingView<'v, 'a>(&'v ActionVerdict<'a>);

impl Serialize for BindingView<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        let mut map = serializer.serialize_map(None)?;
        for (r, o) in v.binding().refs(v.scene) {
            map.serialize_entry(&RefName(v.ontology, r), v.scene.id(o))?;
        }
        map.end()
    }
}

struct PrimitiveView<'v, 'a>(&'v ActionVerdict<'a>, BoundPrimitive);

impl Serialize for PrimitiveView<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (v, p) = (self.0, self.1);
        let mut map = serializer.serialize_map(None)?;
        let (op, role, transform) = match p.primitive {
            Primitive::Move { object, transform } => {
                ("move", Some(object), Some(transform.keyword()))
            }
            Primitive::Home => ("home", None, None),
            Primitive::Grasp(r) => ("grasp", Some(r), None),
            Primitive::Release(r) => ("release", Some(r), None),
        };
        map.serialize_entry("op", op)?;
        if let Some(role) = role {
            map.serialize_entry("role", &RefName(v.ontology, role))?;
            map.serialize_entry("object", &p.object.map(|o| v.scene.id(o)))?;
        }
        if let Some(transform) = transform {
            map.serialize_entry("transform", transform)?;
        }
        map.end()
    }
}

struct MissingView<'v, 'a>(&'v ActionVerdict<'a>, MissingKnowledge);

impl Serialize for MissingView<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (v, m) = (self.0, self.1);
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("property", v.ontology.property(m.property).name.as_ref())?;
        map.serialize_entry("role", &RefName(v.ontology, m.role))?;
        map.serialize_entry("object", v.scene.id(m.object))?;
        map.end()
    }
}

/// A denial as JSON: `{"kind": "topology", ...}`; see `docs/afford.md`.
struct DenialView<'v, 'a>(&'v ActionVerdict<'a>, &'v Denial);

impl Serialize for DenialView<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        let id = |o: ObjectIndex| v.scene.id(o);
        let mut map = serializer.serialize_map(None)?;
        match *self.1 {
            Denial::NoSupport { role, object } => {
                map.serialize_entry("kind", "no_support")?;
                map.serialize_entry("role", v.ontology.role(role).name.as_ref())?;
                map.serialize_entry("object", id(object))?;
            }
            Denial::NoCandidate { role, near } => {
                map.serialize_entry("kind", "no_candidate")?;
                map.serialize_entry("role", v.ontology.role(role).name.as_ref())?;
                map.serialize_entry("near", id(near))?;
            }
            Denial::Row {
                a,
                b,
                objects,
                expected,
                line,
            } => {
                map.serialize_entry("kind", "row")?;
                map.serialize_entry("roles", &[v.role(a), v.role(b)])?;
                map.serialize_entry("objects", &[id(objects[0]), id(objects[1])])?;
                map.serialize_entry("expected", &expected.symbol())?;
                map.serialize_entry("line", &line)?;
            }
            Denial::Constraint {
                constraint,
                objects,
            } => {
                map.serialize_entry("kind", "constraint")?;
                map.serialize_entry("constraint", &v.ontology.constraint_text(&constraint))?;
                map.serialize_entry("roles", &[v.role(constraint.a), v.role(constraint.b)])?;
                map.serialize_entry("objects", &[id(objects[0]), id(objects[1])])?;
                map.serialize_entry("line", &constraint.line)?;
            }
            Denial::Topology {
                role,
                object,
                found,
                neighbour,
                support,
                rule,
            } => {
                let rule = &v.action.topologies[rule];
                let permitted: Vec<&str> = rule.permitted.iter().map(|t| t.keyword()).collect();
                map.serialize_entry("kind", "topology")?;
                map.serialize_entry("role", &v.role(role))?;
                map.serialize_entry("object", id(object))?;
                map.serialize_entry("found", found.keyword())?;
                map.serialize_entry("neighbour", &neighbour.map(id))?;
                map.serialize_entry("support", &support.map(id))?;
                map.serialize_entry("permitted", &permitted)?;
                map.serialize_entry("line", &rule.line)?;
            }
            Denial::Knowledge {
                property,
                role,
                object,
            } => {
                map.serialize_entry("kind", "knowledge")?;
                map.serialize_entry("property", v.ontology.property(property).name.as_ref())?;
                map.serialize_entry("role", &v.role(role))?;
                map.serialize_entry("object", id(object))?;
            }
            Denial::Veto {
                property,
                role,
                object,
            } => {
                map.serialize_entry("kind", "veto")?;
                map.serialize_entry("property", v.ontology.property(property).name.as_ref())?;
                map.serialize_entry("role", &v.role(role))?;
                map.serialize_entry("object", id(object))?;
            }
            Denial::NoTool { tool } => {
                map.serialize_entry("kind", "no_tool")?;
                map.serialize_entry("tool", v.ontology.tool(tool).name.as_ref())?;
            }
        }
        map.end()
    }
}

//! Verification by simulated execution: replay a plan on the scene's bodies, record the touching
//! relations of the bound objects and the hand, and compare the SEC they make with the
//! ontology's.

use std::fmt::Write as _;

use nalgebra::{Isometry3, Translation3, Unit};

use super::PlanError;
use super::model::{Plan, Step};
use super::world::{
    Hand, PUSH_BITE, Placed, World, aabb, distance, interpolate, penetration, set_down, settle,
};
use crate::scene::{ObjectIndex, Scene};
use secc_model::ontology::{Action, Cell, Ontology, RoleRef, Transform};

/// How close two shapes must be to touch in the simulation (default 2 mm), and the sampling step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifyOptions {
    /// Touching distance, metres (default 0.002).
    pub tolerance: f64,
    /// Longest straight step between two samples, metres (default 0.01).
    pub step: f64,
    /// Depth, metres, past which the hand or what it moves hits an object the action has no
    /// role for (default 0.001, the planner's [`PlanOptions::penetration`](super::PlanOptions)).
    /// Coming within `tolerance` of such an object is not a hit: a lifted apple may pass a jar
    /// 5 mm away.
    pub penetration: f64,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            tolerance: 0.002,
            step: 0.01,
            penetration: 0.001,
        }
    }
}

impl VerifyOptions {
    /// The replay of a plan made with `options` on `scene`: objects touch within the scene's
    /// tolerance (the one its touch graph was derived with), and the hand may go as deep into
    /// an object as the planner allowed.
    pub fn for_plan(scene: &Scene, options: &super::PlanOptions) -> VerifyOptions {
        VerifyOptions {
            tolerance: scene.tolerance(),
            penetration: options.penetration,
            ..VerifyOptions::default()
        }
    }
}

/// How the observed SEC compares with the ontology's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Agreement {
    /// Keyframe for keyframe the same.
    Exact,
    /// Every row changes the same way, and changes the ontology orders happen in that order, but
    /// changes the ontology puts in one keyframe were observed one after the other.
    Refined,
    /// A row changes differently, or changes happen in another order.
    Differs,
}

impl Agreement {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Agreement::Exact => "matches",
            Agreement::Refined => "matches (simultaneous changes observed one after another)",
            Agreement::Differs => "differs",
        }
    }
}

/// One SEC row the simulation observes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObservedRow {
    /// The role pair as the ontology writes it: `hand main`.
    pub roles: String,
    /// The two things observed: `hand apple`.
    pub objects: String,
}

/// The result of replaying a plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Verification {
    /// The action's display name.
    pub action: String,
    /// The rows compared, in the ontology's order.
    pub rows: Vec<ObservedRow>,
    /// The ontology's SEC over those rows, equal consecutive columns collapsed.
    pub expected: Vec<Vec<Cell>>,
    /// The SEC observed, equal consecutive columns collapsed.
    pub observed: Vec<Vec<Cell>>,
    /// Rows the simulation cannot observe (between robot roles other than the hand), with why.
    pub skipped: Vec<String>,
    /// What went wrong while replaying (a grasp with the hand away from the object).
    pub problems: Vec<String>,
    /// The comparison.
    pub agreement: Agreement,
}

impl Verification {
    /// Whether the plan does what the ontology says: the SECs agree and nothing went wrong.
    pub fn passed(&self) -> bool {
        self.agreement != Agreement::Differs && self.problems.is_empty()
    }

    /// Both SECs side by side, differing observed cells marked `*`.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let verdict = if self.passed() { "passed" } else { "FAILED" };
        let _ = writeln!(out, "verification of `{}`: {verdict}", self.action);
        let _ = writeln!(out, "SEC: {}", self.agreement.name());
        let label_width = self
            .rows
            .iter()
            .map(|r| r.roles.chars().count() + r.objects.chars().count() + 3)
            .max()
            .unwrap_or(0)
            .max(3);
        let width = |cols: usize| (cols * 3).max(8);
        let exp_cols = self.expected.first().map_or(0, Vec::len);
        let obs_cols = self.observed.first().map_or(0, Vec::len);
        let _ = writeln!(
            out,
            "{:label_width$}  {:<ew$}  observed",
            "row",
            "expected",
            ew = width(exp_cols)
        );
        for (i, row) in self.rows.iter().enumerate() {
            let label = format!("{} ({})", row.roles, row.objects);
            let expected: String = self.expected[i].iter().map(|c| format!("{c}  ")).collect();
            let observed: String = self.observed[i]
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    // Cells are compared one to one only when the SECs disagree.
                    let same = self.agreement != Agreement::Differs
                        || self.expected[i]
                            .get(k)
                            .is_some_and(|e| *e == Cell::A || e == c);
                    format!("{c}{} ", if same { ' ' } else { '*' })
                })
                .collect();
            let _ = writeln!(
                out,
                "{label:label_width$}  {:<ew$}  {}",
                expected,
                observed.trim_end(),
                ew = width(exp_cols)
            );
        }
        if exp_cols != obs_cols {
            let _ = writeln!(out, "expected {exp_cols} keyframes, observed {obs_cols}");
        }
        if self.agreement == Agreement::Differs {
            let _ = writeln!(out, "* observed cell differs from the expected one");
        }
        for s in &self.skipped {
            let _ = writeln!(out, "not observed: {s}");
        }
        for p in &self.problems {
            let _ = writeln!(out, "problem: {p}");
        }
        out
    }
}

impl Verification {
    /// What a script should read first: the first problem of the replay, else the first row
    /// whose observed changes differ from the expected ones; `None` when it passed.
    pub fn first_problem(&self) -> Option<String> {
        if let Some(p) = self.problems.first() {
            return Some(p.clone());
        }
        if self.agreement != Agreement::Differs {
            return None;
        }
        let cells = |row: &[Cell]| {
            row.iter()
                .map(Cell::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        };
        let differing = self
            .rows
            .iter()
            .zip(self.expected.iter().zip(&self.observed))
            .find(|(_, (e, o))| e != o);
        Some(match differing {
            Some((row, (e, o))) => format!(
                "row `{} ({})`: expected {}, observed {}",
                row.roles,
                row.objects,
                cells(e),
                cells(o)
            ),
            None => "the rows change in another order than the action's SEC".to_string(),
        })
    }

    /// The verification as JSON: `passed`, `agreement` (`exact`, `refined`, `differs`), every
    /// row with its expected and observed cells, what was not observed, the problems, and the
    /// first problem (`null` when it passed).
    pub fn to_json_value(&self) -> serde_json::Value {
        let cells = |row: &[Cell]| row.iter().map(Cell::to_string).collect::<Vec<_>>();
        let rows: Vec<serde_json::Value> = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                serde_json::json!({
                    "roles": r.roles,
                    "objects": r.objects,
                    "expected": cells(&self.expected[i]),
                    "observed": cells(&self.observed[i]),
                })
            })
            .collect();
        let agreement = match self.agreement {
            Agreement::Exact => "exact",
            Agreement::Refined => "refined",
            Agreement::Differs => "differs",
        };
        serde_json::json!({
            "passed": self.passed(),
            "agreement": agreement,
            "rows": rows,
            "not_observed": self.skipped,
            "problems": self.problems,
            "first_problem": self.first_problem(),
        })
    }
}

/// One end of an observed row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum End {
    Hand,
    Object(ObjectIndex),
    /// What roots stand on: touched by whatever lies at the floor, the lowest point of the scene.
    World,
}

/// One change of an observed SEC row during the replay, and where the TCP was when the
/// simulation first saw it (for `secc report`, which draws it on the path).
#[derive(Clone, Debug, PartialEq)]
pub struct SecChange {
    /// The row, an index into [`Verification::rows`].
    pub row: usize,
    /// The cell before the change.
    pub from: Cell,
    /// The cell after it.
    pub to: Cell,
    /// The TCP position (metres, the plan's base frame) at the first sample showing it.
    pub at: [f64; 3],
}

/// Replays `plan` on `world` and compares the SEC it makes with `action`'s.
pub fn verify_in(
    world: &World,
    scene: &Scene,
    ontology: &Ontology,
    action: &Action,
    plan: &Plan,
    options: &VerifyOptions,
) -> Result<Verification, PlanError> {
    verify_traced(world, scene, ontology, action, plan, options).map(|(v, _)| v)
}

/// [`verify_in`], and every change of an observed row in replay order with where it happened.
pub fn verify_traced(
    world: &World,
    scene: &Scene,
    ontology: &Ontology,
    action: &Action,
    plan: &Plan,
    options: &VerifyOptions,
) -> Result<(Verification, Vec<SecChange>), PlanError> {
    let world_id = scene.id(ObjectIndex::WORLD);
    if let Some(b) = plan
        .binding
        .iter()
        .find(|b| scene.index(&b.object).is_none() && b.object != world_id)
    {
        return Err(PlanError::UnknownObject {
            role: b.role.clone(),
            object: b.object.clone(),
        });
    }
    let object_of = |role: &str| plan.object(role).and_then(|id| scene.index(id));
    let end = |r: RoleRef| -> Result<End, String> {
        let name = ontology.ref_name(r);
        let role = ontology.role(r.base());
        if role.robot {
            return if role.name == "hand" && matches!(r, RoleRef::Role(_)) {
                Ok(End::Hand)
            } else {
                Err(format!("`{}` is brought by the robot", role.name))
            };
        }
        if let Some(o) = object_of(&name) {
            return Ok(End::Object(o));
        }
        if plan.object(&name) == Some(world_id) {
            return Ok(End::World);
        }
        let base = object_of(&ontology.ref_name(RoleRef::Role(r.base())));
        match (r, base) {
            (RoleRef::Support(_), Some(o)) => Ok(match scene.ground(o) {
                Some(g) if !g.is_world() => End::Object(g),
                _ => End::World,
            }),
            _ => Err(format!("`{name}` is not bound")),
        }
    };
    let mut rows = Vec::new();
    let mut ends = Vec::new();
    let mut expected_rows = Vec::new();
    let mut skipped = Vec::new();
    for row in action.sec.rows.iter() {
        let roles = format!("{} {}", ontology.ref_name(row.a), ontology.ref_name(row.b));
        match (end(row.a), end(row.b)) {
            (Ok(a), Ok(b)) => {
                let name = |e: End| match e {
                    End::Hand => "hand".to_string(),
                    End::Object(o) => scene.id(o).to_string(),
                    End::World => world_id.to_string(),
                };
                for e in [a, b] {
                    if let End::Object(o) = e {
                        world.require(o, &roles)?;
                    }
                }
                rows.push(ObservedRow {
                    roles,
                    objects: format!("{} {}", name(a), name(b)),
                });
                ends.push((a, b));
                expected_rows.push(row.cells.to_vec());
            }
            (Err(why), _) | (_, Err(why)) => skipped.push(format!("{roles}: {why}")),
        }
    }
    let mut sim = Sim::new(world.clone(), plan, options, &ends)?;
    sim.bound = plan
        .binding
        .iter()
        .filter_map(|b| scene.index(&b.object))
        .collect();
    let mut problems = Vec::new();
    sim.record()?;
    for step in &plan.steps {
        sim.step(step, plan, scene, &mut problems)?;
    }
    let observed = transpose(&collapse(&sim.columns));
    let expected = transpose(&collapse(&transpose(&expected_rows)));
    let agreement = compare(&expected, &observed);
    let verification = Verification {
        action: action.name.to_string(),
        rows,
        expected,
        observed,
        skipped,
        problems,
        agreement,
    };
    Ok((verification, sim.changes()))
}

fn transpose(m: &[Vec<Cell>]) -> Vec<Vec<Cell>> {
    let n = m.first().map_or(0, Vec::len);
    (0..n).map(|j| m.iter().map(|r| r[j]).collect()).collect()
}

/// Drops every column equal to the one before it.
fn collapse(columns: &[Vec<Cell>]) -> Vec<Vec<Cell>> {
    let mut out: Vec<Vec<Cell>> = Vec::new();
    for c in columns {
        if out.last() != Some(c) {
            out.push(c.clone());
        }
    }
    out
}

/// The changes of one row: (keyframe, new value), `A` cells skipped.
fn changes(row: &[Cell]) -> (Option<Cell>, Vec<(usize, Cell)>) {
    let mut last = None;
    let mut out = Vec::new();
    for (k, &c) in row.iter().enumerate() {
        if c == Cell::A {
            continue;
        }
        match last {
            None => last = Some(c),
            Some(l) if l != c => {
                out.push((k, c));
                last = Some(c);
            }
            _ => {}
        }
    }
    (row.iter().copied().find(|&c| c != Cell::A), out)
}

/// Every cell of `columns` (one a recorded sample) that differs from the sample before it, with
/// `positions` of the first sample that shows the new value (not the last that showed the old).
fn changes_between(columns: &[Vec<Cell>], positions: &[[f64; 3]]) -> Vec<SecChange> {
    let mut out = Vec::new();
    for (k, pair) in columns.windows(2).enumerate() {
        let at = positions.get(k + 1).copied().unwrap_or_default();
        for (row, (&from, &to)) in pair[0].iter().zip(&pair[1]).enumerate() {
            if from != to {
                out.push(SecChange { row, from, to, at });
            }
        }
    }
    out
}

/// Compares SECs given as rows of collapsed columns. `A` (absent) cells of the expected SEC are
/// not observable and match anything.
fn compare(expected: &[Vec<Cell>], observed: &[Vec<Cell>]) -> Agreement {
    let same_shape = expected.len() == observed.len()
        && expected
            .iter()
            .zip(observed)
            .all(|(e, o)| e.len() == o.len());
    if same_shape
        && expected
            .iter()
            .zip(observed)
            .all(|(e, o)| e.iter().zip(o).all(|(a, b)| *a == Cell::A || a == b))
    {
        return Agreement::Exact;
    }
    if expected.len() != observed.len() {
        return Agreement::Differs;
    }
    // Every row changes through the same values ...
    let mut events = Vec::new();
    for (e, o) in expected.iter().zip(observed) {
        let (e_start, e_changes) = changes(e);
        if e_start.is_none() {
            // Absent throughout: as in the exact comparison, any observed row matches.
            continue;
        }
        let (o_start, o_changes) = changes(o);
        let values = |c: &[(usize, Cell)]| c.iter().map(|x| x.1).collect::<Vec<_>>();
        if e_start != o_start || values(&e_changes) != values(&o_changes) {
            return Agreement::Differs;
        }
        events.extend(e_changes.iter().zip(&o_changes).map(|(a, b)| (a.0, b.0)));
    }
    // ... and changes the ontology orders happen in that order.
    for &(e1, o1) in &events {
        for &(e2, o2) in &events {
            if e1 < e2 && o1 >= o2 {
                return Agreement::Differs;
            }
        }
    }
    Agreement::Refined
}

/// The replay's state.
struct Sim<'a> {
    world: World,
    hand: Hand,
    base_inv: Isometry3<f64>,
    tcp: Isometry3<f64>,
    held: Option<(ObjectIndex, Isometry3<f64>)>,
    /// What rests on the held object, carried with it until it tilts past 45°.
    riders: Vec<(ObjectIndex, Isometry3<f64>)>,
    /// The TCP orientation at the grasp.
    grasped: Option<nalgebra::UnitQuaternion<f64>>,
    /// The objects the plan's binding names (roles and supports): contacts with them are the
    /// SEC's business; contacts of the hand or of what it moves with any other are problems.
    bound: Vec<ObjectIndex>,
    /// Unexpected contacts found so far, (mover, object), each reported once.
    bumped: Vec<(Option<ObjectIndex>, ObjectIndex)>,
    ends: &'a [(End, End)],
    options: &'a VerifyOptions,
    floor: f64,
    columns: Vec<Vec<Cell>>,
    /// The TCP position (base frame) at each recorded column.
    positions: Vec<[f64; 3]>,
}

impl<'a> Sim<'a> {
    fn new(
        world: World,
        plan: &Plan,
        options: &'a VerifyOptions,
        ends: &'a [(End, End)],
    ) -> Result<Sim<'a>, PlanError> {
        let base_inv = plan.base.to_isometry().inverse();
        let tcp = plan
            .start()
            .map_or(Isometry3::identity(), |p| base_inv * p.to_isometry());
        let floor = world.floor();
        Ok(Sim {
            hand: Hand::new(&nalgebra::Vector3::from(plan.hand)),
            world,
            base_inv,
            tcp,
            held: None,
            riders: Vec::new(),
            grasped: None,
            bound: Vec::new(),
            bumped: Vec::new(),
            ends,
            options,
            floor,
            columns: Vec::new(),
            positions: Vec::new(),
        })
    }

    /// Every cell that differs from the column before it, with the TCP position where it did.
    fn changes(&self) -> Vec<SecChange> {
        changes_between(&self.columns, &self.positions)
    }

    fn placed(&self, e: End) -> Option<Placed<'_>> {
        match e {
            End::Hand => Some(Placed {
                shape: self.hand.shape.as_ref(),
                pose: self.hand.pose(&self.tcp),
                name: "hand",
            }),
            End::Object(o) => self.world.body(o).map(|b| Placed {
                shape: b.shape.as_ref(),
                pose: b.pose,
                name: self.world.id(o),
            }),
            End::World => None,
        }
    }

    fn touching(&self, a: End, b: End) -> Result<bool, PlanError> {
        // The world is the floor: an end touches it when its lowest point is there.
        let on_floor = |e: End| {
            let lowest = match e {
                End::Object(o) => self.world.body(o).map(|b| aabb(&b.shape, &b.pose).0.z),
                End::Hand => Some(aabb(&self.hand.shape, &self.hand.pose(&self.tcp)).0.z),
                End::World => None,
            };
            lowest.is_some_and(|z| z <= self.floor + self.options.tolerance)
        };
        match (a, b) {
            // The world is not on the floor it is (`on_floor(World)` is false).
            (End::World, e) | (e, End::World) => return Ok(on_floor(e)),
            _ => {}
        }
        match (self.placed(a), self.placed(b)) {
            (Some(a), Some(b)) => Ok(distance(&a, &b)? <= self.options.tolerance),
            _ => Ok(false),
        }
    }

    /// Whether the hand, moving towards the step's first pose, meets `o` with its face against a
    /// side: advanced a little further with `o` held still it goes into it, where a hand sliding
    /// over `o`'s top (a push grazing a flat knife) does not.
    fn face_against(&self, step: &Step, o: ObjectIndex) -> Result<bool, PlanError> {
        let Some(first) = step.poses().first() else {
            return Ok(false);
        };
        let d =
            (self.base_inv * first.to_isometry()).translation.vector - self.tcp.translation.vector;
        let Some(d) = Unit::try_new(d, 1e-9) else {
            // A push that does not move: nothing to graze; the SEC says whether it is enough.
            return Ok(true);
        };
        let advance = self.options.tolerance + PUSH_BITE;
        let ahead = Translation3::from(d.into_inner() * advance) * self.tcp;
        let hand = Placed {
            shape: self.hand.shape.as_ref(),
            pose: self.hand.pose(&ahead),
            name: "hand",
        };
        match self.placed(End::Object(o)) {
            Some(b) => Ok(penetration(&hand, &b)? >= PUSH_BITE / 2.0),
            None => Ok(false),
        }
    }

    /// Whether `end` is deeper than the allowed penetration in object `o`.
    fn hits(&self, end: End, o: ObjectIndex) -> Result<bool, PlanError> {
        match (self.placed(end), self.placed(End::Object(o))) {
            (Some(a), Some(b)) => Ok(penetration(&a, &b)? > self.options.penetration),
            _ => Ok(false),
        }
    }

    /// Reports the hand, or an object it moves, touching an object the action has no role for
    /// (a pole between home and the main, a cup beside the path), once per pair.
    fn bumps(
        &mut self,
        step: &Step,
        carried: &[(ObjectIndex, Isometry3<f64>)],
        scene: &Scene,
        problems: &mut Vec<String>,
    ) -> Result<(), PlanError> {
        let movers: Vec<(Option<ObjectIndex>, End)> = std::iter::once((None, End::Hand))
            .chain(carried.iter().map(|&(o, _)| (Some(o), End::Object(o))))
            .collect();
        let others: Vec<ObjectIndex> = self
            .world
            .objects()
            .filter(|o| !self.bound.contains(o) && !carried.iter().any(|c| c.0 == *o))
            .collect();
        for (who, end) in movers {
            for &o in &others {
                if self.bumped.contains(&(who, o)) || !self.hits(end, o)? {
                    continue;
                }
                self.bumped.push((who, o));
                let mover = match who {
                    None => "the hand".to_string(),
                    Some(m) => format!("`{}`, which the hand moves,", scene.id(m)),
                };
                problems.push(format!(
                    "{}: {mover} runs into `{}`, which the action has no role for",
                    step.describe(),
                    scene.id(o)
                ));
            }
        }
        Ok(())
    }

    fn record(&mut self) -> Result<(), PlanError> {
        let column = self
            .ends
            .iter()
            .map(|&(a, b)| {
                Ok(if self.touching(a, b)? {
                    Cell::T
                } else {
                    Cell::N
                })
            })
            .collect::<Result<Vec<_>, PlanError>>()?;
        self.columns.push(column);
        let at = (self.base_inv.inverse() * self.tcp).translation.vector;
        self.positions.push([at.x, at.y, at.z]);
        Ok(())
    }

    fn step(
        &mut self,
        step: &Step,
        plan: &Plan,
        scene: &Scene,
        problems: &mut Vec<String>,
    ) -> Result<(), PlanError> {
        let object = |role: &str| plan.object(role).and_then(|id| scene.index(id));
        match step {
            Step::Move { .. } | Step::Home { .. } => {
                // The hand pushes the main when a push starts with the hand touching it.
                let push = matches!(
                    step,
                    Step::Move {
                        transform: Transform::Push | Transform::PushAway | Transform::PushTo,
                        ..
                    }
                );
                let pushing = match object("main") {
                    Some(m) if push && self.held.is_none() => {
                        if !self.touching(End::Hand, End::Object(m))? {
                            None
                        } else if self.face_against(step, m)? {
                            Some(m)
                        } else {
                            problems.push(format!(
                                "{}: the hand only grazes `{}`: its face is not against a side, \
                                 so the motion does not push it",
                                step.describe(),
                                scene.id(m)
                            ));
                            None
                        }
                    }
                    _ => None,
                };
                let mut carried: Vec<(ObjectIndex, Isometry3<f64>)> = match (self.held, pushing) {
                    (Some(h), _) => std::iter::once(h)
                        .chain(self.riders.iter().copied())
                        .collect(),
                    (None, Some(m)) => self
                        .world
                        .body(m)
                        .map(|b| (m, self.tcp.inverse() * b.pose))
                        .into_iter()
                        .collect(),
                    _ => Vec::new(),
                };
                // Contacts there before the motion (a main beside a neighbour) are not bumps.
                let mut quiet = Vec::new();
                self.bumps(step, &carried, scene, &mut quiet)?;
                for pose in step.poses() {
                    let to = self.base_inv * pose.to_isometry();
                    for tcp in interpolate(&self.tcp, &to, self.options.step) {
                        self.tcp = tcp;
                        for &(o, offset) in &carried {
                            self.world.set_pose(o, tcp * offset);
                        }
                        self.bumps(step, &carried, scene, problems)?;
                        self.record()?;
                    }
                }
                // Left tilted past 45° from its grasp, the held object spills what rode on it:
                // that falls straight down onto what is below.
                let tilted = self
                    .grasped
                    .is_some_and(|g| self.tcp.rotation.angle_to(&g) > 45f64.to_radians());
                if tilted && !self.riders.is_empty() {
                    for (o, _) in std::mem::take(&mut self.riders) {
                        let settled = settle(&self.world, o, self.floor, self.options.tolerance)?;
                        self.world.set_pose(o, settled);
                    }
                    carried.truncate(1);
                    self.record()?;
                }
                if let Some(m) = pushing {
                    let settled = settle(&self.world, m, self.floor, self.options.tolerance)?;
                    self.world.set_pose(m, settled);
                    self.record()?;
                }
            }
            Step::Grasp { role } => {
                if let Some(o) = object(role) {
                    if self.touching(End::Hand, End::Object(o))? {
                        let pose = self.world.body(o).map_or(self.tcp, |b| b.pose);
                        self.held = Some((o, self.tcp.inverse() * pose));
                        self.grasped = Some(self.tcp.rotation);
                        // What rests on it (and on that) rides along.
                        self.riders.clear();
                        let mut stack = vec![o];
                        while let Some(x) = stack.pop() {
                            for &y in scene.resting_on(x) {
                                if let Some(b) = self.world.body(y) {
                                    self.riders.push((y, self.tcp.inverse() * b.pose));
                                    stack.push(y);
                                }
                            }
                        }
                    } else {
                        problems.push(format!(
                            "grasp({role}): the hand does not touch `{}`",
                            scene.id(o)
                        ));
                    }
                }
                self.record()?;
            }
            Step::Release { role } => {
                self.held = None;
                self.grasped = None;
                if let Some(o) = object(role) {
                    // What still rides on it comes to rest with it.
                    set_down(
                        &mut self.world,
                        o,
                        self.floor,
                        self.options.tolerance,
                        &mut self.riders,
                    )?;
                }
                self.riders.clear();
                self.record()?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_change_is_placed_at_the_first_sample_that_shows_it() {
        use Cell::{N, T};
        // Three samples of two rows, the hand coming down: row 0 touches at the second sample,
        // row 1 lets go at the third.
        let columns = vec![vec![N, T], vec![T, T], vec![T, N]];
        let positions = [[0.0, 0.0, 0.3], [0.0, 0.0, 0.2], [0.0, 0.0, 0.1]];
        let changes = changes_between(&columns, &positions);
        let seen: Vec<_> = changes
            .iter()
            .map(|c| (c.row, c.from, c.to, c.at))
            .collect();
        assert_eq!(
            seen,
            [(0, N, T, [0.0, 0.0, 0.2]), (1, T, N, [0.0, 0.0, 0.1])],
            "each change where it is first seen, rows in order within a sample"
        );
        assert!(changes_between(&columns[..1], &positions[..1]).is_empty());
    }

    use super::*;

    /// A SEC from rows written as the DSL writes them: `"N T T"`.
    fn sec(rows: &[&str]) -> Vec<Vec<Cell>> {
        rows.iter()
            .map(|r| {
                r.split_whitespace()
                    .map(|c| match c {
                        "T" => Cell::T,
                        "N" => Cell::N,
                        "A" => Cell::A,
                        _ => panic!("not a cell: {c}"),
                    })
                    .collect()
            })
            .collect()
    }

    fn agreement(expected: &[&str], observed: &[&str]) -> Agreement {
        compare(&sec(expected), &sec(observed))
    }

    #[test]
    fn the_same_sec_is_exact_and_absent_cells_match_anything() {
        assert_eq!(
            agreement(&["N T N", "T T N"], &["N T N", "T T N"]),
            Agreement::Exact
        );
        assert_eq!(agreement(&["A T N"], &["N T N"]), Agreement::Exact);
        assert_eq!(agreement(&["A T N"], &["T T N"]), Agreement::Exact);
    }

    #[test]
    fn same_shape_but_a_wrong_cell_differs() {
        assert_eq!(agreement(&["N T N"], &["N N N"]), Agreement::Differs);
        assert_eq!(
            agreement(&["N T", "T T"], &["N T", "T N"]),
            Agreement::Differs
        );
        assert_eq!(agreement(&["N T"], &["T N"]), Agreement::Differs);
    }

    #[test]
    fn extra_keyframes_are_never_exact() {
        // The expected SEC is a prefix of the observed one: the observed row goes on changing.
        assert_eq!(agreement(&["N T"], &["N T N"]), Agreement::Differs);
        assert_eq!(
            agreement(&["N T", "T T"], &["N T N", "T T T"]),
            Agreement::Differs
        );
        // Fewer rows observed than expected.
        assert_eq!(agreement(&["N T", "T N"], &["N T"]), Agreement::Differs);
    }

    #[test]
    fn simultaneous_changes_seen_one_after_another_are_refined() {
        // Both rows change in keyframe 1; the simulation sees the first change, then the second.
        assert_eq!(
            agreement(&["N T", "T N"], &["N T T", "T T N"]),
            Agreement::Refined
        );
        // A run of unchanged columns in between is still the same order.
        assert_eq!(
            agreement(&["N T T", "T T N"], &["N T T T", "T T T N"]),
            Agreement::Refined
        );
    }

    #[test]
    fn changes_in_the_other_order_differ() {
        // The ontology has row 0 change before row 1; the simulation saw row 1 first.
        assert_eq!(
            agreement(&["N T T", "T T N"], &["N N T", "T N N"]),
            Agreement::Differs
        );
    }

    #[test]
    fn a_row_that_starts_the_same_but_changes_through_other_values_differs() {
        // Same start, same first change, then a change the ontology does not have.
        assert_eq!(
            agreement(&["N T", "T T"], &["N T N T", "T T T T"]),
            Agreement::Differs
        );
        // Same changes, another start.
        assert_eq!(
            agreement(&["N T N", "T T T"], &["T N T N", "T T T T"]),
            Agreement::Differs
        );
    }

    #[test]
    fn changes_skip_absent_cells() {
        assert_eq!(
            changes(&sec(&["A N A T T N"])[0]),
            (Some(Cell::N), vec![(3, Cell::T), (5, Cell::N)])
        );
        assert_eq!(changes(&sec(&["A A"])[0]), (None, vec![]));
        // An absent row refines nothing away: it matches any observed row with one value.
        assert_eq!(
            agreement(&["N T", "A A"], &["N T T", "N N N"]),
            Agreement::Refined
        );
    }

    #[test]
    fn collapse_drops_repeated_columns_only() {
        let columns = sec(&["N T", "N T", "T T", "N T"]);
        assert_eq!(collapse(&columns), sec(&["N T", "T T", "N T"]));
        assert_eq!(transpose(&sec(&["N T", "T T"])), sec(&["N T", "T T"]));
        assert_eq!(transpose(&sec(&["N T N"])), sec(&["N", "T", "N"]));
    }
}

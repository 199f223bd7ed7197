//! Layer 3 with numbers: each primitive of a permitted action becomes TCP waypoints, by the rule
//! of its transform (see `docs/execution.md`), every segment swept against the scene.

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

use super::PlanError;
use super::free::{DirectionSource, approach_candidates, compass, push_candidates};
use super::model::{Bound, Plan, PlanOptions, Pose, Step};
use super::world::{
    Hand, PUSH_BITE, Placed, World, aabb, cast, centre, extent, interpolate, penetration, set_down,
    settle,
};
use crate::afford::Binding;
use crate::scene::{ObjectIndex, Scene};
use secc_model::ontology::text::NamedPrimitive;
use secc_model::ontology::{Action, Cell, Ontology, Primitive, RoleRef, Transform};

/// The tool orientation whose z axis is `a` (pointing from the hand into the object): x is the
/// world's up projected off `a`, or world x when `a` is vertical; y = z × x.
pub fn tool_frame(a: &Unit<Vector3<f64>>) -> UnitQuaternion<f64> {
    let z = a.into_inner();
    let x = if z.z.abs() > 1.0 - 1e-9 {
        Vector3::x()
    } else {
        (Vector3::z() - z * z.z).normalize()
    };
    let y = z.cross(&x);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(
        &[x, y, z],
    )))
}

/// The action's role references resolved to objects.
struct Roles<'a> {
    ontology: &'a Ontology,
    scene: &'a Scene,
    binding: &'a Binding,
}

impl Roles<'_> {
    fn object(
        &self,
        r: RoleRef,
        action: &Action,
        primitive: &str,
    ) -> Result<ObjectIndex, PlanError> {
        self.binding
            .resolve(self.scene, r)
            .ok_or_else(|| PlanError::UnboundRole {
                action: action.ident.to_string(),
                primitive: primitive.to_string(),
                role: self.ontology.ref_name(r),
            })
    }

    fn named(&self, name: &str) -> Option<ObjectIndex> {
        let role = self.ontology.role_named(name)?;
        self.binding.get(role.id)
    }
}

/// Candidate directions, in the order they are tried.
type Directions = Vec<Unit<Vector3<f64>>>;

/// Which direction family the action's motions are planned along.
#[derive(Clone, Copy, Debug)]
enum Mode {
    /// Approach directions of the main (pointing from it towards the hand).
    Approach,
    /// A horizontal push direction.
    Push,
}

/// Plans an action for a binding in a world, trying the candidate directions in order.
pub fn plan_binding(
    world: &World,
    scene: &Scene,
    ontology: &Ontology,
    action: &Action,
    binding: &Binding,
    source: &dyn DirectionSource,
    options: &PlanOptions,
) -> Result<Plan, PlanError> {
    options.validate()?;
    let roles = Roles {
        ontology,
        scene,
        binding,
    };
    let main = roles.named("main").ok_or_else(|| PlanError::UnboundRole {
        action: action.ident.to_string(),
        primitive: NamedPrimitive::Move {
            role: "main",
            transform: Transform::Approach,
        }
        .to_string(),
        role: "main".to_string(),
    })?;
    world.require(main, "main")?;
    // The world (what a root stands on) has no body; primitives that need one say so.
    for (r, o) in binding.refs(scene).filter(|(_, o)| !o.is_world()) {
        world.require(o, &ontology.ref_name(r))?;
    }
    let (mode, candidates) = candidates(world, &roles, action, main, source)?;
    // A direction that collides, or reaches nothing, makes way for the next; the error told is
    // the first direction's (the preferred one).
    let mut first_error = None;
    // A plan whose replay does not give the action's SEC (a push that drove the main off the
    // table rather than down onto it) also makes way for the next direction; if no direction
    // gives one that does, the first plan is returned, and verification will say what differs.
    let mut unverified = None;
    let replay = super::VerifyOptions::for_plan(scene, options);
    for dir in &candidates {
        let mut attempt = Attempt::new(world.clone(), &roles, action, main, options);
        match attempt.run(mode, dir) {
            Ok(steps) => {
                let plan = finish(&roles, action, options, steps);
                match super::verify_in(world, scene, ontology, action, &plan, &replay) {
                    Ok(v) if v.passed() => return Ok(plan),
                    _ => {
                        unverified.get_or_insert(plan);
                    }
                }
            }
            Err(
                e @ (PlanError::Collision { .. }
                | PlanError::NoContact { .. }
                | PlanError::TooLowToPush { .. }
                | PlanError::NoRoomToPush { .. }
                | PlanError::NoPlaceSpot { .. }
                | PlanError::NoSpotOnTop { .. }),
            ) => {
                first_error.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    if let Some(plan) = unverified {
        return Ok(plan);
    }
    // A collision was found along one direction; it says how many were tried.
    if let Some(PlanError::Collision { tried, .. }) = &mut first_error {
        *tried = candidates.len();
    }
    Err(first_error.unwrap_or_else(|| PlanError::NoFreeDirection {
        object: world.id(main).to_string(),
        purpose: "approach",
    }))
}

fn horizontal(v: Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    Unit::try_new(Vector3::new(v.x, v.y, 0.0), 1e-9)
}

/// The directions to try, by the action's first push-like primitive (if any).
fn candidates(
    world: &World,
    roles: &Roles,
    action: &Action,
    main: ObjectIndex,
    source: &dyn DirectionSource,
) -> Result<(Mode, Directions), PlanError> {
    let body = |o: ObjectIndex| world.require(o, "main");
    let c = |o: ObjectIndex| -> Result<Point3<f64>, PlanError> {
        let b = body(o)?;
        Ok(centre(&b.shape, &b.pose))
    };
    // A push slides the main horizontally over its support: what lies wholly below the main
    // cannot block it, and the cones its contact normals make (tilted by noise, 80° wide) must
    // not close the horizontal directions.
    let bottom = world
        .body(main)
        .map_or(f64::NEG_INFINITY, |b| aabb(&b.shape, &b.pose).0.z);
    let slides_on: Vec<ObjectIndex> = world
        .objects()
        .filter(|&o| o != main)
        .filter(|&o| {
            world
                .body(o)
                .is_some_and(|b| aabb(&b.shape, &b.pose).1.z <= bottom + 1e-3)
        })
        .collect();
    for p in action.primitives.iter() {
        let Primitive::Move { object, transform } = *p else {
            continue;
        };
        let describe = roles.ontology.primitive_text(p);
        match transform {
            Transform::Push => {
                let free = source.free_directions(world, main, &slides_on)?;
                return nonempty(
                    world,
                    main,
                    "push",
                    Mode::Push,
                    push_candidates(&*free, None),
                );
            }
            Transform::PushAway => {
                let from = roles.object(object, action, &describe)?;
                let free = source.free_directions(world, main, &slides_on)?;
                let away = horizontal(c(main)? - c(from)?);
                let dirs = push_candidates(&*free, away.as_ref());
                return nonempty(world, main, "push", Mode::Push, dirs);
            }
            Transform::PushTo => {
                let to = roles.object(object, action, &describe)?;
                let towards = horizontal(c(to)? - c(main)?);
                return nonempty(
                    world,
                    main,
                    "push",
                    Mode::Push,
                    towards.into_iter().collect(),
                );
            }
            _ => {}
        }
    }
    let free = source.free_directions(world, main, &[])?;
    nonempty(
        world,
        main,
        "approach",
        Mode::Approach,
        approach_candidates(&*free),
    )
}

fn nonempty(
    world: &World,
    main: ObjectIndex,
    purpose: &'static str,
    mode: Mode,
    dirs: Vec<Unit<Vector3<f64>>>,
) -> Result<(Mode, Directions), PlanError> {
    if dirs.is_empty() {
        return Err(PlanError::NoFreeDirection {
            object: world.id(main).to_string(),
            purpose,
        });
    }
    Ok((mode, dirs))
}

/// The shortest push (metres) that counts as moving an object: less is a touch.
const PUSH_MIN: f64 = 0.01;

/// Tool down, 0.3 m above the highest object, over the middle of the scene.
fn default_home(world: &World) -> Isometry3<f64> {
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for b in world.objects().filter_map(|o| world.body(o)) {
        let (a, b) = aabb(&b.shape, &b.pose);
        lo = lo.inf(&a);
        hi = hi.sup(&b);
    }
    let mid = if lo.x.is_finite() {
        nalgebra::center(&lo, &hi)
    } else {
        Point3::origin()
    };
    let top = if hi.z.is_finite() { hi.z } else { 0.0 };
    Isometry3::from_parts(
        Translation3::new(mid.x, mid.y, top + 0.3),
        tool_frame(&-Vector3::z_axis()),
    )
}

/// The plan's header and steps in the base frame.
fn finish(roles: &Roles, action: &Action, options: &PlanOptions, steps: Vec<SceneStep>) -> Plan {
    let mut binding: Vec<Bound> = roles
        .binding
        .refs(roles.scene)
        .map(|(r, o)| Bound {
            role: roles.ontology.ref_name(r),
            object: roles.scene.id(o).to_string(),
        })
        .collect();
    // Role supports a primitive uses but the binding does not list.
    for p in action.primitives.iter() {
        if let Some(r) = primitive_ref(p) {
            let name = roles.ontology.ref_name(r);
            if binding.iter().all(|b| b.role != name) {
                if let Some(o) = roles.binding.resolve(roles.scene, r) {
                    binding.push(Bound {
                        role: name,
                        object: roles.scene.id(o).to_string(),
                    });
                }
            }
        }
    }
    let to_base = |iso: &Isometry3<f64>| Pose::from_isometry(&(options.base * iso));
    let steps = steps
        .into_iter()
        .map(|s| match s {
            SceneStep::Move {
                role,
                transform,
                poses,
            } => Step::Move {
                role,
                transform,
                poses: poses.iter().map(to_base).collect(),
            },
            SceneStep::Home(poses) => Step::Home {
                poses: poses.iter().map(to_base).collect(),
            },
            SceneStep::Grasp(role) => Step::Grasp { role },
            SceneStep::Release(role) => Step::Release { role },
        })
        .collect();
    Plan {
        secc: env!("CARGO_PKG_VERSION").to_string(),
        action: action.ident.to_string(),
        binding,
        base: Pose::from_isometry(&options.base),
        hand: [options.hand.x, options.hand.y, options.hand.z],
        steps,
    }
}

/// The role reference a primitive names.
pub fn primitive_ref(p: &Primitive) -> Option<RoleRef> {
    match *p {
        Primitive::Move { object, .. } => Some(object),
        Primitive::Grasp(r) | Primitive::Release(r) => Some(r),
        Primitive::Home => None,
    }
}

/// A step with its poses still in the scene frame.
enum SceneStep {
    Move {
        role: String,
        transform: Transform,
        poses: Vec<Isometry3<f64>>,
    },
    Home(Vec<Isometry3<f64>>),
    Grasp(String),
    Release(String),
}

/// What moves with the hand during a segment: an object and its pose in the tool frame.
type Carried = (ObjectIndex, Isometry3<f64>);

/// One try of the whole action along one direction.
struct Attempt<'a> {
    world: World,
    roles: &'a Roles<'a>,
    action: &'a Action,
    main: ObjectIndex,
    options: &'a PlanOptions,
    hand: Hand,
    tcp: Option<Isometry3<f64>>,
    held: Option<Carried>,
    /// What rests on the held object (a load in a jug), carried with it until it is tilted.
    riders: Vec<Carried>,
    /// The TCP orientation at the grasp: tilting away from it spills the riders.
    grasped: Option<UnitQuaternion<f64>>,
    /// The orientation before `tilt`, for `untilt`.
    upright: Option<UnitQuaternion<f64>>,
    /// Where the plan starts and ends (fixed before anything moves).
    home: Isometry3<f64>,
    floor: f64,
}

/// Who may overlap whom during one primitive. Touching (overlap up to `penetration`) is always
/// allowed, so that objects slide on their supports, leave what they touched and arrive where
/// they are placed; these are the overlaps the primitive is meant to make.
#[derive(Default)]
struct Ignore {
    /// Objects the hand may reach into (the main it grasps or works on; for `cut` and `lever`
    /// also the main's support, which the tool reaches).
    hand: Vec<ObjectIndex>,
    /// Objects the carried objects may reach into (the secondary a hollow main goes over).
    carried: Vec<ObjectIndex>,
}

impl Ignore {
    /// The hand may reach into `main` and `extra`; what it carries, into nothing.
    fn hand_in(main: ObjectIndex, extra: &[ObjectIndex]) -> Ignore {
        Ignore {
            hand: std::iter::once(main).chain(extra.iter().copied()).collect(),
            carried: Vec::new(),
        }
    }
}

/// How the hand moves for one `move` primitive.
struct Motion {
    /// The TCP poses, in order, in the scene frame.
    waypoints: Vec<Isometry3<f64>>,
    /// Who may overlap whom on the way.
    ignore: Ignore,
    /// Whether the hand pushes the main: it moves with the hand without being held, and
    /// settles (falls if it lost its support) afterwards.
    pushes_main: bool,
}

impl Motion {
    /// A motion that moves nothing but the hand and what it holds.
    fn new(waypoints: Vec<Isometry3<f64>>, ignore: Ignore) -> Motion {
        Motion {
            waypoints,
            ignore,
            pushes_main: false,
        }
    }
}

/// One `move` primitive being planned: what its transform's function needs to know.
#[derive(Clone, Copy)]
struct MoveStep<'s> {
    /// Index of the primitive in the action (1-based), for errors.
    index: usize,
    /// The primitive as the DSL writes it, for errors.
    describe: &'s str,
    /// The transform.
    transform: Transform,
    /// The object the primitive names.
    target: ObjectIndex,
    /// The primitive after this one (an approach followed by a grasp ends at the object).
    next: Option<&'s Primitive>,
    /// The direction family this attempt plans along.
    mode: Mode,
    /// The direction this attempt plans along.
    dir: &'s Unit<Vector3<f64>>,
}

impl<'a> Attempt<'a> {
    fn new(
        world: World,
        roles: &'a Roles<'a>,
        action: &'a Action,
        main: ObjectIndex,
        options: &'a PlanOptions,
    ) -> Attempt<'a> {
        let floor = world.floor();
        let home = options.home.unwrap_or_else(|| default_home(&world));
        Attempt {
            home,
            world,
            roles,
            action,
            main,
            options,
            hand: Hand::new(&options.hand),
            tcp: None,
            held: None,
            riders: Vec::new(),
            grasped: None,
            upright: None,
            floor,
        }
    }

    /// The held object's pose relative to the TCP (identity when nothing is held).
    fn held_offset(&self) -> Isometry3<f64> {
        self.held
            .map_or(Isometry3::identity(), |(_, offset)| offset)
    }

    /// The held object and what rides on it.
    fn carried(&self) -> Vec<Carried> {
        self.held
            .into_iter()
            .chain(self.riders.iter().copied())
            .collect()
    }

    /// Once the held object is tilted past 45° from how it was grasped, what rode on it falls
    /// (a poured load), straight down onto what is below.
    fn spill_if_tilted(&mut self, grasped: UnitQuaternion<f64>) -> Result<(), PlanError> {
        let Some(tcp) = self.tcp else {
            return Ok(());
        };
        if self.riders.is_empty() || tcp.rotation.angle_to(&grasped) <= 45f64.to_radians() {
            return Ok(());
        }
        for (o, _) in std::mem::take(&mut self.riders) {
            let settled = settle(&self.world, o, self.floor, self.options.penetration)?;
            self.world.set_pose(o, settled);
        }
        Ok(())
    }

    /// Whether the action pours `rider` into `target` (the SEC has it leave the main only after
    /// it touches the target: a stream) rather than drop it (it leaves the main as it lands).
    fn pours(&self, rider: ObjectIndex, target: ObjectIndex) -> bool {
        let Some(main_role) = self.roles.ontology.role_named("main").map(|r| r.id) else {
            return false;
        };
        let role_of = |o: ObjectIndex| {
            self.roles
                .binding
                .iter()
                .find(|&(_, b)| b == o)
                .map(|(r, _)| RoleRef::Role(r))
        };
        let (Some(rider_role), Some(target_role)) = (role_of(rider), role_of(target)) else {
            return false;
        };
        let row = |a: RoleRef, b: RoleRef| {
            self.action
                .sec
                .rows
                .iter()
                .find(|r| (r.a == a && r.b == b) || (r.a == b && r.b == a))
        };
        let (Some(leaves), Some(joins)) = (
            row(RoleRef::Role(main_role), rider_role),
            row(rider_role, target_role),
        ) else {
            return false;
        };
        let first =
            |cells: &[secc_model::ontology::Cell], cell| cells.iter().position(|&c| c == cell);
        match (
            first(&leaves.cells, secc_model::ontology::Cell::N),
            first(&joins.cells, secc_model::ontology::Cell::T),
        ) {
            (Some(leave), Some(join)) => leave > join,
            _ => false,
        }
    }

    fn centre(&self, o: ObjectIndex) -> Point3<f64> {
        self.world
            .body(o)
            .map_or(Point3::origin(), |b| centre(&b.shape, &b.pose))
    }

    fn bounds(&self, o: ObjectIndex) -> (Point3<f64>, Point3<f64>) {
        self.world
            .body(o)
            .map_or((Point3::origin(), Point3::origin()), |b| {
                aabb(&b.shape, &b.pose)
            })
    }

    /// What `o` rests on, for messages.
    fn support_name(&self, o: ObjectIndex) -> String {
        self.support(o)
            .map_or("the floor", |s| self.world.id(s))
            .to_string()
    }

    fn placed(&self, o: ObjectIndex) -> Option<Placed<'_>> {
        self.world.body(o).map(|b| Placed {
            shape: b.shape.as_ref(),
            pose: b.pose,
            name: self.world.id(o),
        })
    }

    fn support(&self, o: ObjectIndex) -> Option<ObjectIndex> {
        self.roles.scene.support_of(o)
    }

    fn run(&mut self, mode: Mode, dir: &Unit<Vector3<f64>>) -> Result<Vec<SceneStep>, PlanError> {
        // The robot starts at home (where the plan ends), so the first move is swept from
        // there; a plan without a home step starts at its first pose.
        if self.action.primitives.contains(&Primitive::Home) {
            self.tcp = Some(self.home);
        }
        let mut steps = Vec::new();
        let primitives = self.action.primitives.clone();
        for (i, p) in primitives.iter().enumerate() {
            let next = primitives.get(i + 1);
            let step = self.primitive(i + 1, p, next, mode, dir)?;
            steps.push(step);
        }
        Ok(steps)
    }

    fn primitive(
        &mut self,
        index: usize,
        p: &Primitive,
        next: Option<&Primitive>,
        mode: Mode,
        dir: &Unit<Vector3<f64>>,
    ) -> Result<SceneStep, PlanError> {
        let describe = self.roles.ontology.primitive_text(p);
        match *p {
            Primitive::Move { object, transform } => {
                let target = self.roles.object(object, self.action, &describe)?;
                let step = MoveStep {
                    index,
                    describe: &describe,
                    transform,
                    target,
                    next,
                    mode,
                    dir,
                };
                let Motion {
                    waypoints: poses,
                    ignore,
                    pushes_main,
                } = self.motion(&step)?;
                let carried: Vec<Carried> = match (self.held, pushes_main, self.tcp) {
                    (Some(_), _, _) => self.carried(),
                    (None, true, Some(tcp)) => {
                        let pose = self.world.body(self.main).map_or(tcp, |b| b.pose);
                        vec![(self.main, tcp.inverse() * pose)]
                    }
                    _ => Vec::new(),
                };
                self.sweep(index, &describe, &poses, &carried, &ignore)?;
                if let Some(&last) = poses.last() {
                    for &(o, offset) in &carried {
                        self.world.set_pose(o, last * offset);
                    }
                    self.tcp = Some(last);
                }
                if pushes_main && self.held.is_none() {
                    // A pushed object that lost its support falls.
                    let settled =
                        settle(&self.world, self.main, self.floor, self.options.penetration)?;
                    self.world.set_pose(self.main, settled);
                }
                if let Some(grasped) = self.grasped {
                    self.spill_if_tilted(grasped)?;
                }
                Ok(SceneStep::Move {
                    role: self.roles.ontology.ref_name(object),
                    transform,
                    poses,
                })
            }
            Primitive::Home => {
                let home = self.home;
                let ignore = Ignore {
                    hand: vec![self.main],
                    carried: Vec::new(),
                };
                let carried: Vec<Carried> = self.carried();
                let mut poses = Vec::new();
                if let Some(tcp) = self.tcp {
                    // Up first, so that the straight line home passes over everything.
                    let clear =
                        self.world.top(&[]) + self.options.clearance + 2.0 * self.options.hand.z;
                    if tcp.translation.z < clear {
                        poses.push(Translation3::new(0.0, 0.0, clear - tcp.translation.z) * tcp);
                    }
                }
                poses.push(home);
                self.sweep(index, &describe, &poses, &carried, &ignore)?;
                self.tcp = Some(home);
                Ok(SceneStep::Home(poses))
            }
            Primitive::Grasp(r) => {
                let o = self.roles.object(r, self.action, &describe)?;
                let tcp = self.tcp.unwrap_or_else(Isometry3::identity);
                let pose = self.world.body(o).map_or(tcp, |b| b.pose);
                self.held = Some((o, tcp.inverse() * pose));
                self.grasped = Some(tcp.rotation);
                // What rests on it (and on that) is carried along.
                let mut riders = Vec::new();
                let mut stack = vec![o];
                while let Some(x) = stack.pop() {
                    for &y in self.roles.scene.resting_on(x) {
                        if let Some(b) = self.world.body(y) {
                            riders.push((y, tcp.inverse() * b.pose));
                            stack.push(y);
                        }
                    }
                }
                self.riders = riders;
                Ok(SceneStep::Grasp(self.roles.ontology.ref_name(r)))
            }
            Primitive::Release(r) => {
                let o = self.roles.object(r, self.action, &describe)?;
                self.held = None;
                self.grasped = None;
                // What still rides on it comes to rest with it.
                set_down(
                    &mut self.world,
                    o,
                    self.floor,
                    self.options.penetration,
                    &mut self.riders,
                )?;
                Ok(SceneStep::Release(self.roles.ontology.ref_name(r)))
            }
        }
    }

    /// The via poses from `from` to `to` over everything: straight up to the clearance height
    /// (the highest object plus `clearance`, plus how far the hand and what it carries reach
    /// below the TCP in either orientation), across to above `to` turning on the way, then
    /// straight down to it. Empty when `to` is already at that height; the up leg is left out
    /// when `from` is.
    fn transit(&self, from: &Isometry3<f64>, to: &Isometry3<f64>) -> Vec<Isometry3<f64>> {
        let carried = self.carried();
        let except: Vec<ObjectIndex> = carried.iter().map(|c| c.0).collect();
        let reach = |tcp: &Isometry3<f64>| {
            let lowest = carried
                .iter()
                .filter_map(|&(o, offset)| {
                    self.world
                        .body(o)
                        .map(|b| aabb(&b.shape, &(tcp * offset)).0.z)
                })
                .fold(aabb(&self.hand.shape, &self.hand.pose(tcp)).0.z, f64::min);
            tcp.translation.z - lowest
        };
        let clear = self.world.top(&except) + self.options.clearance + reach(from).max(reach(to));
        if to.translation.z >= clear {
            return Vec::new();
        }
        let mut poses = Vec::new();
        if from.translation.z < clear {
            poses.push(Translation3::new(0.0, 0.0, clear - from.translation.z) * from);
        }
        let height = from.translation.z.max(clear);
        poses.push(Isometry3::from_parts(
            Translation3::new(to.translation.x, to.translation.y, height),
            to.rotation,
        ));
        poses
    }

    fn current(&self) -> Isometry3<f64> {
        self.tcp.unwrap_or(self.home)
    }

    /// The tool's z axis at the current pose.
    fn tool_z(&self) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.current().rotation * Vector3::z())
    }

    /// The TCP moved by `v` from where it is.
    fn along(&self, v: Vector3<f64>) -> Isometry3<f64> {
        Translation3::from(v) * self.current()
    }

    /// A motion through `waypoints` in which only the hand may reach into the main.
    fn hand_motion(&self, waypoints: Vec<Isometry3<f64>>) -> Motion {
        Motion::new(waypoints, Ignore::hand_in(self.main, &[]))
    }

    /// How the hand moves for a `move` primitive: by the rule of its transform (see
    /// `docs/execution.md`), one function a transform, named after it.
    fn motion(&mut self, m: &MoveStep) -> Result<Motion, PlanError> {
        match m.transform {
            Transform::Approach => self.approach(m),
            Transform::Lift => Ok(self.lift()),
            Transform::PlaceOnTop => self.place_on_top(m),
            Transform::PlaceOver => self.place_over(m),
            Transform::PlaceBeside => self.place_beside(m),
            Transform::Push | Transform::PushAway => self.push(m),
            Transform::PushTo => self.push_to(m),
            Transform::Strike => Ok(self.strike()),
            Transform::Press => Ok(self.press()),
            Transform::Pierce => Ok(self.pierce()),
            Transform::Cut => Ok(self.cut(m)),
            Transform::Stroke => Ok(self.stroke()),
            Transform::Scoop => Ok(self.scoop()),
            Transform::Stir => Ok(self.stir()),
            Transform::Lever => Ok(self.lever(m)),
            Transform::Tilt => Ok(self.tilt(m)),
            Transform::Untilt => Ok(self.untilt()),
            Transform::Retreat => Ok(self.retreat()),
            Transform::Home => Ok(self.home()),
        }
    }

    /// `approach`: over everything to the pre-contact pose `approach_distance` back from the
    /// contact pose, then in to it.
    fn approach(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let contact = self.contact(m)?;
        let back = contact.rotation * Vector3::z();
        let pre = Translation3::from(-back * self.options.approach_distance) * contact;
        let mut waypoints = self.transit(&self.current(), &pre);
        waypoints.extend([pre, contact]);
        Ok(self.hand_motion(waypoints))
    }

    /// `lift`: straight up by `lift`, or higher when that leaves the held object (or the hand)
    /// lower than `clearance` over everything else.
    fn lift(&self) -> Motion {
        let o = self.options;
        let bottom = match self.held {
            Some((h, _)) => self.bounds(h).0.z,
            None => aabb(&self.hand.shape, &self.hand.pose(&self.current())).0.z,
        };
        let mut except: Vec<ObjectIndex> = self.held.iter().map(|h| h.0).collect();
        except.push(self.main);
        let top = self.world.top(&except);
        let h = o.lift.max(top + o.clearance - bottom);
        self.hand_motion(vec![self.along(Vector3::z() * h)])
    }

    /// `place_on_top`: across to the free spot on the target's top (its middle when free), then
    /// straight down until the held object rests on the target.
    fn place_on_top(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let (held, offset, middle) = self.over(m.target);
        // The middle of a plate, or the free spot of a table nearest the object.
        let above = self.spot_on_top(held, &middle, &offset, m.target)?;
        let waypoints = self.lower_onto(m, held, &offset, above, m.target)?;
        Ok(self.hand_motion(waypoints))
    }

    /// `place_over`: across to above the target, then straight down until the held (hollow)
    /// object rests on the target's support, over the target.
    fn place_over(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let (held, offset, above) = self.over(m.target);
        let onto = self.support_below(m, m.target)?;
        let waypoints = self.lower_onto(m, held, &offset, above, onto)?;
        let mut motion = self.hand_motion(waypoints);
        // A hollow object goes over the secondary: their solids overlap.
        motion.ignore.carried.push(m.target);
        Ok(motion)
    }

    /// `place_beside`: across to the roomiest spot beside the target on its support, then
    /// straight down onto the support.
    fn place_beside(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let tcp = self.current();
        let (held, offset) = self.held_or(self.main, tcp);
        let onto = self.support_below(m, m.target)?;
        let (above, drop) = self.spot_beside(held, &tcp, &offset, m.target, onto)?;
        let down = Translation3::from(-Vector3::z() * drop) * above;
        Ok(self.hand_motion(vec![above, down]))
    }

    /// `push` and `push_away`: along the tool's z axis (the push direction the contact pose
    /// faces) by [`Attempt::push_length`], at least [`PUSH_MIN`].
    fn push(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let u = self.tool_z();
        let room = self.push_length(&u);
        if room < PUSH_MIN {
            return Err(PlanError::NoRoomToPush {
                step: m.index,
                primitive: m.describe.to_string(),
                object: self.world.id(self.main).to_string(),
                support: self.support_name(self.main),
                room_mm: room * 1000.0,
                needed_mm: PUSH_MIN * 1000.0,
            });
        }
        Ok(self.pushing(&u, room))
    }

    /// `push_to`: along the tool's z axis until the main touches the target.
    fn push_to(&self, m: &MoveStep) -> Result<Motion, PlanError> {
        let u = self.tool_z();
        let hit = match (self.placed(self.main), self.placed(m.target)) {
            (Some(main), Some(target)) => cast(&main, &u, &target, 10.0)?,
            _ => None,
        };
        let distance = hit.ok_or_else(|| PlanError::NoContact {
            step: m.index,
            primitive: m.describe.to_string(),
            object: self.world.id(self.main).to_string(),
            target: self.world.id(m.target).to_string(),
        })?;
        Ok(self.pushing(&u, distance))
    }

    /// `strike`: into the object along the tool's z axis by `depths.strike`.
    fn strike(&self) -> Motion {
        self.drive_in(self.options.depths.strike)
    }

    /// `press`: into the object along the tool's z axis by `depths.press`.
    fn press(&self) -> Motion {
        self.drive_in(self.options.depths.press)
    }

    /// `pierce`: into the object along the tool's z axis by `depths.pierce`.
    fn pierce(&self) -> Motion {
        self.drive_in(self.options.depths.pierce)
    }

    /// `cut`: straight down to the target's bottom; the tool may reach into its support.
    fn cut(&self, m: &MoveStep) -> Motion {
        let bottom = self.bounds(m.target).0.z;
        let down = (self.current().translation.z - bottom).max(0.0);
        let support: Vec<ObjectIndex> = self.support(m.target).into_iter().collect();
        Motion::new(
            vec![self.along(-Vector3::z() * down)],
            Ignore::hand_in(self.main, &support),
        )
    }

    /// `stroke`: along the tool's x axis by `stroke_length`.
    fn stroke(&self) -> Motion {
        let t = self.current().rotation * Vector3::x();
        self.hand_motion(vec![self.along(t * self.options.stroke_length)])
    }

    /// `scoop`: in by `depths.scoop`, along the tool's x axis by `stroke_length`, and out.
    fn scoop(&self) -> Motion {
        let o = self.options;
        let t = self.current().rotation * Vector3::x();
        let d = self.tool_z().into_inner() * o.depths.scoop;
        let l = t * o.stroke_length;
        self.hand_motion(vec![self.along(d), self.along(d + l), self.along(l)])
    }

    /// `stir`: in by `depths.scoop`, once round a circle of `stir_radius` in the tool's x-y
    /// plane (8 segments), and back to the circle's middle.
    fn stir(&self) -> Motion {
        let o = self.options;
        let tcp = self.current();
        let d = self.tool_z().into_inner() * o.depths.scoop;
        let (x, y) = (tcp.rotation * Vector3::x(), tcp.rotation * Vector3::y());
        let mut waypoints = vec![self.along(d)];
        for k in 0..=8 {
            let (s, c) = (std::f64::consts::TAU * k as f64 / 8.0).sin_cos();
            waypoints.push(self.along(d + (x * c + y * s) * o.stir_radius));
        }
        waypoints.push(self.along(d));
        self.hand_motion(waypoints)
    }

    /// `lever`: up by `depths.pierce` while turning `lever_deg` about the tool's y axis; the
    /// tool may reach into the target's support.
    fn lever(&self, m: &MoveStep) -> Motion {
        let o = self.options;
        let tcp = self.current();
        let turn = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(tcp.rotation * Vector3::y()),
            -o.lever_deg.to_radians(),
        );
        let up = Isometry3::from_parts(
            Translation3::from(tcp.translation.vector + Vector3::z() * o.depths.pierce),
            turn * tcp.rotation,
        );
        let support: Vec<ObjectIndex> = self.support(m.target).into_iter().collect();
        Motion::new(vec![up], Ignore::hand_in(self.main, &support))
    }

    /// `tilt`: up to `clearance` over the target and across above it, then tipped by
    /// `tilt_deg`; with a load riding on the held object, placed so that the load pours (or
    /// drops) onto the target. Remembers the upright orientation for `untilt`.
    fn tilt(&mut self, m: &MoveStep) -> Motion {
        let o = self.options;
        let tcp = self.current();
        let target = m.target;
        let (held, _) = self.held_or(self.main, tcp);
        let c = self.centre(target);
        let hc = self.centre(held);
        let rise = (self.bounds(target).1.z + o.clearance - self.bounds(held).0.z).max(0.0);
        let above = self.along(Vector3::new(c.x - hc.x, c.y - hc.y, rise));
        // Tip the top away from the hand: about up × (the approach, level), so that the
        // hand ends above what it pours from rather than under it, by the container.
        let approach = tcp.rotation * Vector3::z();
        let axis = horizontal(approach)
            .and_then(|a| Unit::try_new(Vector3::z().cross(&a), 1e-9))
            .or_else(|| horizontal(tcp.rotation * Vector3::y()))
            .unwrap_or_else(Vector3::x_axis);
        let turn = UnitQuaternion::from_axis_angle(&axis, o.tilt_deg.to_radians());
        self.upright = Some(above.rotation);
        let mut tilted = Isometry3::from_parts(above.translation, turn * above.rotation);
        // With a load riding on the held object, aim the load instead: over the target,
        // just touching it when it is poured (a stream), a little above it when it is
        // dropped, so that it falls as the tilt spills it.
        if let Some(&(rider, offset)) = self.riders.first() {
            if let Some(b) = self.world.body(rider) {
                let (lo, hi) = aabb(&b.shape, &(tilted * offset));
                let rc = nalgebra::center(&lo, &hi);

                let top = self.bounds(target).1.z;
                let gap = if self.pours(rider, target) {
                    o.penetration.min(0.001)
                } else {
                    0.02
                };
                let mut shift = Vector3::new(c.x - rc.x, c.y - rc.y, top + gap - lo.z);
                // The held object itself stays clear of the target.
                if let Some(h) = self.world.body(held) {
                    let held_low = aabb(&h.shape, &(tilted * self.held_offset())).0.z;
                    let clear = top + o.penetration;
                    shift.z = shift.z.max(clear - held_low);
                }
                tilted = Translation3::from(shift) * tilted;
            }
        }
        self.hand_motion(vec![above, tilted])
    }

    /// `untilt`: up clear of what was poured, then turned back to the orientation before
    /// `tilt`.
    fn untilt(&mut self) -> Motion {
        let tcp = self.current();
        let upright = self.upright.take().unwrap_or(tcp.rotation);
        // Up clear of what was poured out first (by the held object's size: turning back
        // swings it through that much), then turned back upright.
        let size = self.held.map_or(0.0, |(h, _)| {
            let (lo, hi) = self.bounds(h);
            (hi - lo).norm()
        });
        let up = Translation3::new(0.0, 0.0, self.options.clearance + size) * tcp;
        let back = Isometry3::from_parts(up.translation, upright);
        self.hand_motion(vec![up, back])
    }

    /// `retreat`: back along the tool's z axis by `approach_distance`.
    fn retreat(&self) -> Motion {
        let a = self.tool_z();
        self.hand_motion(vec![
            self.along(-a.into_inner() * self.options.approach_distance),
        ])
    }

    /// `move(x, home)`: straight to the home pose.
    fn home(&self) -> Motion {
        self.hand_motion(vec![self.home])
    }

    /// Into the object along the tool's z axis by `depth` (`strike`, `press`, `pierce`).
    fn drive_in(&self, depth: f64) -> Motion {
        let a = self.tool_z();
        self.hand_motion(vec![self.along(a.into_inner() * depth)])
    }

    /// A push of the main along `u` by `distance`: the main moves with the hand.
    fn pushing(&self, u: &Unit<Vector3<f64>>, distance: f64) -> Motion {
        Motion {
            pushes_main: true,
            ..self.hand_motion(vec![self.along(u.into_inner() * distance)])
        }
    }

    /// The held object (the main when nothing is held), its pose relative to the TCP, and the
    /// TCP moved level so that the held object's centre is over `target`'s.
    fn over(&self, target: ObjectIndex) -> (ObjectIndex, Isometry3<f64>, Isometry3<f64>) {
        let (held, offset) = self.held_or(self.main, self.current());
        let c = self.centre(target);
        let hc = self.centre(held);
        let above = self.along(Vector3::new(c.x - hc.x, c.y - hc.y, 0.0));
        (held, offset, above)
    }

    /// What `target` stands on, for a primitive that sets something down on it.
    fn support_below(&self, m: &MoveStep, target: ObjectIndex) -> Result<ObjectIndex, PlanError> {
        self.support(target).ok_or_else(|| PlanError::NoSupport {
            object: self.world.id(target).to_string(),
            primitive: m.describe.to_string(),
        })
    }

    /// `above`, and below it the TCP at which `held` (at `offset` from the TCP), lowered
    /// straight down, rests on `onto`.
    fn lower_onto(
        &self,
        m: &MoveStep,
        held: ObjectIndex,
        offset: &Isometry3<f64>,
        above: Isometry3<f64>,
        onto: ObjectIndex,
    ) -> Result<Vec<Isometry3<f64>>, PlanError> {
        let drop = self
            .drop_onto(held, &(above * offset), onto)?
            .ok_or_else(|| PlanError::NoContact {
                step: m.index,
                primitive: m.describe.to_string(),
                object: self.world.id(held).to_string(),
                target: self.world.id(onto).to_string(),
            })?;
        let down = Translation3::from(-Vector3::z() * drop) * above;
        Ok(vec![above, down])
    }

    /// The held object and its pose relative to the TCP; when nothing is held, `main` where it
    /// is (a push moves it without a grasp).
    fn held_or(&self, main: ObjectIndex, tcp: Isometry3<f64>) -> Carried {
        self.held.unwrap_or_else(|| {
            let pose = self.world.body(main).map_or(tcp, |b| b.pose);
            (main, tcp.inverse() * pose)
        })
    }

    /// How far a push goes: `push_distance`, or, when the action's SEC has the main end apart
    /// from its support, far enough to clear that support by 1 cm; when the SEC keeps the main
    /// on its support, no farther than keeps all of it over the support (5 mm to spare), so
    /// that a push along a small pedestal does not drop the main off it.
    fn push_length(&self, u: &Unit<Vector3<f64>>) -> f64 {
        let base = self.options.push_distance;
        let Some(support) = self.support(self.main) else {
            return base;
        };
        let c = self.centre(self.main);
        let (Some(s), Some(m)) = (self.world.body(support), self.world.body(self.main)) else {
            return base;
        };
        let far = extent(&s.shape, &s.pose, &c, u);
        if !self.leaves(support) {
            let ahead = extent(&m.shape, &m.pose, &c, u);
            return base.min((far - ahead - 0.005).max(0.0));
        }
        let back = extent(&m.shape, &m.pose, &c, &-*u);
        base.max(far + back + 0.01)
    }

    /// Whether the action's SEC has the main end apart from `object` (a row between the main
    /// and a role bound to it that ends in N).
    fn leaves(&self, object: ObjectIndex) -> bool {
        let main_role = self.roles.ontology.role_named("main").map(|r| r.id);
        self.action.sec.rows.iter().any(|row| {
            let other = match (row.a, row.b) {
                (RoleRef::Role(r), other) | (other, RoleRef::Role(r)) if Some(r) == main_role => {
                    other
                }
                _ => return false,
            };
            row.cells.last() == Some(&Cell::N)
                && self.roles.binding.resolve(self.roles.scene, other) == Some(object)
        })
    }

    /// The TCP pose touching the main, ready for the primitive after the approach.
    fn contact(&self, m: &MoveStep) -> Result<Isometry3<f64>, PlanError> {
        let MoveStep {
            index,
            describe,
            target,
            next,
            mode,
            dir,
            ..
        } = *m;
        let c = self.centre(target);
        let grasp = matches!(next, Some(Primitive::Grasp(_)));
        match mode {
            Mode::Approach if grasp => {
                // The paper's grasp: p = 0, the TCP at the object.
                Ok(Isometry3::from_parts(
                    Translation3::from(c.coords),
                    tool_frame(&-*dir),
                ))
            }
            Mode::Approach => {
                let a = -*dir;
                let rotation = tool_frame(&a);
                self.slide_to(index, describe, target, c, &a, rotation)
            }
            Mode::Push => {
                let u = *dir;
                let rotation = tool_frame(&u);
                let support_top = self
                    .support(target)
                    .map_or(self.floor, |s| self.bounds(s).1.z);
                let face = support_top + self.options.push_clearance;
                let top = self.bounds(target).1.z;
                if top - face < PUSH_BITE {
                    return Err(PlanError::TooLowToPush {
                        step: index,
                        primitive: describe.to_string(),
                        object: self.world.id(target).to_string(),
                        support: self.support_name(target),
                        height_mm: (top - support_top) * 1000.0,
                        clearance_mm: self.options.push_clearance * 1000.0,
                        bite_mm: PUSH_BITE * 1000.0,
                    });
                }
                let z = c.z.max(face + self.options.hand.x);
                self.slide_to(
                    index,
                    describe,
                    target,
                    Point3::new(c.x, c.y, z),
                    &u,
                    rotation,
                )
            }
        }
    }

    /// Brings the hand, oriented by `rotation`, along `a` through `through` until it touches
    /// `target`.
    fn slide_to(
        &self,
        index: usize,
        describe: &str,
        target: ObjectIndex,
        through: Point3<f64>,
        a: &Unit<Vector3<f64>>,
        rotation: UnitQuaternion<f64>,
    ) -> Result<Isometry3<f64>, PlanError> {
        let (lo, hi) = self.bounds(target);
        let reach = (hi - lo).norm() + 2.0 * self.options.hand.norm() + 0.05;
        let start = Isometry3::from_parts(
            Translation3::from(through.coords - a.into_inner() * reach),
            rotation,
        );
        let hand = Placed {
            shape: self.hand.shape.as_ref(),
            pose: self.hand.pose(&start),
            name: "hand",
        };
        let hit = match self.placed(target) {
            Some(t) => cast(&hand, a, &t, 2.0 * reach)?,
            None => None,
        };
        let t = hit.ok_or_else(|| PlanError::NoContact {
            step: index,
            primitive: describe.to_string(),
            object: "hand".to_string(),
            target: self.world.id(target).to_string(),
        })?;
        Ok(Translation3::from(a.into_inner() * t) * start)
    }

    /// How far `held`, at `pose`, drops straight down before it rests on `onto`.
    fn drop_onto(
        &self,
        held: ObjectIndex,
        pose: &Isometry3<f64>,
        onto: ObjectIndex,
    ) -> Result<Option<f64>, PlanError> {
        let (Some(h), Some(t)) = (self.world.body(held), self.placed(onto)) else {
            return Ok(None);
        };
        let moving = Placed {
            shape: h.shape.as_ref(),
            pose: *pose,
            name: self.world.id(held),
        };
        cast(&moving, &-Vector3::z_axis(), &t, 10.0)
    }

    /// Where on top of `target` to set `held` down: over `target`'s middle (`middle`, the TCP
    /// there) when that spot is free, else the free spot on its top nearest to where `held` is
    /// now, on a 2 cm grid over `target`'s footprint. A spot is free when `held`, dropped there,
    /// lands on `target`, lies within its footprint and stays `place_gap` from every other
    /// object (a table holding cups). `middle` is returned when `target` has no body.
    fn spot_on_top(
        &self,
        held: ObjectIndex,
        middle: &Isometry3<f64>,
        offset: &Isometry3<f64>,
        target: ObjectIndex,
    ) -> Result<Isometry3<f64>, PlanError> {
        let (Some(h), Some(_)) = (self.world.body(held), self.world.body(target)) else {
            return Ok(*middle);
        };
        let (lo, hi) = self.bounds(target);
        let free = |above: &Isometry3<f64>| -> Result<bool, PlanError> {
            let Some(drop) = self.drop_onto(held, &(above * offset), target)? else {
                return Ok(false);
            };
            let placed = Translation3::from(-Vector3::z() * drop) * above * offset;
            let (plo, phi) = aabb(&h.shape, &placed);
            if plo.x < lo.x || plo.y < lo.y || phi.x > hi.x || phi.y > hi.y {
                return Ok(false);
            }
            let moving = Placed {
                shape: h.shape.as_ref(),
                pose: placed,
                name: self.world.id(held),
            };
            for other in self.world.objects().filter(|&x| x != held && x != target) {
                let Some(p) = self.placed(other) else {
                    continue;
                };
                if penetration(&moving, &p)? > self.options.penetration {
                    return Ok(false);
                }
                // Room is kept from what stands on the target's level, not from what lies
                // under it (the board a plate rests on).
                let above_top = self.bounds(other).1.z > hi.z + self.options.penetration;
                if above_top && super::world::distance(&moving, &p)? < self.options.place_gap {
                    return Ok(false);
                }
            }
            Ok(true)
        };
        if free(middle)? {
            return Ok(*middle);
        }
        // The grid over the footprint, nearest to the held object first (a short carry).
        let hc = self.centre(held);
        let step = 0.02;
        let (nx, ny) = (
            (((hi.x - lo.x) / step).floor() as usize).min(200),
            (((hi.y - lo.y) / step).floor() as usize).min(200),
        );
        let mut spots: Vec<(f64, f64, f64)> = (0..=nx)
            .flat_map(|i| (0..=ny).map(move |j| (i, j)))
            .map(|(i, j)| {
                let (x, y) = (lo.x + i as f64 * step, lo.y + j as f64 * step);
                ((x - hc.x).hypot(y - hc.y), x, y)
            })
            .collect();
        spots.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.total_cmp(&b.2))
        });
        // `middle` holds the held object's centre over the target's: shift it to (x, y).
        let c = self.centre(target);
        for (_, x, y) in spots {
            let above = Translation3::new(x - c.x, y - c.y, 0.0) * middle;
            if free(&above)? {
                return Ok(above);
            }
        }
        Err(PlanError::NoSpotOnTop {
            object: self.world.id(held).to_string(),
            target: self.world.id(target).to_string(),
        })
    }

    /// The spot beside `beside` on `onto` with the most room: one of 16 compass directions, at
    /// `place_gap` from it. Returns the TCP above the spot and the drop onto it.
    fn spot_beside(
        &self,
        held: ObjectIndex,
        tcp: &Isometry3<f64>,
        offset: &Isometry3<f64>,
        beside: ObjectIndex,
        onto: ObjectIndex,
    ) -> Result<(Isometry3<f64>, f64), PlanError> {
        let c = self.centre(beside);
        let hc = self.centre(held);
        let mut best: Option<(f64, Isometry3<f64>, f64)> = None;
        for u in compass() {
            let (Some(b), Some(h)) = (self.world.body(beside), self.world.body(held)) else {
                break;
            };
            let reach = extent(&b.shape, &b.pose, &c, &u) + extent(&h.shape, &h.pose, &hc, &-u);
            let spot = c.coords + u.into_inner() * (reach + self.options.place_gap);
            let above = Translation3::new(spot.x - hc.x, spot.y - hc.y, 0.0) * tcp;
            let Some(drop) = self.drop_onto(held, &(above * offset), onto)? else {
                continue;
            };
            let placed = Translation3::from(-Vector3::z() * drop) * above * offset;
            let moving = Placed {
                shape: h.shape.as_ref(),
                pose: placed,
                name: self.world.id(held),
            };
            let mut room = f64::INFINITY;
            let mut blocked = false;
            for other in self.world.objects().filter(|&x| x != held && x != onto) {
                let Some(p) = self.placed(other) else {
                    continue;
                };
                if penetration(&moving, &p)? > self.options.penetration {
                    blocked = true;
                    break;
                }
                room = room.min(super::world::distance(&moving, &p)?);
            }
            if blocked {
                continue;
            }
            if best.as_ref().is_none_or(|b| room > b.0 + 1e-9) {
                best = Some((room, above, drop));
            }
        }
        best.map(|(_, above, drop)| (above, drop))
            .ok_or_else(|| PlanError::NoPlaceSpot {
                object: self.world.id(held).to_string(),
                beside: self.world.id(beside).to_string(),
                support: self.world.id(onto).to_string(),
            })
    }

    /// Sweeps the hand and what it carries through the waypoints, in steps of at most
    /// `options.step`, against every other body.
    fn sweep(
        &self,
        index: usize,
        describe: &str,
        poses: &[Isometry3<f64>],
        carried: &[Carried],
        ignore: &Ignore,
    ) -> Result<(), PlanError> {
        let mut from = self.tcp;
        for (k, to) in poses.iter().enumerate() {
            let samples = match from {
                Some(f) => interpolate(&f, to, self.options.step),
                // Before the first pose the robot moves point-to-point from wherever it is.
                None => vec![*to],
            };
            for tcp in &samples {
                self.check(index, describe, k + 1, tcp, carried, ignore)?;
            }
            from = Some(*to);
        }
        Ok(())
    }

    fn check(
        &self,
        index: usize,
        describe: &str,
        segment: usize,
        tcp: &Isometry3<f64>,
        carried: &[Carried],
        ignore: &Ignore,
    ) -> Result<(), PlanError> {
        let is_carried = |o: ObjectIndex| carried.iter().any(|c| c.0 == o);
        let hand = Placed {
            shape: self.hand.shape.as_ref(),
            pose: self.hand.pose(tcp),
            name: "hand",
        };
        let mut movers = vec![(hand, "hand".to_string(), &ignore.hand)];
        for &(o, offset) in carried {
            if let Some(b) = self.world.body(o) {
                movers.push((
                    Placed {
                        shape: b.shape.as_ref(),
                        pose: tcp * offset,
                        name: self.world.id(o),
                    },
                    format!("carried object `{}`", self.world.id(o)),
                    &ignore.carried,
                ));
            }
        }
        for (mover, name, ignored) in &movers {
            for other in self.world.objects() {
                if is_carried(other) || ignored.contains(&other) {
                    continue;
                }
                let Some(p) = self.placed(other) else {
                    continue;
                };
                let depth = penetration(mover, &p)?;
                if depth > self.options.penetration {
                    return Err(PlanError::Collision {
                        step: index,
                        primitive: describe.to_string(),
                        segment,
                        moving: name.clone(),
                        obstacle: self.world.id(other).to_string(),
                        depth_mm: depth * 1000.0,
                        tried: 1,
                    });
                }
            }
        }
        Ok(())
    }
}

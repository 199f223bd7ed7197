//! The scene's geometry as the planner and the simulator see it: one convex body per object,
//! the hand box, and the parry3d queries on them (f64 outside, parry's f32 inside).

use nalgebra::{Isometry3, Point3, Translation3, Unit, Vector3};
use parry3d::query::{self, ShapeCastOptions};
use parry3d::shape::{Shape, SharedShape};

use super::PlanError;
use crate::scene::{ObjectIndex, Scene};

/// An object's shape and its pose in the scene frame.
#[derive(Clone)]
pub struct Body {
    /// The shape, in the object's frame.
    pub shape: SharedShape,
    /// The object's pose in the scene frame.
    pub pose: Isometry3<f64>,
}

impl std::fmt::Debug for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Body")
            .field("shape", &self.shape.shape_type())
            .field("pose", &self.pose)
            .finish()
    }
}

/// The bodies of a scene, indexed like its objects; objects without geometry have none and
/// never collide.
#[derive(Clone, Debug)]
pub struct World {
    ids: Vec<String>,
    bodies: Vec<Option<Body>>,
}

impl World {
    /// A world with the scene's objects and no geometry yet.
    pub fn new(scene: &Scene) -> World {
        World {
            ids: scene.objects().iter().map(|o| o.id.clone()).collect(),
            bodies: vec![None; scene.len()],
        }
    }

    /// The bodies of a shaped scene: every object with a shape and a pose (objects without
    /// geometry get no body). A cylinder's local turn (parry stands cylinders on y) is folded
    /// into its pose, so that queries stay on parry's convex fast paths.
    pub fn from_scene(scene: &Scene) -> World {
        let mut world = World::new(scene);
        for o in scene.indices() {
            if let Some((shape, pose)) = scene.geometry(o) {
                let (offset, part) = shape.parry_part();
                let pose = match offset {
                    Some(offset) => pose * offset.cast::<f64>(),
                    None => *pose,
                };
                world.set(o, part, pose);
            }
        }
        world
    }

    /// Gives an object a body.
    pub(crate) fn set(&mut self, object: ObjectIndex, shape: SharedShape, pose: Isometry3<f64>) {
        if let Some(slot) = self.bodies.get_mut(object.get()) {
            *slot = Some(Body { shape, pose });
        }
    }

    /// An object's body, if it has one.
    pub(crate) fn body(&self, object: ObjectIndex) -> Option<&Body> {
        self.bodies.get(object.get()).and_then(Option::as_ref)
    }

    /// An object's id.
    pub(crate) fn id(&self, object: ObjectIndex) -> &str {
        self.ids.get(object.get()).map_or("?", String::as_str)
    }

    /// Every object that has a body, in index order.
    pub(crate) fn objects(&self) -> impl Iterator<Item = ObjectIndex> + '_ {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.is_some())
            .map(|(i, _)| ObjectIndex(i as u32))
    }

    /// The object's body, or an error naming it and its role.
    pub(crate) fn require(&self, object: ObjectIndex, role: &str) -> Result<&Body, PlanError> {
        self.body(object).ok_or_else(|| PlanError::NoShape {
            object: self.id(object).to_string(),
            role: role.to_string(),
        })
    }

    /// The lowest point of every body: the table plane objects fall onto when nothing is below.
    pub(crate) fn floor(&self) -> f64 {
        let floor = self
            .objects()
            .filter_map(|o| self.body(o))
            .map(|b| aabb(&b.shape, &b.pose).0.z)
            .fold(f64::INFINITY, f64::min);
        if floor.is_finite() { floor } else { 0.0 }
    }

    /// The highest point of every body except `except` (the floor when there is none).
    pub(crate) fn top(&self, except: &[ObjectIndex]) -> f64 {
        self.objects()
            .filter(|o| !except.contains(o))
            .filter_map(|o| self.body(o))
            .map(|b| aabb(&b.shape, &b.pose).1.z)
            .fold(self.floor(), f64::max)
    }

    /// Moves an object.
    pub(crate) fn set_pose(&mut self, object: ObjectIndex, pose: Isometry3<f64>) {
        if let Some(Some(body)) = self.bodies.get_mut(object.get()) {
            body.pose = pose;
        }
    }
}

/// The hand: a box behind the TCP, tool z from −2·hz to 0.
#[derive(Clone)]
pub struct Hand {
    /// The box.
    pub shape: SharedShape,
    /// The box's centre in the tool frame.
    pub offset: Isometry3<f64>,
}

impl Hand {
    /// The hand box with these half extents.
    pub fn new(half: &Vector3<f64>) -> Hand {
        Hand {
            shape: SharedShape::cuboid(half.x as f32, half.y as f32, half.z as f32),
            offset: Isometry3::translation(0.0, 0.0, -half.z),
        }
    }

    /// The box's pose for a TCP pose.
    pub fn pose(&self, tcp: &Isometry3<f64>) -> Isometry3<f64> {
        tcp * self.offset
    }
}

fn f32_iso(iso: &Isometry3<f64>) -> Isometry3<f32> {
    iso.cast::<f32>()
}

/// The axis-aligned box of a shape at a pose: (min, max).
pub fn aabb(shape: &SharedShape, pose: &Isometry3<f64>) -> (Point3<f64>, Point3<f64>) {
    let b = shape.compute_aabb(&f32_iso(pose));
    (b.mins.cast::<f64>(), b.maxs.cast::<f64>())
}

/// The centre of a shape's axis-aligned box.
pub fn centre(shape: &SharedShape, pose: &Isometry3<f64>) -> Point3<f64> {
    let (lo, hi) = aabb(shape, pose);
    nalgebra::center(&lo, &hi)
}

/// How far a convex shape reaches from `from` along the unit `dir`.
pub fn extent(
    shape: &SharedShape,
    pose: &Isometry3<f64>,
    from: &Point3<f64>,
    dir: &Unit<Vector3<f64>>,
) -> f64 {
    match shape.as_support_map() {
        Some(map) => {
            let p = map.support_point(&f32_iso(pose), &dir.into_inner().cast::<f32>());
            (p.cast::<f64>() - from).dot(dir)
        }
        None => {
            let (lo, hi) = aabb(shape, pose);
            let corners = (0..8).map(|i| {
                Point3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            });
            corners
                .map(|c| (c - from).dot(dir))
                .fold(f64::NEG_INFINITY, f64::max)
        }
    }
}

/// A shape placed somewhere, with a name for messages.
#[derive(Clone, Copy)]
pub struct Placed<'a> {
    /// The shape.
    pub shape: &'a dyn Shape,
    /// Its pose.
    pub pose: Isometry3<f64>,
    /// Who it is, for errors.
    pub name: &'a str,
}

fn unsupported(a: &Placed, b: &Placed) -> PlanError {
    PlanError::Unsupported {
        a: a.name.to_string(),
        b: b.name.to_string(),
    }
}

/// How much of a pushed object's side the hand's face must cover (metres): less is a graze of
/// its top edge, which moves nothing. The planner refuses such a push and verification fails it.
pub const PUSH_BITE: f64 = 0.005;

/// How deep two shapes overlap (0 when apart or just touching).
pub fn penetration(a: &Placed, b: &Placed) -> Result<f64, PlanError> {
    let contact = query::contact(&f32_iso(&a.pose), a.shape, &f32_iso(&b.pose), b.shape, 0.0)
        .map_err(|_| unsupported(a, b))?;
    Ok(contact.map_or(0.0, |c| f64::from(-c.dist).max(0.0)))
}

/// Within this distance (metres) [`distance`] asks parry's contact query, not its distance
/// query.
const CONTACT_REACH: f32 = 0.05;

/// The distance between two shapes (0 when they overlap).
///
/// Near ones are measured with parry's contact query, as scenes derive their contacts: its
/// distance query (GJK) is wrong for flush faces — a knife box standing exactly on its holder
/// box reads as 5 cm apart in f32, where the contact query gives 0. Shapes farther apart than
/// [`CONTACT_REACH`] get the distance query, never less than that reach.
pub fn distance(a: &Placed, b: &Placed) -> Result<f64, PlanError> {
    let (pa, pb) = (f32_iso(&a.pose), f32_iso(&b.pose));
    match query::contact(&pa, a.shape, &pb, b.shape, CONTACT_REACH) {
        Ok(Some(c)) => Ok(f64::from(c.dist.max(0.0))),
        Ok(None) => query::distance(&pa, a.shape, &pb, b.shape)
            .map(|d| f64::from(d.max(CONTACT_REACH)))
            .map_err(|_| unsupported(a, b)),
        Err(_) => Err(unsupported(a, b)),
    }
}

/// How far `a` can move along the unit `dir` (at most `max`) before it touches `b`; `None` if it
/// never does within `max`. Shapes already touching give 0.
pub fn cast(
    a: &Placed,
    dir: &Unit<Vector3<f64>>,
    b: &Placed,
    max: f64,
) -> Result<Option<f64>, PlanError> {
    let options = ShapeCastOptions {
        max_time_of_impact: max as f32,
        target_distance: 0.0,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    let hit = query::cast_shapes(
        &f32_iso(&a.pose),
        &dir.into_inner().cast::<f32>(),
        a.shape,
        &f32_iso(&b.pose),
        &Vector3::zeros(),
        b.shape,
        options,
    )
    .map_err(|_| unsupported(a, b))?;
    Ok(hit.map(|h| f64::from(h.time_of_impact)))
}

/// `pose` moved by `v` (scene frame).
pub fn shifted(pose: &Isometry3<f64>, v: &Vector3<f64>) -> Isometry3<f64> {
    Translation3::from(*v) * pose
}

/// The straight path from `a` to `b` in steps of at most `step` metres and 5°: the poses after
/// each step (`b` last; `a` itself not included).
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, step: f64) -> Vec<Isometry3<f64>> {
    let length = (b.translation.vector - a.translation.vector).norm();
    let angle = a.rotation.angle_to(&b.rotation);
    let n = ((length / step)
        .ceil()
        .max((angle / 5f64.to_radians()).ceil()))
    .max(1.0);
    // n is bounded by the scene's size over the step; far beyond a million steps something is off.
    let n = n.min(1e6) as usize;
    (1..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let p = a.translation.vector.lerp(&b.translation.vector, t);
            let r = a
                .rotation
                .try_slerp(&b.rotation, t, 1e-9)
                .unwrap_or(b.rotation);
            Isometry3::from_parts(Translation3::from(p), r)
        })
        .collect()
}

/// Lets go of `object`: it settles straight down (see [`settle`]), and what rode on it
/// (`riders`, taken) moves with it by the same shift.
pub fn set_down(
    world: &mut World,
    object: ObjectIndex,
    floor: f64,
    allowance: f64,
    riders: &mut Vec<(ObjectIndex, Isometry3<f64>)>,
) -> Result<(), PlanError> {
    let before = world.body(object).map(|b| b.pose);
    let settled = settle(world, object, floor, allowance)?;
    world.set_pose(object, settled);
    if let Some(before) = before {
        let shift = settled * before.inverse();
        for (y, _) in std::mem::take(riders) {
            if let Some(b) = world.body(y) {
                let pose = shift * b.pose;
                world.set_pose(y, pose);
            }
        }
    }
    Ok(())
}

/// Where `object` comes to rest when it falls straight down (−z) from its pose: on the first
/// body below it (one whose top is not above the object's bottom and whose box overlaps it in
/// x and y), or on the table plane at `floor`. An object already resting stays.
pub fn settle(
    world: &World,
    object: ObjectIndex,
    floor: f64,
    tolerance: f64,
) -> Result<Isometry3<f64>, PlanError> {
    let Some(body) = world.body(object) else {
        return Ok(Isometry3::identity());
    };
    let (lo, hi) = aabb(&body.shape, &body.pose);
    let mut fall = (lo.z - floor).max(0.0);
    let down = -Vector3::z_axis();
    let moving = Placed {
        shape: body.shape.as_ref(),
        pose: body.pose,
        name: world.id(object),
    };
    for other in world.objects().filter(|&o| o != object) {
        let Some(b) = world.body(other) else { continue };
        let (olo, ohi) = aabb(&b.shape, &b.pose);
        let below = ohi.z <= lo.z + tolerance;
        let overlaps = olo.x < hi.x && ohi.x > lo.x && olo.y < hi.y && ohi.y > lo.y;
        if !(below && overlaps) {
            continue;
        }
        let target = Placed {
            shape: b.shape.as_ref(),
            pose: b.pose,
            name: world.id(other),
        };
        if let Some(t) = cast(&moving, &down, &target, fall + tolerance)? {
            fall = fall.min(t);
        }
    }
    Ok(shifted(&body.pose, &(down.into_inner() * fall)))
}

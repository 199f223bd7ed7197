//! Contacts and supports derived from shapes (parry3d), the rules of `docs/scenes.md`:
//!
//! - **touch**: two shapes touch when parry's distance between them is at most the tolerance.
//! - **support**: B supports A when they touch, the contact normal from B towards A lies within
//!   [`SUPPORT_CONE_DEG`] of the scene's up (+z unless the file says otherwise), and A's lowest
//!   point is not below B's middle height, heights measured along up. The second condition makes
//!   the relation antisymmetric and acyclic (A above B's middle and B above A's middle cannot
//!   both hold), so derived supports never form a cycle.
//! - **choice**: of several supporting candidates, A rests on the one under the largest part of
//!   its footprint (the area where their world bounding boxes overlap seen from above, i.e.
//!   projected along up), then the higher one, then the first in file order.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Isometry3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::query;
use parry3d::shape::SharedShape;

use super::Shape;

/// Half-angle (degrees) of the cone around up in which a supporting contact's normal lies.
pub const SUPPORT_CONE_DEG: f64 = 30.0;

/// A shape placed in the scene, ready for parry queries.
pub(crate) struct Placed {
    shape: SharedShape,
    /// The pose of `shape` (the object's pose with the shape's own offset folded in).
    pose: Isometry3<f32>,
    /// World bounding box, for the broad phase and footprints.
    aabb: Aabb,
    /// Lowest and highest height along the scene's up.
    height: (f64, f64),
}

impl Placed {
    /// `shape` at `pose`, its heights measured along the unit vector `up`.
    pub(crate) fn new(shape: &Shape, pose: &Isometry3<f64>, up: &Vector3<f64>) -> Placed {
        let (offset, parry) = shape.parry_part();
        let object: Isometry3<f32> = pose.cast::<f32>();
        let placed = match offset {
            Some(offset) => object * offset,
            None => object,
        };
        Placed {
            aabb: parry.compute_aabb(&placed),
            shape: parry,
            pose: placed,
            height: shape.height_range(pose, up),
        }
    }
}

/// Two placed shapes within the tolerance of each other.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Touch {
    /// Signed distance (negative: they interpenetrate by that much).
    pub distance: f64,
    /// Unit contact normal pointing from the first shape towards the second.
    pub normal: Vector3<f64>,
}

/// Step (metres) of the finite differences that give the contact normal.
const NORMAL_STEP: f32 = 1e-3;

/// The contact between `a` and `b` if they are at most `tolerance` apart; `up` is the normal
/// where the distance has no gradient.
///
/// The normal is the gradient of the signed distance with respect to moving `b`, by central
/// differences, not parry's contact normal: for shapes that touch exactly (a jar standing on a
/// pedestal, distance 0) parry's GJK normal is arbitrary, while the distance itself is exact.
/// On a face the gradient is the face normal; beside a box it is horizontal.
fn touch(a: &Placed, b: &Placed, tolerance: f64, up: &Vector3<f64>) -> Option<Touch> {
    if !aabbs_within(&a.aabb, &b.aabb, tolerance) {
        return None;
    }
    let distance = signed_distance(a, b, Vector3::zeros(), tolerance as f32)?;
    let prediction = tolerance as f32 + 2.0 * NORMAL_STEP;
    let mut gradient = Vector3::zeros();
    for axis in 0..3 {
        let mut step = Vector3::zeros();
        step[axis] = NORMAL_STEP;
        let ahead = signed_distance(a, b, step, prediction)?;
        let behind = signed_distance(a, b, -step, prediction)?;
        gradient[axis] = (ahead - behind) / (2.0 * f64::from(NORMAL_STEP));
    }
    let normal = gradient.try_normalize(1e-6).unwrap_or(*up);
    Some(Touch { distance, normal })
}

/// parry's signed distance (negative: penetration depth) with `b` moved by `shift`, when it is
/// at most `prediction`.
fn signed_distance(a: &Placed, b: &Placed, shift: Vector3<f32>, prediction: f32) -> Option<f64> {
    let moved = Isometry3::from_parts((b.pose.translation.vector + shift).into(), b.pose.rotation);
    // Only convex primitives reach here (cylinder offsets are folded into the pose), which parry
    // supports in every combination; `Unsupported` cannot happen. parry's contact query misses
    // some exactly touching configurations (a box slid along a cylinder it touches); its
    // distance query (0 for interpenetrating shapes) catches those.
    let contact = query::contact(
        &a.pose,
        a.shape.as_ref(),
        &moved,
        b.shape.as_ref(),
        prediction,
    )
    .ok()
    .flatten();
    match contact {
        Some(contact) => Some(f64::from(contact.dist)),
        None => query::distance(&a.pose, a.shape.as_ref(), &moved, b.shape.as_ref())
            .ok()
            .filter(|&d| d <= prediction)
            .map(f64::from),
    }
}

/// The signed distance (negative: they interpenetrate by that much) of every pair of `placed`
/// at most `within` apart, `(a, b)` with `a < b`, ascending: the pairs [`Touching::find`] sees
/// at a tolerance of `within`.
pub(crate) fn pairs_within(placed: &[Placed], within: f64) -> Vec<((usize, usize), f64)> {
    let mut pairs = Vec::new();
    for a in 0..placed.len() {
        for b in a + 1..placed.len() {
            if !aabbs_within(&placed[a].aabb, &placed[b].aabb, within) {
                continue;
            }
            if let Some(d) =
                signed_distance(&placed[a], &placed[b], Vector3::zeros(), within as f32)
            {
                pairs.push(((a, b), d));
            }
        }
    }
    pairs
}

/// The distance between two placed shapes (0 when they interpenetrate).
pub(crate) fn distance(a: &Placed, b: &Placed) -> f64 {
    query::distance(&a.pose, a.shape.as_ref(), &b.pose, b.shape.as_ref())
        .map_or(f64::INFINITY, f64::from)
}

fn aabbs_within(a: &Aabb, b: &Aabb, margin: f64) -> bool {
    let m = margin as f32;
    (0..3).all(|i| a.mins[i] - m <= b.maxs[i] && b.mins[i] - m <= a.maxs[i])
}

/// Every touching pair of a set of placed shapes.
pub(crate) struct Touching {
    /// `(a, b)` with `a < b`; the normal points from `a` towards `b`.
    pairs: BTreeMap<(usize, usize), Touch>,
    /// The scene's up, unit length.
    up: Vector3<f64>,
}

/// Two shapes interpenetrate by more than the tolerance: `(a, b, depth)`, `a < b`.
pub(crate) struct Overlap(pub usize, pub usize, pub f64);

impl Touching {
    /// The pairs of `placed` at most `tolerance` apart, in a scene whose up is the unit vector
    /// `up`. Scenes have tens of objects; the bounding-box test in [`touch`] keeps the
    /// quadratic loop cheap.
    pub(crate) fn find(
        placed: &[Placed],
        tolerance: f64,
        up: Vector3<f64>,
    ) -> Result<Touching, Overlap> {
        let mut pairs = BTreeMap::new();
        for a in 0..placed.len() {
            for b in a + 1..placed.len() {
                let Some(t) = touch(&placed[a], &placed[b], tolerance, &up) else {
                    continue;
                };
                if t.distance < -tolerance {
                    return Err(Overlap(a, b, -t.distance));
                }
                pairs.insert((a, b), t);
            }
        }
        Ok(Touching { pairs, up })
    }

    /// Why `lower` does not support `upper` given their contact (normal from `lower` towards
    /// `upper`), or `None` when it does.
    pub(crate) fn not_a_support(
        &self,
        lower: &Placed,
        upper: &Placed,
        touch: &Touch,
    ) -> Option<String> {
        let angle = touch
            .normal
            .dot(&self.up)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        if angle > SUPPORT_CONE_DEG {
            return Some(format!(
                "their contact is {angle:.0}° from up (a support's is within {SUPPORT_CONE_DEG:.0}°)"
            ));
        }
        let middle = (lower.height.0 + lower.height.1) / 2.0;
        if upper.height.0 < middle {
            return Some(format!(
                "its lowest point ({:.3} m) is below the middle of the support ({middle:.3} m)",
                upper.height.0
            ));
        }
        None
    }

    /// The contact between `from` and `to`, its normal pointing from `from` towards `to`.
    pub(crate) fn between(&self, from: usize, to: usize) -> Option<Touch> {
        self.pairs
            .get(&(from.min(to), from.max(to)))
            .map(|t| Touch {
                normal: if from < to { t.normal } else { -t.normal },
                ..*t
            })
    }

    /// The touching pairs `(a, b)`, `a < b`, ascending.
    pub(crate) fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.pairs.keys().copied()
    }

    /// What `upper` rests on by the rules of the module docs, leaving out the pairs in
    /// `side_only` (`(a, b)`, `a < b`).
    pub(crate) fn support_of(
        &self,
        placed: &[Placed],
        upper: usize,
        side_only: &BTreeSet<(usize, usize)>,
    ) -> Option<usize> {
        let key = |s: usize| {
            (
                footprint_overlap(&placed[upper], &placed[s], &self.up),
                placed[s].height.1,
            )
        };
        self.pairs()
            .filter_map(|(a, b)| match (a == upper, b == upper) {
                (true, _) => Some(b),
                (_, true) => Some(a),
                _ => None,
            })
            .filter(|&s| !side_only.contains(&(upper.min(s), upper.max(s))))
            .filter(|&s| {
                self.between(s, upper)
                    .is_some_and(|t| self.not_a_support(&placed[s], &placed[upper], &t).is_none())
            })
            .max_by(|&x, &y| {
                let (kx, ky) = (key(x), key(y));
                kx.0.total_cmp(&ky.0)
                    .then(kx.1.total_cmp(&ky.1))
                    // The first in file order wins a tie: reversed, since max_by keeps the last.
                    .then(y.cmp(&x))
            })
    }
}

/// The area (m²) where the bounding boxes of `a` and `b` overlap seen from above: the box where
/// they intersect, projected along the unit vector `up` (for +z, its x-extent times its
/// y-extent).
fn footprint_overlap(a: &Placed, b: &Placed, up: &Vector3<f64>) -> f64 {
    let side = |i: usize| {
        f64::from(
            (a.aabb.maxs[i].min(b.aabb.maxs[i]) - a.aabb.mins[i].max(b.aabb.mins[i])).max(0.0),
        )
    };
    let (x, y, z) = (side(0), side(1), side(2));
    // A box's shadow along `up`: each face's area weighted by how squarely it faces up (exactly
    // x * y for +z).
    up.x.abs() * y * z + up.y.abs() * x * z + up.z.abs() * x * y
}

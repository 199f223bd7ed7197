//! A scene from a segmented point cloud: one object per label, supports and contacts from the
//! points (rules in `docs/scenes.md`, "Scenes from point clouds").
//!
//! 1. Per segment, non-finite points are dropped and the rest voxel-downsampled
//!    ([`CloudOptions::voxel`], 7.5 mm, as LCCP); an empty segment is an error naming its label.
//! 2. All voxels go into one hash grid with cells of the contact distance, so each voxel is
//!    compared only with the voxels of its neighbouring cells, never with all points.
//! 3. Two segments touch when their closest voxel pair is within
//!    [`CloudOptions::contact_distance`] (2 voxels). Their contact direction is the mean of the
//!    differences over every voxel pair within that distance.
//! 4. B supports A when B lies *under A's base* (heights along [`CloudOptions::up`]): A's base
//!    is its voxels within one voxel of its lowest; a base voxel rests on B when B has voxels
//!    within [`CloudOptions::contact_distance`] of it across (in the plane perpendicular to up)
//!    whose heights lie between [`CloudOptions::support_drop`] below it and half a voxel above
//!    it. B can support A when at least [`CloudOptions::support_share`] of A's base rests on it
//!    and B's lowest voxel is lower than A's (a bin's floor reaches under its contents; the
//!    supports stay a forest). Of several candidates A takes a support before a flat neighbour
//!    at the level of its base: B *holds* A when B is clearly lower than the base (its mean
//!    rise under the base voxels below minus half a voxel) or A's base centre lies within a
//!    voxel of the convex hull, across up, of B's voxels under the base (statics: an object
//!    stands on what is under its centre of mass; a second tile beside a tile is under part of
//!    its base, on one side only). Then the one closest under its base (the highest, by more
//!    than a millimetre), then the one its base rests on most, then the lower label. An object
//!    with no support is a root.
//!
//!    This holds where a rule on mean contact directions does not: in a single view the table
//!    is seen only in front of an object (the mean leans towards the camera), a thin, noisy
//!    plane puts an object's lowest points below the plane's middle, and a ball's visible
//!    points end a few centimetres above the table it stands on.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Point3, Vector3};

use super::{Location, Object, ObjectIndex, Parts, Scene, SceneError, SceneErrorKind, Shape};
use crate::cloud::{LabelNames, LabelledCloud};
use secc_geometry::{PointGrid, voxel_downsample};
use secc_model::loc::Loc;

/// How [`Scene::from_cloud`] reads a cloud. Lengths in the cloud's units (metres for PCL).
#[derive(Clone, Debug, PartialEq)]
pub struct CloudOptions {
    /// The scene's name (reports, DOT) and what errors call it. Default `cloud`.
    pub name: String,
    /// Voxel edge for downsampling each segment. Default 0.0075.
    pub voxel: f64,
    /// Two segments touch when a voxel of one is this close to a voxel of the other.
    /// Default 0.015 (2 voxels).
    pub contact_distance: f64,
    /// The up direction of the cloud's frame (any length > 0). Default +z.
    pub up: Vector3<f64>,
    /// The share of an object's base that must rest on a segment for it to be the object's
    /// support (default 0.25: in a single view the table is seen around part of the base only).
    pub support_share: f64,
    /// How far below an object's lowest voxels its support may lie (default 0.04): a single
    /// view hides the underside of a round object — a ball of radius R seen θ below the
    /// horizontal shows nothing lower than R(1 − cos θ), 2–3 cm for a 4 cm ball seen 60–70° down.
    /// The price: an object held that close over a surface reads as resting on it.
    pub support_drop: f64,
    /// Labels that are not objects (e.g. 0 for "unsegmented" in some pipelines). Default none.
    pub ignore_labels: BTreeSet<u32>,
    /// Give every object the convex hull of its voxels as its shape (identity pose), which
    /// planning and simulated execution need; the touch graph does not. Default true.
    pub shapes: bool,
}

impl Default for CloudOptions {
    fn default() -> Self {
        CloudOptions {
            name: "cloud".into(),
            voxel: 0.0075,
            contact_distance: 0.015,
            up: Vector3::z(),
            support_share: 0.25,
            support_drop: 0.04,
            ignore_labels: BTreeSet::new(),
            shapes: true,
        }
    }
}

impl CloudOptions {
    /// Parses an up direction as a command line gives it: an axis (`z`, `+z`, `-y`, ...) or three
    /// comma-separated numbers (`0,-1,0`). The length is not checked here: [`Scene::from_cloud`]
    /// rejects a zero vector. The error is at `--up`, the flag that gives the text.
    pub fn parse_up(text: &str) -> Result<Vector3<f64>, SceneError> {
        let bad = || {
            SceneError::new(
                SceneErrorKind::BadCloudOption {
                    option: "up",
                    value: text.to_string(),
                    expected: "an axis (`x`, `+y`, `-z`, ...) or three numbers `x,y,z`",
                },
                Loc::file("--up"),
            )
        };
        let trimmed = text.trim();
        let (sign, axis) = match trimmed.strip_prefix('-') {
            Some(rest) => (-1.0, rest),
            None => (1.0, trimmed.strip_prefix('+').unwrap_or(trimmed)),
        };
        let unit = match axis.to_ascii_lowercase().as_str() {
            "x" => Some(Vector3::x()),
            "y" => Some(Vector3::y()),
            "z" => Some(Vector3::z()),
            _ => None,
        };
        if let Some(unit) = unit {
            return Ok(unit * sign);
        }
        let numbers: Vec<f64> = trimmed
            .split(',')
            .map(|n| n.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        match numbers.as_slice() {
            [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
            _ => Err(bad()),
        }
    }

    /// The up direction, unit length, once every option is in range; an error is at the
    /// cloud (`name`), the option named in its message.
    fn check(&self) -> Result<Vector3<f64>, SceneError> {
        let bad = |option: &'static str, value: String, expected: &'static str| {
            Err(SceneError::new(
                SceneErrorKind::BadCloudOption {
                    option,
                    value,
                    expected,
                },
                Loc::file(&self.name),
            ))
        };
        let length = |x: f64| x.is_finite() && x > 0.0;
        if !length(self.voxel) {
            return bad("voxel", self.voxel.to_string(), "a length > 0");
        }
        if !length(self.contact_distance) {
            return bad(
                "contact_distance",
                self.contact_distance.to_string(),
                "a length > 0",
            );
        }
        if !(self.support_share.is_finite()
            && self.support_share > 0.0
            && self.support_share <= 1.0)
        {
            return bad(
                "support_share",
                self.support_share.to_string(),
                "a share greater than 0 and at most 1",
            );
        }
        match self.up.try_normalize(1e-12) {
            Some(up) if up.iter().all(|c| c.is_finite()) => Ok(up),
            _ => bad(
                "up",
                format!("[{}, {}, {}]", self.up.x, self.up.y, self.up.z),
                "a direction [x, y, z] of length > 0",
            ),
        }
    }
}

/// A downsampled segment.
struct Segment {
    label: u32,
    voxels: Vec<Point3<f64>>,
    /// Lowest and highest voxel along up.
    height: (f64, f64),
}

/// What the voxels of two segments have in common: the close pairs.
#[derive(Default)]
struct Closeness {
    pairs: usize,
}

pub(super) fn from_cloud(
    cloud: &LabelledCloud,
    names: &LabelNames,
    options: &CloudOptions,
) -> Result<Scene, SceneError> {
    let up = options.check()?;
    if cloud.points.len() != cloud.labels.len() {
        return Err(SceneError::new(
            SceneErrorKind::RaggedCloud {
                points: cloud.points.len(),
                labels: cloud.labels.len(),
            },
            Loc::file(&options.name),
        ));
    }
    let segments = segments(cloud, names, options, &up)?;
    let objects = objects(&segments, names, &up, options.voxel, options.shapes)?;
    let closeness = closeness(&segments, options.contact_distance);
    let supports = supports(&segments, &up, options);
    let contacts: Vec<(ObjectIndex, ObjectIndex)> = closeness
        .keys()
        .map(|&(s, t)| (ObjectIndex(s as u32), ObjectIndex(t as u32)))
        .filter(|&(s, t)| supports[s.get()] != Some(t) && supports[t.get()] != Some(s))
        .collect();
    Ok(Scene::assemble(
        Parts {
            name: options.name.clone(),
            objects,
            supports,
            contacts,
            tolerance: options.contact_distance,
            tools: None,
            up,
        },
        &options.name,
    ))
}

/// Each segment's support (see step 4 of the module docs).
fn supports(
    segments: &[Segment],
    up: &Vector3<f64>,
    options: &CloudOptions,
) -> Vec<Option<ObjectIndex>> {
    use rayon::prelude::*;
    let mut all: Vec<Point3<f64>> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        all.extend_from_slice(&s.voxels);
        owner.resize(all.len(), i);
    }
    let window = BaseWindow::of(options);
    // Cells as wide as the window: its box around a base voxel covers a few dozen of them.
    let grid = PointGrid::new(&all, options.contact_distance);
    // One grid query per base voxel finds every segment near it and how it lies there, so
    // the cost is linear in voxels whatever the number of segments around (10^5 one-point
    // segments once made a query per voxel per nearby segment).
    let evidence: Vec<(usize, usize, Rest)> = segments
        .par_iter()
        .enumerate()
        .flat_map_iter(|(upper, segment)| {
            window
                // A support reaches lower than what it holds (a bin's floor under its
                // contents), which also keeps the supports a forest.
                .rests(upper, segment, &grid, &owner, up, options, |lower| {
                    segment.height.0 > segments[lower].height.0
                })
                .into_iter()
                .map(move |(lower, rest)| (upper, lower, rest))
        })
        .collect();
    let mut supports: Vec<Option<ObjectIndex>> = vec![None; segments.len()];
    let mut best: Vec<Option<Rest>> = vec![None; segments.len()];
    // Pairs are in (upper, lower) order, so of equals the lower label, met first, stays.
    for (upper, lower, rest) in evidence {
        // No rest without a base voxel on it: `base` counts at least the voxel that found the
        // lower segment and `support_share` is > 0 (checked), so no rests is never enough.
        let enough = rest.rests as f64 >= options.support_share * rest.base as f64;
        if enough && best[upper].as_ref().is_none_or(|b| rest.beats(b)) {
            best[upper] = Some(rest);
            supports[upper] = Some(ObjectIndex(lower as u32));
        }
    }
    supports
}

/// How an object's base rests on one segment.
#[derive(Clone, Copy, Debug)]
struct Rest {
    /// Base voxels resting on the segment.
    rests: usize,
    /// All base voxels.
    base: usize,
    /// Mean height (along up) of the segment's voxels under those base voxels, relative to
    /// them: the closest support under the base is the one it stands on (a plate on a table
    /// holds the apple, not the table a centimetre lower).
    rise: f64,
    /// Whether the segment is a support rather than a flat neighbour at the level of the base:
    /// it is clearly lower than the base (its mean rise below minus half a voxel: the bricks
    /// under a board), or the base's centre lies over it (within [`BaseWindow::centred`] of the
    /// convex hull, across up, of its voxels under the base: statics, an object stands on what
    /// is under its centre of mass). A second tile beside a tile is neither.
    holds: bool,
}

impl Rest {
    /// Whether this support is a better one than `other`: a support before a neighbour, then
    /// higher under the base (by more than a millimetre), then more of the base on it.
    fn beats(&self, other: &Rest) -> bool {
        if self.holds != other.holds {
            return self.holds;
        }
        if (self.rise - other.rise).abs() > 1e-3 {
            return self.rise > other.rise;
        }
        self.rests > other.rests
    }
}

/// Where a support's voxels must lie relative to a base voxel: within `across` of it in the
/// plane perpendicular to up, from `below` under it to `level` over it.
struct BaseWindow {
    across: f64,
    below: f64,
    level: f64,
    /// How far outside the hull of its support's voxels a base's centre may lie (see
    /// [`Rest::holds`]): in a single view the support is seen only in front of the base.
    centred: f64,
}

impl BaseWindow {
    /// The window the options give: `contact_distance` across, `support_drop` below, half a
    /// voxel above; a base's centre may lie a voxel outside its support's hull.
    fn of(options: &CloudOptions) -> BaseWindow {
        BaseWindow {
            across: options.contact_distance,
            below: options.support_drop,
            level: options.voxel / 2.0,
            centred: options.voxel,
        }
    }

    /// The axis-aligned box around the window of base voxel `v`: a cylinder of radius `across`
    /// about `up` (a unit vector), from `below` under `v` to `level` over it.
    fn bounds(&self, v: &Point3<f64>, up: &Vector3<f64>) -> (Point3<f64>, Point3<f64>) {
        let centre = v + up * ((self.level - self.below) / 2.0);
        let half_height = (self.level + self.below) / 2.0;
        // Along axis k the cylinder reaches its half height times |up_k| plus its radius
        // times the axis's share perpendicular to up; a hair more keeps points on its rim.
        let half = up.map(|u| {
            let reach = half_height * u.abs() + self.across * (1.0 - u * u).max(0.0).sqrt();
            reach * (1.0 + 1e-9) + 1e-12
        });
        (centre - half, centre + half)
    }

    /// How `upper`'s base rests on each segment `lower` that has a voxel in the window of one
    /// of its base voxels and that `may_hold` accepts, in label order.
    #[allow(clippy::too_many_arguments)]
    fn rests(
        &self,
        upper: usize,
        segment: &Segment,
        grid: &PointGrid,
        owner: &[usize],
        up: &Vector3<f64>,
        options: &CloudOptions,
        may_hold: impl Fn(usize) -> bool,
    ) -> Vec<(usize, Rest)> {
        let base_top = segment.height.0 + options.voxel;
        let mut found: BTreeMap<usize, Under> = BTreeMap::new();
        let mut base = 0;
        let mut base_sum = Vector3::zeros();
        // What the voxels of the lower segments near one base voxel say: (lower, rise, voxel),
        // kept in the grid's visiting order.
        let mut seen: Vec<(usize, f64, usize, Point3<f64>)> = Vec::new();
        for v in segment
            .voxels
            .iter()
            .filter(|v| v.coords.dot(up) <= base_top)
        {
            base += 1;
            base_sum += v.coords;
            seen.clear();
            let (lo, hi) = self.bounds(v, up);
            grid.for_each_in_box(&lo, &hi, |j, q| {
                let lower = owner[j];
                if lower == upper || !may_hold(lower) {
                    return;
                }
                let d = q - v;
                let rise = d.dot(up);
                let across = (d - up * rise).norm_squared() <= self.across * self.across;
                if across && (-self.below..=self.level).contains(&rise) {
                    seen.push((lower, rise, j, *q));
                }
            });
            // Stable: each lower's rises are summed in the order the grid gave them.
            seen.sort_by_key(|&(lower, ..)| lower);
            for group in seen.chunk_by(|a, b| a.0 == b.0) {
                let entry = found.entry(group[0].0).or_default();
                entry.rests += 1;
                entry.rise_sum += group.iter().map(|g| g.1).sum::<f64>() / group.len() as f64;
                entry.voxels.extend(group.iter().map(|g| (g.2, g.3)));
            }
        }
        let centre = Point3::from(base_sum / base.max(1) as f64);
        found
            .into_iter()
            .map(|(lower, mut under)| {
                let Under {
                    rests, rise_sum, ..
                } = under;
                under.voxels.sort_unstable_by_key(|&(j, _)| j);
                under.voxels.dedup_by_key(|&mut (j, _)| j);
                let points: Vec<Point3<f64>> = under.voxels.into_iter().map(|(_, q)| q).collect();
                let rise = rise_sum / rests as f64;
                let holds = rise < -self.level || over_hull(&centre, &points, up, self.centred);
                (
                    lower,
                    Rest {
                        rests,
                        base,
                        rise,
                        holds,
                    },
                )
            })
            .collect()
    }
}

/// What one lower segment shows under an object's base, per [`BaseWindow::rests`].
#[derive(Default)]
struct Under {
    /// Base voxels resting on it.
    rests: usize,
    /// The sum of their mean rises.
    rise_sum: f64,
    /// Its voxels under the base: (grid index, point), with repeats.
    voxels: Vec<(usize, Point3<f64>)>,
}

/// Whether `centre` lies within `tolerance` of the convex hull of `points`, all projected along
/// `up` (a unit vector) onto the plane through the origin perpendicular to it.
fn over_hull(
    centre: &Point3<f64>,
    points: &[Point3<f64>],
    up: &Vector3<f64>,
    tolerance: f64,
) -> bool {
    let e1 = secc_geometry::any_perpendicular(&nalgebra::Unit::new_normalize(*up));
    let e2 = up.cross(&e1);
    let flat = |p: &Point3<f64>| [p.coords.dot(&e1), p.coords.dot(&e2)];
    let c = flat(centre);
    let hull = convex_hull_2d(points.iter().map(flat).collect());
    let n = hull.len();
    let mut edges = (0..n).map(|i| (hull[i], hull[(i + 1) % n]));
    // Inside a polygon (counter-clockwise: left of every edge), or near its boundary; a point
    // or a segment has no inside.
    let inside = n > 2 && edges.clone().all(|(a, b)| cross_2d(a, b, c) >= 0.0);
    inside || edges.any(|(a, b)| distance_to_segment_2d(c, a, b) <= tolerance)
}

/// `(b - a) × (c - a)`: positive when `c` lies left of the line from `a` to `b`.
fn cross_2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn distance_2d(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn distance_to_segment_2d(c: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance_2d(c, [a[0] + t * dx, a[1] + t * dy])
}

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's monotone
/// chain).
fn convex_hull_2d(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    // The lower chain left to right, then the upper right to left; each ends where the other
    // starts, so the last point of each is dropped.
    let mut hull = half_hull(points.iter());
    hull.pop();
    let mut upper = half_hull(points.iter().rev());
    upper.pop();
    hull.extend(upper);
    hull
}

/// One chain of the monotone chain: the points in order, keeping only left turns.
fn half_hull<'p>(points: impl Iterator<Item = &'p [f64; 2]>) -> Vec<[f64; 2]> {
    let mut chain: Vec<[f64; 2]> = Vec::new();
    for &p in points {
        while chain.len() >= 2 && cross_2d(chain[chain.len() - 2], chain[chain.len() - 1], p) <= 0.0
        {
            chain.pop();
        }
        chain.push(p);
    }
    chain
}

/// The downsampled segments, labels ascending; every named label must have points.
fn segments(
    cloud: &LabelledCloud,
    names: &LabelNames,
    options: &CloudOptions,
    up: &Vector3<f64>,
) -> Result<Vec<Segment>, SceneError> {
    let mut points: BTreeMap<u32, Vec<Point3<f64>>> = names
        .named()
        .keys()
        .filter(|l| !options.ignore_labels.contains(l))
        .map(|&l| (l, Vec::new()))
        .collect();
    // Segmented clouds come in runs of one label: look the list up only when the label changes.
    let mut run: Option<(u32, Vec<Point3<f64>>)> = None;
    for (p, &label) in cloud.points.iter().zip(&cloud.labels) {
        if options.ignore_labels.contains(&label) {
            continue;
        }
        let list = match &mut run {
            Some((l, list)) if *l == label => list,
            _ => {
                if let Some((l, list)) = run.take() {
                    points.entry(l).or_default().extend(list);
                }
                &mut run.insert((label, Vec::new())).1
            }
        };
        if p.coords.iter().all(|c| c.is_finite()) {
            list.push(*p);
        }
    }
    if let Some((l, list)) = run {
        points.entry(l).or_default().extend(list);
    }
    use rayon::prelude::*;
    let points: Vec<(u32, Vec<Point3<f64>>)> = points.into_iter().collect();
    points
        .into_par_iter()
        .map(|(label, points)| {
            if points.is_empty() {
                return Err(SceneError::new(
                    SceneErrorKind::EmptySegment {
                        label,
                        name: names.name(label),
                    },
                    Loc::file(&options.name),
                ));
            }
            let voxels = downsample(&points, options.voxel);
            let height = voxels
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    let h = v.coords.dot(up);
                    (lo.min(h), hi.max(h))
                });
            Ok(Segment {
                label,
                voxels,
                height,
            })
        })
        .collect()
}

/// The one place the voxel grid is chosen: the reasoner's, so both stages see the same voxels.
fn downsample(points: &[Point3<f64>], voxel: f64) -> Vec<Point3<f64>> {
    // The voxel size is checked by `CloudOptions::check` and the points are finite, so the
    // reasoner's only error cannot happen; an empty result would be caught as an empty segment.
    voxel_downsample(points, voxel).unwrap_or_default()
}

/// Objects named after their labels; a name that is not a valid id becomes one (`_` for each
/// other character) and stays the display name. With `shapes`, each gets the convex hull of its
/// voxels as its shape (identity pose), so planning and simulated execution work on clouds too.
fn objects(
    segments: &[Segment],
    names: &LabelNames,
    up: &Vector3<f64>,
    voxel: f64,
    shapes: bool,
) -> Result<Vec<Object>, SceneError> {
    use rayon::prelude::*;
    let mut hulls: Vec<Option<Shape>> = segments
        .par_iter()
        .map(|s| shapes.then(|| hull(&s.voxels, up, voxel)))
        .collect();
    let mut seen: BTreeMap<String, u32> = BTreeMap::new();
    segments
        .iter()
        .zip(hulls.iter_mut())
        .map(|(s, hull)| {
            let name = names.name(s.label);
            let id: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if let Some(&first) = seen.get(&id) {
                return Err(SceneError::new(
                    SceneErrorKind::LabelIdClash {
                        id,
                        first,
                        second: s.label,
                    },
                    names.loc(s.label),
                ));
            }
            seen.insert(id.clone(), s.label);
            Ok(Object {
                name: (id != name).then_some(name),
                id,
                attributes: None,
                pose: hull.is_some().then(nalgebra::Isometry3::identity),
                shape: hull.take(),
                at: Location { line: 0, column: 0 },
            })
        })
        .collect()
}

/// Axis-aligned bounds of a set of points.
fn bounds(points: &[Point3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    points.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
    )
}

/// The distance between two axis-aligned boxes (0 when they overlap).
fn boxes_gap(a: &(Vector3<f64>, Vector3<f64>), b: &(Vector3<f64>, Vector3<f64>)) -> f64 {
    (b.0 - a.1).sup(&(a.0 - b.1)).sup(&Vector3::zeros()).norm()
}

/// The convex hull of a segment's voxels. A flat segment (a table top seen from above) gets one
/// voxel of thickness below its surface, and a single voxel becomes a voxel-sized cube, so that
/// every hull has volume.
fn hull(voxels: &[Point3<f64>], up: &Vector3<f64>, voxel: f64) -> Shape {
    use parry3d::shape::ConvexPolyhedron;
    let down = -up.normalize() * voxel;
    let mut points: Vec<Point3<f64>> = voxels.to_vec();
    let solid = |points: &[Point3<f64>]| {
        let cast: Vec<nalgebra::Point3<f32>> = points.iter().map(|p| p.cast::<f32>()).collect();
        ConvexPolyhedron::from_convex_hull(&cast)
    };
    let polyhedron = solid(&points).or_else(|| {
        points.extend(voxels.iter().map(|p| p + down));
        solid(&points)
    });
    let vertices = match polyhedron {
        Some(hull) => hull.points().iter().map(|p| p.cast::<f64>()).collect(),
        None => {
            let centre = voxels.first().copied().unwrap_or_else(Point3::origin);
            let h = voxel / 2.0;
            let corner = |i: u8| {
                let sign = |bit: u8| if i & bit == 0 { -h } else { h };
                centre + Vector3::new(sign(1), sign(2), sign(4))
            };
            (0..8).map(corner).collect()
        }
    };
    Shape::ConvexHull { points: vertices }
}

/// Segments of at most this many voxels query the grid for every voxel (see [`closeness`]).
const SMALL_SEGMENT: usize = 64;

/// For every pair of segments (first < second) with a voxel pair within `distance`: the close
/// pairs. Each voxel looks only at the grid cells around it.
fn closeness(segments: &[Segment], distance: f64) -> BTreeMap<(usize, usize), Closeness> {
    use rayon::prelude::*;
    let mut all: Vec<Point3<f64>> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        all.extend_from_slice(&s.voxels);
        owner.resize(all.len(), i);
    }
    let grid = PointGrid::new(&all, distance);
    // Each unordered pair of segments is counted from the side with fewer voxels (ties: the
    // lower index), so the table's thousands of voxels never do the looking; segments are
    // counted in parallel, each on its own, in voxel order: the same sums on any core count.
    let counts_from =
        |a: usize, b: usize| (segments[a].voxels.len(), a) < (segments[b].voxels.len(), b);
    // A voxel farther than `distance` from every other segment's bounding box has no close
    // pair: the box test is exact in that direction and much cheaper than a grid query, and it
    // skips most voxels (the tops of objects on a table, the table far from any object).
    let boxes: Vec<(Vector3<f64>, Vector3<f64>)> =
        segments.iter().map(|s| bounds(&s.voxels)).collect();
    let gap = |p: &Point3<f64>, (lo, hi): &(Vector3<f64>, Vector3<f64>)| {
        (lo - p.coords)
            .sup(&(p.coords - hi))
            .sup(&Vector3::zeros())
            .norm()
    };
    let per_segment: Vec<Vec<((usize, usize), Closeness)>> = (0..segments.len())
        .into_par_iter()
        .map(|a| {
            let mut local: Vec<((usize, usize), Closeness)> = Vec::new();
            // The boxes near a large segment let most of its voxels skip the grid; a small one
            // asks the grid directly, so 10^5 one-point segments cost no pass over all boxes.
            let near: Option<Vec<usize>> = (segments[a].voxels.len() > SMALL_SEGMENT).then(|| {
                (0..segments.len())
                    .filter(|&b| b != a && counts_from(a, b))
                    .filter(|&b| boxes_gap(&boxes[a], &boxes[b]) <= distance)
                    .collect()
            });
            if near.as_ref().is_some_and(Vec::is_empty) {
                return local;
            }
            for p in &segments[a].voxels {
                let far = |near: &Vec<usize>| near.iter().all(|&b| gap(p, &boxes[b]) > distance);
                if near.as_ref().is_some_and(far) {
                    continue;
                }
                grid.for_each_within(p, distance, |j, _| {
                    let b = owner[j];
                    if b == a || !counts_from(a, b) {
                        return;
                    }
                    let key = if a < b { (a, b) } else { (b, a) };
                    match local.iter_mut().find(|(k, _)| *k == key) {
                        Some((_, c)) => c.pairs += 1,
                        None => local.push((key, Closeness { pairs: 1 })),
                    }
                });
            }
            local
        })
        .collect();
    per_segment.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::{BaseWindow, CloudOptions, Rest, Segment, convex_hull_2d, over_hull};
    use nalgebra::{Point3, Vector3};
    use secc_geometry::PointGrid;
    use secc_geometry::rng::SplitMix64;

    #[test]
    fn the_window_box_holds_the_whole_window_for_any_up() {
        let window = BaseWindow {
            across: 0.015,
            below: 0.04,
            level: 0.004,
            centred: 0.0075,
        };
        let mut r = SplitMix64::new(9);
        let unit = |r: &mut SplitMix64| {
            Vector3::new(r.next_f64() - 0.5, r.next_f64() - 0.5, r.next_f64() - 0.5).normalize()
        };
        for _ in 0..200 {
            let up = unit(&mut r);
            let v = Point3::new(r.next_f64(), r.next_f64(), r.next_f64());
            let (lo, hi) = window.bounds(&v, &up);
            // Points on the window's rim and ends: across at full radius, rise at both ends.
            for _ in 0..50 {
                let side = unit(&mut r);
                let across = (side - up * side.dot(&up)).normalize() * window.across;
                for rise in [-window.below, 0.0, window.level] {
                    let q = v + up * rise + across;
                    assert!(
                        (0..3).all(|k| lo[k] <= q[k] && q[k] <= hi[k]),
                        "{q:?} outside {lo:?}..{hi:?} for up {up:?}"
                    );
                }
            }
        }
    }

    /// How an object whose base voxels are `base` rests on one segment whose voxels are
    /// `lower`, in the default options' window (7.5 mm voxels, up +z).
    fn rest_of(base: &[[f64; 3]], lower: &[[f64; 3]]) -> Option<Rest> {
        let options = CloudOptions::default();
        let point = |p: &[f64; 3]| Point3::new(p[0], p[1], p[2]);
        let upper = Segment {
            label: 1,
            voxels: base.iter().map(point).collect(),
            height: (0.0, 0.0),
        };
        let mut all = upper.voxels.clone();
        all.extend(lower.iter().map(point));
        let owner: Vec<usize> = (0..all.len())
            .map(|i| usize::from(i >= base.len()))
            .collect();
        let grid = PointGrid::new(&all, options.contact_distance);
        let window = BaseWindow::of(&options);
        let found = window.rests(0, &upper, &grid, &owner, &Vector3::z(), &options, |_| true);
        found
            .into_iter()
            .find(|&(lower, _)| lower == 1)
            .map(|(_, r)| r)
    }

    /// [`rest_of`] for one base voxel at the origin and lower voxels at `(x, 0, rise)`.
    fn rest_on(voxels: &[(f64, f64)]) -> Option<Rest> {
        let lower: Vec<[f64; 3]> = voxels.iter().map(|&(x, rise)| [x, 0.0, rise]).collect();
        rest_of(&[[0.0; 3]], &lower)
    }

    #[test]
    fn a_base_voxel_rests_on_voxels_from_the_drop_below_to_half_a_voxel_above() {
        let v = 0.0075;
        // Beside the base voxel (1 cm across, inside the 15 mm window).
        assert!(rest_on(&[(0.01, 0.4 * v)]).is_some());
        assert!(
            rest_on(&[(0.01, 0.6 * v)]).is_none(),
            "over half a voxel above"
        );
        assert!(rest_on(&[(0.01, -0.039)]).is_some());
        assert!(rest_on(&[(0.01, -0.041)]).is_none(), "past the 4 cm drop");
        assert!(rest_on(&[(0.016, 0.0)]).is_none(), "past 15 mm across");
        // Across is a radius: 11 mm along x and y is 15.6 mm away, though inside the box the
        // grid is asked for.
        let origin = [[0.0; 3]];
        assert!(rest_of(&origin, &[[0.011, 0.011, 0.0]]).is_none());
        assert!(rest_of(&origin, &[[0.01, 0.011, 0.0]]).is_some(), "14.9 mm");
        // Clearly lower (more than half a voxel under the base) holds from one side; at the
        // base's level only under its centre (within a voxel of the hull).
        let holds = |voxels: &[(f64, f64)]| rest_on(voxels).expect("rests").holds;
        assert!(holds(&[(0.01, -0.6 * v)]));
        assert!(!holds(&[(0.01, -0.4 * v)]));
        assert!(holds(&[(0.007, -0.4 * v)]), "7 mm from the centre");
        assert!(
            holds(&[(0.01, -0.4 * v), (-0.01, -0.4 * v)]),
            "on both sides"
        );
        // The centre is the mean of the base voxels, wherever they are.
        let base = [[0.05, 0.02, 0.0], [0.062, 0.02, 0.0]];
        let under = |x: f64| rest_of(&base, &[[x, 0.02, -0.4 * v]]).expect("rests").holds;
        assert!(under(0.056), "under the centre");
        assert!(!under(0.066), "1 cm off it");
        // The mean rise is over the voxels under the base voxel.
        let rise = rest_on(&[(0.01, -0.02), (0.0, 0.0)]).expect("rests").rise;
        assert!((rise + 0.01).abs() < 1e-12, "{rise}");
        // What may not hold the object is not seen at all.
        let options = CloudOptions::default();
        let upper = Segment {
            label: 1,
            voxels: vec![Point3::origin()],
            height: (0.0, 0.0),
        };
        let all = [Point3::origin(), Point3::new(0.01, 0.0, -0.01)];
        let grid = PointGrid::new(&all, options.contact_distance);
        let window = BaseWindow::of(&options);
        let found = window.rests(0, &upper, &grid, &[0, 1], &Vector3::z(), &options, |_| {
            false
        });
        assert!(found.is_empty());
    }

    fn rest(rests: usize, rise: f64) -> Rest {
        Rest {
            rests,
            base: 100,
            rise,
            holds: true,
        }
    }

    #[test]
    fn the_closest_support_under_the_base_wins_then_the_larger_share() {
        // A plate 1 cm over the table holds the apple, however much of the base the table
        // (seen around the plate) is under.
        let plate = rest(30, -0.002);
        let table = rest(90, -0.012);
        assert!(plate.beats(&table));
        assert!(!table.beats(&plate));
        // Within a millimetre the heights are equal and the larger share wins, either way round.
        let left = rest(70, -0.0030);
        let right = rest(30, -0.0025);
        assert!(left.beats(&right));
        assert!(!right.beats(&left));
        // Past a millimetre, height decides even against a larger share.
        let lower = rest(70, -0.0042);
        assert!(right.beats(&lower) && !lower.beats(&right));
        // A tie is not a win: the first candidate met stays.
        assert!(!left.beats(&left));
        // A support beats a neighbour at the level of the base, however high and wide that is.
        let neighbour = Rest {
            holds: false,
            ..rest(90, 0.0)
        };
        assert!(table.beats(&neighbour) && !neighbour.beats(&table));
    }

    #[test]
    fn a_centre_is_over_the_hull_of_the_points_or_within_the_tolerance() {
        let up = Vector3::z();
        // A square ring of points 4 cm wide, at any height: its hull is the square.
        let ring: Vec<Point3<f64>> = (0..40)
            .map(|i| {
                let t = f64::from(i) * 0.004 - 0.08;
                let s = t.rem_euclid(0.04) - 0.02;
                match i / 10 {
                    0 => Point3::new(s, -0.02, 0.01),
                    1 => Point3::new(0.02, s, -0.3),
                    2 => Point3::new(-s, 0.02, 0.0),
                    _ => Point3::new(-0.02, -s, 0.2),
                }
            })
            .collect();
        let at = |x: f64, y: f64| Point3::new(x, y, 5.0);
        assert!(over_hull(&at(0.0, 0.0), &ring, &up, 0.0));
        assert!(over_hull(&at(0.019, -0.019), &ring, &up, 0.0));
        assert!(!over_hull(&at(0.0, 0.021), &ring, &up, 0.0));
        assert!(over_hull(&at(0.0, 0.021), &ring, &up, 0.0015));
        assert!(!over_hull(&at(0.03, 0.03), &ring, &up, 0.0075));
        // Past a corner the distance is to the corner: (0.025, 0.025) is 7.07 mm from it.
        assert!(over_hull(&at(0.025, 0.025), &ring, &up, 0.0075));
        assert!(!over_hull(&at(0.025, 0.025), &ring, &up, 0.007));
        // Along a tilted up the plane is the one perpendicular to it.
        let x_up = Vector3::x();
        assert!(over_hull(&Point3::new(9.0, 0.0, 0.0), &ring, &x_up, 0.0));
        assert!(!over_hull(
            &Point3::new(9.0, 0.0, 0.5),
            &ring,
            &x_up,
            0.0075
        ));
        // Degenerate hulls: one point, a segment, nothing.
        let one = [Point3::new(0.01, 0.0, 0.0)];
        assert!(over_hull(&at(0.0, 0.0), &one, &up, 0.0101));
        assert!(!over_hull(&at(0.0, 0.0), &one, &up, 0.0099));
        let line = [Point3::new(-0.01, 0.0, 0.0), Point3::new(0.01, 0.0, 0.0)];
        assert!(over_hull(&at(0.0, 0.002), &line, &up, 0.0025));
        assert!(!over_hull(&at(0.0, 0.002), &line, &up, 0.0015));
        // A slanted segment: the distance is to its line, 2.83 mm here, not to an end.
        let slant = [Point3::new(-0.01, -0.01, 0.0), Point3::new(0.01, 0.01, 0.0)];
        assert!(over_hull(&at(0.002, -0.002), &slant, &up, 0.003));
        assert!(!over_hull(&at(0.002, -0.002), &slant, &up, 0.0028));
        // On the segment's line but past its end is outside it.
        assert!(!over_hull(&at(0.02, 0.0), &line, &up, 0.005));
        assert!(!over_hull(&at(0.0, 0.0), &[], &up, 1.0));
    }

    #[test]
    fn the_hull_keeps_only_corners_counter_clockwise() {
        let points = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.0],
            [1.0, 1.0],
            [0.5, 0.5],
            [0.0, 1.0],
            [0.0, 0.0],
        ];
        assert_eq!(
            convex_hull_2d(points),
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
        // Three points are a hull too: counter-clockwise, and without a middle point.
        let clockwise = vec![[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]];
        assert_eq!(
            convex_hull_2d(clockwise),
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]]
        );
        let collinear = vec![[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]];
        assert_eq!(convex_hull_2d(collinear), vec![[0.0, 0.0], [1.0, 0.0]]);
    }
}

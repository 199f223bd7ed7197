//! Surface points of a shaped scene: stratified samples (one random point per surface cell of
//! about `spacing` × `spacing`), so coverage has no holes wider than two cells and no grid
//! pattern for voxel grids to alias with.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::shape::ConvexPolyhedron;

use super::{ObjectIndex, Scene, SceneError, SceneErrorKind, Shape};
use crate::cloud::LabelledCloud;
use secc_geometry::rng::SplitMix64;
use secc_model::loc::Loc;

/// The surface points of every shaped object of `scene`, labelled object index + 1.
pub(super) fn sample_cloud(
    scene: &Scene,
    spacing: f64,
    seed: u64,
) -> Result<LabelledCloud, SceneError> {
    sample(scene, spacing, seed, None)
}

/// [`sample_cloud`] with every object but `main` sampled only inside `main`'s bounding box
/// grown by `margin`: the points there are those [`sample_cloud`] gives, bit for bit. A
/// margin that is not a finite length >= 0 samples every object whole.
pub(super) fn sample_cloud_near(
    scene: &Scene,
    main: ObjectIndex,
    margin: f64,
    spacing: f64,
    seed: u64,
) -> Result<LabelledCloud, SceneError> {
    // A margin that is no finite length >= 0 (an infinite reasoner radius) bounds nothing:
    // every object is sampled whole, which is never less than the reasoner needs.
    let region = scene
        .geometry(main)
        .filter(|_| margin.is_finite() && margin >= 0.0)
        .map(|(shape, pose)| Region::around(shape, pose).grown(margin));
    sample(scene, spacing, seed, region.map(|r| (main, r)))
}

/// Rejects a spacing that is not a length > 0, at the scene asked to be sampled (the spacing
/// is no part of the scene file: the message names it).
pub(crate) fn check_spacing(scene: &Scene, spacing: f64) -> Result<(), SceneError> {
    if spacing.is_finite() && spacing > 0.0 {
        return Ok(());
    }
    Err(SceneError::new(
        SceneErrorKind::BadSpacing {
            spacing,
            reason: "it is not a length > 0 in metres".into(),
        },
        Loc::file(scene.file()),
    ))
}

/// Where `object` was declared: its `{` in the scene file and its JSON path, or the scene
/// alone when it was made from a cloud (no line: its place is `0:0`).
fn object_place(scene: &Scene, object: ObjectIndex) -> Loc {
    let at = scene.object(object).at;
    if at.line == 0 {
        return Loc::file(scene.file());
    }
    Loc::line_column(scene.file(), at.line, at.column).with_path(format!("objects[{}]", object.0))
}

/// Samples every object; with a region, every object but the one named only inside it.
fn sample(
    scene: &Scene,
    spacing: f64,
    seed: u64,
    region: Option<(ObjectIndex, Region)>,
) -> Result<LabelledCloud, SceneError> {
    check_spacing(scene, spacing)?;
    // What each object is sampled within (`None`: all of it; objects outside the region are
    // left out).
    let within = |o: ObjectIndex, shape: &Shape, pose: &Isometry3<f64>| match region {
        Some((main, region)) if o != main => Region::around(shape, pose)
            .intersects(&region)
            .then_some(Some(region)),
        _ => Some(None),
    };
    // A convex surface has at most the area of a box it is cut by inside that box.
    let areas = scene
        .indices()
        .filter_map(|o| scene.geometry(o).map(|(shape, pose)| (o, shape, pose)))
        .filter_map(|(o, shape, pose)| match within(o, shape, pose)? {
            None => Some((o, surface_area(shape))),
            Some(r) => Some((o, surface_area(shape).min(r.surface_area()))),
        });
    let (total, largest) = areas.fold((0.0, None), |(total, largest), (o, area)| {
        let largest = match largest {
            Some((_, most)) if most >= area => largest,
            _ => Some((o, area)),
        };
        (total + area, largest)
    });
    let estimate = total / (spacing * spacing);
    if let (true, Some((object, area))) = (estimate > MAX_SAMPLES, largest) {
        return Err(SceneError::new(
            SceneErrorKind::TooManySamples {
                spacing,
                estimate,
                cap: MAX_SAMPLES,
                object: scene.object(object).id.clone(),
                area,
            },
            object_place(scene, object),
        ));
    }
    let mut cloud = LabelledCloud {
        labelled: true,
        ..LabelledCloud::default()
    };
    for o in scene.indices() {
        let Some((shape, pose)) = scene.geometry(o) else {
            continue;
        };
        let Some(clip) = within(o, shape, pose) else {
            continue;
        };
        // One stream per object: an object's points do not depend on the objects before it.
        let mut rng =
            SplitMix64::new(seed ^ (u64::from(o.0) + 1).wrapping_mul(0xD134_2543_DE82_EF95));
        // A hair wider in the local frame, so rounding never skips a cell that reaches in.
        let local = clip.map(|r| r.transformed(&pose.inverse()).grown(1e-9));
        surface(shape, spacing, local.as_ref(), &mut rng, &mut |p| {
            let p = pose * p;
            if clip.is_none_or(|r| r.contains(&p)) {
                cloud.points.push(p);
            }
        });
        cloud
            .labels
            .resize(cloud.points.len(), o.0.saturating_add(1));
    }
    Ok(cloud)
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
struct Region {
    lo: Point3<f64>,
    hi: Point3<f64>,
}

impl Region {
    /// The box around `shape` placed at `pose`.
    fn around(shape: &Shape, pose: &Isometry3<f64>) -> Region {
        let local = shape.local_aabb();
        Region {
            lo: local.mins.cast::<f64>(),
            hi: local.maxs.cast::<f64>(),
        }
        .transformed(pose)
    }

    /// The box around this one moved by `pose` (its eight corners).
    fn transformed(&self, pose: &Isometry3<f64>) -> Region {
        let corner = |k: usize| {
            let pick = |axis: usize| {
                if k & (1 << axis) == 0 {
                    self.lo[axis]
                } else {
                    self.hi[axis]
                }
            };
            pose * Point3::new(pick(0), pick(1), pick(2))
        };
        let first = corner(0);
        (1..8).map(corner).fold(
            Region {
                lo: first,
                hi: first,
            },
            |r, p| Region {
                lo: r.lo.inf(&p),
                hi: r.hi.sup(&p),
            },
        )
    }

    fn grown(&self, margin: f64) -> Region {
        let m = Vector3::repeat(margin);
        Region {
            lo: self.lo - m,
            hi: self.hi + m,
        }
    }

    fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|k| self.lo[k] <= p[k] && p[k] <= self.hi[k])
    }

    fn intersects(&self, other: &Region) -> bool {
        (0..3).all(|k| self.lo[k] <= other.hi[k] && other.lo[k] <= self.hi[k])
    }

    fn surface_area(&self) -> f64 {
        let d = self.hi - self.lo;
        2.0 * (d.x * d.y + d.y * d.z + d.x * d.z)
    }

    /// Distances from the local z axis that points of the box can have (for discs).
    fn radial_range(&self) -> (f64, f64) {
        let nearest = |lo: f64, hi: f64| {
            if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                -hi
            } else {
                0.0
            }
        };
        let farthest = |lo: f64, hi: f64| lo.abs().max(hi.abs());
        let near = nearest(self.lo.x, self.hi.x).hypot(nearest(self.lo.y, self.hi.y));
        let far = farthest(self.lo.x, self.hi.x).hypot(farthest(self.lo.y, self.hi.y));
        (near, far)
    }
}

/// More points than any use of a sampled scene needs (a 300k-point Kinect frame is the scale).
const MAX_SAMPLES: f64 = 5e7;

/// The surface area of a shape (m²).
fn surface_area(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { half_extents: h } => 8.0 * (h.x * h.y + h.y * h.z + h.x * h.z),
        Shape::Sphere { radius: r } => 4.0 * PI * r * r,
        Shape::Cylinder {
            radius: r,
            half_height: h,
        } => TAU * r * (2.0 * h + r),
        Shape::ConvexHull { points } => hull_triangles(points).iter().map(triangle_area).sum(),
    }
}

/// The boundary triangles of the convex hull of `points` (none when the points span no volume,
/// which scene files reject).
fn hull_triangles(points: &[Point3<f64>]) -> Vec<[Point3<f64>; 3]> {
    let points: Vec<Point3<f32>> = points.iter().map(|p| p.cast::<f32>()).collect();
    let Some(hull) = ConvexPolyhedron::from_convex_hull(&points) else {
        return Vec::new();
    };
    let (vertices, triangles) = hull.to_trimesh();
    let corner = |i: u32| vertices[i as usize].cast::<f64>();
    triangles
        .iter()
        .map(|&[i, j, k]| [corner(i), corner(j), corner(k)])
        .collect()
}

fn triangle_area([a, b, c]: &[Point3<f64>; 3]) -> f64 {
    (b - a).cross(&(c - a)).norm() / 2.0
}

/// How many cells of about `spacing` cover `length` (at least one).
fn cells(length: f64, spacing: f64) -> usize {
    (length / spacing).ceil().max(1.0) as usize
}

/// Calls `emit` with stratified surface points of `shape` in its local frame. With `clip` (a
/// box in the local frame), cells that cannot reach into it are skipped: their random draws
/// are skipped too, so every other cell gets the point it gets without `clip`. What is emitted
/// may still lie outside `clip` (the caller filters).
fn surface(
    shape: &Shape,
    spacing: f64,
    clip: Option<&Region>,
    rng: &mut SplitMix64,
    emit: &mut dyn FnMut(Point3<f64>),
) {
    // The range of a cell coordinate that can reach `lo..=hi` of a local coordinate `x`, when
    // the coordinate is `x + offset` (no clip: everything).
    let range = |axis: usize, offset: f64| -> Span {
        clip.map_or(Span::ALL, |r| {
            Span::new(r.lo[axis] + offset, r.hi[axis] + offset)
        })
    };
    match shape {
        Shape::Box { half_extents: h } => {
            for axis in 0..3 {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                for side in [-1.0, 1.0] {
                    let face = side * h[axis];
                    let misses = clip.is_some_and(|r| face < r.lo[axis] || face > r.hi[axis]);
                    let spans = if misses {
                        (Span::NONE, Span::NONE)
                    } else {
                        (range(u, h[u]), range(v, h[v]))
                    };
                    grid(2.0 * h[u], 2.0 * h[v], spacing, spans, rng, &mut |a, b| {
                        let mut p = Point3::origin();
                        p[axis] = face;
                        p[u] = a - h[u];
                        p[v] = b - h[v];
                        emit(p);
                    });
                }
            }
        }
        Shape::Sphere { radius: r } => {
            // Uniform in (z, angle) is uniform on the sphere (Archimedes): equal-area cells.
            let spans = (range(2, *r), Span::ALL);
            grid(2.0 * r, TAU * r, spacing, spans, rng, &mut |a, b| {
                let z = a - r;
                let rho = (r * r - z * z).max(0.0).sqrt();
                let phi = b / r;
                emit(Point3::new(rho * phi.cos(), rho * phi.sin(), z));
            });
        }
        Shape::Cylinder {
            radius: r,
            half_height: h,
        } => {
            let spans = (Span::ALL, range(2, *h));
            grid(TAU * r, 2.0 * h, spacing, spans, rng, &mut |a, b| {
                let phi = a / r;
                emit(Point3::new(r * phi.cos(), r * phi.sin(), b - h));
            });
            for z in [-*h, *h] {
                // Uniform in (r², angle) is uniform on the disc: a = rho² / r.
                let spans = match clip {
                    Some(c) if z < c.lo.z || z > c.hi.z => (Span::NONE, Span::NONE),
                    Some(c) => {
                        let (near, far) = c.radial_range();
                        (Span::new(near * near / r, far * far / r), Span::ALL)
                    }
                    None => (Span::ALL, Span::ALL),
                };
                grid(*r, PI * r, spacing, spans, rng, &mut |a, b| {
                    let rho = r * (a / r).sqrt();
                    let phi = b / (0.5 * r);
                    emit(Point3::new(rho * phi.cos(), rho * phi.sin(), z));
                });
            }
        }
        Shape::ConvexHull { points } => {
            for triangle in hull_triangles(points) {
                let n = (triangle_area(&triangle) / (spacing * spacing)).ceil() as usize;
                let [a, b, c] = triangle;
                let bounds = Region {
                    lo: a.inf(&b).inf(&c),
                    hi: a.sup(&b).sup(&c),
                };
                if clip.is_some_and(|r| !r.intersects(&bounds)) {
                    rng.skip(2 * n as u64);
                    continue;
                }
                for _ in 0..n {
                    // Uniform in a triangle: fold the unit square onto it.
                    let (mut s, mut t) = (rng.next_f64(), rng.next_f64());
                    if s + t > 1.0 {
                        (s, t) = (1.0 - s, 1.0 - t);
                    }
                    emit(a + (b - a) * s + (c - a) * t);
                }
            }
        }
    }
}

/// A closed interval of a grid coordinate.
#[derive(Clone, Copy, Debug)]
struct Span {
    lo: f64,
    hi: f64,
}

impl Span {
    const ALL: Span = Span {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    const NONE: Span = Span {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn new(lo: f64, hi: f64) -> Span {
        Span { lo, hi }
    }

    /// The cells `first..=last` of `n` cells of width `d` that overlap the span (empty when
    /// `first > last`).
    fn cells(&self, n: usize, d: f64) -> (usize, usize) {
        if self.lo > self.hi || n == 0 {
            return (1, 0);
        }
        let index = |x: f64| (x / d).floor().clamp(0.0, (n - 1) as f64) as usize;
        if self.hi < 0.0 || self.lo >= n as f64 * d {
            return (1, 0);
        }
        (index(self.lo), index(self.hi))
    }
}

/// One random point in each cell of a `width` × `height` rectangle cut into cells of about
/// `spacing`; `emit(a, b)` with `a` in `[0, width)`, `b` in `[0, height)`. Only cells whose
/// ranges meet `spans` are drawn; the draws of the others are skipped.
fn grid(
    width: f64,
    height: f64,
    spacing: f64,
    spans: (Span, Span),
    rng: &mut SplitMix64,
    emit: &mut dyn FnMut(f64, f64),
) {
    let (nu, nv) = (cells(width, spacing), cells(height, spacing));
    let (du, dv) = (width / nu as f64, height / nv as f64);
    // Two draws a cell: a, then b.
    let (i0, i1) = spans.0.cells(nu, du);
    let (j0, j1) = spans.1.cells(nv, dv);
    if i0 > i1 || j0 > j1 {
        rng.skip(2 * (nu * nv) as u64);
        return;
    }
    rng.skip(2 * (i0 * nv) as u64);
    for i in i0..=i1 {
        rng.skip(2 * j0 as u64);
        for j in j0..=j1 {
            emit(
                (i as f64 + rng.next_f64()) * du,
                (j as f64 + rng.next_f64()) * dv,
            );
        }
        rng.skip(2 * (nv - 1 - j1) as u64);
    }
    rng.skip(2 * ((nu - 1 - i1) * nv) as u64);
}

/// Adds seeded isotropic Gaussian noise of standard deviation `sigma` (metres) to every point.
#[cfg(feature = "testkit")]
pub fn add_noise(cloud: &mut LabelledCloud, sigma: f64, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    for p in &mut cloud.points {
        let d = nalgebra::Vector3::new(
            rng.next_gaussian(),
            rng.next_gaussian(),
            rng.next_gaussian(),
        );
        *p += d * sigma;
    }
}

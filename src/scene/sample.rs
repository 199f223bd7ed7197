//! Surface points of a shaped scene: stratified samples (one random point per surface cell of
//! about `spacing` × `spacing`), so coverage has no holes wider than two cells and no grid
//! pattern for voxel grids to alias with.

use std::f64::consts::{PI, TAU};

use nalgebra::Point3;
use parry3d::shape::ConvexPolyhedron;

use super::{Scene, SceneError, Shape};
use crate::cloud::LabelledCloud;
use crate::geometry::rng::SplitMix64;

/// The surface points of every shaped object of `scene`, labelled object index + 1.
pub(super) fn sample_cloud(
    scene: &Scene,
    spacing: f64,
    seed: u64,
) -> Result<LabelledCloud, SceneError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(SceneError::BadSpacing {
            spacing,
            reason: "it is not a length > 0 in metres".into(),
        });
    }
    let area: f64 = scene
        .indices()
        .filter_map(|o| scene.geometry(o))
        .map(|(shape, _)| surface_area(shape))
        .sum();
    let estimate = area / (spacing * spacing);
    if estimate > MAX_SAMPLES {
        return Err(SceneError::BadSpacing {
            spacing,
            reason: format!("it would give about {estimate:.0} points, more than {MAX_SAMPLES:.0}"),
        });
    }
    let mut cloud = LabelledCloud {
        labelled: true,
        ..LabelledCloud::default()
    };
    for o in scene.indices() {
        let Some((shape, pose)) = scene.geometry(o) else {
            continue;
        };
        // One stream per object: an object's points do not depend on the objects before it.
        let mut rng =
            SplitMix64::new(seed ^ (u64::from(o.0) + 1).wrapping_mul(0xD134_2543_DE82_EF95));
        surface(shape, spacing, &mut rng, &mut |p| {
            cloud.points.push(pose * p)
        });
        cloud
            .labels
            .resize(cloud.points.len(), o.0.saturating_add(1));
    }
    Ok(cloud)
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

/// Calls `emit` with stratified surface points of `shape` in its local frame.
fn surface(shape: &Shape, spacing: f64, rng: &mut SplitMix64, emit: &mut dyn FnMut(Point3<f64>)) {
    match shape {
        Shape::Box { half_extents: h } => {
            for axis in 0..3 {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                for side in [-1.0, 1.0] {
                    grid(2.0 * h[u], 2.0 * h[v], spacing, rng, &mut |a, b| {
                        let mut p = Point3::origin();
                        p[axis] = side * h[axis];
                        p[u] = a - h[u];
                        p[v] = b - h[v];
                        emit(p);
                    });
                }
            }
        }
        Shape::Sphere { radius: r } => {
            // Uniform in (z, angle) is uniform on the sphere (Archimedes): equal-area cells.
            grid(2.0 * r, TAU * r, spacing, rng, &mut |a, b| {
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
            grid(TAU * r, 2.0 * h, spacing, rng, &mut |a, b| {
                let phi = a / r;
                emit(Point3::new(r * phi.cos(), r * phi.sin(), b - h));
            });
            for z in [-*h, *h] {
                // Uniform in (r², angle) is uniform on the disc.
                grid(*r, PI * r, spacing, rng, &mut |a, b| {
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

/// One random point in each cell of a `width` × `height` rectangle cut into cells of about
/// `spacing`; `emit(a, b)` with `a` in `[0, width)`, `b` in `[0, height)`.
fn grid(
    width: f64,
    height: f64,
    spacing: f64,
    rng: &mut SplitMix64,
    emit: &mut dyn FnMut(f64, f64),
) {
    let (nu, nv) = (cells(width, spacing), cells(height, spacing));
    let (du, dv) = (width / nu as f64, height / nv as f64);
    for i in 0..nu {
        for j in 0..nv {
            emit(
                (i as f64 + rng.next_f64()) * du,
                (j as f64 + rng.next_f64()) * dv,
            );
        }
    }
}

/// Adds seeded isotropic Gaussian noise of standard deviation `sigma` (metres) to every point.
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

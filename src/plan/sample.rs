//! Point clouds from exact shapes, for the point-cloud reasoner: the surface shell of a body on
//! a regular grid.

use nalgebra::{Isometry3, Point3};
use parry3d::shape::SharedShape;

use super::world::aabb;

/// Grid points (spacing `h`) inside the shape that have a grid neighbour outside it: a shell one
/// point thick, like a sensor's surface samples. Only the part inside `window` (min, max) is
/// sampled, so a large table costs no more than the region the reasoner looks at.
pub fn shell(
    shape: &SharedShape,
    pose: &Isometry3<f64>,
    h: f64,
    window: (Point3<f64>, Point3<f64>),
) -> Vec<Point3<f64>> {
    let (lo, hi) = aabb(shape, pose);
    let lo = lo.sup(&window.0);
    let hi = hi.inf(&window.1);
    if lo.x > hi.x || lo.y > hi.y || lo.z > hi.z || h <= 0.0 {
        return Vec::new();
    }
    let pose32 = pose.cast::<f32>();
    let inside = |p: &Point3<f64>| shape.contains_point(&pose32, &p.cast::<f32>());
    let count = |a: f64, b: f64| ((b - a) / h).floor() as i64 + 1;
    let (nx, ny, nz) = (count(lo.x, hi.x), count(lo.y, hi.y), count(lo.z, hi.z));
    // A half-step offset keeps grid points off faces that lie exactly on the window.
    let at = |i: i64, j: i64, k: i64| {
        Point3::new(
            lo.x + (i as f64 + 0.5) * h,
            lo.y + (j as f64 + 0.5) * h,
            lo.z + (k as f64 + 0.5) * h,
        )
    };
    let mut points = Vec::new();
    for i in -1..nx {
        for j in -1..ny {
            for k in -1..nz {
                let p = at(i, j, k);
                if !inside(&p) {
                    continue;
                }
                let edge = [
                    (1, 0, 0),
                    (-1, 0, 0),
                    (0, 1, 0),
                    (0, -1, 0),
                    (0, 0, 1),
                    (0, 0, -1),
                ]
                .iter()
                .any(|&(di, dj, dk)| !inside(&at(i + di, j + dj, k + dk)));
                if edge {
                    points.push(p);
                }
            }
        }
    }
    points
}

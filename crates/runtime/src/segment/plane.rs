//! The dominant plane of a cloud (RANSAC with local sampling, then least-squares refits), and
//! the up direction it gives.
//!
//! Hypotheses are scored on 1 cm voxels weighted by their points (the score counts points, as
//! PCL's RANSAC does, at the cost of voxels); a fixed seed makes the result the same on every run.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

use secc_geometry::rng::SplitMix64;
use std::collections::HashMap;

use secc_geometry::{PointGrid, voxel_key};

/// A plane `normal · p + offset = 0`, its normal of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// The unit normal; [`fit_plane`] orients it towards the sensor.
    pub normal: Unit<Vector3<f64>>,
    /// The offset: `-normal · p` for any point `p` of the plane.
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with normal `normal`.
    pub fn through(point: &Point3<f64>, normal: Unit<Vector3<f64>>) -> Self {
        Self {
            normal,
            offset: -normal.dot(&point.coords),
        }
    }

    /// The signed distance of `p` from the plane, positive on the normal's side.
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) + self.offset
    }

    /// The same plane with the normal reversed.
    pub fn flipped(&self) -> Self {
        Self {
            normal: -self.normal,
            offset: -self.offset,
        }
    }
}

/// How [`fit_plane`] searches. Lengths in the cloud's units (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneOptions {
    /// Voxel edge of the copy the search runs on (default 0.01).
    pub voxel: f64,
    /// A point within this distance of the plane is an inlier (default 0.01, the usual
    /// tabletop value of PCL's and Open3D's tutorials: more than Kinect noise at 1–1.5 m).
    pub distance: f64,
    /// RANSAC hypotheses (default 500).
    pub iterations: usize,
    /// The two further points of a hypothesis are drawn within this radius of the first
    /// (default 0.1): three points of one plane are then likely even when it holds a small share
    /// of the cloud.
    pub sample_radius: f64,
    /// A plane needs at least this share of the points (default 0.1) ...
    pub min_share: f64,
    /// ... and to cover at least this many voxels (default 100, i.e. 100 cm² at 1 cm voxels).
    pub min_voxels: usize,
    /// The seed of the sampling.
    pub seed: u64,
}

impl Default for PlaneOptions {
    fn default() -> Self {
        Self {
            voxel: 0.01,
            distance: 0.01,
            iterations: 500,
            sample_radius: 0.1,
            min_share: 0.1,
            min_voxels: 100,
            seed: 0x5ECC_0001,
        }
    }
}

impl PlaneOptions {
    /// The first option out of range, as (name, value, what it must be).
    pub(crate) fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        let length = |x: f64| x.is_finite() && x > 0.0;
        if !length(self.voxel) {
            return Some(("plane_voxel", self.voxel, "a length > 0"));
        }
        if !length(self.distance) {
            return Some(("plane_distance", self.distance, "a length > 0"));
        }
        if !length(self.sample_radius) {
            return Some(("sample_radius", self.sample_radius, "a length > 0"));
        }
        if self.iterations == 0 {
            return Some(("plane_iterations", 0.0, "at least 1"));
        }
        if !(self.min_share.is_finite() && (0.0..=1.0).contains(&self.min_share)) {
            return Some(("plane_min_share", self.min_share, "a share in [0, 1]"));
        }
        None
    }
}

/// The plane [`fit_plane`] found, with what supports it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneFit {
    /// The plane, its normal up (see [`Facing`]).
    pub plane: Plane,
    /// How the normal's side was chosen.
    pub facing: Facing,
    /// Points in voxels (of the search copy) within `distance` of the plane.
    pub inlier_points: usize,
    /// Those voxels.
    pub inlier_voxels: usize,
    /// Finite points searched.
    pub points: usize,
    /// Root-mean-square distance of the inlier voxels from the plane.
    pub rms: f64,
}

/// How [`fit_plane`] chose which side of the plane is up.
#[derive(Clone, Debug, PartialEq)]
pub enum Facing {
    /// Towards the sensor: a camera sees a support from above. Used for organized clouds (a
    /// depth image, in its camera's frame) and clouds whose `VIEWPOINT` is not the origin.
    Sensor,
    /// Towards the side on which the points over the plane reach farther (the 95th percentile
    /// of their distances, metres): objects stand on a support and rise higher above it than
    /// the support's own thickness reaches below. Used when the cloud names no sensor (a fused,
    /// transformed or sampled cloud, whose origin may well lie under the table).
    Objects {
        /// How far the points reach on the side taken as up.
        above: f64,
        /// How far they reach on the other side.
        below: f64,
    },
    /// Nothing on either side and no sensor: the normal with a non-negative z.
    Convention,
}

/// Why no plane was found.
#[derive(Clone, Debug, PartialEq)]
pub enum NoPlane {
    /// The cloud has fewer than 3 finite points.
    TooFewPoints {
        /// Finite points.
        points: usize,
    },
    /// The best plane holds too small a share of the cloud.
    TooSmall {
        /// Points near the best plane.
        best: usize,
        /// Finite points searched.
        points: usize,
        /// Points a plane needs (`min_share` of them).
        needed: usize,
        /// Voxels (area) a plane needs.
        min_voxels: usize,
    },
}

/// Finds the plane holding the most of `points` and orients its normal up: towards `sensor`
/// when the cloud has one (the side the camera saw it from), else towards the objects on it
/// ([`Facing`]).
///
/// The search runs on voxels of `options.voxel`, each weighted by its points, so "most" counts
/// points as PCL's and Open3D's RANSAC do (a near table beats a larger wall far behind it)
/// while a hypothesis costs only a few thousand tests. RANSAC: `options.iterations`
/// hypotheses, each through the voxel of a random point and two random voxels within
/// `sample_radius` of it, scored by the points of up to 4096 evenly spread voxels; the best is
/// refitted by weighted least squares on its inliers among all voxels until the inlier set is
/// stable (at most 8 times). Deterministic for a given seed.
pub fn fit_plane(
    points: &[Point3<f64>],
    sensor: Option<&Point3<f64>>,
    options: &PlaneOptions,
) -> Result<PlaneFit, NoPlane> {
    let voxels = Voxels::new(points, options.voxel);
    if voxels.total < 3 || voxels.centres.len() < 3 {
        return Err(NoPlane::TooFewPoints {
            points: voxels.total,
        });
    }
    let needed_points = (options.min_share * voxels.total as f64).ceil() as usize;
    let too_small = |best: usize| NoPlane::TooSmall {
        best,
        points: voxels.total,
        needed: needed_points,
        min_voxels: options.min_voxels,
    };
    let Some(hypothesis) = best_hypothesis(&voxels, options) else {
        return Err(too_small(0));
    };
    let mut plane = hypothesis;
    let mut inliers = inlier_mask(&voxels.centres, &plane, options.distance);
    for _ in 0..8 {
        let Some(refit) = least_squares(&voxels, &inliers) else {
            break;
        };
        let next = inlier_mask(&voxels.centres, &refit, options.distance);
        plane = refit;
        if next == inliers {
            break;
        }
        inliers = next;
    }
    let inlier_voxels = inliers.iter().filter(|&&i| i).count();
    let inlier_points: usize = voxels
        .weights
        .iter()
        .zip(&inliers)
        .filter(|(_, i)| **i)
        .map(|(w, _)| w)
        .sum();
    if inlier_points < needed_points.max(3) || inlier_voxels < options.min_voxels {
        return Err(too_small(inlier_points));
    }
    let (plane, facing) = orient(plane, &voxels, &inliers, sensor, options);
    let sum_sq: f64 = voxels
        .centres
        .iter()
        .zip(&inliers)
        .filter(|(_, i)| **i)
        .map(|(v, _)| plane.signed_distance(v).powi(2))
        .sum();
    Ok(PlaneFit {
        plane,
        facing,
        inlier_points,
        inlier_voxels,
        points: voxels.total,
        rms: (sum_sq / inlier_voxels as f64).sqrt(),
    })
}

/// Turns the plane's normal up: towards the sensor, or towards the side of the plane where the
/// voxels over its footprint reach farther (see [`Facing`]).
fn orient(
    plane: Plane,
    voxels: &Voxels,
    inliers: &[bool],
    sensor: Option<&Point3<f64>>,
    options: &PlaneOptions,
) -> (Plane, Facing) {
    let up_if = |keep: bool| if keep { plane } else { plane.flipped() };
    if let Some(sensor) = sensor {
        return (up_if(plane.signed_distance(sensor) >= 0.0), Facing::Sensor);
    }
    // The footprint: the inliers' cells in the plane, 2 cm across.
    let (right, forward) = plane_axes(&plane.normal);
    let cell = 0.02;
    let key = |p: &Point3<f64>| {
        [
            (p.coords.dot(&right) / cell).floor() as i64,
            (p.coords.dot(&forward) / cell).floor() as i64,
        ]
    };
    let footprint: std::collections::HashSet<[i64; 2]> = voxels
        .centres
        .iter()
        .zip(inliers)
        .filter(|(_, i)| **i)
        .map(|(p, _)| key(p))
        .collect();
    let (mut above, mut below): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for (p, _) in voxels.centres.iter().zip(inliers).filter(|(_, i)| !**i) {
        let s = plane.signed_distance(p);
        if s.abs() > 0.5 || !footprint.contains(&key(p)) {
            continue;
        }
        if s > options.distance {
            above.push(s);
        } else if s < -options.distance {
            below.push(-s);
        }
    }
    let reach = |mut side: Vec<f64>| {
        // A few stray voxels say nothing.
        if side.len() < 5 {
            return 0.0;
        }
        side.sort_by(f64::total_cmp);
        side[(side.len() - 1) * 95 / 100]
    };
    let (above, below) = (reach(above), reach(below));
    if above == 0.0 && below == 0.0 {
        return (up_if(plane.normal.z >= 0.0), Facing::Convention);
    }
    if above >= below {
        (plane, Facing::Objects { above, below })
    } else {
        (
            plane.flipped(),
            Facing::Objects {
                above: below,
                below: above,
            },
        )
    }
}

/// Two unit axes in the plane perpendicular to `up`: "right" (the frame's x projected, or y when
/// x is within about 10° of up) and "forward" = up × right.
pub fn plane_axes(up: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let project = |v: Vector3<f64>| v - up.into_inner() * up.dot(&v);
    let x = project(Vector3::x());
    let right = if x.norm() > 0.17 {
        x.normalize()
    } else {
        project(Vector3::y()).normalize()
    };
    (right, up.cross(&right))
}

/// The search copy of a cloud: one centroid per occupied voxel, weighted by its points.
struct Voxels {
    /// Centroids, in the order their voxels were first seen.
    centres: Vec<Point3<f64>>,
    /// Points per voxel.
    weights: Vec<usize>,
    /// For each finite input point, its voxel (so that sampling a point samples by density).
    of_point: Vec<usize>,
    /// Finite input points.
    total: usize,
}

impl Voxels {
    fn new(points: &[Point3<f64>], voxel: f64) -> Self {
        // Looked up only, never iterated: the order is the input's.
        let mut index: HashMap<[i64; 3], usize> = HashMap::new();
        let mut sums: Vec<Vector3<f64>> = Vec::new();
        let mut weights: Vec<usize> = Vec::new();
        let mut of_point = Vec::with_capacity(points.len());
        for p in points
            .iter()
            .filter(|p| p.coords.iter().all(|c| c.is_finite()))
        {
            let v = *index.entry(voxel_key(p, voxel)).or_insert_with(|| {
                sums.push(Vector3::zeros());
                weights.push(0);
                sums.len() - 1
            });
            sums[v] += p.coords;
            weights[v] += 1;
            of_point.push(v);
        }
        let centres = sums
            .iter()
            .zip(&weights)
            .map(|(s, &w)| Point3::from(s / w as f64))
            .collect();
        Self {
            centres,
            weights,
            total: of_point.len(),
            of_point,
        }
    }
}

/// The RANSAC hypothesis with the most inlier points among the scoring sample; ties keep the
/// first. The first point of each hypothesis is a random input point (so dense surfaces are
/// tried more often), the other two random voxels near it.
fn best_hypothesis(voxels: &Voxels, options: &PlaneOptions) -> Option<Plane> {
    let centres = &voxels.centres;
    let grid = PointGrid::new(centres, options.sample_radius);
    // Scoring on an evenly strided subset keeps each hypothesis cheap on large clouds.
    let stride = centres.len().div_ceil(4096).max(1);
    let sample: Vec<(Point3<f64>, usize)> = centres
        .iter()
        .zip(&voxels.weights)
        .step_by(stride)
        .map(|(c, &w)| (*c, w))
        .collect();
    let mut rng = SplitMix64::new(options.seed);
    let mut pick = |n: usize| (rng.next_u64() % n as u64) as usize;
    let mut best: Option<(usize, Plane)> = None;
    let mut near: Vec<usize> = Vec::new();
    for _ in 0..options.iterations {
        let first = voxels.of_point[pick(voxels.of_point.len())];
        near.clear();
        grid.for_each_within(&centres[first], options.sample_radius, |i, _| {
            if i != first {
                near.push(i);
            }
        });
        if near.len() < 2 {
            continue;
        }
        let second = near[pick(near.len())];
        let third = near[pick(near.len())];
        let (a, b, c) = (centres[first], centres[second], centres[third]);
        // Nearly collinear triples give a normal that is mostly noise.
        let cross = (b - a).cross(&(c - a));
        let Some(normal) = Unit::try_new(cross, 1e-3 * options.sample_radius.powi(2)) else {
            continue;
        };
        let plane = Plane::through(&a, normal);
        let score: usize = sample
            .iter()
            .filter(|(p, _)| plane.signed_distance(p).abs() <= options.distance)
            .map(|(_, w)| w)
            .sum();
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, plane));
        }
    }
    best.map(|(_, plane)| plane)
}

fn inlier_mask(voxels: &[Point3<f64>], plane: &Plane, distance: f64) -> Vec<bool> {
    voxels
        .iter()
        .map(|v| plane.signed_distance(v).abs() <= distance)
        .collect()
}

/// The least-squares plane of the masked voxels, each weighted by its points (the eigenvector
/// of the smallest eigenvalue of their covariance), or `None` for fewer than 3 voxels or a line.
fn least_squares(voxels: &Voxels, mask: &[bool]) -> Option<Plane> {
    let chosen = || {
        voxels
            .centres
            .iter()
            .zip(&voxels.weights)
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|((p, &w), _)| (p, w as f64))
    };
    if chosen().count() < 3 {
        return None;
    }
    let total: f64 = chosen().map(|(_, w)| w).sum();
    let centroid = chosen().map(|(p, w)| p.coords * w).sum::<Vector3<f64>>() / total;
    let mut covariance = Matrix3::zeros();
    for (p, w) in chosen() {
        let d = p.coords - centroid;
        covariance += d * d.transpose() * w;
    }
    let eigen = SymmetricEigen::new(covariance / total);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    // A line (two vanishing eigenvalues) has no plane.
    if eigen.eigenvalues[order[1]] <= 1e-12 {
        return None;
    }
    let normal = Unit::try_new(eigen.eigenvectors.column(order[0]).into_owned(), 1e-12)?;
    Some(Plane::through(&Point3::from(centroid), normal))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_plane(n: usize, spacing: f64, lift: impl Fn(f64, f64) -> f64) -> Vec<Point3<f64>> {
        let mut out = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (i as f64 * spacing, j as f64 * spacing);
                out.push(Point3::new(x, y, lift(x, y)));
            }
        }
        out
    }

    #[test]
    fn a_tilted_plane_with_clutter_is_found_and_faces_the_sensor() {
        let tilt = 0.3_f64;
        let mut points = grid_plane(60, 0.01, |_, y| tilt * y);
        // A box of clutter above the plane.
        for i in 0..15 {
            for j in 0..15 {
                for k in 1..10 {
                    points.push(Point3::new(
                        0.2 + i as f64 * 0.01,
                        0.2 + j as f64 * 0.01,
                        0.06 + tilt * 0.2 + k as f64 * 0.01,
                    ));
                }
            }
        }
        let sensor = Point3::new(0.3, 0.3, 2.0);
        let fit = fit_plane(&points, Some(&sensor), &PlaneOptions::default()).unwrap();
        let truth = Vector3::new(0.0, -tilt, 1.0).normalize();
        assert!(fit.plane.normal.dot(&truth) > 0.9999, "{:?}", fit.plane);
        assert!(fit.plane.signed_distance(&sensor) > 0.0);
        assert!(fit.inlier_voxels >= 3000, "{fit:?}");
        // Without a sensor the clutter's side is up.
        let unseen = fit_plane(&points, None, &PlaneOptions::default()).unwrap();
        assert!(unseen.plane.normal.dot(&truth) > 0.9999);
        assert!(
            matches!(unseen.facing, Facing::Objects { .. }),
            "{unseen:?}"
        );
        // Seen from below, the normal turns round.
        let sensor_below = Point3::new(0.3, 0.3, -2.0);
        let below = fit_plane(&points, Some(&sensor_below), &PlaneOptions::default()).unwrap();
        assert_eq!(below.facing, Facing::Sensor);
        assert!(below.plane.normal.dot(&truth) < -0.9999);
    }

    #[test]
    fn same_input_same_plane() {
        let points = grid_plane(40, 0.012, |x, _| 0.1 * x + 0.002 * (x * 997.0).sin());
        let o = PlaneOptions::default();
        let s = Point3::new(0.0, 0.0, 1.0);
        assert_eq!(
            fit_plane(&points, Some(&s), &o),
            fit_plane(&points, Some(&s), &o)
        );
    }

    #[test]
    fn no_plane_in_a_volume_of_scattered_points() {
        let mut rng = SplitMix64::new(3);
        let points: Vec<Point3<f64>> = (0..20_000)
            .map(|_| Point3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()))
            .collect();
        let err = fit_plane(&points, None, &PlaneOptions::default()).unwrap_err();
        assert!(matches!(err, NoPlane::TooSmall { .. }), "{err:?}");
        assert_eq!(
            fit_plane(&points[..2], None, &PlaneOptions::default()),
            Err(NoPlane::TooFewPoints { points: 2 })
        );
    }
}

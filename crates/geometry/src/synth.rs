//! Deterministic synthetic point clouds for tests, examples and benchmarks: uniform surface
//! samples of boxes, spheres and cylinders with Gaussian sensor noise, optionally only the
//! surfaces a viewpoint can see (a one-sided view, as a depth camera gives).

use nalgebra::{Point3, Vector3};

use super::rng::SplitMix64;

/// A solid whose surface is sampled. Cylinders stand on `base` with their axis along +z.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// An axis-aligned box.
    Box {
        /// Centre of the box.
        center: Point3<f64>,
        /// Half the edge lengths.
        half_extents: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Centre.
        center: Point3<f64>,
        /// Radius.
        radius: f64,
    },
    /// An upright cylinder; a cup is one with `bottom` and without `top`.
    Cylinder {
        /// Centre of the bottom disc.
        base: Point3<f64>,
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
        /// Whether the top disc is part of the surface.
        top: bool,
        /// Whether the bottom disc is part of the surface.
        bottom: bool,
    },
}

/// How a shape is sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampling {
    /// Surface samples drawn before the view filter.
    pub points: usize,
    /// Standard deviation of the isotropic Gaussian noise added to every point (metres).
    pub noise: f64,
    /// Seed; the same seed gives the same cloud.
    pub seed: u64,
    /// Keep only samples whose outward surface normal faces this point.
    pub viewpoint: Option<Point3<f64>>,
}

impl Sampling {
    /// `points` samples with 1 mm noise (a Kinect at arm's length is worse; voxels average it),
    /// all surfaces kept.
    pub fn new(points: usize, seed: u64) -> Self {
        Self {
            points,
            noise: 0.001,
            seed,
            viewpoint: None,
        }
    }
}

/// Surface samples of `shape`.
pub fn sample(shape: &Shape, sampling: &Sampling) -> Vec<Point3<f64>> {
    let mut rng = SplitMix64::new(sampling.seed);
    let mut out = Vec::with_capacity(sampling.points);
    for _ in 0..sampling.points {
        let (p, n) = surface_point(shape, &mut rng);
        let noise = Vector3::new(
            rng.next_gaussian(),
            rng.next_gaussian(),
            rng.next_gaussian(),
        ) * sampling.noise;
        if let Some(view) = sampling.viewpoint {
            if n.dot(&(view - p)) <= 0.0 {
                continue;
            }
        }
        out.push(p + noise);
    }
    out
}

/// Index into `weights` chosen with probability proportional to the weight.
fn pick(weights: &[f64], rng: &mut SplitMix64) -> usize {
    let total: f64 = weights.iter().sum();
    let mut t = rng.next_f64() * total;
    for (i, w) in weights.iter().enumerate() {
        if t < *w {
            return i;
        }
        t -= w;
    }
    weights.len() - 1
}

/// One uniform surface point and its outward normal.
fn surface_point(shape: &Shape, rng: &mut SplitMix64) -> (Point3<f64>, Vector3<f64>) {
    match shape {
        Shape::Box {
            center,
            half_extents: h,
        } => {
            let areas = [
                h.y * h.z,
                h.y * h.z,
                h.x * h.z,
                h.x * h.z,
                h.x * h.y,
                h.x * h.y,
            ];
            let face = pick(&areas, rng);
            let axis = face / 2;
            let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
            let mut local = Vector3::new(
                h.x * (2.0 * rng.next_f64() - 1.0),
                h.y * (2.0 * rng.next_f64() - 1.0),
                h.z * (2.0 * rng.next_f64() - 1.0),
            );
            local[axis] = sign * h[axis];
            let mut n = Vector3::zeros();
            n[axis] = sign;
            (center + local, n)
        }
        Shape::Sphere { center, radius } => {
            let z = 2.0 * rng.next_f64() - 1.0;
            let phi = std::f64::consts::TAU * rng.next_f64();
            let r = (1.0 - z * z).sqrt();
            let n = Vector3::new(r * phi.cos(), r * phi.sin(), z);
            (center + n * *radius, n)
        }
        Shape::Cylinder {
            base,
            radius,
            height,
            top,
            bottom,
        } => {
            let disc = std::f64::consts::PI * radius * radius;
            let areas = [
                std::f64::consts::TAU * radius * height,
                if *top { disc } else { 0.0 },
                if *bottom { disc } else { 0.0 },
            ];
            let part = pick(&areas, rng);
            let phi = std::f64::consts::TAU * rng.next_f64();
            let (c, sn) = (phi.cos(), phi.sin());
            match part {
                0 => {
                    let z = height * rng.next_f64();
                    (
                        base + Vector3::new(radius * c, radius * sn, z),
                        Vector3::new(c, sn, 0.0),
                    )
                }
                _ => {
                    // sqrt makes the disc uniform in area.
                    let r = radius * rng.next_f64().sqrt();
                    let (z, nz) = if part == 1 {
                        (*height, 1.0)
                    } else {
                        (0.0, -1.0)
                    };
                    (
                        base + Vector3::new(r * c, r * sn, z),
                        Vector3::new(0.0, 0.0, nz),
                    )
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_samples_lie_on_the_surface() {
        let shape = Shape::Box {
            center: Point3::new(1.0, 0.0, 0.0),
            half_extents: Vector3::new(0.1, 0.2, 0.3),
        };
        let mut sampling = Sampling::new(1000, 3);
        sampling.noise = 0.0;
        let pts = sample(&shape, &sampling);
        assert_eq!(pts.len(), 1000);
        for p in &pts {
            let l = p - Point3::new(1.0, 0.0, 0.0);
            let on_face = (l.x.abs() - 0.1).abs() < 1e-12
                || (l.y.abs() - 0.2).abs() < 1e-12
                || (l.z.abs() - 0.3).abs() < 1e-12;
            assert!(on_face, "{p:?}");
        }
        assert_eq!(pts, sample(&shape, &sampling));
    }

    #[test]
    fn one_sided_view_keeps_the_near_half_of_a_sphere() {
        let shape = Shape::Sphere {
            center: Point3::origin(),
            radius: 0.05,
        };
        let mut sampling = Sampling::new(2000, 4);
        sampling.viewpoint = Some(Point3::new(10.0, 0.0, 0.0));
        let pts = sample(&shape, &sampling);
        assert!(pts.iter().all(|p| p.x > -0.005));
        assert!((800..1200).contains(&pts.len()));
    }
}

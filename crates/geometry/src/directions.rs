//! Sets of blocked directions — unions of cones of one half-angle around unit axes — and the
//! questions asked of them: is a direction free, how much of the sphere is free, and which free
//! direction is closest to a preferred one.

use nalgebra::{Unit, Vector3};

/// Directions of the Fibonacci lattice used for [`free_fraction`] and as the fallback search of
/// [`best_free`]: about 0.6° apart on average, and the estimate's error is below 0.1 %.
const LATTICE: usize = 4096;

/// Margin (radians) by which constructed boundary directions step outside a cone, so that
/// rounding never puts them back inside.
const STEP_OUT: f64 = 1e-9;

/// A union of open cones: direction `d` is blocked when `d · axis > cos(half_angle)` for some
/// axis, i.e. when it lies strictly within `half_angle_deg` of an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Cones {
    /// The cone axes (unit).
    pub axes: Vec<Unit<Vector3<f64>>>,
    /// The half-angle of every cone, degrees.
    pub half_angle_deg: f64,
}

impl Cones {
    /// Whether the unit direction `u` lies outside every cone.
    fn is_free_unit(&self, u: &Vector3<f64>) -> bool {
        let c = self.half_angle_deg.to_radians().cos();
        self.axes.iter().all(|a| a.dot(u) <= c)
    }

    /// Whether `dir` is free; zero or non-finite directions are not free (they are no direction).
    pub fn is_free(&self, dir: &Vector3<f64>) -> bool {
        match unit(dir) {
            Some(u) => self.is_free_unit(&u),
            None => false,
        }
    }

    /// Fraction of the unit sphere outside every cone, estimated on a fixed Fibonacci lattice of
    /// 4096 directions (deterministic; error well below 0.1 %).
    pub fn free_fraction(&self) -> f64 {
        let free = fibonacci_lattice(LATTICE)
            .filter(|u| self.is_free_unit(u))
            .count();
        free as f64 / LATTICE as f64
    }

    /// The free direction closest in angle to `preferred`: `preferred` itself when it is free;
    /// otherwise the best of the exact candidates (the nearest point of each cone boundary and
    /// the crossings of every two boundaries, which is where the optimum of a union of cones lies)
    /// and, as a fallback, the best free lattice direction. `None` when nothing is free or
    /// `preferred` is no direction.
    pub fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        let p = unit(preferred)?;
        if self.is_free_unit(&p) {
            return Some(Unit::new_unchecked(p));
        }
        let out = self.half_angle_deg.to_radians() + STEP_OUT;
        let mut candidates: Vec<Vector3<f64>> = Vec::new();
        for a in &self.axes {
            let w = p - a.into_inner() * a.dot(&p);
            let w = unit(&w).unwrap_or_else(|| any_perpendicular(a));
            candidates.push(a.into_inner() * out.cos() + w * out.sin());
        }
        for (i, a) in self.axes.iter().enumerate() {
            for b in &self.axes[i + 1..] {
                candidates.extend(boundary_crossings(a, b, out));
            }
        }
        candidates.extend(fibonacci_lattice(LATTICE));
        let mut best: Option<Vector3<f64>> = None;
        for c in candidates {
            if self.is_free_unit(&c) && best.is_none_or(|b| c.dot(&p) > b.dot(&p)) {
                best = Some(c);
            }
        }
        best.and_then(|b| Unit::try_new(b, 1e-12))
    }
}

/// `v / |v|`, or `None` for zero or non-finite vectors.
fn unit(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    if !v.iter().all(|c| c.is_finite()) {
        return None;
    }
    Unit::try_new(*v, 1e-12).map(Unit::into_inner)
}

/// A fixed unit vector perpendicular to `a`.
pub fn any_perpendicular(a: &Unit<Vector3<f64>>) -> Vector3<f64> {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    a.cross(&helper).normalize()
}

/// The (up to two) unit directions at angle `angle` from both `a` and `b`.
fn boundary_crossings(
    a: &Unit<Vector3<f64>>,
    b: &Unit<Vector3<f64>>,
    angle: f64,
) -> Vec<Vector3<f64>> {
    let g = a.dot(b);
    let Some(n) = unit(&a.cross(b)) else {
        return Vec::new();
    };
    let h = angle.cos();
    // By symmetry the crossing is s·(a + b) + t·n with s = h / (1 + g).
    let s = h / (1.0 + g);
    let t2 = 1.0 - 2.0 * h * s;
    if t2.is_nan() || t2 < 0.0 {
        return Vec::new();
    }
    let t = t2.sqrt();
    let base = (a.into_inner() + b.into_inner()) * s;
    vec![base + n * t, base - n * t]
}

/// `n` directions spread evenly over the sphere (golden-angle spiral), in a fixed order.
pub fn fibonacci_lattice(n: usize) -> impl Iterator<Item = Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n).map(move |i| {
        let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = golden * i as f64;
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u(x: f64, y: f64, z: f64) -> Unit<Vector3<f64>> {
        Unit::new_normalize(Vector3::new(x, y, z))
    }

    #[test]
    fn hemisphere_fraction_and_best() {
        let axes = [u(0.0, 0.0, -1.0)];
        let cones = Cones {
            axes: axes.to_vec(),
            half_angle_deg: 90.0,
        };
        assert!((cones.free_fraction() - 0.5).abs() < 0.002);
        assert!(cones.is_free(&Vector3::z()));
        assert!(!cones.is_free(&-Vector3::z()));
        assert!(!cones.is_free(&Vector3::zeros()));
        let best = cones.best_free(&-Vector3::z()).unwrap();
        assert!(cones.is_free(&best));
        assert!(best.z.abs() < 1e-6);
    }

    #[test]
    fn boxed_in_leaves_a_cap() {
        let axes = [
            u(1.0, 0.0, 0.0),
            u(-1.0, 0.0, 0.0),
            u(0.0, 1.0, 0.0),
            u(0.0, -1.0, 0.0),
            u(0.0, 0.0, -1.0),
        ];
        let cones = Cones {
            axes: axes.to_vec(),
            half_angle_deg: 80.0,
        };
        assert!(cones.is_free(&Vector3::z()));
        let tilted = Vector3::new(0.3, 0.0, 1.0);
        assert!(!cones.is_free(&tilted));
        // The best free direction next to a blocked preference is on the cap's rim.
        let best = cones.best_free(&tilted).unwrap();
        assert!(cones.is_free(&best));
        assert!((best.dot(&Vector3::z()).acos().to_degrees() - 10.0).abs() < 1e-6);
        let crossings = boundary_crossings(&axes[0], &axes[2], 80f64.to_radians());
        for c in crossings {
            assert!((c.dot(&axes[0]) - 80f64.to_radians().cos()).abs() < 1e-12);
            assert!((c.norm() - 1.0).abs() < 1e-12);
        }
    }

    fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a.dot(b) / (a.norm() * b.norm()))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    }

    /// Fraction of the sphere within `half_angle_deg` of an axis, for one cone.
    fn cap(half_angle_deg: f64) -> f64 {
        (1.0 - half_angle_deg.to_radians().cos()) / 2.0
    }

    #[test]
    fn the_lattice_is_a_golden_angle_spiral_of_unit_directions() {
        let n = 64;
        let points: Vec<_> = fibonacci_lattice(n).collect();
        assert_eq!(points.len(), n);
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        for (i, p) in points.iter().enumerate() {
            assert!((p.norm() - 1.0).abs() < 1e-12, "{i}: |{p:?}| != 1");
            // Equal-area bands: z steps down by 2/n from 1 - 1/n.
            let z = 1.0 - (2 * i + 1) as f64 / n as f64;
            assert!((p.z - z).abs() < 1e-12, "{i}: z {} != {z}", p.z);
            // Each point turns by the golden angle about z from the one before.
            if i > 0 {
                let q = points[i - 1];
                let turn = (q.x * p.y - q.y * p.x).atan2(q.x * p.x + q.y * p.y);
                let want = (golden + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                assert!((turn - want).abs() < 1e-9, "{i}: turn {turn} != {want}");
            }
        }
    }

    #[test]
    fn free_fraction_of_disjoint_cones_is_one_minus_their_caps() {
        // Three cones of different sizes, far enough apart not to overlap, none symmetric
        // about the others: the free fraction is exact up to the lattice's error.
        let axes = [u(1.0, 0.0, 0.0), u(0.0, 0.0, 1.0), u(-1.0, -1.0, -1.0)];
        for half in [10.0, 25.0, 40.0] {
            let cones = Cones {
                axes: axes.to_vec(),
                half_angle_deg: half,
            };
            let exact = 1.0 - 3.0 * cap(half);
            let got = cones.free_fraction();
            assert!((got - exact).abs() < 1e-3, "{half}°: {got} != {exact}");
        }
        // One cone off every lattice symmetry.
        let one = Cones {
            axes: vec![u(0.3, -0.5, 0.8)],
            half_angle_deg: 60.0,
        };
        assert!((one.free_fraction() - (1.0 - cap(60.0))).abs() < 1e-3);
    }

    #[test]
    fn best_free_lies_where_two_cone_boundaries_cross() {
        // `preferred` (up) is inside both cones, 20° from each axis; the nearest rim point of
        // each cone is inside the other, so the optimum is where the rims cross, off to ±y,
        // acos(cos 30° / cos 20°) = 22.838° from up. The lattice alone is ~0.5° off.
        let tilt = 20f64.to_radians();
        let cones = Cones {
            axes: vec![
                u(tilt.sin(), 0.0, tilt.cos()),
                u(-tilt.sin(), 0.0, tilt.cos()),
            ],
            half_angle_deg: 30.0,
        };
        let best = cones.best_free(&Vector3::z()).unwrap();
        assert!(cones.is_free(&best));
        let want = (30f64.to_radians().cos() / tilt.cos()).acos().to_degrees();
        assert!(
            (angle_deg(&best, &Vector3::z()) - want).abs() < 1e-6,
            "{best:?}"
        );
        assert!(best.x.abs() < 1e-9 && best.y.abs() > 0.3, "{best:?}");
    }

    #[test]
    fn best_free_is_the_closest_candidate_not_the_first() {
        // The first cone's rim point nearest `preferred` is free but 150° away; the second
        // cone, which blocks `preferred`, has its rim 5° away.
        let cones = Cones {
            axes: vec![
                u(0.0, 0.0, -1.0),
                u(5f64.to_radians().sin(), 0.0, 5f64.to_radians().cos()),
            ],
            half_angle_deg: 10.0,
        };
        let best = cones.best_free(&Vector3::z()).unwrap();
        assert!(
            (angle_deg(&best, &Vector3::z()) - 5.0).abs() < 1e-6,
            "{best:?}"
        );
    }

    #[test]
    fn best_free_from_a_cone_axis_steps_out_by_the_half_angle() {
        // Preferred exactly on an axis: every rim point is as near, and one must be found
        // however the axis lies (x, y, z, and one where |x| is exactly 0.9).
        for axis in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            Vector3::new(0.9, (1.0f64 - 0.81).sqrt(), 0.0),
        ] {
            let cones = Cones {
                axes: vec![Unit::new_normalize(axis)],
                half_angle_deg: 30.0,
            };
            let best = cones.best_free(&axis).unwrap();
            assert!(cones.is_free(&best));
            assert!(
                (angle_deg(&best, &axis) - 30.0).abs() < 1e-6,
                "{axis:?}: {best:?}"
            );
        }
    }

    #[test]
    fn crossings_lie_on_both_boundaries() {
        let a = u(1.0, 0.2, 0.0);
        let b = u(0.1, 1.0, 0.3);
        let angle = 70f64.to_radians();
        let crossings = boundary_crossings(&a, &b, angle);
        assert_eq!(crossings.len(), 2);
        assert!(
            (crossings[0] - crossings[1]).norm() > 0.1,
            "two distinct points"
        );
        for c in &crossings {
            assert!((c.norm() - 1.0).abs() < 1e-12);
            assert!((c.dot(&a) - angle.cos()).abs() < 1e-12);
            assert!((c.dot(&b) - angle.cos()).abs() < 1e-12);
        }
        // Rims that do not meet (axes 90° apart, 30° cones) and parallel axes cross nowhere.
        assert!(boundary_crossings(&u(1.0, 0.0, 0.0), &u(0.0, 1.0, 0.0), 0.5).is_empty());
        assert!(boundary_crossings(&a, &a, angle).is_empty());
    }

    #[test]
    fn non_finite_directions_are_no_direction() {
        let cones = Cones {
            axes: vec![u(0.0, 0.0, -1.0)],
            half_angle_deg: 10.0,
        };
        for bad in [
            Vector3::new(f64::NAN, 0.0, 1.0),
            Vector3::new(f64::INFINITY, 0.0, 0.0),
        ] {
            assert!(!cones.is_free(&bad));
            assert!(cones.best_free(&bad).is_none());
        }
        assert!(cones.is_free(&Vector3::new(0.0, 0.0, 3.0)), "any length");
    }

    #[test]
    fn fully_blocked_has_no_best() {
        let axes = [u(0.0, 0.0, 1.0), u(0.0, 0.0, -1.0)];
        let cones = Cones {
            axes: axes.to_vec(),
            half_angle_deg: 91.0,
        };
        assert_eq!(cones.free_fraction(), 0.0);
        assert!(cones.best_free(&Vector3::x()).is_none());
    }
}

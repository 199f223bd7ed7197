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
fn any_perpendicular(a: &Unit<Vector3<f64>>) -> Vector3<f64> {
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

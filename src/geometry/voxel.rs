//! Voxel-grid downsampling: one centroid per occupied voxel, in voxel-key order.

use nalgebra::Point3;

use super::GeometryError;

/// The integer key of the voxel holding `p` (saturating casts: absurd coordinates cannot panic).
pub(crate) fn voxel_key(p: &Point3<f64>, voxel: f64) -> [i64; 3] {
    [
        (p.x / voxel).floor() as i64,
        (p.y / voxel).floor() as i64,
        (p.z / voxel).floor() as i64,
    ]
}

/// Replaces the points in each occupied cube of edge `voxel` (metres, grid anchored at the
/// origin) by their centroid. The output is sorted by voxel key (x, then y, then z index), so it
/// does not depend on the input order except through floating-point summation order, which is
/// fixed by a stable sort.
///
/// Non-finite points are skipped (they carry no position); `voxel` must be finite and positive.
pub fn voxel_downsample(
    points: &[Point3<f64>],
    voxel: f64,
) -> Result<Vec<Point3<f64>>, GeometryError> {
    if !(voxel.is_finite() && voxel > 0.0) {
        return Err(GeometryError::BadConfig {
            field: "voxel",
            value: voxel,
            expected: "a finite length > 0 in metres",
        });
    }
    let mut keyed: Vec<([i64; 3], Point3<f64>)> = points
        .iter()
        .filter(|p| p.coords.iter().all(|c| c.is_finite()))
        .map(|p| (voxel_key(p, voxel), *p))
        .collect();
    // Stable: points of one voxel are summed in input order, so the output is reproducible.
    keyed.sort_by_key(|(k, _)| *k);
    let mut out = Vec::new();
    let mut i = 0;
    while i < keyed.len() {
        let key = keyed[i].0;
        let mut sum = nalgebra::Vector3::zeros();
        let mut n = 0usize;
        while i < keyed.len() && keyed[i].0 == key {
            sum += keyed[i].1.coords;
            n += 1;
            i += 1;
        }
        out.push(Point3::from(sum / n as f64));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centroid_per_voxel_sorted() {
        let pts = [
            Point3::new(0.15, 0.0, 0.0),
            Point3::new(0.01, 0.01, 0.01),
            Point3::new(0.03, 0.03, 0.03),
            Point3::new(f64::NAN, 0.0, 0.0),
        ];
        let v = voxel_downsample(&pts, 0.1).unwrap();
        assert_eq!(v.len(), 2);
        assert!((v[0] - Point3::new(0.02, 0.02, 0.02)).norm() < 1e-12);
        assert_eq!(v[1], Point3::new(0.15, 0.0, 0.0));
    }

    #[test]
    fn bad_voxel_is_an_error() {
        assert!(voxel_downsample(&[], 0.0).is_err());
        assert!(voxel_downsample(&[], f64::NAN).is_err());
        assert_eq!(voxel_downsample(&[], 0.01).unwrap(), vec![]);
    }
}

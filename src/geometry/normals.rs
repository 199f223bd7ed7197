//! Surface normals by PCA over a voxel's neighbourhood (the eigenvector of the smallest
//! eigenvalue of the neighbourhood's covariance), with the degenerate cases refused.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

use super::grid::PointGrid;

/// Why a voxel has no usable normal; counted per neighbour so callers can see what was lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalRejection {
    /// Fewer than 3 voxels in the neighbourhood: no plane is defined.
    TooFewPoints,
    /// The neighbourhood is a line (two small eigenvalues): the normal may turn freely about it.
    Linear,
    /// The two smallest eigenvalues are nearly equal: the smallest eigenvector is arbitrary.
    Ambiguous,
    /// The neighbourhood is not flat (surface variation above the limit): it straddles an edge
    /// or corner, whose PCA normal points between the faces and would tilt the clusters.
    NotFlat,
}

/// A unit normal with an arbitrary but deterministic sign (its largest component is positive).
pub fn pca_normal(
    grid: &PointGrid,
    at: &Point3<f64>,
    radius: f64,
    max_surface_variation: f64,
) -> Result<Unit<Vector3<f64>>, NormalRejection> {
    let mut n = 0usize;
    let mut sum = Vector3::zeros();
    grid.for_each_within(at, radius, |_, q| {
        n += 1;
        sum += q.coords;
    });
    if n < 3 {
        return Err(NormalRejection::TooFewPoints);
    }
    let mean = sum / n as f64;
    let mut cov = Matrix3::zeros();
    grid.for_each_within(at, radius, |_, q| {
        let d = q.coords - mean;
        cov += d * d.transpose();
    });
    cov /= n as f64;
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let l: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i].max(0.0)).collect();
    let total = l[0] + l[1] + l[2];
    if total <= 0.0 || l[1] < 0.01 * l[2] {
        return Err(NormalRejection::Linear);
    }
    if l[1] - l[0] < 0.05 * l[2] {
        return Err(NormalRejection::Ambiguous);
    }
    if l[0] / total > max_surface_variation {
        return Err(NormalRejection::NotFlat);
    }
    let v: Vector3<f64> = eig.eigenvectors.column(order[0]).into_owned();
    let (imax, _) = v.iamax_full();
    let v = if v[imax] < 0.0 { -v } else { v };
    Ok(Unit::new_normalize(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(tilt: f64) -> Vec<Point3<f64>> {
        let mut pts = Vec::new();
        for i in -5..=5 {
            for j in -5..=5 {
                let (x, y) = (i as f64 * 0.0075, j as f64 * 0.0075);
                pts.push(Point3::new(x, y, tilt * x));
            }
        }
        pts
    }

    #[test]
    fn flat_axis_aligned_patch_has_z_normal() {
        let pts = plane(0.0);
        let g = PointGrid::new(&pts, 0.015);
        let n = pca_normal(&g, &Point3::origin(), 0.02, 0.05).unwrap();
        assert!((n.z - 1.0).abs() < 1e-9, "{n:?}");
    }

    #[test]
    fn tilted_patch() {
        let pts = plane(1.0);
        let g = PointGrid::new(&pts, 0.015);
        let n = pca_normal(&g, &Point3::origin(), 0.02, 0.05).unwrap();
        let want = Vector3::new(-1.0, 0.0, 1.0).normalize();
        assert!(n.dot(&want).abs() > 0.999, "{n:?}");
    }

    #[test]
    fn degenerate_neighbourhoods_are_refused() {
        let two = [Point3::origin(), Point3::new(0.005, 0.0, 0.0)];
        let g = PointGrid::new(&two, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), 0.02, 0.05),
            Err(NormalRejection::TooFewPoints)
        );
        let line: Vec<_> = (0..5)
            .map(|i| Point3::new(i as f64 * 0.004, 0.0, 0.0))
            .collect();
        let g = PointGrid::new(&line, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), 0.02, 0.05),
            Err(NormalRejection::Linear)
        );
        // An edge: two perpendicular half-planes meeting at x = 0.
        let mut edge = Vec::new();
        for i in 0..=3 {
            for j in -3..=3 {
                let (s, t) = (i as f64 * 0.0075, j as f64 * 0.0075);
                edge.push(Point3::new(s, t, 0.0));
                edge.push(Point3::new(0.0, t, -s));
            }
        }
        let g = PointGrid::new(&edge, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), 0.02, 0.05),
            Err(NormalRejection::NotFlat)
        );
    }
}

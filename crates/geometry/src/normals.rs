//! Surface normals by PCA over a voxel's neighbourhood (the eigenvector of the smallest
//! eigenvalue of the neighbourhood's covariance), with the degenerate cases refused.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

use super::grid::PointGrid;

/// Why a voxel has no usable normal; counted per neighbour so callers can see what was lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalRejection {
    /// Fewer than 3 voxels in the neighbourhood (or in its plane): no plane is defined.
    TooFewPoints,
    /// The neighbourhood is a line (two small eigenvalues): the normal may turn freely about it.
    Linear,
    /// The two smallest eigenvalues are nearly equal: the smallest eigenvector is arbitrary.
    Ambiguous,
    /// Too few of the neighbourhood's voxels lie on one plane: the voxel sits on an edge or a
    /// corner, whose least-squares normal points between the faces and would tilt the clusters.
    NotFlat,
}

/// How normals are fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// Neighbourhood radius around the voxel (metres).
    pub radius: f64,
    /// Voxels farther than this from the fitted plane are outliers (metres).
    pub tolerance: f64,
    /// The share of the neighbourhood that must lie on the final plane.
    pub min_inlier_share: f64,
}

/// Refits after dropping outliers at most this many times; two suffice in practice (the first
/// fit of a voxel near an edge is tilted, the second is on the voxel's own face).
const REFITS: usize = 3;

/// The unit normal at `at`: the eigenvector of the smallest eigenvalue of the covariance of the
/// voxels within `fit.radius`, refitted on the voxels within `fit.tolerance` of the plane until
/// that set is stable (so a voxel one row from an edge gets its own face's normal, not the
/// average of both faces). Its sign is arbitrary but deterministic: the largest component is
/// positive.
pub fn pca_normal(
    grid: &PointGrid,
    at: &Point3<f64>,
    fit: &PlaneFit,
) -> Result<Unit<Vector3<f64>>, NormalRejection> {
    let mut hood: Vec<Vector3<f64>> = Vec::new();
    grid.for_each_within(at, fit.radius, |_, q| hood.push(q.coords));
    let mut inliers: Vec<bool> = vec![true; hood.len()];
    let mut plane = fit_plane(&hood, &inliers)?;
    for _ in 0..REFITS {
        let next: Vec<bool> = hood
            .iter()
            .map(|q| (q - plane.1).dot(&plane.0).abs() <= fit.tolerance)
            .collect();
        if next == inliers {
            break;
        }
        inliers = next;
        plane = fit_plane(&hood, &inliers)?;
    }
    let on_plane = inliers.iter().filter(|&&i| i).count();
    if (on_plane as f64) < fit.min_inlier_share * hood.len() as f64 {
        return Err(NormalRejection::NotFlat);
    }
    let v = plane.0;
    let (imax, _) = v.iamax_full();
    let v = if v[imax] < 0.0 { -v } else { v };
    Ok(Unit::new_normalize(v))
}

/// Least-squares plane (unit normal, centroid) through the selected points.
fn fit_plane(
    points: &[Vector3<f64>],
    selected: &[bool],
) -> Result<(Vector3<f64>, Vector3<f64>), NormalRejection> {
    let chosen: Vec<&Vector3<f64>> = points
        .iter()
        .zip(selected)
        .filter_map(|(p, &s)| s.then_some(p))
        .collect();
    if chosen.len() < 3 {
        return Err(NormalRejection::TooFewPoints);
    }
    let mean = chosen.iter().copied().sum::<Vector3<f64>>() / chosen.len() as f64;
    let mut cov = Matrix3::zeros();
    for q in &chosen {
        let d = *q - mean;
        cov += d * d.transpose();
    }
    // The scatter matrix: the covariance times the count, which changes no eigenvector and
    // no ratio of eigenvalues below.
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let l: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i].max(0.0)).collect();
    if l[2] <= 0.0 || l[1] < 0.01 * l[2] {
        return Err(NormalRejection::Linear);
    }
    if l[1] - l[0] < 0.05 * l[2] {
        return Err(NormalRejection::Ambiguous);
    }
    let v: Vector3<f64> = eig.eigenvectors.column(order[0]).into_owned();
    Ok((v.normalize(), mean))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIT: PlaneFit = PlaneFit {
        radius: 0.02,
        tolerance: 0.00375,
        min_inlier_share: 0.7,
    };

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
        let n = pca_normal(&g, &Point3::origin(), &FIT).unwrap();
        assert!((n.z - 1.0).abs() < 1e-9, "{n:?}");
    }

    #[test]
    fn tilted_patch() {
        let pts = plane(1.0);
        let g = PointGrid::new(&pts, 0.015);
        let n = pca_normal(&g, &Point3::origin(), &FIT).unwrap();
        let want = Vector3::new(-1.0, 0.0, 1.0).normalize();
        assert!(n.dot(&want).abs() > 0.999, "{n:?}");
    }

    #[test]
    fn the_normal_points_along_its_largest_component() {
        // Planes through the origin facing many ways, each way and its opposite: the normal
        // is the same line both times, signed so that its largest component is positive.
        let mut r = crate::rng::SplitMix64::new(3);
        for case in 0..40 {
            let n =
                Vector3::new(r.next_gaussian(), r.next_gaussian(), r.next_gaussian()).normalize();
            let n = if case % 2 == 0 { n } else { -n };
            let e1 = n.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
            let e2 = n.cross(&e1);
            let pts: Vec<Point3<f64>> = (-4..=4)
                .flat_map(|i| (-4..=4).map(move |j| (i, j)))
                .map(|(i, j)| Point3::from((e1 * i as f64 + e2 * j as f64) * 0.004))
                .collect();
            let g = PointGrid::new(&pts, 0.015);
            let got = pca_normal(&g, &Point3::origin(), &FIT).unwrap();
            let (imax, _) = n.iamax_full();
            let want = if n[imax] < 0.0 { -n } else { n };
            assert!(
                got.dot(&want) > 1.0 - 1e-9,
                "case {case}: {got:?} for {want:?}"
            );
        }
    }

    #[test]
    fn three_points_make_a_plane_and_a_blob_makes_none() {
        let three = [
            Point3::origin(),
            Point3::new(0.005, 0.0, 0.0),
            Point3::new(0.0, 0.005, 0.0),
        ];
        let g = PointGrid::new(&three, 0.015);
        let n = pca_normal(&g, &Point3::origin(), &FIT).unwrap();
        assert!((n.z - 1.0).abs() < 1e-9, "{n:?}");
        // A solid block of voxels: every direction alike, no normal.
        let blob: Vec<Point3<f64>> = (-2..=2)
            .flat_map(|i| (-2..=2).flat_map(move |j| (-2..=2).map(move |k| (i, j, k))))
            .map(|(i, j, k)| Point3::new(i as f64, j as f64, k as f64) * 0.004)
            .collect();
        let g = PointGrid::new(&blob, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), &FIT),
            Err(NormalRejection::Ambiguous)
        );
    }

    #[test]
    fn exactly_the_required_share_on_the_plane_is_enough() {
        // 7 of 10 voxels on z = 0, 3 of them 12 mm above: a share of exactly 0.7.
        let mut pts: Vec<Point3<f64>> = [
            (0.0, 0.0),
            (0.02, 0.0),
            (-0.02, 0.0),
            (0.0, 0.02),
            (0.0, -0.02),
            (0.02, 0.02),
            (-0.02, -0.02),
        ]
        .iter()
        .map(|&(x, y)| Point3::new(x, y, 0.0))
        .collect();
        pts.extend([
            Point3::new(0.01, -0.01, 0.012),
            Point3::new(-0.01, 0.01, 0.012),
            Point3::new(0.0, 0.0, 0.012),
        ]);
        let fit = PlaneFit {
            radius: 0.05,
            ..FIT
        };
        let g = PointGrid::new(&pts, 0.05);
        let n = pca_normal(&g, &Point3::origin(), &fit).unwrap();
        assert!((n.z - 1.0).abs() < 1e-9, "{n:?}");
        let stricter = PlaneFit {
            min_inlier_share: 0.71,
            ..fit
        };
        assert_eq!(
            pca_normal(&g, &Point3::origin(), &stricter),
            Err(NormalRejection::NotFlat)
        );
    }

    #[test]
    fn degenerate_neighbourhoods_are_refused() {
        let two = [Point3::origin(), Point3::new(0.005, 0.0, 0.0)];
        let g = PointGrid::new(&two, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), &FIT),
            Err(NormalRejection::TooFewPoints)
        );
        let line: Vec<_> = (0..5)
            .map(|i| Point3::new(i as f64 * 0.004, 0.0, 0.0))
            .collect();
        let g = PointGrid::new(&line, 0.015);
        assert_eq!(
            pca_normal(&g, &Point3::origin(), &FIT),
            Err(NormalRejection::Linear)
        );
        // An edge: two perpendicular half-planes meeting at x = 0; and a voxel two rows away
        // from it, which gets its own face's normal.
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
            pca_normal(&g, &Point3::origin(), &FIT),
            Err(NormalRejection::NotFlat)
        );
        let near_edge = pca_normal(&g, &Point3::new(0.015, 0.0, 0.0), &FIT).unwrap();
        assert!((near_edge.z - 1.0).abs() < 1e-9, "{near_edge:?}");
    }
}

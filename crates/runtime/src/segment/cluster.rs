//! Euclidean clustering: connected components of points closer than a tolerance (PCL's
//! `EuclideanClusterExtraction`), on voxel centroids with a hash grid and union-find.

use nalgebra::Point3;

use secc_geometry::PointGrid;

/// The component of every point: points joined by a chain of steps no longer than `tolerance`
/// share one. Components are numbered 0, 1, ... in the order of their first point, so the
/// result depends only on the points and their order.
pub fn euclidean_components(points: &[Point3<f64>], tolerance: f64) -> Vec<usize> {
    let grid = PointGrid::new(points, tolerance);
    let mut parent: Vec<usize> = (0..points.len()).collect();
    for (i, p) in points.iter().enumerate() {
        grid.for_each_within(p, tolerance, |j, _| {
            if j > i {
                union(&mut parent, i, j);
            }
        });
    }
    let mut number: Vec<Option<usize>> = vec![None; points.len()];
    let mut next = 0;
    (0..points.len())
        .map(|i| {
            let root = find(&mut parent, i);
            *number[root].get_or_insert_with(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        // Path halving keeps the trees flat without recursion.
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index is the root, so roots do not depend on the visiting order.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi] = lo;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_join_and_gaps_split() {
        let points: Vec<Point3<f64>> = [0.0, 0.015, 0.03, 0.1, 0.115, 0.5]
            .iter()
            .map(|&x| Point3::new(x, 0.0, 0.0))
            .collect();
        assert_eq!(euclidean_components(&points, 0.02), vec![0, 0, 0, 1, 1, 2]);
        assert_eq!(euclidean_components(&points, 0.01), vec![0, 1, 2, 3, 4, 5]);
        assert!(euclidean_components(&[], 0.02).is_empty());
    }
}

//! Spherical k-means on unit vectors: k-means++ seeding with a fixed seed, centroids
//! re-normalised to unit length every iteration, ties broken by the lower cluster index.

use nalgebra::{Unit, Vector3};

use super::rng::SplitMix64;

/// Iterations after which k-means stops even if assignments still change.
const MAX_ITERATIONS: usize = 100;

/// One cluster: its unit mean direction and the indices of its members (ascending).
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionCluster {
    /// Unit mean of the members.
    pub direction: Unit<Vector3<f64>>,
    /// Indices into the input slice.
    pub members: Vec<usize>,
}

/// Index of the centroid nearest to `v` (largest dot product; the lower index wins ties).
fn nearest(v: &Vector3<f64>, centroids: &[Unit<Vector3<f64>>]) -> usize {
    let mut best = 0;
    for (j, c) in centroids.iter().enumerate().skip(1) {
        if c.dot(v) > centroids[best].dot(v) {
            best = j;
        }
    }
    best
}

/// k-means++ seeding: the first centre uniformly, the next ones with probability proportional
/// to the squared distance to the nearest chosen centre. Stops early when every point coincides
/// with a centre (fewer distinct points than `k`).
fn seed_centroids(
    points: &[Unit<Vector3<f64>>],
    k: usize,
    rng: &mut SplitMix64,
) -> Vec<Unit<Vector3<f64>>> {
    let first = (rng.next_u64() % points.len() as u64) as usize;
    let mut centroids = vec![points[first]];
    let mut d2: Vec<f64> = points
        .iter()
        .map(|p| (p.into_inner() - centroids[0].into_inner()).norm_squared())
        .collect();
    while centroids.len() < k {
        let total: f64 = d2.iter().sum();
        if total <= 0.0 {
            break;
        }
        let target = rng.next_f64() * total;
        // The first point whose running sum exceeds the draw (it has d > 0: the sum just grew
        // past `target >= 0`); the last with d > 0 if rounding put the draw at the total.
        let mut acc = 0.0;
        let pick = d2
            .iter()
            .position(|&d| {
                acc += d;
                acc > target
            })
            .or_else(|| d2.iter().rposition(|&d| d > 0.0))
            .unwrap_or(0);
        let c = points[pick];
        centroids.push(c);
        for (p, d) in points.iter().zip(d2.iter_mut()) {
            *d = d.min((p.into_inner() - c.into_inner()).norm_squared());
        }
    }
    centroids
}

/// Clusters unit vectors into at most `k` groups (`k` is clamped to the number of points;
/// empty clusters are dropped). Deterministic for a given `seed`. Clusters are returned in
/// the order of their seeding.
pub fn spherical_kmeans(
    points: &[Unit<Vector3<f64>>],
    k: usize,
    seed: u64,
) -> Vec<DirectionCluster> {
    let k = k.min(points.len());
    if k == 0 {
        return Vec::new();
    }
    let mut rng = SplitMix64::new(seed);
    let mut centroids = seed_centroids(points, k, &mut rng);
    let mut assignment: Vec<usize> = points.iter().map(|p| nearest(p, &centroids)).collect();
    for _ in 0..MAX_ITERATIONS {
        let mut sums = vec![Vector3::zeros(); centroids.len()];
        for (p, &a) in points.iter().zip(&assignment) {
            sums[a] += p.into_inner();
        }
        for (c, s) in centroids.iter_mut().zip(&sums) {
            // An empty or self-cancelling cluster keeps its previous direction.
            if let Some(u) = Unit::try_new(*s, 1e-12) {
                *c = u;
            }
        }
        let next: Vec<usize> = points.iter().map(|p| nearest(p, &centroids)).collect();
        if next == assignment {
            break;
        }
        assignment = next;
    }
    centroids
        .iter()
        .enumerate()
        .filter_map(|(j, c)| {
            let members: Vec<usize> = (0..points.len()).filter(|&i| assignment[i] == j).collect();
            (!members.is_empty()).then_some(DirectionCluster {
                direction: *c,
                members,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u(x: f64, y: f64, z: f64) -> Unit<Vector3<f64>> {
        Unit::new_normalize(Vector3::new(x, y, z))
    }

    #[test]
    fn separates_two_groups() {
        let pts = vec![
            u(1.0, 0.0, 0.0),
            u(1.0, 0.1, 0.0),
            u(1.0, -0.1, 0.0),
            u(0.0, 0.0, 1.0),
            u(0.1, 0.0, 1.0),
        ];
        let c = spherical_kmeans(&pts, 2, 42);
        assert_eq!(c.len(), 2);
        let mut sizes: Vec<usize> = c.iter().map(|c| c.members.len()).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, vec![2, 3]);
    }

    #[test]
    fn a_tie_goes_to_the_lower_centroid() {
        let (x, y) = (u(1.0, 0.0, 0.0), u(0.0, 1.0, 0.0));
        let between = Vector3::new(1.0, 1.0, 0.0);
        assert_eq!(nearest(&between, &[x, y]), 0);
        assert_eq!(nearest(&between, &[y, x]), 0);
        assert_eq!(nearest(&Vector3::new(0.0, 1.0, 0.1), &[x, y]), 1);
    }

    #[test]
    fn each_seed_is_drawn_in_proportion_to_its_squared_distance() {
        // The k-means++ rule, written out: the second centre is the first point whose running
        // sum of squared distances (to the first centre) exceeds a uniform draw below their
        // total, never a point on the first centre.
        let pts = vec![
            u(1.0, 0.0, 0.0),
            u(1.0, 0.0, 0.0),
            u(1.0, 0.2, 0.0),
            u(0.0, 1.0, 0.0),
            u(0.0, 0.0, 1.0),
            u(-1.0, 0.1, 0.0),
            u(0.3, 0.3, 1.0),
        ];
        let mut seen = vec![0; pts.len()];
        for seed in 0..400 {
            let mut rng = SplitMix64::new(seed);
            let first = (rng.next_u64() % pts.len() as u64) as usize;
            let d2: Vec<f64> = pts
                .iter()
                .map(|p| (p.into_inner() - pts[first].into_inner()).norm_squared())
                .collect();
            let target = rng.next_f64() * d2.iter().sum::<f64>();
            let second = (0..pts.len())
                .find(|&i| d2[i] > 0.0 && d2[..=i].iter().sum::<f64>() > target)
                .expect("a point off the first centre");
            // The third: in proportion to the squared distance to the nearer of the two.
            let d2: Vec<f64> = pts
                .iter()
                .zip(&d2)
                .map(|(p, &d)| d.min((p.into_inner() - pts[second].into_inner()).norm_squared()))
                .collect();
            let target = rng.next_f64() * d2.iter().sum::<f64>();
            let third = (0..pts.len())
                .find(|&i| d2[i] > 0.0 && d2[..=i].iter().sum::<f64>() > target)
                .expect("a point off both centres");
            let seeded = seed_centroids(&pts, 3, &mut SplitMix64::new(seed));
            assert_eq!(
                seeded,
                vec![pts[first], pts[second], pts[third]],
                "seed {seed}"
            );
            seen[second] += 1;
        }
        // Every point off some first centre is drawn at some seed.
        assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
    }

    #[test]
    fn the_clusters_are_a_fixed_point_of_the_iteration() {
        // What k-means converges to: each direction is the unit mean of its members, and each
        // point is a member of the cluster whose direction is nearest (ties to the lower).
        let mut r = SplitMix64::new(9);
        let pts: Vec<Unit<Vector3<f64>>> = (0..150)
            .map(|_| u(r.next_gaussian(), r.next_gaussian(), r.next_gaussian()))
            .collect();
        for seed in 0..20 {
            let clusters = spherical_kmeans(&pts, 5, seed);
            let directions: Vec<_> = clusters.iter().map(|c| c.direction).collect();
            let mut all: Vec<usize> = Vec::new();
            for (j, c) in clusters.iter().enumerate() {
                let sum: Vector3<f64> = c.members.iter().map(|&i| pts[i].into_inner()).sum();
                assert!((sum.normalize() - c.direction.into_inner()).norm() < 1e-9);
                for &i in &c.members {
                    assert_eq!(nearest(&pts[i], &directions), j, "seed {seed}, point {i}");
                }
                all.extend(&c.members);
            }
            all.sort_unstable();
            assert_eq!(all, (0..pts.len()).collect::<Vec<_>>());
        }
    }

    #[test]
    fn k_larger_than_points_and_duplicates() {
        let pts = vec![u(0.0, 0.0, 1.0), u(0.0, 0.0, 1.0)];
        let c = spherical_kmeans(&pts, 8, 1);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].members, vec![0, 1]);
        assert!(spherical_kmeans(&[], 8, 1).is_empty());
    }
}

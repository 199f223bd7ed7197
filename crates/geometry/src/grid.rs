//! A uniform hash grid over points: radius and nearest-neighbour queries in O(points nearby).
//!
//! Why not a k-d tree (`kiddo`) or parry's BVH: every query of the reasoner has a radius of a few
//! voxels (normals, the contact band) or starts next to the answer (nearest voxel of a touching
//! neighbour), and the points are voxel centroids with a known spacing, so a grid with cells of
//! about the query radius answers each query from 27 cells, is built in one sort, and is
//! deterministic without extra care. Results never depend on hash-map iteration order: the map
//! is only used for lookups.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::Point3;

use super::voxel::voxel_key;

/// A multiplicative hash for cell keys: SipHash's DoS resistance buys nothing for coordinates
/// and cost a tenth of the reasoning time in lookups.
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        // `[i64; 3]` hashes as one 24-byte slice: take it 8 bytes at a time.
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(5) ^ n).wrapping_mul(0x517C_C1B7_2722_0A95);
    }

    fn write_i64(&mut self, n: i64) {
        self.write_u64(n as u64);
    }

    fn write_usize(&mut self, n: usize) {
        self.write_u64(n as u64);
    }
}

type CellMap = HashMap<[i64; 3], (usize, usize), BuildHasherDefault<CellHasher>>;

/// Points bucketed into cubic cells of edge `cell`.
#[derive(Debug, Clone)]
pub struct PointGrid {
    cell: f64,
    /// Points sorted by cell key (then by original index).
    points: Vec<Point3<f64>>,
    /// `original[i]` is the caller's index of `points[i]`.
    original: Vec<usize>,
    /// Cell key -> range into `points`.
    cells: CellMap,
}

impl PointGrid {
    /// Buckets `points` into cells of edge `cell` (finite, > 0; callers pass validated lengths).
    pub fn new(points: &[Point3<f64>], cell: f64) -> Self {
        let cell = if cell.is_finite() && cell > 0.0 {
            cell
        } else {
            1.0
        };
        let mut keyed: Vec<([i64; 3], usize)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (voxel_key(p, cell), i))
            .collect();
        super::voxel::sort_keyed(&mut keyed);
        let mut cells = CellMap::default();
        let mut start = 0;
        for i in 1..=keyed.len() {
            if i == keyed.len() || keyed[i].0 != keyed[start].0 {
                cells.insert(keyed[start].0, (start, i));
                start = i;
            }
        }
        Self {
            cell,
            points: keyed.iter().map(|&(_, i)| points[i]).collect(),
            original: keyed.iter().map(|&(_, i)| i).collect(),
            cells,
        }
    }

    /// Number of points in the grid.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the grid holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Calls `visit(index, point)` for every point within `radius` of `p` (inclusive), in a
    /// fixed order (cell key, then index).
    pub fn for_each_within(
        &self,
        p: &Point3<f64>,
        radius: f64,
        mut visit: impl FnMut(usize, &Point3<f64>),
    ) {
        if radius.is_nan() || radius < 0.0 {
            return;
        }
        let r2 = radius * radius;
        let half = nalgebra::Vector3::repeat(radius);
        self.for_each_in_box(&(p - half), &(p + half), |i, q| {
            if (q - p).norm_squared() <= r2 {
                visit(i, q);
            }
        });
    }

    /// Calls `visit(index, point)` for every point of the axis-aligned box `lo..=hi`, in the
    /// order of [`Self::for_each_within`]. A query shaped like its region (a flat disc, a
    /// column) looks at far fewer points than the ball around it.
    pub fn for_each_in_box(
        &self,
        lo: &Point3<f64>,
        hi: &Point3<f64>,
        mut visit: impl FnMut(usize, &Point3<f64>),
    ) {
        let inside = |q: &Point3<f64>| (0..3).all(|k| lo[k] <= q[k] && q[k] <= hi[k]);
        if self.points.is_empty() || !(0..3).all(|k| lo[k] <= hi[k]) {
            return;
        }
        let (lo_key, hi_key) = (voxel_key(lo, self.cell), voxel_key(hi, self.cell));
        let span = |a: i64, b: i64| (b.saturating_sub(a) as u128).saturating_add(1);
        let n_cells = span(lo_key[0], hi_key[0])
            .saturating_mul(span(lo_key[1], hi_key[1]))
            .saturating_mul(span(lo_key[2], hi_key[2]));
        if n_cells > self.cells.len() as u128 {
            // A huge box: scanning every point is cheaper than walking empty cells.
            for (i, q) in self.points.iter().enumerate() {
                if inside(q) {
                    visit(self.original[i], q);
                }
            }
            return;
        }
        for x in lo_key[0]..=hi_key[0] {
            for y in lo_key[1]..=hi_key[1] {
                for z in lo_key[2]..=hi_key[2] {
                    if let Some(&(s, e)) = self.cells.get(&[x, y, z]) {
                        for i in s..e {
                            if inside(&self.points[i]) {
                                visit(self.original[i], &self.points[i]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// The indices of the points within `radius` of `p`, in the order of [`Self::for_each_within`].
    pub fn within(&self, p: &Point3<f64>, radius: f64) -> Vec<usize> {
        let mut out = Vec::new();
        self.for_each_within(p, radius, |i, _| out.push(i));
        out
    }

    /// The nearest point to `p` as `(index, distance)`, ties broken by the smaller index; `None`
    /// when the grid is empty or nothing lies within `max_distance`.
    pub fn nearest(&self, p: &Point3<f64>, max_distance: f64) -> Option<(usize, f64)> {
        if self.points.is_empty() {
            return None;
        }
        let c = voxel_key(p, self.cell);
        let mut best: Option<(usize, f64)> = None;
        let consider = |best: &mut Option<(usize, f64)>, i: usize, q: &Point3<f64>| {
            let d = (q - p).norm();
            let better = match *best {
                None => true,
                Some((bi, bd)) => d < bd || (d == bd && i < bi),
            };
            if better {
                *best = Some((i, d));
            }
        };
        let mut k: i64 = 0;
        loop {
            // Shell k = cells at Chebyshev distance k; its cell count grows as k², so fall back
            // to a full scan once a shell would cost more than the whole grid.
            let shell_cells = if k == 0 { 1 } else { 24 * k * k + 2 };
            if shell_cells as usize > self.cells.len() {
                for (i, q) in self.points.iter().enumerate() {
                    consider(&mut best, self.original[i], q);
                }
                break;
            }
            for x in -k..=k {
                for y in -k..=k {
                    // Inside the shell's x–y square only the z = ±k caps belong to the shell
                    // (at k = 0 the one cell is on the face).
                    let on_face = x.abs() == k || y.abs() == k;
                    let step = if on_face { 1 } else { 2 * k as usize };
                    for z in (-k..=k).step_by(step) {
                        let key = [c[0] + x, c[1] + y, c[2] + z];
                        if let Some(&(s, e)) = self.cells.get(&key) {
                            for i in s..e {
                                consider(&mut best, self.original[i], &self.points[i]);
                            }
                        }
                    }
                }
            }
            // Every point beyond shell k is at least k cells away.
            let reach = k as f64 * self.cell;
            if best.is_some_and(|(_, d)| d <= reach) || reach > max_distance {
                break;
            }
            k += 1;
        }
        best.filter(|&(_, d)| d <= max_distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn cloud(n: usize, seed: u64) -> Vec<Point3<f64>> {
        let mut r = SplitMix64::new(seed);
        (0..n)
            .map(|_| Point3::new(r.next_f64(), r.next_f64(), r.next_f64() * 0.3))
            .collect()
    }

    #[test]
    fn queries_match_brute_force() {
        let pts = cloud(500, 1);
        let grid = PointGrid::new(&pts, 0.05);
        for q in cloud(50, 2) {
            let mut brute: Vec<usize> = (0..pts.len())
                .filter(|&i| (pts[i] - q).norm() <= 0.08)
                .collect();
            let mut got = grid.within(&q, 0.08);
            brute.sort_unstable();
            got.sort_unstable();
            assert_eq!(got, brute);
            let (bi, bd) = (0..pts.len())
                .map(|i| (i, (pts[i] - q).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert_eq!(grid.nearest(&q, f64::INFINITY), Some((bi, bd)));
        }
        let far = Point3::new(10.0, 10.0, 10.0);
        assert_eq!(grid.nearest(&far, 0.5), None);
        assert!(grid.nearest(&far, f64::INFINITY).is_some());
    }

    /// The brute-force nearest: smallest distance, ties to the smaller index.
    fn brute_nearest(pts: &[Point3<f64>], q: &Point3<f64>) -> Option<(usize, f64)> {
        (0..pts.len())
            .map(|i| (i, (pts[i] - q).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    }

    #[test]
    fn nearest_matches_brute_force_far_from_a_sparse_cloud() {
        // Small cells over a wide region: many occupied cells, so the shell walk (not the full
        // scan it falls back to) answers queries several cells away, in every direction.
        let mut r = SplitMix64::new(5);
        let mut pts: Vec<Point3<f64>> = (0..3000)
            .map(|_| Point3::new(r.next_f64(), r.next_f64(), r.next_f64()))
            .collect();
        // Exact duplicates after their originals: equally near, so the smaller index wins.
        let dups: Vec<Point3<f64>> = pts[..200].to_vec();
        pts.extend(dups);
        let grid = PointGrid::new(&pts, 0.004);
        assert_eq!(grid.len(), pts.len());
        assert!(!grid.is_empty());
        for i in 0..300 {
            // Queries inside and outside the cloud, some a few cells off every face.
            let q = Point3::new(
                r.next_f64() * 1.2 - 0.1,
                r.next_f64() * 1.2 - 0.1,
                r.next_f64() * 1.2 - 0.1,
            );
            let want = brute_nearest(&pts, &q);
            assert_eq!(grid.nearest(&q, f64::INFINITY), want, "query {i} at {q}");
            let (_, d) = want.unwrap();
            // A limit just above, and just below, the distance of the nearest point.
            assert_eq!(grid.nearest(&q, d * 1.0001), want, "query {i}");
            assert_eq!(grid.nearest(&q, d * 0.9999), None, "query {i}");
        }
        // On a point that has a duplicate: distance 0, the original's index.
        assert_eq!(grid.nearest(&pts[3], 0.0), Some((3, 0.0)));
    }

    #[test]
    fn nearest_walks_every_cell_of_a_shell() {
        // Unit cells, the query at the centre of cell (0, 0, 0). Far filler makes the shell
        // walk cheaper than a full scan.
        let mut pts: Vec<Point3<f64>> = (0..100)
            .map(|i| Point3::new(50.0 + i as f64, 50.0, 50.0))
            .collect();
        let q = Point3::new(0.5, 0.5, 0.5);
        // Shell 1: the nearest in the edge column (1, 1, 0), a farther one in the face cell
        // (1, 0, 0) that would end the walk if the column were skipped.
        pts.push(Point3::new(1.05, 1.05, 0.5));
        pts.push(Point3::new(1.4, 0.5, 0.5));
        let grid = PointGrid::new(&pts, 1.0);
        assert_eq!(grid.nearest(&q, f64::INFINITY).map(|(i, _)| i), Some(100));
        // Equally near, in cells (0, 0, 1) and (0, 0, -1): the smaller index wins, though its
        // cell is walked second.
        let mut pts: Vec<Point3<f64>> = (0..100)
            .map(|i| Point3::new(50.0 + i as f64, 50.0, 50.0))
            .collect();
        pts.insert(0, Point3::new(0.5, 0.5, 1.75));
        pts.insert(1, Point3::new(0.5, 0.5, -0.75));
        let grid = PointGrid::new(&pts, 1.0);
        assert_eq!(grid.nearest(&q, f64::INFINITY), Some((0, 1.25)));
    }

    #[test]
    fn radius_queries_include_the_radius_and_reject_bad_ones() {
        let pts = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.5, 0.0, 0.0),
            Point3::new(0.5, 0.0, 0.0),
        ];
        let grid = PointGrid::new(&pts, 0.1);
        // Zero radius: the coincident points, both of them.
        assert_eq!(grid.within(&pts[1], 0.0), vec![1, 2]);
        // The radius is inclusive: exactly 0.5 away counts.
        assert_eq!(grid.within(&pts[0], 0.5), vec![0, 1, 2]);
        assert_eq!(grid.within(&pts[0], 0.49), vec![0]);
        assert!(grid.within(&pts[0], -0.1).is_empty());
        assert!(grid.within(&pts[0], f64::NAN).is_empty());
        let empty = PointGrid::new(&[], 0.1);
        assert!(empty.is_empty());
        assert_eq!(empty.len(), 0);
        assert_eq!(empty.nearest(&pts[0], f64::INFINITY), None);
    }

    #[test]
    fn box_queries_match_brute_force() {
        let pts = cloud(500, 3);
        let grid = PointGrid::new(&pts, 0.05);
        let half = nalgebra::Vector3::new(0.03, 0.12, 0.02);
        for q in cloud(50, 4) {
            let (lo, hi) = (q - half, q + half);
            let brute: Vec<usize> = (0..pts.len())
                .filter(|&i| (0..3).all(|k| lo[k] <= pts[i][k] && pts[i][k] <= hi[k]))
                .collect();
            let mut got = Vec::new();
            grid.for_each_in_box(&lo, &hi, |i, _| got.push(i));
            got.sort_unstable();
            assert_eq!(got, brute);
        }
        // An empty (inverted) box and one larger than the cloud.
        let mut count = 0;
        grid.for_each_in_box(&Point3::new(1.0, 1.0, 1.0), &Point3::origin(), |_, _| {
            count += 1
        });
        assert_eq!(count, 0);
        let all = Point3::new(-1e300, -1e300, -1e300);
        grid.for_each_in_box(&all, &(-all), |_, _| count += 1);
        assert_eq!(count, pts.len());
    }
}

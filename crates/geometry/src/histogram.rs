//! The histogram of all pairwise A–B voxel distances (§2.3, Fig. 6b) and its first maximum.
//!
//! [`histogram`] is exact: it streams every one of the N×M distances twice (once for the range,
//! once to bin), in parallel blocks of A, without storing them, so memory stays O(N + M). It never
//! samples. `histogram_naive` (feature `testkit`) materialises all distances first; it exists to check the streamed
//! version and to measure what streaming saves.

use nalgebra::Point3;
use rayon::prelude::*;

/// Voxels of A handled per parallel task: large enough to amortise scheduling, small enough to
/// balance two cores on objects of a few thousand voxels.
const BLOCK: usize = 64;

/// Counts of A–B distances in `counts.len()` equal bins spanning `[min, max]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Smallest A–B distance (metres); the lower edge of bin 0.
    pub min: f64,
    /// Largest A–B distance (metres); the upper edge of the last bin (inclusive).
    pub max: f64,
    /// Number of distances per bin; they sum to N×M (for [`histogram_below`], the bins from
    /// `counted_bins` on are 0: not counted).
    pub counts: Vec<u64>,
    /// How many bins, from the first, were counted: all of them, except for
    /// [`histogram_below`].
    pub counted_bins: usize,
}

impl Histogram {
    /// Width of one bin (0 when all distances are equal).
    pub fn bin_width(&self) -> f64 {
        if self.counts.is_empty() {
            0.0
        } else {
            (self.max - self.min) / self.counts.len() as f64
        }
    }

    /// Lower edge of bin `i` (metres).
    pub fn lower_edge(&self, i: usize) -> f64 {
        self.min + i as f64 * self.bin_width()
    }

    /// The first local maximum: the start of the first plateau of bins that is followed by a
    /// strictly smaller bin (or reaches the last bin). `None` for an empty histogram.
    pub fn first_maximum(&self) -> Option<usize> {
        let c = &self.counts;
        if c.iter().all(|&n| n == 0) {
            return None;
        }
        // Always found: the last bin qualifies.
        let mut top = (0..c.len()).find(|&i| i + 1 == c.len() || c[i + 1] < c[i])?;
        // A plateau counts as one maximum; its first bin is where it starts.
        while top > 0 && c[top - 1] == c[top] {
            top -= 1;
        }
        Some(top)
    }

    /// The distance below which a voxel pair lies in the bins strictly before the first maximum:
    /// the lower edge of the first maximum's bin, or the upper edge of bin 0 when the maximum is
    /// bin 0 itself (so that at least the nearest voxels are selected).
    pub fn close_threshold(&self) -> Option<f64> {
        let top = self.first_maximum()?;
        Some(self.lower_edge(top.max(1)))
    }
}

/// Maps a distance to its bin; both histogram builders use it, so they agree bit for bit.
#[derive(Clone, Copy)]
struct Binner {
    min: f64,
    /// Bins per metre (0 when all distances are equal: everything goes to bin 0).
    scale: f64,
    last: usize,
}

impl Binner {
    fn new(min: f64, max: f64, bins: usize) -> Self {
        let scale = if max > min {
            bins as f64 / (max - min)
        } else {
            0.0
        };
        Self {
            min,
            scale,
            last: bins - 1,
        }
    }

    #[inline]
    fn bin(&self, d: f64) -> usize {
        // `as` saturates, so rounding just below `min` lands in bin 0.
        (((d - self.min) * self.scale) as usize).min(self.last)
    }
}

/// Squared distance, one expression for every builder (so their distances are identical).
#[inline]
fn dist2(ax: f64, ay: f64, az: f64, bx: f64, by: f64, bz: f64) -> f64 {
    let (dx, dy, dz) = (ax - bx, ay - by, az - bz);
    dx * dx + dy * dy + dz * dz
}

/// B's coordinates as three arrays, so the inner loops over B vectorise.
struct Columns {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl Columns {
    fn new(points: &[Point3<f64>]) -> Self {
        Self {
            x: points.iter().map(|p| p.x).collect(),
            y: points.iter().map(|p| p.y).collect(),
            z: points.iter().map(|p| p.z).collect(),
        }
    }

    /// `out[j] = |a - b_j|`.
    fn distances_from(&self, a: &Point3<f64>, out: &mut [f64]) {
        for (((o, &bx), &by), &bz) in out.iter_mut().zip(&self.x).zip(&self.y).zip(&self.z) {
            *o = dist2(a.x, a.y, a.z, bx, by, bz).sqrt();
        }
    }
}

/// B's points in compact groups with their bounding boxes, for the exact range pass: a group
/// whose distance bounds from `a` cannot beat the current minimum or maximum is skipped, and
/// since the bounds are computed with the same monotone floating-point operations as the
/// distances, skipping never changes the result.
struct Boxes {
    /// Points ordered by coarse cell, so consecutive runs are compact.
    points: Vec<Point3<f64>>,
    /// `(lo, hi, start, end)` per group of at most `GROUP` points.
    groups: Vec<(Point3<f64>, Point3<f64>, usize, usize)>,
}

/// Points per group of [`Boxes`].
const GROUP: usize = 32;

impl Boxes {
    fn new(points: &[Point3<f64>]) -> Self {
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // About 8 coarse cells along the longest side.
        let cell = ((hi - lo).max() / 8.0).max(1e-9);
        let mut keyed: Vec<([i64; 3], usize)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (super::voxel::voxel_key(p, cell), i))
            .collect();
        super::voxel::sort_keyed(&mut keyed);
        let ordered: Vec<Point3<f64>> = keyed.iter().map(|&(_, i)| points[i]).collect();
        let groups = (0..ordered.len())
            .step_by(GROUP)
            .map(|start| {
                let end = (start + GROUP).min(ordered.len());
                let mut lo = ordered[start];
                let mut hi = ordered[start];
                for p in &ordered[start..end] {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                (lo, hi, start, end)
            })
            .collect();
        Self {
            points: ordered,
            groups,
        }
    }

    /// Smallest and largest squared distance from any of `block` to B.
    fn range2(&self, block: &[Point3<f64>]) -> (f64, f64) {
        let mut min2 = f64::INFINITY;
        let mut max2 = f64::NEG_INFINITY;
        for a in block {
            for (lo, hi, start, end) in &self.groups {
                let (near, far) = box_bounds2(a, lo, hi);
                if near >= min2 && far <= max2 {
                    continue;
                }
                for b in &self.points[*start..*end] {
                    let d = dist2(a.x, a.y, a.z, b.x, b.y, b.z);
                    min2 = min2.min(d);
                    max2 = max2.max(d);
                }
            }
        }
        (min2, max2)
    }
}

/// Lower and upper bounds of the squared distance from `a` to any point of the box `[lo, hi]`,
/// using per-axis differences of the same kind as [`dist2`], so `near <= dist2 <= far` holds
/// in floating point too.
fn box_bounds2(a: &Point3<f64>, lo: &Point3<f64>, hi: &Point3<f64>) -> (f64, f64) {
    let mut near = [0.0; 3];
    let mut far = [0.0; 3];
    for k in 0..3 {
        let (to_lo, to_hi) = ((a[k] - lo[k]).abs(), (a[k] - hi[k]).abs());
        near[k] = if a[k] < lo[k] {
            to_lo
        } else if a[k] > hi[k] {
            to_hi
        } else {
            0.0
        };
        far[k] = to_lo.max(to_hi);
    }
    (squared_norm(near), squared_norm(far))
}

/// `x² + y² + z²`, summed in [`dist2`]'s order.
fn squared_norm(v: [f64; 3]) -> f64 {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

/// Whether there is at least one distance and one bin.
fn can_bin(a_points: &[Point3<f64>], b_points: &[Point3<f64>], bins: usize) -> bool {
    !a_points.is_empty() && !b_points.is_empty() && bins > 0
}

/// The exact histogram of all `|a - b|`, `a` in `a_points`, `b` in `b_points`, over `bins` bins
/// spanning `[min, max]` of those distances. Streams the distances twice — the first pass on
/// squared distances (the square root is monotone and correctly rounded, so
/// `sqrt(min d²) = min d` exactly), the second binning them — in parallel blocks of A, keeping one
/// row of M distances per task and never the N×M matrix. Never samples. `None` when either set
/// is empty or `bins == 0`.
pub fn histogram(
    a_points: &[Point3<f64>],
    b_points: &[Point3<f64>],
    bins: usize,
) -> Option<Histogram> {
    if !can_bin(a_points, b_points, bins) {
        return None;
    }
    let b = Columns::new(b_points);
    let boxes = Boxes::new(b_points);
    let (min2, max2) = a_points
        .par_chunks(BLOCK)
        .map(|block| boxes.range2(block))
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |x, y| (x.0.min(y.0), x.1.max(y.1)),
        );
    let (min, max) = (min2.sqrt(), max2.sqrt());
    let binner = Binner::new(min, max, bins);
    let counts = a_points
        .par_chunks(BLOCK)
        .map(|block| {
            // Four interleaved sub-histograms: consecutive equal bins do not wait on each other.
            let mut sub = vec![[0u64; 4]; bins];
            let mut row = vec![0.0; b_points.len()];
            for a in block {
                b.distances_from(a, &mut row);
                for (j, &d) in row.iter().enumerate() {
                    sub[binner.bin(d)][j & 3] += 1;
                }
            }
            sub.iter().map(|s| s.iter().sum()).collect::<Vec<u64>>()
        })
        .reduce(
            || vec![0u64; bins],
            |mut x, y| {
                x.iter_mut().zip(&y).for_each(|(s, n)| *s += n);
                x
            },
        );
    Some(Histogram {
        min,
        max,
        counted_bins: counts.len(),
        counts,
    })
}

/// [`histogram`] counted only up to the first bin whose lower edge reaches `min + band` (that
/// bin included; `min` is the smallest distance); later bins are 0 and
/// [`Histogram::counted_bins`] says where counting stopped.
/// `min` and `max`, and so every bin's edges, are exact as in [`histogram`], and so are the
/// counted bins.
///
/// The reasoner needs no more: its close threshold is capped at `min + contact_band`, and the
/// first maximum at or beyond the bin that reaches it cannot lower that threshold. Skipping the
/// groups of B whose nearest possible distance lies beyond the counted bins leaves out most
/// pairs of two objects that are not pressed together everywhere.
pub fn histogram_below(
    a_points: &[Point3<f64>],
    b_points: &[Point3<f64>],
    bins: usize,
    band: f64,
) -> Option<Histogram> {
    if !can_bin(a_points, b_points, bins) {
        return None;
    }
    let boxes = Boxes::new(b_points);
    let (min2, max2) = a_points
        .par_chunks(BLOCK)
        .map(|block| boxes.range2(block))
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |x, y| (x.0.min(y.0), x.1.max(y.1)),
        );
    let (min, max) = (min2.sqrt(), max2.sqrt());
    let binner = Binner::new(min, max, bins);
    // The last bin counted: the first whose lower edge reaches `min + band` (all of them when
    // the bins have no width, or `min + band` lies beyond `max`).
    let width = (max - min) / bins as f64;
    let last = (0..bins)
        .find(|&i| min + i as f64 * width >= min + band)
        .unwrap_or(bins - 1);
    let counts = a_points
        .par_chunks(BLOCK)
        .map(|block| {
            let mut sub = vec![0u64; bins];
            for a in block {
                for (lo, hi, start, end) in &boxes.groups {
                    let (near2, far2) = box_bounds2(a, lo, hi);
                    // Distances are at least `near`: a group wholly beyond the counted bins is
                    // skipped, one wholly inside one bin is counted at once.
                    let first = binner.bin(near2.sqrt());
                    if first > last {
                        continue;
                    }
                    if binner.bin(far2.sqrt()) == first {
                        sub[first] += (end - start) as u64;
                        continue;
                    }
                    for b in &boxes.points[*start..*end] {
                        let bin = binner.bin(dist2(a.x, a.y, a.z, b.x, b.y, b.z).sqrt());
                        if bin <= last {
                            sub[bin] += 1;
                        }
                    }
                }
            }
            sub
        })
        .reduce(
            || vec![0u64; bins],
            |mut x, y| {
                x.iter_mut().zip(&y).for_each(|(s, n)| *s += n);
                x
            },
        );
    Some(Histogram {
        min,
        max,
        counts,
        counted_bins: last + 1,
    })
}

/// The same histogram as [`histogram`], computed by materialising all N×M distances first
/// (O(N×M) memory). For tests and benchmarks only.
#[cfg(feature = "testkit")]
pub fn histogram_naive(
    a_points: &[Point3<f64>],
    b_points: &[Point3<f64>],
    bins: usize,
) -> Option<Histogram> {
    if !can_bin(a_points, b_points, bins) {
        return None;
    }
    let distances: Vec<f64> = a_points
        .iter()
        .flat_map(|a| {
            b_points
                .iter()
                .map(move |b| dist2(a.x, a.y, a.z, b.x, b.y, b.z).sqrt())
        })
        .collect();
    let min = distances.iter().copied().fold(f64::INFINITY, f64::min);
    let max = distances.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let binner = Binner::new(min, max, bins);
    let mut counts = vec![0u64; bins];
    for d in distances {
        counts[binner.bin(d)] += 1;
    }
    Some(Histogram {
        min,
        max,
        counted_bins: counts.len(),
        counts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(counts: &[u64]) -> Histogram {
        Histogram {
            min: 0.0,
            max: counts.len() as f64,
            counts: counts.to_vec(),
            counted_bins: counts.len(),
        }
    }

    #[test]
    fn first_maximum_rules() {
        assert_eq!(h(&[1, 3, 5, 4, 9]).first_maximum(), Some(2));
        assert_eq!(h(&[1, 5, 5, 2]).first_maximum(), Some(1));
        assert_eq!(h(&[7, 3, 1]).first_maximum(), Some(0));
        assert_eq!(h(&[1, 2, 3]).first_maximum(), Some(2));
        assert_eq!(h(&[0, 0]).first_maximum(), None);
        assert_eq!(h(&[1, 3, 5, 4, 9]).close_threshold(), Some(2.0));
        assert_eq!(h(&[7, 3, 1]).close_threshold(), Some(1.0));
    }

    #[test]
    fn edges_and_threshold_in_metres() {
        // Distances from 1 m to 3 m in 5 bins of 0.4 m; the first maximum is the plateau at
        // bins 1-2, so the close pairs are those below bin 1's lower edge.
        let hist = Histogram {
            min: 1.0,
            max: 3.0,
            counts: vec![2, 5, 5, 3, 7],
            counted_bins: 5,
        };
        assert!((hist.bin_width() - 0.4).abs() < 1e-12);
        assert!((hist.lower_edge(3) - 2.2).abs() < 1e-12);
        assert_eq!(hist.first_maximum(), Some(1));
        assert!((hist.close_threshold().unwrap() - 1.4).abs() < 1e-12);
        let empty = Histogram {
            counts: Vec::new(),
            counted_bins: 0,
            ..hist
        };
        assert_eq!(empty.bin_width(), 0.0);
        assert_eq!(empty.close_threshold(), None);
    }

    /// `n` points in a box of `size` x `size` x `size / 2` with its corner at `offset`.
    fn cloud(n: usize, seed: u64, size: f64, offset: [f64; 3]) -> Vec<Point3<f64>> {
        let mut r = crate::rng::SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                let p = Point3::new(r.next_f64(), r.next_f64(), r.next_f64() * 0.5);
                Point3::from(p.coords * size + nalgebra::Vector3::from(offset))
            })
            .collect()
    }

    #[test]
    fn pruned_histograms_equal_the_naive_one_apart_and_at_any_scale() {
        // B in many groups of GROUP points, A beside it or far from it, in centimetres and in
        // metres (where a squared distance exceeds the distance): the group bounds decide what
        // is skipped and what is counted at once, so they must bound every distance.
        for (na, nb, size, offset, bins, band, seed) in [
            (200, 700, 0.1, [0.12, 0.0, 0.0], 20, 0.01, 1),
            (300, 900, 3.0, [5.0, 0.0, 0.0], 16, 0.4, 2),
            (150, 640, 2.0, [0.5, 0.0, 0.0], 9, 0.7, 3),
            (90, 500, 0.05, [0.0, 0.0, 0.0], 12, 0.003, 4),
            // Apart along each axis, and across two, by many metres.
            (200, 800, 10.0, [0.0, 20.0, 0.0], 16, 2.0, 5),
            (200, 800, 10.0, [0.0, 0.0, 20.0], 16, 2.0, 6),
            (200, 800, 4.0, [6.0, 0.0, 6.0], 16, 1.0, 7),
        ] {
            let a = cloud(na, seed, size, [0.0; 3]);
            let b = cloud(nb, seed + 10, size, offset);
            let naive = histogram_naive(&a, &b, bins).unwrap();
            assert_eq!(histogram(&a, &b, bins).unwrap(), naive, "case {seed}");
            let part = histogram_below(&a, &b, bins, band).unwrap();
            assert_eq!((part.min, part.max), (naive.min, naive.max), "case {seed}");
            // Counted: up to the first bin whose lower edge reaches min + band, included.
            let width = (naive.max - naive.min) / bins as f64;
            let counted = (0..bins)
                .find(|&i| naive.min + i as f64 * width >= naive.min + band)
                .map_or(bins, |i| i + 1);
            assert!(counted < bins, "case {seed}: the band should cut");
            assert_eq!(part.counted_bins, counted, "case {seed}");
            assert_eq!(
                part.counts[..counted],
                naive.counts[..counted],
                "case {seed}"
            );
            assert!(
                part.counts[counted..].iter().all(|&n| n == 0),
                "case {seed}"
            );
        }
    }

    #[test]
    fn bins_cover_the_range() {
        let b = Binner::new(0.0, 1.0, 4);
        assert_eq!(b.bin(0.0), 0);
        assert_eq!(b.bin(1.0), 3);
        assert_eq!(b.bin(0.5), 2);
        assert_eq!(b.bin(-1e-18), 0);
        assert_eq!(Binner::new(3.0, 3.0, 4).bin(3.0), 0);
    }
}

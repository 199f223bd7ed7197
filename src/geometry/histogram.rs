//! The histogram of all pairwise A–B voxel distances (§2.3, Fig. 6b) and its first maximum.
//!
//! [`histogram`] is exact: it streams every one of the N×M distances twice (once for the range,
//! once to bin), in parallel blocks of A, without storing them, so memory stays O(N + M). It never
//! samples. [`histogram_naive`] materialises all distances first; it exists to check the streamed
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
    /// Number of distances per bin; they sum to N×M.
    pub counts: Vec<u64>,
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
        let mut top = (0..c.len())
            .find(|&i| i + 1 == c.len() || c[i + 1] < c[i])
            .unwrap_or(c.len() - 1);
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

/// The bin of distance `d`: both histogram builders call this, so they agree bit for bit.
fn bin_of(d: f64, min: f64, max: f64, bins: usize) -> usize {
    if max <= min {
        return 0;
    }
    let t = (d - min) / (max - min) * bins as f64;
    (t as usize).min(bins - 1)
}

/// Whether there is at least one distance and one bin.
fn can_bin(a_points: &[Point3<f64>], b_points: &[Point3<f64>], bins: usize) -> bool {
    !a_points.is_empty() && !b_points.is_empty() && bins > 0
}

/// The exact histogram of all `|a - b|`, `a` in `a_points`, `b` in `b_points`, over `bins` bins
/// spanning `[min, max]` of those distances. Streams the distances twice; never stores them.
/// `None` when either set is empty or `bins == 0`.
pub fn histogram(
    a_points: &[Point3<f64>],
    b_points: &[Point3<f64>],
    bins: usize,
) -> Option<Histogram> {
    if !can_bin(a_points, b_points, bins) {
        return None;
    }
    let (min, max) = a_points
        .par_chunks(BLOCK)
        .map(|block| {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for a in block {
                for b in b_points {
                    let d = (a - b).norm();
                    lo = lo.min(d);
                    hi = hi.max(d);
                }
            }
            (lo, hi)
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |x, y| (x.0.min(y.0), x.1.max(y.1)),
        );
    let counts = a_points
        .par_chunks(BLOCK)
        .map(|block| {
            let mut counts = vec![0u64; bins];
            for a in block {
                for b in b_points {
                    counts[bin_of((a - b).norm(), min, max, bins)] += 1;
                }
            }
            counts
        })
        .reduce(
            || vec![0u64; bins],
            |mut x, y| {
                x.iter_mut().zip(&y).for_each(|(s, n)| *s += n);
                x
            },
        );
    Some(Histogram { min, max, counts })
}

/// The same histogram as [`histogram`], computed by materialising all N×M distances first
/// (O(N×M) memory). For tests and benchmarks only.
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
        .flat_map(|a| b_points.iter().map(move |b| (a - b).norm()))
        .collect();
    let min = distances.iter().copied().fold(f64::INFINITY, f64::min);
    let max = distances.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut counts = vec![0u64; bins];
    for d in distances {
        counts[bin_of(d, min, max, bins)] += 1;
    }
    Some(Histogram { min, max, counts })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(counts: &[u64]) -> Histogram {
        Histogram {
            min: 0.0,
            max: counts.len() as f64,
            counts: counts.to_vec(),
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
    fn bins_cover_the_range() {
        assert_eq!(bin_of(0.0, 0.0, 1.0, 4), 0);
        assert_eq!(bin_of(1.0, 0.0, 1.0, 4), 3);
        assert_eq!(bin_of(0.5, 0.0, 1.0, 4), 2);
        assert_eq!(bin_of(3.0, 3.0, 3.0, 4), 0);
    }
}

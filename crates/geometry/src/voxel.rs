//! Voxel-grid downsampling: one centroid per occupied voxel, in voxel-key order.

use nalgebra::Point3;

use super::GeometryError;

/// The integer key of the voxel holding `p` (saturating casts: absurd coordinates cannot panic).
pub fn voxel_key(p: &Point3<f64>, voxel: f64) -> [i64; 3] {
    [
        (p.x / voxel).floor() as i64,
        (p.y / voxel).floor() as i64,
        (p.z / voxel).floor() as i64,
    ]
}

/// Replaces the points in each occupied cube of edge `voxel` (metres, grid anchored at the
/// origin) by their centroid. The output is sorted by voxel key (x, then y, then z index), so it
/// does not depend on the input order except through floating-point summation order, which is
/// fixed: input order within a voxel.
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
    let mut keyed: Vec<([i64; 3], usize)> = points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.coords.iter().all(|c| c.is_finite()))
        .map(|(i, p)| (voxel_key(p, voxel), i))
        .collect();
    sort_keyed(&mut keyed);
    let mut out = Vec::new();
    let mut i = 0;
    while i < keyed.len() {
        let key = keyed[i].0;
        let mut sum = nalgebra::Vector3::zeros();
        let mut n = 0usize;
        while i < keyed.len() && keyed[i].0 == key {
            sum += points[keyed[i].1].coords;
            n += 1;
            i += 1;
        }
        out.push(Point3::from(sum / n as f64));
    }
    Ok(out)
}

/// Sorts by (key, index). The index makes the entries unique, so an unstable (faster) sort gives
/// the stable order, and the points of one voxel are summed in input order. Keys within ±2²⁰
/// voxels of the origin (±7.8 km at 7.5 mm) are packed into one `u64` first: sorting 16-byte
/// entries by one integer is about twice as fast, and the order is the same.
pub(crate) fn sort_keyed(keyed: &mut Vec<([i64; 3], usize)>) {
    const HALF: i64 = 1 << 20;
    let fits = keyed
        .iter()
        .all(|(k, i)| k.iter().all(|c| (-HALF..HALF).contains(c)) && *i <= u32::MAX as usize);
    if !fits {
        keyed.sort_unstable();
        return;
    }
    let pack = |k: &[i64; 3]| {
        k.iter()
            .fold(0u64, |acc, &c| (acc << 21) | (c + HALF) as u64)
    };
    let mut packed: Vec<(u64, u32)> = keyed.iter().map(|(k, i)| (pack(k), *i as u32)).collect();
    packed.sort_unstable();
    let unpack = |p: u64| {
        let mask = (1u64 << 21) - 1;
        [
            ((p >> 42) & mask) as i64 - HALF,
            ((p >> 21) & mask) as i64 - HALF,
            (p & mask) as i64 - HALF,
        ]
    };
    *keyed = packed
        .iter()
        .map(|&(p, i)| (unpack(p), i as usize))
        .collect();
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

    /// `n` keys with coordinates drawn from `values`, each with its index.
    fn random_keys(
        r: &mut crate::rng::SplitMix64,
        values: &[i64],
        n: usize,
    ) -> Vec<([i64; 3], usize)> {
        (0..n)
            .map(|i| {
                let mut c = || values[(r.next_u64() % values.len() as u64) as usize];
                ([c(), c(), c()], i)
            })
            .collect()
    }

    fn assert_sorts_as_plain(mut keyed: Vec<([i64; 3], usize)>) {
        let mut plain = keyed.clone();
        plain.sort_unstable();
        sort_keyed(&mut keyed);
        assert_eq!(keyed, plain);
    }

    #[test]
    fn packed_sort_is_the_plain_sort() {
        let mut r = crate::rng::SplitMix64::new(9);
        let small: Vec<i64> = (-5..=5).collect();
        assert_sorts_as_plain(random_keys(&mut r, &small, 500));
        assert_sorts_as_plain(vec![([1i64 << 40, 0, 0], 1), ([0, 0, 0], 0)]);
        // Keys at the packing's limits (±2^20, the upper one excluded), and beyond them, sort
        // as the plain sort does, keys intact.
        let half = 1i64 << 20;
        let edges = [-half, -half + 1, -1, 0, half - 2, half - 1];
        let beyond = [-half - 1, half, 1 << 40, -(1 << 40), i64::MAX, i64::MIN];
        assert_sorts_as_plain(random_keys(&mut r, &edges, 300));
        assert_sorts_as_plain(random_keys(
            &mut r,
            &[&edges[..], &beyond[..]].concat(),
            300,
        ));
    }

    #[test]
    fn bad_voxel_is_an_error() {
        assert!(voxel_downsample(&[], 0.0).is_err());
        assert!(voxel_downsample(&[], f64::NAN).is_err());
        assert_eq!(voxel_downsample(&[], 0.01).unwrap(), vec![]);
    }
}

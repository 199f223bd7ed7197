//! The per-neighbour reasoning of §2.3 and its configuration.

use nalgebra::{Point3, Unit, Vector3};
use rayon::prelude::*;

use super::Cones;
use super::grid::PointGrid;
use super::histogram::{Histogram, histogram, histogram_below};
use super::kmeans::spherical_kmeans;
use super::normals::{NormalRejection, PlaneFit, pca_normal};
use super::{GeometryError, voxel_downsample};

/// The knobs of the reasoner. Lengths in metres, angles in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasonerConfig {
    /// Voxel edge for downsampling (default 7.5 mm, LCCP's voxel size).
    pub voxel: f64,
    /// A neighbour is reasoned about when its nearest voxel is within this distance of A's
    /// nearest voxel (default 0.15 m: room the hand needs; hardware dependent).
    pub radius: f64,
    /// Histogram bins (default 20, as in the thesis).
    pub bins: usize,
    /// k of k-means (default 8; over-segmentation is harmless, the paper says).
    pub k: usize,
    /// Seed of the k-means++ initialisation.
    pub seed: u64,
    /// Clusters holding less than this share of the clustered voxels are dropped (default 0.05):
    /// a few stray normals must not block a direction. Keep it well below `1 / k`.
    pub min_cluster_share: f64,
    /// Radius of the PCA neighbourhood of a voxel, within A (default 15 mm = 2 voxels).
    pub normal_radius: f64,
    /// Voxels farther than this from a voxel's fitted plane are outliers of its normal fit
    /// (default 3.75 mm = half a voxel: more than sensor noise after voxel averaging and the
    /// sag of a 5 cm sphere over the neighbourhood, less than a neighbouring face's offset).
    pub plane_tolerance: f64,
    /// Share of the PCA neighbourhood that must lie on the refitted plane (default 0.7); below
    /// it the voxel is on an edge or corner and gives no normal.
    pub min_plane_share: f64,
    /// Clusters of fewer voxels than this are dropped too (default 3): with few close voxels one
    /// stray normal is already more than `min_cluster_share`.
    pub min_cluster_voxels: usize,
    /// k-means clusters whose directions are within this angle are merged (default 20°):
    /// k ≈ 8 over-segments on purpose, and the sub-clusters of one noisy face sit in the tails
    /// of its normal distribution, tilted by the noise; merged, they give the face's normal.
    pub merge_angle_deg: f64,
    /// Half-angle of the blocked cone around each cluster direction (default 80°: the paper's
    /// half-sphere, 90°, minus 10° of tolerance for normal noise).
    pub blocked_half_angle_deg: f64,
    /// Close voxels are at most this much farther from B than A's nearest voxel (default
    /// 10 mm ≈ 1.3 voxels: a flat face's voxels differ by voxel quantisation and noise, a few
    /// mm), so a large neighbour (a support plane) selects only the contact region and not half
    /// of A, and a curved A (radius R) only a cap of half-angle acos(1 − band/R).
    pub contact_band: f64,
    /// B's voxels within (distance to B + this) of a voxel of A give the local direction towards
    /// B (default 30 mm); a centroid is robust where the single nearest voxel is noise (contact).
    pub reference_radius: f64,
    /// A close voxel is used only when its normal is within this angle of the direction towards
    /// B (default 60°): it skips A's faces that run alongside B (the top of a cube next to B).
    pub facing_angle_deg: f64,
}

impl Default for ReasonerConfig {
    fn default() -> Self {
        Self {
            voxel: 0.0075,
            radius: 0.15,
            bins: 20,
            k: 8,
            seed: 0x5ECC,
            min_cluster_share: 0.05,
            normal_radius: 0.015,
            plane_tolerance: 0.00375,
            min_plane_share: 0.7,
            min_cluster_voxels: 3,
            merge_angle_deg: 20.0,
            blocked_half_angle_deg: 80.0,
            contact_band: 0.01,
            reference_radius: 0.03,
            facing_angle_deg: 30.0,
        }
    }
}

impl ReasonerConfig {
    /// Checks every field is in range.
    pub fn validate(&self) -> Result<(), GeometryError> {
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(GeometryError::BadConfig {
                    field,
                    value,
                    expected: "a finite value > 0",
                })
            }
        };
        positive("voxel", self.voxel)?;
        positive("normal_radius", self.normal_radius)?;
        positive("contact_band", self.contact_band)?;
        positive("reference_radius", self.reference_radius)?;
        positive("plane_tolerance", self.plane_tolerance)?;
        positive("min_plane_share", self.min_plane_share)?;
        if !(self.radius.is_finite() && self.radius >= 0.0) {
            return Err(GeometryError::BadConfig {
                field: "radius",
                value: self.radius,
                expected: "a finite length >= 0",
            });
        }
        if self.bins == 0 {
            return Err(GeometryError::BadConfig {
                field: "bins",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if self.k == 0 {
            return Err(GeometryError::BadConfig {
                field: "k",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if !(0.0..1.0).contains(&self.min_cluster_share) {
            return Err(GeometryError::BadConfig {
                field: "min_cluster_share",
                value: self.min_cluster_share,
                expected: "a share in [0, 1)",
            });
        }
        for (field, value) in [
            ("blocked_half_angle_deg", self.blocked_half_angle_deg),
            ("facing_angle_deg", self.facing_angle_deg),
            ("merge_angle_deg", self.merge_angle_deg),
        ] {
            if !(value > 0.0 && value <= 180.0) {
                return Err(GeometryError::BadConfig {
                    field,
                    value,
                    expected: "an angle in (0, 180] degrees",
                });
            }
        }
        Ok(())
    }
}

/// One cluster of close-voxel normals: a direction from A towards B.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Unit mean normal of the cluster's voxels, pointing from A towards B.
    pub direction: Unit<Vector3<f64>>,
    /// Share of the clustered voxels (those with a usable, B-facing normal) in this cluster.
    pub weight: f64,
}

/// How many close voxels gave no normal to cluster, and why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NormalStats {
    /// Fewer than 3 voxels of A in the PCA neighbourhood.
    pub too_few_points: usize,
    /// Line-like neighbourhood.
    pub linear: usize,
    /// Two nearly equal smallest eigenvalues.
    pub ambiguous: usize,
    /// Neighbourhood over an edge or corner.
    pub not_flat: usize,
    /// Normal more than `facing_angle_deg` away from the direction towards B.
    pub not_facing: usize,
    /// Of the voxels above, those that took B's surface normal instead (see
    /// `docs/geometry.md`, one-sided views).
    pub from_neighbour: usize,
    /// Normals that were clustered (A's own plus those from B).
    pub clustered: usize,
}

/// What A can and cannot do with respect to one neighbour B.
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourReasoning {
    /// Index of B in the `others` slice given to [`reason`].
    pub index: usize,
    /// Smallest A–B voxel distance (metres).
    pub distance: f64,
    /// Histogram of the A–B voxel distances (of the parts within the radius of each other),
    /// counted up to the contact band: all that decides the close voxels
    /// ([`super::histogram_below`]).
    pub histogram: Histogram,
    /// Close voxels are those nearer to B than this (metres).
    pub close_threshold: f64,
    /// The close voxels of A (voxel centroids), in voxel-key order.
    pub close_voxels: Vec<Point3<f64>>,
    /// What happened to the close voxels' normals.
    pub normals: NormalStats,
    /// Kept clusters, heaviest first.
    pub clusters: Vec<Cluster>,
    /// k-means clusters merged into a neighbour within `merge_angle_deg`.
    pub merged_clusters: usize,
    /// Clusters dropped (after merging) for holding less than `min_cluster_share` or fewer than
    /// `min_cluster_voxels` voxels.
    pub dropped_clusters: usize,
    /// B's flat surface that A rests or leans on, if any; when it `blocks`, `clusters` holds
    /// the direction into it (weight: the share of close voxels against it).
    pub surface: Option<Surface>,
    /// Half-angle of the blocked cone around each cluster, degrees.
    pub blocked_half_angle_deg: f64,
}

impl NeighbourReasoning {
    /// The directions B blocks: cones around the kept cluster directions.
    pub fn blocked(&self) -> Cones {
        Cones {
            axes: self.clusters.iter().map(|c| c.direction).collect(),
            half_angle_deg: self.blocked_half_angle_deg,
        }
    }

    /// Whether moving A along `dir` does not run into B (zero vectors are never free).
    pub fn is_free(&self, dir: &Vector3<f64>) -> bool {
        self.blocked().is_free(dir)
    }

    /// Fraction of all directions that B leaves free.
    pub fn free_fraction(&self) -> f64 {
        self.blocked().free_fraction()
    }

    /// The free direction closest to `preferred` (e.g. +z, "from above"), if any.
    pub fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        self.blocked().best_free(preferred)
    }
}

/// The reasoning for all neighbours of A within the radius together.
#[derive(Debug, Clone, PartialEq)]
pub struct Reasoning {
    /// One entry per neighbour within the radius, in `others` order.
    pub neighbours: Vec<NeighbourReasoning>,
    /// Half-angle of the blocked cones, degrees.
    pub blocked_half_angle_deg: f64,
}

impl Reasoning {
    /// The directions any neighbour blocks: the union of all neighbours' cones.
    pub fn blocked(&self) -> Cones {
        Cones {
            axes: self
                .neighbours
                .iter()
                .flat_map(|n| n.clusters.iter().map(|c| c.direction))
                .collect(),
            half_angle_deg: self.blocked_half_angle_deg,
        }
    }

    /// Whether `dir` is free of every neighbour.
    pub fn is_free(&self, dir: &Vector3<f64>) -> bool {
        self.blocked().is_free(dir)
    }

    /// Fraction of all directions free of every neighbour.
    pub fn free_fraction(&self) -> f64 {
        self.blocked().free_fraction()
    }

    /// The direction free of every neighbour closest to `preferred`, if any.
    pub fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        self.blocked().best_free(preferred)
    }
}

fn check_finite(points: &[Point3<f64>], object: impl Fn() -> String) -> Result<(), GeometryError> {
    match points
        .iter()
        .position(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        Some(index) => Err(GeometryError::NonFinitePoint {
            object: object(),
            index,
            coords: format!("{:?}", points[index].coords.as_slice()),
        }),
        None => Ok(()),
    }
}

/// Axis-aligned bounds of a non-empty set.
fn bounds(points: &[Point3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    (lo, hi)
}

/// A lower bound of the distance between two boxes.
fn box_gap(a: &(Vector3<f64>, Vector3<f64>), b: &(Vector3<f64>, Vector3<f64>)) -> f64 {
    let gap = (b.0 - a.1).sup(&(a.0 - b.1)).sup(&Vector3::zeros());
    gap.norm()
}

/// Reasons about every object of `others` within `config.radius` of `main`.
///
/// Neighbours farther away, or with no points, get no entry. Empty `main` gives no neighbours.
/// Errors on an invalid configuration or a non-finite coordinate.
pub fn reason(
    main: &[Point3<f64>],
    others: &[&[Point3<f64>]],
    config: &ReasonerConfig,
) -> Result<Reasoning, GeometryError> {
    config.validate()?;
    check_finite(main, || "main".to_owned())?;
    for (i, o) in others.iter().enumerate() {
        check_finite(o, || format!("others[{i}]"))?;
    }
    let mut reasoning = Reasoning {
        neighbours: Vec::new(),
        blocked_half_angle_deg: config.blocked_half_angle_deg,
    };
    let a = voxel_downsample(main, config.voxel)?;
    if a.is_empty() {
        return Ok(reasoning);
    }
    let a_box = bounds(&a);
    // The raw points' box bounds the voxels' box, so far objects cost one pass.
    let near: Vec<(usize, &[Point3<f64>])> = others
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.is_empty() && box_gap(&a_box, &bounds(p)) <= config.radius)
        .map(|(i, p)| (i, *p))
        .collect();
    let voxelised: Vec<(usize, Vec<Point3<f64>>)> = near
        .par_iter()
        .map(|&(i, p)| Ok((i, voxel_downsample(p, config.voxel)?)))
        .collect::<Result<_, GeometryError>>()?;
    let others: Vec<(usize, &[Point3<f64>])> =
        voxelised.iter().map(|(i, v)| (*i, v.as_slice())).collect();
    reasoning.neighbours = reason_voxelised(&a, &others, config);
    Ok(reasoning)
}

/// [`reason`] for every object of `objects` as the main, all the others as its neighbours:
/// entry `i` is the reasoning about `objects[i]`, and its neighbours' `index` is their index in
/// `objects` (not in the others without `i`). Every object is voxelised once, and the mains are
/// reasoned about in parallel; each entry equals what [`reason`] gives for that main.
pub fn reason_each(
    objects: &[&[Point3<f64>]],
    config: &ReasonerConfig,
) -> Result<Vec<Reasoning>, GeometryError> {
    config.validate()?;
    for (i, o) in objects.iter().enumerate() {
        check_finite(o, || format!("objects[{i}]"))?;
    }
    let voxels: Vec<Vec<Point3<f64>>> = objects
        .par_iter()
        .map(|p| voxel_downsample(p, config.voxel))
        .collect::<Result<_, GeometryError>>()?;
    let boxes: Vec<Option<(Vector3<f64>, Vector3<f64>)>> = voxels
        .iter()
        .map(|v| (!v.is_empty()).then(|| bounds(v)))
        .collect();
    Ok((0..objects.len())
        .into_par_iter()
        .map(|m| {
            let neighbours = match &boxes[m] {
                None => Vec::new(),
                Some(a_box) => {
                    let others: Vec<(usize, &[Point3<f64>])> = (0..objects.len())
                        .filter(|&j| j != m)
                        .filter(|&j| boxes[j].is_some_and(|b| box_gap(a_box, &b) <= config.radius))
                        .map(|j| (j, voxels[j].as_slice()))
                        .collect();
                    reason_voxelised(&voxels[m], &others, config)
                }
            };
            Reasoning {
                neighbours,
                blocked_half_angle_deg: config.blocked_half_angle_deg,
            }
        })
        .collect())
}

/// The reasoning about main voxels `a` (non-empty) against voxelised neighbours, each with the
/// index it is reported under; in the order given, neighbours out of range left out.
fn reason_voxelised(
    a: &[Point3<f64>],
    others: &[(usize, &[Point3<f64>])],
    config: &ReasonerConfig,
) -> Vec<NeighbourReasoning> {
    let a_box = bounds(a);
    let a_grid = PointGrid::new(a, config.normal_radius);
    let a_centroid = a.iter().map(|p| p.coords).sum::<Vector3<f64>>() / a.len() as f64;
    let context = MainContext {
        voxels: a,
        grid: &a_grid,
        centroid: a_centroid,
    };
    let results: Vec<Option<NeighbourReasoning>> = others
        .par_iter()
        .map(|&(index, b)| {
            // Only the part of B within the radius of A enters the reasoning: the radius is
            // the room the hand needs (the paper's hardware-dependent radius), and what lies
            // beyond it, most of a table, cannot block the hand. It also keeps the exact
            // all-pairs histogram small when B is large.
            let b: Vec<Point3<f64>> = b
                .iter()
                .filter(|q| box_gap(&a_box, &(q.coords, q.coords)) <= config.radius)
                .copied()
                .collect();
            if b.is_empty() {
                return None;
            }
            reason_one(&context, &b, index, config)
        })
        .collect();
    results.into_iter().flatten().collect()
}

/// A's voxels and what is derived from them once for all neighbours.
struct MainContext<'a> {
    voxels: &'a [Point3<f64>],
    grid: &'a PointGrid,
    centroid: Vector3<f64>,
}

fn reason_one(
    main: &MainContext<'_>,
    b: &[Point3<f64>],
    index: usize,
    config: &ReasonerConfig,
) -> Option<NeighbourReasoning> {
    // Likewise only the part of A within the radius of B (and the contact band, so that every
    // close voxel is in it): for a table as the main, most of it is far from any one neighbour,
    // and would cost most of the all-pairs histogram.
    let b_box = bounds(b);
    let reach = config.radius + config.contact_band;
    let a_near: Vec<Point3<f64>> = main
        .voxels
        .iter()
        .filter(|a| box_gap(&(a.coords, a.coords), &b_box) <= reach)
        .copied()
        .collect();
    let hist = histogram_below(&a_near, b, config.bins, config.contact_band)?;
    if hist.min > config.radius {
        return None;
    }
    let threshold = match capped_threshold(&hist, config.contact_band) {
        Some(t) => t,
        // The counted bins end in a plateau that may go on: count them all.
        None => histogram(&a_near, b, config.bins)?
            .close_threshold()?
            .min(hist.min + config.contact_band),
    };
    let b_grid = PointGrid::new(b, config.normal_radius);
    let mut stats = NormalStats::default();
    let mut close_voxels = Vec::new();
    let mut normals = Vec::new();
    let fit = PlaneFit {
        radius: config.normal_radius,
        tolerance: config.plane_tolerance,
        min_inlier_share: config.min_plane_share,
    };
    let facing = Facing {
        b_grid: &b_grid,
        a_grid: main.grid,
        a_centroid: main.centroid,
        fit,
        reference_radius: config.reference_radius,
        voxel: config.voxel,
        cos_facing: config.facing_angle_deg.to_radians().cos(),
    };
    for a in &a_near {
        // Most of A is far from B: one box test spares the grid search.
        if box_gap(&(a.coords, a.coords), &b_box) > threshold {
            continue;
        }
        let Some((b_index, d)) = b_grid.nearest(a, threshold) else {
            continue;
        };
        if !(d < threshold || d == hist.min) {
            continue;
        }
        close_voxels.push(*a);
        let own = match pca_normal(main.grid, a, &fit) {
            Ok(n) => {
                let oriented = facing.orient(a, n, &b[b_index], d);
                if oriented.is_none() {
                    stats.not_facing += 1;
                }
                oriented
            }
            Err(why) => {
                match why {
                    NormalRejection::TooFewPoints => stats.too_few_points += 1,
                    NormalRejection::Linear => stats.linear += 1,
                    NormalRejection::Ambiguous => stats.ambiguous += 1,
                    NormalRejection::NotFlat => stats.not_flat += 1,
                }
                None
            }
        };
        match own {
            Some(n) => normals.push(n),
            None => {
                if let Some(n) = facing.borrow_from_b(a, &b[b_index]) {
                    stats.from_neighbour += 1;
                    normals.push(n);
                }
            }
        }
    }
    stats.clustered = normals.len();
    let mut outcome = cluster_normals(&normals, config);
    let cos_merge = config.merge_angle_deg.to_radians().cos();
    let surface = surface_under(main, b, &b_grid, &close_voxels, config).map(|mut s| {
        let into = -s.normal;
        s.blocks = !outcome
            .clusters
            .iter()
            .any(|c| c.direction.dot(&into) >= cos_merge);
        s
    });
    if let Some(surface) = surface.as_ref().filter(|s| s.blocks) {
        outcome.clusters.push(Cluster {
            direction: -surface.normal,
            weight: surface.share,
        });
        sort_clusters(&mut outcome.clusters);
    }
    Some(NeighbourReasoning {
        index,
        distance: hist.min,
        histogram: hist,
        close_threshold: threshold,
        close_voxels,
        normals: stats,
        clusters: outcome.clusters,
        merged_clusters: outcome.merged,
        dropped_clusters: outcome.dropped,
        surface,
        blocked_half_angle_deg: config.blocked_half_angle_deg,
    })
}

/// A flat surface of B that A rests or leans on: B's voxels near A's close voxels lie on one
/// plane, and A lies on one side of it, against it.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The plane's unit normal, pointing out of B towards A; A cannot move along its reverse.
    pub normal: Unit<Vector3<f64>>,
    /// B's voxels that make up the patch.
    pub voxels: usize,
    /// The share of A's close voxels within twice the contact band of the plane.
    pub share: f64,
    /// Whether a cluster into the surface was added: no normal cluster lay within
    /// `merge_angle_deg` of it already.
    pub blocks: bool,
}

/// B's surface under (or against) A, when it is flat: the patch is B's voxels within
/// `reference_radius` of A's close voxels (a ring around an object standing on a table, when
/// that is all the camera saw of the table near it). The patch must hold at least 8 voxels,
/// `min_plane_share` of them within `plane_tolerance` of its least-squares plane, and be no
/// line (more than a voxel wide); A's centroid must lie on the plane's side and at least a third of A's close voxels
/// within twice `contact_band` of it (a segmenter that cuts the table 1 cm thick leaves the
/// object's lowest voxels about that high). A support blocks the directions into itself even where
/// neither side of the contact shows a facing normal (one-sided views, a table 1–3 mm under
/// a mug).
fn surface_under(
    main: &MainContext<'_>,
    b: &[Point3<f64>],
    b_grid: &PointGrid,
    close_voxels: &[Point3<f64>],
    config: &ReasonerConfig,
) -> Option<Surface> {
    let mut in_patch = vec![false; b.len()];
    for a in close_voxels {
        b_grid.for_each_within(a, config.reference_radius, |j, _| in_patch[j] = true);
    }
    let patch: Vec<Vector3<f64>> = b
        .iter()
        .zip(&in_patch)
        .filter(|(_, i)| **i)
        .map(|(q, _)| q.coords)
        .collect();
    if patch.len() < 8 {
        return None;
    }
    let centroid = patch.iter().sum::<Vector3<f64>>() / patch.len() as f64;
    let mut covariance = nalgebra::Matrix3::zeros();
    for q in &patch {
        let d = q - centroid;
        covariance += d * d.transpose();
    }
    let eigen = nalgebra::SymmetricEigen::new(covariance / patch.len() as f64);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    // A line of voxels (the edge of a table seen edge-on) has no normal: the patch must be
    // more than a voxel wide (a standard deviation of half a voxel across it). A strip three
    // voxels wide along a long box is wide enough, whatever its length.
    if eigen.eigenvalues[order[1]].sqrt() < 0.5 * config.voxel {
        return None;
    }
    let mut normal = Unit::try_new(eigen.eigenvectors.column(order[0]).into_owned(), 1e-12)?;
    let height = |p: &Vector3<f64>| normal.dot(&(p - centroid));
    let flat = patch
        .iter()
        .filter(|q| height(q).abs() <= config.plane_tolerance)
        .count();
    if (flat as f64) < config.min_plane_share * patch.len() as f64 {
        return None;
    }
    if height(&main.centroid) < 0.0 {
        normal = -normal;
    }
    let height = |p: &Vector3<f64>| normal.dot(&(p - centroid));
    if height(&main.centroid) < config.voxel {
        return None;
    }
    let against = close_voxels
        .iter()
        .filter(|a| height(&a.coords).abs() <= 2.0 * config.contact_band)
        .count();
    let share = against as f64 / close_voxels.len().max(1) as f64;
    if share < 1.0 / 3.0 {
        return None;
    }
    Some(Surface {
        normal,
        voxels: patch.len(),
        share,
        blocks: true,
    })
}

/// The close threshold, `close_threshold()` capped at `min + band`, from a histogram counted
/// only up to the bin that reaches `min + band` ([`histogram_below`]) — exactly what the whole
/// histogram would give — or `None` when the counted bins end in a plateau that the uncounted
/// ones might continue (then the first maximum's plateau could start earlier: count them all).
fn capped_threshold(hist: &Histogram, band: f64) -> Option<f64> {
    let cap = hist.min + band;
    let c = &hist.counts;
    let n = hist.counted_bins;
    if n >= c.len() {
        return Some(hist.close_threshold()?.min(cap));
    }
    // A strict fall within the counted bins is the first maximum, as in the whole histogram.
    if let Some(mut top) = (0..n - 1).find(|&i| c[i + 1] < c[i]) {
        while top > 0 && c[top - 1] == c[top] {
            top -= 1;
        }
        return Some(hist.lower_edge(top.max(1)).min(cap));
    }
    // The counts rise to the last counted bin, whose lower edge reaches the cap: the first
    // maximum is there or later, unless a plateau through that bin started earlier.
    if n >= 2 && c[n - 1] == c[n - 2] {
        return None;
    }
    Some(cap)
}

/// What the facing test needs to know about B and the configuration.
struct Facing<'a> {
    b_grid: &'a PointGrid,
    a_grid: &'a PointGrid,
    a_centroid: Vector3<f64>,
    fit: PlaneFit,
    reference_radius: f64,
    voxel: f64,
    cos_facing: f64,
}

impl Facing<'_> {
    /// Orients the normal `n` of voxel `a` towards B, or `None` when it does not face B; `b` is
    /// B's voxel nearest to `a`, at distance `d`.
    ///
    /// The direction towards B is taken to the centroid of B's voxels within
    /// `d + reference_radius` of `a`, not to the single nearest voxel, which is noise when A
    /// touches B. When that centroid is within one voxel of `a` (A touches a B seen only from one
    /// side, e.g. a table top) it tells nothing; then `a` faces B when its normal is parallel to
    /// B's own normal at `b` within the facing angle (two touching surfaces), and the normal is
    /// oriented away from A's centroid (the paper: normals "point away from the green cube").
    fn orient(
        &self,
        a: &Point3<f64>,
        n: Unit<Vector3<f64>>,
        b: &Point3<f64>,
        d: f64,
    ) -> Option<Unit<Vector3<f64>>> {
        let mut sum = Vector3::zeros();
        let mut count = 0usize;
        self.b_grid
            .for_each_within(a, d + self.reference_radius, |_, q| {
                sum += q.coords;
                count += 1;
            });
        let towards = if count > 0 {
            sum / count as f64 - a.coords
        } else {
            Vector3::zeros()
        };
        if towards.norm() < self.voxel {
            let b_normal = pca_normal(self.b_grid, b, &self.fit).ok()?;
            if b_normal.dot(&n).abs() < self.cos_facing {
                return None;
            }
            let outward = n.dot(&(a.coords - self.a_centroid)) >= 0.0;
            return Some(if outward { n } else { -n });
        }
        let cos = n.dot(&towards.normalize());
        if cos.abs() < self.cos_facing {
            return None;
        }
        Some(if cos >= 0.0 { n } else { -n })
    }

    /// For a close voxel `a` without a usable B-facing normal of its own: B's surface normal at
    /// `b` (B's voxel nearest to `a`), when A lies squarely in front of that surface — the
    /// direction from `b` to the centroid of A's voxels within `reference_radius` of `a` is
    /// within the facing angle of it. The blocked direction is then into B's surface.
    ///
    /// This is what a one-sided view needs: a cube on a table seen from the front shows no
    /// bottom face, but the table's top, right below the cube's front face, says "down".
    fn borrow_from_b(&self, a: &Point3<f64>, b: &Point3<f64>) -> Option<Unit<Vector3<f64>>> {
        let b_normal = pca_normal(self.b_grid, b, &self.fit).ok()?;
        let mut sum = Vector3::zeros();
        let mut count = 0usize;
        self.a_grid
            .for_each_within(a, self.reference_radius, |_, q| {
                sum += q.coords;
                count += 1;
            });
        if count == 0 {
            return None;
        }
        let from_b = sum / count as f64 - b.coords;
        if from_b.norm() < self.voxel {
            return None;
        }
        let cos = b_normal.dot(&from_b.normalize());
        if cos.abs() < self.cos_facing {
            return None;
        }
        Some(if cos > 0.0 { -b_normal } else { b_normal })
    }
}

/// k-means on the normals; clusters below the minimum share are dropped. Kept clusters are
/// sorted heaviest first, ties by direction (x, y, z), so the order is reproducible.
fn cluster_normals(normals: &[Unit<Vector3<f64>>], config: &ReasonerConfig) -> ClusterOutcome {
    let total = normals.len();
    // Each group as (sum of member normals, member count): merging adds both.
    let mut groups: Vec<(Vector3<f64>, usize)> = spherical_kmeans(normals, config.k, config.seed)
        .into_iter()
        .map(|c| {
            let sum = c.members.iter().map(|&i| normals[i].into_inner()).sum();
            (sum, c.members.len())
        })
        .collect();
    let from_kmeans = groups.len();
    let cos_merge = config.merge_angle_deg.to_radians().cos();
    while let Some((i, j)) = closest_pair(&groups, cos_merge) {
        let (sum, n) = groups.remove(j);
        groups[i].0 += sum;
        groups[i].1 += n;
    }
    let merged = from_kmeans - groups.len();
    let before = groups.len();
    let mut clusters: Vec<Cluster> = groups
        .iter()
        .filter(|(_, n)| *n >= config.min_cluster_voxels)
        .filter_map(|(sum, n)| {
            Some(Cluster {
                direction: Unit::try_new(*sum, 1e-12)?,
                weight: *n as f64 / total as f64,
            })
        })
        .collect();
    clusters.retain(|c| c.weight >= config.min_cluster_share);
    let dropped = before - clusters.len();
    sort_clusters(&mut clusters);
    ClusterOutcome {
        clusters,
        merged,
        dropped,
    }
}

/// Heaviest first, ties by direction (x, y, z), so the order is reproducible.
fn sort_clusters(clusters: &mut [Cluster]) {
    clusters.sort_by(|p, q| {
        q.weight.total_cmp(&p.weight).then_with(|| {
            let (u, v) = (p.direction, q.direction);
            u.x.total_cmp(&v.x)
                .then(u.y.total_cmp(&v.y))
                .then(u.z.total_cmp(&v.z))
        })
    });
}

/// What clustering produced: the kept clusters and how many were merged away or dropped.
struct ClusterOutcome {
    clusters: Vec<Cluster>,
    merged: usize,
    dropped: usize,
}

/// The two groups with the most similar mean directions, if their cosine is at least
/// `cos_merge` (`i < j`; the first such pair in index order wins ties).
fn closest_pair(groups: &[(Vector3<f64>, usize)], cos_merge: f64) -> Option<(usize, usize)> {
    let dirs: Vec<Vector3<f64>> = groups
        .iter()
        .map(|(s, _)| s.try_normalize(1e-12).unwrap_or_else(Vector3::zeros))
        .collect();
    let mut best: Option<(usize, usize, f64)> = None;
    for i in 0..dirs.len() {
        for j in i + 1..dirs.len() {
            let c = dirs[i].dot(&dirs[j]);
            if c >= cos_merge && best.is_none_or(|(_, _, b)| c > b) {
                best = Some((i, j, c));
            }
        }
    }
    best.map(|(i, j, _)| (i, j))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn blob(n: usize, centre: [f64; 3], spread: f64, rng: &mut SplitMix64) -> Vec<Point3<f64>> {
        (0..n)
            .map(|_| {
                let mut c = |k: usize| centre[k] + spread * (rng.next_f64() - 0.5);
                Point3::new(c(0), c(1), c(2))
            })
            .collect()
    }

    const V: f64 = 0.0075;
    /// Where the lattices' origin is: away from the frame's, so that a centroid computed wrong
    /// is wrong.
    const O: Vector3<f64> = Vector3::new(0.31, -0.17, 0.23);

    /// Voxel centres `(i, j)` of a lattice of pitch V at height `z` (above O).
    fn layer(cells: impl IntoIterator<Item = (i32, i32)>, z: f64) -> Vec<Point3<f64>> {
        cells
            .into_iter()
            .map(|(i, j)| Point3::new(i as f64 * V, j as f64 * V, z) + O)
            .collect()
    }

    fn square(half: i32) -> Vec<(i32, i32)> {
        (-half..=half)
            .flat_map(|i| (-half..=half).map(move |j| (i, j)))
            .collect()
    }

    /// `surface_under` for main voxels `a` (their close voxels: `close`) and B's voxels `b`.
    fn surface(a: &[Point3<f64>], close: &[Point3<f64>], b: &[Point3<f64>]) -> Option<Surface> {
        let config = ReasonerConfig::default();
        let a_grid = PointGrid::new(a, config.normal_radius);
        let main = MainContext {
            voxels: a,
            grid: &a_grid,
            centroid: a.iter().map(|p| p.coords).sum::<Vector3<f64>>() / a.len() as f64,
        };
        let b_grid = PointGrid::new(b, config.normal_radius);
        surface_under(&main, b, &b_grid, close, &config)
    }

    /// A block two voxels high standing on B's plate, its bottom layer one voxel up.
    fn block(cells: &[(i32, i32)]) -> (Vec<Point3<f64>>, Vec<Point3<f64>>) {
        let bottom = layer(cells.iter().copied(), V);
        let mut a = bottom.clone();
        a.extend(layer(cells.iter().copied(), 2.0 * V));
        (a, bottom)
    }

    #[test]
    fn a_plate_under_a_block_is_its_surface() {
        let plate = layer(square(8), 0.0);
        let (a, bottom) = block(&square(1));
        let s = surface(&a, &bottom, &plate).expect("a surface");
        assert!(
            (s.normal.into_inner() - Vector3::z()).norm() < 1e-9,
            "{s:?}"
        );
        // The patch: the plate's voxels within the reference radius (3 cm) of a close voxel.
        let patch = plate
            .iter()
            .filter(|q| bottom.iter().any(|a| (*q - a).norm() <= 0.03))
            .count();
        assert_eq!(s.voxels, patch);
        assert_eq!(s.share, 1.0);
        assert!(s.blocks);
        // Hanging under the plate instead: the normal points down, towards A.
        let mirror = |p: &Point3<f64>| Point3::new(p.x, p.y, 2.0 * O.z - p.z);
        let under: Vec<Point3<f64>> = a.iter().map(mirror).collect();
        let close: Vec<Point3<f64>> = bottom.iter().map(mirror).collect();
        let s = surface(&under, &close, &plate).expect("a surface");
        assert!(
            (s.normal.into_inner() + Vector3::z()).norm() < 1e-9,
            "{s:?}"
        );
    }

    #[test]
    fn a_surface_needs_eight_voxels_in_a_patch_wider_than_a_line() {
        let (a, bottom) = block(&[(0, 0)]);
        // Eight voxels around the block, seven with one left out.
        let eight: Vec<(i32, i32)> = square(1).into_iter().filter(|&c| c != (0, 0)).collect();
        assert!(surface(&a, &bottom, &layer(eight.clone(), 0.0)).is_some());
        assert!(surface(&a, &bottom, &layer(eight[1..].to_vec(), 0.0)).is_none());
        // A row of voxels (a table's edge seen edge-on) against three rows.
        let row: Vec<(i32, i32)> = (-4..=4).map(|i| (i, 0)).collect();
        assert!(surface(&a, &bottom, &layer(row, 0.0)).is_none());
        let rows: Vec<(i32, i32)> = (-4..=4).flat_map(|i| [(i, -1), (i, 0), (i, 1)]).collect();
        assert!(surface(&a, &bottom, &layer(rows, 0.0)).is_some());
        // A row and one voxel beside it: a standard deviation across of 0.3 voxels.
        let mut row: Vec<(i32, i32)> = (-4..=4).map(|i| (i, 0)).collect();
        row.push((0, 1));
        assert!(surface(&a, &bottom, &layer(row, 0.0)).is_none());
    }

    #[test]
    fn a_surface_is_flat_for_exactly_its_share_of_voxels() {
        // 14 of 20 voxels on z = 0 and pairs 1 cm above and below three of them: the plane is
        // z = 0 and exactly 0.7 of the patch lies on it. With a fourth pair, too little does.
        let (a, bottom) = block(&[(0, 0)]);
        let off = [(-1, 0), (1, 0), (0, 1), (0, -1)];
        let with_pairs = |inliers: usize, pairs: usize| {
            let mut b = layer(square(2).into_iter().take(inliers), 0.0);
            b.extend(layer(off[..pairs].iter().copied(), 0.01));
            b.extend(layer(off[..pairs].iter().copied(), -0.01));
            b
        };
        let s = surface(&a, &bottom, &with_pairs(14, 3)).expect("flat enough");
        assert!(
            (s.normal.into_inner() - Vector3::z()).norm() < 1e-9,
            "{s:?}"
        );
        assert_eq!(s.voxels, 20);
        assert!(surface(&a, &bottom, &with_pairs(12, 4)).is_none());
    }

    #[test]
    fn a_surface_has_the_main_above_it_and_a_third_of_its_close_voxels_against_it() {
        let plate = layer(square(6), 0.0);
        // A's centroid under a voxel above the plate: lying in it, not on it.
        let flat = layer(square(1), 0.5 * V);
        assert!(surface(&flat, &flat, &plate).is_none());
        // Close voxels 15 mm (within twice the contact band) and 25 mm above the plate.
        let (a, _) = block(&square(1));
        let near = Point3::new(0.0, 0.0, 0.015) + O;
        let far = Point3::new(V, 0.0, 0.025) + O;
        let s = surface(&a, &[near, far], &plate).expect("half against it");
        assert_eq!(s.share, 0.5);
        // One of three against it is enough; one of four is not.
        let s = surface(&a, &[near, far, far], &plate).expect("a third against it");
        assert_eq!(s.share, 1.0 / 3.0);
        assert!(surface(&a, &[near, far, far, far], &plate).is_none());
    }

    /// `n` unit normals within half a degree of the direction `deg` degrees from +x towards
    /// +z.
    fn group(n: usize, deg: f64) -> Vec<Unit<Vector3<f64>>> {
        (0..n)
            .map(|i| {
                let t = (deg + 0.5 * (i as f64 / n as f64 - 0.5)).to_radians();
                let wobble = 0.004 * (i as f64 - n as f64 / 2.0) / n as f64;
                Unit::new_normalize(Vector3::new(t.cos(), wobble, t.sin()))
            })
            .collect()
    }

    fn angle(u: &Unit<Vector3<f64>>, deg: f64) -> f64 {
        let t = deg.to_radians();
        u.dot(&Vector3::new(t.cos(), 0.0, t.sin()))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    }

    #[test]
    fn clusters_are_merged_counted_dropped_and_sorted() {
        let config = ReasonerConfig::default();
        for (heavy, light) in [(0.0, 90.0), (90.0, 0.0)] {
            // 10 normals one way, 6 another, 2 a third (fewer than min_cluster_voxels).
            let mut normals = group(10, heavy);
            normals.extend(group(6, light));
            normals.extend(group(2, 200.0));
            let from_kmeans = spherical_kmeans(&normals, config.k, config.seed).len();
            let out = cluster_normals(&normals, &config);
            assert_eq!(out.clusters.len(), 2);
            assert!(angle(&out.clusters[0].direction, heavy) < 1.0);
            assert_eq!(out.clusters[0].weight, 10.0 / 18.0);
            assert!(angle(&out.clusters[1].direction, light) < 1.0);
            assert_eq!(out.clusters[1].weight, 6.0 / 18.0);
            assert_eq!(out.dropped, 1);
            assert_eq!(out.merged, from_kmeans - 3);
        }
        // Equally heavy: by direction, x first (the +z cluster has the smaller x).
        let mut normals = group(5, 0.0);
        normals.extend(group(5, 90.0));
        let out = cluster_normals(&normals, &config);
        assert_eq!(out.clusters.len(), 2);
        assert!(angle(&out.clusters[0].direction, 90.0) < 1.0);
    }

    #[test]
    fn the_most_similar_groups_merge_first() {
        // Three groups 12° and 17° apart, merged below 20°: the 12° pair merges first, and its
        // mean is then over 20° from the third. The other way round, the 12° pair is the
        // other one.
        let config = ReasonerConfig::default();
        for (angles, together, alone) in [
            ([0.0, 12.0, 29.0], 6.0, 29.0),
            ([0.0, 17.0, 29.0], 23.0, 0.0),
        ] {
            let normals: Vec<_> = angles.iter().flat_map(|&a| group(4, a)).collect();
            let out = cluster_normals(&normals, &config);
            assert_eq!(out.clusters.len(), 2, "{angles:?}");
            assert_eq!(out.clusters[0].weight, 8.0 / 12.0, "{angles:?}");
            assert!(
                angle(&out.clusters[0].direction, together) < 1.0,
                "{angles:?}"
            );
            assert!(angle(&out.clusters[1].direction, alone) < 1.0, "{angles:?}");
        }
    }

    /// Every histogram of 5 bins with counts 0..=3 (bin 0 at least 1: it holds the minimum),
    /// cut where `histogram_below` cuts it for each band: the capped threshold is the whole
    /// histogram's, or `None` exactly where the cut hides what decides it.
    #[test]
    fn the_capped_threshold_is_exact_on_every_small_histogram() {
        let mut decided_by_fallback = 0;
        for code in 0..4usize.pow(5) {
            let counts: Vec<u64> = (0..5).map(|i| (code / 4usize.pow(i) % 4) as u64).collect();
            if counts[0] == 0 {
                continue;
            }
            let full = Histogram {
                min: 0.0,
                max: 5.0,
                counted_bins: 5,
                counts: counts.clone(),
            };
            for band in [0.5, 1.5, 2.5, 3.5] {
                // The first bin whose lower edge reaches the band, included.
                let last = (0..5).find(|&i| i as f64 >= band).unwrap_or(4);
                let mut cut = full.clone();
                cut.counted_bins = last + 1;
                cut.counts[last + 1..].iter_mut().for_each(|c| *c = 0);
                let expected = full.close_threshold().map(|t| t.min(band));
                match capped_threshold(&cut, band) {
                    Some(t) => assert_eq!(Some(t), expected, "{counts:?}, band {band}"),
                    None => {
                        // Undecidable from the cut: the counted bins end in a plateau.
                        assert_eq!(cut.counts[last], cut.counts[last - 1], "{counts:?}");
                        decided_by_fallback += 1;
                    }
                }
                assert_eq!(capped_threshold(&full, band), expected);
            }
        }
        assert!(decided_by_fallback > 0);
    }

    #[test]
    fn the_capped_threshold_of_a_partly_counted_histogram_is_the_whole_ones() {
        let mut rng = SplitMix64::new(17);
        let mut fallbacks = 0;
        for case in 0..300 {
            let gap = 0.002 + 0.004 * (case % 7) as f64;
            let a = blob(40 + case % 50, [0.0, 0.0, 0.0], 0.05, &mut rng);
            let b = blob(
                30 + case % 70,
                [0.05 + gap, 0.01, 0.0],
                0.04 + 0.01 * (case % 3) as f64,
                &mut rng,
            );
            // A few cases with every distance alike, so plateaus happen.
            let bins = [3, 5, 20][case % 3];
            for band in [0.001, 0.01, 0.03, 0.2] {
                let full = histogram(&a, &b, bins).expect("points");
                let part = histogram_below(&a, &b, bins, band).expect("points");
                assert_eq!((full.min, full.max), (part.min, part.max));
                assert_eq!(
                    full.counts[..part.counted_bins],
                    part.counts[..part.counted_bins]
                );
                assert!(part.counts[part.counted_bins..].iter().all(|&n| n == 0));
                let expected = full.close_threshold().map(|t| t.min(full.min + band));
                match capped_threshold(&part, band) {
                    Some(t) => assert_eq!(Some(t), expected, "case {case}, band {band}"),
                    None => fallbacks += 1,
                }
            }
        }
        // The fallback is for rare plateaus, not the rule.
        assert!(fallbacks < 60, "{fallbacks} fallbacks");
    }
}

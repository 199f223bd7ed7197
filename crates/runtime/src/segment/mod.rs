//! Raw clouds to segments, the way table-top pipelines do it, and the up direction of a cloud.
//!
//! [`segment`]: the dominant plane (RANSAC, [`fit_plane`]) becomes the object `table` (label 1);
//! the points more than [`PlaneOptions::distance`] above it are voxelised and split into
//! Euclidean clusters ([`SegmentOptions::cluster_tolerance`], as PCL's
//! `EuclideanClusterExtraction`), which become `object_1`, `object_2`, ... (labels 2, 3, ...),
//! numbered left to right as the sensor sees them. Points below the plane and clusters under
//! [`SegmentOptions::min_cluster_points`] are dropped and counted.
//!
//! [`estimate_up`]: the dominant plane's normal, oriented towards the sensor, for clouds whose
//! frame is a camera's (where +z is depth, not up).
//!
//! The paper segmented with LCCP; plane + clustering is the usual baseline. Where it fails is
//! in `docs/scenes.md`, "Raw clouds".

mod cluster;
mod plane;

use std::collections::{BTreeMap, HashMap};

use nalgebra::{Point3, Unit, Vector3};

pub use cluster::euclidean_components;
pub use plane::{Facing, NoPlane, Plane, PlaneFit, PlaneOptions, fit_plane, plane_axes};

use crate::cloud::{LabelNames, LabelledCloud};
use secc_model::loc::{Loc, Located};

/// The label of the plane in a segmented cloud.
pub const TABLE_LABEL: u32 = 1;
/// The name of the plane's object.
pub const TABLE_NAME: &str = "table";

/// How [`segment`] splits a cloud. Lengths in the cloud's units (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentOptions {
    /// How the plane is found; its `distance` is also the table's thickness: points within it
    /// of the plane are the table.
    pub plane: PlaneOptions,
    /// Voxel edge of the clustering (default 0.0075, the scene's voxel).
    pub voxel: f64,
    /// Voxels closer than this join one cluster (default 0.02, PCL's tutorial value).
    pub cluster_tolerance: f64,
    /// Clusters with fewer points are noise and dropped (default 100).
    pub min_cluster_points: usize,
    /// A cluster whose bounding box has a longer diagonal than this is reported as suspect
    /// (default 1.0): a wall, the floor, or several objects joined.
    pub max_object_extent: f64,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        Self {
            plane: PlaneOptions::default(),
            voxel: 0.0075,
            cluster_tolerance: 0.02,
            min_cluster_points: 100,
            max_object_extent: 1.0,
        }
    }
}

/// One object a segmentation found.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentedObject {
    /// Its label in [`Segmentation::cloud`].
    pub label: u32,
    /// Its name (`table`, `object_1`, ...).
    pub name: String,
    /// Its points.
    pub points: usize,
    /// Its centroid.
    pub centroid: Point3<f64>,
    /// How far it reaches above the plane.
    pub height: f64,
    /// The diagonal of its axis-aligned bounding box.
    pub extent: f64,
}

/// What [`segment`] made of a cloud.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmentation {
    /// The kept points (table and objects, in input order) with their labels; colours when the
    /// input has them.
    pub cloud: LabelledCloud,
    /// `1` is `table`, then `object_1`, `object_2`, ...
    pub names: LabelNames,
    /// The plane, its normal towards the sensor: the cloud's up.
    pub plane: PlaneFit,
    /// The table, then the objects in label order.
    pub objects: Vec<SegmentedObject>,
    /// Points more than the plane distance below the plane (under or behind the table).
    pub below_plane: usize,
    /// Clusters dropped for having fewer than `min_cluster_points` points, and their points.
    pub small_clusters: (usize, usize),
    /// What the user should look at.
    pub warnings: Vec<SegmentWarning>,
}

impl Segmentation {
    /// The up direction: the plane's normal, towards the sensor.
    pub fn up(&self) -> Unit<Vector3<f64>> {
        self.plane.plane.normal
    }
}

/// Something a segmentation produced but the user should check.
#[derive(Clone, Debug, PartialEq)]
pub enum SegmentWarning {
    /// No cluster above the plane is large enough: the scene is an empty table.
    NothingOnPlane {
        /// Points above the plane (all in clusters too small to keep).
        points_above: usize,
    },
    /// A cluster larger than `max_object_extent`.
    HugeCluster {
        /// Its name.
        name: String,
        /// Its bounding-box diagonal.
        extent: f64,
        /// Its points.
        points: usize,
    },
}

impl std::fmt::Display for SegmentWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NothingOnPlane { points_above } => write!(
                f,
                "nothing stands on the plane: {points_above} point(s) above it form no cluster of \
                 the minimum size, so the scene is the table alone (lower `--min-cluster-points`, \
                 or check that the objects are in view)"
            ),
            Self::HugeCluster {
                name,
                extent,
                points,
            } => write!(
                f,
                "`{name}` spans {extent:.2} m ({points} points): probably a wall, the floor or \
                 several objects joined; lower `--cluster-tolerance` or crop the cloud"
            ),
        }
    }
}

/// Why a cloud could not be segmented: a cause at the cloud (the file [`segment`] was given).
pub type SegmentError = Located<SegmentErrorKind>;

/// What can stop segmentation: one variant a cause, each with its code and help.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SegmentErrorKind {
    /// An option is out of range.
    #[error("segmentation option `{option}` is `{value}`, expected {expected}")]
    #[diagnostic(code(segment_bad_option), help("give `{option}` {expected}"))]
    BadOption {
        /// The option.
        option: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },

    /// The cloud has (almost) no finite points.
    #[error("the cloud has {points} finite point(s): nothing to segment")]
    #[diagnostic(
        code(segment_no_points),
        help(
            "every point is NaN or infinite (no depth anywhere?); check the sensor or the export"
        )
    )]
    NoPoints {
        /// Its finite points.
        points: usize,
    },

    /// No plane holds enough of the cloud to be its support.
    #[error(
        "no support plane found: the best plane holds {best} of {points} points, a plane needs {needed} (and {min_voxels} cm² at 1 cm voxels)"
    )]
    #[diagnostic(
        code(segment_no_plane),
        help(
            "segmentation needs the table (or floor) in view; crop the cloud to the work space, or segment it with another tool and pass the labelled cloud with `--labels`"
        )
    )]
    NoPlane {
        /// Points near the best plane.
        best: usize,
        /// Finite points searched.
        points: usize,
        /// Points a plane needs.
        needed: usize,
        /// Voxels a plane must cover.
        min_voxels: usize,
    },
}

impl SegmentErrorKind {
    fn from_no_plane(no: NoPlane) -> Self {
        match no {
            NoPlane::TooFewPoints { points } => Self::NoPoints { points },
            NoPlane::TooSmall {
                best,
                points,
                needed,
                min_voxels,
            } => Self::NoPlane {
                best,
                points,
                needed,
                min_voxels,
            },
        }
    }
}

fn check(options: &SegmentOptions) -> Result<(), SegmentErrorKind> {
    let bad = |option, value, expected| {
        Err(SegmentErrorKind::BadOption {
            option,
            value,
            expected,
        })
    };
    if let Some((option, value, expected)) = options.plane.invalid() {
        return bad(option, value, expected);
    }
    let length = |x: f64| x.is_finite() && x > 0.0;
    if !length(options.voxel) {
        return bad("voxel", options.voxel, "a length > 0");
    }
    if !length(options.cluster_tolerance) {
        return bad(
            "cluster_tolerance",
            options.cluster_tolerance,
            "a length > 0",
        );
    }
    if !length(options.max_object_extent) {
        return bad(
            "max_object_extent",
            options.max_object_extent,
            "a length > 0",
        );
    }
    Ok(())
}

/// Segments `cloud` (its labels, if any, are ignored): the dominant plane is `table`, clusters
/// above it are `object_1`, `object_2`, ... The plane's normal is turned up as [`fit_plane`]
/// does, towards the cloud's [`sensor`] if it has one. `file` names the cloud in errors.
///
/// Errors: an option out of range, no finite points, no plane. An empty table and a suspiciously
/// large cluster are [`SegmentWarning`]s.
pub fn segment(
    cloud: &LabelledCloud,
    options: &SegmentOptions,
    file: &str,
) -> Result<Segmentation, SegmentError> {
    let at = || Loc::file(file);
    check(options).map_err(|kind| SegmentError::new(kind, at()))?;
    let finite: Vec<usize> = (0..cloud.points.len())
        .filter(|&i| cloud.points[i].coords.iter().all(|c| c.is_finite()))
        .collect();
    let finite_points: Vec<Point3<f64>> = finite.iter().map(|&i| cloud.points[i]).collect();
    let fit = fit_plane(&finite_points, sensor(cloud).as_ref(), &options.plane)
        .map_err(|no| SegmentError::new(SegmentErrorKind::from_no_plane(no), at()))?;
    let plane = fit.plane;
    let distance = options.plane.distance;
    let mut table: Vec<usize> = Vec::new();
    let mut above: Vec<usize> = Vec::new();
    let mut below_plane = 0;
    for &i in &finite {
        let s = plane.signed_distance(&cloud.points[i]);
        if s.abs() <= distance {
            table.push(i);
        } else if s > 0.0 {
            above.push(i);
        } else {
            below_plane += 1;
        }
    }
    let clusters = cluster_points(&cloud.points, &above, options);
    let mut kept: Vec<Vec<usize>> = Vec::new();
    let mut small_clusters = (0, 0);
    for members in clusters {
        if members.len() < options.min_cluster_points {
            small_clusters.0 += 1;
            small_clusters.1 += members.len();
        } else {
            kept.push(members);
        }
    }
    order_left_to_right(&mut kept, &cloud.points, &plane);
    let mut labels: Vec<Option<u32>> = vec![None; cloud.points.len()];
    for &i in &table {
        labels[i] = Some(TABLE_LABEL);
    }
    let mut names = BTreeMap::from([(TABLE_LABEL, TABLE_NAME.to_owned())]);
    let mut objects = vec![describe(
        TABLE_LABEL,
        TABLE_NAME,
        &table,
        &cloud.points,
        &plane,
    )];
    let mut warnings = Vec::new();
    for (n, members) in kept.iter().enumerate() {
        let label = TABLE_LABEL + 1 + n as u32;
        let name = format!("object_{}", n + 1);
        for &i in members {
            labels[i] = Some(label);
        }
        let object = describe(label, &name, members, &cloud.points, &plane);
        if object.extent > options.max_object_extent {
            warnings.push(SegmentWarning::HugeCluster {
                name: name.clone(),
                extent: object.extent,
                points: object.points,
            });
        }
        objects.push(object);
        names.insert(label, name);
    }
    if kept.is_empty() {
        warnings.insert(
            0,
            SegmentWarning::NothingOnPlane {
                points_above: above.len(),
            },
        );
    }
    Ok(Segmentation {
        cloud: labelled_subset(cloud, &labels),
        names: LabelNames::new(names, file),
        plane: fit,
        objects,
        below_plane,
        small_clusters,
        warnings,
    })
}

/// The Euclidean clusters of the points `indices` of `points`, each a list of point indices in
/// input order; clusters in the order of their first point.
fn cluster_points(
    points: &[Point3<f64>],
    indices: &[usize],
    options: &SegmentOptions,
) -> Vec<Vec<usize>> {
    // Voxels in first-seen order: the map is only looked up, never iterated.
    let mut voxel_of: HashMap<[i64; 3], usize> = HashMap::new();
    let mut sums: Vec<(Vector3<f64>, usize)> = Vec::new();
    let mut point_voxel: Vec<usize> = Vec::with_capacity(indices.len());
    for &i in indices {
        let key = secc_geometry::voxel_key(&points[i], options.voxel);
        let v = *voxel_of.entry(key).or_insert_with(|| {
            sums.push((Vector3::zeros(), 0));
            sums.len() - 1
        });
        sums[v].0 += points[i].coords;
        sums[v].1 += 1;
        point_voxel.push(v);
    }
    let centroids: Vec<Point3<f64>> = sums
        .iter()
        .map(|(sum, n)| Point3::from(sum / *n as f64))
        .collect();
    let component = euclidean_components(&centroids, options.cluster_tolerance);
    let count = component.iter().max().map_or(0, |m| m + 1);
    let mut clusters: Vec<Vec<usize>> = vec![Vec::new(); count];
    for (&i, &v) in indices.iter().zip(&point_voxel) {
        clusters[component[v]].push(i);
    }
    clusters
}

/// Sorts clusters by their centroid along the plane's "right" axis (the cloud's x, or y if x is
/// nearly up, projected onto the plane): left to right as a camera looking along +z sees them.
fn order_left_to_right(clusters: &mut [Vec<usize>], points: &[Point3<f64>], plane: &Plane) {
    let (right, forward) = plane_axes(&plane.normal);
    let key = |members: &Vec<usize>| {
        let c = centroid(members, points);
        (c.dot(&right), c.dot(&forward), members.first().copied())
    };
    clusters.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.cmp(&kb.2))
    });
}

fn centroid(members: &[usize], points: &[Point3<f64>]) -> Vector3<f64> {
    if members.is_empty() {
        return Vector3::zeros();
    }
    members
        .iter()
        .map(|&i| points[i].coords)
        .sum::<Vector3<f64>>()
        / members.len() as f64
}

fn describe(
    label: u32,
    name: &str,
    members: &[usize],
    points: &[Point3<f64>],
    plane: &Plane,
) -> SegmentedObject {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let mut height = f64::NEG_INFINITY;
    for &i in members {
        lo = lo.inf(&points[i].coords);
        hi = hi.sup(&points[i].coords);
        height = height.max(plane.signed_distance(&points[i]));
    }
    SegmentedObject {
        label,
        name: name.to_owned(),
        points: members.len(),
        centroid: Point3::from(centroid(members, points)),
        height: if members.is_empty() { 0.0 } else { height },
        extent: if members.is_empty() {
            0.0
        } else {
            (hi - lo).norm()
        },
    }
}

/// The points that got a label, in input order.
fn labelled_subset(cloud: &LabelledCloud, labels: &[Option<u32>]) -> LabelledCloud {
    let kept: Vec<(usize, u32)> = labels
        .iter()
        .enumerate()
        .filter_map(|(i, l)| l.map(|l| (i, l)))
        .collect();
    LabelledCloud {
        points: kept.iter().map(|&(i, _)| cloud.points[i]).collect(),
        labels: kept.iter().map(|&(_, l)| l).collect(),
        colors: cloud
            .colors
            .as_ref()
            .map(|c| kept.iter().map(|&(i, _)| c[i]).collect()),
        skipped_non_finite: 0,
        viewpoint: cloud.viewpoint,
        // A subset of an image is no image.
        image_size: None,
        labelled: true,
        warnings: Vec::new(),
    }
}

/// Where a cloud's up direction came from.
#[derive(Clone, Debug, PartialEq)]
pub enum UpSource {
    /// Given by the user.
    Given,
    /// The normal of the dominant plane, towards the sensor.
    Plane(PlaneFit),
    /// No plane was found; +z was taken.
    Fallback(NoPlane),
}

/// A cloud's up direction and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct UpEstimate {
    /// The up direction.
    pub up: Unit<Vector3<f64>>,
    /// How it was found.
    pub source: UpSource,
}

/// Where the sensor of `cloud` was, if the cloud says: an organized cloud (a depth image) is in
/// its camera's frame, so the sensor is at `VIEWPOINT` or the origin; an unorganized one has a
/// sensor only where `VIEWPOINT` names a place other than the origin (PCL writes the origin
/// when it does not know, and a fused or transformed cloud's origin may lie under the table).
pub fn sensor(cloud: &LabelledCloud) -> Option<Point3<f64>> {
    let viewpoint = cloud.viewpoint.filter(|v| *v != Point3::origin());
    match (cloud.image_size, viewpoint) {
        (_, Some(v)) => Some(v),
        (Some(_), None) => Some(Point3::origin()),
        (None, None) => None,
    }
}

/// The up direction of `cloud`: the normal of its dominant plane ([`fit_plane`]), turned
/// towards its [`sensor`] or its objects; +z when the cloud has no plane (the result says so).
pub fn estimate_up(cloud: &LabelledCloud, options: &PlaneOptions) -> UpEstimate {
    match fit_plane(&cloud.points, sensor(cloud).as_ref(), options) {
        Ok(fit) => UpEstimate {
            up: fit.plane.normal,
            source: UpSource::Plane(fit),
        },
        Err(no) => UpEstimate {
            up: Vector3::z_axis(),
            source: UpSource::Fallback(no),
        },
    }
}

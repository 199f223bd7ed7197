//! A scene from a segmented point cloud: one object per label, supports and contacts from the
//! points (rules in `docs/scenes.md`, "Scenes from point clouds").
//!
//! 1. Per segment, non-finite points are dropped and the rest voxel-downsampled
//!    ([`CloudOptions::voxel`], 7.5 mm, as LCCP); an empty segment is an error naming its label.
//! 2. All voxels go into one hash grid with cells of the contact distance, so each voxel is
//!    compared only with the voxels of its neighbouring cells, never with all points.
//! 3. Two segments touch when their closest voxel pair is within
//!    [`CloudOptions::contact_distance`] (2 voxels). Their contact direction is the mean of the
//!    differences over every voxel pair within that distance.
//! 4. B supports A when they touch, the contact direction from B to A lies within
//!    [`CloudOptions::support_cone_deg`] of [`CloudOptions::up`], and A's lowest point (along up)
//!    is not below B's middle. Of several candidates A takes the one with the most close voxel
//!    pairs (the largest contact), then the lower label. An object with no support is a root.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Point3, Vector3};

use super::{Location, Object, ObjectIndex, Parts, Scene, SceneError};
use crate::cloud::{LabelNames, LabelledCloud};
use crate::geometry::{PointGrid, voxel_downsample};

/// How [`Scene::from_cloud`] reads a cloud. Lengths in the cloud's units (metres for PCL).
#[derive(Clone, Debug, PartialEq)]
pub struct CloudOptions {
    /// The scene's name (reports, DOT) and what errors call it. Default `cloud`.
    pub name: String,
    /// Voxel edge for downsampling each segment. Default 0.0075.
    pub voxel: f64,
    /// Two segments touch when a voxel of one is this close to a voxel of the other.
    /// Default 0.015 (2 voxels).
    pub contact_distance: f64,
    /// The up direction of the cloud's frame (any length > 0). Default +z.
    pub up: Vector3<f64>,
    /// Half-angle (degrees) of the cone around up a supporting contact lies in. Default 30.
    pub support_cone_deg: f64,
    /// Labels that are not objects (e.g. 0 for "unsegmented" in some pipelines). Default none.
    pub ignore_labels: BTreeSet<u32>,
}

impl Default for CloudOptions {
    fn default() -> Self {
        CloudOptions {
            name: "cloud".into(),
            voxel: 0.0075,
            contact_distance: 0.015,
            up: Vector3::z(),
            support_cone_deg: super::SUPPORT_CONE_DEG,
            ignore_labels: BTreeSet::new(),
        }
    }
}

impl CloudOptions {
    fn check(&self) -> Result<Vector3<f64>, SceneError> {
        let bad = |option: &'static str, value: String, expected: &'static str| {
            Err(SceneError::BadCloudOption {
                option,
                value,
                expected,
            })
        };
        let length = |x: f64| x.is_finite() && x > 0.0;
        if !length(self.voxel) {
            return bad("voxel", self.voxel.to_string(), "a length > 0");
        }
        if !length(self.contact_distance) {
            return bad(
                "contact_distance",
                self.contact_distance.to_string(),
                "a length > 0",
            );
        }
        if !(self.support_cone_deg.is_finite() && (0.0..=90.0).contains(&self.support_cone_deg)) {
            return bad(
                "support_cone_deg",
                self.support_cone_deg.to_string(),
                "an angle in degrees between 0 and 90",
            );
        }
        match self.up.try_normalize(1e-12) {
            Some(up) if up.iter().all(|c| c.is_finite()) => Ok(up),
            _ => bad(
                "up",
                format!("[{}, {}, {}]", self.up.x, self.up.y, self.up.z),
                "a direction [x, y, z] of length > 0",
            ),
        }
    }
}

/// A downsampled segment.
struct Segment {
    label: u32,
    voxels: Vec<Point3<f64>>,
    /// Lowest and highest voxel along up.
    height: (f64, f64),
}

/// What the voxels of two segments have in common: the close pairs.
#[derive(Default)]
struct Closeness {
    pairs: usize,
    /// Sum of (voxel of the second segment − voxel of the first) over close pairs.
    difference: Vector3<f64>,
}

pub(super) fn from_cloud(
    cloud: &LabelledCloud,
    names: &LabelNames,
    options: &CloudOptions,
) -> Result<Scene, SceneError> {
    let up = options.check()?;
    if cloud.points.len() != cloud.labels.len() {
        return Err(SceneError::RaggedCloud {
            points: cloud.points.len(),
            labels: cloud.labels.len(),
        });
    }
    let segments = segments(cloud, names, options, &up)?;
    let objects = objects(&segments, names)?;
    let closeness = closeness(&segments, options.contact_distance);
    let cos_cone = options.support_cone_deg.to_radians().cos();
    let mut supports: Vec<Option<ObjectIndex>> = vec![None; segments.len()];
    let mut best: Vec<usize> = vec![0; segments.len()];
    for (&(s, t), c) in &closeness {
        let direction = c.difference / c.pairs as f64;
        // (upper, lower, direction from lower to upper)
        for (upper, lower, d) in [(t, s, direction), (s, t, -direction)] {
            let middle = (segments[lower].height.0 + segments[lower].height.1) / 2.0;
            let cos = d.try_normalize(1e-12).map_or(0.0, |d| d.dot(&up));
            // Strictly more pairs wins; closeness iterates (s, t) ascending, so ties keep the
            // lower label.
            if cos >= cos_cone && segments[upper].height.0 >= middle && c.pairs > best[upper] {
                best[upper] = c.pairs;
                supports[upper] = Some(ObjectIndex(lower as u32));
            }
        }
    }
    let contacts: Vec<(ObjectIndex, ObjectIndex)> = closeness
        .keys()
        .map(|&(s, t)| (ObjectIndex(s as u32), ObjectIndex(t as u32)))
        .filter(|&(s, t)| supports[s.get()] != Some(t) && supports[t.get()] != Some(s))
        .collect();
    Ok(Scene::assemble(
        Parts {
            name: options.name.clone(),
            objects,
            supports,
            contacts,
            tolerance: options.contact_distance,
        },
        &options.name,
    ))
}

/// The downsampled segments, labels ascending; every named label must have points.
fn segments(
    cloud: &LabelledCloud,
    names: &LabelNames,
    options: &CloudOptions,
    up: &Vector3<f64>,
) -> Result<Vec<Segment>, SceneError> {
    let mut points: BTreeMap<u32, Vec<Point3<f64>>> = names
        .named()
        .keys()
        .filter(|l| !options.ignore_labels.contains(l))
        .map(|&l| (l, Vec::new()))
        .collect();
    // Segmented clouds come in runs of one label: look the list up only when the label changes.
    let mut run: Option<(u32, Vec<Point3<f64>>)> = None;
    for (p, &label) in cloud.points.iter().zip(&cloud.labels) {
        if options.ignore_labels.contains(&label) {
            continue;
        }
        let list = match &mut run {
            Some((l, list)) if *l == label => list,
            _ => {
                if let Some((l, list)) = run.take() {
                    points.entry(l).or_default().extend(list);
                }
                &mut run.insert((label, Vec::new())).1
            }
        };
        if p.coords.iter().all(|c| c.is_finite()) {
            list.push(*p);
        }
    }
    if let Some((l, list)) = run {
        points.entry(l).or_default().extend(list);
    }
    points
        .into_iter()
        .map(|(label, points)| {
            if points.is_empty() {
                return Err(SceneError::EmptySegment {
                    label,
                    name: names.name(label),
                });
            }
            let voxels = downsample(&points, options.voxel);
            let height = voxels
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    let h = v.coords.dot(up);
                    (lo.min(h), hi.max(h))
                });
            Ok(Segment {
                label,
                voxels,
                height,
            })
        })
        .collect()
}

/// The one place the voxel grid is chosen: the reasoner's, so both stages see the same voxels.
fn downsample(points: &[Point3<f64>], voxel: f64) -> Vec<Point3<f64>> {
    // The voxel size is checked by `CloudOptions::check` and the points are finite, so the
    // reasoner's only error cannot happen; an empty result would be caught as an empty segment.
    voxel_downsample(points, voxel).unwrap_or_default()
}

/// Objects named after their labels; a name that is not a valid id becomes one (`_` for each
/// other character) and stays the display name.
fn objects(segments: &[Segment], names: &LabelNames) -> Result<Vec<Object>, SceneError> {
    let mut seen: BTreeMap<String, u32> = BTreeMap::new();
    segments
        .iter()
        .map(|s| {
            let name = names.name(s.label);
            let id: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if let Some(&first) = seen.get(&id) {
                return Err(SceneError::LabelIdClash {
                    id,
                    first,
                    second: s.label,
                });
            }
            seen.insert(id.clone(), s.label);
            Ok(Object {
                name: (id != name).then_some(name),
                id,
                attributes: None,
                shape: None,
                pose: None,
                at: Location { line: 0, column: 0 },
            })
        })
        .collect()
}

/// For every pair of segments (first < second) with a voxel pair within `distance`: the close
/// pairs. Each voxel looks only at the grid cells around it.
fn closeness(segments: &[Segment], distance: f64) -> BTreeMap<(usize, usize), Closeness> {
    let mut all: Vec<Point3<f64>> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        all.extend_from_slice(&s.voxels);
        owner.resize(all.len(), i);
    }
    let grid = PointGrid::new(&all, distance);
    let mut out: BTreeMap<(usize, usize), Closeness> = BTreeMap::new();
    for (i, p) in all.iter().enumerate() {
        let a = owner[i];
        grid.for_each_within(p, distance, |j, q| {
            let b = owner[j];
            // Each unordered voxel pair once, from the lower segment's side.
            if a < b {
                let c = out.entry((a, b)).or_default();
                c.pairs += 1;
                c.difference += q - p;
            }
        });
    }
    out
}

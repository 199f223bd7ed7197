//! Free directions: the seam to the geometric reasoner, a contact-normal stand-in, and the
//! fixed, ordered candidate directions the planner tries.

use nalgebra::{Point3, Unit, Vector3};
use parry3d::query;

use super::PlanError;
use super::world::World;
use crate::scene::{ObjectIndex, Scene};
use secc_geometry::{Cones, ReasonerConfig, Reasoning};

/// What the planner asks of a reasoner about one object.
pub trait FreeDirections {
    /// Whether moving the object along `dir` runs into no neighbour.
    fn is_free(&self, dir: &Vector3<f64>) -> bool;
    /// The free direction closest to `preferred`, if any.
    fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>>;
}

impl FreeDirections for Reasoning {
    fn is_free(&self, dir: &Vector3<f64>) -> bool {
        Reasoning::is_free(self, dir)
    }
    fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        Reasoning::best_free(self, preferred)
    }
}

impl FreeDirections for Cones {
    fn is_free(&self, dir: &Vector3<f64>) -> bool {
        Cones::is_free(self, dir)
    }
    fn best_free(&self, preferred: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        Cones::best_free(self, preferred)
    }
}

/// Computes the free directions of an object in a world.
pub trait DirectionSource {
    /// The free directions of `object` among the other bodies, leaving out `ignore` (the
    /// objects the motion is meant to touch, e.g. the support a push slides on).
    fn free_directions(
        &self,
        world: &World,
        object: ObjectIndex,
        ignore: &[ObjectIndex],
    ) -> Result<Box<dyn FreeDirections>, PlanError>;
}

/// A stand-in for the point-cloud reasoner on exact shapes: every body within `radius` of the
/// object blocks the cone of `half_angle_deg` around the direction of closest approach (the
/// contact normal when they touch). It answers what §2.3 answers for clean, convex shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactCones {
    /// Neighbours farther than this block nothing (default 0.02 m).
    pub radius: f64,
    /// Half-angle of each blocked cone (default 80°, as the reasoner).
    pub half_angle_deg: f64,
}

impl Default for ContactCones {
    fn default() -> Self {
        ContactCones {
            radius: 0.02,
            half_angle_deg: 80.0,
        }
    }
}

impl ContactCones {
    /// The blocked cones of an object, leaving out `ignore`.
    pub fn cones(
        &self,
        world: &World,
        object: ObjectIndex,
        ignore: &[ObjectIndex],
    ) -> Result<Cones, PlanError> {
        let main = world.require(object, "main")?;
        let mut axes = Vec::new();
        for other in world
            .objects()
            .filter(|o| *o != object && !ignore.contains(o))
        {
            let Some(body) = world.body(other) else {
                continue;
            };
            let contact = query::contact(
                &main.pose.cast::<f32>(),
                main.shape.as_ref(),
                &body.pose.cast::<f32>(),
                body.shape.as_ref(),
                self.radius as f32,
            )
            .map_err(|_| PlanError::Unsupported {
                a: world.id(object).to_string(),
                b: world.id(other).to_string(),
            })?;
            if let Some(c) = contact {
                axes.push(Unit::new_normalize(c.normal1.into_inner().cast::<f64>()));
            }
        }
        Ok(Cones {
            axes,
            half_angle_deg: self.half_angle_deg,
        })
    }
}

impl DirectionSource for ContactCones {
    fn free_directions(
        &self,
        world: &World,
        object: ObjectIndex,
        ignore: &[ObjectIndex],
    ) -> Result<Box<dyn FreeDirections>, PlanError> {
        Ok(Box::new(self.cones(world, object, ignore)?))
    }
}

/// The paper's reasoner (§2.3, [`secc_geometry::reason`]) on the scene's surface cloud
/// ([`Scene::sample_cloud`]: one point per `spacing` × `spacing` cell of every shape), split by
/// object. The cloud is sampled from the scene's poses, which is where the planner asks, and
/// for each object asked about only as far around it as the reasoner looks
/// ([`Scene::sample_cloud_near`]): a cup on a 23 m table costs the cup and a patch of table.
#[derive(Clone, Debug)]
pub struct CloudReasoner {
    /// The reasoner's configuration.
    pub config: ReasonerConfig,
    scene: Scene,
    spacing: f64,
    seed: u64,
}

impl CloudReasoner {
    /// Samples the scene's surfaces (`spacing` metres apart, drawn from `seed`) when asked.
    pub fn from_scene(
        scene: &Scene,
        spacing: f64,
        seed: u64,
        config: ReasonerConfig,
    ) -> Result<CloudReasoner, PlanError> {
        crate::scene::check_spacing(scene, spacing)?;
        config.validate()?;
        Ok(CloudReasoner {
            config,
            scene: scene.clone(),
            spacing,
            seed,
        })
    }

    /// The points of every object as the reasoner about `object` needs them, by object index:
    /// `object` whole, the others within the reasoner's radius of it (and two voxels more, so
    /// that every voxel the reasoner keeps is whole).
    pub fn segments_near(&self, object: ObjectIndex) -> Result<Vec<Vec<Point3<f64>>>, PlanError> {
        let margin = self.config.radius + 2.0 * self.config.voxel;
        let cloud = self
            .scene
            .sample_cloud_near(object, margin, self.spacing, self.seed)?;
        let mut segments = vec![Vec::new(); self.scene.len()];
        // Labels are object index + 1 (0 is "unsegmented").
        for (label, points) in cloud.segments() {
            if let Some(slot) = (label as usize)
                .checked_sub(1)
                .and_then(|i| segments.get_mut(i))
            {
                *slot = points;
            }
        }
        Ok(segments)
    }
}

impl DirectionSource for CloudReasoner {
    fn free_directions(
        &self,
        _world: &World,
        object: ObjectIndex,
        ignore: &[ObjectIndex],
    ) -> Result<Box<dyn FreeDirections>, PlanError> {
        let segments = self.segments_near(object)?;
        let main = segments.get(object.get()).map_or(&[][..], Vec::as_slice);
        let others: Vec<&[Point3<f64>]> = segments
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != object.get() && !ignore.contains(&ObjectIndex(i as u32)))
            .map(|(_, s)| s.as_slice())
            .collect();
        let reasoning = secc_geometry::reason(main, &others, &self.config)?;
        Ok(Box::new(reasoning))
    }
}

fn horizontal(k: usize, n: usize) -> Vector3<f64> {
    let a = std::f64::consts::TAU * k as f64 / n as f64;
    // Rounded so that the axis directions are exact (cos 90° is not 0 in floating point).
    let r = |v: f64| (v * 1e12).round() / 1e12;
    Vector3::new(r(a.cos()), r(a.sin()), 0.0)
}

/// The 16 horizontal directions, 22.5° apart, starting at +x, counter-clockwise.
pub fn compass() -> Vec<Unit<Vector3<f64>>> {
    (0..16)
        .map(|k| Unit::new_normalize(horizontal(k, 16)))
        .collect()
}

/// How open the neighbourhood of a direction is: the share of 24 directions around it (12 at
/// 30°, 12 at 60°) that are free.
pub fn openness(free: &dyn FreeDirections, d: &Unit<Vector3<f64>>) -> usize {
    let helper = if d.z.abs() < 0.9 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let u = d.cross(&helper).normalize();
    let v = d.cross(&u);
    let mut count = 0;
    for tilt in [30f64, 60f64] {
        let (s, c) = tilt.to_radians().sin_cos();
        for k in 0..12 {
            let (sa, ca) = (std::f64::consts::TAU * k as f64 / 12.0).sin_cos();
            let dir = d.into_inner() * c + (u * ca + v * sa) * s;
            count += usize::from(free.is_free(&dir));
        }
    }
    count
}

/// The directions to approach an object from (pointing from the object towards the hand): from
/// above when that is free (else the free direction closest to it), then, for each of 16
/// horizontal and 16 45°-elevated directions, that direction if free, else the free direction
/// closest to it; duplicates (within 1°) dropped, the most open first (ties in listing order).
pub fn approach_candidates(free: &dyn FreeDirections) -> Vec<Unit<Vector3<f64>>> {
    let up = Vector3::z_axis();
    let nearest = |d: &Unit<Vector3<f64>>| {
        if free.is_free(d) {
            Some(*d)
        } else {
            free.best_free(d)
        }
    };
    let mut fixed = Vec::new();
    for h in compass() {
        fixed.push(h);
        fixed.push(Unit::new_normalize(h.into_inner() + Vector3::z()));
    }
    let mut seen: Vec<Unit<Vector3<f64>>> = Vec::new();
    let first = nearest(&up);
    seen.extend(first);
    let mut rest: Vec<(usize, usize, Unit<Vector3<f64>>)> = Vec::new();
    for (i, d) in fixed.iter().enumerate() {
        let Some(d) = nearest(d) else { continue };
        if seen.iter().any(|s| s.dot(&d) > 1f64.to_radians().cos()) {
            continue;
        }
        seen.push(d);
        rest.push((openness(free, &d), i, d));
    }
    rest.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    first
        .into_iter()
        .chain(rest.into_iter().map(|(_, _, d)| d))
        .collect()
}

/// The horizontal directions to push an object along: the 16 of the compass that are free,
/// closest to `preferred` first when given, else the most open first (ties in compass order);
/// then the ones the reasoner calls blocked, most open first. The swept collision check decides
/// each candidate: the reasoner's cones are conservative (noise tilts them a few degrees), and
/// beside a neighbour the only pushes an 8 cm hand fits are along the neighbour's face, exactly
/// on a cone's edge.
pub fn push_candidates(
    free: &dyn FreeDirections,
    preferred: Option<&Unit<Vector3<f64>>>,
) -> Vec<Unit<Vector3<f64>>> {
    let mut dirs: Vec<(f64, usize, Unit<Vector3<f64>>)> = compass()
        .into_iter()
        .enumerate()
        .filter(|(_, d)| free.is_free(d))
        .map(|(i, d)| {
            let key = match preferred {
                Some(p) => -p.dot(&d),
                None => -(openness(free, &d) as f64),
            };
            (key, i, d)
        })
        .collect();
    if let Some(p) = preferred {
        // The exact preferred direction first, when it is free.
        if free.is_free(p) {
            dirs.retain(|(_, _, d)| d.dot(p) < 1.0 - 1e-9);
            dirs.push((-2.0, 0, *p));
        }
    }
    dirs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut blocked: Vec<(usize, usize, Unit<Vector3<f64>>)> = compass()
        .into_iter()
        .enumerate()
        .filter(|(_, d)| !free.is_free(d))
        .map(|(i, d)| (openness(free, &d), i, d))
        .collect();
    blocked.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    dirs.into_iter()
        .map(|(_, _, d)| d)
        .chain(blocked.into_iter().map(|(_, _, d)| d))
        .collect()
}

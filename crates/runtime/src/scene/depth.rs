//! A synthetic depth camera: what a Kinect-like sensor at a given pose sees of a shaped scene,
//! one ray per pixel, the nearest surface only (so hidden faces and the table behind and under
//! an object are missing, as in a real single view), NaN where a ray hits nothing, noise along
//! the ray. The cloud is in the camera's frame (+z depth, +x right, +y down), like PCL's.

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d::query::Ray;

use super::{Scene, SceneError, SceneErrorKind};
use crate::cloud::LabelledCloud;
use secc_geometry::rng::SplitMix64;
use secc_model::loc::Loc;

/// A pinhole depth camera.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthCamera {
    /// The camera's pose in the scene: its +z is the optical axis, +y points down the image.
    pub pose: Isometry3<f64>,
    /// Image width and height, pixels.
    pub size: (usize, usize),
    /// Focal length, pixels (a Kinect's 525 at 640 × 480).
    pub focal: f64,
    /// Standard deviation of the depth noise, metres (along the ray).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Rays longer than this hit nothing (metres).
    pub range: f64,
}

impl DepthCamera {
    /// A camera at `eye` looking at `target`, the image's "up" towards `up` (a Kinect's 640 ×
    /// 480 at focal 525, no noise, 4 m range).
    pub fn looking_at(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>) -> Self {
        let forward = (target - eye).normalize();
        // Image +y points down; +x = +y × +z (right-handed).
        let right = forward.cross(&up).normalize();
        let down = forward.cross(&right);
        let rotation = nalgebra::Rotation3::from_basis_unchecked(&[right, down, forward]);
        Self {
            pose: Isometry3::from_parts(
                nalgebra::Translation3::from(eye.coords),
                nalgebra::UnitQuaternion::from_rotation_matrix(&rotation),
            ),
            size: (640, 480),
            focal: 525.0,
            noise: 0.0,
            seed: 0,
            range: 4.0,
        }
    }
}

/// The organized cloud the camera sees: `width × height` points in row order, labelled object
/// index + 1, NaN where a ray hits nothing (counted in `skipped_non_finite` and left out, as the
/// readers do).
pub(super) fn render_depth(
    scene: &Scene,
    camera: &DepthCamera,
) -> Result<LabelledCloud, SceneError> {
    let (width, height) = camera.size;
    if width == 0 || height == 0 || width.saturating_mul(height) > 10_000_000 {
        return Err(SceneError::new(
            SceneErrorKind::BadCloudOption {
                option: "size",
                value: format!("{width} × {height}"),
                expected: "an image of 1 to 10 million pixels",
            },
            Loc::file(scene.file()),
        ));
    }
    let valid = |x: f64| x.is_finite() && x > 0.0;
    let noise_ok = camera.noise.is_finite() && camera.noise >= 0.0;
    if !(valid(camera.focal) && valid(camera.range) && noise_ok) {
        return Err(SceneError::new(
            SceneErrorKind::BadCloudOption {
                option: "camera",
                value: format!(
                    "focal {}, range {}, noise {}",
                    camera.focal, camera.range, camera.noise
                ),
                expected: "a focal length and range > 0 and a noise >= 0",
            },
            Loc::file(scene.file()),
        ));
    }
    let bodies: Vec<(u32, parry3d::shape::SharedShape, nalgebra::Isometry3<f32>)> = scene
        .indices()
        .filter_map(|o| {
            let (shape, pose) = scene.geometry(o)?;
            Some((o.0 + 1, shape.to_parry(), pose.cast::<f32>()))
        })
        .collect();
    let mut rng = SplitMix64::new(camera.seed);
    let mut cloud = LabelledCloud {
        labelled: true,
        // The cloud is in the camera's frame, so the sensor is at its origin.
        viewpoint: Some(Point3::origin()),
        image_size: Some((width, height)),
        ..LabelledCloud::default()
    };
    let origin = camera.pose.translation.vector;
    let (cx, cy) = (width as f64 / 2.0, height as f64 / 2.0);
    for row in 0..height {
        for column in 0..width {
            let local = Vector3::new(
                (column as f64 + 0.5 - cx) / camera.focal,
                (row as f64 + 0.5 - cy) / camera.focal,
                1.0,
            );
            let direction = Unit::new_normalize(camera.pose.rotation * local);
            let ray = Ray::new(
                Point3::from(origin).cast::<f32>(),
                direction.into_inner().cast::<f32>(),
            );
            let hit = bodies
                .iter()
                .filter_map(|(label, shape, pose)| {
                    let toi = shape.cast_ray(pose, &ray, camera.range as f32, true)?;
                    Some((toi, *label))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let noise = camera.noise * rng.next_gaussian();
            let Some((toi, label)) = hit else {
                cloud.skipped_non_finite += 1;
                continue;
            };
            // Depth noise scales the whole ray, as a stereo or structured-light sensor's does.
            // The ray's length `toi` over |local| is the depth along the optical axis (local.z = 1).
            let depth = f64::from(toi) / local.norm() + noise;
            cloud.points.push(Point3::from(local * depth));
            cloud.labels.push(label);
        }
    }
    Ok(cloud)
}

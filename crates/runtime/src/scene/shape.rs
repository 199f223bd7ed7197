//! Object geometry: a shape in the object's own frame, placed in the scene by its pose.
//!
//! Sizes and positions are in metres, in the scene's frame (up along `Scene::up`, default +z). Shapes are stored in `f64`;
//! [`Shape::to_parry`] converts them for parry3d, which this crate builds in `f32` (sub-micrometre
//! rounding at table scale, far below the millimetre tolerances contacts use).

use std::f32::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::shape::SharedShape;

/// The shape of an object, in the object's local frame (centred on its origin).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box: half its edge lengths along the local x, y and z axes.
    Box {
        /// Half the edge lengths (all > 0).
        half_extents: Vector3<f64>,
    },
    /// A ball centred on the origin.
    Sphere {
        /// Its radius (> 0).
        radius: f64,
    },
    /// A solid cylinder centred on the origin, its axis along the object's local z (up).
    Cylinder {
        /// Its radius (> 0).
        radius: f64,
        /// Half its height, along local z (> 0).
        half_height: f64,
    },
    /// The convex hull of points given in the local frame (at least 4, not all coplanar).
    ConvexHull {
        /// The points.
        points: Vec<Point3<f64>>,
    },
}

impl Shape {
    /// The parry3d shape, in the object's local frame.
    ///
    /// parry's cylinders stand on its y axis; ours on z, so a cylinder becomes a one-part compound
    /// rotated by 90° about x. A hull parry cannot build (fewer than 4 non-coplanar points, which
    /// scene files reject) falls back to the box bounding its points.
    pub fn to_parry(&self) -> SharedShape {
        let (offset, shape) = self.parry_part();
        match offset {
            Some(offset) => SharedShape::compound(vec![(offset, shape)]),
            None => shape,
        }
    }

    /// The primitive parry shape and the local transform it needs (cylinders only), so that
    /// contact queries can fold the transform into the pose and stay on parry's fast paths.
    pub(crate) fn parry_part(&self) -> (Option<Isometry3<f32>>, SharedShape) {
        match self {
            Shape::Box { half_extents } => (
                None,
                SharedShape::cuboid(
                    half_extents.x as f32,
                    half_extents.y as f32,
                    half_extents.z as f32,
                ),
            ),
            Shape::Sphere { radius } => (None, SharedShape::ball(*radius as f32)),
            Shape::Cylinder {
                radius,
                half_height,
            } => (
                Some(cylinder_offset()),
                SharedShape::cylinder(*half_height as f32, *radius as f32),
            ),
            Shape::ConvexHull { points } => {
                let points: Vec<Point3<f32>> = points.iter().map(|p| p.cast::<f32>()).collect();
                match SharedShape::convex_hull(&points) {
                    Some(hull) => (None, hull),
                    None => {
                        let aabb = self.local_aabb();
                        let centre = aabb.center();
                        (
                            Some(Isometry3::translation(centre.x, centre.y, centre.z)),
                            SharedShape::cuboid(
                                aabb.half_extents().x,
                                aabb.half_extents().y,
                                aabb.half_extents().z,
                            ),
                        )
                    }
                }
            }
        }
    }

    /// The axis-aligned bounding box in the object's local frame.
    pub fn local_aabb(&self) -> Aabb {
        let (mins, maxs) = match self {
            Shape::Box { half_extents } => (-*half_extents, *half_extents),
            Shape::Sphere { radius } => (Vector3::repeat(-*radius), Vector3::repeat(*radius)),
            Shape::Cylinder {
                radius,
                half_height,
            } => (
                Vector3::new(-radius, -radius, -half_height),
                Vector3::new(*radius, *radius, *half_height),
            ),
            Shape::ConvexHull { points } => points.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
            ),
        };
        Aabb::new(
            Point3::from(mins.cast::<f32>()),
            Point3::from(maxs.cast::<f32>()),
        )
    }

    /// The lowest and highest height of the shape placed at `pose`, measured along the unit
    /// vector `up` (exact for every kind).
    pub(crate) fn height_range(&self, pose: &Isometry3<f64>, up: &Vector3<f64>) -> (f64, f64) {
        let centre = pose.translation.vector.dot(up);
        // Extent of the shape along the local direction that maps to world up.
        let local_up = pose.rotation.inverse_transform_vector(up);
        match self {
            Shape::Box { half_extents } => {
                let e = half_extents.component_mul(&local_up.abs()).sum();
                (centre - e, centre + e)
            }
            Shape::Sphere { radius } => (centre - radius, centre + radius),
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                // Axis part plus the disc's rim part.
                let axial = local_up.z.abs() * half_height;
                let radial = (1.0 - local_up.z * local_up.z).max(0.0).sqrt() * radius;
                (centre - axial - radial, centre + axial + radial)
            }
            Shape::ConvexHull { points } => {
                points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let h = (pose * p).coords.dot(up);
                        (lo.min(h), hi.max(h))
                    })
            }
        }
    }
}

/// parry's cylinder axis (y) turned onto ours (z).
fn cylinder_offset() -> Isometry3<f32> {
    Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    )
}

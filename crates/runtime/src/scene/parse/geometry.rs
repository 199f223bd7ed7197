//! The geometry fields of a scene file: `shape`, `pose` and the top-level `tolerance` and
//! `up`.

use jsonc_parser::ast::Value;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

use super::span;
use super::{Ctx, JsonPath};
use crate::scene::{SceneError, SceneErrorKind, Shape};

const SHAPE_KINDS: [&str; 4] = ["box", "sphere", "cylinder", "hull"];
const CYLINDER_FIELDS: [&str; 2] = ["radius", "half_height"];
const POSE_FIELDS: [&str; 2] = ["position", "orientation"];
/// How far a quaternion's norm may be from 1 before it is a mistake rather than rounding.
const QUATERNION_SLACK: f64 = 1e-3;
/// Sizes and coordinates stay within table-top sense, so that parry's f32 arithmetic neither
/// overflows nor underflows into degenerate shapes.
const MAX_LENGTH: f64 = 1000.0;
const MIN_LENGTH: f64 = 1e-6;
const LENGTH: &str = "a length in metres from 1e-6 to 1000";
const COORDINATE: &str = "a coordinate in metres from -1000 to 1000";

impl<'t> Ctx<'t> {
    /// A finite number.
    fn number(&self, value: &Value<'t>, path: JsonPath) -> Result<f64, SceneError> {
        let Value::NumberLit(n) = value else {
            return Err(self.wrong_type(value, path, "a number"));
        };
        match n.value.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(self.bad_number(value, n.value, path, "a finite number")),
        }
    }

    /// A size: [`MIN_LENGTH`] to [`MAX_LENGTH`].
    fn length(&self, value: &Value<'t>, path: JsonPath) -> Result<f64, SceneError> {
        self.within(value, path, MIN_LENGTH..=MAX_LENGTH, LENGTH)
    }

    /// A coordinate: within [`MAX_LENGTH`] of the origin.
    fn coordinate(&self, value: &Value<'t>, path: JsonPath) -> Result<f64, SceneError> {
        self.within(value, path, -MAX_LENGTH..=MAX_LENGTH, COORDINATE)
    }

    fn within(
        &self,
        value: &Value<'t>,
        path: JsonPath,
        range: std::ops::RangeInclusive<f64>,
        expected: &'static str,
    ) -> Result<f64, SceneError> {
        let x = self.number(value, path)?;
        if range.contains(&x) {
            return Ok(x);
        }
        let text = match value {
            Value::NumberLit(n) => n.value,
            _ => "",
        };
        Err(self.bad_number(value, text, path, expected))
    }

    fn bad_number(
        &self,
        value: &Value<'t>,
        text: &str,
        path: JsonPath,
        expected: &'static str,
    ) -> SceneError {
        self.at(
            span(value),
            path,
            SceneErrorKind::BadNumber {
                value: text.to_string(),
                expected,
            },
        )
    }

    /// An array of exactly `N` finite numbers.
    fn numbers<const N: usize>(
        &self,
        value: &Value<'t>,
        path: JsonPath,
        expected: &'static str,
    ) -> Result<[f64; N], SceneError> {
        self.array_of(value, path, expected, Self::number)
    }

    /// An array of exactly `N` numbers, each read by `item`.
    fn array_of<const N: usize>(
        &self,
        value: &Value<'t>,
        path: JsonPath,
        expected: &'static str,
        item: fn(&Self, &Value<'t>, JsonPath) -> Result<f64, SceneError>,
    ) -> Result<[f64; N], SceneError> {
        let items = self.array(value, path, expected)?;
        if items.len() != N {
            return Err(self.at(
                span(value),
                path,
                SceneErrorKind::WrongLength {
                    expected,
                    len: items.len(),
                },
            ));
        }
        let mut out = [0.0; N];
        for (i, value) in items.iter().enumerate() {
            out[i] = item(self, value, JsonPath::Index(&path, i))?;
        }
        Ok(out)
    }

    /// The top-level `tolerance`: a length.
    pub(super) fn tolerance(&self, value: &Value<'t>, path: JsonPath) -> Result<f64, SceneError> {
        self.length(value, path)
    }

    /// The top-level `up`: three finite numbers, not all zero, normalised (any length).
    pub(super) fn up(&self, value: &Value<'t>, path: JsonPath) -> Result<Vector3<f64>, SceneError> {
        let [x, y, z] = self.numbers::<3>(value, path, "3 numbers [x, y, z]")?;
        let v = Vector3::new(x, y, z);
        // Scaled by the largest component first, so that neither 1e300 overflows nor 1e-300
        // underflows on the way to unit length.
        let scale = v.amax();
        if scale == 0.0 {
            return Err(self.at(span(value), path, SceneErrorKind::ZeroDirection));
        }
        Ok((v / scale).normalize())
    }

    /// An object's `shape`: `{"box": [hx, hy, hz]}`, `{"sphere": r}`,
    /// `{"cylinder": {"radius": r, "half_height": h}}` or `{"hull": [[x, y, z], ...]}`.
    pub(super) fn shape(&self, value: &Value<'t>, path: JsonPath) -> Result<Shape, SceneError> {
        let obj = self.object(value, path)?;
        let kinds = self.fields(obj, path, SHAPE_KINDS)?;
        let count = kinds.iter().flatten().count();
        if count != 1 {
            return Err(self.at(span(obj), path, SceneErrorKind::ShapeKindCount { count }));
        }
        let [cuboid, sphere, cylinder, hull] = kinds;
        if let Some(v) = cuboid {
            let p = JsonPath::Field(&path, "box");
            let [hx, hy, hz] =
                self.array_of::<3>(v, p, "3 half extents [hx, hy, hz]", Self::length)?;
            return Ok(Shape::Box {
                half_extents: Vector3::new(hx, hy, hz),
            });
        }
        if let Some(v) = sphere {
            let radius = self.length(v, JsonPath::Field(&path, "sphere"))?;
            return Ok(Shape::Sphere { radius });
        }
        if let Some(v) = cylinder {
            let p = JsonPath::Field(&path, "cylinder");
            let obj = self.object(v, p)?;
            let [radius, half_height] = self.fields(obj, p, CYLINDER_FIELDS)?;
            let radius = self.required(radius, obj, p, "radius")?;
            let radius = self.length(radius, JsonPath::Field(&p, "radius"))?;
            let half_height = self.required(half_height, obj, p, "half_height")?;
            let half_height = self.length(half_height, JsonPath::Field(&p, "half_height"))?;
            return Ok(Shape::Cylinder {
                radius,
                half_height,
            });
        }
        let v = hull.unwrap_or(value);
        let p = JsonPath::Field(&path, "hull");
        let items = self.array(v, p, "an array of points [x, y, z]")?;
        let points = items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                self.array_of::<3>(
                    item,
                    JsonPath::Index(&p, i),
                    "a point [x, y, z]",
                    Self::coordinate,
                )
                .map(|[x, y, z]| Point3::new(x, y, z))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(reason) = hull_degeneracy(&points) {
            return Err(self.at(span(v), p, SceneErrorKind::DegenerateHull { reason }));
        }
        Ok(Shape::ConvexHull { points })
    }

    /// An object's `pose`: `{"position": [x, y, z], "orientation": [w, x, y, z]}`, the
    /// orientation optional (identity), a unit quaternion within [`QUATERNION_SLACK`],
    /// normalised.
    pub(super) fn pose(
        &self,
        value: &Value<'t>,
        path: JsonPath,
    ) -> Result<Isometry3<f64>, SceneError> {
        let obj = self.object(value, path)?;
        let [position, orientation] = self.fields(obj, path, POSE_FIELDS)?;
        let position = self.required(position, obj, path, "position")?;
        let [x, y, z] = self.array_of::<3>(
            position,
            JsonPath::Field(&path, "position"),
            "3 numbers [x, y, z]",
            Self::coordinate,
        )?;
        let rotation = match orientation {
            None => UnitQuaternion::identity(),
            Some(v) => {
                let p = JsonPath::Field(&path, "orientation");
                let [w, i, j, k] = self.numbers::<4>(v, p, "a unit quaternion [w, x, y, z]")?;
                let q = Quaternion::new(w, i, j, k);
                let norm = q.norm();
                if (norm - 1.0).abs() > QUATERNION_SLACK {
                    return Err(self.at(
                        span(v),
                        p,
                        SceneErrorKind::BadQuaternion {
                            norm: format!("{norm:.4}"),
                        },
                    ));
                }
                UnitQuaternion::from_quaternion(q)
            }
        };
        Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
    }
}

/// Why points do not span a volume, if they do not: fewer than 4, or all on one point, line or
/// plane (to a millionth of their extent).
pub(crate) fn hull_degeneracy(points: &[Point3<f64>]) -> Option<String> {
    if points.len() < 4 {
        return Some(format!("{} points, a hull needs at least 4", points.len()));
    }
    let p0 = points[0];
    let far = |key: &dyn Fn(&Point3<f64>) -> f64| {
        points
            .iter()
            .map(|p| (key(p), *p))
            .fold(
                (f64::NEG_INFINITY, p0),
                |a, b| if b.0 > a.0 { b } else { a },
            )
    };
    let (extent, p1) = far(&|p| (p - p0).norm());
    let eps = extent * 1e-6;
    if extent <= 1e-12 {
        return Some("all points coincide".into());
    }
    let axis = (p1 - p0) / extent;
    let (off_line, p2) = far(&|p| {
        let d = p - p0;
        (d - axis * d.dot(&axis)).norm()
    });
    if off_line <= eps {
        return Some("all points lie on one line".into());
    }
    let normal = axis.cross(&(p2 - p0)).normalize();
    let (off_plane, _) = far(&|p| (p - p0).dot(&normal).abs());
    if off_plane <= eps {
        return Some("all points lie in one plane".into());
    }
    None
}

//! Scene files with shapes: geometry for every object or none, the given `on` and `touches`
//! checked against the shapes, the rest derived (rules in [`contacts`]).

use std::collections::BTreeSet;

use jsonc_parser::ast::Value;

use super::{Ctx, Declared, JsonPath, Listed, span};
use crate::scene::contacts::{self, Overlap, Placed, Touching};
use crate::scene::{ObjectIndex, SceneError, SceneErrorKind};

/// What the shape checks need to know about the document.
pub(super) struct Shapes<'d, 'v, 't> {
    pub declared: &'d [Declared<'v>],
    pub objects: JsonPath<'d>,
    /// The `touches` value and its path, when the file has one.
    pub touches: Option<(&'d Value<'t>, JsonPath<'d>)>,
    pub tolerance: f64,
    /// The scene's up direction, unit length.
    pub up: nalgebra::Vector3<f64>,
}

impl<'t> Ctx<'t> {
    /// Whether the scene gives geometry: every object a shape and a pose, or none any.
    pub(super) fn has_geometry(
        &self,
        declared: &[Declared<'_>],
        path: JsonPath,
    ) -> Result<bool, SceneError> {
        let first = declared
            .iter()
            .position(|d| d.object.shape.is_some() || d.object.pose.is_some());
        let Some(first) = first else {
            return Ok(false);
        };
        for (i, d) in declared.iter().enumerate() {
            let (field, why) = match (&d.object.shape, &d.object.pose) {
                (Some(_), Some(_)) => continue,
                (Some(_), None) => ("pose", format!("`{}` has a `shape`", d.object.id)),
                (None, Some(_)) => ("shape", format!("`{}` has a `pose`", d.object.id)),
                (None, None) => (
                    "shape",
                    format!(
                        "`{}` has geometry, and a scene gives it for every object or none",
                        declared[first].object.id
                    ),
                ),
            };
            let object_path = JsonPath::Index(&path, i);
            return Err(self.at(
                d.span.clone(),
                object_path,
                SceneErrorKind::MissingGeometry { field, why },
            ));
        }
        Ok(true)
    }

    /// Checks the given `on` and `touches` against the shapes and derives the rest (rules in
    /// [`contacts`]); returns the side contacts and completes `supports`.
    pub(super) fn with_shapes(
        &self,
        shapes: &Shapes<'_, '_, 't>,
        supports: &mut [Option<ObjectIndex>],
        listed: Option<&[Listed]>,
    ) -> Result<Vec<(ObjectIndex, ObjectIndex)>, SceneError> {
        let declared = shapes.declared;
        let placed: Vec<Placed> = declared
            .iter()
            .filter_map(|d| {
                Some(Placed::new(
                    d.object.shape.as_ref()?,
                    d.object.pose.as_ref()?,
                    &shapes.up,
                ))
            })
            .collect();
        let tolerance = shapes.tolerance;
        let touching = Touching::find(&placed, tolerance, shapes.up)
            .map_err(|Overlap(a, b, depth)| self.overlap(shapes, a, b, depth))?;
        let id = |i: usize| declared[i].object.id.as_str();
        for (i, d) in declared.iter().enumerate() {
            let (Some(s), Some((_, on_span))) = (supports[i], &d.on) else {
                continue;
            };
            let s = s.get();
            let problem = match touching.between(s, i) {
                None => Some(format!(
                    "`{}` is `on` `{}`, but their shapes are {:.3} m apart",
                    id(i),
                    id(s),
                    contacts::distance(&placed[i], &placed[s])
                )),
                Some(t) => touching
                    .not_a_support(&placed[s], &placed[i], &t)
                    .map(|why| format!("`{}` is `on` `{}`, but {why}", id(i), id(s))),
            };
            if let Some(message) = problem {
                let object_path = JsonPath::Index(&shapes.objects, i);
                let help = format!(
                    "fix the poses (contacts are within {tolerance} m), or drop `on` to derive the support from the shapes"
                );
                return Err(self.contradiction(
                    on_span.clone(),
                    JsonPath::Field(&object_path, "on"),
                    message,
                    help,
                ));
            }
        }
        let listed_pairs: BTreeSet<(usize, usize)> = listed
            .unwrap_or_default()
            .iter()
            .map(|l| {
                let (a, b) = (l.pair.0.get(), l.pair.1.get());
                (a.min(b), a.max(b))
            })
            .collect();
        if let (Some(listed), Some((_, touches_path))) = (listed, shapes.touches) {
            for (k, l) in listed.iter().enumerate() {
                let (a, b) = (l.pair.0.get(), l.pair.1.get());
                if touching.between(a, b).is_none() {
                    let message = format!(
                        "`touches` pairs `{}` and `{}`, but their shapes are {:.3} m apart",
                        id(a),
                        id(b),
                        contacts::distance(&placed[a], &placed[b])
                    );
                    let help = format!(
                        "fix the poses (contacts are within {tolerance} m), or drop the pair"
                    );
                    return Err(self.contradiction(
                        l.span.clone(),
                        JsonPath::Index(&touches_path, k),
                        message,
                        help,
                    ));
                }
            }
        }
        // Derive the missing supports. A listed pair is a side contact by definition, never a
        // support.
        for (i, support) in supports.iter_mut().enumerate() {
            if support.is_none() {
                *support = touching
                    .support_of(&placed, i, &listed_pairs)
                    .map(|s| ObjectIndex(s as u32));
            }
        }
        let is_support = |a: usize, b: usize| {
            supports[a] == Some(ObjectIndex(b as u32)) || supports[b] == Some(ObjectIndex(a as u32))
        };
        let sides: Vec<(usize, usize)> = touching
            .pairs()
            .filter(|&(a, b)| !is_support(a, b))
            .collect();
        match (listed, shapes.touches) {
            (Some(listed), Some((value, touches_path))) => {
                if let Some(&(a, b)) = sides.iter().find(|pair| !listed_pairs.contains(pair)) {
                    let message = format!(
                        "the shapes of `{}` and `{}` touch ({:.3} m apart), but `touches` does not list them",
                        id(a),
                        id(b),
                        touching.between(a, b).map_or(0.0, |t| t.distance.max(0.0))
                    );
                    let help = format!(
                        "add `[\"{}\", \"{}\"]` to `touches`, or drop `touches` to derive every contact",
                        id(a),
                        id(b)
                    );
                    return Err(self.contradiction(span(value), touches_path, message, help));
                }
                Ok(listed.iter().map(|l| l.pair).collect())
            }
            _ => Ok(sides
                .into_iter()
                .map(|(a, b)| (ObjectIndex(a as u32), ObjectIndex(b as u32)))
                .collect()),
        }
    }

    fn overlap(&self, shapes: &Shapes<'_, '_, 't>, a: usize, b: usize, depth: f64) -> SceneError {
        let d = &shapes.declared[b];
        let object_path = JsonPath::Index(&shapes.objects, b);
        self.at(
            d.pose_span.clone(),
            JsonPath::Field(&object_path, "pose"),
            SceneErrorKind::ShapesOverlap {
                a: shapes.declared[a].object.id.clone(),
                b: d.object.id.clone(),
                depth,
            },
        )
    }

    fn contradiction(
        &self,
        span: std::ops::Range<usize>,
        path: JsonPath,
        message: String,
        help: String,
    ) -> SceneError {
        self.at(
            span,
            path,
            SceneErrorKind::ContradictsShapes { message, help },
        )
    }
}

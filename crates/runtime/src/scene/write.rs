//! The scene as a scene file (`docs/scenes.md`), so that what a cloud became can be saved,
//! edited and read again with [`Scene::from_json_str`](super::Scene::from_json_str).
//!
//! Deterministic: fields in a fixed order (the document: `name`, `up`, `tolerance`, `objects`,
//! `touches`; an object: `id`, `name`, `on`, `attributes`, `shape`, `pose`), objects in scene
//! order, side contacts sorted by id, numbers rounded to 6 decimals (a micrometre) with trailing
//! zeros trimmed. Pretty-printed with a 2-space indent: the document, `objects` and `touches`
//! one item per line, any other value on one line when that line fits in [`WIDTH`] columns.
//!
//! Every support is written as `on` and every side contact in `touches` (`[]` when there are
//! none), so a scene with shapes that is read back checks its graph against its shapes instead
//! of deriving a possibly different one. Those checks need a `tolerance` at which the shapes
//! touch exactly where the graph says: the scene's own, unless its graph did not come from its
//! shapes (a cloud's hulls, whose contacts came from voxels; see [`tolerance`]).

use super::contacts::{Placed, pairs_within};
use super::{ObjectIndex, Scene, Shape};

/// Lines are kept within this many columns where a value allows it.
const WIDTH: usize = 100;

/// A JSON value, already formatted down to its scalars.
enum Json {
    /// A number or a string, as written.
    Scalar(String),
    /// An array; `lines`: one item per line even when it would fit on one.
    Array { items: Vec<Json>, lines: bool },
    /// An object, fields in the order given.
    Object(Vec<(&'static str, Json)>),
}

pub(super) fn to_scene_json(scene: &Scene) -> String {
    let up = scene.up();
    let objects = scene.indices().map(|o| object(scene, o)).collect();
    let mut sides: Vec<(&str, &str)> = Vec::new();
    for o in scene.indices() {
        for &n in scene.neighbours(o) {
            let side = scene.support_of(o) != Some(n) && scene.support_of(n) != Some(o);
            if side && scene.id(o) < scene.id(n) {
                sides.push((scene.id(o), scene.id(n)));
            }
        }
    }
    sides.sort_unstable();
    let touches = sides
        .into_iter()
        .map(|(a, b)| strings([a, b].into_iter()))
        .collect();
    let mut fields = vec![
        ("name", string(scene.name())),
        ("up", numbers(up.iter().copied())),
        ("tolerance", number(tolerance(scene))),
    ];
    if let Some(tools) = scene.tools() {
        fields.push(("tools", strings(tools.iter().map(|t| t.name.as_str()))));
    }
    fields.extend([
        (
            "objects",
            Json::Array {
                items: objects,
                lines: true,
            },
        ),
        (
            "touches",
            Json::Array {
                items: touches,
                lines: true,
            },
        ),
    ]);
    let document = Json::Object(fields);
    let mut out = String::new();
    write_expanded(&mut out, &document, 0);
    out.push('\n');
    out
}

/// The `tolerance` to write: one at which the scene's shapes touch exactly where its graph says
/// (the parser checks `on` and `touches` against them at that distance).
///
/// That is the scene's own tolerance for a symbolic scene and for a scene file with shapes,
/// whose graph was derived or checked at it. A cloud's graph came from voxel pairs within its
/// contact distance, and the convex hulls of its segments lie closer than their voxels: two
/// hulls can be within the contact distance with no voxel pair that close (a plate on a board on
/// a table, 14 mm above the table's hull). Then the tolerance is halfway between the contact
/// whose hulls are farthest apart (or overlap deepest) and the closest pair of hulls the graph
/// does not join. When there is no such gap (a non-touching pair closer than a touching one, a
/// hull that swallows a neighbour) the scene's tolerance is kept and reading the file back
/// reports the pair.
fn tolerance(scene: &Scene) -> f64 {
    let tolerance = scene.tolerance();
    if !scene.has_geometry() {
        return tolerance;
    }
    let up = scene.up().into_inner();
    let placed: Vec<Placed> = scene
        .indices()
        .filter_map(|o| scene.geometry(o))
        .map(|(shape, pose)| Placed::new(shape, pose, &up))
        .collect();
    let contacts = scene
        .indices()
        .map(|o| scene.neighbours(o).len())
        .sum::<usize>()
        / 2;
    let (mut found, mut farthest_contact, mut closest_other) = (0, 0.0_f64, f64::INFINITY);
    for ((a, b), distance) in pairs_within(&placed, tolerance) {
        if scene.touching(ObjectIndex(a as u32), ObjectIndex(b as u32)) {
            found += 1;
            farthest_contact = farthest_contact.max(distance.abs());
        } else {
            closest_other = closest_other.min(distance);
        }
    }
    if found < contacts || farthest_contact > tolerance || closest_other.is_infinite() {
        // A contact whose shapes are farther apart than the scene's tolerance or overlap deeper
        // (a smaller tolerance cannot help; a larger one would make other pairs touch), or the
        // shapes agree with the graph already.
        return tolerance;
    }
    let halfway: f64 = format_number((farthest_contact + closest_other) / 2.0)
        .parse()
        .unwrap_or(tolerance);
    if farthest_contact <= halfway && halfway < closest_other && halfway >= 1e-6 {
        halfway
    } else {
        tolerance
    }
}

fn object(scene: &Scene, o: ObjectIndex) -> Json {
    let object = scene.object(o);
    let mut fields = vec![("id", string(&object.id))];
    if let Some(name) = object.name.as_deref().filter(|&n| n != object.id) {
        fields.push(("name", string(name)));
    }
    if let Some(s) = scene.support_of(o) {
        fields.push(("on", string(scene.id(s))));
    }
    if let Some(list) = &object.attributes {
        fields.push(("attributes", strings(list.iter().map(|a| a.name.as_str()))));
    }
    if let Some((shape, pose)) = scene.geometry(o) {
        fields.push(("shape", self::shape(shape)));
        let mut pose_fields = vec![("position", numbers(pose.translation.vector.iter().copied()))];
        let q = pose.rotation.quaternion();
        let orientation = [q.w, q.i, q.j, q.k].map(format_number);
        // The identity is the default: a cloud's hulls are placed by their points alone.
        if orientation != ["1", "0", "0", "0"] {
            pose_fields.push(("orientation", scalars(orientation.into_iter())));
        }
        fields.push(("pose", Json::Object(pose_fields)));
    }
    Json::Object(fields)
}

fn shape(shape: &Shape) -> Json {
    let (kind, value) = match shape {
        Shape::Box { half_extents } => ("box", numbers(half_extents.iter().copied())),
        Shape::Sphere { radius } => ("sphere", number(*radius)),
        Shape::Cylinder {
            radius,
            half_height,
        } => (
            "cylinder",
            Json::Object(vec![
                ("radius", number(*radius)),
                ("half_height", number(*half_height)),
            ]),
        ),
        Shape::ConvexHull { points } => (
            "hull",
            Json::Array {
                items: points
                    .iter()
                    .map(|p| numbers(p.coords.iter().copied()))
                    .collect(),
                lines: false,
            },
        ),
    };
    Json::Object(vec![(kind, value)])
}

/// A number rounded to 6 decimals, trailing zeros and point trimmed, `-0` written `0`: stable
/// across platforms and readable (`1.5`, not `1.500000`).
fn format_number(x: f64) -> String {
    let text = format!("{x:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" => "0".to_string(),
        t => t.to_string(),
    }
}

fn number(x: f64) -> Json {
    Json::Scalar(format_number(x))
}

fn numbers(xs: impl Iterator<Item = f64>) -> Json {
    scalars(xs.map(format_number))
}

fn string(text: &str) -> Json {
    // serde_json escapes exactly what JSON requires; a `&str` always serialises.
    Json::Scalar(serde_json::to_string(text).unwrap_or_default())
}

fn strings<'a>(texts: impl Iterator<Item = &'a str>) -> Json {
    Json::Array {
        items: texts.map(string).collect(),
        lines: false,
    }
}

fn scalars(items: impl Iterator<Item = String>) -> Json {
    Json::Array {
        items: items.map(Json::Scalar).collect(),
        lines: false,
    }
}

/// `value` on one line.
fn inline(value: &Json) -> String {
    match value {
        Json::Scalar(text) => text.clone(),
        Json::Array { items, .. } => {
            let items: Vec<String> = items.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        Json::Object(fields) => {
            let fields: Vec<String> = fields
                .iter()
                .map(|(key, v)| format!("\"{key}\": {}", inline(v)))
                .collect();
            format!("{{{}}}", fields.join(", "))
        }
    }
}

/// Writes `value` where `column` characters of the line are already used: on one line when it
/// may and fits (with a comma after it), else one item per line indented by `indent`.
fn write(out: &mut String, value: &Json, indent: usize, column: usize) {
    let forced = matches!(value, Json::Array { items, lines: true } if !items.is_empty());
    if !forced {
        let line = inline(value);
        if column + line.chars().count() < WIDTH || matches!(value, Json::Scalar(_)) {
            out.push_str(&line);
            return;
        }
    }
    write_expanded(out, value, indent);
}

/// Writes a container one item per line, its items indented by `indent + 2`.
fn write_expanded(out: &mut String, value: &Json, indent: usize) {
    let (open, close, entries): (char, char, Vec<(Option<&str>, &Json)>) = match value {
        Json::Scalar(text) => {
            out.push_str(text);
            return;
        }
        Json::Array { items, .. } if items.is_empty() => {
            out.push_str("[]");
            return;
        }
        Json::Array { items, .. } => ('[', ']', items.iter().map(|v| (None, v)).collect()),
        Json::Object(fields) => (
            '{',
            '}',
            fields.iter().map(|(k, v)| (Some(*k), v)).collect(),
        ),
    };
    let inner = indent + 2;
    out.push(open);
    for (i, (key, item)) in entries.iter().enumerate() {
        out.push_str(if i == 0 { "\n" } else { ",\n" });
        out.push_str(&" ".repeat(inner));
        let mut column = inner;
        if let Some(key) = key {
            let prefix = format!("\"{key}\": ");
            column += prefix.chars().count();
            out.push_str(&prefix);
        }
        write(out, item, inner, column);
    }
    out.push('\n');
    out.push_str(&" ".repeat(indent));
    out.push(close);
}

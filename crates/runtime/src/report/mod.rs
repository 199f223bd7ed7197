//! `secc report`: one self-contained HTML page that shows a scene in 3D (three.js, inlined), the
//! touch graph, every verdict with its reason, the main's blocked cones and free directions, and
//! a planned TCP path with where the replay saw each SEC change.
//!
//! Everything the page shows is one JSON object built here ([`data`]); [`render_html`] puts it
//! into the page with the vendored scripts. The verdict table and the touch graph are also
//! written as plain HTML, so they read without JavaScript and a test can find them in the file.
//! Same input, same bytes: objects in scene order, coordinates rounded to 0.1 mm, no clock.

use crate::afford::{AffordReport, VerdictKind};
use crate::plan::{Plan, SecChange, Verification};
use crate::scene::{Scene, Shape};
use nalgebra::{Point3, Vector3};
use secc_geometry::Reasoning;
use serde_json::{Value, json};
use std::fmt::Write as _;

/// The version of the vendored three.js (`src/report/vendor/`), the last release that ships
/// one self-contained minified ES module (`build/three.module.min.js`).
pub const THREE_VERSION: &str = "0.170.0";

/// At most this many points of a cloud reach the page: enough to see every segment, small
/// enough to keep the file a few hundred kilobytes.
pub const MAX_DISPLAY_POINTS: usize = 20_000;

const THREE: &str = include_str!("vendor/three.module.min.js");
const ORBIT: &str = include_str!("vendor/OrbitControls.js");
const LICENSE: &str = include_str!("vendor/LICENSE");
const PAGE: &str = include_str!("page.html");
const APP: &str = include_str!("app.js");
const STYLE: &str = include_str!("page.css");

/// The main's free directions as the reasoner found them.
pub struct Directions<'a> {
    /// The reasoning on the main and its neighbours.
    pub reasoning: &'a Reasoning,
    /// The neighbours' ids, indexed as `reasoning`'s `others`.
    pub names: &'a [&'a str],
    /// The direction preferred by "best free" (the scene's up).
    pub up: Vector3<f64>,
}

/// A planned action and, when it was replayed, its verification.
pub struct Planned<'a> {
    /// The plan (poses in the scene's frame).
    pub plan: &'a Plan,
    /// The replay's verdict and every observed change with where it happened.
    pub verification: Option<(&'a Verification, &'a [SecChange])>,
}

/// Each object's id and points.
pub type ObjectPoints = [(String, Vec<Point3<f64>>)];

/// Pairs of object ids.
type Pairs<'s> = Vec<(&'s str, &'s str)>;

/// Everything a report shows.
pub struct ReportInput<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The verdicts for the main.
    pub report: &'a AffordReport<'a>,
    /// Each object's points, for a cloud (drawn instead of shapes); in any order.
    pub points: Option<&'a ObjectPoints>,
    /// The reasoner's result, when the scene has points or shapes to reason on.
    pub directions: Option<Directions<'a>>,
    /// The action asked for with `--action`, if any: its name.
    pub action: Option<&'a str>,
    /// Its plan, when it could be made.
    pub planned: Option<Planned<'a>>,
    /// Why there is no plan for the action asked for.
    pub note: Option<String>,
}

/// Rounds to 4 decimals (0.1 mm): short, stable numbers in the page.
fn round(x: f64) -> f64 {
    if x.is_finite() {
        secc_geometry::round4(x)
    } else {
        0.0
    }
}

fn triple(v: &Vector3<f64>) -> Value {
    json!([round(v.x), round(v.y), round(v.z)])
}

/// A colour for an object: the colour word in its id or name when it has one (`blue_plate`),
/// else one of a fixed palette by its place in the scene.
pub fn colour(id: &str, name: Option<&str>, index: usize) -> &'static str {
    const WORDS: [(&str, &str); 12] = [
        ("red", "#d64541"),
        ("green", "#3fa34d"),
        ("blue", "#3a6fd8"),
        ("yellow", "#e8c21a"),
        ("orange", "#f08a24"),
        ("purple", "#8e5cc4"),
        ("pink", "#e87aa8"),
        ("brown", "#8b5a2b"),
        ("white", "#d9d9d9"),
        ("black", "#333333"),
        ("grey", "#8c8c8c"),
        ("table", "#b9a58c"),
    ];
    const PALETTE: [&str; 8] = [
        "#c0392b", "#16a085", "#8e44ad", "#d35400", "#2c3e50", "#27ae60", "#2980b9", "#f39c12",
    ];
    let text = format!("{id} {}", name.unwrap_or("")).to_ascii_lowercase();
    WORDS
        .iter()
        .find(|(word, _)| text.contains(word))
        .map_or(PALETTE[index % PALETTE.len()], |(_, c)| c)
}

/// A shape as the page draws it: primitives by their parameters, hulls as triangles.
fn shape_json(shape: &Shape) -> Value {
    match shape {
        Shape::Box { half_extents } => json!({"kind": "box", "half": triple(half_extents)}),
        Shape::Sphere { radius } => json!({"kind": "sphere", "radius": round(*radius)}),
        Shape::Cylinder {
            radius,
            half_height,
        } => {
            json!({"kind": "cylinder", "radius": round(*radius), "half_height": round(*half_height)})
        }
        Shape::ConvexHull { points } => {
            let cast: Vec<Point3<f32>> = points.iter().map(|p| p.cast::<f32>()).collect();
            let (vertices, triangles) = parry3d::shape::ConvexPolyhedron::from_convex_hull(&cast)
                .map(|h| h.to_trimesh())
                .unwrap_or_default();
            let flat: Vec<f64> = vertices
                .iter()
                .flat_map(|v| [v.x, v.y, v.z])
                .map(|x| round(f64::from(x)))
                .collect();
            let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
            json!({"kind": "mesh", "vertices": flat, "triangles": indices})
        }
    }
}

/// Every `stride`-th point, so that all objects together stay under [`MAX_DISPLAY_POINTS`];
/// to the millimetre, which no screen shows finer and which keeps the numbers short.
fn display_points(points: &[Point3<f64>], stride: usize) -> Vec<f64> {
    let mm = |x: f64| {
        let r = (x * 1e3).round() / 1e3;
        if r == 0.0 || !r.is_finite() { 0.0 } else { r }
    };
    points
        .iter()
        .step_by(stride.max(1))
        .flat_map(|p| [mm(p.x), mm(p.y), mm(p.z)])
        .collect()
}

fn centroid(points: &[Point3<f64>]) -> Option<Vector3<f64>> {
    let n = points.len();
    (n > 0).then(|| points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n as f64)
}

fn objects_json(input: &ReportInput<'_>) -> Vec<Value> {
    let scene = input.scene;
    let total: usize = input
        .points
        .map_or(0, |p| p.iter().map(|(_, points)| points.len()).sum());
    let stride = total.div_ceil(MAX_DISPLAY_POINTS).max(1);
    scene
        .indices()
        .enumerate()
        .map(|(i, o)| {
            let object = scene.object(o);
            let points = input
                .points
                .and_then(|all| all.iter().find(|(id, _)| *id == object.id))
                .map(|(_, p)| p.as_slice());
            let mut value = json!({
                "id": object.id,
                "name": object.name.as_deref().unwrap_or(&object.id),
                "colour": colour(&object.id, object.name.as_deref(), i),
            });
            let centre = match (points, scene.geometry(o)) {
                (Some(points), _) => {
                    value["points"] = json!(display_points(points, stride));
                    centroid(points)
                }
                (None, Some((shape, pose))) => {
                    let q = pose.rotation.quaternion();
                    value["shape"] = shape_json(shape);
                    value["position"] = triple(&pose.translation.vector);
                    value["quaternion"] = json!([round(q.i), round(q.j), round(q.k), round(q.w)]);
                    Some(pose.translation.vector)
                }
                (None, None) => None,
            };
            value["centre"] = centre.map_or(Value::Null, |c| triple(&c));
            value
        })
        .collect()
}

/// Supports (object, what it rests on) and side contacts, sorted by id as `secc graph` does.
fn graph_pairs(scene: &Scene) -> (Pairs<'_>, Pairs<'_>) {
    let mut supports = Vec::new();
    let mut contacts = Vec::new();
    for o in scene.indices() {
        if let Some(s) = scene.support_of(o).filter(|s| !s.is_world()) {
            supports.push((scene.id(o), scene.id(s)));
        }
        for &n in scene.neighbours(o) {
            let side = scene.support_of(o) != Some(n) && scene.support_of(n) != Some(o);
            if side && !n.is_world() && scene.id(o) < scene.id(n) {
                contacts.push((scene.id(o), scene.id(n)));
            }
        }
    }
    supports.sort_unstable();
    contacts.sort_unstable();
    (supports, contacts)
}

fn verdicts_json(report: &AffordReport<'_>) -> Vec<Value> {
    report
        .verdicts
        .iter()
        .map(|v| {
            json!({
                "action": v.action().ident.as_ref(),
                "name": v.action().name.as_ref(),
                "verdict": v.kind().name(),
                "reason": v.reason(),
                "bound": v.bound_ids(),
            })
        })
        .collect()
}

fn directions_json(d: &Directions<'_>, main: &str) -> Value {
    d.reasoning.to_json(main, d.names, &d.up)
}

fn planned_json(p: &Planned<'_>) -> Value {
    let steps: Vec<Value> = p
        .plan
        .steps
        .iter()
        .map(|s| {
            let poses: Vec<Value> = s
                .poses()
                .iter()
                .map(|q| json!([round(q.pos[0]), round(q.pos[1]), round(q.pos[2])]))
                .collect();
            json!({"primitive": s.describe(), "poses": poses})
        })
        .collect();
    let start = p
        .plan
        .start()
        .map_or(Value::Null, |q| json!(q.pos.map(round)));
    let verification = p.verification.map_or(Value::Null, |(v, changes)| {
        let changes: Vec<Value> = changes
            .iter()
            .map(|c| {
                json!({
                    "row": c.row,
                    "objects": v.rows.get(c.row).map_or("?", |r| r.objects.as_str()),
                    "from": c.from.to_string(),
                    "to": c.to.to_string(),
                    "at": c.at.map(round),
                })
            })
            .collect();
        let mut value = v.to_json_value();
        value["changes"] = json!(changes);
        value
    });
    json!({"start": start, "steps": steps, "verification": verification})
}

/// The JSON object the page draws.
pub fn data(input: &ReportInput<'_>) -> Value {
    let scene = input.scene;
    let (supports, contacts) = graph_pairs(scene);
    json!({
        "scene": scene.name(),
        "main": input.report.main,
        "up": triple(&scene.up()),
        "objects": objects_json(input),
        "supports": supports,
        "contacts": contacts,
        "verdicts": verdicts_json(input.report),
        "directions": input
            .directions
            .as_ref()
            .map_or(Value::Null, |d| directions_json(d, input.report.main)),
        "action": input.action,
        "plan": input.planned.as_ref().map_or(Value::Null, planned_json),
        "note": input.note,
    })
}

/// Text for HTML element content and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The verdict table: one row an action, its bound objects in `data-objects` for the page to
/// highlight.
fn verdict_rows(report: &AffordReport<'_>, action: Option<&str>) -> String {
    let mut out = String::new();
    for v in &report.verdicts {
        let ids: Vec<String> = v.bound_ids().into_values().collect();
        let mut ids: Vec<&str> = ids.iter().map(String::as_str).collect();
        ids.sort_unstable();
        ids.dedup();
        let mark = match v.kind() {
            VerdictKind::Permitted => "✓",
            VerdictKind::Denied => "-",
            VerdictKind::Unknown => "n",
        };
        let a = v.action();
        let asked = action.is_some_and(|n| n == a.ident.as_ref() || n == a.name.as_ref());
        let _ = writeln!(
            out,
            "<tr class=\"{kind}{asked}\" data-action=\"{ident}\" data-verdict=\"{kind}\" \
             data-objects=\"{objects}\"><td>{name}</td><td class=\"mark\">{mark}</td>\
             <td>{reason}</td></tr>",
            kind = v.kind().name(),
            asked = if asked { " asked" } else { "" },
            ident = escape(&a.ident),
            objects = escape(&ids.join(" ")),
            name = escape(&a.name),
            reason = escape(without_name(&v.reason(), &a.name)),
        );
    }
    out
}

/// A verdict's sentence without the action's name in front (the row's first cell says it).
fn without_name<'r>(reason: &'r str, name: &str) -> &'r str {
    reason
        .strip_prefix(name)
        .and_then(|r| r.strip_prefix(": "))
        .unwrap_or(reason)
}

fn graph_items(scene: &Scene) -> String {
    let (supports, contacts) = graph_pairs(scene);
    let mut out = String::new();
    let kinds = [
        ("support", "→ rests on", supports),
        ("contact", "— touches", contacts),
    ];
    for (class, relation, pairs) in kinds {
        for (a, b) in pairs {
            let _ = writeln!(
                out,
                "<li class=\"{class}\" data-objects=\"{a} {b}\">{a} {relation} {b}</li>",
                a = escape(a),
                b = escape(b)
            );
        }
    }
    out
}

/// JSON safe inside a `<script>` element: no `<` can close it or open a comment.
fn script_json(value: &Value) -> String {
    value
        .to_string()
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// The report page: the data, the tables and the inlined scripts in one HTML document.
pub fn render_html(input: &ReportInput<'_>) -> String {
    let title = format!("{} — {}", input.scene.name(), input.report.main);
    let replacements = [
        ("{{TITLE}}", escape(&title)),
        ("{{STYLE}}", STYLE.to_string()),
        ("{{THREE_VERSION}}", THREE_VERSION.to_string()),
        ("{{LICENSE}}", LICENSE.replace("--", "- -")),
        ("{{VERDICTS}}", verdict_rows(input.report, input.action)),
        ("{{GRAPH}}", graph_items(input.scene)),
        ("{{DATA}}", script_json(&data(input))),
        ("{{APP}}", APP.to_string()),
        ("{{ORBIT}}", ORBIT.to_string()),
        ("{{THREE}}", THREE.to_string()),
    ];
    // One pass over the template, so that text put in (scripts, reasons) is never searched for
    // placeholders itself.
    let mut out = String::with_capacity(PAGE.len() + THREE.len() + ORBIT.len() + 64 * 1024);
    let mut rest = PAGE;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        match replacements.iter().find(|(key, _)| tail.starts_with(key)) {
            Some((key, text)) => {
                out.push_str(text);
                rest = &tail[key.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &tail[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vendored_scripts_can_be_inlined() {
        // The page rewrites OrbitControls' one import to the inlined three.js.
        assert_eq!(ORBIT.matches("from 'three'").count(), 1);
        assert!(THREE.contains(&format!("const t=\"{}\"", &THREE_VERSION[2..5])));
        for script in [THREE, ORBIT, APP] {
            assert!(
                !script.contains("</script"),
                "a script would end the element"
            );
            assert!(!script.contains("<!--"), "a script would open a comment");
        }
    }

    #[test]
    fn colours_follow_names_then_the_palette() {
        assert_eq!(colour("blue_plate", None, 0), "#3a6fd8");
        assert_eq!(colour("jar", Some("empty jar"), 0), colour("x", None, 0));
        assert_ne!(colour("a", None, 0), colour("b", None, 1));
    }

    #[test]
    fn script_json_cannot_close_the_script() {
        let text = script_json(&json!({"reason": "</script><!-- &"}));
        assert!(!text.contains('<') && !text.contains('&'));
    }
}

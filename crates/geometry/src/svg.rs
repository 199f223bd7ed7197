//! A picture of the reasoning, like the paper's Figs. 6 and 8–11: the objects' points seen from
//! the top and the front of the *up frame* (right, forward, up; see [`UpFrame`]), red arrows for
//! the blocked cluster directions (length ∝ weight, the heaviest cluster at full length) and a
//! green arrow for the free direction closest to up. With up = +z the frame is (x, y, z): the top
//! view is x–y and the front view x–z. Deterministic text: fixed float formatting, objects in
//! input order.

use std::collections::BTreeSet;
use std::fmt::Write;

use nalgebra::{Point3, Vector3};

use super::Reasoning;

/// Size of one projection panel, pixels.
const PANEL: f64 = 420.0;
/// Space around and between the panels.
const MARGIN: f64 = 40.0;
/// Height of the legend below the panels, per line.
const LINE: f64 = 18.0;
/// Edge of the pixel cells that hold one dot each.
const DOT_CELL: f64 = 2.0;
/// Colour of the main object.
const MAIN_COLOUR: &str = "#17becf";
/// Colours of the other objects, cycled (no red or green: those are the arrows).
const PALETTE: [&str; 7] = [
    "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
];
const BLOCKED: &str = "#d62728";
const FREE: &str = "#2ca02c";

/// An orthonormal, right-handed frame whose third axis is up: the picture's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpFrame {
    /// The cloud's +x projected onto the plane perpendicular to up (+y, then +z, when +x is
    /// within 10° of ±up): to the right in both views.
    pub right: Vector3<f64>,
    /// `up × right`: up the page in the top view, away from the viewer in the front view.
    pub forward: Vector3<f64>,
    /// The up direction, normalised.
    pub up: Vector3<f64>,
}

impl UpFrame {
    /// The frame for `up` (any length); an `up` that is no direction (zero, not finite) is
    /// taken as +z. With up = +z (or any positive multiple) the frame is exactly (x, y, z).
    pub fn new(up: &Vector3<f64>) -> Self {
        let up = up
            .try_normalize(1e-12)
            .filter(|u| u.iter().all(|c| c.is_finite()))
            .unwrap_or_else(Vector3::z);
        let within_10_deg = 10f64.to_radians().cos();
        // A unit `up` is within 10° of at most one axis, so +y or +z always qualifies.
        let seed = [Vector3::x(), Vector3::y(), Vector3::z()]
            .into_iter()
            .find(|a| a.dot(&up).abs() < within_10_deg)
            .unwrap_or_else(Vector3::x);
        let right = (seed - up * seed.dot(&up)).normalize();
        let forward = up.cross(&right).normalize();
        Self { right, forward, up }
    }

    /// `p` in this frame's coordinates (right, forward, up).
    pub fn coordinates(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(self.right.dot(p), self.forward.dot(p), self.up.dot(p))
    }

    /// Whether every axis of the frame is a coordinate axis (`x`, `−y`, ...), so the panel
    /// titles can name them.
    fn axis_names(&self) -> Option<[String; 3]> {
        Some([
            axis_name(&self.right)?,
            axis_name(&self.forward)?,
            axis_name(&self.up)?,
        ])
    }
}

/// `x`, `−y`, ... for a unit vector along a coordinate axis.
fn axis_name(v: &Vector3<f64>) -> Option<String> {
    let i = v.iamax();
    if (v[i].abs() - 1.0).abs() > 1e-9 {
        return None;
    }
    let sign = if v[i] < 0.0 { "\u{2212}" } else { "" };
    Some(format!("{sign}{}", ["x", "y", "z"][i]))
}

/// Which coordinates of the up frame a panel shows.
#[derive(Clone, Copy)]
enum View {
    /// Looking down along −up: right to the right, forward up the page.
    Top,
    /// Looking along +forward: right to the right, up up the page.
    Front,
}

impl View {
    /// The panel's (horizontal, vertical) from up-frame coordinates.
    fn pick(self, v: &Vector3<f64>) -> (f64, f64) {
        match self {
            View::Top => (v.x, v.y),
            View::Front => (v.x, v.z),
        }
    }
    /// Names the axes when they are coordinate axes (`top (x right, y up)` for up = +z), else
    /// says how the panel looks at the scene.
    fn title(self, frame: &UpFrame) -> String {
        match (self, frame.axis_names()) {
            (View::Top, Some([r, f, _])) => format!("top ({r} right, {f} up)"),
            (View::Front, Some([r, _, u])) => format!("front ({r} right, {u} up)"),
            (View::Top, None) => "top (looking along \u{2212}up)".to_owned(),
            (View::Front, None) => "front (up is up the page)".to_owned(),
        }
    }
}

/// Maps scene coordinates of one view to pixels of one panel.
struct Frame<'a> {
    left: f64,
    lo: (f64, f64),
    scale: f64,
    view: View,
    axes: &'a UpFrame,
}

impl Frame<'_> {
    /// Pixels of a point or vector given in the cloud's coordinates.
    fn px(&self, p: &Vector3<f64>) -> (f64, f64) {
        let (u, v) = self.view.pick(&self.axes.coordinates(p));
        (
            self.left + (u - self.lo.0) * self.scale,
            MARGIN + PANEL - (v - self.lo.1) * self.scale,
        )
    }
}

/// The SVG document for `reasoning` about `main` among `others` (names and points, in the same
/// order as given to [`super::reason`]), drawn in the [`UpFrame`] of `up` (any length; one that
/// is no direction is taken as +z); the green arrow is `reasoning.best_free(up)`.
pub fn render_svg(
    main: &[Point3<f64>],
    others: &[(&str, &[Point3<f64>])],
    reasoning: &Reasoning,
    main_name: &str,
    up: &Vector3<f64>,
) -> String {
    let axes = UpFrame::new(up);
    let objects: Vec<(&str, &[Point3<f64>], &str)> =
        std::iter::once((main_name, main, MAIN_COLOUR))
            .chain(
                others
                    .iter()
                    .enumerate()
                    .map(|(i, (n, p))| (*n, *p, PALETTE[i % PALETTE.len()])),
            )
            .collect();
    let finite = |p: &&Point3<f64>| p.coords.iter().all(|c| c.is_finite());
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    // Bounds in up-frame coordinates, so the panels frame the objects whatever the tilt.
    for (_, pts, _) in &objects {
        for p in pts.iter().filter(finite) {
            let q = axes.coordinates(&p.coords);
            lo = lo.inf(&q);
            hi = hi.sup(&q);
        }
    }
    // An up that is no axis gets a legend line (an axis is named in the panel titles).
    let up_line = axes.axis_names().is_none();
    let legend_lines = objects.len() + 2 * reasoning.neighbours.len() + 2 + usize::from(up_line);
    let width = 2.0 * PANEL + 3.0 * MARGIN;
    let height = PANEL + 2.0 * MARGIN + LINE * legend_lines as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(
        s,
        r##"<defs><marker id="head-blocked" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{BLOCKED}"/></marker><marker id="head-free" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{FREE}"/></marker></defs>"##
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    if lo.x > hi.x {
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN:.0}" y="{MARGIN:.0}">no points</text>"#
        );
        s.push_str("</svg>\n");
        return s;
    }
    let extent = (hi - lo).max().max(1e-3);
    let centre = (lo + hi) / 2.0;
    // `centre` is in up-frame coordinates, `main_centre` in the cloud's (like the arrows).
    let main_centre = centroid(main)
        .unwrap_or_else(|| axes.right * centre.x + axes.forward * centre.y + axes.up * centre.z);
    let arrow_length = 0.3 * extent;
    let best = reasoning.best_free(&axes.up);
    // The heaviest cluster gets the full length, so light scenes are still readable.
    let heaviest = reasoning
        .neighbours
        .iter()
        .flat_map(|n| n.clusters.iter().map(|c| c.weight))
        .fold(0.0, f64::max);
    for (i, view) in [View::Top, View::Front].into_iter().enumerate() {
        let left = MARGIN + i as f64 * (PANEL + MARGIN);
        let (cu, cv) = view.pick(&centre);
        let frame = Frame {
            left,
            lo: (cu - extent / 2.0, cv - extent / 2.0),
            scale: PANEL / extent,
            view,
            axes: &axes,
        };
        let _ = writeln!(
            s,
            r##"<rect x="{left:.1}" y="{MARGIN:.1}" width="{PANEL:.1}" height="{PANEL:.1}" fill="none" stroke="#cccccc"/>"##
        );
        let _ = writeln!(
            s,
            r#"<text x="{left:.1}" y="{:.1}">{}</text>"#,
            MARGIN - 8.0,
            view.title(&axes)
        );
        scale_bar(&mut s, &frame, extent);
        // Others first, the main last, so the main is drawn on top.
        for (name, pts, colour) in objects.iter().skip(1).chain(objects.iter().take(1)) {
            let _ = writeln!(
                s,
                r#"<g fill="{colour}" fill-opacity="0.6"><title>{}</title>"#,
                escape(name)
            );
            for (x, y) in dots(&frame, pts) {
                let _ = writeln!(s, r#"<circle cx="{x:.1}" cy="{y:.1}" r="1.3"/>"#);
            }
            s.push_str("</g>\n");
        }
        for n in &reasoning.neighbours {
            for c in &n.clusters {
                arrow(
                    &mut s,
                    &frame,
                    &main_centre,
                    &(c.direction.into_inner() * arrow_length * c.weight / heaviest),
                    BLOCKED,
                    "blocked",
                );
            }
        }
        if let Some(b) = best {
            arrow(
                &mut s,
                &frame,
                &main_centre,
                &(b.into_inner() * arrow_length),
                FREE,
                "free",
            );
        }
    }
    let mut y = MARGIN + PANEL + LINE * 1.5;
    for (name, _, colour) in &objects {
        let _ = writeln!(
            s,
            r#"<rect x="{MARGIN:.1}" y="{:.1}" width="10" height="10" fill="{colour}"/><text x="{:.1}" y="{y:.1}">{}</text>"#,
            y - 10.0,
            MARGIN + 16.0,
            escape(name)
        );
        y += LINE;
    }
    for n in &reasoning.neighbours {
        let name = others.get(n.index).map_or("?", |o| o.0);
        // The three heaviest clusters keep the line within the picture's width.
        let mut dirs: Vec<String> = n
            .clusters
            .iter()
            .take(3)
            .map(|c| {
                format!(
                    "({:.2} {:.2} {:.2}) {:.0}%",
                    c.direction.x,
                    c.direction.y,
                    c.direction.z,
                    c.weight * 100.0
                )
            })
            .collect();
        if n.clusters.len() > 3 {
            dirs.push(format!("{} more", n.clusters.len() - 3));
        }
        let blocked = if dirs.is_empty() {
            "nothing".to_owned()
        } else {
            dirs.join(", ")
        };
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN:.1}" y="{y:.1}" fill="{BLOCKED}">{}: {:.3} m away, {} close voxels; clusters: {} kept, {} merged, {} dropped</text><text x="{:.1}" y="{:.1}" fill="{BLOCKED}">blocks {blocked}</text>"#,
            escape(name),
            n.distance,
            n.close_voxels.len(),
            n.clusters.len(),
            n.merged_clusters,
            n.dropped_clusters,
            MARGIN + 16.0,
            y + LINE,
        );
        y += 2.0 * LINE;
    }
    if up_line {
        let v = |v: &Vector3<f64>| format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z);
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN:.1}" y="{y:.1}">up {}, right {}, forward {}</text>"#,
            v(&axes.up),
            v(&axes.right),
            v(&axes.forward)
        );
        y += LINE;
    }
    let free = match best {
        Some(b) => format!(
            "best free direction from above: ({:.2} {:.2} {:.2})",
            b.x, b.y, b.z
        ),
        None => "no free direction".to_owned(),
    };
    let _ = writeln!(
        s,
        r#"<text x="{MARGIN:.1}" y="{y:.1}" fill="{FREE}">{free}; free fraction {:.1}%</text>"#,
        reasoning.free_fraction() * 100.0
    );
    s.push_str("</svg>\n");
    s
}

/// One dot per occupied 2-pixel cell of the panel: the picture looks the same as drawing every
/// point, at a size bounded by the panel's area instead of the cloud's.
fn dots(frame: &Frame, points: &[Point3<f64>]) -> Vec<(f64, f64)> {
    let cells: BTreeSet<(i64, i64)> = points
        .iter()
        .filter(|p| p.coords.iter().all(|c| c.is_finite()))
        .map(|p| {
            let (x, y) = frame.px(&p.coords);
            ((x / DOT_CELL).floor() as i64, (y / DOT_CELL).floor() as i64)
        })
        .collect();
    cells
        .into_iter()
        .map(|(i, j)| ((i as f64 + 0.5) * DOT_CELL, (j as f64 + 0.5) * DOT_CELL))
        .collect()
}

fn centroid(points: &[Point3<f64>]) -> Option<Vector3<f64>> {
    let finite: Vec<&Point3<f64>> = points
        .iter()
        .filter(|p| p.coords.iter().all(|c| c.is_finite()))
        .collect();
    if finite.is_empty() {
        return None;
    }
    Some(finite.iter().map(|p| p.coords).sum::<Vector3<f64>>() / finite.len() as f64)
}

/// A bar of a round length (1, 2 or 5 × 10ⁿ m, about a fifth of the panel) at the panel's
/// bottom left.
fn scale_bar(s: &mut String, frame: &Frame, extent: f64) {
    let target = extent / 5.0;
    let decade = 10f64.powf(target.log10().floor());
    let length = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&l| l <= target)
        .unwrap_or(decade);
    let x0 = frame.left + 10.0;
    let y0 = MARGIN + PANEL - 10.0;
    let x1 = x0 + length * frame.scale;
    let label = if length >= 0.01 {
        format!("{:.0} cm", length * 100.0)
    } else {
        format!("{:.0} mm", length * 1000.0)
    };
    let _ = writeln!(
        s,
        r#"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x1:.1}" y2="{y0:.1}" stroke="black" stroke-width="2"/><text x="{x0:.1}" y="{:.1}">{label}</text>"#,
        y0 - 5.0
    );
}

/// An arrow from `from` along `along`; one that points (nearly) at the viewer is a ring.
fn arrow(
    s: &mut String,
    frame: &Frame,
    from: &Vector3<f64>,
    along: &Vector3<f64>,
    colour: &str,
    head: &str,
) {
    let (x0, y0) = frame.px(from);
    let (x1, y1) = frame.px(&(from + along));
    if ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt() < 4.0 {
        let _ = writeln!(
            s,
            r#"<circle cx="{x0:.1}" cy="{y0:.1}" r="5" fill="none" stroke="{colour}" stroke-width="2.5"/>"#
        );
        return;
    }
    let _ = writeln!(
        s,
        r#"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x1:.1}" y2="{y1:.1}" stroke="{colour}" stroke-width="2.5" marker-end="url(#head-{head})"/>"#
    );
}

/// Escapes text for SVG content.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

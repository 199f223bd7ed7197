//! The scene as Graphviz DOT, written by hand so that snapshots stay stable across petgraph
//! releases.
//!
//! An undirected `graph`: every object is a node (sorted by id; its label is its display name or
//! id, then its attributes in brackets when the scene lists them); every support is an edge drawn
//! as an arrow **from the object to its support** (`dir=forward`, bold); every side contact is a
//! plain edge. Edges are sorted by their ends' ids.

use std::fmt::Write as _;

use super::{ObjectIndex, Scene};

pub(super) fn to_dot(scene: &Scene) -> String {
    let mut order: Vec<ObjectIndex> = scene.indices().collect();
    order.sort_unstable_by(|&a, &b| scene.id(a).cmp(scene.id(b)));

    let mut out = String::new();
    let _ = writeln!(out, "graph {} {{", quote(scene.name()));
    out.push_str("  // supports are arrows from an object to what it rests on\n");
    out.push_str("  node [shape=box];\n");
    for &o in &order {
        let object = scene.object(o);
        let mut label = object.name.clone().unwrap_or_else(|| object.id.clone());
        if let Some(list) = &object.attributes {
            let names: Vec<&str> = list.iter().map(|a| a.name.as_str()).collect();
            let _ = write!(label, "\n[{}]", names.join(", "));
        }
        let _ = writeln!(out, "  {} [label={}];", quote(&object.id), quote(&label));
    }
    for &o in &order {
        if let Some(s) = scene.support_of(o) {
            let _ = writeln!(
                out,
                "  {} -- {} [dir=forward, style=bold];",
                quote(scene.id(o)),
                quote(scene.id(s))
            );
        }
    }
    let mut sides: Vec<(&str, &str)> = Vec::new();
    for &o in &order {
        for &n in scene.neighbours(o) {
            let side = scene.support_of(o) != Some(n) && scene.support_of(n) != Some(o);
            if side && scene.id(o) < scene.id(n) {
                sides.push((scene.id(o), scene.id(n)));
            }
        }
    }
    sides.sort_unstable();
    for (a, b) in sides {
        let _ = writeln!(out, "  {} -- {};", quote(a), quote(b));
    }
    out.push_str("}\n");
    out
}

/// A DOT quoted string.
fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => {}
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

//! Generated scenes of any size, for tests and benchmarks: deterministic, no randomness.
//!
//! A scene is a row of tables, each laid out the same way (19 objects with the table): a plate
//! holding two touching fruits with a jar on one of them (neighbour and tower), a row of four
//! touching boxes, a pedestal with a ball on top, a board with bread, a cup (a container) holding
//! water (a liquid) and a spoon that touch, and a stack of three blocks. The last table is cut
//! short when the object count runs out; contacts to objects not generated are left out.

use std::fmt::Write as _;

use super::{Scene, SceneError};

/// One object of the per-table layout: its id suffix, what it rests on, what it touches
/// sideways, and its attributes (`None`: the scene says nothing).
struct Slot {
    suffix: &'static str,
    on: Option<usize>,
    touches: &'static [usize],
    attributes: Option<&'static [&'static str]>,
}

const fn slot(suffix: &'static str, on: Option<usize>, touches: &'static [usize]) -> Slot {
    Slot {
        suffix,
        on,
        touches,
        attributes: None,
    }
}

const LAYOUT: [Slot; 19] = [
    slot("table", None, &[]),
    slot("plate", Some(0), &[]),
    slot("apple", Some(1), &[]),
    slot("pear", Some(1), &[2]),
    slot("jar", Some(3), &[]),
    slot("box_a", Some(0), &[]),
    slot("box_b", Some(0), &[5]),
    slot("box_c", Some(0), &[6]),
    slot("box_d", Some(0), &[7]),
    slot("pedestal", Some(0), &[]),
    slot("ball", Some(9), &[]),
    slot("board", Some(0), &[]),
    slot("bread", Some(11), &[]),
    Slot {
        suffix: "cup",
        on: Some(0),
        touches: &[],
        attributes: Some(&["container"]),
    },
    Slot {
        suffix: "water",
        on: Some(13),
        touches: &[],
        attributes: Some(&["liquid"]),
    },
    Slot {
        suffix: "spoon",
        on: Some(13),
        touches: &[14],
        attributes: Some(&[]),
    },
    slot("block_1", Some(0), &[]),
    slot("block_2", Some(16), &[]),
    slot("block_3", Some(17), &[]),
];

/// How many objects one table's layout has (the table included).
pub const OBJECTS_PER_TABLE: usize = LAYOUT.len();

/// The JSON text of a generated scene of exactly `objects` objects.
pub fn scene_json(objects: usize) -> String {
    let mut out = String::with_capacity(objects * 64);
    let _ = write!(out, "{{\"name\": \"generated_{objects}\",\n \"objects\": [");
    let mut touches = Vec::new();
    for n in 0..objects {
        let (table, i) = (n / LAYOUT.len(), n % LAYOUT.len());
        let slot = &LAYOUT[i];
        let sep = if n == 0 { "\n  " } else { ",\n  " };
        let _ = write!(out, "{sep}{{\"id\": \"t{table}_{}\"", slot.suffix);
        if let Some(on) = slot.on {
            let _ = write!(out, ", \"on\": \"t{table}_{}\"", LAYOUT[on].suffix);
        }
        if let Some(list) = slot.attributes {
            let names: Vec<String> = list.iter().map(|a| format!("\"{a}\"")).collect();
            let _ = write!(out, ", \"attributes\": [{}]", names.join(", "));
        }
        out.push('}');
        for &other in slot.touches {
            touches.push(format!(
                "[\"t{table}_{}\", \"t{table}_{}\"]",
                slot.suffix, LAYOUT[other].suffix
            ));
        }
    }
    let _ = write!(out, "],\n \"touches\": [{}]}}\n", touches.join(",\n  "));
    out
}

/// A generated scene of exactly `objects` objects (see the module docs for its layout).
pub fn scene(objects: usize) -> Result<Scene, SceneError> {
    Scene::from_json_str(&scene_json(objects), &format!("generated_{objects}.json"))
}

//! The acceptance test: the shipped ontology (`ontology.sec`, through its generated tables)
//! reproduces every cell of the paper's Table 2 (`tests/data/table2.tsv`) on the example scenes.
//! A wrong cell names the action, the column and the engine's reason.

mod support;

use secc::afford::{Engine, Query, VerdictKind};
use support::{example_scene, table2};

#[test]
fn shipped_ontology_reproduces_table2() {
    let engine = Engine::new(secc::shipped()).expect("the shipped ontology prepares");
    let (columns, rows) = table2();
    assert_eq!(
        (columns.len(), rows.len()),
        (5, 29),
        "table2.tsv has 5 columns and 29 rows"
    );
    let mut wrong = Vec::new();
    let mut cells = 0;
    for (c, column) in columns.iter().enumerate() {
        let scene = example_scene(&column.scene);
        let query = Query::main(&column.main)
            .with_primary(&column.primary)
            .with_secondary(&column.secondary);
        let verdicts = engine
            .afford(&scene, &query)
            .expect("Table 2's queries are valid");
        for (action, expected) in &rows {
            let Some(v) = verdicts.iter().find(|v| v.action().name == action.as_str()) else {
                wrong.push(format!("{action}: not an action of ontology.sec"));
                continue;
            };
            let want = match expected[c] {
                'Y' => VerdictKind::Permitted,
                '-' => VerdictKind::Denied,
                _ => VerdictKind::Unknown,
            };
            cells += 1;
            if v.kind() != want {
                wrong.push(format!(
                    "{action} in {} ({} main={} primary={} secondary={}): Table 2 says {want:?}, secc says {}",
                    column.name,
                    column.scene,
                    column.main,
                    column.primary,
                    column.secondary,
                    v.reason()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "cells that differ from Table 2:\n{}",
        wrong.join("\n")
    );
    assert_eq!(cells, 145);
}

#[test]
fn table2_rows_are_the_first_29_actions_in_order() {
    let (_, rows) = table2();
    let names: Vec<&str> = secc::shipped()
        .actions
        .iter()
        .take(29)
        .map(|a| a.name.as_ref())
        .collect();
    let expected: Vec<&str> = rows.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, expected);
}

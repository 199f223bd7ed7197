//! A user's ontology (`examples/ontologies/kitchen.sec`, which includes the shipped one) checked
//! and snapshot-tested exactly the way `docs/snapshot-testing.md` shows.

use secc::Ontology;

fn kitchen() -> Ontology {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/ontologies/kitchen.sec"
    );
    let text = std::fs::read_to_string(path).expect("the example ontology exists");
    match secc::compile_str(&text, path) {
        Ok(compiled) => {
            assert!(
                compiled.warnings.diagnostics.is_empty(),
                "{}",
                compiled.warnings
            );
            compiled.ontology
        }
        Err(report) => panic!("kitchen.sec does not compile:\n{report}"),
    }
}

#[test]
fn kitchen_extends_the_shipped_ontology() {
    let ontology = kitchen();
    assert_eq!(ontology.actions.len(), secc::shipped().actions.len() + 2);
    assert!(ontology.role_named("obstacle").is_some());
}

#[test]
fn kitchen_actions_snapshot() {
    // Snapshot only our own actions: the shipped ones have a snapshot of their own.
    let json = kitchen().to_json();
    let ours: Vec<_> = json["actions"]
        .as_array()
        .expect("actions")
        .iter()
        .filter(|a| a["id"] == "slide_past" || a["id"] == "unstack")
        .cloned()
        .collect();
    insta::assert_json_snapshot!("kitchen_actions", ours);
}

#[test]
fn the_generated_kitchen_tables_are_fresh() {
    // `examples/generated_tables` compiles these tables as a crate outside secc (cargo test
    // builds every example); here they must equal what the CLI generates from the source now.
    const REGENERATE: &str = "secc compile examples/ontologies/kitchen.sec --emit rust -o examples/generated_tables/kitchen.rs";
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/ontologies/kitchen.sec"))
        .expect("the example ontology");
    let compiled = secc::compile_str(&text, "examples/ontologies/kitchen.sec").expect("compiles");
    let expected = compiled.ontology.to_rust(REGENERATE);
    let actual = std::fs::read_to_string(root.join("examples/generated_tables/kitchen.rs"))
        .expect("the generated tables");
    assert!(
        actual == expected,
        "examples/generated_tables/kitchen.rs is stale; run `{REGENERATE}`"
    );
    assert!(expected.contains("\nuse secc::ontology::*;\n"));
}

//! The checked-in shipped tables are what `cargo xtask tables` writes today.

use std::path::Path;

#[test]
fn shipped_tables_are_fresh() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root");
    let expected = xtask::tables(root).expect("ontology.sec compiles");
    let actual = std::fs::read_to_string(root.join(xtask::TABLES)).unwrap_or_default();
    assert!(
        actual == expected,
        "{} is stale: ontology.sec or the emitter changed since it was generated.\n\
         Regenerate it with\n\n    cargo xtask tables\n",
        xtask::TABLES
    );
}

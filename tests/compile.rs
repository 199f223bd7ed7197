//! The compiled shipped ontology: its checked-in tables equal a fresh compile (their freshness
//! as text is `xtask/tests/tables.rs`), its outputs deterministic,
//! and its JSON is snapshot-tested the way `docs/snapshot-testing.md` tells users to.

use std::path::Path;

const REGENERATE: &str = "cargo xtask tables";

fn shipped() -> secc::Compiled {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("ontology.sec")).expect("ontology.sec exists");
    match secc::compile_str(&text, "ontology.sec") {
        Ok(c) => c,
        Err(report) => panic!("ontology.sec does not compile:\n{report}"),
    }
}

#[test]
fn shipped_ontology_is_clean() {
    let compiled = shipped();
    assert!(
        compiled.warnings.diagnostics.is_empty(),
        "{}",
        compiled.warnings
    );
    assert_eq!(compiled.ontology.actions.len(), 34);
}

#[test]
fn builtin_tables_equal_a_fresh_compile() {
    assert_eq!(*secc::shipped(), shipped().ontology);
}

#[test]
fn outputs_are_deterministic() {
    let (a, b, c) = (shipped(), shipped(), shipped());
    let rust: Vec<String> = [&a, &b, &c]
        .iter()
        .map(|x| x.ontology.to_rust(REGENERATE))
        .collect();
    let json: Vec<String> = [&a, &b, &c]
        .iter()
        .map(|x| x.ontology.to_json_string())
        .collect();
    assert!(rust.windows(2).all(|w| w[0] == w[1]));
    assert!(json.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn action_lookup_by_identifier_and_display_name() {
    let o = secc::shipped();
    assert_eq!(
        o.action_named("take_down").map(|a| a.name.as_ref()),
        Some("take down")
    );
    assert_eq!(
        o.action_named("take down").map(|a| a.ident.as_ref()),
        Some("take_down")
    );
    assert_eq!(
        o.action_named("uncover by pick&place")
            .map(|a| a.ident.as_ref()),
        Some("uncover_pick_place")
    );
    assert!(o.action_named("fly").is_none());
    let order: Vec<&str> = o.actions.iter().take(29).map(|a| a.name.as_ref()).collect();
    assert_eq!(order[..4], ["punch", "flick", "poke", "chop"]);
    assert_eq!(order[28], "push together");
}

#[test]
fn compiled_ontology_snapshot() {
    insta::assert_json_snapshot!("ontology", shipped().ontology);
}

#[test]
fn moved_roles_vetoes_and_tools_reach_the_model_and_both_emitters() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ok/vetoes_and_tools.sec");
    let o = match secc::compile_path(&path) {
        Ok(c) => c.ontology,
        Err(report) => panic!("the fixture does not compile:\n{report}"),
    };
    let moved: Vec<&str> = o
        .roles
        .iter()
        .filter(|r| r.moved)
        .map(|r| r.name.as_ref())
        .collect();
    assert_eq!(moved, ["load"]);

    let knife = o.tool_named("knife").expect("knife is declared");
    assert_eq!(
        (knife.doc.as_ref(), o.tool(knife.id).name.as_ref()),
        ("Cuts through soft objects.", "knife")
    );
    assert!(o.tool_named("fork").is_none());
    let text = |needs: &[secc::ontology::Need]| -> Vec<String> {
        needs
            .iter()
            .map(|n| format!("{}({})", o.property(n.property).name, o.ref_name(n.role)))
            .collect()
    };
    let cut = o.action_named("cut").expect("cut");
    assert_eq!(cut.tool, Some(knife.id));
    assert_eq!(text(&cut.forbids), ["rigid(main)", "liquid(main)"]);
    assert!(cut.needs.is_empty());
    let tip = o.action_named("tip off").expect("tip off");
    assert_eq!(tip.tool, None);
    assert_eq!(text(&tip.needs), ["liquid(load)"]);
    assert_eq!(text(&tip.forbids), ["fragile(load)", "fragile(main)"]);

    let json = o.to_json();
    assert_eq!(
        json["tools"],
        serde_json::json!([{"name": "knife", "doc": "Cuts through soft objects."}])
    );
    assert_eq!(o.to_json_with_lines()["tools"][0]["line"], 6);
    let action = |id: &str| {
        json["actions"]
            .as_array()
            .and_then(|a| a.iter().find(|a| a["id"] == id))
            .cloned()
            .unwrap_or_default()
    };
    assert_eq!(action("cut")["tool"], "knife");
    assert_eq!(
        action("cut")["forbids"],
        serde_json::json!(["rigid(main)", "liquid(main)"])
    );
    assert!(action("tip_off")["tool"].is_null());
    let load = json["roles"]
        .as_array()
        .and_then(|r| r.iter().find(|r| r["name"] == "load"));
    assert_eq!(load.map(|l| &l["moved"]), Some(&serde_json::json!(true)));

    let rust = o.to_rust("test");
    for expected in [
        "pub static TOOLS: &[ToolKind] = &[\n    ToolKind { id: ToolId(0), name: B(\"knife\"), doc: B(\"Cuts through soft objects.\"), line: 6 },\n];",
        "    tools: B(TOOLS),\n",
        "        tool: Some(ToolId(0)),\n",
        "        forbids: B(&[\n            Need { property: PropertyId(1), role: RoleRef::Role(ROLE_MAIN), line: 30 },",
        "        robot: false,\n        moved: true,\n",
    ] {
        assert!(
            rust.contains(expected),
            "the Rust tables lack\n{expected}\n\n{rust}"
        );
    }
}

/// A fresh folder for one test's files.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("secc-compile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("can make a scratch folder");
    dir
}

fn compile_file(path: &Path) -> Result<secc::Compiled, secc::check::Report> {
    let text = std::fs::read_to_string(path).expect("the test wrote it");
    secc::compile_str(&text, &path.display().to_string())
}

#[test]
fn an_include_cycle_is_reported_at_the_include_that_closes_it() {
    let dir = scratch("cycle");
    std::fs::write(dir.join("a.sec"), "include \"b.sec\"\n").unwrap();
    std::fs::write(dir.join("b.sec"), "include \"./a.sec\"\n").unwrap();
    let report = compile_file(&dir.join("a.sec")).expect_err("a cycle is an error");
    let messages: Vec<String> = report.diagnostics.iter().map(|d| d.to_string()).collect();
    assert_eq!(report.diagnostics.len(), 1, "{messages:?}");
    let shown = format!("{report}");
    assert!(shown.contains("includes this file back"), "{shown}");
    assert!(
        shown.contains("b.sec"),
        "the include in b.sec closes it: {shown}"
    );
}

#[test]
fn a_file_included_twice_is_loaded_once() {
    // a includes b and c, both include d: d's action would be a duplicate if loaded twice.
    let dir = scratch("diamond");
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("ontology.sec");
    std::fs::write(dir.join("d.sec"), std::fs::read_to_string(shipped).unwrap()).unwrap();
    std::fs::write(dir.join("b.sec"), "include \"d.sec\"\n").unwrap();
    // The same file spelt another way.
    let folder = dir.file_name().unwrap().to_str().unwrap();
    std::fs::write(
        dir.join("c.sec"),
        format!("include \"../{folder}/d.sec\"\n"),
    )
    .unwrap();
    std::fs::write(dir.join("a.sec"), "include \"b.sec\"\ninclude \"c.sec\"\n").unwrap();
    let compiled = compile_file(&dir.join("a.sec")).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(compiled.ontology.actions.len(), 34);
}

#[test]
fn a_long_include_chain_compiles() {
    // Each file includes the next; the last includes the shipped ontology. The walk is not
    // recursive, so the depth costs neither stack nor a scan of the chain per file.
    const DEPTH: usize = 5_000;
    let dir = scratch("chain");
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("ontology.sec");
    for i in 0..DEPTH {
        let text = if i + 1 < DEPTH {
            format!("include \"f{}.sec\"\n", i + 1)
        } else {
            format!("include \"{}\"\n", shipped.display())
        };
        std::fs::write(dir.join(format!("f{i}.sec")), text).unwrap();
    }
    let compiled = compile_file(&dir.join("f0.sec")).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(compiled.ontology.actions.len(), 34);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edit_that_moves_lines_leaves_the_compiled_json_unchanged() {
    // The promise of docs/snapshot-testing.md: a change to one action changes only its lines.
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ontology.sec"))
        .expect("ontology.sec");
    let moved = format!("// One comment line more at the top.\n{text}");
    let compile = |t: &str| {
        secc::compile_str(t, "ontology.sec")
            .expect("compiles")
            .ontology
    };
    let (before, after) = (compile(&text), compile(&moved));
    assert_eq!(before.to_json_string(), after.to_json_string());
    // The positions are still there for who asks (`secc compile --spans`), and they moved.
    assert_ne!(
        before.to_json_string_with_lines(),
        after.to_json_string_with_lines()
    );
    assert!(!before.to_json_string().contains("\"line\""));
}

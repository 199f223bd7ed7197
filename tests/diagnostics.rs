//! The fixture folders: every `ok` file compiles without a diagnostic, every `fail` file gives
//! at least one, among them the code its name starts with. Snapshots show the input and the
//! rendered diagnostics (no colour, fixed width).

use secc::check::render::{Style, human};
use std::path::Path;

/// Compiles a fixture by its path relative to the crate, so includes and names are stable.
fn compile(path: &Path) -> Result<secc::Compiled, secc::check::Report> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let relative = path.strip_prefix(root).unwrap_or(path);
    match std::fs::read_to_string(path) {
        Ok(text) => secc::compile_str_with(
            &text,
            &relative.display().to_string(),
            secc::Includes::Under(root),
        ),
        // The `not_utf8` fixture: only the file reader sees its bytes. (cargo runs integration
        // tests in the package root, so the relative path is found.)
        Err(_) => secc::compile_path(relative),
    }
}

#[test]
fn ok_fixtures_give_no_diagnostics() {
    insta::glob!("data/ok/*.sec", |path| {
        match compile(path) {
            Ok(compiled) => assert!(
                compiled.warnings.diagnostics.is_empty(),
                "{}: unexpected warnings:\n{}",
                path.display(),
                human(&compiled.warnings, Style::PLAIN)
            ),
            Err(report) => panic!(
                "{}: unexpected errors:\n{}",
                path.display(),
                human(&report, Style::PLAIN)
            ),
        }
    });
}

#[test]
fn fail_fixtures_report_their_code() {
    insta::glob!("data/fail/*.sec", |path| {
        let report = match compile(path) {
            Ok(compiled) => compiled.warnings,
            Err(report) => report,
        };
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        let code = stem.split('-').next().unwrap_or_default();
        assert!(
            !report.diagnostics.is_empty(),
            "{stem}: no diagnostic at all"
        );
        assert!(
            report.diagnostics.iter().any(|d| d.code() == code),
            "{stem}: expected a `{code}` diagnostic, got {:?}",
            report
                .diagnostics
                .iter()
                .map(|d| d.code())
                .collect::<Vec<_>>()
        );
        let source = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
        insta::assert_snapshot!(format!(
            "----- SOURCE -----\n{source}\n----- DIAGNOSTICS -----\n{}",
            human(&report, Style::PLAIN)
        ));
    });
}

#[test]
fn a_diagnostic_past_column_65535_renders_with_its_location() {
    // miette cannot pad to a column past u16::MAX: the renderer shows a window of the line.
    let text = " ".repeat(70_000) + "}\n";
    let report = secc::compile_str(&text, "far.sec").expect_err("a stray brace");
    let shown = human(&report, Style::PLAIN);
    assert!(shown.contains("[far.sec:1:70001]"), "{shown}");
    assert!(shown.contains("╰── here"), "{shown}");
    assert!(shown.len() < 2_000, "{} bytes shown", shown.len());
}

#[test]
fn diagnostics_on_one_long_line_each_show_a_window_of_it() {
    // Every repeated column of a 2,000-column SEC row is a warning; each shows the part of the
    // row around its own column, so the report grows with the warnings, not warnings × row.
    const COLUMNS: usize = 2_000;
    let hand_main = vec!["T"; COLUMNS].join(" ");
    let main_support = vec!["T"; COLUMNS].join(" ");
    let text = format!(
        "include \"ontology.sec\"\n\
         action wide \"wide\" {{\n    category with_main_support / hand_main_support\n    \
         roles hand main\n    sec {{\n        hand main          : N {hand_main} N\n        \
         main support(main) : T {main_support} T\n    }}\n    topology main: single neighbour\n    \
         primitives {{ move(main, approach) move(main, push) move(main, retreat) move(home) }}\n}}\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let report = match secc::compile_str_with(&text, "wide.sec", secc::Includes::Under(root)) {
        Ok(compiled) => compiled.warnings,
        Err(report) => report,
    };
    let repeated = report
        .diagnostics
        .iter()
        .filter(|d| d.code() == "repeated_keyframe")
        .count();
    assert_eq!(repeated, COLUMNS - 1);
    let shown = human(&report, Style::PLAIN);
    let per_diagnostic = shown.len() / report.diagnostics.len();
    assert!(
        per_diagnostic < 1_500,
        "{per_diagnostic} bytes a diagnostic"
    );
    // The last one still points at its own column: after `N ` and 1,999 `T `, the `T` it flags.
    let last = "        hand main          : ".len() + 1 + 2 * COLUMNS;
    assert!(
        shown.contains(&format!("[wide.sec:6:{last}]")),
        "no location 6:{last}"
    );
}

#[test]
fn a_syntax_error_hides_no_other_problem_and_adds_none() {
    // One syntax error and three semantic ones: four diagnostics (tests/data/fail/ has it too).
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fail/syntax-then_semantics.sec");
    let report = compile(&path).expect_err("four problems");
    let codes: Vec<String> = report.diagnostics.iter().map(|d| d.code()).collect();
    assert_eq!(
        codes,
        ["syntax", "unknown_name", "bad_cell", "unknown_word"]
    );
    // A category whose declaration did not parse (a comma in its list) is not reported again
    // at each use (the checker alone says "unknown category `basic`"), nor are roles used only
    // by broken actions reported unused. (A broken role still declares its name: the grammar
    // takes `role main` without its body, and the body is the syntax error.)
    let text = r#"
role hand robot {
    hand * : starts N, ends N
}
role main {
    hand main : starts N, ends N
}
role primary {
    main primary : starts T, becomes N
}
category basic { simple, }
action push "push" {
    category basic / simple
    roles hand main
    sec {
        hand main : N T N
    }
    primitives { move(main, approach) move(home) }
}
action lift "lift" {
    category basic / simple
    roles hand main primary,
}
"#;
    let report = secc::compile_str(text, "broken_role.sec").expect_err("two syntax errors");
    let codes: Vec<String> = report.diagnostics.iter().map(|d| d.code()).collect();
    assert_eq!(codes, ["syntax", "syntax"], "{report:?}");
}

#[test]
fn common_slips_get_their_own_help() {
    let prelude = "include \"tests/data/prelude.sec\"\n";
    let help_of = |body: &str| -> Vec<String> {
        let text = format!("{prelude}action a \"a\" {{\n    category basic / simple\n{body}\n}}\n");
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let report = secc::compile_str(&text, &root.join("slip.sec").display().to_string())
            .expect_err("a slip");
        report.diagnostics.iter().filter_map(|d| d.help()).collect()
    };
    let has = |body: &str, needle: &str| {
        let helps = help_of(body);
        assert!(
            helps.iter().any(|h| h.contains(needle)),
            "{body}: {helps:?}"
        );
    };
    has(
        "    roles hand, main",
        "separates its words with spaces, not commas: `roles hand main`",
    );
    has(
        "    roles hand main\n    sec {\n        hand main : N, T, N\n    }",
        "SEC cells are separated by spaces, not commas: `hand main : N T N`",
    );
    has(
        "    roles hand main\n    sec {\n        hand main N T N\n    }",
        "puts `:` between the pair and the rest: `hand main : N T N`",
    );
    has(
        "    roles hand main\n    sec { hand main N T N }",
        "`hand main : N T N`",
    );
    has(
        "    roles hand main\n    sec {\n        hand main : N T N\n    }\n    topology main: neighbor",
        "secc spells it `neighbour`",
    );
    has(
        "    roles hand main lid\n    sec {\n        hand main : N T N\n    }",
        "declare it: `role lid { ... }`, in this file or an included one",
    );
}

#[test]
fn every_diagnostic_points_at_its_docs_and_the_docs_are_built_in() {
    let report =
        secc::compile_str("role main {\n    hand main : N\n}\n", "x.sec").expect_err("problems");
    for d in &report.diagnostics {
        let code = d.code();
        assert_eq!(d.docs(), format!("docs/errors.md#{code}"));
        let section = secc::check::explain(&code).expect("every code is explained");
        assert!(section.starts_with(&format!("## `{code}`")), "{section}");
    }
    let shown = human(&report, Style::PLAIN);
    assert!(shown.contains(" (docs/errors.md#"), "{shown}");
}

#[test]
fn the_shipped_ontology_is_built_in_by_name() {
    let own = r#"include "secc:paper"

/// Wipe the main with a held knife's flat (a test action).
action wipe "wipe" {
    category with_main_support / hand_main_support
    uses knife
    roles hand tool main
    sec {
        hand tool          : T T T
        tool main          : N T N
        main support(main) : T T T
    }
    topology main: single neighbour
    primitives { move(main, approach) move(main, stroke) move(main, retreat) move(home) }
}
"#;
    // No file of secc's tree is read: the name resolves inside the binary, from any folder.
    let compiled = secc::compile_str(own, "/nowhere/own.sec").unwrap_or_else(|r| panic!("{r:?}"));
    let shipped = secc::compile_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ontology.sec"))
            .expect("ontology.sec"),
        "ontology.sec",
    )
    .expect("the shipped ontology compiles");
    assert_eq!(
        compiled.ontology.actions.len(),
        shipped.ontology.actions.len() + 1
    );
    assert!(compiled.ontology.actions.iter().any(|a| a.name == "wipe"));
    let report = secc::compile_str("include \"secc:papr\"\n", "own.sec").expect_err("unknown");
    assert_eq!(report.diagnostics[0].code(), "include_error");
    assert!(
        report.diagnostics[0]
            .to_string()
            .contains("it has `secc:paper`")
    );
}

#[test]
fn a_file_whose_include_does_not_parse_reports_its_syntax_error_only() {
    // Every name it meant to import would otherwise read as undeclared.
    let text = "include \"tests/data/prelude.sec\n\naction push \"push\" {\n    category basic / simple\n    roles hand main\n    sec {\n        hand main : N T N\n    }\n    primitives { move(main, approach) move(home) }\n}\n";
    let report = secc::compile_str(text, "broken_include.sec").expect_err("a syntax error");
    let codes: Vec<String> = report.diagnostics.iter().map(|d| d.code()).collect();
    assert_eq!(codes, ["syntax"], "{report:?}");
}

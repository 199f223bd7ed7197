//! The fixture folders: every `ok` file compiles without a diagnostic, every `fail` file gives
//! at least one, among them the code its name starts with. Snapshots show the input and the
//! rendered diagnostics (no colour, fixed width).

use secc::check::render::human_with;
use std::path::Path;

/// Compiles a fixture by its path relative to the crate, so includes and names are stable.
fn compile(path: &Path) -> Result<secc::Compiled, secc::check::Report> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let relative = path.strip_prefix(root).unwrap_or(path);
    let text = std::fs::read_to_string(path).expect("fixture is readable");
    std::env::set_current_dir(root).expect("crate root exists");
    secc::compile_str(&text, &relative.display().to_string())
}

#[test]
fn ok_fixtures_give_no_diagnostics() {
    insta::glob!("data/ok/*.sec", |path| {
        match compile(path) {
            Ok(compiled) => assert!(
                compiled.warnings.diagnostics.is_empty(),
                "{}: unexpected warnings:\n{}",
                path.display(),
                human_with(&compiled.warnings, false, 100)
            ),
            Err(report) => panic!(
                "{}: unexpected errors:\n{}",
                path.display(),
                human_with(&report, false, 100)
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
        let source = std::fs::read_to_string(path).unwrap_or_default();
        insta::assert_snapshot!(format!(
            "----- SOURCE -----\n{source}\n----- DIAGNOSTICS -----\n{}",
            human_with(&report, false, 100)
        ));
    });
}

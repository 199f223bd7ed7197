//! Every runtime error code has a fixture in `tests/data/errors/`: `<code>.args` holds the
//! arguments of one `secc` run (one per line, paths relative to that folder) that must fail
//! with that code, beside the inputs it names (`<code>.json`, `<code>.pcd`, ...). Each run is
//! checked twice: rendered for people (the code and its docs link, snapshot-tested) and with
//! `--error-format json` (the same code, and the place as fields). `tests/tidy.rs` checks that
//! every code has a fixture and a section in `docs/errors.md`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/errors")
}

/// Every fixture: its code and its arguments.
fn fixtures() -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = std::fs::read_dir(folder())
        .expect("tests/data/errors exists")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "args").then_some(path)
        })
        .map(|path| {
            let code = path.file_stem().unwrap().to_string_lossy().into_owned();
            let text = std::fs::read_to_string(&path).expect("readable");
            let args = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
                .map(str::to_string)
                .collect();
            (code, args)
        })
        .collect();
    out.sort();
    out
}

fn run(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_secc"))
        .args(args)
        .current_dir(folder())
        .env("NO_COLOR", "1")
        .env_remove("SECC_MAX_INPUT_BYTES")
        .output()
        .expect("secc runs")
}

/// The code as fixtures name it: `scene_invalid_json-trailing_comma` is `scene_invalid_json`.
fn code_of(fixture: &str) -> &str {
    fixture.split('-').next().unwrap_or(fixture)
}

#[test]
fn every_fixture_fails_with_its_code_for_people() {
    let fixtures = fixtures();
    let mut wrong = Vec::new();
    for (fixture, args) in &fixtures {
        let o = run(args);
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        let code = code_of(fixture);
        match o.status.code() {
            Some(0) => wrong.push(format!("{fixture}: exit 0")),
            Some(101) | None => wrong.push(format!("{fixture}: panicked or was killed:\n{stderr}")),
            _ => {}
        }
        if !stderr.contains(&format!("{code} (docs/errors.md#{code})")) {
            wrong.push(format!(
                "{fixture}: stderr does not name `{code}` with its docs:\n{stderr}"
            ));
        }
        insta::assert_snapshot!(format!("errors__{fixture}"), stderr);
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}

#[test]
fn every_fixture_fails_with_its_code_in_json() {
    let mut wrong = Vec::new();
    for (fixture, args) in fixtures() {
        // A global option: it may follow the command's own arguments.
        let mut args = args.clone();
        args.extend(["--error-format".to_string(), "json".to_string()]);
        let o = run(&args);
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        let code = code_of(&fixture);
        let error: Option<serde_json::Value> = stderr
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .find(|v| v["code"] == code);
        // The errors of reading an input have a place: its file at least.
        let placed = ["scene_", "cloud_", "bag_", "cases_"]
            .iter()
            .any(|stage| code.starts_with(stage));
        match error {
            Some(e)
                if e["code"] == code && e["severity"] == "error" && e["message"].is_string() =>
            {
                if e["docs"] != format!("docs/errors.md#{code}") {
                    wrong.push(format!("{fixture}: `docs` is not its section:\n{stderr}"));
                }
                if placed && !e["file"].is_string() {
                    wrong.push(format!("{fixture}: no `file` in the JSON error:\n{stderr}"));
                }
            }
            _ => wrong.push(format!(
                "{fixture}: no JSON error with code `{code}`:\n{stderr}"
            )),
        }
        if o.status.code().is_none_or(|c| c == 0 || c == 101) {
            wrong.push(format!(
                "{fixture}: exit {:?} with --error-format json",
                o.status.code()
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}

#[test]
fn the_examples_in_docs_errors_md_are_what_secc_prints() {
    // A section that shows a fixture's run (`Example (`tests/data/errors/F.args`)` ... `secc
    // prints:` and a code block) shows exactly its snapshot, so the page cannot drift from the
    // binary. After `cargo insta accept`, copy the new output into the section.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = std::fs::read_to_string(root.join("docs/errors.md")).expect("docs/errors.md");
    let (mut checked, mut wrong) = (0, Vec::new());
    for section in page.split("\n## `").skip(1) {
        let Some(fixture) = section
            .split("Example (`tests/data/errors/")
            .nth(1)
            .and_then(|rest| rest.split(".args`)").next())
        else {
            continue;
        };
        let Some(shown) = section
            .split("secc prints:\n\n```\n")
            .nth(1)
            .and_then(|rest| rest.split("```\n").next())
        else {
            continue;
        };
        let snapshot = root.join(format!("tests/snapshots/errors__errors__{fixture}.snap"));
        let text = std::fs::read_to_string(&snapshot).unwrap_or_default();
        let printed = text
            .splitn(3, "---\n")
            .nth(2)
            .unwrap_or_default()
            .trim_end();
        checked += 1;
        if shown.trim_end() != printed {
            wrong.push(format!(
                "docs/errors.md, `{fixture}`: shows\n{shown}\nbut secc prints\n{printed}"
            ));
        }
    }
    assert!(checked >= 50, "found only {checked} examples");
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}

//! `secc fmt`: the layout is a fixed point and never changes what a file means, over every
//! `.sec` file of the repository and a seeded corpus of mutants of `ontology.sec`; a messy
//! file with comments in every place is pinned by a snapshot; and the command's exits.

#[path = "support/rng.rs"]
mod rng;
use rng::Rng;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// What a file means: its compiled ontology with the source lines removed (formatting moves
/// them), and every diagnostic's code and message; or, when it does not compile, its
/// diagnostics.
type Meaning = Result<(Value, Vec<(String, String)>), Vec<(String, String)>>;

fn meaning(text: &str, name: &str) -> Meaning {
    let diagnostics = |r: &secc::check::Report| {
        r.diagnostics
            .iter()
            .map(|d| (d.code(), d.to_string()))
            .collect::<Vec<_>>()
    };
    match secc::compile_str(text, name) {
        Ok(compiled) => {
            let mut json = compiled.ontology.to_json();
            without_lines(&mut json);
            Ok((json, diagnostics(&compiled.warnings)))
        }
        Err(report) => Err(diagnostics(&report)),
    }
}

fn without_lines(value: &mut Value) {
    match value {
        Value::Object(map) => {
            map.remove("line");
            map.values_mut().for_each(without_lines);
        }
        Value::Array(items) => items.iter_mut().for_each(without_lines),
        _ => {}
    }
}

/// Formats `text`; when it parses, checks the result is a fixed point and means what `text`
/// means (compiled as `name`, so includes resolve as for the original). Whether it parsed.
fn formats_faithfully(text: &str, name: &str) -> bool {
    let Ok(once) = secc::format_str(text, name) else {
        return false;
    };
    let twice = secc::format_str(&once, name).expect("the formatted text parses");
    assert_eq!(once, twice, "{name}: formatting again changed it\n{once}");
    assert!(
        once.is_empty() || (once.ends_with('\n') && !once.ends_with("\n\n")),
        "{name}: not one newline at the end"
    );
    assert!(
        once.lines().all(|l| l == l.trim_end()),
        "{name}: trailing whitespace"
    );
    assert_eq!(
        meaning(&once, name),
        meaning(text, name),
        "{name}: formatting changed its meaning\n--- before\n{text}\n--- after\n{once}"
    );
    // Every comment survives, in order.
    assert_eq!(
        comments(&once),
        comments(text),
        "{name}: a comment moved or was lost"
    );
    true
}

/// The text of every `//` comment and doc comment, trimmed, in order (a rough scan: good
/// enough for files whose strings hold no `//`).
fn comments(text: &str) -> Vec<&str> {
    text.lines()
        .filter_map(|l| l.find("//").map(|i| l[i..].trim_end()))
        .collect()
}

fn sec_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if path.is_dir() {
            if name != "target" && name != ".git" {
                sec_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "sec") {
            out.push(path);
        }
    }
}

#[test]
fn every_sec_file_of_the_repository_formats_faithfully() {
    let mut files = Vec::new();
    sec_files(Path::new(ROOT), &mut files);
    files.sort();
    assert!(files.len() >= 44, "found only {files:?}");
    let (mut parsed, mut compiled) = (0, 0);
    for path in &files {
        // `not_utf8.sec` is not text: the reader refuses it before the formatter sees it.
        let Ok(text) = std::fs::read_to_string(path) else {
            assert!(secc::format_path(path).is_err());
            continue;
        };
        let name = path.display().to_string();
        parsed += usize::from(formats_faithfully(&text, &name));
        compiled += usize::from(secc::compile_str(&text, &name).is_ok());
    }
    eprintln!(
        "{} .sec files: {parsed} parsed and formatted faithfully, {compiled} of them compile",
        files.len()
    );
    assert!(
        parsed >= 40,
        "only {parsed} of {} files parsed",
        files.len()
    );
}

#[test]
fn the_shipped_ontology_and_examples_are_formatted() {
    for file in [
        "ontology.sec",
        "examples/ontologies/kitchen.sec",
        "tests/data/prelude.sec",
        "tests/data/ok/minimal.sec",
        "tests/data/ok/prelude_alone.sec",
        "tests/data/ok/put_on_top.sec",
        "tests/data/ok/vetoes_and_tools.sec",
    ] {
        let formatted = secc::format_path(&Path::new(ROOT).join(file)).expect(file);
        assert!(formatted.is_formatted(), "{file} is not formatted");
    }
}

/// One seeded line-level edit of `lines`: the edits an author makes (a line deleted or
/// duplicated, blank lines and spaces added or removed, a comment written or moved).
fn edit(lines: &mut Vec<String>, rng: &mut Rng) {
    if lines.is_empty() {
        return;
    }
    let at = rng.below(lines.len());
    match rng.below(7) {
        0 => {
            lines.remove(at);
        }
        1 => {
            let line = lines[at].clone();
            lines.insert(at, line);
        }
        2 => lines.insert(at, " \t".repeat(rng.below(3))),
        3 => {
            // Spaces or a line break at a random place inside the line.
            let line = &mut lines[at];
            let cut = rng.below(line.len() + 1);
            if line.is_char_boundary(cut) {
                let insert = [" ", "  ", "\t", "\n", "\n\n"][rng.below(5)];
                line.insert_str(cut, insert);
            }
        }
        4 => {
            // One whitespace character less (a run of spaces shrinks, two lines join).
            let line = &mut lines[at];
            if let Some(i) = line.find([' ', '\t']) {
                line.remove(i);
            } else if at + 1 < lines.len() {
                let next = lines.remove(at + 1);
                lines[at].push_str(&next);
            }
        }
        5 => {
            let comment = ["// own line", "   // indented", "//"][rng.below(3)];
            if rng.below(2) == 0 {
                lines.insert(at, comment.to_string());
            } else {
                lines[at].push_str(&format!(" {comment}"));
            }
        }
        _ => {
            // Move a comment line elsewhere.
            if let Some(from) = (0..lines.len())
                .map(|i| (at + i) % lines.len())
                .find(|&i| lines[i].trim_start().starts_with("// "))
            {
                let comment = lines.remove(from);
                let to = rng.below(lines.len() + 1);
                lines.insert(to, comment);
            }
        }
    }
}

/// How many mutants the seeded test checks, and the most edits each gets: about three
/// thousand edits in all, a few seconds on two cores in a debug build.
const MUTANTS: usize = 800;
const EDITS: usize = 6;

#[test]
fn seeded_mutants_of_the_ontology_format_faithfully() {
    use rayon::prelude::*;
    let text = std::fs::read_to_string(Path::new(ROOT).join("ontology.sec")).expect("ontology");
    let original: Vec<String> = text.lines().map(String::from).collect();
    // The mutants are made in order from one seed, so every run checks the same ones.
    let mut rng = Rng(0xF0_4A77);
    let mutants: Vec<String> = (0..MUTANTS)
        .map(|_| {
            let mut lines = original.clone();
            for _ in 0..1 + rng.below(EDITS) {
                edit(&mut lines, &mut rng);
            }
            lines.join("\n")
        })
        .collect();
    let started = std::time::Instant::now();
    // Compiled under the real name so nothing depends on the current folder.
    let parsed: usize = mutants
        .par_iter()
        .map(|m| usize::from(formats_faithfully(m, "ontology.sec")))
        .sum();
    eprintln!(
        "{parsed} of {MUTANTS} mutants parsed and formatted faithfully in {:.1?}",
        started.elapsed()
    );
    assert!(
        parsed > MUTANTS / 3,
        "only {parsed} of {MUTANTS} mutants parsed"
    );
}

/// A file laid out badly on purpose, with a comment in every place one can stand.
const MESSY: &str = "//! The file's doc.   \n\
//! Second line.\n\
// after the file doc\n\
include   \"other.sec\"   // trailing an include\n\
\n\
\n\
\n\
// before a role\n\
/// The role's doc.   \n\
// between doc and role\n\
role primary{main   primary:starts T,becomes N // trailing a rule\n\
  // before the closing brace\n\
}   // after the role\n\
role hand robot\n\
role support( of ) { of   support(of):always T }\n\
role empty {}\n\
property   liquid // trailing a property\n\
tool knife\n\
category   with_main_support{ /// A sub-category's doc.\n\
hand_main_support // trailing a sub-category\n\
\n\
\n\
with_primary }\n\
/// An action.\n\
action put_on_top   \"put on top\"{   // trailing the opening brace\n\
\t// first in the block\n\
category without_main_support/primary_supports_secondary\n\
\n\
\n\
  roles   hand main  primary secondary\n\
sec {   // trailing sec's brace\n\
hand main : N T T T N\n\
    // between rows\n\
main primary   :T T N N N    // trailing a row\n\
main secondary: N N N T T\n\
support(main) main : T T T T T\n\
// last in the sec block\n\
}\n\
require touching(main, primary),   // inside a joined list\n\
   not touching( main , secondary ),\n\
   primary != support(main)   \n\
topology   main :single   neighbour\n\
needs liquid(main) ,container( support(main) )\n\
forbids cover(main),\n\
  rigid(main) // trailing a list that ends here\n\
uses knife\n\
primitives { move(main, approach) grasp(main) move(main, lift) move(secondary, place_on_top) release(main) move(main, retreat) move(home) }\n\
primitives{move(home)}\n\
primitives { grasp(main) // trailing a primitive\n\
release(main) }\n\
// after the last clause\n\
}\n\
\n\
\n\
// at the end of the file\n\
\n";

#[test]
fn a_messy_file_in_the_canonical_layout() {
    assert!(formats_faithfully(MESSY, "messy.sec"));
    let formatted = secc::format_str(MESSY, "messy.sec").expect("parses");
    insta::assert_snapshot!(formatted);
}

#[test]
fn a_syntax_error_is_reported_as_compiling_reports_it() {
    let text = "action a \"a\" { sec { main primary T T } }\nrole r { a b c }\n";
    let formatted = secc::format_str(text, "bad.sec").expect_err("does not parse");
    let compiled = secc::compile_str(text, "bad.sec").expect_err("does not parse");
    let all = |r: &secc::check::Report| {
        r.diagnostics
            .iter()
            .map(|d| format!("{} {d} {}", d.code(), d.offset()))
            .collect::<Vec<_>>()
    };
    assert_eq!(all(&formatted), all(&compiled));
    assert_eq!(formatted.diagnostics.len(), 2);
}

fn secc(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_secc"))
        .args(args)
        .current_dir(ROOT)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("secc runs");
    if let Some(mut input) = child.stdin.take() {
        use std::io::Write as _;
        input
            .write_all(stdin.unwrap_or("").as_bytes())
            .expect("stdin");
    }
    child.wait_with_output().expect("secc ends")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("secc-fmt-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

const UNFORMATTED: &str = "role primary{main primary:starts T,becomes N}\n";
const FORMATTED: &str = "role primary {\n    main primary : starts T, becomes N\n}\n";

#[test]
fn check_passes_a_formatted_file_and_fails_an_unformatted_one() {
    let ok = secc(&["fmt", "--check", "ontology.sec"], None);
    assert_eq!(ok.status.code(), Some(0), "{ok:?}");
    assert!(ok.stderr.is_empty() && ok.stdout.is_empty(), "{ok:?}");

    let path = temp_dir("check").join("messy.sec");
    std::fs::write(&path, UNFORMATTED).expect("write");
    let name = path.display().to_string();
    let bad = secc(&["fmt", "--check", "ontology.sec", &name], None);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains(&format!("× {name}: not formatted")) && err.contains("cli_not_formatted"),
        "{err}"
    );
    assert!(
        err.contains("-role primary{main primary:starts T,becomes N}")
            && err.contains("+role primary {"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        UNFORMATTED,
        "--check writes nothing"
    );
}

#[test]
fn fmt_rewrites_in_place_only_what_changed() {
    let dir = temp_dir("in-place");
    let (messy, tidy) = (dir.join("messy.sec"), dir.join("tidy.sec"));
    std::fs::write(&messy, UNFORMATTED).expect("write");
    std::fs::write(&tidy, FORMATTED).expect("write");
    let before = std::fs::metadata(&tidy).and_then(|m| m.modified()).ok();
    let o = secc(
        &[
            "fmt",
            &messy.display().to_string(),
            &tidy.display().to_string(),
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert_eq!(std::fs::read_to_string(&messy).expect("read"), FORMATTED);
    assert_eq!(
        std::fs::metadata(&tidy).and_then(|m| m.modified()).ok(),
        before
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("formatted 1 of 2 file(s)"));
    // No temporary file is left beside them.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn fmt_reads_standard_input_and_writes_standard_output() {
    let o = secc(&["fmt", "-"], Some(UNFORMATTED));
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert_eq!(String::from_utf8_lossy(&o.stdout), FORMATTED);
    let check = secc(&["fmt", "--check", "-"], Some(UNFORMATTED));
    assert_eq!(check.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&check.stderr).contains("× <stdin>: not formatted"));
    assert!(check.stdout.is_empty());
}

#[test]
fn fmt_reports_syntax_errors_as_check_does_and_unreadable_files_with_2() {
    let o = secc(&["fmt", "tests/data/fail/syntax.sec"], None);
    assert_eq!(o.status.code(), Some(1));
    let check = secc(&["check", "tests/data/fail/syntax.sec"], None);
    let rendered = String::from_utf8_lossy(&check.stderr);
    let diagnostics = rendered
        .rsplit_once("checked")
        .map_or(&*rendered, |(d, _)| d);
    assert_eq!(String::from_utf8_lossy(&o.stderr), diagnostics);
    assert_eq!(secc(&["fmt", "no_such.sec"], None).status.code(), Some(2));
    assert_eq!(secc(&["fmt"], None).status.code(), Some(2));
}

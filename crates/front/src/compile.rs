//! The front end's driver: source text (and its includes) -> [`Ontology`] or a [`Report`].

use crate::check::{self, CheckError, Diagnostic, Report, SourceFile};
use crate::syntax;
use secc_model::ontology::Ontology;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Compiles an ontology from its text. `file_name` names it in diagnostics; `include` paths are
/// resolved relative to it on disk.
///
/// On success the ontology comes with the warnings (if any); on failure the report holds every
/// error and warning.
pub fn compile_str(source: &str, file_name: &str) -> Result<Compiled, Report> {
    let mut files = Vec::new();
    let mut diagnostics = Vec::new();
    load(
        SourceFile::new(file_name, source),
        Broken::Skip,
        &mut files,
        &mut diagnostics,
    );
    let parsed_ok = diagnostics.is_empty();
    let (ontology, mut checked) = check::check(&files);
    if !parsed_ok {
        without_echoes_of_syntax_errors(&mut checked, &files);
    }
    diagnostics.append(&mut checked);
    // An empty file (or `/dev/null`) would otherwise pass as "no problems".
    let empty = ontology
        .as_ref()
        .is_some_and(|o| o.roles.is_empty() && o.actions.is_empty());
    if parsed_ok && empty {
        let root = SourceFile::new(file_name, source);
        let span = (0, 0).into();
        diagnostics.push(Diagnostic::new(&root, CheckError::EmptyOntology { span }));
    }
    // A large syntax tree is millions of small allocations: free it on a pool thread rather
    // than make the caller wait for it (a small one is quicker to free here).
    if source.len() >= 1 << 20 {
        rayon::spawn(move || drop(files));
    }
    match ontology {
        Some(ontology) if parsed_ok => Ok(Compiled {
            ontology,
            warnings: Report { diagnostics },
        }),
        _ => Err(Report { diagnostics }),
    }
}

/// Compiles an ontology file.
pub fn compile_path(path: &Path) -> Result<Compiled, Report> {
    let text = read_source(path)?;
    compile_str(&text, &path.display().to_string())
}

/// The text of an ontology file, or the report of why it cannot be read (missing, too large,
/// not UTF-8), as `secc check` shows it. Shared by compiling and formatting.
pub(crate) fn read_source(path: &Path) -> Result<String, Report> {
    let name = path.display().to_string();
    secc_model::limits::read_text(path, secc_model::limits::ONTOLOGY).map_err(|e| {
        // Bad UTF-8 is shown in the text (as U+FFFD), so the label and `--format json`
        // carry its true line and column.
        let (file, error) = match secc_model::limits::not_utf8(&e) {
            Some(bad) => (
                SourceFile::new(name.clone(), bad.lossy.clone()),
                CheckError::NotUtf8 {
                    path: name,
                    byte: bad.byte,
                    offset: bad.offset,
                    span: (bad.offset, '\u{FFFD}'.len_utf8()).into(),
                },
            ),
            None => (
                SourceFile::new(name.clone(), String::new()),
                CheckError::Unreadable {
                    path: name,
                    reason: e.to_string(),
                    hint: secc_model::limits::hint(&e),
                },
            ),
        };
        Report {
            diagnostics: vec![Diagnostic::new(&file, error)],
        }
    })
}

/// A compiled ontology and the warnings its source gave.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The ontology.
    pub ontology: Ontology,
    /// Warnings (never errors).
    pub warnings: Report,
}

/// How an `include` names an ontology built into secc rather than a file: `include "secc:paper"`.
/// A URI-like scheme, as `std:` or `node:` are elsewhere: no file path starts so, on any system.
pub const BUILTIN_PREFIX: &str = "secc:";

/// The ontologies built into the binary, by name: `paper` is the shipped `ontology.sec`, so a
/// user file can extend it without a checkout of secc.
pub const BUILTIN: [(&str, &str); 1] = [("paper", include_str!("../../../ontology.sec"))];

/// The text of the built-in ontology `name` (`paper`).
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// The files of an ontology as an editor needs them: the root from its text, its includes from
/// disk (as [`compile_str`] reads them), included files first, the root last. A file with
/// syntax errors is kept with what parsed of it, and its includes are followed, so an editor
/// can still look names up while a declaration is half typed.
pub(crate) fn load_for_editor(
    source: &str,
    file_name: &str,
) -> Vec<(SourceFile, syntax::ast::File)> {
    let mut files = Vec::new();
    load(
        SourceFile::new(file_name, source),
        Broken::Keep,
        &mut files,
        &mut Vec::new(),
    );
    files
}

/// What [`load`] does with a file whose `include` did not parse.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Broken {
    /// Leave it out: checking it would report every name it meant to import as undeclared.
    Skip,
    /// Keep what parsed (an editor's index).
    Keep,
}

/// The path an `include` in file `including` names: relative to that file, `..` resolved.
pub(crate) fn include_path(including: &str, include: &str) -> PathBuf {
    let here = Path::new(including);
    normalize(&here.parent().unwrap_or(Path::new("")).join(include))
}

/// A file being loaded: its syntax tree and the next of its includes to follow.
struct Open {
    file: SourceFile,
    ast: syntax::ast::File,
    canonical: PathBuf,
    next_include: usize,
}

/// Parses a file and, first, the files it includes (depth first, each once).
///
/// The walk keeps its own stack rather than recursing, and remembers files by canonical path in
/// sets, so a chain of thousands of includes costs one `canonicalize` per file and cannot
/// overflow the thread's stack.
fn load(
    root: SourceFile,
    broken: Broken,
    files: &mut Vec<(SourceFile, syntax::ast::File)>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let canonical = |path: &Path| path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    // Every file reached so far (open, loaded, or broken), and those on the stack now.
    let mut reached: HashSet<PathBuf> = HashSet::new();
    let mut on_stack: HashSet<PathBuf> = HashSet::new();
    let mut stack: Vec<Open> = Vec::new();
    let root_path = canonical(Path::new(&root.name));
    reached.insert(root_path.clone());
    if let Some(open) = parse_file(root, root_path, broken, diagnostics) {
        on_stack.insert(open.canonical.clone());
        stack.push(open);
    }
    while let Some(top) = stack.last_mut() {
        let Some(include) = top.ast.includes.get(top.next_include) else {
            let done = stack.pop().expect("the loop saw a top");
            on_stack.remove(&done.canonical);
            files.push((done.file, done.ast));
            continue;
        };
        top.next_include += 1;
        if let Some(name) = include.path.strip_prefix(BUILTIN_PREFIX) {
            let target = PathBuf::from(&include.path);
            if !reached.insert(target.clone()) {
                continue;
            }
            match builtin(name) {
                Some(text) => {
                    let file = SourceFile::new(include.path.clone(), text);
                    if let Some(open) = parse_file(file, target, broken, diagnostics) {
                        on_stack.insert(open.canonical.clone());
                        stack.push(open);
                    }
                }
                None => {
                    let known: Vec<String> = BUILTIN
                        .iter()
                        .map(|(n, _)| format!("`{BUILTIN_PREFIX}{n}`"))
                        .collect();
                    let error = CheckError::Include {
                        path: include.path.clone(),
                        reason: format!(
                            "secc has no built-in ontology `{name}`; it has {}",
                            known.join(", ")
                        ),
                        span: (include.span.start, include.span.len()).into(),
                    };
                    diagnostics.push(Diagnostic::new(&top.file, error));
                }
            }
            continue;
        }
        let path = include_path(&top.file.name, &include.path);
        let span = (include.span.start, include.span.len()).into();
        let target = canonical(&path);
        if on_stack.contains(&target) {
            let error = CheckError::Include {
                path: include.path.clone(),
                reason: "it includes this file back".into(),
                span,
            };
            diagnostics.push(Diagnostic::new(&top.file, error));
            continue;
        }
        if reached.contains(&target) {
            continue;
        }
        match secc_model::limits::read_text(&path, secc_model::limits::ONTOLOGY) {
            Ok(text) => {
                // Only a file that was read counts as reached: each include of an unreadable
                // one is reported where it stands.
                reached.insert(target.clone());
                let file = SourceFile::new(path.display().to_string(), text);
                if let Some(open) = parse_file(file, target, broken, diagnostics) {
                    on_stack.insert(open.canonical.clone());
                    stack.push(open);
                }
            }
            Err(e) => {
                let error = CheckError::Include {
                    path: include.path.clone(),
                    reason: e.to_string(),
                    span,
                };
                diagnostics.push(Diagnostic::new(&top.file, error));
            }
        }
    }
}

/// Parses one file, reporting its syntax errors. A file with syntax errors is still checked
/// (every problem in one run), without the declarations that did not parse; only a file whose
/// `include` did not parse is left out (unless `broken` keeps it), since every name it meant to
/// import would read as undeclared.
fn parse_file(
    file: SourceFile,
    canonical: PathBuf,
    broken: Broken,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Open> {
    let (ast, errors) = syntax::parse_recovering(&file.text);
    diagnostics.extend(syntax_diagnostics(&file, errors));
    (!ast.broken_include || broken == Broken::Keep).then_some(Open {
        file,
        ast,
        canonical,
        next_include: 0,
    })
}

/// Drops what the checker says only because declarations did not parse: uses of their names
/// (`unknown role `wipe``), and `unused_role` (a role used only by a broken action looks unused).
fn without_echoes_of_syntax_errors(
    diagnostics: &mut Vec<Diagnostic>,
    files: &[(SourceFile, syntax::ast::File)],
) {
    let broken: HashSet<&str> = files
        .iter()
        .flat_map(|(_, ast)| ast.broken.iter().map(String::as_str))
        .collect();
    diagnostics.retain(|d| match &d.error {
        CheckError::UnknownName { name, .. } => !broken.contains(name.as_str()),
        CheckError::UnusedRole { .. } => false,
        _ => true,
    });
}

/// The diagnostics of a file's syntax errors, as every command reports them.
pub(crate) fn syntax_diagnostics(
    file: &SourceFile,
    errors: Vec<syntax::SyntaxError>,
) -> Vec<Diagnostic> {
    errors
        .into_iter()
        .map(|e| {
            let help = e.help.clone().or_else(|| {
                (!e.expected.is_empty()).then(|| "see docs/language.md for the grammar".to_string())
            });
            let error = CheckError::Syntax {
                message: e.message(),
                span: (e.span.start, e.span.len()).into(),
                help,
            };
            Diagnostic::new(file, error)
        })
        .collect()
}

/// `a/b/../c` -> `a/c`, without touching the disk, so diagnostics name files the way a person
/// would write them.
fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

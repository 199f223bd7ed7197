//! The front end's driver: source text (and its includes) -> [`Ontology`] or a [`Report`].

use crate::check::{self, CheckError, Diagnostic, Report, SourceFile};
use crate::syntax;
use secc_model::ontology::Ontology;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Where the files an ontology `include`s are read from. An include's path is relative to the
/// file that names it (`file_name` for the root); this says what that relative path is then
/// relative to.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Includes<'a> {
    /// The file system, relative paths from the working directory (what `secc check` does).
    Disk,
    /// The file system, relative paths from this directory: the working directory is never
    /// consulted (tests, build tools, a server compiling several projects).
    Under(&'a Path),
    /// Only these texts, by path as the includes name them after resolution (`a/b.sec`);
    /// nothing is read from disk (an editor's unsaved buffers, generated ontologies).
    Memory(&'a std::collections::BTreeMap<PathBuf, String>),
}

impl Includes<'_> {
    /// The text of the file at `path` (an include's path, resolved against its includer).
    fn read(&self, path: &Path) -> std::io::Result<String> {
        let limit = secc_model::limits::ONTOLOGY;
        match self {
            Includes::Disk => secc_model::limits::read_text(path, limit),
            Includes::Under(dir) => secc_model::limits::read_text(&dir.join(path), limit),
            Includes::Memory(texts) => texts.get(path).cloned().ok_or_else(|| {
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such file among the given texts",
                )
            }),
        }
    }

    /// The identity of the file at `path`, so a file reached twice is loaded once: its
    /// canonical path on disk, the path itself in memory.
    fn canonical(&self, path: &Path) -> PathBuf {
        let on_disk = match self {
            Includes::Disk => path.to_path_buf(),
            Includes::Under(dir) => dir.join(path),
            Includes::Memory(_) => return path.to_path_buf(),
        };
        on_disk.canonicalize().unwrap_or(on_disk)
    }
}

/// Compiles an ontology from its text. `file_name` names it in diagnostics; `include` paths are
/// resolved relative to it on disk, from the working directory ([`compile_str_with`] chooses).
///
/// On success the ontology comes with the warnings (if any); on failure the report holds every
/// error and warning.
pub fn compile_str(source: &str, file_name: &str) -> Result<Compiled, Report> {
    compile_str_with(source, file_name, Includes::Disk)
}

/// [`compile_str`], reading `include`d files from `includes`.
pub fn compile_str_with(
    source: &str,
    file_name: &str,
    includes: Includes<'_>,
) -> Result<Compiled, Report> {
    let mut files = Vec::new();
    let mut diagnostics = Vec::new();
    load(
        SourceFile::new(file_name, source),
        Broken::Skip,
        includes,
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
        Includes::Disk,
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
    includes: Includes<'_>,
    files: &mut Vec<(SourceFile, syntax::ast::File)>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let canonical = |path: &Path| includes.canonical(path);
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
        match includes.read(&path) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    const PRELUDE: &str = "role hand robot {\n    hand * : starts N, ends N\n}\nrole main {\n    hand main : starts N, ends N, once T\n}\n";

    #[test]
    fn includes_from_memory_never_touch_the_disk() {
        let mut texts = BTreeMap::new();
        texts.insert(PathBuf::from("lib/prelude.sec"), PRELUDE.to_string());
        let root = "include \"prelude.sec\"\n";
        let compiled = compile_str_with(root, "lib/root.sec", Includes::Memory(&texts))
            .unwrap_or_else(|r| panic!("{r}"));
        assert_eq!(compiled.ontology.roles.len(), 2);
        // The same include from disk does not exist (relative to the working directory).
        let report = compile_str_with(root, "lib/root.sec", Includes::Disk).unwrap_err();
        assert!(report.to_string().contains("prelude.sec"), "{report}");
    }

    #[test]
    fn includes_under_a_directory_ignore_the_working_directory() {
        let dir = std::env::temp_dir().join(format!("secc-includes-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("lib")).expect("temp dir");
        std::fs::write(dir.join("lib/prelude.sec"), PRELUDE).expect("write");
        let result = compile_str_with(
            "include \"prelude.sec\"\n",
            "lib/root.sec",
            Includes::Under(&dir),
        );
        let _ = std::fs::remove_dir_all(&dir);
        let compiled = result.unwrap_or_else(|r| panic!("{r}"));
        assert_eq!(compiled.ontology.roles.len(), 2);
    }
}

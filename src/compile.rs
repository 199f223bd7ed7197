//! The front end's driver: source text (and its includes) -> [`Ontology`] or a [`Report`].

use crate::check::{self, CheckError, Diagnostic, Report, SourceFile};
use crate::ontology::Ontology;
use crate::syntax;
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
        &mut Vec::new(),
        &mut files,
        &mut diagnostics,
    );
    let parsed_ok = diagnostics.is_empty();
    let (ontology, mut checked) = check::check(&files);
    diagnostics.append(&mut checked);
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
    let name = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => compile_str(&text, &name),
        Err(e) => {
            let file = SourceFile::new(name.clone(), String::new());
            let error = CheckError::Unreadable {
                path: name,
                reason: e.to_string(),
            };
            Err(Report {
                diagnostics: vec![Diagnostic::new(&file, error)],
            })
        }
    }
}

/// A compiled ontology and the warnings its source gave.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The ontology.
    pub ontology: Ontology,
    /// Warnings (never errors).
    pub warnings: Report,
}

/// Parses a file and, first, the files it includes (depth first, each once).
fn load(
    file: SourceFile,
    stack: &mut Vec<PathBuf>,
    files: &mut Vec<(SourceFile, syntax::ast::File)>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let (ast, errors) = syntax::parse_recovering(&file.text);
    if !errors.is_empty() {
        // Checking a file with syntax errors would report names the broken declarations
        // failed to declare: report the syntax errors only.
        for e in errors {
            let help = (!e.expected.is_empty())
                .then(|| "see docs/language.md for the grammar".to_string());
            let error = CheckError::Syntax {
                message: e.message(),
                span: (e.span.start, e.span.len()).into(),
                help,
            };
            diagnostics.push(Diagnostic::new(&file, error));
        }
        return;
    }
    let here = PathBuf::from(&file.name);
    stack.push(here.clone());
    for include in &ast.includes {
        let path = normalize(&here.parent().unwrap_or(Path::new("")).join(&include.path));
        let span = (include.span.start, include.span.len()).into();
        let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
        let cycle = stack
            .iter()
            .any(|p| p.canonicalize().unwrap_or_else(|_| p.clone()) == canonical);
        let seen = files
            .iter()
            .any(|(f, _)| Path::new(&f.name).canonicalize().ok().as_ref() == Some(&canonical));
        if cycle {
            let error = CheckError::Include {
                path: include.path.clone(),
                reason: "it includes this file back".into(),
                span,
            };
            diagnostics.push(Diagnostic::new(&file, error));
            continue;
        }
        if seen {
            continue;
        }
        match std::fs::read_to_string(&path) {
            Ok(text) => load(
                SourceFile::new(path.display().to_string(), text),
                stack,
                files,
                diagnostics,
            ),
            Err(e) => {
                let error = CheckError::Include {
                    path: include.path.clone(),
                    reason: e.to_string(),
                    span,
                };
                diagnostics.push(Diagnostic::new(&file, error));
            }
        }
    }
    stack.pop();
    files.push((file, ast));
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

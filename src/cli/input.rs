//! What several subcommands read: scenes (scene files, later point clouds) and ontologies, with
//! their errors rendered and mapped to exit codes in one place.

use super::Exit;
use secc::Ontology;
use secc::scene::Scene;
use std::path::Path;

/// Prints any error with miette's renderer (the runtime errors are diagnostics too).
pub fn report(error: &dyn miette::Diagnostic) {
    let mut out = String::new();
    let handler = miette::GraphicalReportHandler::new_themed(theme()).with_width(100);
    if handler.render_report(&mut out, error).is_err() {
        out = format!("error: {error}\n");
    }
    eprint!("{out}");
}

fn theme() -> miette::GraphicalTheme {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none() {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    }
}

/// Reads a scene file, or says why not (exit 2).
pub fn scene(path: &Path) -> Result<Scene, Exit> {
    Scene::from_path(path).map_err(|e| {
        report(&e);
        Exit::Usage
    })
}

/// The shipped ontology, or a user's file compiled now; one that fails `secc check` is exit 2.
pub fn ontology(path: Option<&Path>) -> Result<std::borrow::Cow<'static, Ontology>, Exit> {
    let Some(path) = path else {
        return Ok(std::borrow::Cow::Borrowed(Ontology::builtin()));
    };
    match secc::compile_path(path) {
        Ok(compiled) => Ok(std::borrow::Cow::Owned(compiled.ontology)),
        Err(diagnostics) => {
            eprint!("{}", secc::check::render::human(&diagnostics));
            eprintln!(
                "error: the ontology `{}` does not pass `secc check` ({} error(s))",
                path.display(),
                diagnostics.error_count()
            );
            Err(Exit::Usage)
        }
    }
}

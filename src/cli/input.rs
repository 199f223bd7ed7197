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

/// Options for reading point clouds, shared by every command that takes a scene.
#[derive(clap::Args, Debug, Default)]
pub struct CloudArgs {
    /// Names for the labels of a point cloud: a JSON file `{"1": "apple", "2": "table"}`;
    /// unnamed labels are called `label_<n>`.
    #[arg(long)]
    pub labels: Option<std::path::PathBuf>,
    /// The PLY vertex property that holds the segment label.
    #[arg(long)]
    pub label_field: Option<String>,
}

/// `did you mean `x`?` or the list of ids.
pub fn did_you_mean(word: &str, ids: &[&str]) -> String {
    let best = ids
        .iter()
        .map(|id| (strsim::osa_distance(word, id), *id))
        .filter(|(d, _)| *d <= (word.chars().count() / 3).max(1))
        .min();
    match best {
        Some((_, id)) => format!("did you mean `{id}`?"),
        None => format!("the objects are: {}", ids.join(", ")),
    }
}

/// Whether a path names a point cloud (by its extension).
pub fn is_cloud(path: &Path) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("pcd" | "ply"))
}

/// Every object's id with its points.
pub type ObjectPoints = Vec<(String, Vec<nalgebra::Point3<f64>>)>;

/// The points of every object of a labelled cloud, named by `--labels`, in label order.
pub fn object_points(path: &Path, args: &CloudArgs) -> Result<ObjectPoints, Exit> {
    if !is_cloud(path) {
        eprintln!(
            "error: `{}` is not a point cloud: give a `.pcd` or `.ply` file",
            path.display()
        );
        return Err(Exit::Usage);
    }
    let cloud = secc::cloud::read_path(path, args.label_field.as_deref()).map_err(|e| {
        report(&e);
        Exit::Usage
    })?;
    let names = match &args.labels {
        Some(p) => secc::cloud::LabelNames::from_path(p).map_err(|e| {
            report(&e);
            Exit::Usage
        })?,
        None => secc::cloud::LabelNames::default(),
    };
    names
        .check_segments(&cloud, &path.display().to_string())
        .map_err(|e| {
            report(&e);
            Exit::Usage
        })?;
    if cloud.skipped_non_finite > 0 {
        eprintln!(
            "warning: `{}`: skipped {} point(s) with NaN or infinite coordinates",
            path.display(),
            cloud.skipped_non_finite
        );
    }
    Ok(cloud
        .segments()
        .into_iter()
        .map(|(label, points)| (names.name(label), points))
        .collect())
}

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

/// Reads a scene: a scene file, or a labelled point cloud (`.pcd`, `.ply`) whose touch graph is
/// derived from its segments. Says why not and gives exit 2.
pub fn scene(path: &Path, cloud: &CloudArgs) -> Result<Scene, Exit> {
    scene_with(path, cloud, false)
}

/// [`scene`], giving the objects of a cloud their convex hulls as shapes when `shapes` (the
/// planner needs them; the touch graph does not).
pub fn scene_with(path: &Path, cloud: &CloudArgs, shapes: bool) -> Result<Scene, Exit> {
    let fail = |e: &dyn miette::Diagnostic| {
        report(e);
        Exit::Usage
    };
    if !is_cloud(path) {
        return Scene::from_path(path).map_err(|e| fail(&e));
    }
    let (points, names) = read_cloud(path, cloud)?;
    let options = secc::scene::CloudOptions {
        name: path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("cloud")
            .to_string(),
        up: cloud.up_vector()?,
        shapes,
        ..secc::scene::CloudOptions::default()
    };
    Scene::from_cloud(&points, &names, &options).map_err(|e| fail(&e))
}

fn read_cloud(
    path: &Path,
    args: &CloudArgs,
) -> Result<(secc::cloud::LabelledCloud, secc::cloud::LabelNames), Exit> {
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
    for warning in &cloud.warnings {
        eprintln!("warning: {warning}");
    }
    if cloud.skipped_non_finite > 0 {
        eprintln!(
            "warning: `{}`: skipped {} point(s) with NaN or infinite coordinates",
            path.display(),
            cloud.skipped_non_finite
        );
    }
    Ok((cloud, names))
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
    /// The vertex property (PLY) or field (PCD) that holds the segment label.
    #[arg(long)]
    pub label_field: Option<String>,
    /// The cloud's up direction, `x,y,z` or an axis such as `-y` (default `+z`): a support lies
    /// below what it holds.
    #[arg(long, allow_hyphen_values = true)]
    pub up: Option<String>,
}

impl CloudArgs {
    /// `--up` as a vector (`0,0,1`, `-y`, ...), or exit 2 with the reason.
    pub fn up_vector(&self) -> Result<nalgebra::Vector3<f64>, Exit> {
        match &self.up {
            None => Ok(nalgebra::Vector3::z()),
            Some(text) => secc::scene::CloudOptions::parse_up(text).map_err(|e| {
                report(&e);
                Exit::Usage
            }),
        }
    }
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

/// The points of every object: the segments of a labelled cloud (named by `--labels`, in label
/// order), or points sampled from the shapes of a scene file (in file order).
pub fn object_points(path: &Path, args: &CloudArgs) -> Result<ObjectPoints, Exit> {
    if is_cloud(path) {
        let (cloud, names) = read_cloud(path, args)?;
        return Ok(cloud
            .segments()
            .into_iter()
            .map(|(label, points)| (names.name(label), points))
            .collect());
    }
    let scene = scene(path, args)?;
    if !scene.has_geometry() {
        eprintln!(
            "error: `{}` gives no shapes, so there are no points to reason about",
            path.display()
        );
        eprintln!(
            "  help: give every object a `shape` and a `pose` (docs/scenes.md), or a labelled `.pcd`/`.ply` cloud"
        );
        return Err(Exit::Usage);
    }
    // 5 mm between samples: finer than the reasoner's 7.5 mm voxels; a fixed seed keeps it
    // deterministic.
    let cloud = scene.sample_cloud(0.005, 1).map_err(|e| {
        report(&e);
        Exit::Usage
    })?;
    let mut segments = cloud.segments();
    Ok(scene
        .indices()
        .map(|o| {
            let points = segments.remove(&(o.0 + 1)).unwrap_or_default();
            (scene.id(o).to_string(), points)
        })
        .collect())
}

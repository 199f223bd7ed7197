//! What several subcommands read: scenes (scene files, later point clouds) and ontologies, with
//! their errors rendered and mapped to exit codes in one place.

use super::Exit;
use super::error::{CliError, Failure, fail_all};
use super::output;
use secc::Ontology;
use secc::scene::Scene;
use std::path::Path;

/// Reports an error through the CLI's one renderer; the exit code it calls for.
pub fn fail<E: Failure>(error: &E) -> Exit {
    super::error::fail(error)
}

/// [`fail`] for an error of reading the input `file` (its place, when it gives none).
pub fn fail_in<E: Failure>(error: &E, file: &(impl std::fmt::Display + ?Sized)) -> Exit {
    super::error::fail_in(error, &file.to_string())
}

/// Reads a scene: a scene file, or a point cloud (`.pcd`, `.ply`; labelled, or raw with
/// `--segment`) whose touch graph is derived from its segments. Says why not and gives exit 2.
pub fn scene(path: &Path, cloud: &CloudArgs) -> Result<Scene, Exit> {
    scene_with(path, cloud, false)
}

/// [`scene`], giving the objects of a cloud their convex hulls as shapes when `shapes` (the
/// planner needs them; the touch graph does not).
pub fn scene_with(path: &Path, cloud: &CloudArgs, shapes: bool) -> Result<Scene, Exit> {
    if !is_cloud(path) {
        return scene_file(path, cloud);
    }
    let loaded = load_cloud(path, cloud)?;
    cloud_scene(path, &loaded, shapes)
}

/// The scene (with shapes) turned so that its up is +z, and the turn (scene frame to level
/// frame), for the planner, whose lifts, drops and approaches are along +z.
pub fn level_scene(
    path: &Path,
    cloud: &CloudArgs,
) -> Result<(Scene, nalgebra::UnitQuaternion<f64>), Exit> {
    Ok(scene_with(path, cloud, true)?.leveled())
}

fn scene_file(path: &Path, cloud: &CloudArgs) -> Result<Scene, Exit> {
    cloud.refuse_for_scene_file(path)?;
    Scene::from_path(path).map_err(|e| fail_in(&e, &path.display()))
}

/// The scene of a cloud already read (see [`scene_with`] for `shapes`).
pub fn cloud_scene(path: &Path, loaded: &LoadedCloud, shapes: bool) -> Result<Scene, Exit> {
    let options = secc::scene::CloudOptions {
        name: path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("cloud")
            .to_string(),
        up: loaded.up.into_inner(),
        shapes,
        ..secc::scene::CloudOptions::default()
    };
    let scene = Scene::from_cloud(&loaded.cloud, &loaded.names, &options)
        .map_err(|e| fail_in(&e, &path.display()))?;
    // With the wrong up nothing rests on anything, and every verdict says "rests on nothing".
    if scene.len() > 1 && scene.indices().all(|o| scene.support_of(o).is_none()) {
        errln!(
            "warning: `{}`: no object rests on another along up {}: is that the cloud's up? \
             (give it with `--up`)",
            path.display(),
            text_direction(&loaded.up)
        );
    }
    Ok(scene)
}

/// A cloud read for a scene command: its points, the names of its segments (from `--labels`,
/// or the segmenter's with `--segment`), and the up direction in use.
pub struct LoadedCloud {
    /// The points and their labels.
    pub cloud: secc::cloud::LabelledCloud,
    /// The segments' names.
    pub names: secc::cloud::LabelNames,
    /// The up direction: `--up`, the segmentation plane's normal, or the dominant plane's.
    pub up: nalgebra::Unit<nalgebra::Vector3<f64>>,
}

/// Whether a path names a ROS 2 bag (rosbag2's MCAP storage, by its extension).
pub fn is_bag(path: &Path) -> bool {
    extension(path).as_deref() == Some("mcap")
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Reads a cloud file, or the frame of a bag that `--topic`, `--frame` and `--at` choose.
/// `--list-topics` lists the bag's topics on stdout instead and ends the command (exit 0).
fn read_cloud(
    path: &Path,
    args: &CloudArgs,
    read: &secc::cloud::ReadOptions,
) -> Result<secc::cloud::LabelledCloud, Exit> {
    if !is_bag(path) {
        args.refuse_bag_options(path, "a point-cloud file")?;
        return secc::cloud::read_path_with(path, read).map_err(|e| fail_in(&e, &path.display()));
    }
    let bag = open_bag(path, args)?;
    let frame = bag
        .read(args.topic.as_deref(), args.frame()?, read)
        .map_err(|e| fail_in(&e, &path.display()))?;
    say_frame(&frame, bag.topics());
    Ok(frame.cloud)
}

/// Reads a bag; with `--list-topics`, lists its topics and ends the command (exit 0).
pub fn open_bag(path: &Path, args: &CloudArgs) -> Result<secc::cloud::bag::Bag, Exit> {
    let bag = secc::cloud::bag::Bag::open(path).map_err(|e| fail_in(&e, &path.display()))?;
    if !args.list_topics {
        return Ok(bag);
    }
    let rows: Vec<[String; 3]> = bag
        .topics()
        .iter()
        .map(|t| [t.name.clone(), t.schema.clone(), t.times.len().to_string()])
        .collect();
    let widths = |i: usize| rows.iter().map(|r| r[i].len()).max().unwrap_or(0);
    let (w0, w1) = (widths(0).max(5), widths(1).max(4));
    let mut text = format!("{:w0$}  {:w1$}  messages\n", "topic", "type");
    for [name, schema, count] in &rows {
        text.push_str(&format!("{name:w0$}  {schema:w1$}  {count}\n"));
    }
    Err(output::print(&text))
}

/// Which message was read, on stderr: a bag holds many, and the output is of one.
fn say_frame(frame: &secc::cloud::bag::BagCloud, topics: &[secc::cloud::bag::Topic]) {
    let count = topics
        .iter()
        .find(|t| t.name == frame.at.topic)
        .map_or(0, |t| t.times.len());
    errln!(
        "note: `{}`: topic `{}`, message {} of {count}, logged at {:.3} s, frame_id `{}`",
        frame.at.file,
        frame.at.topic,
        frame.at.index,
        frame.seconds,
        frame.frame_id
    );
}

impl LoadedCloud {
    /// Each segment's name and points, in label order.
    pub fn object_points(&self) -> ObjectPoints {
        self.cloud
            .segments()
            .into_iter()
            .map(|(label, points)| (self.names.name(label), points))
            .collect()
    }
}

/// Reads a cloud, segments it with `--segment`, and finds its up; every warning and the up in
/// use are said on stderr.
pub fn load_cloud(path: &Path, args: &CloudArgs) -> Result<LoadedCloud, Exit> {
    args.check_segment_options()?;
    let cloud = read_cloud(path, args, &args.read_options())?;
    prepare_cloud(cloud, args, &path.display().to_string())
}

/// Every frame of a bag's topic, made a scene and handed to `each` as it is read, in stored
/// order; a progress bar on stderr when it is a terminal. `each` says whether to go on.
pub fn each_frame_scene(
    path: &Path,
    args: &CloudArgs,
    shapes: bool,
    mut each: impl FnMut(Scene) -> Result<(), Exit>,
) -> Result<(), Exit> {
    use std::io::IsTerminal as _;
    args.check_segment_options()?;
    let bag = open_bag(path, args)?;
    let read = args.read_options();
    let total = bag
        .cloud_topic(args.topic.as_deref())
        .map_err(|e| fail_in(&e, &path.display()))?
        .times
        .len();
    let progress = std::io::stderr().is_terminal();
    let file = path.display().to_string();
    for (done, frame) in bag
        .frames(args.topic.as_deref(), &read)
        .map_err(|e| fail_in(&e, &file))?
        .enumerate()
    {
        if progress {
            // Clear the bar: the frame's notes take its line, and it is redrawn below them.
            output::print_err("\r\x1b[2K");
        }
        let frame = frame.map_err(|e| fail_in(&e, &file))?;
        let loaded = prepare_cloud(frame.cloud, args, &file)?;
        each(cloud_scene(path, &loaded, shapes)?)?;
        if progress {
            output::print_err(&progress_bar(done + 1, total));
        }
    }
    if progress {
        output::print_err("\n");
    }
    Ok(())
}

/// `\r[########        ] 12/40`: redrawn in place after each frame.
fn progress_bar(done: usize, total: usize) -> String {
    const WIDTH: usize = 30;
    let filled = (done * WIDTH)
        .checked_div(total)
        .unwrap_or(WIDTH)
        .min(WIDTH);
    format!(
        "\r[{}{}] {done}/{total}",
        "#".repeat(filled),
        " ".repeat(WIDTH - filled)
    )
}

/// A cloud read for a scene: segmented with `--segment`, named by `--labels`, its up found;
/// every warning and the up in use are said on stderr.
fn prepare_cloud(
    cloud: secc::cloud::LabelledCloud,
    args: &CloudArgs,
    file: &str,
) -> Result<LoadedCloud, Exit> {
    let file = file.to_owned();
    say_read_warnings(&cloud, &file);
    if cloud.points.is_empty() {
        return Err(fail(&secc::segment::SegmentError::new(
            secc::segment::SegmentErrorKind::NoPoints { points: 0 },
            secc::loc::Loc::file(&file),
        )));
    }
    let given_up = args.given_up()?;
    if args.segment {
        let segmentation = segment_read(&cloud, args, &file)?;
        let up = match given_up {
            Some(up) => {
                errln!("note: up is {} (given by `--up`)", text_direction(&up));
                up
            }
            None => {
                let up = snap_to_axis(segmentation.up());
                errln!(
                    "note: up is {}, the normal of the table plane {} (`--up` overrides it)",
                    text_direction(&up),
                    facing(&segmentation.plane.facing)
                );
                up
            }
        };
        return Ok(LoadedCloud {
            cloud: segmentation.cloud,
            names: segmentation.names,
            up,
        });
    }
    let names = match &args.labels {
        Some(p) => secc::cloud::LabelNames::from_path(p).map_err(|e| fail_in(&e, &p.display()))?,
        None => secc::cloud::LabelNames::default(),
    };
    names
        .check_segments(&cloud, &file)
        .map_err(|e| fail_in(&e, &file))?;
    let up = match given_up {
        Some(up) => {
            errln!("note: up is {} (given by `--up`)", text_direction(&up));
            up
        }
        None => estimated_up(&cloud, &file),
    };
    Ok(LoadedCloud { cloud, names, up })
}

/// Reads and segments a cloud (`secc segment`), saying what was found on stderr; the
/// segmentation and the file's name.
pub fn segment_cloud(
    path: &Path,
    args: &CloudArgs,
) -> Result<(secc::segment::Segmentation, String), Exit> {
    let file = path.display().to_string();
    let read = secc::cloud::ReadOptions {
        label_field: None,
        require_labels: false,
    };
    let cloud = read_cloud(path, args, &read)?;
    say_read_warnings(&cloud, &file);
    Ok((segment_read(&cloud, args, &file)?, file))
}

fn say_read_warnings(cloud: &secc::cloud::LabelledCloud, file: &str) {
    for warning in &cloud.warnings {
        errln!("warning: {warning}");
    }
    if cloud.skipped_non_finite > 0 {
        errln!(
            "note: `{file}`: skipped {} point(s) with NaN or infinite coordinates (no depth)",
            cloud.skipped_non_finite
        );
    }
}

fn segment_read(
    cloud: &secc::cloud::LabelledCloud,
    args: &CloudArgs,
    file: &str,
) -> Result<secc::segment::Segmentation, Exit> {
    if cloud.labelled {
        errln!("note: `{file}`: its labels are ignored: it is segmented anew");
    }
    let segmentation = secc::segment::segment(cloud, &args.segmentation.options(), file)
        .map_err(|e| fail_in(&e, file))?;
    errln!("note: `{file}`: {}", segmentation_summary(&segmentation));
    for warning in &segmentation.warnings {
        errln!("warning: `{file}`: {warning}");
    }
    Ok(segmentation)
}

/// The dominant plane's normal as the cloud's up, said on stderr; +z with a warning without one.
fn estimated_up(
    cloud: &secc::cloud::LabelledCloud,
    file: &str,
) -> nalgebra::Unit<nalgebra::Vector3<f64>> {
    use secc::segment::{NoPlane, UpSource};
    let estimate = secc::segment::estimate_up(cloud, &secc::segment::PlaneOptions::default());
    match estimate.source {
        UpSource::Plane(fit) => {
            let up = snap_to_axis(estimate.up);
            errln!(
                "note: up is {}, the normal of the dominant plane ({} of {} points within 1 cm) \
                 {} (`--up` overrides it)",
                text_direction(&up),
                fit.inlier_points,
                fit.points,
                facing(&fit.facing)
            );
            up
        }
        UpSource::Fallback(why) => {
            let detail = match why {
                NoPlane::TooFewPoints { points } => format!("it has {points} finite point(s)"),
                NoPlane::TooSmall {
                    best,
                    points,
                    needed,
                    ..
                } => format!(
                    "the best plane holds {best} of {points} points, a support plane needs {needed}"
                ),
            };
            errln!(
                "warning: `{file}`: no plane to take up from ({detail}): up is +z; give the \
                 cloud's up with `--up` if that is wrong"
            );
            nalgebra::Vector3::z_axis()
        }
        UpSource::Given => estimate.up,
    }
}

/// Which side of the plane was taken as up, in words.
fn facing(facing: &secc::segment::Facing) -> String {
    use secc::segment::Facing;
    match facing {
        Facing::Sensor => "towards the sensor".to_owned(),
        Facing::Objects { above, below } => format!(
            "towards the objects on it (the cloud names no sensor; they rise {:.0} mm on that \
             side, {:.0} mm on the other)",
            above * 1000.0,
            below * 1000.0
        ),
        Facing::Convention => {
            "with z >= 0 (nothing stands on either side and the cloud names no sensor)".to_owned()
        }
    }
}

/// An estimated up within 2° of a coordinate axis is that axis: clouds in a robot's or the
/// world's frame have an axis up, and the fit's noise (a few tenths of a degree) should not
/// tilt everything that is reported in that frame.
fn snap_to_axis(
    up: nalgebra::Unit<nalgebra::Vector3<f64>>,
) -> nalgebra::Unit<nalgebra::Vector3<f64>> {
    let cos = 2.0_f64.to_radians().cos();
    for axis in [
        nalgebra::Vector3::x(),
        nalgebra::Vector3::y(),
        nalgebra::Vector3::z(),
    ] {
        for signed in [axis, -axis] {
            if up.dot(&signed) >= cos {
                return nalgebra::Unit::new_unchecked(signed);
            }
        }
    }
    up
}

/// `value` (a JSON object, or an array of them) with `"up": [x, y, z]` added to each object:
/// every JSON document made from a cloud says which up was used.
pub fn with_up(value: &mut serde_json::Value, up: &nalgebra::Vector3<f64>) {
    let up = serde_json::json!(rounded_up(up));
    match value {
        serde_json::Value::Object(map) => {
            map.insert("up".to_owned(), up);
        }
        serde_json::Value::Array(items) => {
            for item in items.iter_mut().filter(|i| i.is_object()) {
                if let serde_json::Value::Object(map) = item {
                    map.insert("up".to_owned(), up.clone());
                }
            }
        }
        _ => {}
    }
}

/// An up vector as JSON writes it: to 1e-6, without `-0`.
pub fn rounded_up(up: &nalgebra::Vector3<f64>) -> [f64; 3] {
    let round = |x: f64| {
        let r = (x * 1e6).round() / 1e6;
        if r == 0.0 { 0.0 } else { r }
    };
    [round(up.x), round(up.y), round(up.z)]
}

/// `(0.016, -0.838, -0.546)`, or `+z` for an axis.
pub fn text_direction(v: &nalgebra::Vector3<f64>) -> String {
    let names = ["x", "y", "z"];
    for (i, name) in names.iter().enumerate() {
        for sign in [1.0, -1.0] {
            let mut axis = nalgebra::Vector3::zeros();
            axis[i] = sign;
            if *v == axis {
                return format!("{}{name}", if sign > 0.0 { '+' } else { '-' });
            }
        }
    }
    format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z)
}

fn segmentation_summary(s: &secc::segment::Segmentation) -> String {
    let objects: Vec<String> = s
        .objects
        .iter()
        .map(|o| format!("`{}` ({} points)", o.name, o.points))
        .collect();
    let mut text = format!("segmented into {}", objects.join(", "));
    if s.below_plane > 0 {
        text.push_str(&format!(
            "; {} point(s) below the table dropped",
            s.below_plane
        ));
    }
    if s.small_clusters.0 > 0 {
        text.push_str(&format!(
            "; {} cluster(s) of fewer than the minimum points dropped ({} points)",
            s.small_clusters.0, s.small_clusters.1
        ));
    }
    text
}

/// The shipped ontology, or a user's file compiled now; one that fails `secc check` is exit 2.
pub fn ontology(path: Option<&Path>) -> Result<std::borrow::Cow<'static, Ontology>, Exit> {
    let Some(path) = path else {
        return Ok(std::borrow::Cow::Borrowed(secc::shipped()));
    };
    match secc::compile_path(path) {
        Ok(compiled) => Ok(std::borrow::Cow::Owned(compiled.ontology)),
        Err(diagnostics) => {
            // Each diagnostic, then why the command stops: the ontology it was given is unusable.
            let _ = fail_all(&diagnostics);
            Err(fail(&CliError::OntologyFailsCheck {
                file: path.display().to_string(),
                errors: diagnostics.error_count(),
            }))
        }
    }
}

/// The objects of one query: `--main`, and `--primary` / `--secondary` when given.
#[derive(clap::Args, Debug)]
pub struct QueryArgs {
    /// The main object.
    #[arg(long)]
    pub main: String,
    /// The primary object; secc searches one when not given.
    #[arg(long)]
    pub primary: Option<String>,
    /// The secondary object; secc searches one when not given.
    #[arg(long)]
    pub secondary: Option<String>,
}

impl QueryArgs {
    /// The engine's query.
    pub fn query(&self) -> secc::afford::Query {
        let mut query = secc::afford::Query::main(self.main.clone());
        if let Some(p) = &self.primary {
            query = query.with_primary(p.clone());
        }
        if let Some(s) = &self.secondary {
            query = query.with_secondary(s.clone());
        }
        query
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
    /// The cloud's up direction, `x,y,z` or an axis such as `-y`: a support lies below what it
    /// holds. Default: the normal of the cloud's dominant plane, towards the sensor.
    #[arg(long, allow_hyphen_values = true)]
    pub up: Option<String>,
    /// Segment the cloud here instead of reading labels (for raw clouds): the dominant plane
    /// becomes `table`, the clusters above it `object_1`, `object_2`, ... (as `secc segment`).
    #[arg(long, conflicts_with_all = ["labels", "label_field"])]
    pub segment: bool,
    /// Segmentation tolerances (with `--segment`).
    #[command(flatten)]
    pub segmentation: SegmentArgs,
    /// ROS 2 bag (`.mcap`): the sensor_msgs/msg/PointCloud2 topic to read. Default: the bag's
    /// only PointCloud2 topic.
    #[arg(long)]
    pub topic: Option<String>,
    /// ROS 2 bag: the message of the topic to read, counted from 0 in stored order [default: 0].
    #[arg(long, conflicts_with = "at")]
    pub frame: Option<usize>,
    /// ROS 2 bag: read the topic's first message logged at or after this many seconds from the
    /// bag's first message.
    #[arg(long)]
    pub at: Option<f64>,
    /// ROS 2 bag: list its topics (name, type, messages) and exit.
    #[arg(long)]
    pub list_topics: bool,
}

/// The tolerances of the plane + Euclidean-cluster segmentation (`secc segment`, `--segment`).
#[derive(clap::Args, Debug, Default, Clone)]
pub struct SegmentArgs {
    /// Points within this distance of the dominant plane are the table, in metres [default:
    /// 0.01].
    #[arg(long)]
    pub plane_distance: Option<f64>,
    /// Points closer than this join one object, in metres [default: 0.02].
    #[arg(long)]
    pub cluster_tolerance: Option<f64>,
    /// Clusters with fewer points are noise [default: 100].
    #[arg(long)]
    pub min_cluster_points: Option<usize>,
}

impl SegmentArgs {
    /// The segmenter's options with these tolerances.
    pub fn options(&self) -> secc::segment::SegmentOptions {
        let mut options = secc::segment::SegmentOptions::default();
        if let Some(d) = self.plane_distance {
            options.plane.distance = d;
        }
        if let Some(t) = self.cluster_tolerance {
            options.cluster_tolerance = t;
        }
        if let Some(n) = self.min_cluster_points {
            options.min_cluster_points = n;
        }
        options
    }

    fn given(&self) -> Option<&'static str> {
        if self.plane_distance.is_some() {
            Some("--plane-distance")
        } else if self.cluster_tolerance.is_some() {
            Some("--cluster-tolerance")
        } else if self.min_cluster_points.is_some() {
            Some("--min-cluster-points")
        } else {
            None
        }
    }
}

impl CloudArgs {
    /// The readers' options: labels are required unless the cloud is segmented here.
    fn read_options(&self) -> secc::cloud::ReadOptions<'_> {
        secc::cloud::ReadOptions {
            label_field: self.label_field.as_deref(),
            require_labels: !self.segment,
        }
    }

    /// The bag message `--frame` or `--at` chooses; `--at` must be a time in the bag.
    fn frame(&self) -> Result<secc::cloud::bag::Frame, Exit> {
        use secc::cloud::bag::Frame;
        match (self.frame, self.at) {
            (_, Some(at)) if !(at.is_finite() && at >= 0.0) => Err(fail(&CliError::BadTime { at })),
            (_, Some(at)) => Ok(Frame::At(at)),
            (frame, None) => Ok(Frame::Index(frame.unwrap_or(0))),
        }
    }

    /// The first bag option given, if any.
    fn bag_option(&self) -> Option<&'static str> {
        [
            (self.topic.is_some(), "--topic"),
            (self.frame.is_some(), "--frame"),
            (self.at.is_some(), "--at"),
            (self.list_topics, "--list-topics"),
        ]
        .into_iter()
        .find_map(|(given, flag)| given.then_some(flag))
    }

    /// Bag options on another input are a mistake (`what` it is: "a scene file").
    pub fn refuse_bag_options(&self, path: &Path, what: &'static str) -> Result<(), Exit> {
        match self.bag_option() {
            Some(flag) => Err(fail(&CliError::BagOption {
                flag,
                file: path.display().to_string(),
                what,
            })),
            None => Ok(()),
        }
    }

    /// `--up` as a unit vector, if given; exit 2 with the reason when it is no direction.
    pub fn given_up(&self) -> Result<Option<nalgebra::Unit<nalgebra::Vector3<f64>>>, Exit> {
        let Some(text) = &self.up else {
            return Ok(None);
        };
        let v = secc::scene::CloudOptions::parse_up(text).map_err(|e| fail(&e))?;
        match nalgebra::Unit::try_new(v, 1e-12) {
            // `-y` is (-0, -1, -0): without the signed zeros it prints as (0, -1, 0).
            Some(up) if up.iter().all(|c| c.is_finite()) => Ok(Some(
                nalgebra::Unit::new_unchecked(up.map(|c| if c == 0.0 { 0.0 } else { c })),
            )),
            _ => Err(fail(&secc::scene::SceneError::new(
                secc::scene::SceneErrorKind::BadCloudOption {
                    option: "up",
                    value: text.clone(),
                    expected: "a direction [x, y, z] of length > 0",
                },
                secc::loc::Loc::file("--up"),
            ))),
        }
    }

    /// Segmentation tolerances only mean something with `--segment`.
    fn check_segment_options(&self) -> Result<(), Exit> {
        match self.segmentation.given() {
            Some(flag) if !self.segment => Err(fail(&CliError::NeedsSegment { flag })),
            _ => Ok(()),
        }
    }

    /// A scene file has no points, labels or up to estimate: cloud options are a mistake there.
    fn refuse_for_scene_file(&self, path: &Path) -> Result<(), Exit> {
        self.refuse_bag_options(path, "a scene file")?;
        let given = [
            (self.labels.is_some(), "--labels"),
            (self.label_field.is_some(), "--label-field"),
            (self.up.is_some(), "--up"),
            (self.segment, "--segment"),
            (
                self.segmentation.given().is_some(),
                "a segmentation tolerance",
            ),
        ];
        match given.iter().find(|(g, _)| *g) {
            Some((_, flag)) => Err(fail(&CliError::CloudOption {
                flag,
                file: path.display().to_string(),
            })),
            None => Ok(()),
        }
    }
}

pub use secc_model::suggest::did_you_mean;

/// Whether a path names a point cloud (by its extension).
pub fn is_cloud(path: &Path) -> bool {
    matches!(extension(path).as_deref(), Some("pcd" | "ply" | "mcap"))
}

/// Every object's id with its points.
pub type ObjectPoints = Vec<(String, Vec<nalgebra::Point3<f64>>)>;

/// The points of every object: the segments of a cloud (named by `--labels` or by the
/// segmenter, in label order), or points sampled from the shapes of a scene file (in file
/// order); and the up direction (the cloud's in use, or the scene file's). With `near` (an id
/// and a margin), a scene file's other objects are sampled only within the margin of that
/// object's box: all that a reasoner with that radius sees.
pub fn object_points(
    path: &Path,
    args: &CloudArgs,
    near: Option<(&str, f64)>,
) -> Result<(ObjectPoints, nalgebra::Unit<nalgebra::Vector3<f64>>), Exit> {
    if is_cloud(path) {
        let loaded = load_cloud(path, args)?;
        return Ok((loaded.object_points(), loaded.up));
    }
    let scene = scene(path, args)?;
    if !scene.has_geometry() {
        return Err(fail(&CliError::NoShapes {
            file: path.display().to_string(),
        }));
    }
    // 5 mm between samples: finer than the reasoner's 7.5 mm voxels; a fixed seed keeps it
    // deterministic.
    let sampled = match near.and_then(|(id, margin)| Some((scene.index(id)?, margin))) {
        Some((main, margin)) => scene.sample_cloud_near(main, margin, 0.005, 1),
        None => scene.sample_cloud(0.005, 1),
    };
    let cloud = sampled.map_err(|e| fail(&e))?;
    let mut segments = cloud.segments();
    let points = scene
        .indices()
        .map(|o| {
            let points = segments.remove(&(o.0 + 1)).unwrap_or_default();
            (scene.id(o).to_string(), points)
        })
        .collect();
    Ok((points, scene.up()))
}

#[cfg(test)]
mod tests {
    use super::progress_bar;

    #[test]
    fn the_progress_bar_fills_in_proportion() {
        assert_eq!(progress_bar(0, 4), format!("\r[{}] 0/4", " ".repeat(30)));
        assert_eq!(
            progress_bar(1, 4),
            format!("\r[{}{}] 1/4", "#".repeat(7), " ".repeat(23))
        );
        assert_eq!(progress_bar(4, 4), format!("\r[{}] 4/4", "#".repeat(30)));
        // A topic that grew under us, or none counted: never past full, never a panic.
        assert_eq!(progress_bar(5, 4), progress_bar(4, 4).replace("4/4", "5/4"));
        assert_eq!(progress_bar(1, 0), format!("\r[{}] 1/0", "#".repeat(30)));
    }
}

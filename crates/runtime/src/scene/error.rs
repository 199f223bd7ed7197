//! Everything that can be wrong with a scene file or a cloud made into a scene, each with its
//! place and a way to fix it.

/// Why a scene file (or a cloud, or a sampling request) was rejected.
///
/// Every scene-file variant but [`SceneError::Io`] names the file, the 1-based line and column
/// of the offending value, and its JSON path (`objects[3].on`; `$` is the whole document). The
/// last six variants come from [`Scene::sample_cloud`](super::Scene::sample_cloud) and
/// [`Scene::from_cloud`](super::Scene::from_cloud) and name the option, label or count instead.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read the scene file: {source}")]
    #[diagnostic(
        code(secc::scene::io),
        help("{}", secc_model::limits::hint(.source))
    )]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        source: std::io::Error,
    },

    /// The text is not valid JSON.
    #[error("{file}:{line}:{column}: invalid JSON at `{path}`: {message}")]
    #[diagnostic(
        code(secc::scene::invalid_json),
        help(
            "scene files are strict JSON: no comments, no trailing commas, double-quoted strings"
        )
    )]
    InvalidJson {
        /// The file.
        file: String,
        /// Line of the error.
        line: usize,
        /// Column of the error.
        column: usize,
        /// JSON path of the innermost value the error is in.
        path: String,
        /// What the parser found.
        message: String,
    },

    /// A value has the wrong JSON type.
    #[error("{file}:{line}:{column}: expected {expected} at `{path}`, found {found}")]
    #[diagnostic(
        code(secc::scene::wrong_type),
        help("write {expected} here (see docs/scenes.md)")
    )]
    WrongType {
        /// The file.
        file: String,
        /// Line of the value.
        line: usize,
        /// Column of the value.
        column: usize,
        /// JSON path of the value.
        path: String,
        /// What the format wants, e.g. `a string`.
        expected: &'static str,
        /// What the file has, e.g. `a number`.
        found: &'static str,
    },

    /// A required field is missing.
    #[error("{file}:{line}:{column}: missing field `{field}` in `{path}`")]
    #[diagnostic(
        code(secc::scene::missing_field),
        help("add `\"{field}\": ...` to this object")
    )]
    MissingField {
        /// The file.
        file: String,
        /// Line of the object that lacks it.
        line: usize,
        /// Column of the object that lacks it.
        column: usize,
        /// JSON path of the object that lacks it.
        path: String,
        /// The missing field.
        field: &'static str,
    },

    /// An object has a field the format does not know (or does not support yet).
    #[error("{file}:{line}:{column}: unknown field `{field}` at `{path}`")]
    #[diagnostic(code(secc::scene::unknown_field), help("{help}"))]
    UnknownField {
        /// The file.
        file: String,
        /// Line of the field name.
        line: usize,
        /// Column of the field name.
        column: usize,
        /// JSON path of the field.
        path: String,
        /// The field name.
        field: String,
        /// The fields allowed here, or why this one is not supported yet.
        help: String,
    },

    /// An object names the same field twice.
    #[error("{file}:{line}:{column}: duplicate field `{field}` at `{path}`")]
    #[diagnostic(
        code(secc::scene::duplicate_field),
        help("keep one `{field}`: JSON readers disagree on which one wins")
    )]
    DuplicateField {
        /// The file.
        file: String,
        /// Line of the second occurrence.
        line: usize,
        /// Column of the second occurrence.
        column: usize,
        /// JSON path of the field.
        path: String,
        /// The field name.
        field: String,
    },

    /// An object id is empty or has characters ids may not have.
    #[error("{file}:{line}:{column}: invalid object id `{id}` at `{path}`")]
    #[diagnostic(
        code(secc::scene::invalid_id),
        help(
            "ids are non-empty and use only letters, digits, `_`, `-` and `.`; put free text in `name`"
        )
    )]
    InvalidId {
        /// The file.
        file: String,
        /// Line of the id.
        line: usize,
        /// Column of the id.
        column: usize,
        /// JSON path of the id.
        path: String,
        /// The id as written.
        id: String,
    },

    /// Two objects have the same id.
    #[error(
        "{file}:{line}:{column}: duplicate object id `{id}` at `{path}` (first declared at {first_line}:{first_column})"
    )]
    #[diagnostic(code(secc::scene::duplicate_id), help("give every object its own id"))]
    DuplicateId {
        /// The file.
        file: String,
        /// Line of the second declaration.
        line: usize,
        /// Column of the second declaration.
        column: usize,
        /// JSON path of the second declaration.
        path: String,
        /// The id.
        id: String,
        /// Line of the first declaration.
        first_line: usize,
        /// Column of the first declaration.
        first_column: usize,
    },

    /// A support or contact names an object that is not declared.
    #[error("{file}:{line}:{column}: unknown object `{id}` at `{path}`")]
    #[diagnostic(code(secc::scene::unknown_id), help("{help}"))]
    UnknownId {
        /// The file.
        file: String,
        /// Line of the reference.
        line: usize,
        /// Column of the reference.
        column: usize,
        /// JSON path of the reference.
        path: String,
        /// The id as written.
        id: String,
        /// A did-you-mean, or how to declare the object.
        help: String,
    },

    /// An object rests on itself.
    #[error("{file}:{line}:{column}: object `{id}` rests on itself at `{path}`")]
    #[diagnostic(
        code(secc::scene::self_support),
        help("name the object `{id}` rests on, or drop `on` if it rests on nothing")
    )]
    SelfSupport {
        /// The file.
        file: String,
        /// Line of the `on` value.
        line: usize,
        /// Column of the `on` value.
        column: usize,
        /// JSON path of the `on` value.
        path: String,
        /// The object.
        id: String,
    },

    /// Supports form a cycle (`a` on `b`, `b` on `a`).
    #[error("{file}:{line}:{column}: support cycle {cycle} at `{path}`")]
    #[diagnostic(
        code(secc::scene::support_cycle),
        help(
            "supports must end at an object that rests on nothing (a table, the floor); fix one `on` of the cycle"
        )
    )]
    SupportCycle {
        /// The file.
        file: String,
        /// Line of the `on` of the first object of the cycle in file order.
        line: usize,
        /// Column of that `on`.
        column: usize,
        /// JSON path of that `on`.
        path: String,
        /// The cycle, `a -> b -> a`.
        cycle: String,
    },

    /// A contact pair names one object twice.
    #[error("{file}:{line}:{column}: object `{id}` touches itself at `{path}`")]
    #[diagnostic(
        code(secc::scene::self_contact),
        help("a contact joins two different objects")
    )]
    SelfContact {
        /// The file.
        file: String,
        /// Line of the pair.
        line: usize,
        /// Column of the pair.
        column: usize,
        /// JSON path of the pair.
        path: String,
        /// The object.
        id: String,
    },

    /// A contact is not a pair.
    #[error("{file}:{line}:{column}: a contact has {len} ids at `{path}`, expected 2")]
    #[diagnostic(
        code(secc::scene::contact_arity),
        help(
            "write each contact as `[\"a\", \"b\"]`; list a contact of three objects as three pairs"
        )
    )]
    ContactArity {
        /// The file.
        file: String,
        /// Line of the pair.
        line: usize,
        /// Column of the pair.
        column: usize,
        /// JSON path of the pair.
        path: String,
        /// How many ids it has.
        len: usize,
    },

    /// The same contact is listed twice, or repeats a support (which already implies touching).
    #[error("{file}:{line}:{column}: contact {pair} at `{path}` is already {earlier}")]
    #[diagnostic(
        code(secc::scene::duplicate_contact),
        help("remove this pair: `on` implies touching, and contacts are symmetric")
    )]
    DuplicateContact {
        /// The file.
        file: String,
        /// Line of the pair.
        line: usize,
        /// Column of the pair.
        column: usize,
        /// JSON path of the pair.
        path: String,
        /// The pair as written: `` `cup`–`box` ``.
        pair: String,
        /// Where it was given first: `listed at touches[0]` or `implied by objects[2].on`.
        earlier: String,
    },

    /// An object lists the same attribute twice, or the scene the same tool.
    #[error("{file}:{line}:{column}: duplicate {kind} `{attribute}` at `{path}`")]
    #[diagnostic(code(secc::scene::duplicate_attribute), help("list each {kind} once"))]
    DuplicateAttribute {
        /// `attribute` or `tool`.
        kind: &'static str,
        /// The file.
        file: String,
        /// Line of the second occurrence.
        line: usize,
        /// Column of the second occurrence.
        column: usize,
        /// JSON path of the second occurrence.
        path: String,
        /// The attribute.
        attribute: String,
    },

    /// A number is out of range: a size that is not positive, a coordinate that is not finite.
    #[error("{file}:{line}:{column}: bad number `{value}` at `{path}`: expected {expected}")]
    #[diagnostic(code(secc::scene::bad_number), help("write {expected}"))]
    BadNumber {
        /// The file.
        file: String,
        /// Line of the number.
        line: usize,
        /// Column of the number.
        column: usize,
        /// JSON path of the number.
        path: String,
        /// The number as written.
        value: String,
        /// What is allowed, e.g. `a length > 0 in metres`.
        expected: &'static str,
    },

    /// An array of numbers has the wrong length.
    #[error("{file}:{line}:{column}: expected {expected} at `{path}`, found {len} values")]
    #[diagnostic(code(secc::scene::wrong_length), help("write {expected}"))]
    WrongLength {
        /// The file.
        file: String,
        /// Line of the array.
        line: usize,
        /// Column of the array.
        column: usize,
        /// JSON path of the array.
        path: String,
        /// What is wanted, e.g. `3 numbers [x, y, z]`.
        expected: &'static str,
        /// How many values it has.
        len: usize,
    },

    /// A `shape` names no kind or several.
    #[error("{file}:{line}:{column}: a shape names {count} kinds at `{path}`, expected 1")]
    #[diagnostic(
        code(secc::scene::shape_kind),
        help(
            "write exactly one of `{{\"box\": [hx, hy, hz]}}`, `{{\"sphere\": r}}`, `{{\"cylinder\": {{\"radius\": r, \"half_height\": h}}}}`, `{{\"hull\": [[x, y, z], ...]}}`"
        )
    )]
    ShapeKindCount {
        /// The file.
        file: String,
        /// Line of the shape.
        line: usize,
        /// Column of the shape.
        column: usize,
        /// JSON path of the shape.
        path: String,
        /// How many kinds it names.
        count: usize,
    },

    /// An orientation is not a unit quaternion.
    #[error(
        "{file}:{line}:{column}: orientation at `{path}` has norm {norm}, expected a unit quaternion [w, x, y, z]"
    )]
    #[diagnostic(
        code(secc::scene::bad_quaternion),
        help(
            "write [w, x, y, z] with w first and w² + x² + y² + z² = 1 (within 1e-3); [1, 0, 0, 0] is no rotation"
        )
    )]
    BadQuaternion {
        /// The file.
        file: String,
        /// Line of the orientation.
        line: usize,
        /// Column of the orientation.
        column: usize,
        /// JSON path of the orientation.
        path: String,
        /// Its norm, rounded for the message.
        norm: String,
    },

    /// A direction (the scene's `up`) is the zero vector.
    #[error(
        "{file}:{line}:{column}: the direction at `{path}` is the zero vector, expected [x, y, z] of length > 0"
    )]
    #[diagnostic(
        code(secc::scene::zero_direction),
        help(
            "write the direction up points in, any length: `[0, 0, 1]` is +z, `[0, -1, 0]` a camera frame's -y"
        )
    )]
    ZeroDirection {
        /// The file.
        file: String,
        /// Line of the array.
        line: usize,
        /// Column of the array.
        column: usize,
        /// JSON path of the array.
        path: String,
    },

    /// A convex hull has too few points, or all of them lie in one plane.
    #[error("{file}:{line}:{column}: degenerate hull at `{path}`: {reason}")]
    #[diagnostic(
        code(secc::scene::degenerate_hull),
        help(
            "a hull needs at least 4 points that are not all in one plane (it must enclose a volume)"
        )
    )]
    DegenerateHull {
        /// The file.
        file: String,
        /// Line of the hull.
        line: usize,
        /// Column of the hull.
        column: usize,
        /// JSON path of the hull.
        path: String,
        /// What is wrong, e.g. `3 points`.
        reason: String,
    },

    /// Some objects have geometry and this one has not (or it has a shape and no pose, or the
    /// reverse).
    #[error("{file}:{line}:{column}: missing `{field}` in `{path}`: {why}")]
    #[diagnostic(
        code(secc::scene::missing_geometry),
        help("give every object both a `shape` and a `pose`, or give none any (a symbolic scene)")
    )]
    MissingGeometry {
        /// The file.
        file: String,
        /// Line of the object.
        line: usize,
        /// Column of the object.
        column: usize,
        /// JSON path of the object.
        path: String,
        /// The missing field, `shape` or `pose`.
        field: &'static str,
        /// Why it is needed, e.g. `` `cup` has a `shape` ``.
        why: String,
    },

    /// Two shapes interpenetrate by more than the tolerance.
    #[error(
        "{file}:{line}:{column}: the shapes of `{a}` and `{b}` overlap by {depth:.3} m at `{path}`"
    )]
    #[diagnostic(
        code(secc::scene::shapes_overlap),
        help(
            "solid objects cannot interpenetrate: move one pose apart, or raise `tolerance` if the sizes are rough"
        )
    )]
    ShapesOverlap {
        /// The file.
        file: String,
        /// Line of the second object's pose.
        line: usize,
        /// Column of that pose.
        column: usize,
        /// JSON path of that pose.
        path: String,
        /// The first object (file order).
        a: String,
        /// The second object.
        b: String,
        /// The penetration depth (metres).
        depth: f64,
    },

    /// An `on` or a `touches` pair contradicts the shapes.
    #[error("{file}:{line}:{column}: {message} at `{path}`")]
    #[diagnostic(code(secc::scene::contradicts_shapes), help("{help}"))]
    ContradictsShapes {
        /// The file.
        file: String,
        /// Line of the `on` value or the pair.
        line: usize,
        /// Column of it.
        column: usize,
        /// JSON path of it.
        path: String,
        /// What contradicts what, e.g. `` `apple` is `on` `green_plate`, but their shapes are 0.120 m apart ``.
        message: String,
        /// How to fix it.
        help: String,
    },

    /// A sampling spacing that is not a positive length, or so small the cloud would not fit.
    #[error("cannot sample at spacing `{spacing}`: {reason}")]
    #[diagnostic(
        code(secc::scene::bad_spacing),
        help("pass a finite spacing > 0, e.g. 0.005 for one point per 5 mm × 5 mm of surface")
    )]
    BadSpacing {
        /// The spacing given.
        spacing: f64,
        /// What is wrong with it.
        reason: String,
    },

    /// Sampling would give more points than any use of a sampled scene needs.
    #[error(
        "sampling the shapes at {spacing} m would give about {estimate:.1e} points, more than {cap:.0e}; `{object}` alone has {area:.1} m² of surface"
    )]
    #[diagnostic(
        code(secc::scene::too_many_samples),
        help(
            "check the size of `{object}` (shape sizes are metres: half extents, radii; a 2 m × 1 m table top has about 4 m² of surface). From Rust, a coarser `spacing` samples fewer points"
        )
    )]
    TooManySamples {
        /// The spacing asked for (m).
        spacing: f64,
        /// About how many points it would give.
        estimate: f64,
        /// The most points sampling gives.
        cap: f64,
        /// The object with the most surface to sample.
        object: String,
        /// Its surface to sample (m²).
        area: f64,
    },

    /// A [`CloudOptions`](super::CloudOptions) field is out of range.
    #[error("cloud option `{option}` is `{value}`, expected {expected}")]
    #[diagnostic(code(secc::scene::bad_cloud_option), help("pass {expected}"))]
    BadCloudOption {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },

    /// A cloud's points and labels differ in length.
    #[error("the cloud has {points} points but {labels} labels")]
    #[diagnostic(
        code(secc::scene::ragged_cloud),
        help("give every point exactly one label (the readers always do)")
    )]
    RaggedCloud {
        /// Number of points.
        points: usize,
        /// Number of labels.
        labels: usize,
    },

    /// A label has no finite point (a named label absent from the cloud, or only NaN points).
    #[error("segment {label} (`{name}`) has no points")]
    #[diagnostic(
        code(secc::scene::empty_segment),
        help("check that the label file belongs to this cloud, or drop the name of label {label}")
    )]
    EmptySegment {
        /// The label.
        label: u32,
        /// Its name (`label_<n>` when unnamed).
        name: String,
    },

    /// Two label names become the same object id.
    #[error("{place}: labels {first} and {second} both become object id `{id}`")]
    #[diagnostic(
        code(secc::scene::label_id_clash),
        help(
            "object ids keep letters, digits, `_`, `-` and `.` and turn the rest into `_`; rename one label"
        )
    )]
    LabelIdClash {
        /// The label-name file at the second label's name (see [`LabelNames::place`](crate::cloud::LabelNames::place)).
        place: String,
        /// The id.
        id: String,
        /// The first label.
        first: u32,
        /// The second label.
        second: u32,
    },
}

//! Everything that can be wrong with a scene file or a cloud made into a scene, each with its
//! place and a way to fix it.

use secc_model::loc::Located;

/// Why a scene file (or a cloud, or a sampling request) was rejected: a cause at a place.
///
/// For a scene file the place is the offending value: the file, its 1-based line and column,
/// its byte range in the file's text (so the renderer draws it underlined) and its JSON path
/// (`objects[3].on`; `$` is the whole document). [`SceneErrorKind::Io`] is at the file alone.
/// The last six causes come from [`Scene::sample_cloud`](super::Scene::sample_cloud),
/// [`Scene::render_depth`](super::Scene::render_depth) and
/// [`Scene::from_cloud`](super::Scene::from_cloud): they are at the scene or cloud they were
/// asked of (a label-id clash at the label's name in the label-name file), and name the option,
/// label or count in their message.
pub type SceneError = Located<SceneErrorKind>;

/// What can be wrong with a scene file, or with making a cloud of a scene or a scene of a
/// cloud: one variant a cause, each with its code and help.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SceneErrorKind {
    /// The file could not be read.
    #[error("cannot read the scene file: {source}")]
    #[diagnostic(
        code(scene_io),
        help("{}", secc_model::limits::hint(.source))
    )]
    Io {
        /// What the operating system said.
        source: std::io::Error,
    },

    /// The text is not valid JSON.
    #[error("invalid JSON: {message}")]
    #[diagnostic(
        code(scene_invalid_json),
        help(
            "scene files are strict JSON: no comments, no trailing commas, double-quoted strings"
        )
    )]
    InvalidJson {
        /// What the parser found.
        message: String,
    },

    /// A value has the wrong JSON type.
    #[error("expected {expected}, found {found}")]
    #[diagnostic(
        code(scene_wrong_type),
        help("write {expected} here (see docs/scenes.md)")
    )]
    WrongType {
        /// What the format wants, e.g. `a string`.
        expected: &'static str,
        /// What the file has, e.g. `a number`.
        found: &'static str,
    },

    /// A required field is missing.
    #[error("missing field `{field}`")]
    #[diagnostic(
        code(scene_missing_field),
        help("add `\"{field}\": ...` to this object")
    )]
    MissingField {
        /// The missing field.
        field: &'static str,
    },

    /// An object has a field the format does not know (or does not support yet).
    #[error("unknown field `{field}`")]
    #[diagnostic(code(scene_unknown_field), help("{help}"))]
    UnknownField {
        /// The field name.
        field: String,
        /// The fields allowed here, or why this one is not supported yet.
        help: String,
    },

    /// An object names the same field twice.
    #[error("duplicate field `{field}`")]
    #[diagnostic(
        code(scene_duplicate_field),
        help("keep one `{field}`: JSON readers disagree on which one wins")
    )]
    DuplicateField {
        /// The field name.
        field: String,
    },

    /// An object id is empty or has characters ids may not have.
    #[error("invalid object id `{id}`")]
    #[diagnostic(
        code(scene_invalid_id),
        help(
            "ids are non-empty and use only letters, digits, `_`, `-` and `.`; put free text in `name`"
        )
    )]
    InvalidId {
        /// The id as written.
        id: String,
    },

    /// Two objects have the same id.
    #[error("duplicate object id `{id}` (first declared at {first_line}:{first_column})")]
    #[diagnostic(code(scene_duplicate_id), help("give every object its own id"))]
    DuplicateId {
        /// The id.
        id: String,
        /// Line of the first declaration.
        first_line: usize,
        /// Column of the first declaration.
        first_column: usize,
    },

    /// A support or contact names an object that is not declared.
    #[error("unknown object `{id}`")]
    #[diagnostic(code(scene_unknown_id), help("{help}"))]
    UnknownId {
        /// The id as written.
        id: String,
        /// A did-you-mean, or how to declare the object.
        help: String,
    },

    /// An object rests on itself.
    #[error("object `{id}` rests on itself")]
    #[diagnostic(
        code(scene_self_support),
        help("name the object `{id}` rests on, or drop `on` if it rests on nothing")
    )]
    SelfSupport {
        /// The object.
        id: String,
    },

    /// Supports form a cycle (`a` on `b`, `b` on `a`).
    #[error("support cycle {cycle}")]
    #[diagnostic(
        code(scene_support_cycle),
        help(
            "supports must end at an object that rests on nothing (a table, the floor); fix one `on` of the cycle"
        )
    )]
    SupportCycle {
        /// The cycle, `a -> b -> a`.
        cycle: String,
    },

    /// A contact pair names one object twice.
    #[error("object `{id}` touches itself")]
    #[diagnostic(
        code(scene_self_contact),
        help("a contact joins two different objects")
    )]
    SelfContact {
        /// The object.
        id: String,
    },

    /// A contact is not a pair.
    #[error("a contact has {len} ids, expected 2")]
    #[diagnostic(
        code(scene_contact_arity),
        help(
            "write each contact as `[\"a\", \"b\"]`; list a contact of three objects as three pairs"
        )
    )]
    ContactArity {
        /// How many ids it has.
        len: usize,
    },

    /// The same contact is listed twice, or repeats a support (which already implies touching).
    #[error("contact {pair} is already {earlier}")]
    #[diagnostic(
        code(scene_duplicate_contact),
        help("remove this pair: `on` implies touching, and contacts are symmetric")
    )]
    DuplicateContact {
        /// The pair as written: `` `cup`–`box` ``.
        pair: String,
        /// Where it was given first: `listed at touches[0]` or `implied by objects[2].on`.
        earlier: String,
    },

    /// An object lists the same attribute twice, or the scene the same tool.
    #[error("duplicate {kind} `{attribute}`")]
    #[diagnostic(code(scene_duplicate_attribute), help("list each {kind} once"))]
    DuplicateAttribute {
        /// `attribute` or `tool`.
        kind: &'static str,
        /// The attribute.
        attribute: String,
    },

    /// A number is out of range: a size that is not positive, a coordinate that is not finite.
    #[error("bad number `{value}`: expected {expected}")]
    #[diagnostic(code(scene_bad_number), help("write {expected}"))]
    BadNumber {
        /// The number as written.
        value: String,
        /// What is allowed, e.g. `a length > 0 in metres`.
        expected: &'static str,
    },

    /// An array of numbers has the wrong length.
    #[error("expected {expected}, found {len} values")]
    #[diagnostic(code(scene_wrong_length), help("write {expected}"))]
    WrongLength {
        /// What is wanted, e.g. `3 numbers [x, y, z]`.
        expected: &'static str,
        /// How many values it has.
        len: usize,
    },

    /// A `shape` names no kind or several.
    #[error("a shape names {count} kinds, expected 1")]
    #[diagnostic(
        code(scene_shape_kind),
        help(
            "write exactly one of `{{\"box\": [hx, hy, hz]}}`, `{{\"sphere\": r}}`, `{{\"cylinder\": {{\"radius\": r, \"half_height\": h}}}}`, `{{\"hull\": [[x, y, z], ...]}}`"
        )
    )]
    ShapeKindCount {
        /// How many kinds it names.
        count: usize,
    },

    /// An orientation is not a unit quaternion.
    #[error("orientation has norm {norm}, expected a unit quaternion [w, x, y, z]")]
    #[diagnostic(
        code(scene_bad_quaternion),
        help(
            "write [w, x, y, z] with w first and w² + x² + y² + z² = 1 (within 1e-3); [1, 0, 0, 0] is no rotation"
        )
    )]
    BadQuaternion {
        /// Its norm, rounded for the message.
        norm: String,
    },

    /// A direction (the scene's `up`) is the zero vector.
    #[error("the direction is the zero vector, expected [x, y, z] of length > 0")]
    #[diagnostic(
        code(scene_zero_direction),
        help(
            "write the direction up points in, any length: `[0, 0, 1]` is +z, `[0, -1, 0]` a camera frame's -y"
        )
    )]
    ZeroDirection,

    /// A convex hull has too few points, or all of them lie in one plane.
    #[error("degenerate hull: {reason}")]
    #[diagnostic(
        code(scene_degenerate_hull),
        help(
            "a hull needs at least 4 points that are not all in one plane (it must enclose a volume)"
        )
    )]
    DegenerateHull {
        /// What is wrong, e.g. `3 points`.
        reason: String,
    },

    /// Some objects have geometry and this one has not (or it has a shape and no pose, or the
    /// reverse).
    #[error("missing `{field}`: {why}")]
    #[diagnostic(
        code(scene_missing_geometry),
        help("give every object both a `shape` and a `pose`, or give none any (a symbolic scene)")
    )]
    MissingGeometry {
        /// The missing field, `shape` or `pose`.
        field: &'static str,
        /// Why it is needed, e.g. `` `cup` has a `shape` ``.
        why: String,
    },

    /// Two shapes interpenetrate by more than the tolerance.
    #[error("the shapes of `{a}` and `{b}` overlap by {depth:.3} m")]
    #[diagnostic(
        code(scene_shapes_overlap),
        help(
            "solid objects cannot interpenetrate: move one pose apart, or raise `tolerance` if the sizes are rough"
        )
    )]
    ShapesOverlap {
        /// The first object (file order).
        a: String,
        /// The second object.
        b: String,
        /// The penetration depth (metres).
        depth: f64,
    },

    /// An `on` or a `touches` pair contradicts the shapes.
    #[error("{message}")]
    #[diagnostic(code(scene_contradicts_shapes), help("{help}"))]
    ContradictsShapes {
        /// What contradicts what, e.g. `` `apple` is `on` `green_plate`, but their shapes are 0.120 m apart ``.
        message: String,
        /// How to fix it.
        help: String,
    },

    /// A sampling spacing that is not a positive length, or so small the cloud would not fit.
    #[error("cannot sample at spacing `{spacing}`: {reason}")]
    #[diagnostic(
        code(scene_bad_spacing),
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
        code(scene_too_many_samples),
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
    #[diagnostic(code(scene_bad_cloud_option), help("pass {expected}"))]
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
        code(scene_ragged_cloud),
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
        code(scene_empty_segment),
        help("check that the label file belongs to this cloud, or drop the name of label {label}")
    )]
    EmptySegment {
        /// The label.
        label: u32,
        /// Its name (`label_<n>` when unnamed).
        name: String,
    },

    /// Two label names become the same object id.
    #[error("labels {first} and {second} both become object id `{id}`")]
    #[diagnostic(
        code(scene_label_id_clash),
        help(
            "object ids keep letters, digits, `_`, `-` and `.` and turn the rest into `_`; rename one label"
        )
    )]
    LabelIdClash {
        /// The id.
        id: String,
        /// The first label.
        first: u32,
        /// The second label.
        second: u32,
    },
}

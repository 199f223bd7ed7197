//! Point clouds: PCD and PLY readers (and writers) for labelled (segmented) clouds.
//!
//! A segmented RGB-D cloud (for example PCL's LCCP output, `PointXYZL`) becomes a
//! [`LabelledCloud`]: one position and one segment label per point, colours when the file has
//! them. [`LabelNames`] gives labels human names; [`LabelNames::check_segments`] rejects a
//! name for a label the cloud has no points of (the pairing, not either file alone, is wrong).
//! Voxelising the segments is a later stage.
//!
//! Readers are strict where PCL is: a file that is malformed, inconsistent or shorter than its
//! header says is a [`CloudError`]: a cause and its fix ([`CloudErrorKind`]) at a place (a
//! [`Loc`]: in the text of the header or of ascii data, with the value's span; a byte, or a
//! point and field, of binary data). What PCL accepts they accept too, with a located,
//! counted [`CloudWarning`] in [`LabelledCloud::warnings`]: bytes after the declared binary data
//! (PCL pads `binary_compressed` files) and non-blank lines after the last declared ascii point.
//! PLY files get the same rule (PLY readers such as rply ignore what follows the last element).
//! The only points they drop are those whose position is NaN or infinite (organized PCL clouds
//! mark missing depth that way); those are counted in [`LabelledCloud::skipped_non_finite`].
//!
//! A cloud without a label field is an error, unless it is read with
//! [`ReadOptions::require_labels`] off: then every label is 0 and [`LabelledCloud::labelled`] is
//! false (a raw cloud that a later stage segments).
//!
//! Label 0 is a label like any other here; whether it means "unsegmented" is for later stages.
//!
//! ROS 2 bags (`.mcap`) hold many clouds: [`bag::Bag`] reads the `sensor_msgs/msg/PointCloud2`
//! messages of a topic one at a time, each as a [`LabelledCloud`] (labelled when the message has
//! the label field), with [`cdr`] decoding the messages.

// A `CloudError` or `BagError` is a cause at a place (`Located`: the kind and a `Loc`), over
// clippy's 128 bytes; it is returned once per failed read, so boxing it would only add an
// allocation.
#![allow(clippy::result_large_err)]

pub mod bag;
pub mod cdr;
mod labels;
mod lzf;
mod pcd;
mod ply;
mod scalar;
mod text;

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use nalgebra::Point3;
use secc_model::loc::{Loc, Located};

pub use labels::LabelNames;
pub use pcd::{PcdData, read_pcd, read_pcd_with, write_pcd};
pub use ply::{PlyFormat, read_ply, read_ply_with, write_ply};

/// The label field (PCD) or property (PLY) read when the caller names none.
pub const DEFAULT_LABEL_FIELD: &str = "label";

/// A point cloud with one segment label per point.
///
/// `points`, `labels` and `colors` (when present) are parallel: entry `i` of each describes point
/// `i`. The readers guarantee equal lengths; the writers expect them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabelledCloud {
    /// Point positions, in the file's units and frame (PCD `VIEWPOINT` is not applied).
    pub points: Vec<Point3<f64>>,
    /// The segment label of each point.
    pub labels: Vec<u32>,
    /// Point colours (red, green, blue), when the file has them.
    pub colors: Option<Vec<[u8; 3]>>,
    /// How many points of the file were dropped because a coordinate was NaN or infinite.
    pub skipped_non_finite: usize,
    /// The sensor's position in the cloud's frame: the translation of PCD `VIEWPOINT` (PLY: None).
    ///
    /// `None` too for a PCD file without a `VIEWPOINT` line (PCL then assumes the origin).
    pub viewpoint: Option<Point3<f64>>,
    /// `(WIDTH, HEIGHT)` of an organized PCD (`HEIGHT` > 1): a depth image, so one sensor's
    /// view in (unless `VIEWPOINT` says otherwise) that sensor's frame. `None` otherwise.
    pub image_size: Option<(usize, usize)>,
    /// Whether the labels come from the file. False when the file has no label field and it was
    /// read with `ReadOptions { require_labels: false, .. }`: every label is then 0.
    pub labelled: bool,
    /// What the reader tolerated, as PCL does (trailing bytes, surplus ascii lines), in file order.
    pub warnings: Vec<CloudWarning>,
}

impl LabelledCloud {
    /// The points of each label, labels ascending, points in file order.
    pub fn segments(&self) -> BTreeMap<u32, Vec<Point3<f64>>> {
        let mut segments: BTreeMap<u32, Vec<Point3<f64>>> = BTreeMap::new();
        for (point, label) in self.points.iter().zip(&self.labels) {
            segments.entry(*label).or_default().push(*point);
        }
        segments
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// How the readers treat the label field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadOptions<'a> {
    /// The field (PCD) or vertex property (PLY) holding segment labels; `None` means
    /// [`DEFAULT_LABEL_FIELD`].
    pub label_field: Option<&'a str>,
    /// Whether a file without the label field is an error. When false and the file has no
    /// [`DEFAULT_LABEL_FIELD`], the cloud is read with every label 0 and
    /// [`LabelledCloud::labelled`] false; a field named in `label_field` must still exist.
    pub require_labels: bool,
}

impl Default for ReadOptions<'_> {
    /// The default label field, required.
    fn default() -> Self {
        Self {
            label_field: None,
            require_labels: true,
        }
    }
}

impl ReadOptions<'_> {
    /// The label field to look for.
    pub(crate) fn field(&self) -> &str {
        self.label_field.unwrap_or(DEFAULT_LABEL_FIELD)
    }

    /// Whether a missing label field is an error: labels are required, or the field was named.
    pub(crate) fn missing_label_is_error(&self) -> bool {
        self.require_labels || self.label_field.is_some()
    }
}

/// Something a reader accepted the way PCL does, but the user should know about.
#[derive(Clone, Debug, PartialEq)]
pub enum CloudWarning {
    /// Bytes after the declared data (PCL pads `binary_compressed` files; also `binary`).
    TrailingBytes {
        /// The file.
        file: String,
        /// Where the ignored bytes start.
        at: Location,
        /// How many bytes were ignored.
        bytes: usize,
    },
    /// Non-blank lines after the last declared point of an ascii file (read and ignored).
    SurplusLines {
        /// The file.
        file: String,
        /// The first surplus line.
        at: Location,
        /// How many non-blank lines were ignored.
        lines: usize,
    },
    /// Labels whose every point has a NaN or infinite coordinate: no object is made for them.
    OnlyNonFinite {
        /// The file.
        file: String,
        /// The labels, ascending.
        labels: Vec<u32>,
    },
}

impl fmt::Display for CloudWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TrailingBytes { file, at, bytes } => write!(
                f,
                "`{file}`: {at}: ignored {} after the declared data (PCL pads binary_compressed files)",
                count(*bytes, "byte")
            ),
            Self::SurplusLines { file, at, lines } => write!(
                f,
                "`{file}`: {at}: ignored {} after the declared data (PCL reads only the points the header declares)",
                count(*lines, "line")
            ),
            Self::OnlyNonFinite { file, labels } => {
                let list: Vec<String> = labels.iter().map(u32::to_string).collect();
                write!(
                    f,
                    "`{file}`: every point of label(s) {} has a NaN or infinite coordinate: no \
                     object is made for them",
                    list.join(", ")
                )
            }
        }
    }
}

/// Reads a `.pcd` or `.ply` file (chosen by extension, case-insensitively).
///
/// `label_field` names the field/property holding segment labels; `None` means
/// [`DEFAULT_LABEL_FIELD`]. The labels are required; [`read_path_with`] can do without them.
pub fn read_path(path: &Path, label_field: Option<&str>) -> Result<LabelledCloud, CloudError> {
    let options = ReadOptions {
        label_field,
        ..ReadOptions::default()
    };
    read_path_with(path, &options)
}

/// The most points a cloud file may declare: 160 Kinect frames, or a dense room scan. Every
/// point costs about 60 bytes while a scene is built (position, label, voxel key), so this keeps
/// a forged or degenerate file (67 million copies of one point in 12 MB of LZF) under 3 GB
/// rather than exhausting memory before voxelling.
pub const MAX_POINTS: usize = 50_000_000;

/// Whether the first bytes of a file can start a cloud of its extension: a PCD header line (a
/// comment or a keyword), or PLY's `ply`. Refuses `/dev/zero` and other non-clouds before they
/// are read whole.
fn looks_like(extension: &str, start: &[u8]) -> std::io::Result<()> {
    let first = start.iter().find(|b| !b.is_ascii_whitespace());
    let fits = match extension {
        "pcd" => first.is_none_or(|&b| b == b'#' || b.is_ascii_alphabetic()),
        "ply" => start.is_empty() || start.starts_with(b"ply"),
        _ => true,
    };
    if fits {
        return Ok(());
    }
    let expected = if extension == "ply" {
        "`ply` on its first line"
    } else {
        "a header line (`# .PCD v0.7`, `VERSION`, `FIELDS`, ...)"
    };
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("it does not start like a .{extension} file, which starts with {expected}"),
    ))
}

/// Reads a `.pcd` or `.ply` file (chosen by extension, case-insensitively) with `options`.
pub fn read_path_with(path: &Path, options: &ReadOptions) -> Result<LabelledCloud, CloudError> {
    let file = path.display().to_string();
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let read = |file: &str| {
        secc_model::limits::read_checked(path, secc_model::limits::CLOUD, |start| {
            looks_like(&extension, start)
        })
        .map_err(|source| CloudError::new(CloudErrorKind::Io { source }, Loc::file(file)))
    };
    match extension.as_str() {
        "pcd" => read_pcd_with(&read(&file)?, &file, options),
        "ply" => read_ply_with(&read(&file)?, &file, options),
        _ => Err(CloudError::new(
            CloudErrorKind::UnsupportedExtension { extension },
            Loc::file(file),
        )),
    }
}

/// Where in a file a [`CloudWarning`] is: a line and column (ascii data) or a byte offset.
/// (Errors are placed by a [`Loc`].)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// 1-based line and byte column.
    Line {
        /// 1-based line number.
        line: usize,
        /// 1-based byte column.
        column: usize,
    },
    /// Byte offset from the start of the file.
    Byte(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Line { line, column } => write!(f, "{line}:{column}"),
            Self::Byte(offset) => write!(f, "byte {offset}"),
        }
    }
}

/// Why a point-cloud or label-name file could not be read: a cause ([`CloudErrorKind`]) at a
/// place in the file (a header line, an ascii value, a point of binary data, a JSON key).
pub type CloudError = Located<CloudErrorKind>;

/// What can be wrong with a point-cloud or label-name file: one variant a cause.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CloudErrorKind {
    /// The file could not be read from disk.
    #[error("cannot read the file: {source}")]
    #[diagnostic(code(cloud_io), help("{}", secc_model::limits::hint(.source)))]
    Io {
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// The file's extension names no format the readers know.
    #[error("unsupported point-cloud extension `{extension}`")]
    #[diagnostic(
        code(cloud_unsupported_extension),
        help(
            "secc reads `.pcd` (PCL) and `.ply` files (and ROS 2 `.mcap` bags); rename the file if it is one of them"
        )
    )]
    UnsupportedExtension {
        /// Its extension (lowercase, empty if none).
        extension: String,
    },

    /// A header line or an ascii data line is not UTF-8 text (placed at its first such byte).
    #[error("this line is not text (invalid UTF-8)")]
    #[diagnostic(
        code(cloud_not_text),
        help(
            "the header and ascii data must be plain text; is the file damaged, or binary data under an `ascii` header?"
        )
    )]
    NotText,

    /// A header line does not have the shape its keyword needs.
    #[error("malformed header line `{text}`: expected {expected}")]
    #[diagnostic(
        code(cloud_malformed_header),
        help("write the line in the form `{expected}`")
    )]
    MalformedHeaderLine {
        /// The line's text.
        text: String,
        /// The shape the line should have.
        expected: &'static str,
    },

    /// A header line starts with a keyword the format does not have.
    #[error("unknown header keyword `{key}`")]
    #[diagnostic(
        code(cloud_unknown_header_key),
        help("the header keywords are {known}; fix the spelling, or turn the line into a comment")
    )]
    UnknownHeaderKey {
        /// The keyword as written.
        key: String,
        /// The keywords the format has.
        known: &'static str,
    },

    /// A header keyword that may appear once appears again (placed at the repeated line).
    #[error("`{key}` appears again (first on line {first_line})")]
    #[diagnostic(code(cloud_duplicate_header_key), help("keep one `{key}` line"))]
    DuplicateHeaderKey {
        /// The keyword.
        key: String,
        /// The line it first appears on.
        first_line: usize,
    },

    /// The header lacks a line the format needs.
    #[error("the header has no `{key}` line")]
    #[diagnostic(
        code(cloud_missing_header_key),
        help("add a `{key}` line to the header (is the file cut off, or not a point cloud?)")
    )]
    MissingHeaderKey {
        /// The missing keyword.
        key: &'static str,
    },

    /// A header value is not what its keyword takes.
    #[error("bad `{key}` value `{value}`: expected {expected}")]
    #[diagnostic(code(cloud_bad_header_value), help("write {expected} after `{key}`"))]
    BadHeaderValue {
        /// The keyword.
        key: String,
        /// The value as written.
        value: String,
        /// What the keyword takes.
        expected: &'static str,
    },

    /// A PCD `DATA` line names an encoding that PCD does not have.
    #[error("unknown `DATA` kind `{kind}`")]
    #[diagnostic(
        code(cloud_unknown_data_kind),
        help("PCD data is `ascii`, `binary` or `binary_compressed`")
    )]
    UnknownDataKind {
        /// The kind as written.
        kind: String,
    },

    /// A PCD field's `TYPE` and `SIZE` make no type PCD has (placed at the `TYPE` entry).
    #[error("field `{field}` has unknown type `{kind}` of size {size}")]
    #[diagnostic(
        code(cloud_unknown_field_type),
        help(
            "PCD types are `I` (size 1, 2, 4, 8), `U` (1, 2, 4, 8) and `F` (4, 8); fix the field's `TYPE` or `SIZE` entry"
        )
    )]
    UnknownFieldType {
        /// The field.
        field: String,
        /// The `TYPE` letter.
        kind: String,
        /// The `SIZE` in bytes.
        size: usize,
    },

    /// A PLY property has a type PLY does not have.
    #[error("unknown property type `{kind}`")]
    #[diagnostic(
        code(cloud_unknown_property_type),
        help(
            "PLY types are char, uchar, short, ushort, int, uint, float, double (or int8, uint8, int16, uint16, int32, uint32, float32, float64)"
        )
    )]
    UnknownPropertyType {
        /// The type as written.
        kind: String,
    },

    /// A PCD `SIZE`, `TYPE` or `COUNT` line lists a different number of entries than `FIELDS`.
    #[error("`{key}` lists {found} entries but `FIELDS` lists {fields}")]
    #[diagnostic(
        code(cloud_field_list_length),
        help("give `{key}` one entry per field, in the order of `FIELDS`")
    )]
    FieldListLength {
        /// `SIZE`, `TYPE` or `COUNT`.
        key: &'static str,
        /// Entries on that line.
        found: usize,
        /// Entries on the `FIELDS` line.
        fields: usize,
    },

    /// The header declares more points than secc reads ([`MAX_POINTS`]).
    #[error("the cloud declares {points} points, more than secc reads ({max})")]
    #[diagnostic(
        code(cloud_too_many_points),
        help(
            "downsample the cloud first (a 5 mm voxel grid keeps what secc needs; PCL's `pcl_voxel_grid`), or split it"
        )
    )]
    TooManyPoints {
        /// The declared count.
        points: usize,
        /// [`MAX_POINTS`].
        max: usize,
    },

    /// PCD `WIDTH` × `HEIGHT` differs from `POINTS`.
    #[error("`WIDTH` {width} × `HEIGHT` {height} does not match `POINTS` {points}")]
    #[diagnostic(
        code(cloud_point_count_mismatch),
        help(
            "set `POINTS` to `WIDTH` × `HEIGHT` (an unorganized cloud has `HEIGHT 1` and `WIDTH` = `POINTS`)"
        )
    )]
    PointCountMismatch {
        /// `WIDTH`.
        width: usize,
        /// `HEIGHT`.
        height: usize,
        /// `POINTS`.
        points: usize,
    },

    /// The file has no `x`, `y` or `z` field (placed at the field list).
    #[error("no `{axis}` coordinate (the fields are {available})")]
    #[diagnostic(
        code(cloud_missing_coordinate),
        help("a point cloud needs `x`, `y` and `z` fields; export the cloud with positions")
    )]
    MissingCoordinate {
        /// `x`, `y` or `z`.
        axis: &'static str,
        /// The fields the file has, in backticks.
        available: String,
    },

    /// The file has no field with the segment labels (placed at the field list).
    #[error("no label field `{field}` (the fields are {available})")]
    #[diagnostic(
        code(cloud_missing_label_field),
        help(
            "name the field that holds the segment labels with `--label-field`, add `--segment` to segment the cloud in memory (dominant plane + Euclidean clusters), or run `secc segment CLOUD -o OUT.pcd` first"
        )
    )]
    MissingLabelField {
        /// The label field looked for.
        field: String,
        /// The fields the file has, in backticks.
        available: String,
    },

    /// The file has some colour channels but not all three (placed at the field list).
    #[error("colour channel `{channel}` is missing (the fields are {available})")]
    #[diagnostic(
        code(cloud_missing_color_channel),
        help("give all of `red`, `green` and `blue`, or none")
    )]
    MissingColorChannel {
        /// The missing channel.
        channel: &'static str,
        /// The fields the file has, in backticks.
        available: String,
    },

    /// Two fields have the same name (placed at the second declaration).
    #[error("field `{field}` is declared twice")]
    #[diagnostic(
        code(cloud_duplicate_field),
        help("rename or remove one of them (only PCD padding `_` may repeat)")
    )]
    DuplicateField {
        /// The name.
        field: String,
    },

    /// A field secc reads (coordinate, label, colour) holds more than one value per point.
    #[error("field `{field}` must hold one value per point, but is {found}")]
    #[diagnostic(
        code(cloud_field_not_scalar),
        help("store `{field}` as a single value (PCD `COUNT 1`, PLY `property <type> {field}`)")
    )]
    FieldNotScalar {
        /// The field.
        field: String,
        /// What it is instead ("`COUNT` 3", "a list").
        found: String,
    },

    /// A field has a type that cannot hold what secc reads from it.
    #[error("field `{field}` has type `{kind}`, but must be {expected}")]
    #[diagnostic(code(cloud_bad_field_type), help("store `{field}` as {expected}"))]
    BadFieldType {
        /// The field.
        field: String,
        /// Its type as written.
        kind: String,
        /// What it must be.
        expected: &'static str,
    },

    /// Binary data ends before the header says it should (placed at the byte where the short
    /// part starts).
    #[error("truncated {what}: expected {expected} bytes, found {actual}")]
    #[diagnostic(
        code(cloud_truncated),
        help(
            "the file is cut off, or its header declares more points than it holds; re-export it"
        )
    )]
    Truncated {
        /// What is short ("point data", "compressed block").
        what: &'static str,
        /// Bytes the header implies.
        expected: usize,
        /// Bytes present.
        actual: usize,
    },

    /// A `binary_compressed` block is not a valid LZF stream (placed at the byte at fault).
    #[error("bad LZF stream: {reason}")]
    #[diagnostic(
        code(cloud_bad_lzf),
        help("the compressed data is damaged; re-export the cloud (or save it as `binary`)")
    )]
    BadLzf {
        /// What is wrong.
        reason: String,
    },

    /// An ascii value is not a number of its field's type.
    #[error("`{token}` is not a valid {kind}")]
    #[diagnostic(
        code(cloud_bad_number),
        help("write a {kind} here (the header declares the field's type)")
    )]
    BadNumber {
        /// The value as written.
        token: String,
        /// The type the header declares.
        kind: &'static str,
    },

    /// An ascii data line has a different number of values than the header declares.
    #[error("expected {expected} values on this line, found {found}")]
    #[diagnostic(
        code(cloud_token_count),
        help(
            "each point (element) takes one line with one value per field and `COUNT` entry (a PLY list: its length, then its items)"
        )
    )]
    TokenCount {
        /// Values the header implies.
        expected: usize,
        /// Values on the line.
        found: usize,
    },

    /// Ascii data has fewer lines than the header declares points (or elements); placed at the
    /// end of the file.
    #[error("expected {expected} {what} lines, found {found}")]
    #[diagnostic(
        code(cloud_row_count),
        help(
            "the file is cut off, or its header declares more points than it holds; fix the count or re-export"
        )
    )]
    RowCount {
        /// What each line holds ("point", "`face`").
        what: String,
        /// Lines the header declares.
        expected: usize,
        /// Lines present.
        found: usize,
    },

    /// A label value is not a whole number that fits an unsigned 32-bit label (placed at the
    /// ascii value, or the point and field of binary data).
    #[error("label `{value}` is not a whole number from 0 to 4294967295")]
    #[diagnostic(
        code(cloud_bad_label),
        help("segment labels are non-negative whole numbers; is `--label-field` the right field?")
    )]
    BadLabel {
        /// The value.
        value: f64,
    },

    /// A colour value cannot be a colour.
    #[error("`{field}` value `{value}` is not a colour")]
    #[diagnostic(
        code(cloud_bad_color),
        help(
            "integer channels hold 0 to 255, float channels 0.0 to 1.0, PCD `rgb` a packed 0xRRGGBB"
        )
    )]
    BadColor {
        /// The colour field.
        field: String,
        /// The value.
        value: f64,
    },

    /// A PLY list length is negative or not a whole number.
    #[error("list length `{value}` is not a whole number of items")]
    #[diagnostic(
        code(cloud_bad_list_length),
        help("the file is damaged here; re-export it")
    )]
    BadListLength {
        /// The length as read.
        value: f64,
    },

    /// The file does not start with the PLY magic line.
    #[error("not a PLY file (the first line must be `ply`)")]
    #[diagnostic(
        code(cloud_not_ply),
        help("is the file a PLY file? secc reads `.pcd` and `.ply`")
    )]
    NotPly,

    /// The PLY `format` line names a format secc does not read.
    #[error("unsupported PLY format `{format}`")]
    #[diagnostic(
        code(cloud_unsupported_ply_format),
        help(
            "secc reads `format ascii 1.0`, `format binary_little_endian 1.0` and `format binary_big_endian 1.0`"
        )
    )]
    UnsupportedPlyFormat {
        /// The format and version as written.
        format: String,
    },

    /// A label-name file is not valid JSON of the right shape.
    #[error("bad label-name file: {message}")]
    #[diagnostic(
        code(cloud_labels_json),
        help(
            "a label-name file is one JSON object mapping label numbers to names, like `{{\"1\": \"apple\", \"2\": \"table\"}}`"
        )
    )]
    LabelsJson {
        /// What is wrong.
        message: String,
    },

    /// A key of a label-name file is not a label number.
    #[error("key `{key}` is not a label number")]
    #[diagnostic(
        code(cloud_bad_label_key),
        help("keys are label numbers in decimal without sign or leading zeros, like `\"12\"`")
    )]
    BadLabelKey {
        /// The key as written.
        key: String,
    },

    /// A label-name file maps a label to something other than a non-empty string.
    #[error("label `{key}` must be named by a non-empty string, found {found}")]
    #[diagnostic(
        code(cloud_bad_label_name),
        help("write the name in quotes: `\"{key}\": \"apple\"`")
    )]
    BadLabelName {
        /// The key.
        key: String,
        /// What the value is ("a number", "an empty string").
        found: &'static str,
    },

    /// A label-name file names a label twice (placed at the second key).
    #[error("label `{key}` is named twice (first at line {first_line}, column {first_column})")]
    #[diagnostic(code(cloud_duplicate_label_key), help("keep one entry for `{key}`"))]
    DuplicateLabelKey {
        /// The key.
        key: String,
        /// The line of the first key.
        first_line: usize,
        /// The column (in characters) of the first key.
        first_column: usize,
    },

    /// A label-name file gives two labels the same name (placed at the second label's key).
    #[error(
        "labels {first} and {second} are both named `{name}` (label {first} at line {first_line}, column {first_column})"
    )]
    #[diagnostic(
        code(cloud_duplicate_label_name),
        help("names identify objects, so they must differ; call them `{name}_1` and `{name}_2`")
    )]
    DuplicateLabelName {
        /// The name.
        name: String,
        /// The first label with it.
        first: u32,
        /// The line of the first label's key.
        first_line: usize,
        /// The column (in characters) of the first label's key.
        first_column: usize,
        /// The second label with it.
        second: u32,
    },

    /// A label-name file names a label that has no points in the cloud (placed at the label's
    /// key, or at the names' origin when they were not read from a file).
    #[error("label {label} (`{name}`) has no points in `{cloud}`")]
    #[diagnostic(
        code(cloud_empty_segment),
        help(
            "fix the label number, or drop `{label}` from the label-name file if that segment is not in this cloud"
        )
    )]
    EmptySegment {
        /// The label.
        label: u32,
        /// Its name.
        name: String,
        /// The cloud file.
        cloud: String,
    },
}

/// Collects points for a [`LabelledCloud`], validating labels and colours and counting
/// non-finite points.
pub(crate) struct CloudBuilder {
    cloud: LabelledCloud,
    /// The labels of skipped (non-finite) points, to name those that have no other point.
    skipped_labels: std::collections::BTreeSet<u32>,
}

impl CloudBuilder {
    /// A builder for about `capacity` points (a hint; callers cap it by the bytes available);
    /// `labelled` says whether the file has a label field.
    pub(crate) fn new(capacity: usize, with_colors: bool, labelled: bool) -> Self {
        Self {
            cloud: LabelledCloud {
                points: Vec::with_capacity(capacity),
                labels: Vec::with_capacity(capacity),
                colors: with_colors.then(|| Vec::with_capacity(capacity)),
                labelled,
                ..LabelledCloud::default()
            },
            skipped_labels: std::collections::BTreeSet::new(),
        }
    }

    /// Records something the reader tolerated.
    pub(crate) fn warn(&mut self, warning: CloudWarning) {
        self.cloud.warnings.push(warning);
    }

    /// Adds one point; a non-finite position skips it (counted) before its label is looked at.
    /// `at` says where the point's label is, for the error.
    pub(crate) fn push(
        &mut self,
        xyz: [f64; 3],
        label: f64,
        color: Option<[u8; 3]>,
        at: impl FnOnce() -> Loc,
    ) -> Result<(), CloudError> {
        if !xyz.iter().all(|c| c.is_finite()) {
            self.cloud.skipped_non_finite += 1;
            if let Some(label) = label_from(label) {
                self.skipped_labels.insert(label);
            }
            return Ok(());
        }
        let Some(label) = label_from(label) else {
            return Err(CloudError::new(
                CloudErrorKind::BadLabel { value: label },
                at(),
            ));
        };
        self.cloud.points.push(Point3::new(xyz[0], xyz[1], xyz[2]));
        self.cloud.labels.push(label);
        if let (Some(colors), Some(color)) = (self.cloud.colors.as_mut(), color) {
            colors.push(color);
        }
        Ok(())
    }

    /// The cloud, with a warning naming the labels whose every point was skipped (a segment
    /// that vanishes should say so).
    pub(crate) fn finish(mut self, file: &str) -> LabelledCloud {
        if self.cloud.labelled && !self.skipped_labels.is_empty() {
            let kept: std::collections::HashSet<u32> = self.cloud.labels.iter().copied().collect();
            let labels: Vec<u32> = self
                .skipped_labels
                .iter()
                .copied()
                .filter(|l| !kept.contains(l))
                .collect();
            if !labels.is_empty() {
                self.cloud.warnings.push(CloudWarning::OnlyNonFinite {
                    file: file.to_owned(),
                    labels,
                });
            }
        }
        self.cloud
    }
}

/// A label value as `u32`, if it is a whole number in range.
fn label_from(value: f64) -> Option<u32> {
    (value.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&value)).then_some(value as u32)
}

/// A colour channel: integers 0..=255 as they are, floats 0.0..=1.0 scaled to 0..=255.
pub(crate) fn color_channel(value: f64, is_float: bool) -> Option<u8> {
    if is_float {
        (0.0..=1.0)
            .contains(&value)
            .then(|| (value * 255.0).round() as u8)
    } else {
        (value.fract() == 0.0 && (0.0..=255.0).contains(&value)).then_some(value as u8)
    }
}

/// `n` things: "1 byte", "3 bytes".
pub(crate) fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

/// `names` as a readable list: "`x`, `y`, `z`", or "none".
pub(crate) fn list_fields<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let list: Vec<String> = names.into_iter().map(|n| format!("`{n}`")).collect();
    if list.is_empty() {
        "none".to_owned()
    } else {
        list.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::{color_channel, label_from};

    #[test]
    fn labels_must_be_whole_and_in_range() {
        assert_eq!(label_from(3.0), Some(3));
        assert_eq!(label_from(4_294_967_295.0), Some(u32::MAX));
        assert_eq!(label_from(4_294_967_296.0), None);
        assert_eq!(label_from(-1.0), None);
        assert_eq!(label_from(1.5), None);
        assert_eq!(label_from(f64::NAN), None);
    }

    #[test]
    fn color_channels_by_type() {
        assert_eq!(color_channel(200.0, false), Some(200));
        assert_eq!(color_channel(256.0, false), None);
        assert_eq!(color_channel(1.0, true), Some(255));
        assert_eq!(color_channel(0.5, true), Some(128));
        assert_eq!(color_channel(1.5, true), None);
    }
}

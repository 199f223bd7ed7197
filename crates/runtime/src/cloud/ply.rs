//! The PLY format: the header, and ascii, binary little-endian and big-endian data.
//!
//! The header declares elements in file order, each with a count and properties (scalars or
//! `property list <length type> <item type> <name>`). Points come from the `vertex` element; the
//! other elements (faces, edges...) are walked over so that their data is still checked, then
//! dropped.
//!
//! Data after the last element (bytes in binary, non-blank lines in ascii) is ignored with a
//! [`CloudWarning`], as PLY readers such as rply ignore it and as the PCD reader treats PCL's
//! padding; data short of the declared elements is an error.

use super::scalar::Scalar;
use super::text::{Line, Lines, is_blank, tokens};
use super::{
    CloudBuilder, CloudError, CloudWarning, LabelledCloud, Location, MAX_POINTS, ReadOptions,
    color_channel, list_fields,
};

/// How a PLY file stores its elements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyFormat {
    /// One text line per element.
    Ascii,
    /// Packed little-endian values.
    BinaryLittleEndian,
    /// Packed big-endian values.
    BinaryBigEndian,
}

impl PlyFormat {
    fn keyword(self) -> &'static str {
        match self {
            Self::Ascii => "ascii",
            Self::BinaryLittleEndian => "binary_little_endian",
            Self::BinaryBigEndian => "binary_big_endian",
        }
    }
}

/// The header keywords, for the unknown-keyword help.
const KEYWORDS: &str = "format, comment, obj_info, element, property and end_header";

/// The vertex element's name.
const VERTEX: &str = "vertex";

/// A declared property.
#[derive(Debug)]
struct Property {
    name: String,
    kind: PropertyKind,
    at: Location,
}

#[derive(Clone, Copy, Debug)]
enum PropertyKind {
    Scalar(Scalar),
    List { length: Scalar, item: Scalar },
}

/// A declared element.
#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
    at: Location,
}

impl Element {
    /// Bytes per instance in binary, if the element has no lists.
    fn fixed_size(&self) -> Option<usize> {
        self.properties.iter().try_fold(0, |sum, p| match p.kind {
            PropertyKind::Scalar(s) => Some(sum + s.size()),
            PropertyKind::List { .. } => None,
        })
    }
}

#[derive(Debug)]
struct Header {
    format: PlyFormat,
    elements: Vec<Element>,
    data_start: usize,
    data_line: usize,
}

/// Parses the header, up to and including `end_header`.
fn parse_header(bytes: &[u8], file: &str) -> Result<Header, CloudError> {
    let mut lines = Lines::new(bytes, 0, 1);
    let magic = lines
        .next()
        .and_then(|l| l.text(file).ok())
        .map(str::trim_end);
    if magic != Some("ply") {
        return Err(CloudError::NotPly {
            file: file.to_owned(),
        });
    }
    let mut format: Option<(PlyFormat, usize)> = None;
    let mut elements: Vec<Element> = Vec::new();
    // Sets, not scans of `elements`: a header may declare 10^5 properties.
    let mut element_names = std::collections::HashSet::new();
    let mut property_names = std::collections::HashSet::new();
    while let Some(line) = lines.next() {
        let text = line.text(file)?;
        let values: Vec<(usize, &str)> = tokens(text).collect();
        let malformed = |expected| CloudError::MalformedHeaderLine {
            file: file.to_owned(),
            at: line.at(1),
            text: text.to_owned(),
            expected,
        };
        match values.as_slice() {
            [] | [(_, "comment" | "obj_info"), ..] => {}
            [(_, "end_header")] => {
                let format = format.ok_or(CloudError::MissingHeaderKey {
                    file: file.to_owned(),
                    key: "format",
                })?;
                return Ok(Header {
                    format: format.0,
                    elements,
                    data_start: lines.pos(),
                    data_line: line.number,
                });
            }
            [(_, "format"), rest @ ..] => {
                if let Some((_, first_line)) = format {
                    return Err(CloudError::DuplicateHeaderKey {
                        file: file.to_owned(),
                        at: line.at(1),
                        key: "format".to_owned(),
                        first_line,
                    });
                }
                let parsed = match rest {
                    [(_, "ascii"), (_, "1.0")] => PlyFormat::Ascii,
                    [(_, "binary_little_endian"), (_, "1.0")] => PlyFormat::BinaryLittleEndian,
                    [(_, "binary_big_endian"), (_, "1.0")] => PlyFormat::BinaryBigEndian,
                    [(column, kind), (_, version)] => {
                        return Err(CloudError::UnsupportedPlyFormat {
                            file: file.to_owned(),
                            at: line.at(*column),
                            format: format!("{kind} {version}"),
                        });
                    }
                    _ => return Err(malformed("format ascii 1.0")),
                };
                format = Some((parsed, line.number));
            }
            [(_, "element"), (name_column, name), (count_column, count)] => {
                if !element_names.insert(*name) {
                    return Err(CloudError::DuplicateField {
                        file: file.to_owned(),
                        at: line.at(*name_column),
                        field: (*name).to_owned(),
                    });
                }
                let count = count.parse().map_err(|_| CloudError::BadHeaderValue {
                    file: file.to_owned(),
                    at: line.at(*count_column),
                    key: "element".to_owned(),
                    value: (*count).to_owned(),
                    expected: "a whole number of elements",
                })?;
                elements.push(Element {
                    name: (*name).to_owned(),
                    count,
                    properties: Vec::new(),
                    at: line.at(1),
                });
            }
            [(_, "element"), ..] => return Err(malformed("element <name> <count>")),
            [(_, "property"), rest @ ..] => {
                let element_index = elements.len();
                let Some(element) = elements.last_mut() else {
                    return Err(malformed("element <name> <count>"));
                };
                let property = parse_property(file, &line, rest).ok_or_else(|| {
                    malformed("property <type> <name> or property list <type> <type> <name>")
                })??;
                if !property_names.insert((element_index, property.name.clone())) {
                    return Err(CloudError::DuplicateField {
                        file: file.to_owned(),
                        at: property.at,
                        field: property.name,
                    });
                }
                element.properties.push(property);
            }
            [(column, key), ..] => {
                return Err(CloudError::UnknownHeaderKey {
                    file: file.to_owned(),
                    at: line.at(*column),
                    key: (*key).to_owned(),
                    known: KEYWORDS,
                });
            }
        }
    }
    Err(CloudError::MissingHeaderKey {
        file: file.to_owned(),
        key: "end_header",
    })
}

/// The property of a `property` line (given without its keyword); `None` if it has the wrong
/// number of words.
fn parse_property(
    file: &str,
    line: &Line<'_>,
    words: &[(usize, &str)],
) -> Option<Result<Property, CloudError>> {
    let scalar = |&(column, name): &(usize, &str)| {
        Scalar::from_ply(name).ok_or_else(|| CloudError::UnknownPropertyType {
            file: file.to_owned(),
            at: line.at(column),
            kind: name.to_owned(),
        })
    };
    let property = |(column, name): (usize, &str), kind| Property {
        name: name.to_owned(),
        kind,
        at: line.at(column),
    };
    Some(match words {
        [(_, "list"), length, item, name] => (|| {
            let (length_type, item) = (scalar(length)?, scalar(item)?);
            if length_type.is_float() {
                return Err(CloudError::BadFieldType {
                    file: file.to_owned(),
                    at: line.at(length.0),
                    field: name.1.to_owned(),
                    kind: length.1.to_owned(),
                    expected: "an integer type for the list length (usually `uchar`)",
                });
            }
            Ok(property(
                *name,
                PropertyKind::List {
                    length: length_type,
                    item,
                },
            ))
        })(),
        [kind, name] if kind.1 != "list" => {
            scalar(kind).map(|s| property(*name, PropertyKind::Scalar(s)))
        }
        _ => return None,
    })
}

/// What a vertex property means to secc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    X,
    Y,
    Z,
    Label,
    Red,
    Green,
    Blue,
    Skip,
}

/// The role of each vertex property, after checking that the needed ones exist (the label unless
/// `options` let it go without) and are scalars.
fn roles(vertex: &Element, file: &str, options: &ReadOptions) -> Result<Vec<Role>, CloudError> {
    let names = || list_fields(vertex.properties.iter().map(|p| p.name.as_str()));
    let find = |name: &str| vertex.properties.iter().position(|p| p.name == name);
    let mut roles = vec![Role::Skip; vertex.properties.len()];
    for (axis, role) in [("x", Role::X), ("y", Role::Y), ("z", Role::Z)] {
        let i = find(axis).ok_or_else(|| CloudError::MissingCoordinate {
            file: file.to_owned(),
            at: vertex.at,
            axis,
            available: names(),
        })?;
        roles[i] = role;
    }
    let label = find(options.field());
    if label.is_none() && options.missing_label_is_error() {
        return Err(CloudError::MissingLabelField {
            file: file.to_owned(),
            at: vertex.at,
            field: options.field().to_owned(),
            available: names(),
        });
    }
    if let Some(label) = label {
        roles[label] = Role::Label;
    }
    let channels = [
        ("red", Role::Red),
        ("green", Role::Green),
        ("blue", Role::Blue),
    ];
    let found: Vec<Option<usize>> = channels.iter().map(|(name, _)| find(name)).collect();
    if found.iter().any(Option::is_some) {
        for ((channel, role), index) in channels.iter().zip(&found) {
            let Some(i) = *index else {
                return Err(CloudError::MissingColorChannel {
                    file: file.to_owned(),
                    at: vertex.at,
                    channel,
                    available: names(),
                });
            };
            if roles[i] == Role::Skip {
                roles[i] = *role;
            }
        }
    }
    for (property, role) in vertex.properties.iter().zip(&roles) {
        if *role != Role::Skip && matches!(property.kind, PropertyKind::List { .. }) {
            return Err(CloudError::FieldNotScalar {
                file: file.to_owned(),
                at: property.at,
                field: property.name.clone(),
                found: "a list".to_owned(),
            });
        }
    }
    Ok(roles)
}

/// One vertex's values as they are read.
#[derive(Default)]
struct Vertex {
    xyz: [f64; 3],
    label: f64,
    label_at: Option<Location>,
    color: [u8; 3],
}

impl Vertex {
    /// Stores `value` of a property with `role`; colours are checked here.
    fn set(
        &mut self,
        role: Role,
        property: &Property,
        scalar: Scalar,
        value: f64,
        at: Location,
        file: &str,
    ) -> Result<(), CloudError> {
        let channel = match role {
            Role::X | Role::Y | Role::Z => {
                // X, Y and Z are the first three variants, 0, 1 and 2.
                self.xyz[role as usize] = value;
                return Ok(());
            }
            Role::Label => {
                (self.label, self.label_at) = (value, Some(at));
                return Ok(());
            }
            Role::Skip => return Ok(()),
            Role::Red => 0,
            Role::Green => 1,
            Role::Blue => 2,
        };
        self.color[channel] =
            color_channel(value, scalar.is_float()).ok_or_else(|| CloudError::BadColor {
                file: file.to_owned(),
                at,
                field: property.name.clone(),
                value,
            })?;
        Ok(())
    }

    fn push(self, cloud: &mut CloudBuilder, has_color: bool, file: &str) -> Result<(), CloudError> {
        let at = self.label_at.unwrap_or(Location::Byte(0));
        cloud.push(
            self.xyz,
            self.label,
            has_color.then_some(self.color),
            file,
            || at,
        )
    }
}

/// Reads a PLY file held in `bytes`; `file` names it in errors.
///
/// Points come from the `vertex` element: `x`, `y`, `z`, the label property `label_field` (or
/// [`DEFAULT_LABEL_FIELD`](super::DEFAULT_LABEL_FIELD) when `None`), and `red`/`green`/`blue`
/// colours if present (integers 0..=255, or floats 0..=1). Other properties and elements are
/// skipped after their data is checked. Points with a NaN or infinite coordinate are skipped and
/// counted. [`read_ply_with`] can do without labels.
pub fn read_ply(
    bytes: &[u8],
    file: &str,
    label_field: Option<&str>,
) -> Result<LabelledCloud, CloudError> {
    let options = ReadOptions {
        label_field,
        ..ReadOptions::default()
    };
    read_ply_with(bytes, file, &options)
}

/// Reads a PLY file held in `bytes` as [`read_ply`] does, the label property as `options` say.
///
/// PLY has no viewpoint: [`LabelledCloud::viewpoint`] is `None`. Data after the last element
/// becomes a [`CloudWarning`].
pub fn read_ply_with(
    bytes: &[u8],
    file: &str,
    options: &ReadOptions,
) -> Result<LabelledCloud, CloudError> {
    let header = parse_header(bytes, file)?;
    let vertex =
        header
            .elements
            .iter()
            .find(|e| e.name == VERTEX)
            .ok_or(CloudError::MissingHeaderKey {
                file: file.to_owned(),
                key: "element vertex",
            })?;
    if vertex.count > MAX_POINTS {
        return Err(CloudError::TooManyPoints {
            file: file.to_owned(),
            at: vertex.at,
            points: vertex.count,
            max: MAX_POINTS,
        });
    }
    let roles = roles(vertex, file, options)?;
    let has_color = roles.contains(&Role::Red);
    let labelled = roles.contains(&Role::Label);
    let body = bytes.get(header.data_start..).unwrap_or_default();
    // A vertex takes at least one byte per property, which caps a forged count.
    let capacity = vertex
        .count
        .min(body.len() / vertex.properties.len().max(1));
    let mut cloud = CloudBuilder::new(capacity, has_color, labelled);
    let reader = Reader {
        file,
        roles: &roles,
        has_color,
    };
    match header.format {
        PlyFormat::Ascii => reader.ascii(&header, body, &mut cloud)?,
        PlyFormat::BinaryLittleEndian => reader.binary(&header, bytes, false, &mut cloud)?,
        PlyFormat::BinaryBigEndian => reader.binary(&header, bytes, true, &mut cloud)?,
    }
    Ok(cloud.finish(file))
}

/// What the body readers share.
struct Reader<'a> {
    file: &'a str,
    roles: &'a [Role],
    has_color: bool,
}

impl Reader<'_> {
    /// Walks every element's binary data from `header.data_start` in `bytes`.
    fn binary(
        &self,
        header: &Header,
        bytes: &[u8],
        big_endian: bool,
        cloud: &mut CloudBuilder,
    ) -> Result<(), CloudError> {
        let file = self.file;
        let mut pos = header.data_start;
        let truncated = |at: usize, what, expected| CloudError::Truncated {
            file: file.to_owned(),
            at: Location::Byte(at),
            what,
            expected,
            actual: bytes.len().saturating_sub(at),
        };
        for element in &header.elements {
            if element.properties.is_empty() {
                continue;
            }
            let is_vertex = element.name == VERTEX;
            let what = if is_vertex {
                "vertex data"
            } else {
                "element data"
            };
            if let Some(size) = element.fixed_size() {
                let expected = element.count.saturating_mul(size);
                if bytes.len() - pos < expected {
                    return Err(truncated(pos, what, expected));
                }
                if !is_vertex {
                    pos += expected;
                    continue;
                }
            }
            for _ in 0..element.count {
                let mut vertex = Vertex::default();
                for (i, property) in element.properties.iter().enumerate() {
                    let value_at = pos;
                    let read = |scalar: Scalar, pos: usize| {
                        let value = bytes.get(pos..).and_then(|b| scalar.decode(b, big_endian));
                        value.ok_or_else(|| truncated(pos, what, scalar.size()))
                    };
                    match property.kind {
                        PropertyKind::Scalar(scalar) => {
                            let value = read(scalar, pos)?;
                            pos += scalar.size();
                            if is_vertex {
                                let at = Location::Byte(value_at);
                                vertex.set(self.roles[i], property, scalar, value, at, file)?;
                            }
                        }
                        PropertyKind::List { length, item } => {
                            let n = read(length, pos)?;
                            let n = list_length(n, Location::Byte(pos), file)?;
                            pos += length.size();
                            let size = n.saturating_mul(item.size());
                            if bytes.len() - pos < size {
                                return Err(truncated(pos, what, size));
                            }
                            pos += size;
                        }
                    }
                }
                if is_vertex {
                    vertex.push(cloud, self.has_color, file)?;
                }
            }
        }
        if pos < bytes.len() {
            cloud.warn(CloudWarning::TrailingBytes {
                file: file.to_owned(),
                at: Location::Byte(pos),
                bytes: bytes.len() - pos,
            });
        }
        Ok(())
    }

    /// Walks every element's ascii data (one line per element instance) in `body`.
    fn ascii(
        &self,
        header: &Header,
        body: &[u8],
        cloud: &mut CloudBuilder,
    ) -> Result<(), CloudError> {
        let file = self.file;
        let mut lines = Lines::new(body, 0, header.data_line + 1);
        let mut rows = lines.by_ref().filter(|l| !is_blank(l.bytes));
        for element in &header.elements {
            if element.properties.is_empty() {
                continue;
            }
            let is_vertex = element.name == VERTEX;
            for found in 0..element.count {
                let Some(line) = rows.next() else {
                    return Err(CloudError::RowCount {
                        file: file.to_owned(),
                        at: end_of_file(body, header.data_line),
                        what: format!("`{}`", element.name),
                        expected: element.count,
                        found,
                    });
                };
                let vertex = self.ascii_line(element, &line, is_vertex)?;
                if is_vertex {
                    vertex.push(cloud, self.has_color, file)?;
                }
            }
        }
        if let Some(line) = rows.next() {
            cloud.warn(CloudWarning::SurplusLines {
                file: file.to_owned(),
                at: line.at(1),
                lines: 1 + rows.count(),
            });
        }
        Ok(())
    }

    /// Parses one ascii element instance; the values of a vertex are kept.
    fn ascii_line(
        &self,
        element: &Element,
        line: &Line<'_>,
        is_vertex: bool,
    ) -> Result<Vertex, CloudError> {
        let file = self.file;
        let text = line.text(file)?;
        let mut values = tokens(text);
        let mut used = 0;
        let mut vertex = Vertex::default();
        let mut next = |scalar: Scalar, still_needed: usize| {
            let Some((column, token)) = values.next() else {
                return Err(CloudError::TokenCount {
                    file: file.to_owned(),
                    at: line.at(1),
                    expected: used + still_needed,
                    found: used,
                });
            };
            used += 1;
            let value = scalar
                .parse_ascii(token)
                .ok_or_else(|| CloudError::BadNumber {
                    file: file.to_owned(),
                    at: line.at(column),
                    token: token.to_owned(),
                    kind: scalar.describe(),
                })?;
            Ok((value, line.at(column)))
        };
        let properties = &element.properties;
        for (i, property) in properties.iter().enumerate() {
            let after = properties.len() - i - 1;
            match property.kind {
                PropertyKind::Scalar(scalar) => {
                    let (value, at) = next(scalar, 1 + after)?;
                    if is_vertex {
                        vertex.set(self.roles[i], property, scalar, value, at, file)?;
                    }
                }
                PropertyKind::List { length, item } => {
                    let (n, at) = next(length, 1 + after)?;
                    let n = list_length(n, at, file)?;
                    for k in 0..n {
                        next(item, n - k + after)?;
                    }
                }
            }
        }
        if values.next().is_some() {
            return Err(CloudError::TokenCount {
                file: file.to_owned(),
                at: line.at(1),
                expected: used,
                found: used + 1 + values.count(),
            });
        }
        Ok(vertex)
    }
}

/// The line after the last line of `body` (whose first line follows line `data_line`).
fn end_of_file(body: &[u8], data_line: usize) -> Location {
    let last = Lines::new(body, 0, data_line + 1)
        .last()
        .map_or(data_line, |l| l.number);
    Location::Line {
        line: last + 1,
        column: 1,
    }
}

/// A list length read as a number, checked to be a whole, non-negative count.
fn list_length(value: f64, at: Location, file: &str) -> Result<usize, CloudError> {
    if value.fract() == 0.0 && value >= 0.0 {
        Ok(value as usize)
    } else {
        Err(CloudError::BadListLength {
            file: file.to_owned(),
            at,
            value,
        })
    }
}

/// Writes `cloud` as a PLY file: one `vertex` element with `double` `x y z`, `uint label`, and
/// `uchar red green blue` when it has colours (positions are kept exactly).
///
/// `labels` and `colors` are expected to be as long as `points`; missing entries are written as
/// 0 (black).
pub fn write_ply(cloud: &LabelledCloud, format: PlyFormat) -> Vec<u8> {
    let n = cloud.points.len();
    let colors = cloud.colors.as_ref();
    let mut out = format!(
        "ply\nformat {} 1.0\ncomment written by secc\nelement vertex {n}\n\
         property double x\nproperty double y\nproperty double z\nproperty uint label\n",
        format.keyword()
    );
    if colors.is_some() {
        out.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    out.push_str("end_header\n");
    let mut out = out.into_bytes();
    let label = |i: usize| cloud.labels.get(i).copied().unwrap_or(0);
    let color = |i: usize| colors.map(|c| c.get(i).copied().unwrap_or_default());
    for (i, p) in cloud.points.iter().enumerate() {
        match format {
            PlyFormat::Ascii => {
                let mut line = format!("{} {} {} {}", p.x, p.y, p.z, label(i));
                if let Some([r, g, b]) = color(i) {
                    line.push_str(&format!(" {r} {g} {b}"));
                }
                line.push('\n');
                out.extend_from_slice(line.as_bytes());
            }
            PlyFormat::BinaryLittleEndian | PlyFormat::BinaryBigEndian => {
                let big = format == PlyFormat::BinaryBigEndian;
                for c in [p.x, p.y, p.z] {
                    out.extend_from_slice(&if big {
                        c.to_be_bytes()
                    } else {
                        c.to_le_bytes()
                    });
                }
                let l = label(i);
                out.extend_from_slice(&if big {
                    l.to_be_bytes()
                } else {
                    l.to_le_bytes()
                });
                if let Some(rgb) = color(i) {
                    out.extend_from_slice(&rgb);
                }
            }
        }
    }
    out
}

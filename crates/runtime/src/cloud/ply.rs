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

use std::ops::Range;

use secc_model::loc::Loc;

use super::scalar::Scalar;
use super::text::{Line, Lines, Source, is_blank, tokens};
use super::{
    CloudBuilder, CloudError, CloudErrorKind, CloudWarning, LabelledCloud, Location, MAX_POINTS,
    ReadOptions, color_channel, list_fields,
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
    at: Range<usize>,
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
    /// Its `element` line.
    at: Range<usize>,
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
fn parse_header(src: &Source) -> Result<Header, CloudError> {
    let mut lines = Lines::new(src.bytes, 0, 1);
    let first = lines.next();
    let magic = first.and_then(|l| l.text(src).ok()).map(str::trim_end);
    if magic != Some("ply") {
        let span = first.map_or(0..0, |l| l.span());
        return Err(src.error(CloudErrorKind::NotPly, src.at(span)));
    }
    let mut format: Option<(PlyFormat, usize)> = None;
    let mut elements: Vec<Element> = Vec::new();
    // Sets, not scans of `elements`: a header may declare 10^5 properties.
    let mut element_names = std::collections::HashSet::new();
    let mut property_names = std::collections::HashSet::new();
    while let Some(line) = lines.next() {
        let text = line.text(src)?;
        let values: Vec<(usize, &str)> = tokens(text).collect();
        let at = |kind: CloudErrorKind, span: Range<usize>| src.error(kind, src.at(span));
        let token = |&(column, word): &(usize, &str)| line.token(column, word.len());
        let malformed = |expected| {
            let kind = CloudErrorKind::MalformedHeaderLine {
                text: text.to_owned(),
                expected,
            };
            at(kind, line.span())
        };
        match values.as_slice() {
            [] | [(_, "comment" | "obj_info"), ..] => {}
            [(_, "end_header")] => {
                let format = format.ok_or_else(|| {
                    src.error(
                        CloudErrorKind::MissingHeaderKey { key: "format" },
                        src.whole(),
                    )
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
                    let kind = CloudErrorKind::DuplicateHeaderKey {
                        key: "format".to_owned(),
                        first_line,
                    };
                    return Err(at(kind, line.span()));
                }
                let parsed = match rest {
                    [(_, "ascii"), (_, "1.0")] => PlyFormat::Ascii,
                    [(_, "binary_little_endian"), (_, "1.0")] => PlyFormat::BinaryLittleEndian,
                    [(_, "binary_big_endian"), (_, "1.0")] => PlyFormat::BinaryBigEndian,
                    [kind @ (_, word), version] => {
                        let span = token(kind).start..token(version).end;
                        let kind = CloudErrorKind::UnsupportedPlyFormat {
                            format: format!("{word} {}", version.1),
                        };
                        return Err(at(kind, span));
                    }
                    _ => return Err(malformed("format ascii 1.0")),
                };
                format = Some((parsed, line.number));
            }
            [(_, "element"), name, count] => {
                if !element_names.insert(name.1) {
                    let kind = CloudErrorKind::DuplicateField {
                        field: name.1.to_owned(),
                    };
                    return Err(at(kind, token(name)));
                }
                let number = count.1.parse().map_err(|_| {
                    let kind = CloudErrorKind::BadHeaderValue {
                        key: "element".to_owned(),
                        value: count.1.to_owned(),
                        expected: "a whole number of elements",
                    };
                    at(kind, token(count))
                })?;
                elements.push(Element {
                    name: name.1.to_owned(),
                    count: number,
                    properties: Vec::new(),
                    at: line.span(),
                });
            }
            [(_, "element"), ..] => return Err(malformed("element <name> <count>")),
            [(_, "property"), rest @ ..] => {
                let element_index = elements.len();
                let Some(element) = elements.last_mut() else {
                    return Err(malformed("element <name> <count>"));
                };
                let property = parse_property(src, &line, rest).ok_or_else(|| {
                    malformed("property <type> <name> or property list <type> <type> <name>")
                })??;
                if !property_names.insert((element_index, property.name.clone())) {
                    let kind = CloudErrorKind::DuplicateField {
                        field: property.name,
                    };
                    return Err(at(kind, property.at));
                }
                element.properties.push(property);
            }
            [key, ..] => {
                let kind = CloudErrorKind::UnknownHeaderKey {
                    key: key.1.to_owned(),
                    known: KEYWORDS,
                };
                return Err(at(kind, token(key)));
            }
        }
    }
    Err(src.error(
        CloudErrorKind::MissingHeaderKey { key: "end_header" },
        src.whole(),
    ))
}

/// The property of a `property` line (given without its keyword); `None` if it has the wrong
/// number of words.
fn parse_property(
    src: &Source,
    line: &Line<'_>,
    words: &[(usize, &str)],
) -> Option<Result<Property, CloudError>> {
    let token = |&(column, word): &(usize, &str)| line.token(column, word.len());
    let scalar = |word: &(usize, &str)| {
        Scalar::from_ply(word.1).ok_or_else(|| {
            let kind = CloudErrorKind::UnknownPropertyType {
                kind: word.1.to_owned(),
            };
            src.error(kind, src.at(token(word)))
        })
    };
    let property = |name: &(usize, &str), kind| Property {
        name: name.1.to_owned(),
        kind,
        at: token(name),
    };
    Some(match words {
        [(_, "list"), length, item, name] => (|| {
            let (length_type, item) = (scalar(length)?, scalar(item)?);
            if length_type.is_float() {
                let kind = CloudErrorKind::BadFieldType {
                    field: name.1.to_owned(),
                    kind: length.1.to_owned(),
                    expected: "an integer type for the list length (usually `uchar`)",
                };
                return Err(src.error(kind, src.at(token(length))));
            }
            Ok(property(
                name,
                PropertyKind::List {
                    length: length_type,
                    item,
                },
            ))
        })(),
        [kind, name] if kind.1 != "list" => {
            scalar(kind).map(|s| property(name, PropertyKind::Scalar(s)))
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
fn roles(vertex: &Element, src: &Source, options: &ReadOptions) -> Result<Vec<Role>, CloudError> {
    let names = || list_fields(vertex.properties.iter().map(|p| p.name.as_str()));
    let find = |name: &str| vertex.properties.iter().position(|p| p.name == name);
    let at_vertex = |kind: CloudErrorKind| src.error(kind, src.at(vertex.at.clone()));
    let mut roles = vec![Role::Skip; vertex.properties.len()];
    for (axis, role) in [("x", Role::X), ("y", Role::Y), ("z", Role::Z)] {
        let i = find(axis).ok_or_else(|| {
            at_vertex(CloudErrorKind::MissingCoordinate {
                axis,
                available: names(),
            })
        })?;
        roles[i] = role;
    }
    let label = find(options.field());
    if label.is_none() && options.missing_label_is_error() {
        return Err(at_vertex(CloudErrorKind::MissingLabelField {
            field: options.field().to_owned(),
            available: names(),
        }));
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
                return Err(at_vertex(CloudErrorKind::MissingColorChannel {
                    channel,
                    available: names(),
                }));
            };
            if roles[i] == Role::Skip {
                roles[i] = *role;
            }
        }
    }
    for (property, role) in vertex.properties.iter().zip(&roles) {
        if *role != Role::Skip && matches!(property.kind, PropertyKind::List { .. }) {
            let kind = CloudErrorKind::FieldNotScalar {
                field: property.name.clone(),
                found: "a list".to_owned(),
            };
            return Err(src.error(kind, src.at(property.at.clone())));
        }
    }
    Ok(roles)
}

/// Where a value of an element is, cheap to keep for every point: made a [`Loc`] only for an
/// error.
#[derive(Clone, Debug)]
enum Place {
    /// Bytes of an ascii line.
    Text(Range<usize>),
    /// Instance `index` of the element, its property `property`, at byte `byte`.
    Binary {
        index: usize,
        property: usize,
        byte: usize,
    },
}

impl Place {
    fn loc(&self, src: &Source, element: &Element) -> Loc {
        match self {
            Place::Text(span) => src.at(span.clone()),
            // Binary data has no lines: the element, its instance, the property and the byte.
            Place::Binary {
                index,
                property,
                byte,
            } => {
                let property = element.properties.get(*property).map_or("", |p| &p.name);
                src.binary(format!(
                    "{} {index}, property `{property}`, byte {byte}",
                    element.name
                ))
            }
        }
    }
}

/// One vertex's values as they are read.
#[derive(Default)]
struct Vertex {
    xyz: [f64; 3],
    label: f64,
    label_at: Option<Place>,
    color: [u8; 3],
}

/// What a vertex needs to place its errors.
struct Of<'a, 'b> {
    src: &'a Source<'b>,
    element: &'a Element,
}

impl Vertex {
    /// Stores `value` of a property with `role`; colours are checked here. `at` says where the
    /// value is, for errors.
    fn set(
        &mut self,
        role: Role,
        property: &Property,
        scalar: Scalar,
        value: f64,
        at: Place,
        of: &Of,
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
        self.color[channel] = color_channel(value, scalar.is_float()).ok_or_else(|| {
            let kind = CloudErrorKind::BadColor {
                field: property.name.clone(),
                value,
            };
            CloudError::new(kind, at.loc(of.src, of.element))
        })?;
        Ok(())
    }

    fn push(self, cloud: &mut CloudBuilder, has_color: bool, of: &Of) -> Result<(), CloudError> {
        let at = self.label_at;
        // Without a label property every label is 0, which is valid: `at` is then never used.
        cloud.push(
            self.xyz,
            self.label,
            has_color.then_some(self.color),
            || at.map_or_else(|| of.src.whole(), |p| p.loc(of.src, of.element)),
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
    let src = Source { file, bytes };
    let header = parse_header(&src)?;
    let vertex = header
        .elements
        .iter()
        .find(|e| e.name == VERTEX)
        .ok_or_else(|| {
            let kind = CloudErrorKind::MissingHeaderKey {
                key: "element vertex",
            };
            src.error(kind, src.whole())
        })?;
    if vertex.count > MAX_POINTS {
        let kind = CloudErrorKind::TooManyPoints {
            points: vertex.count,
            max: MAX_POINTS,
        };
        return Err(src.error(kind, src.at(vertex.at.clone())));
    }
    let roles = roles(vertex, &src, options)?;
    let has_color = roles.contains(&Role::Red);
    let labelled = roles.contains(&Role::Label);
    let body = bytes.get(header.data_start..).unwrap_or_default();
    // A vertex takes at least one byte per property, which caps a forged count.
    let capacity = vertex
        .count
        .min(body.len() / vertex.properties.len().max(1));
    let mut cloud = CloudBuilder::new(capacity, has_color, labelled);
    let reader = Reader {
        src,
        roles: &roles,
        has_color,
    };
    match header.format {
        PlyFormat::Ascii => reader.ascii(&header, &mut cloud)?,
        PlyFormat::BinaryLittleEndian => reader.binary(&header, false, &mut cloud)?,
        PlyFormat::BinaryBigEndian => reader.binary(&header, true, &mut cloud)?,
    }
    Ok(cloud.finish(file))
}

/// What the body readers share.
struct Reader<'a> {
    src: Source<'a>,
    roles: &'a [Role],
    has_color: bool,
}

impl Reader<'_> {
    /// Walks every element's binary data from `header.data_start`.
    fn binary(
        &self,
        header: &Header,
        big_endian: bool,
        cloud: &mut CloudBuilder,
    ) -> Result<(), CloudError> {
        let src = &self.src;
        let bytes = src.bytes;
        let mut pos = header.data_start;
        let truncated = |at: usize, what, expected| {
            let kind = CloudErrorKind::Truncated {
                what,
                expected,
                actual: bytes.len().saturating_sub(at),
            };
            src.error(kind, src.binary(format!("byte {at}")))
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
            let of = Of { src, element };
            for k in 0..element.count {
                let mut vertex = Vertex::default();
                for (i, property) in element.properties.iter().enumerate() {
                    let place = Place::Binary {
                        index: k,
                        property: i,
                        byte: pos,
                    };
                    let read = |scalar: Scalar, pos: usize| {
                        let value = bytes.get(pos..).and_then(|b| scalar.decode(b, big_endian));
                        value.ok_or_else(|| truncated(pos, what, scalar.size()))
                    };
                    match property.kind {
                        PropertyKind::Scalar(scalar) => {
                            let value = read(scalar, pos)?;
                            pos += scalar.size();
                            if is_vertex {
                                vertex.set(self.roles[i], property, scalar, value, place, &of)?;
                            }
                        }
                        PropertyKind::List { length, item } => {
                            let n = read(length, pos)?;
                            let n = list_length(n, place, &of)?;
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
                    vertex.push(cloud, self.has_color, &of)?;
                }
            }
        }
        if pos < bytes.len() {
            cloud.warn(CloudWarning::TrailingBytes {
                file: src.file.to_owned(),
                at: Location::Byte(pos),
                bytes: bytes.len() - pos,
            });
        }
        Ok(())
    }

    /// Walks every element's ascii data (one line per element instance).
    fn ascii(&self, header: &Header, cloud: &mut CloudBuilder) -> Result<(), CloudError> {
        let src = &self.src;
        let mut lines = Lines::new(src.bytes, header.data_start, header.data_line + 1);
        let mut rows = lines.by_ref().filter(|l| !is_blank(l.bytes));
        for element in &header.elements {
            if element.properties.is_empty() {
                continue;
            }
            let is_vertex = element.name == VERTEX;
            for found in 0..element.count {
                let Some(line) = rows.next() else {
                    let kind = CloudErrorKind::RowCount {
                        what: format!("`{}`", element.name),
                        expected: element.count,
                        found,
                    };
                    let end = src.bytes.len();
                    return Err(src.error(kind, src.at(end..end)));
                };
                let vertex = self.ascii_line(element, &line, is_vertex)?;
                if is_vertex {
                    vertex.push(cloud, self.has_color, &Of { src, element })?;
                }
            }
        }
        if let Some(line) = rows.next() {
            cloud.warn(CloudWarning::SurplusLines {
                file: src.file.to_owned(),
                at: line.location(1),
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
        let src = &self.src;
        let of = Of { src, element };
        let text = line.text(src)?;
        let mut values = tokens(text);
        let mut used = 0;
        let mut vertex = Vertex::default();
        let token_count = |expected, found| {
            let kind = CloudErrorKind::TokenCount { expected, found };
            src.error(kind, src.at(line.span()))
        };
        let mut next = |scalar: Scalar, still_needed: usize| {
            let Some((column, token)) = values.next() else {
                return Err(token_count(used + still_needed, used));
            };
            used += 1;
            let span = line.token(column, token.len());
            let value = scalar.parse_ascii(token).ok_or_else(|| {
                let kind = CloudErrorKind::BadNumber {
                    token: token.to_owned(),
                    kind: scalar.describe(),
                };
                src.error(kind, src.at(span.clone()))
            })?;
            Ok((value, span))
        };
        let properties = &element.properties;
        for (i, property) in properties.iter().enumerate() {
            let after = properties.len() - i - 1;
            match property.kind {
                PropertyKind::Scalar(scalar) => {
                    let (value, span) = next(scalar, 1 + after)?;
                    if is_vertex {
                        let at = Place::Text(span);
                        vertex.set(self.roles[i], property, scalar, value, at, &of)?;
                    }
                }
                PropertyKind::List { length, item } => {
                    let (n, span) = next(length, 1 + after)?;
                    let n = list_length(n, Place::Text(span), &of)?;
                    for k in 0..n {
                        next(item, n - k + after)?;
                    }
                }
            }
        }
        if values.next().is_some() {
            return Err(token_count(used, used + 1 + values.count()));
        }
        Ok(vertex)
    }
}

/// A list length read as a number, checked to be a whole, non-negative count (`at` says where
/// it is, for the error).
fn list_length(value: f64, at: Place, of: &Of) -> Result<usize, CloudError> {
    if value.fract() == 0.0 && value >= 0.0 {
        Ok(value as usize)
    } else {
        let kind = CloudErrorKind::BadListLength { value };
        Err(CloudError::new(kind, at.loc(of.src, of.element)))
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

//! PCL's PCD format: the header, and `ascii`, `binary` and `binary_compressed` data.
//!
//! The header is text, one `KEY values...` line each (`#` starts a comment line); `DATA` ends it.
//! `binary` data is one packed little-endian record per point, fields in `FIELDS` order.
//! `binary_compressed` data is a `u32` compressed size, a `u32` decoded size, then an LZF stream
//! whose decoded bytes are field-major: every point's first field, then every point's second...
//! Both layouts are read through [`Column`]s, which say where point `i`'s value of a field is.
//!
//! As PCL's reader does, data after the declared points is ignored with a [`CloudWarning`]
//! (PCL pads `binary_compressed` files: the compressed size word is then smaller than the bytes
//! that follow it), and data short of them is an error.

use std::ops::Range;

use nalgebra::Point3;
use secc_model::loc::Loc;

use super::scalar::Scalar;
use super::text::{Line, Lines, Source, is_blank, tokens};
use super::{
    CloudBuilder, CloudError, CloudErrorKind, CloudWarning, LabelledCloud, Location, MAX_POINTS,
    ReadOptions, list_fields, lzf,
};

/// How a PCD file stores its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcdData {
    /// One text line per point.
    Ascii,
    /// Packed little-endian records.
    Binary,
    /// LZF-compressed, field-major.
    BinaryCompressed,
}

impl PcdData {
    /// The word on the `DATA` line.
    fn keyword(self) -> &'static str {
        match self {
            Self::Ascii => "ascii",
            Self::Binary => "binary",
            Self::BinaryCompressed => "binary_compressed",
        }
    }
}

/// The header keywords, for the unknown-keyword help.
const KEYWORDS: &str =
    "VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS and DATA";

/// One declared field.
#[derive(Debug)]
struct Field {
    name: String,
    scalar: Scalar,
    count: usize,
    /// Where its name is on the `FIELDS` line.
    at: Range<usize>,
}

impl Field {
    /// Bytes this field takes per point.
    fn bytes(&self) -> usize {
        self.scalar.size() * self.count
    }
}

/// What a header declares.
#[derive(Debug)]
struct Header {
    fields: Vec<Field>,
    /// Where the `FIELDS` line is (for errors about the field list as a whole).
    fields_at: Range<usize>,
    points: usize,
    data: PcdData,
    /// Byte offset where the data starts.
    data_start: usize,
    /// Line number of the `DATA` line.
    data_line: usize,
    /// The translation of `VIEWPOINT`, if the header has one.
    viewpoint: Option<Point3<f64>>,
    /// `WIDTH` and `HEIGHT`.
    size: (usize, usize),
}

/// A header line split into its keyword's values, each with its column.
struct KeyLine<'a> {
    line: Line<'a>,
    text: &'a str,
    values: Vec<(usize, &'a str)>,
}

impl KeyLine<'_> {
    /// The whole line.
    fn whole(&self) -> Range<usize> {
        self.line.span()
    }

    /// The value at `column` (as [`tokens`] gives it).
    fn value(&self, (column, token): (usize, &str)) -> Range<usize> {
        self.line.token(column, token.len())
    }

    fn malformed(&self, src: &Source, expected: &'static str) -> CloudError {
        let kind = CloudErrorKind::MalformedHeaderLine {
            text: self.text.to_owned(),
            expected,
        };
        src.error(kind, src.at(self.whole()))
    }

    /// The single value of a one-value line.
    fn single(&self, src: &Source, expected: &'static str) -> Result<(usize, &str), CloudError> {
        match self.values.as_slice() {
            [value] => Ok(*value),
            _ => Err(self.malformed(src, expected)),
        }
    }
}

/// A [`CloudErrorKind::BadHeaderValue`] at `value` of `line`.
fn bad_value(
    src: &Source,
    line: &KeyLine<'_>,
    key: &str,
    value: (usize, &str),
    expected: &'static str,
) -> CloudError {
    let kind = CloudErrorKind::BadHeaderValue {
        key: key.to_owned(),
        value: value.1.to_owned(),
        expected,
    };
    src.error(kind, src.at(line.value(value)))
}

/// Parses `token` as a `usize` header value, or a [`CloudErrorKind::BadHeaderValue`].
fn header_number(
    src: &Source,
    line: &KeyLine<'_>,
    key: &str,
    value: (usize, &str),
    expected: &'static str,
) -> Result<usize, CloudError> {
    value
        .1
        .parse()
        .map_err(|_| bad_value(src, line, key, value, expected))
}

/// The header lines by keyword, before their values are interpreted.
#[derive(Default)]
struct RawHeader<'a> {
    fields: Option<KeyLine<'a>>,
    size: Option<KeyLine<'a>>,
    kind: Option<KeyLine<'a>>,
    count: Option<KeyLine<'a>>,
    width: Option<KeyLine<'a>>,
    height: Option<KeyLine<'a>>,
    points: Option<KeyLine<'a>>,
    data: Option<(PcdData, usize, usize)>,
    viewpoint: Option<Point3<f64>>,
}

/// Splits the header into its keyword lines, checking shapes that need no other line.
fn split_header<'a>(src: &Source<'a>) -> Result<RawHeader<'a>, CloudError> {
    let mut raw = RawHeader::default();
    let mut version: Option<usize> = None;
    let mut viewpoint: Option<usize> = None;
    let mut lines = Lines::new(src.bytes, 0, 1);
    while let Some(line) = lines.next() {
        let text = line.text(src)?;
        let mut parts = tokens(text);
        let Some((key_column, key)) = parts.next() else {
            continue;
        };
        if key.starts_with('#') {
            continue;
        }
        let key_line = KeyLine {
            line,
            text,
            values: parts.collect(),
        };
        let slot = match key {
            "FIELDS" => &mut raw.fields,
            "SIZE" => &mut raw.size,
            "TYPE" => &mut raw.kind,
            "COUNT" => &mut raw.count,
            "WIDTH" => &mut raw.width,
            "HEIGHT" => &mut raw.height,
            "POINTS" => &mut raw.points,
            "VERSION" | "VIEWPOINT" => {
                let seen = if key == "VERSION" {
                    &mut version
                } else {
                    &mut viewpoint
                };
                if let Some(first_line) = *seen {
                    return Err(duplicate(src, &key_line, key, first_line));
                }
                *seen = Some(line.number);
                if key == "VERSION" {
                    let value = key_line.single(src, "VERSION 0.7")?;
                    // The versions PCL writes; the layout secc reads is theirs.
                    if !matches!(value.1, "0.7" | ".7" | "0.6" | ".6" | "0.5" | ".5") {
                        return Err(bad_value(
                            src,
                            &key_line,
                            "VERSION",
                            value,
                            "0.7 (or 0.6, 0.5: the versions PCL writes)",
                        ));
                    }
                } else {
                    raw.viewpoint = Some(parse_viewpoint(src, &key_line)?);
                }
                continue;
            }
            "DATA" => {
                let value = key_line.single(src, "DATA ascii|binary|binary_compressed")?;
                let data = match value.1 {
                    "ascii" => PcdData::Ascii,
                    "binary" => PcdData::Binary,
                    "binary_compressed" => PcdData::BinaryCompressed,
                    kind => {
                        let kind = CloudErrorKind::UnknownDataKind {
                            kind: kind.to_owned(),
                        };
                        return Err(src.error(kind, src.at(key_line.value(value))));
                    }
                };
                raw.data = Some((data, lines.pos(), line.number));
                return Ok(raw);
            }
            _ => {
                let kind = CloudErrorKind::UnknownHeaderKey {
                    key: key.to_owned(),
                    known: KEYWORDS,
                };
                return Err(src.error(kind, src.at(line.token(key_column, key.len()))));
            }
        };
        if let Some(first) = slot {
            return Err(duplicate(src, &key_line, key, first.line.number));
        }
        *slot = Some(key_line);
    }
    Err(missing(src, "DATA"))
}

/// A [`CloudErrorKind::MissingHeaderKey`]: the file as a whole, which has no such line.
fn missing(src: &Source, key: &'static str) -> CloudError {
    src.error(CloudErrorKind::MissingHeaderKey { key }, src.whole())
}

fn duplicate(src: &Source, line: &KeyLine<'_>, key: &str, first_line: usize) -> CloudError {
    let kind = CloudErrorKind::DuplicateHeaderKey {
        key: key.to_owned(),
        first_line,
    };
    src.error(kind, src.at(line.whole()))
}

/// `VIEWPOINT` takes seven finite numbers (translation, then a quaternion); the translation is
/// kept (the sensor's position), nothing is applied to the points.
fn parse_viewpoint(src: &Source, line: &KeyLine<'_>) -> Result<Point3<f64>, CloudError> {
    if line.values.len() != 7 {
        return Err(line.malformed(src, "VIEWPOINT tx ty tz qw qx qy qz"));
    }
    let mut numbers = [0.0; 7];
    for (number, &value) in numbers.iter_mut().zip(&line.values) {
        // `parse` takes `nan` and `inf`; a viewpoint must be a place.
        *number = value
            .1
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad_value(src, line, "VIEWPOINT", value, "a finite number"))?;
    }
    Ok(Point3::new(numbers[0], numbers[1], numbers[2]))
}

/// Parses and cross-checks the header.
fn parse_header(src: &Source) -> Result<Header, CloudError> {
    let raw = split_header(src)?;
    let (data, data_start, data_line) = raw.data.ok_or_else(|| missing(src, "DATA"))?;
    let fields_line = raw.fields.as_ref().ok_or_else(|| missing(src, "FIELDS"))?;
    let size_line = raw.size.as_ref().ok_or_else(|| missing(src, "SIZE"))?;
    let kind_line = raw.kind.as_ref().ok_or_else(|| missing(src, "TYPE"))?;
    let width_line = raw.width.as_ref().ok_or_else(|| missing(src, "WIDTH"))?;
    if fields_line.values.is_empty() {
        return Err(fields_line.malformed(src, "FIELDS x y z label"));
    }
    let n = fields_line.values.len();
    let lists = [
        ("SIZE", Some(size_line)),
        ("TYPE", Some(kind_line)),
        ("COUNT", raw.count.as_ref()),
    ];
    for (key, line) in lists {
        if let Some(line) = line.filter(|l| l.values.len() != n) {
            let kind = CloudErrorKind::FieldListLength {
                key,
                found: line.values.len(),
                fields: n,
            };
            return Err(src.error(kind, src.at(line.whole())));
        }
    }
    let mut fields: Vec<Field> = Vec::with_capacity(n);
    // A set, not a scan of `fields`: a header may declare 10^5 fields.
    let mut names = std::collections::HashSet::with_capacity(n);
    for i in 0..n {
        let name_value = fields_line.values[i];
        let name = name_value.1;
        let size_value = size_line.values[i];
        let size = header_number(
            src,
            size_line,
            "SIZE",
            size_value,
            "a size in bytes: 1, 2, 4 or 8",
        )?;
        let kind_value = kind_line.values[i];
        let scalar = Scalar::from_pcd(kind_value.1, size).ok_or_else(|| {
            let kind = CloudErrorKind::UnknownFieldType {
                field: name.to_owned(),
                kind: kind_value.1.to_owned(),
                size,
            };
            src.error(kind, src.at(kind_line.value(kind_value)))
        })?;
        let count = match &raw.count {
            None => 1,
            Some(line) => {
                let value = line.values[i];
                let expected = "a positive whole number";
                let count = header_number(src, line, "COUNT", value, expected)?;
                if count == 0 {
                    return Err(bad_value(src, line, "COUNT", value, expected));
                }
                count
            }
        };
        let at = fields_line.value(name_value);
        // PCL pads records with fields all named `_`; any other name must be unique.
        if name != "_" && !names.insert(name) {
            let kind = CloudErrorKind::DuplicateField {
                field: name.to_owned(),
            };
            return Err(src.error(kind, src.at(at)));
        }
        fields.push(Field {
            name: name.to_owned(),
            scalar,
            count,
            at,
        });
    }
    let width = header_number(
        src,
        width_line,
        "WIDTH",
        width_line.single(src, "WIDTH <points per row>")?,
        "a whole number of points",
    )?;
    let height = match &raw.height {
        None => 1,
        Some(line) => {
            let value = line.single(src, "HEIGHT <rows, 1 if unorganized>")?;
            header_number(src, line, "HEIGHT", value, "a whole number of rows")?
        }
    };
    let product = width.checked_mul(height);
    let points = match &raw.points {
        None => product.ok_or_else(|| {
            let kind = CloudErrorKind::BadHeaderValue {
                key: "WIDTH".to_owned(),
                value: width.to_string(),
                expected: "a width whose product with `HEIGHT` is a point count",
            };
            src.error(kind, src.at(width_line.whole()))
        })?,
        Some(line) => {
            let value = line.single(src, "POINTS <number of points>")?;
            let points = header_number(src, line, "POINTS", value, "a whole number of points")?;
            if product != Some(points) {
                let kind = CloudErrorKind::PointCountMismatch {
                    width,
                    height,
                    points,
                };
                return Err(src.error(kind, src.at(line.value(value))));
            }
            points
        }
    };
    if points > MAX_POINTS {
        let at = raw.points.as_ref().unwrap_or(width_line).whole();
        let kind = CloudErrorKind::TooManyPoints {
            points,
            max: MAX_POINTS,
        };
        return Err(src.error(kind, src.at(at)));
    }
    // Every field's bytes per point must fit too, or the layout arithmetic below could overflow.
    let mut record = 0usize;
    for (i, field) in fields.iter().enumerate() {
        record = field
            .scalar
            .size()
            .checked_mul(field.count)
            .and_then(|b| b.checked_add(record))
            .ok_or_else(|| {
                let kind = CloudErrorKind::BadHeaderValue {
                    key: "COUNT".to_owned(),
                    value: field.count.to_string(),
                    expected: "a count that keeps a point's record within memory",
                };
                let at = raw
                    .count
                    .as_ref()
                    .map_or(field.at.clone(), |l| l.value(l.values[i]));
                src.error(kind, src.at(at))
            })?;
    }
    Ok(Header {
        fields,
        fields_at: fields_line.whole(),
        points,
        data,
        data_start,
        data_line,
        viewpoint: raw.viewpoint,
        size: (width, height),
    })
}

/// What a field means to secc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    X,
    Y,
    Z,
    Label,
    Rgb,
    Skip,
}

/// The fields secc reads: the role of each field, and the index of each role's field.
struct Roles {
    of_field: Vec<Role>,
    xyz: [usize; 3],
    /// `None` when the file has no label field and `ReadOptions` lets it go without.
    label: Option<usize>,
    rgb: Option<usize>,
}

/// Finds the fields secc reads, checking that x, y, z and the label (unless `options` let it
/// go without) exist and are single values.
fn roles(header: &Header, src: &Source, options: &ReadOptions) -> Result<Roles, CloudError> {
    let names = || list_fields(header.fields.iter().map(|f| f.name.as_str()));
    let find = |name: &str| header.fields.iter().position(|f| f.name == name);
    let mut roles = vec![Role::Skip; header.fields.len()];
    let mut xyz = [0; 3];
    let axes = [("x", Role::X), ("y", Role::Y), ("z", Role::Z)];
    for ((axis, role), index) in axes.into_iter().zip(&mut xyz) {
        let i = find(axis).ok_or_else(|| {
            let kind = CloudErrorKind::MissingCoordinate {
                axis,
                available: names(),
            };
            src.error(kind, src.at(header.fields_at.clone()))
        })?;
        roles[i] = role;
        *index = i;
    }
    let label = find(options.field());
    if label.is_none() && options.missing_label_is_error() {
        let kind = CloudErrorKind::MissingLabelField {
            field: options.field().to_owned(),
            available: names(),
        };
        return Err(src.error(kind, src.at(header.fields_at.clone())));
    }
    if let Some(label) = label {
        roles[label] = Role::Label;
    }
    let rgb = find("rgb")
        .or_else(|| find("rgba"))
        .filter(|&i| roles[i] == Role::Skip);
    if let Some(rgb) = rgb {
        let field = &header.fields[rgb];
        if field.scalar.size() != 4 {
            let kind = CloudErrorKind::BadFieldType {
                field: field.name.clone(),
                kind: field.scalar.pcd_name().to_owned(),
                expected: "a 4-byte `F` or `U` field holding a packed 0xRRGGBB",
            };
            return Err(src.error(kind, src.at(field.at.clone())));
        }
        roles[rgb] = Role::Rgb;
    }
    for (field, role) in header.fields.iter().zip(&roles) {
        if *role != Role::Skip && field.count != 1 {
            let kind = CloudErrorKind::FieldNotScalar {
                field: field.name.clone(),
                found: format!("`COUNT` {}", field.count),
            };
            return Err(src.error(kind, src.at(field.at.clone())));
        }
    }
    Ok(Roles {
        of_field: roles,
        xyz,
        label,
        rgb,
    })
}

/// Reads a PCD file held in `bytes`; `file` names it in errors.
///
/// The cloud needs `x`, `y`, `z` and a label field: `label_field`, or
/// [`DEFAULT_LABEL_FIELD`](super::DEFAULT_LABEL_FIELD) when `None` (PCL's `PointXYZL`, as LCCP
/// writes it). A 4-byte `rgb` or `rgba` field (a packed 0xRRGGBB, as PCL stores colours) gives
/// colours. Other fields, padding `_` and `COUNT` > 1 fields are skipped. Points with a NaN or
/// infinite coordinate are skipped and counted. [`read_pcd_with`] can do without labels.
pub fn read_pcd(
    bytes: &[u8],
    file: &str,
    label_field: Option<&str>,
) -> Result<LabelledCloud, CloudError> {
    let options = ReadOptions {
        label_field,
        ..ReadOptions::default()
    };
    read_pcd_with(bytes, file, &options)
}

/// Reads a PCD file held in `bytes` as [`read_pcd`] does, the label field as `options` say.
///
/// The `VIEWPOINT` translation becomes [`LabelledCloud::viewpoint`]; data after the declared
/// points becomes a [`CloudWarning`].
pub fn read_pcd_with(
    bytes: &[u8],
    file: &str,
    options: &ReadOptions,
) -> Result<LabelledCloud, CloudError> {
    let src = Source { file, bytes };
    let header = parse_header(&src)?;
    let roles = roles(&header, &src, options)?;
    let body = bytes.get(header.data_start..).unwrap_or_default();
    let mut cloud = match header.data {
        PcdData::Ascii => read_ascii(&header, &roles, &src),
        PcdData::Binary => read_binary(&header, &roles, body, &src),
        PcdData::BinaryCompressed => read_compressed(&header, &roles, body, &src),
    }?;
    cloud.viewpoint = header.viewpoint;
    cloud.image_size = (header.size.1 > 1).then_some(header.size);
    Ok(cloud)
}

/// Where point `i`'s value of one field is: `base + i * stride` in the decoded data.
#[derive(Clone, Copy, Debug)]
struct Column {
    scalar: Scalar,
    base: usize,
    stride: usize,
    /// The field's index in the header, to name it in errors.
    field: usize,
}

impl Column {
    fn offset(self, i: usize) -> usize {
        self.base + i * self.stride
    }

    fn value(self, data: &[u8], i: usize) -> Option<f64> {
        self.scalar.decode(data.get(self.offset(i)..)?, false)
    }

    /// The raw 32 bits (a packed colour).
    fn bits(self, data: &[u8], i: usize) -> Option<u32> {
        let offset = self.offset(i);
        Some(u32::from_le_bytes(
            data.get(offset..offset + 4)?.try_into().ok()?,
        ))
    }
}

/// The columns secc reads, from the byte offset of each field's first value and its stride.
struct Columns {
    xyz: [Column; 3],
    label: Option<Column>,
    rgb: Option<Column>,
}

impl Columns {
    /// The columns of `roles`' fields; `layout` gives field `i`'s (base, stride).
    fn new(header: &Header, roles: &Roles, layout: impl Fn(usize) -> (usize, usize)) -> Self {
        let column = |i: usize| {
            let (base, stride) = layout(i);
            Column {
                scalar: header.fields[i].scalar,
                base,
                stride,
                field: i,
            }
        };
        Self {
            xyz: roles.xyz.map(column),
            label: roles.label.map(column),
            rgb: roles.rgb.map(column),
        }
    }
}

/// Reads `points` points from decoded binary data (records or field-major blocks) into `cloud`;
/// `at` says where point `i`'s value of a column is, for errors.
fn read_columns(
    cloud: &mut CloudBuilder,
    data: &[u8],
    points: usize,
    columns: &Columns,
    at: impl Fn(usize, Column) -> Loc,
) -> Result<(), CloudError> {
    // The callers check that `data` holds every point, so `None` means a bug, reported safely.
    let short = |i: usize, column: Column| {
        let kind = CloudErrorKind::Truncated {
            what: "point data",
            expected: column.offset(i) + column.scalar.size(),
            actual: data.len(),
        };
        CloudError::new(kind, at(i, column))
    };
    // Without a label field every label is 0, which is always valid: the column is never used.
    let label_column = columns.label.unwrap_or(columns.xyz[0]);
    for i in 0..points {
        let mut xyz = [0.0; 3];
        for (value, column) in xyz.iter_mut().zip(columns.xyz) {
            *value = column.value(data, i).ok_or_else(|| short(i, column))?;
        }
        let label = match columns.label {
            Some(column) => column.value(data, i).ok_or_else(|| short(i, column))?,
            None => 0.0,
        };
        let color = match columns.rgb {
            Some(rgb) => Some(unpack_rgb(rgb.bits(data, i).ok_or_else(|| short(i, rgb))?)),
            None => None,
        };
        cloud.push(xyz, label, color, || at(i, label_column))?;
    }
    Ok(())
}

/// PCL's packed colour 0x(AA)RRGGBB as `[r, g, b]`.
fn unpack_rgb(bits: u32) -> [u8; 3] {
    let [_, r, g, b] = bits.to_be_bytes();
    [r, g, b]
}

fn pack_rgb([r, g, b]: [u8; 3]) -> u32 {
    u32::from_be_bytes([0, r, g, b])
}

/// Bytes per point record.
fn record_size(header: &Header) -> usize {
    header.fields.iter().map(Field::bytes).sum()
}

/// Checks that `body` (at byte `start` of the file) holds at least `expected` bytes of `what`;
/// more is what PCL ignores too, so it is a warning.
fn check_length(
    body: &[u8],
    expected: usize,
    start: usize,
    src: &Source,
    what: &'static str,
) -> Result<Option<CloudWarning>, CloudError> {
    if body.len() < expected {
        let kind = CloudErrorKind::Truncated {
            what,
            expected,
            actual: body.len(),
        };
        return Err(src.error(kind, byte(src, start)));
    }
    Ok(
        (body.len() > expected).then(|| CloudWarning::TrailingBytes {
            file: src.file.to_owned(),
            at: Location::Byte(start + expected),
            bytes: body.len() - expected,
        }),
    )
}

/// A builder for the fields of `roles`, carrying `warning` if there is one.
fn builder(roles: &Roles, capacity: usize, warning: Option<CloudWarning>) -> CloudBuilder {
    let mut cloud = CloudBuilder::new(capacity, roles.rgb.is_some(), roles.label.is_some());
    if let Some(warning) = warning {
        cloud.warn(warning);
    }
    cloud
}

/// A byte of the file's binary data as a place.
fn byte(src: &Source, offset: usize) -> Loc {
    src.binary(format!("byte {offset}"))
}

fn read_binary(
    header: &Header,
    roles: &Roles,
    body: &[u8],
    src: &Source,
) -> Result<LabelledCloud, CloudError> {
    let record = record_size(header);
    let trailing = check_length(
        body,
        header.points.saturating_mul(record),
        header.data_start,
        src,
        "point data",
    )?;
    let offsets: Vec<usize> = header
        .fields
        .iter()
        .scan(0, |offset, f| {
            let start = *offset;
            *offset += f.bytes();
            Some(start)
        })
        .collect();
    let columns = Columns::new(header, roles, |i| (offsets[i], record));
    let mut cloud = builder(roles, header.points, trailing);
    read_columns(&mut cloud, body, header.points, &columns, |i, column| {
        src.binary(format!(
            "point {i}, field `{}`, byte {}",
            header.fields[column.field].name,
            header.data_start + column.offset(i)
        ))
    })?;
    Ok(cloud.finish(src.file))
}

fn read_compressed(
    header: &Header,
    roles: &Roles,
    body: &[u8],
    src: &Source,
) -> Result<LabelledCloud, CloudError> {
    let start = header.data_start;
    let sizes = body.get(..8).ok_or_else(|| {
        let kind = CloudErrorKind::Truncated {
            what: "compressed block sizes",
            expected: 8,
            actual: body.len(),
        };
        src.error(kind, byte(src, start))
    })?;
    let word = |i: usize| {
        let mut raw = [0; 4];
        raw.copy_from_slice(&sizes[i..i + 4]);
        u32::from_le_bytes(raw) as usize
    };
    let (compressed_size, decoded_size) = (word(0), word(4));
    let expected = header.points.saturating_mul(record_size(header));
    let bad_lzf = |offset: usize, reason: String| {
        src.error(CloudErrorKind::BadLzf { reason }, byte(src, offset))
    };
    if decoded_size != expected {
        return Err(bad_lzf(
            start + 4,
            format!(
                "the block decodes to {decoded_size} bytes, but the header declares {} points of {} bytes ({expected} bytes)",
                header.points,
                record_size(header)
            ),
        ));
    }
    // The decoded block is held whole: no more of it than of a whole file.
    let cap = secc_model::limits::CLOUD.bytes();
    if decoded_size as u64 > cap {
        return Err(bad_lzf(
            start + 4,
            format!(
                "the block decodes to {decoded_size} bytes, more than secc reads of a point cloud \
                 ({cap} bytes; SECC_MAX_INPUT_BYTES raises it)"
            ),
        ));
    }
    let stream = &body[8..];
    // PCL pads the file after the stream, so the size word may be less than what follows.
    let trailing = check_length(stream, compressed_size, start + 8, src, "compressed block")?;
    let stream = &stream[..compressed_size];
    let data = lzf::decompress(stream, decoded_size)
        .map_err(|e| bad_lzf(start + 8 + e.offset, e.reason))?;
    let blocks: Vec<usize> = header
        .fields
        .iter()
        .scan(0, |offset, f| {
            let start = *offset;
            *offset += f.bytes() * header.points;
            Some(start)
        })
        .collect();
    let columns = Columns::new(header, roles, |i| (blocks[i], header.fields[i].bytes()));
    let mut cloud = builder(roles, header.points, trailing);
    // Decoded bytes have no offset in the file: the point and field name the place.
    read_columns(&mut cloud, &data, header.points, &columns, |i, column| {
        src.binary(format!(
            "point {i}, field `{}`",
            header.fields[column.field].name
        ))
    })?;
    Ok(cloud.finish(src.file))
}

fn read_ascii(header: &Header, roles: &Roles, src: &Source) -> Result<LabelledCloud, CloudError> {
    // (type, role, values) of each field; skipped fields are still checked to be numbers. Runs,
    // not one entry per value: a forged `COUNT` must not allocate.
    let slots: Vec<(Scalar, Role, usize)> = header
        .fields
        .iter()
        .zip(&roles.of_field)
        .map(|(f, &r)| (f.scalar, r, f.count))
        .collect();
    let per_line: usize = slots.iter().map(|s| s.2).sum();
    let body_len = src.bytes.len().saturating_sub(header.data_start);
    // A point takes at least two bytes ("0\n"), so this caps a forged `POINTS`.
    let mut cloud = builder(roles, header.points.min(body_len / 2), None);
    let mut lines = Lines::new(src.bytes, header.data_start, header.data_line + 1);
    let mut rows = 0;
    while let Some(line) = lines.next() {
        if is_blank(line.bytes) {
            continue;
        }
        if rows == header.points {
            // PCL stops at the declared count; the rest is counted, not read.
            let surplus = 1 + lines.by_ref().filter(|l| !is_blank(l.bytes)).count();
            cloud.warn(CloudWarning::SurplusLines {
                file: src.file.to_owned(),
                at: line.location(1),
                lines: surplus,
            });
            break;
        }
        rows += 1;
        let text = line.text(src)?;
        let mut values = tokens(text);
        let (mut xyz, mut label, mut rgb, mut label_at) = ([0.0; 3], 0.0, None, line.span());
        let mut found = 0;
        for &(scalar, role, count) in &slots {
            for _ in 0..count {
                let Some((column, token)) = values.next() else {
                    return Err(token_count(src, &line, per_line, found));
                };
                found += 1;
                let span = line.token(column, token.len());
                let bad = || {
                    let kind = CloudErrorKind::BadNumber {
                        token: token.to_owned(),
                        kind: scalar.describe(),
                    };
                    src.error(kind, src.at(span.clone()))
                };
                if role == Role::Rgb {
                    rgb = Some(ascii_rgb(scalar, token).ok_or_else(bad)?);
                    continue;
                }
                let value = scalar.parse_ascii(token).ok_or_else(bad)?;
                match role {
                    Role::X => xyz[0] = value,
                    Role::Y => xyz[1] = value,
                    Role::Z => xyz[2] = value,
                    Role::Label => (label, label_at) = (value, span),
                    Role::Rgb | Role::Skip => {}
                }
            }
        }
        if values.next().is_some() {
            let found = per_line + 1 + values.count();
            return Err(token_count(src, &line, per_line, found));
        }
        cloud.push(xyz, label, rgb, || src.at(label_at))?;
    }
    if rows < header.points {
        let kind = CloudErrorKind::RowCount {
            what: "point".to_owned(),
            expected: header.points,
            found: rows,
        };
        let end = src.bytes.len();
        return Err(src.error(kind, src.at(end..end)));
    }
    Ok(cloud.finish(src.file))
}

fn token_count(src: &Source, line: &Line<'_>, expected: usize, found: usize) -> CloudError {
    let kind = CloudErrorKind::TokenCount { expected, found };
    src.error(kind, src.at(line.span()))
}

/// An ascii `rgb` value as a colour.
///
/// PCL writes an `F` `rgb` field in ascii as the packed integer (since 1.7; a float would turn
/// opaque colours into NaN). Older writers printed the float whose bits are the colour, a tiny
/// non-integral number; that is read back through its bits.
fn ascii_rgb(scalar: Scalar, token: &str) -> Option<[u8; 3]> {
    let bits = if scalar.is_float() {
        let value: f64 = token.parse().ok()?;
        if value.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&value) {
            value as u32
        } else if value.is_finite() {
            token.parse::<f32>().ok()?.to_bits()
        } else {
            return None;
        }
    } else {
        // `I4` holds the same 32 bits as a signed number.
        scalar.parse_ascii(token)? as i64 as u32
    };
    Some(unpack_rgb(bits))
}

/// Writes `cloud` as a PCD file: `x y z label` (`PointXYZL`), or `x y z rgb label`
/// (`PointXYZRGBL`) when it has colours, positions as `F4`, labels as `U4`, `rgb` as PCL's packed
/// `F4` (written in ascii as the packed integer, as PCL does).
///
/// Positions are rounded to `f32`. `labels` and `colors` are expected to be as long as `points`;
/// missing entries are written as 0 (black). `VIEWPOINT` is [`LabelledCloud::viewpoint`] with
/// no rotation (the origin when it is `None` or not finite).
pub fn write_pcd(cloud: &LabelledCloud, data: PcdData) -> Vec<u8> {
    let n = cloud.points.len();
    let viewpoint = cloud
        .viewpoint
        .filter(|p| p.iter().all(|c| c.is_finite()))
        .unwrap_or_else(Point3::origin);
    let with_rgb = cloud.colors.is_some();
    let (fields, size, kind, count) = if with_rgb {
        ("x y z rgb label", "4 4 4 4 4", "F F F F U", "1 1 1 1 1")
    } else {
        ("x y z label", "4 4 4 4", "F F F U", "1 1 1 1")
    };
    let mut out = format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS {fields}\nSIZE {size}\n\
         TYPE {kind}\nCOUNT {count}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT {} {} {} 1 0 0 0\n\
         POINTS {n}\nDATA {}\n",
        viewpoint.x,
        viewpoint.y,
        viewpoint.z,
        data.keyword()
    )
    .into_bytes();
    let label = |i: usize| cloud.labels.get(i).copied().unwrap_or(0);
    let rgb = |i: usize| {
        cloud
            .colors
            .as_ref()
            .map(|c| pack_rgb(c.get(i).copied().unwrap_or_default()))
    };
    let xyz = |i: usize| {
        let p = cloud.points[i];
        [p.x as f32, p.y as f32, p.z as f32]
    };
    match data {
        PcdData::Ascii => {
            use std::fmt::Write;
            let mut text = String::with_capacity(n * 40);
            for i in 0..n {
                let [x, y, z] = xyz(i);
                let _ = write!(text, "{x} {y} {z}");
                if let Some(rgb) = rgb(i) {
                    let _ = write!(text, " {rgb}");
                }
                let _ = writeln!(text, " {}", label(i));
            }
            out.extend_from_slice(text.as_bytes());
        }
        PcdData::Binary => {
            for i in 0..n {
                for c in xyz(i) {
                    out.extend_from_slice(&c.to_le_bytes());
                }
                if let Some(rgb) = rgb(i) {
                    out.extend_from_slice(&rgb.to_le_bytes());
                }
                out.extend_from_slice(&label(i).to_le_bytes());
            }
        }
        PcdData::BinaryCompressed => {
            let mut raw = Vec::with_capacity(n * 20);
            for axis in 0..3 {
                for i in 0..n {
                    raw.extend_from_slice(&xyz(i)[axis].to_le_bytes());
                }
            }
            if with_rgb {
                for i in 0..n {
                    raw.extend_from_slice(&rgb(i).unwrap_or(0).to_le_bytes());
                }
            }
            for i in 0..n {
                raw.extend_from_slice(&label(i).to_le_bytes());
            }
            let packed = lzf::compress(&raw);
            out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
            out.extend_from_slice(&(raw.len() as u32).to_le_bytes());
            out.extend_from_slice(&packed);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{ascii_rgb, pack_rgb, unpack_rgb};
    use crate::cloud::scalar::Scalar;

    #[test]
    fn packed_colours() {
        assert_eq!(unpack_rgb(0xff10_2030), [0x10, 0x20, 0x30]);
        assert_eq!(pack_rgb([0x10, 0x20, 0x30]), 0x0010_2030);
    }

    #[test]
    fn ascii_rgb_as_pcl_writes_it() {
        // PCL >= 1.7: the packed integer.
        assert_eq!(ascii_rgb(Scalar::F32, "4278190335"), Some([0, 0, 255]));
        assert_eq!(ascii_rgb(Scalar::F32, "1056816"), Some([0x10, 0x20, 0x30]));
        // Older PCL: the float whose bits are the colour.
        let old = f32::from_bits(0x0010_2030).to_string();
        assert_eq!(ascii_rgb(Scalar::F32, &old), Some([0x10, 0x20, 0x30]));
        assert_eq!(ascii_rgb(Scalar::U32, "1056816"), Some([0x10, 0x20, 0x30]));
        assert_eq!(ascii_rgb(Scalar::F32, "nan"), None);
        assert_eq!(ascii_rgb(Scalar::U32, "-1"), None);
    }
}

//! A small CDR reader for one message type, `sensor_msgs/msg/PointCloud2`, and its points as a
//! [`LabelledCloud`].
//!
//! ROS 2 serialises messages as OMG CDR (XCDR1): a 4-byte encapsulation header (representation
//! id, big-endian, then 2 option bytes), then the members in declaration order, each primitive
//! aligned to its size counted from the end of that header. Strings are a `uint32` length that
//! counts the terminating NUL, then the bytes; sequences a `uint32` count, then the elements.
//!
//! The message's `data` is raw bytes whose layout its `fields`, `point_step` and `row_step` give
//! and whose byte order `is_bigendian` gives (not the CDR's: a driver may relay another
//! machine's buffer untouched). Every length and offset is checked against what is there: a
//! message that is cut off or whose fields lie about its layout is a located error.

use nalgebra::Point3;

use super::bag::{BagError, BagErrorKind, MessageAt};
use super::{LabelledCloud, MAX_POINTS, ReadOptions};

/// `sensor_msgs/msg/PointField` datatypes (the constants of the message definition).
const INT8: u8 = 1;
const UINT8: u8 = 2;
const INT16: u8 = 3;
const UINT16: u8 = 4;
const INT32: u8 = 5;
const UINT32: u8 = 6;
const FLOAT32: u8 = 7;
const FLOAT64: u8 = 8;

/// One `sensor_msgs/msg/PointField`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PointField {
    /// The field's name (`x`, `rgb`, `label`, ...).
    pub name: String,
    /// Its byte offset in a point.
    pub offset: u32,
    /// Its datatype, 1 (INT8) to 8 (FLOAT64).
    pub datatype: u8,
    /// How many values of that type it holds.
    pub count: u32,
}

/// A decoded `sensor_msgs/msg/PointCloud2`; `data` borrows from the message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PointCloud2<'a> {
    /// `header.stamp`: seconds and nanoseconds.
    pub stamp: (i32, u32),
    /// `header.frame_id`: the frame the points are in.
    pub frame_id: String,
    /// Rows (1 for an unorganized cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The layout of one point.
    pub fields: Vec<PointField>,
    /// The byte order of `data`.
    pub is_bigendian: bool,
    /// Bytes from one point to the next in a row.
    pub point_step: u32,
    /// Bytes from one row to the next.
    pub row_step: u32,
    /// The points.
    pub data: &'a [u8],
    /// Whether the publisher says no point is invalid (NaN).
    pub is_dense: bool,
}

/// A cursor over a CDR payload: alignment is relative to `start` (the end of the encapsulation
/// header), reads are bounds-checked and name the member they read.
struct Reader<'m, 'a> {
    bytes: &'m [u8],
    start: usize,
    pos: usize,
    big: bool,
    at: &'a MessageAt,
}

impl<'m> Reader<'m, '_> {
    fn truncated(&self, field: &'static str, needed: usize) -> BagError {
        let kind = BagErrorKind::Truncated {
            field: field.to_owned(),
            needed,
            available: self.bytes.len().saturating_sub(self.pos),
        };
        BagError::new(kind, self.at.byte(self.pos))
    }

    /// `n` bytes after aligning to `align`.
    fn take(&mut self, n: usize, align: usize, field: &'static str) -> Result<&'m [u8], BagError> {
        let misalign = (self.pos - self.start) % align;
        if misalign != 0 {
            self.pos = self.pos.saturating_add(align - misalign);
        }
        let end = self
            .pos
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| self.truncated(field, n))?;
        let taken = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(taken)
    }

    fn u8(&mut self, field: &'static str) -> Result<u8, BagError> {
        Ok(self.take(1, 1, field)?[0])
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, BagError> {
        let b = self.take(4, 4, field)?;
        let b = [b[0], b[1], b[2], b[3]];
        Ok(if self.big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    /// A length-prefixed sequence's bytes (`count` elements of one byte).
    fn bytes(&mut self, field: &'static str) -> Result<&'m [u8], BagError> {
        let len = self.u32(field)? as usize;
        self.take(len, 1, field)
    }

    /// A CDR string: its length counts a terminating NUL, which is dropped.
    fn string(&mut self, field: &'static str) -> Result<String, BagError> {
        let raw = self.bytes(field)?;
        let text = raw.strip_suffix(&[0]).unwrap_or(raw);
        String::from_utf8(text.to_vec()).map_err(|_| {
            let kind = BagErrorKind::NotText {
                field: field.to_owned(),
            };
            BagError::new(kind, self.at.loc())
        })
    }
}

/// Decodes a CDR-serialised `sensor_msgs/msg/PointCloud2` (`message` starts with the 4-byte
/// encapsulation header).
pub fn decode_point_cloud2<'m>(
    message: &'m [u8],
    at: &MessageAt,
) -> Result<PointCloud2<'m>, BagError> {
    let mut r = Reader {
        bytes: message,
        start: 0,
        pos: 0,
        big: false,
        at,
    };
    let header = r.take(4, 1, "encapsulation header")?;
    let id = u16::from_be_bytes([header[0], header[1]]);
    r.big = match id {
        0x0000 => true,
        0x0001 => false,
        _ => {
            let kind = BagErrorKind::Encapsulation { id };
            return Err(BagError::new(kind, at.loc()));
        }
    };
    r.start = 4;
    let sec = r.u32("header.stamp.sec")? as i32;
    let nanosec = r.u32("header.stamp.nanosec")?;
    let frame_id = r.string("header.frame_id")?;
    let height = r.u32("height")?;
    let width = r.u32("width")?;
    let count = r.u32("fields")? as usize;
    // Each field takes at least 13 bytes: a count past what is left is a lie, not an allocation.
    if count > message.len() / 13 {
        return Err(r.truncated("fields", count.saturating_mul(13)));
    }
    let mut fields = Vec::with_capacity(count);
    for _ in 0..count {
        fields.push(PointField {
            name: r.string("fields.name")?,
            offset: r.u32("fields.offset")?,
            datatype: r.u8("fields.datatype")?,
            count: r.u32("fields.count")?,
        });
    }
    let is_bigendian = r.u8("is_bigendian")? != 0;
    let point_step = r.u32("point_step")?;
    let row_step = r.u32("row_step")?;
    let data = r.bytes("data")?;
    let is_dense = r.u8("is_dense")? != 0;
    Ok(PointCloud2 {
        stamp: (sec, nanosec),
        frame_id,
        height,
        width,
        fields,
        is_bigendian,
        point_step,
        row_step,
        data,
        is_dense,
    })
}

/// The size in bytes of a datatype, `None` for a code the message definition does not have.
fn size_of(datatype: u8) -> Option<usize> {
    match datatype {
        INT8 | UINT8 => Some(1),
        INT16 | UINT16 => Some(2),
        INT32 | UINT32 | FLOAT32 => Some(4),
        FLOAT64 => Some(8),
        _ => None,
    }
}

/// A field the reader uses: where it is in a point and how to read it.
#[derive(Clone, Copy, Debug)]
struct Slot {
    offset: usize,
    datatype: u8,
}

impl Slot {
    /// The field's bytes in the point at `base` (in range: [`layout`] checked every point).
    fn bytes<'d>(&self, data: &'d [u8], base: usize) -> &'d [u8] {
        let size = size_of(self.datatype).unwrap_or(0);
        data.get(base + self.offset..base + self.offset + size)
            .unwrap_or(&[])
    }

    /// The value as `f64` (a float, or an integer converted); NaN if the bytes are missing.
    fn float(&self, data: &[u8], base: usize, big: bool) -> f64 {
        if self.bytes(data, base).is_empty() {
            return f64::NAN;
        }
        let bits = self.unsigned(data, base, big);
        match self.datatype {
            FLOAT32 => f64::from(f32::from_bits(bits as u32)),
            FLOAT64 => f64::from_bits(bits),
            _ => bits as f64,
        }
    }

    /// The value's bits as an unsigned integer (a packed `rgb` float is its bits).
    fn unsigned(&self, data: &[u8], base: usize, big: bool) -> u64 {
        let b = self.bytes(data, base);
        let mut v = 0u64;
        for i in 0..b.len() {
            let byte = if big { b[i] } else { b[b.len() - 1 - i] };
            v = (v << 8) | u64::from(byte);
        }
        v
    }
}

/// The field named `name`, checked to be one of `allowed` and to fit in a point.
fn slot(
    cloud: &PointCloud2,
    name: &str,
    allowed: &[u8],
    expected: &'static str,
    at: &MessageAt,
) -> Result<Option<Slot>, BagError> {
    let Some(field) = cloud.fields.iter().find(|f| f.name == name) else {
        return Ok(None);
    };
    let unsupported = || {
        let kind = BagErrorKind::UnsupportedDatatype {
            field: name.to_owned(),
            datatype: field.datatype,
            expected,
        };
        BagError::new(kind, at.loc())
    };
    let size = size_of(field.datatype).ok_or_else(unsupported)?;
    if !allowed.contains(&field.datatype) {
        return Err(unsupported());
    }
    let end = u64::from(field.offset) + size as u64;
    if end > u64::from(cloud.point_step) {
        let kind = BagErrorKind::BadLayout {
            field: name.to_owned(),
            why: format!(
                "it ends at byte {end} of a point, but `point_step` is {}",
                cloud.point_step
            ),
        };
        return Err(BagError::new(kind, at.loc()));
    }
    Ok(Some(Slot {
        offset: field.offset as usize,
        datatype: field.datatype,
    }))
}

/// The number of points, after checking that `data` holds `height` rows of `row_step` bytes
/// (the last row only as far as its last point) and that a row holds `width` points.
fn layout(cloud: &PointCloud2, at: &MessageAt) -> Result<usize, BagError> {
    let bad = |field: &str, why: String| {
        let kind = BagErrorKind::BadLayout {
            field: field.to_owned(),
            why,
        };
        BagError::new(kind, at.loc())
    };
    let (height, width) = (u64::from(cloud.height), u64::from(cloud.width));
    let points = height * width;
    if points > MAX_POINTS as u64 {
        return Err(BagError::new(
            BagErrorKind::TooManyPoints { points },
            at.loc(),
        ));
    }
    if points == 0 {
        return Ok(0);
    }
    let row = width * u64::from(cloud.point_step);
    if u64::from(cloud.row_step) < row {
        return Err(bad(
            "row_step",
            format!(
                "it is {}, less than `width` × `point_step` = {width} × {} = {row}",
                cloud.row_step, cloud.point_step
            ),
        ));
    }
    let needed = (height - 1) * u64::from(cloud.row_step) + row;
    if needed > cloud.data.len() as u64 {
        let kind = BagErrorKind::Truncated {
            field: "data".to_owned(),
            needed: usize::try_from(needed).unwrap_or(usize::MAX),
            available: cloud.data.len(),
        };
        return Err(BagError::new(kind, at.loc()));
    }
    Ok(points as usize)
}

const FLOATS: &[u8] = &[FLOAT32, FLOAT64];
const LABELS: &[u8] = &[UINT8, UINT16, UINT32];
const PACKED: &[u8] = &[FLOAT32, UINT32, INT32];

/// The points of a decoded PointCloud2 as a [`LabelledCloud`]: NaN or infinite positions are
/// dropped and counted (an organized cloud's missing depth), labels read from the label field
/// when there is one, colours from `rgb` (packed in a float, as PCL does) or `rgba` (uint32).
pub fn to_cloud(
    cloud: &PointCloud2,
    options: &ReadOptions,
    at: &MessageAt,
) -> Result<LabelledCloud, BagError> {
    let float = "FLOAT32 or FLOAT64";
    let mut xyz = [None; 3];
    for (i, name) in ["x", "y", "z"].into_iter().enumerate() {
        xyz[i] = slot(cloud, name, FLOATS, float, at)?;
    }
    let [Some(x), Some(y), Some(z)] = xyz else {
        let kind = BagErrorKind::NoXyz {
            fields: field_names(cloud),
        };
        return Err(BagError::new(kind, at.loc()));
    };
    let label_name = options.field();
    let label = slot(cloud, label_name, LABELS, "UINT8, UINT16 or UINT32", at)?;
    if label.is_none() && options.missing_label_is_error() {
        let kind = BagErrorKind::NoLabelField {
            field: label_name.to_owned(),
            fields: field_names(cloud),
        };
        return Err(BagError::new(kind, at.loc()));
    }
    let packed = "FLOAT32 (packed) or UINT32";
    let color = match slot(cloud, "rgb", PACKED, packed, at)? {
        Some(s) => Some(s),
        None => slot(cloud, "rgba", PACKED, packed, at)?,
    };
    let points = layout(cloud, at)?;
    let (width, big) = (cloud.width as usize, cloud.is_bigendian);
    let mut out = LabelledCloud {
        labelled: label.is_some(),
        image_size: (cloud.height > 1).then_some((width, cloud.height as usize)),
        colors: color.map(|_| Vec::new()),
        ..LabelledCloud::default()
    };
    for i in 0..points {
        let base = (i / width) * cloud.row_step as usize + (i % width) * cloud.point_step as usize;
        let p = Point3::new(
            x.float(cloud.data, base, big),
            y.float(cloud.data, base, big),
            z.float(cloud.data, base, big),
        );
        if !p.iter().all(|c| c.is_finite()) {
            out.skipped_non_finite += 1;
            continue;
        }
        out.points.push(p);
        out.labels
            .push(label.map_or(0, |l| l.unsigned(cloud.data, base, big) as u32));
        if let (Some(c), Some(colors)) = (color, out.colors.as_mut()) {
            let v = c.unsigned(cloud.data, base, big);
            colors.push([(v >> 16) as u8, (v >> 8) as u8, v as u8]);
        }
    }
    Ok(out)
}

fn field_names(cloud: &PointCloud2) -> String {
    let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

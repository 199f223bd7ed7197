//! The numeric types a PCD field or a PLY property can hold, decoded to `f64`.
//!
//! Every supported type up to 32 bits converts to `f64` exactly, so labels (`U4`, `uint`) keep their
//! value; 64-bit integers above 2^53 round, which only matters for values no label can take anyway.

/// A scalar type of a PCD field or a PLY property.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    /// The PCD type for `TYPE` letter `kind` and `SIZE` `size` in bytes.
    pub(crate) fn from_pcd(kind: &str, size: usize) -> Option<Self> {
        Some(match (kind, size) {
            ("I", 1) => Self::I8,
            ("I", 2) => Self::I16,
            ("I", 4) => Self::I32,
            ("I", 8) => Self::I64,
            ("U", 1) => Self::U8,
            ("U", 2) => Self::U16,
            ("U", 4) => Self::U32,
            ("U", 8) => Self::U64,
            ("F", 4) => Self::F32,
            ("F", 8) => Self::F64,
            _ => return None,
        })
    }

    /// The PLY type named `name` (both the classic names and the sized aliases).
    pub(crate) fn from_ply(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    /// The PCD `TYPE` letter and `SIZE`, as in `F4`.
    pub(crate) fn pcd_name(self) -> &'static str {
        match self {
            Self::I8 => "I1",
            Self::U8 => "U1",
            Self::I16 => "I2",
            Self::U16 => "U2",
            Self::I32 => "I4",
            Self::U32 => "U4",
            Self::I64 => "I8",
            Self::U64 => "U8",
            Self::F32 => "F4",
            Self::F64 => "F8",
        }
    }

    /// Bytes one value takes in a binary record.
    pub(crate) fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }

    /// Whether the type is a floating-point type.
    pub(crate) fn is_float(self) -> bool {
        matches!(self, Self::F32 | Self::F64)
    }

    /// A human name for messages ("unsigned 8-bit integer").
    pub(crate) fn describe(self) -> &'static str {
        match self {
            Self::I8 => "8-bit integer",
            Self::U8 => "unsigned 8-bit integer",
            Self::I16 => "16-bit integer",
            Self::U16 => "unsigned 16-bit integer",
            Self::I32 => "32-bit integer",
            Self::U32 => "unsigned 32-bit integer",
            Self::I64 => "64-bit integer",
            Self::U64 => "unsigned 64-bit integer",
            Self::F32 => "32-bit float",
            Self::F64 => "64-bit float",
        }
    }

    /// Decodes one value from the start of `bytes`; `None` if `bytes` is too short.
    #[inline]
    pub(crate) fn decode(self, bytes: &[u8], big_endian: bool) -> Option<f64> {
        macro_rules! read {
            ($t:ty) => {{
                let raw: [u8; std::mem::size_of::<$t>()] =
                    bytes.get(..std::mem::size_of::<$t>())?.try_into().ok()?;
                if big_endian {
                    <$t>::from_be_bytes(raw)
                } else {
                    <$t>::from_le_bytes(raw)
                }
            }};
        }
        Some(match self {
            Self::I8 => f64::from(read!(i8)),
            Self::U8 => f64::from(read!(u8)),
            Self::I16 => f64::from(read!(i16)),
            Self::U16 => f64::from(read!(u16)),
            Self::I32 => f64::from(read!(i32)),
            Self::U32 => f64::from(read!(u32)),
            // Rounds above 2^53; see the module doc.
            Self::I64 => read!(i64) as f64,
            Self::U64 => read!(u64) as f64,
            Self::F32 => f64::from(read!(f32)),
            Self::F64 => read!(f64),
        })
    }

    /// Parses one ascii value; `None` if `token` is not a number of this type (or out of its range).
    ///
    /// A `F4` value is rounded to `f32`, as a binary file of the same header would hold it.
    pub(crate) fn parse_ascii(self, token: &str) -> Option<f64> {
        fn int<T: std::str::FromStr>(token: &str) -> Option<T> {
            token.parse::<T>().ok()
        }
        Some(match self {
            Self::I8 => f64::from(int::<i8>(token)?),
            Self::U8 => f64::from(int::<u8>(token)?),
            Self::I16 => f64::from(int::<i16>(token)?),
            Self::U16 => f64::from(int::<u16>(token)?),
            Self::I32 => f64::from(int::<i32>(token)?),
            Self::U32 => f64::from(int::<u32>(token)?),
            Self::I64 => int::<i64>(token)? as f64,
            Self::U64 => int::<u64>(token)? as f64,
            Self::F32 => f64::from(int::<f64>(token)? as f32),
            Self::F64 => int::<f64>(token)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Scalar;

    #[test]
    fn decodes_both_byte_orders() {
        assert_eq!(Scalar::U16.decode(&[1, 2], false), Some(513.0));
        assert_eq!(Scalar::U16.decode(&[1, 2], true), Some(258.0));
        assert_eq!(Scalar::I8.decode(&[0xff], false), Some(-1.0));
        assert_eq!(Scalar::F32.decode(&1.5f32.to_be_bytes(), true), Some(1.5));
        assert_eq!(Scalar::U32.decode(&[1, 2, 3], false), None);
    }

    #[test]
    fn ascii_respects_ranges() {
        assert_eq!(Scalar::U8.parse_ascii("255"), Some(255.0));
        assert_eq!(Scalar::U8.parse_ascii("256"), None);
        assert_eq!(Scalar::U32.parse_ascii("-1"), None);
        assert_eq!(Scalar::I16.parse_ascii("1.5"), None);
        assert_eq!(Scalar::F32.parse_ascii("0.1"), Some(f64::from(0.1f32)));
        assert!(Scalar::F64.parse_ascii("nan").is_some_and(f64::is_nan));
        assert_eq!(Scalar::F64.parse_ascii("1,5"), None);
    }
}

//! How much of one input file secc reads, and the reads that keep to it: `/dev/zero` named as
//! a scene (or `include "/dev/zero"`) would otherwise be read until memory runs out.
//!
//! Each kind of input has a cap far above any real file of its kind. `SECC_MAX_INPUT_BYTES`
//! (a whole number of bytes) replaces every cap, for the rare larger file. Text is also
//! checked to be UTF-8, with the first bad byte located, and a byte-order mark is dropped.

use std::io::Read as _;
use std::path::Path;

/// A kind of input and how many bytes of it secc reads at most.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    /// What the file is ("ontology file"), for the message.
    pub kind: &'static str,
    /// The cap in bytes (unless `SECC_MAX_INPUT_BYTES` is set).
    pub bytes: u64,
}

/// `.sec` files, included ones too: the shipped ontology is 40 KB.
pub const ONTOLOGY: Limit = Limit::new("ontology file", 64 << 20);
/// Scene files (JSON): 10^5 objects with shapes are about 20 MB.
pub const SCENE: Limit = Limit::new("scene file", 256 << 20);
/// Label-name files (JSON).
pub const LABELS: Limit = Limit::new("label file", 64 << 20);
/// Point clouds (PCD, PLY): a 640 × 480 Kinect frame is 10 MB, 100 of them 1 GB.
pub const CLOUD: Limit = Limit::new("point cloud", 2 << 30);

impl Limit {
    const fn new(kind: &'static str, bytes: u64) -> Limit {
        Limit { kind, bytes }
    }

    /// The cap in force: `SECC_MAX_INPUT_BYTES` if set to a whole number, else this kind's.
    pub fn bytes(&self) -> u64 {
        std::env::var("SECC_MAX_INPUT_BYTES")
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(self.bytes)
    }

    fn too_large(&self, cap: u64) -> std::io::Error {
        std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "it is larger than {}, the most secc reads of a {} (set SECC_MAX_INPUT_BYTES to \
                 a number of bytes to raise it)",
                human(cap),
                self.kind
            ),
        )
    }
}

/// What to do about a failed read, by its kind: the help of the read errors.
pub fn hint(error: &std::io::Error) -> &'static str {
    use std::io::ErrorKind;
    match error.kind() {
        ErrorKind::NotFound => "check that the path exists",
        ErrorKind::PermissionDenied => "check the file's permissions",
        ErrorKind::IsADirectory => "give a file, not a folder",
        ErrorKind::FileTooLarge => {
            "give a smaller file, or raise the cap with SECC_MAX_INPUT_BYTES (a number of bytes)"
        }
        ErrorKind::InvalidData => {
            "check that the file is what its name says, saved as UTF-8 text if it is text"
        }
        _ => "check that the path exists and is readable",
    }
}

/// `bytes` as `64 MiB`.
fn human(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b => format!("{b} bytes"),
    }
}

/// The bytes of `path`, at most `limit`'s cap (an error past it, before reading a file whose
/// size says so, and for a stream such as `/dev/zero` once the cap is passed).
pub fn read(path: &Path, limit: Limit) -> std::io::Result<Vec<u8>> {
    read_checked(path, limit, |_| Ok(()))
}

/// [`read`], with `check` run on the first bytes (up to 4 KiB) before the rest is read: a file
/// that cannot be of its kind is refused without reading it all.
pub fn read_checked(
    path: &Path,
    limit: Limit,
    check: impl Fn(&[u8]) -> std::io::Result<()>,
) -> std::io::Result<Vec<u8>> {
    let cap = limit.bytes();
    let mut file = std::fs::File::open(path)?;
    let metadata = file.metadata()?;
    if metadata.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a folder",
        ));
    }
    if metadata.is_file() && metadata.len() > cap {
        return Err(limit.too_large(cap));
    }
    let mut bytes = Vec::with_capacity(metadata.len().min(cap) as usize);
    (&mut file).take(4096).read_to_end(&mut bytes)?;
    check(&bytes)?;
    let rest = cap.saturating_add(1).saturating_sub(bytes.len() as u64);
    file.take(rest).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(limit.too_large(cap));
    }
    Ok(bytes)
}

/// The text of `path` as [`read`] reads it: UTF-8 (the first bad byte named by line, column and
/// offset), without a leading byte-order mark.
pub fn read_text(path: &Path, limit: Limit) -> std::io::Result<String> {
    text(read(path, limit)?)
}

/// [`read_text`] for a JSON document: a file whose first character is not `{` or `[` is
/// refused before it is read whole (the parser then locates what is wrong in a real file).
pub fn read_json(path: &Path, limit: Limit) -> std::io::Result<String> {
    let bytes = read_checked(path, limit, |start| {
        let start = start.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(start);
        match start.iter().find(|b| !b.is_ascii_whitespace()) {
            None | Some(b'{' | b'[') => Ok(()),
            Some(&b) => Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("it is not JSON: its first character is 0x{b:02X}, not `{{`"),
            )),
        }
    })?;
    text(bytes)
}

/// JSON as RFC 8259 has it, for every JSON file secc reads with `jsonc-parser` (scene files,
/// label files): none of that parser's extensions (comments, trailing commas, single quotes, ...).
pub fn strict_json() -> jsonc_parser::ParseOptions {
    jsonc_parser::ParseOptions {
        allow_comments: false,
        allow_loose_object_property_names: false,
        allow_trailing_commas: false,
        allow_missing_commas: false,
        allow_single_quoted_strings: false,
        allow_hexadecimal_numbers: false,
        allow_unary_plus_numbers: false,
        allow_bare_decimal_point_numbers: false,
        allow_non_finite_numbers: false,
        allow_extended_string_escapes: false,
    }
}

/// Text that is not UTF-8: where its first bad byte is. It travels inside the
/// [`std::io::Error`] of [`read_text`] (find it with [`not_utf8`]), so a reader that only reports
/// the failure shows its message, and one that can point into the text (`secc check`) does.
#[derive(Debug, Clone)]
pub struct NotUtf8 {
    /// The first byte that starts no character.
    pub byte: u8,
    /// Its byte offset.
    pub offset: usize,
    /// Its 1-based line.
    pub line: usize,
    /// Its 1-based column, in characters.
    pub column: usize,
    /// The text with every bad sequence replaced by U+FFFD; the part before `offset` is the
    /// file's own bytes, so `offset` points at the first replacement.
    pub lossy: String,
}

impl std::fmt::Display for NotUtf8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "it is not UTF-8 text: byte 0x{:02X} at line {}, column {} (byte offset {}) starts \
             no character; save the file as UTF-8",
            self.byte, self.line, self.column, self.offset
        )
    }
}

impl std::error::Error for NotUtf8 {}

/// The [`NotUtf8`] behind an error of [`read_text`], if that is why it failed.
pub fn not_utf8(error: &std::io::Error) -> Option<&NotUtf8> {
    error.get_ref()?.downcast_ref::<NotUtf8>()
}

/// `bytes` as text (see [`read_text`]).
pub fn text(mut bytes: Vec<u8>) -> std::io::Result<String> {
    if bytes.starts_with(b"\xEF\xBB\xBF") {
        bytes.drain(..3);
    }
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let before = &bytes[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        // Valid UTF-8 up to `offset`: the column counts its characters.
        let column =
            std::str::from_utf8(&before[line_start..]).map_or(0, |s| s.chars().count()) + 1;
        let bad = NotUtf8 {
            byte: bytes[offset],
            offset,
            line,
            column,
            lossy: String::from_utf8_lossy(bytes).into_owned(),
        };
        std::io::Error::new(std::io::ErrorKind::InvalidData, bad)
    })
}

#[cfg(test)]
mod tests {
    use super::text;

    #[test]
    fn the_first_bad_byte_is_located() {
        let err = text(b"ok\nab\xFFcd".to_vec()).unwrap_err().to_string();
        assert!(
            err.contains("byte 0xFF at line 2, column 3 (byte offset 5)"),
            "{err}"
        );
        // Characters, not bytes, before it on its line.
        let err = text(b"\xC3\xA9\xC3".to_vec()).unwrap_err().to_string();
        assert!(err.contains("line 1, column 2"), "{err}");
    }

    #[test]
    fn a_byte_order_mark_is_dropped() {
        assert_eq!(text(b"\xEF\xBB\xBFaction".to_vec()).unwrap(), "action");
    }
}

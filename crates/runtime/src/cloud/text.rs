//! Line and token splitting for headers and ascii bodies, keeping line numbers and byte
//! offsets, and the places of errors in a file's text ([`Source`]).

use std::ops::Range;
use std::sync::Arc;

use secc_model::loc::Loc;

use super::{CloudError, CloudErrorKind, Location};

/// The most text an error copies to be drawn in: more (an error deep in a huge ascii body) is
/// placed by line and column alone.
const TEXT_CAP: usize = 16 << 20;

/// A file being read, to place errors in it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Source<'a> {
    /// The file as the user named it.
    pub file: &'a str,
    /// All of its bytes.
    pub bytes: &'a [u8],
}

impl Source<'_> {
    /// The bytes `span` of the file's text (header lines, ascii data), drawn in the text up to
    /// the end of their line: never in the binary data that may follow a header line.
    pub(crate) fn at(&self, span: Range<usize>) -> Loc {
        let len = self.bytes.len();
        let start = span.start.min(len);
        let end = span.end.clamp(start, len);
        let line_end = self.bytes[end..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(len, |i| end + i);
        if line_end > TEXT_CAP {
            let line_start = self.bytes[..start]
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |i| i + 1);
            let line = 1 + self.bytes[..start].iter().filter(|&&b| b == b'\n').count();
            let column = 1 + same_offsets(&self.bytes[line_start..start]).chars().count();
            return Loc::line_column(self.file, line, column);
        }
        let text: Arc<str> = Arc::from(same_offsets(&self.bytes[..line_end]));
        Loc::in_text(self.file, text, start..end)
    }

    /// The file as a whole.
    pub(crate) fn whole(&self) -> Loc {
        Loc::file(self.file)
    }

    /// A place in binary data, named by `path` (`point 3, field `label`, byte 120`).
    pub(crate) fn binary(&self, path: String) -> Loc {
        Loc::file(self.file).with_path(path)
    }

    /// `kind` at `at`.
    pub(crate) fn error(&self, kind: CloudErrorKind, at: Loc) -> CloudError {
        CloudError::new(kind, at)
    }
}

/// `bytes` as text of the same length, each byte that is not UTF-8 a `?`: offsets into the
/// bytes stay offsets into the text (a lossy `\u{FFFD}` is three bytes).
fn same_offsets(bytes: &[u8]) -> String {
    let mut text = String::with_capacity(bytes.len());
    for chunk in bytes.utf8_chunks() {
        text.push_str(chunk.valid());
        text.extend(std::iter::repeat_n('?', chunk.invalid().len()));
    }
    text
}

/// One line of a file, without its terminator (`\n` or `\r\n`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    /// 1-based line number in the whole file.
    pub number: usize,
    /// Byte offset of its start in the bytes split into lines.
    pub start: usize,
    /// The line's bytes.
    pub bytes: &'a [u8],
}

/// The lines of `bytes[pos..]`, numbered from `number + 1`.
pub(crate) struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
    number: usize,
}

impl<'a> Lines<'a> {
    /// The lines from byte `pos` on; the first one is numbered `first_number`.
    pub(crate) fn new(bytes: &'a [u8], pos: usize, first_number: usize) -> Self {
        Self {
            bytes,
            pos,
            number: first_number.saturating_sub(1),
        }
    }

    /// Byte offset just after the last line returned (where the next one starts).
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        let rest = self.bytes.get(self.pos..).filter(|rest| !rest.is_empty())?;
        let (line, consumed) = match rest.iter().position(|&b| b == b'\n') {
            Some(end) => (&rest[..end], end + 1),
            None => (rest, rest.len()),
        };
        let start = self.pos;
        self.pos += consumed;
        self.number += 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        Some(Line {
            number: self.number,
            start,
            bytes: line,
        })
    }
}

impl<'a> Line<'a> {
    /// The line as text, or an error at the first byte that is not UTF-8.
    pub(crate) fn text(&self, src: &Source) -> Result<&'a str, CloudError> {
        std::str::from_utf8(self.bytes).map_err(|e| {
            let bad = self.start + e.valid_up_to();
            let len = e.error_len().unwrap_or(1);
            src.error(CloudErrorKind::NotText, src.at(bad..bad + len))
        })
    }

    /// The whole line.
    pub(crate) fn span(&self) -> Range<usize> {
        self.start..self.start + self.bytes.len()
    }

    /// The token at `column` (1-based, as [`tokens`] gives it) of `len` bytes.
    pub(crate) fn token(&self, column: usize, len: usize) -> Range<usize> {
        let start = self.start + column.saturating_sub(1);
        start..start + len
    }

    /// Where `column` (1-based) of this line is, for a warning.
    pub(crate) fn location(&self, column: usize) -> Location {
        Location::Line {
            line: self.number,
            column,
        }
    }
}

/// The whitespace-separated tokens of `line`, each with its 1-based byte column.
pub(crate) fn tokens(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = line.as_bytes();
    let mut pos = 0;
    std::iter::from_fn(move || {
        while bytes.get(pos).is_some_and(u8::is_ascii_whitespace) {
            pos += 1;
        }
        let start = pos;
        while bytes.get(pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            pos += 1;
        }
        // Splitting at ASCII bytes always lands on char boundaries.
        (pos > start).then(|| (start + 1, line.get(start..pos).unwrap_or_default()))
    })
}

/// Whether a line holds nothing but whitespace.
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(u8::is_ascii_whitespace)
}

#[cfg(test)]
mod tests {
    use super::{Lines, Source, tokens};

    #[test]
    fn lines_keep_numbers_and_offsets() {
        let bytes = b"a\r\nbb\n\nc";
        let mut lines = Lines::new(bytes, 0, 1);
        let got: Vec<_> = lines
            .by_ref()
            .map(|l| (l.number, l.bytes.to_vec()))
            .collect();
        assert_eq!(
            got,
            vec![
                (1, b"a".to_vec()),
                (2, b"bb".to_vec()),
                (3, b"".to_vec()),
                (4, b"c".to_vec())
            ]
        );
        assert_eq!(lines.pos(), bytes.len());
        let mut from_second = Lines::new(bytes, 3, 2);
        assert_eq!(from_second.next().map(|l| l.number), Some(2));
        assert_eq!(from_second.pos(), 6);
    }

    #[test]
    fn tokens_have_columns() {
        let got: Vec<_> = tokens("  x\t12  y ").collect();
        assert_eq!(got, vec![(3, "x"), (5, "12"), (9, "y")]);
        assert_eq!(tokens("   ").count(), 0);
    }

    #[test]
    fn a_place_in_text_stops_at_the_end_of_its_line() {
        let bytes = b"VERSION 0.7\nDATA binary\n\xff\xfe\n";
        let src = Source {
            file: "t.pcd",
            bytes,
        };
        let at = src.at(17..23);
        assert_eq!(at.to_string(), "t.pcd:2:6");
        // The binary data after the line is not copied into the text drawn.
        assert_eq!(at.text.as_deref(), Some("VERSION 0.7\nDATA binary"));
        assert_eq!(at.span, Some(17..23));
        // Bytes that are not UTF-8 keep their offsets: the end is still line 4.
        assert_eq!(src.at(99..99).to_string(), "t.pcd:4:1");
        assert_eq!(
            src.at(24..25).text.as_deref(),
            Some("VERSION 0.7\nDATA binary\n??")
        );
    }
}

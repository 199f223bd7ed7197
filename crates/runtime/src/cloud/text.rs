//! Line and token splitting for headers and ascii bodies, keeping line numbers and columns.

use super::{CloudError, Location};

/// One line of a file, without its terminator (`\n` or `\r\n`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    /// 1-based line number in the whole file.
    pub number: usize,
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

    /// Number of the last line returned (0 before the first).
    pub(crate) fn number(&self) -> usize {
        self.number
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
        self.pos += consumed;
        self.number += 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        Some(Line {
            number: self.number,
            bytes: line,
        })
    }
}

impl<'a> Line<'a> {
    /// The line as text, or an error at the first byte that is not UTF-8.
    pub(crate) fn text(&self, file: &str) -> Result<&'a str, CloudError> {
        std::str::from_utf8(self.bytes).map_err(|e| CloudError::NotText {
            file: file.to_owned(),
            at: Location::Line {
                line: self.number,
                column: e.valid_up_to() + 1,
            },
        })
    }

    /// Where `column` (1-based) of this line is.
    pub(crate) fn at(&self, column: usize) -> Location {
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
    use super::{Lines, tokens};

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
}

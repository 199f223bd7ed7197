//! LZF (liblzf's format, as PCL's `binary_compressed` uses it): a bounds-checked decoder and a
//! small compressor for writing test and example files.
//!
//! The stream is a sequence of chunks, each starting with a control byte `c`:
//! - `c < 32`: a literal run, the next `c + 1` bytes are copied to the output;
//! - otherwise a back reference: length `c >> 5` (7 means "7 plus the next byte"), plus 2, copied
//!   from `((c & 0x1f) << 8) + next byte + 1` bytes back in the output (the copy may overlap
//!   itself, which repeats a short pattern).

/// Why an LZF stream could not be decoded; `offset` is the position in the compressed stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct LzfError {
    /// Offset of the chunk at fault, from the start of the compressed stream.
    pub offset: usize,
    /// What is wrong, in words for a message.
    pub reason: String,
}

/// The longest literal run one chunk holds.
const MAX_LITERAL: usize = 32;
/// The farthest back a reference reaches.
const MAX_OFFSET: usize = 1 << 13;
/// The longest back reference: 7 + 255 from the length fields, plus 2.
const MAX_REF: usize = 264;

/// The most output bytes `compressed_len` input bytes can decode to: a 3-byte back reference
/// yields at most 264 bytes. Lets callers reject a forged size before allocating it.
pub(crate) fn max_decoded_len(compressed_len: usize) -> usize {
    compressed_len.saturating_mul(MAX_REF.div_ceil(3))
}

/// Decodes `input`, which must decode to exactly `expected_len` bytes.
pub(crate) fn decompress(input: &[u8], expected_len: usize) -> Result<Vec<u8>, LzfError> {
    if expected_len > max_decoded_len(input.len()) {
        return Err(LzfError {
            offset: 0,
            reason: format!(
                "{} compressed bytes cannot hold the declared {expected_len} bytes",
                input.len()
            ),
        });
    }
    let mut out = Vec::with_capacity(expected_len);
    let mut pos = 0;
    while let Some(&ctrl) = input.get(pos) {
        let chunk = pos;
        pos += 1;
        let fail = |reason: String| {
            Err(LzfError {
                offset: chunk,
                reason,
            })
        };
        let ctrl = usize::from(ctrl);
        if ctrl < MAX_LITERAL {
            let len = ctrl + 1;
            let Some(literal) = input.get(pos..pos + len) else {
                return fail(format!(
                    "literal run of {len} bytes, but only {} bytes are left",
                    input.len() - pos
                ));
            };
            if out.len() + len > expected_len {
                return fail(format!(
                    "output would exceed the declared {expected_len} bytes"
                ));
            }
            out.extend_from_slice(literal);
            pos += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                let Some(&extra) = input.get(pos) else {
                    return fail("back reference cut off before its length byte".to_owned());
                };
                len += usize::from(extra);
                pos += 1;
            }
            len += 2;
            let Some(&low) = input.get(pos) else {
                return fail("back reference cut off before its offset byte".to_owned());
            };
            pos += 1;
            let back = ((ctrl & 0x1f) << 8) + usize::from(low) + 1;
            let Some(start) = out.len().checked_sub(back) else {
                return fail(format!(
                    "back reference {back} bytes back, but only {} bytes are decoded",
                    out.len()
                ));
            };
            if out.len() + len > expected_len {
                return fail(format!(
                    "output would exceed the declared {expected_len} bytes"
                ));
            }
            if back >= len {
                out.extend_from_within(start..start + len);
            } else {
                // Byte by byte: an overlapping copy repeats the pattern, as liblzf does.
                for i in start..start + len {
                    out.push(out[i]);
                }
            }
        }
    }
    if out.len() != expected_len {
        return Err(LzfError {
            offset: input.len(),
            reason: format!(
                "stream ends after {} of the declared {expected_len} bytes",
                out.len()
            ),
        });
    }
    Ok(out)
}

/// Compresses `input` into an LZF stream that [`decompress`] (and liblzf) decode.
pub(crate) fn compress(input: &[u8]) -> Vec<u8> {
    const HASH_BITS: u32 = 14;
    let hash = |i: usize| {
        let v = u32::from(input[i]) << 16 | u32::from(input[i + 1]) << 8 | u32::from(input[i + 2]);
        (v.wrapping_mul(2_654_435_761) >> (32 - HASH_BITS)) as usize
    };
    // Position + 1 of the last occurrence of each hashed 3-byte sequence (0: none yet).
    let mut table = vec![0usize; 1 << HASH_BITS];
    let mut out = Vec::with_capacity(input.len() + input.len() / MAX_LITERAL + 1);
    let mut literal_start = 0;
    let mut i = 0;
    while i + 2 < input.len() {
        let h = hash(i);
        let candidate = table[h];
        table[h] = i + 1;
        if let Some(r) = candidate.checked_sub(1)
            && i - r <= MAX_OFFSET
            && input[r..r + 3] == input[i..i + 3]
        {
            let max = MAX_REF.min(input.len() - i);
            let mut len = 3;
            while len < max && input[r + len] == input[i + len] {
                len += 1;
            }
            flush_literals(&mut out, &input[literal_start..i]);
            let back = i - r - 1;
            let short = len - 2;
            if short < 7 {
                out.push(((short << 5) | (back >> 8)) as u8);
            } else {
                out.push(((7 << 5) | (back >> 8)) as u8);
                out.push((short - 7) as u8);
            }
            out.push((back & 0xff) as u8);
            i += len;
            literal_start = i;
        } else {
            i += 1;
        }
    }
    flush_literals(&mut out, &input[literal_start..]);
    out
}

/// Writes `bytes` as literal runs of at most 32 bytes.
fn flush_literals(out: &mut Vec<u8>, bytes: &[u8]) {
    for run in bytes.chunks(MAX_LITERAL) {
        out.push((run.len() - 1) as u8);
        out.extend_from_slice(run);
    }
}

#[cfg(test)]
mod tests {
    use super::{compress, decompress};

    #[test]
    fn decodes_a_hand_made_stream() {
        // Literal "abc", then 6 bytes from 3 back: the overlapping copy repeats "abc".
        let stream = [0x02, b'a', b'b', b'c', 0x80, 0x02];
        assert_eq!(decompress(&stream, 9).as_deref(), Ok(&b"abcabcabc"[..]));
        // Long form: length 7 + 3 + 2 = 12 bytes of `x` from 1 back.
        let stream = [0x00, b'x', 0xe0, 3, 0x00];
        assert_eq!(decompress(&stream, 13), Ok(vec![b'x'; 13]));
    }

    #[test]
    fn rejects_bad_streams() {
        let reason = |stream: &[u8], len| decompress(stream, len).map_err(|e| e.offset);
        assert_eq!(reason(&[0x05, 1, 2], 6), Err(0), "literal past the end");
        assert_eq!(
            reason(&[0x00, 1, 0x20, 5], 4),
            Err(2),
            "reference before the start"
        );
        assert_eq!(reason(&[0x00, 1, 0xe0], 20), Err(2), "cut-off length byte");
        assert_eq!(reason(&[0x01, 1, 2], 1), Err(0), "more than declared");
        assert_eq!(reason(&[0x01, 1, 2], 3), Err(3), "less than declared");
        assert_eq!(reason(&[0x00, 1], 1_000_000), Err(0), "impossible size");
    }

    #[test]
    fn round_trips() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut noise = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 56) as u8
        };
        let samples: Vec<Vec<u8>> = vec![
            vec![],
            vec![7],
            vec![0; 10_000],
            (0..20_000).map(|_| noise()).collect(),
            (0..20_000u32).map(|i| (i / 7 % 5) as u8).collect(),
            (0..50_000u32)
                .flat_map(|i| (i as f32 * 0.01).to_le_bytes())
                .collect(),
        ];
        for sample in samples {
            let packed = compress(&sample);
            assert_eq!(decompress(&packed, sample.len()), Ok(sample.clone()));
        }
        assert!(compress(&[0; 10_000]).len() < 200, "runs compress");
    }
}

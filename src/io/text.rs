//! Helpers shared by the text readers: line splitting with 1-based numbers, UTF-8 checks that
//! name the line, whitespace tokens and number parsing, all without allocating per line.

use super::ParseError;
use std::borrow::Cow;

/// The text of `bytes` as UTF-8 bytes, for the text readers: without a UTF-8 byte-order mark,
/// and re-encoded from UTF-16 (little or big endian) when it starts with a UTF-16 byte-order
/// mark (as Windows tools write "Unicode" text). Line numbers are unchanged by the decoding.
/// Bytes without a mark are returned as they are.
pub(crate) fn decode(bytes: &[u8]) -> Result<Cow<'_, [u8]>, ParseError> {
    let big = match bytes {
        [0xEF, 0xBB, 0xBF, rest @ ..] => return Ok(Cow::Borrowed(rest)),
        [0xFF, 0xFE, ..] => false,
        [0xFE, 0xFF, ..] => true,
        _ => return Ok(Cow::Borrowed(bytes)),
    };
    let body = &bytes[2..];
    if body.len() % 2 == 1 {
        return Err(ParseError::byte(
            bytes.len() as u64 - 1,
            "UTF-16 text (it starts with a byte-order mark) ends in the middle of a character",
        ));
    }
    let units = body.chunks_exact(2).map(|c| {
        if big {
            u16::from_be_bytes([c[0], c[1]])
        } else {
            u16::from_le_bytes([c[0], c[1]])
        }
    });
    // Mostly ascii: about one UTF-8 byte per UTF-16 unit.
    let mut out = Vec::with_capacity(body.len() / 2);
    let mut buf = [0u8; 4];
    let mut unit = 0usize;
    for c in char::decode_utf16(units) {
        match c {
            Ok(c) => {
                unit += c.len_utf16();
                out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
            }
            Err(e) => {
                let line = 1 + out
                    .iter()
                    .enumerate()
                    .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && out.get(i + 1) != Some(&b'\n')))
                    .count();
                return Err(ParseError::line(
                    line,
                    format!(
                        "not valid UTF-16 text: unpaired surrogate 0x{:04X} at byte {}",
                        e.unpaired_surrogate(),
                        2 + 2 * unit
                    ),
                ));
            }
        }
    }
    Ok(Cow::Owned(out))
}

/// The lines of `bytes`, split at `\n`, `\r\n` or a lone `\r`, numbered from 1.
pub(crate) struct Lines<'a> {
    rest: &'a [u8],
    line: usize,
    done: bool,
}

impl<'a> Lines<'a> {
    /// Lines of `bytes`, the first numbered 1.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self::starting_at(bytes, 1)
    }

    /// Lines of `bytes`, the first numbered `first` (for a body that follows a header).
    pub(crate) fn starting_at(bytes: &'a [u8], first: usize) -> Self {
        Self {
            rest: bytes,
            line: first - 1,
            done: bytes.is_empty(),
        }
    }

    /// Number of the last line returned (0 before the first).
    pub(crate) fn last_line(&self) -> usize {
        self.line
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        self.line += 1;
        let (line, rest) = match self.rest.iter().position(|&b| b == b'\n' || b == b'\r') {
            Some(i) => {
                // "\r\n" (Windows), "\n" (Unix) or a lone "\r" (classic Mac OS, still
                // written by some exporters) each end one line.
                let crlf = self.rest[i] == b'\r' && self.rest.get(i + 1) == Some(&b'\n');
                (&self.rest[..i], &self.rest[i + 1 + crlf as usize..])
            }
            None => {
                self.done = true;
                (self.rest, &self.rest[self.rest.len()..])
            }
        };
        if rest.is_empty() {
            self.done = true;
        }
        self.rest = rest;
        Some((self.line, line))
    }
}

/// `bytes` as text, or an error naming `line` and the first byte that is not UTF-8.
pub(crate) fn utf8(line: usize, bytes: &[u8]) -> Result<&str, ParseError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        ParseError::line(
            line,
            format!(
                "not valid UTF-8 text (byte 0x{:02X} at column {})",
                bytes[at],
                at + 1
            ),
        )
    })
}

/// Whitespace-separated tokens of a line.
pub(crate) fn tokens(line: &str) -> std::str::SplitAsciiWhitespace<'_> {
    line.split_ascii_whitespace()
}

/// `line` without what follows the first `marker` (a comment).
pub(crate) fn strip_comment(line: &[u8], marker: u8) -> &[u8] {
    match line.iter().position(|&b| b == marker) {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Parses a finite coordinate; `what` names it in the error ("x coordinate").
pub(crate) fn coordinate(line: usize, token: Option<&str>, what: &str) -> Result<f64, ParseError> {
    let token = token.ok_or_else(|| ParseError::line(line, format!("missing {what}")))?;
    let value: f64 = token
        .parse()
        .map_err(|_| ParseError::line(line, format!("{what} '{}' is not a number", clip(token))))?;
    if !value.is_finite() {
        return Err(ParseError::line(
            line,
            format!("{what} '{}' is not finite", clip(token)),
        ));
    }
    Ok(value)
}

/// Parses a count (a non-negative integer); `what` names it in the error.
pub(crate) fn count(line: usize, token: Option<&str>, what: &str) -> Result<u64, ParseError> {
    let token = token.ok_or_else(|| ParseError::line(line, format!("missing {what}")))?;
    token.parse::<u64>().map_err(|_| {
        ParseError::line(
            line,
            format!(
                "{what} must be a non-negative integer, got '{}'",
                clip(token)
            ),
        )
    })
}

/// A token shortened for an error message, so a megabyte of garbage does not become the message.
pub(crate) fn clip(token: &str) -> String {
    const MAX: usize = 40;
    if token.len() <= MAX {
        token.to_string()
    } else {
        let mut end = MAX;
        while !token.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}...", &token[..end])
    }
}

/// A capacity to reserve for `declared` items when each takes at least `min_bytes` of the
/// `available` bytes: never more than the data can hold, so a lying header cannot make us
/// allocate.
pub(crate) fn capped(declared: u64, available: usize, min_bytes: usize) -> usize {
    let fit = (available / min_bytes.max(1)) as u64;
    declared.min(fit) as usize
}

/// Counts what a reader skipped, by keyword, for one warning: the first few keywords each with
/// their count and first line, the rest as one number (a file of a million distinct garbage
/// words keeps a few entries).
#[derive(Default)]
pub(crate) struct Skipped {
    /// Keyword (its first 40 bytes), count, first line.
    kinds: Vec<(Vec<u8>, u64, usize)>,
    /// Occurrences of keywords beyond the first [`Skipped::KINDS`].
    others: u64,
    total: u64,
}

impl Skipped {
    /// Distinct keywords named in the warning.
    const KINDS: usize = 8;

    /// Counts one skipped `word` at `line`.
    pub(crate) fn add(&mut self, word: &[u8], line: usize) {
        self.total += 1;
        let word = &word[..word.len().min(40)];
        if let Some(k) = self.kinds.iter_mut().find(|k| k.0 == word) {
            k.1 += 1;
        } else if self.kinds.len() < Self::KINDS {
            self.kinds.push((word.to_vec(), 1, line));
        } else {
            self.others += 1;
        }
    }

    /// The warning, `what` naming the skipped things ("OBJ statements this reader does not
    /// use"); `None` when nothing was skipped.
    pub(crate) fn warning(&self, what: &str) -> Option<String> {
        if self.total == 0 {
            return None;
        }
        let mut parts: Vec<String> = self
            .kinds
            .iter()
            .map(|(w, n, line)| {
                format!(
                    "'{}' x{n} (first at line {line})",
                    String::from_utf8_lossy(w)
                )
            })
            .collect();
        if self.others > 0 {
            parts.push(format!("{} more of other keywords", self.others));
        }
        Some(format!(
            "skipped {} {what}: {}",
            self.total,
            parts.join(", ")
        ))
    }
}

/// A multiply-rotate hash with murmur3's finaliser, for the readers' big tables (welding,
/// GRID ids), where SipHash took most of the time. f32 coordinates widened to f64 have 29 zero
/// low bits: the finaliser is what spreads them over the table. Not DoS-resistant, which a
/// file reader does not need.
#[derive(Default)]
pub(crate) struct FastHasher(u64);

impl std::hash::Hasher for FastHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_numbered_and_lose_carriage_returns() {
        let l: Vec<_> = Lines::new(b"a\r\nb\n\nc").collect();
        assert_eq!(
            l,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b""[..]),
                (4, &b"c"[..])
            ]
        );
        let l: Vec<_> = Lines::new(b"a\n").collect();
        assert_eq!(l, vec![(1, &b"a"[..])]);
        // A lone carriage return ends a line too (classic Mac OS), "\r\n" only one.
        let l: Vec<_> = Lines::new(b"a\rb\r\rc\r\nd").collect();
        assert_eq!(
            l,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b""[..]),
                (4, &b"c"[..]),
                (5, &b"d"[..])
            ]
        );
        assert_eq!(Lines::new(b"").count(), 0);
    }

    #[test]
    fn utf8_error_names_line_and_column() {
        let e = utf8(7, b"ab\xE9c").unwrap_err();
        assert_eq!(e.at, super::super::Location::Line(7));
        assert!(e.message.contains("0xE9 at column 3"), "{}", e.message);
    }

    #[test]
    fn coordinates_refuse_nan_and_garbage() {
        assert_eq!(coordinate(1, Some("-1.5e2"), "x").unwrap(), -150.0);
        assert!(
            coordinate(1, Some("nan"), "x")
                .unwrap_err()
                .message
                .contains("not finite")
        );
        assert!(
            coordinate(1, Some("1,5"), "x")
                .unwrap_err()
                .message
                .contains("not a number")
        );
        assert!(
            coordinate(1, None, "x")
                .unwrap_err()
                .message
                .contains("missing x")
        );
    }

    #[test]
    fn capped_never_exceeds_what_the_bytes_hold() {
        assert_eq!(capped(4_000_000_000, 100, 50), 2);
        assert_eq!(capped(3, 1000, 50), 3);
    }
}

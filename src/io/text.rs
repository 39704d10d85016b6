//! Helpers shared by the text readers: line splitting with 1-based numbers, UTF-8 checks that
//! name the line, whitespace tokens and number parsing, all without allocating per line.

use super::ParseError;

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

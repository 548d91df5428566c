//! Byte offset ↔ (line, column) conversions in the three encodings clients use.
//!
//! Lines end at LF (a CRLF's CR belongs to the line before it; a lone CR is whitespace, spec §2.1).
//! Lines and columns here are 0-based; renderers add 1 for humans.

use serde::Serialize;

/// How columns are counted.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Encoding {
    /// UTF-8 code units (bytes).
    Utf8,
    /// UTF-16 code units (the LSP default).
    Utf16,
    /// Unicode scalar values (what the CLI prints).
    Scalar,
}

/// A 0-based line and column.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug, Serialize)]
pub struct LineCol {
    pub line: u32,
    pub column: u32,
}

#[derive(Clone, Debug)]
pub struct LineIndex {
    /// Byte offset where each line starts; `line_starts[0] == 0`.
    line_starts: Vec<u32>,
    /// Lines that contain non-ASCII text, sorted; only those need scanning to convert columns.
    wide_lines: Vec<u32>,
    text_len: u32,
}

impl LineIndex {
    pub fn new(text: &str) -> LineIndex {
        // Built for every buffer version an editor sends: line ends are found with memchr, and
        // lines are scanned for non-ASCII bytes only when the text has any, several times
        // faster than one byte at a time (`cargo bench -p lf-syntax --bench parse`).
        let bytes = text.as_bytes();
        let mut line_starts = Vec::with_capacity(bytes.len() / 24 + 1);
        line_starts.push(0);
        line_starts.extend(memchr::memchr_iter(b'\n', bytes).map(|end| end as u32 + 1));
        let wide_lines = match text.is_ascii() {
            true => Vec::new(),
            false => (0..line_starts.len())
                .filter(|&line| {
                    let start = line_starts[line] as usize;
                    let end = line_starts
                        .get(line + 1)
                        .map_or(bytes.len(), |&e| e as usize);
                    !bytes[start..end].is_ascii()
                })
                .map(|line| line as u32)
                .collect(),
        };
        LineIndex {
            line_starts,
            wide_lines,
            text_len: text.len() as u32,
        }
    }

    pub fn line_count(&self) -> usize {
        self.line_starts.len()
    }

    /// Byte offset of the start of `line` (clamped to the end of the text).
    pub fn line_start(&self, line: u32) -> u32 {
        self.line_starts
            .get(line as usize)
            .copied()
            .unwrap_or(self.text_len)
    }

    /// Byte range of `line` without its line end.
    pub fn line_span(&self, line: u32, text: &str) -> crate::Span {
        let start = self.line_start(line);
        let mut end = self.line_start(line + 1);
        let bytes = text.as_bytes();
        if end > start && bytes.get(end as usize - 1) == Some(&b'\n') {
            end -= 1;
            if end > start && bytes.get(end as usize - 1) == Some(&b'\r') {
                end -= 1;
            }
        }
        crate::Span::new(start, end)
    }

    /// The line and column of a byte offset. Offsets inside a multi-byte character count as the
    /// character's start; offsets past the end clamp to the end.
    pub fn line_col(&self, text: &str, offset: u32, encoding: Encoding) -> LineCol {
        let offset = offset.min(self.text_len);
        let line = match self.line_starts.binary_search(&offset) {
            Ok(line) => line,
            Err(next) => next - 1,
        } as u32;
        let start = self.line_starts[line as usize];
        let mut end = offset;
        while !text.is_char_boundary(end as usize) {
            end -= 1;
        }
        let column = if encoding == Encoding::Utf8 || !self.is_wide(line) {
            end - start
        } else {
            let slice = &text[start as usize..end as usize];
            match encoding {
                Encoding::Utf16 => slice.encode_utf16().count() as u32,
                _ => slice.chars().count() as u32,
            }
        };
        LineCol { line, column }
    }

    /// The byte offset of a line and column. A column past the line's end clamps to it; a line
    /// past the last clamps to the end of the text.
    pub fn offset(&self, text: &str, position: LineCol, encoding: Encoding) -> u32 {
        if position.line as usize >= self.line_starts.len() {
            return self.text_len;
        }
        let line = self.line_span(position.line, text);
        if encoding == Encoding::Utf8 || !self.is_wide(position.line) {
            let mut offset = line.start.saturating_add(position.column).min(line.end);
            while !text.is_char_boundary(offset as usize) {
                offset -= 1;
            }
            return offset;
        }
        let mut units = 0;
        for (index, ch) in line.text(text).char_indices() {
            let width = match encoding {
                Encoding::Utf16 => ch.len_utf16() as u32,
                _ => 1,
            };
            // A column inside a character (half a surrogate pair) means that character.
            if units + width > position.column {
                return line.start + index as u32;
            }
            units += width;
        }
        line.end
    }

    fn is_wide(&self, line: u32) -> bool {
        self.wide_lines.binary_search(&line).is_ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "a\r\n状态 {\n  😀x\n\nend";

    #[test]
    fn ascii_positions() {
        let index = LineIndex::new(TEXT);
        assert_eq!(index.line_count(), 5);
        assert_eq!(
            index.line_col(TEXT, 0, Encoding::Scalar),
            LineCol { line: 0, column: 0 }
        );
        assert_eq!(
            index.line_col(TEXT, 3, Encoding::Scalar),
            LineCol { line: 1, column: 0 }
        );
        let end = TEXT.find("end").unwrap() as u32;
        assert_eq!(
            index.line_col(TEXT, end + 3, Encoding::Utf16),
            LineCol { line: 4, column: 3 }
        );
    }

    #[test]
    fn cjk_and_emoji_columns_in_each_encoding() {
        let index = LineIndex::new(TEXT);
        let brace = TEXT.find('{').unwrap() as u32;
        assert_eq!(
            index.line_col(TEXT, brace, Encoding::Utf8),
            LineCol { line: 1, column: 7 }
        );
        assert_eq!(
            index.line_col(TEXT, brace, Encoding::Utf16),
            LineCol { line: 1, column: 3 }
        );
        assert_eq!(
            index.line_col(TEXT, brace, Encoding::Scalar),
            LineCol { line: 1, column: 3 }
        );
        let x = TEXT.find('x').unwrap() as u32;
        assert_eq!(
            index.line_col(TEXT, x, Encoding::Utf8),
            LineCol { line: 2, column: 6 }
        );
        assert_eq!(
            index.line_col(TEXT, x, Encoding::Utf16),
            LineCol { line: 2, column: 4 }
        );
        assert_eq!(
            index.line_col(TEXT, x, Encoding::Scalar),
            LineCol { line: 2, column: 3 }
        );
    }

    #[test]
    fn offsets_round_trip_in_every_encoding() {
        let index = LineIndex::new(TEXT);
        for (offset, _) in TEXT.char_indices() {
            if TEXT[..offset].ends_with('\r') {
                continue; // between CR and LF: not a position an editor can name
            }
            for encoding in [Encoding::Utf8, Encoding::Utf16, Encoding::Scalar] {
                let position = index.line_col(TEXT, offset as u32, encoding);
                assert_eq!(
                    index.offset(TEXT, position, encoding),
                    offset as u32,
                    "{encoding:?} at {offset}"
                );
            }
        }
    }

    #[test]
    fn out_of_range_positions_clamp() {
        let index = LineIndex::new(TEXT);
        let line1 = index.line_span(1, TEXT);
        assert_eq!(
            index.offset(
                TEXT,
                LineCol {
                    line: 1,
                    column: 99
                },
                Encoding::Utf16
            ),
            line1.end
        );
        assert_eq!(
            index.offset(
                TEXT,
                LineCol {
                    line: 99,
                    column: 0
                },
                Encoding::Utf8
            ),
            TEXT.len() as u32
        );
        // The largest column a client can send: the line's end, not an overflow.
        for encoding in [Encoding::Utf8, Encoding::Utf16, Encoding::Scalar] {
            let at = LineCol {
                line: 1,
                column: u32::MAX,
            };
            assert_eq!(index.offset(TEXT, at, encoding), line1.end, "{encoding:?}");
        }
        // Inside the emoji's UTF-16 surrogate pair: the emoji's start.
        let emoji = TEXT.find('😀').unwrap() as u32;
        assert_eq!(
            index.offset(TEXT, LineCol { line: 2, column: 3 }, Encoding::Utf16),
            emoji
        );
        assert_eq!(index.line_col(TEXT, emoji + 1, Encoding::Utf8).column, 2);
    }

    /// The index as the byte-at-a-time definition gives it: every line start, and each line
    /// (its `\n` excluded) that holds a byte ≥ 0x80.
    fn by_bytes(text: &str) -> (Vec<u32>, Vec<u32>) {
        let mut starts = vec![0];
        let mut wide = Vec::new();
        let mut line_is_wide = false;
        for (offset, byte) in text.bytes().enumerate() {
            line_is_wide |= byte >= 0x80;
            if byte == b'\n' {
                if line_is_wide {
                    wide.push(starts.len() as u32 - 1);
                }
                line_is_wide = false;
                starts.push(offset as u32 + 1);
            }
        }
        if line_is_wide {
            wide.push(starts.len() as u32 - 1);
        }
        (starts, wide)
    }

    proptest::proptest! {
        #[test]
        fn lines_and_wide_lines_match_the_byte_definition(
            text in "([a-z ]{0,5}|\r|\n|\r\n|状|😀|é){0,40}"
        ) {
            let index = LineIndex::new(&text);
            let (starts, wide) = by_bytes(&text);
            proptest::prop_assert_eq!(&index.line_starts, &starts);
            proptest::prop_assert_eq!(&index.wide_lines, &wide);
        }
    }
}

//! An open document's text and the edits of incremental synchronisation.
//! LSP positions count UTF-16 code units on lines separated by `\n` (a `\r`
//! before it belongs to the line break); the text is UTF-8, so every edit
//! converts its range to byte offsets first.

/// The text of one open document.
#[derive(Debug, Clone)]
pub struct Document {
    text: String,
    /// Byte offset of the start of every line.
    line_starts: Vec<usize>,
    /// The version the client gave with the last open or change.
    pub version: i32,
    /// Counts every change the server applied, whatever the client's
    /// versions say; a check result is published only if it was computed
    /// for the current generation.
    pub generation: u64,
    /// When the text last changed, for the settling delay of checks.
    pub changed_at: std::time::Instant,
}

/// A position as LSP sends it (0-based line, UTF-16 column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    pub line: u32,
    pub character: u32,
}

impl Document {
    pub fn new(text: String, version: i32) -> Self {
        let mut doc = Document {
            text,
            line_starts: Vec::new(),
            version,
            generation: 0,
            changed_at: std::time::Instant::now(),
        };
        doc.index_lines();
        doc
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    fn index_lines(&mut self) {
        self.line_starts.clear();
        self.line_starts.push(0);
        self.line_starts
            .extend(self.text.match_indices('\n').map(|(i, _)| i + 1));
    }

    /// The byte offset of a position. As the specification asks, a column
    /// past the end of its line means the line's end, and a line past the
    /// last means the end of the text; a column inside a character that
    /// takes two UTF-16 units is rounded down to the character's start.
    pub fn offset(&self, pos: Position) -> usize {
        let Some(&start) = self.line_starts.get(pos.line as usize) else {
            return self.text.len();
        };
        let mut end = self
            .line_starts
            .get(pos.line as usize + 1)
            .map_or(self.text.len(), |&next| next - 1);
        if end > start && self.text.as_bytes()[end - 1] == b'\r' && end < self.text.len() {
            end -= 1;
        }
        let mut units = 0u32;
        for (i, ch) in self.text[start..end].char_indices() {
            let next = units + ch.len_utf16() as u32;
            if next > pos.character {
                return start + i;
            }
            units = next;
        }
        end
    }

    /// Replaces the text between two positions (the whole text without a
    /// range). A range whose end comes before its start is taken in order.
    pub fn apply(&mut self, range: Option<(Position, Position)>, new_text: &str) {
        match range {
            None => self.text = new_text.to_string(),
            Some((a, b)) => {
                let (a, b) = (self.offset(a), self.offset(b));
                let (start, end) = (a.min(b), a.max(b));
                self.text.replace_range(start..end, new_text);
            }
        }
        self.index_lines();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(line: u32, character: u32) -> Position {
        Position { line, character }
    }

    #[test]
    fn columns_count_utf16_units() {
        // `é` is one UTF-16 unit (two bytes), `😀` two units (four bytes).
        let doc = Document::new("aé😀b\nx".to_string(), 0);
        assert_eq!(doc.offset(pos(0, 0)), 0);
        assert_eq!(doc.offset(pos(0, 1)), 1);
        assert_eq!(doc.offset(pos(0, 2)), 3);
        // Inside the emoji: rounded down to its start.
        assert_eq!(doc.offset(pos(0, 3)), 3);
        assert_eq!(doc.offset(pos(0, 4)), 7);
        assert_eq!(doc.offset(pos(0, 5)), 8);
        // Past the end of the line: the line's end, before the `\n`.
        assert_eq!(doc.offset(pos(0, 50)), 8);
        assert_eq!(doc.offset(pos(1, 0)), 9);
        // Past the last line: the end of the text.
        assert_eq!(doc.offset(pos(7, 0)), 10);
    }

    #[test]
    fn a_carriage_return_belongs_to_the_line_break() {
        let doc = Document::new("ab\r\ncd".to_string(), 0);
        assert_eq!(doc.offset(pos(0, 9)), 2);
        assert_eq!(doc.offset(pos(1, 1)), 5);
    }

    #[test]
    fn edits_replace_ranges_across_lines() {
        let mut doc = Document::new("line one\nzwei é\ndrei\n".to_string(), 0);
        doc.apply(Some((pos(1, 5), pos(2, 2))), "ü-");
        assert_eq!(doc.text(), "line one\nzwei ü-ei\n");
        doc.apply(Some((pos(1, 0), pos(1, 0))), "😀");
        assert_eq!(doc.text(), "line one\n😀zwei ü-ei\n");
        // After the emoji (two units) the column of `z` is 2.
        doc.apply(Some((pos(1, 2), pos(1, 3))), "Z");
        assert_eq!(doc.text(), "line one\n😀Zwei ü-ei\n");
        doc.apply(None, "new");
        assert_eq!(doc.text(), "new");
    }
}

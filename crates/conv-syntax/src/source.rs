//! Source files and position conversion at the output edge: 0-based lines, byte
//! columns, and UTF-16 columns as the Language Server Protocol counts them.

use crate::span::{FileId, Span};
use std::path::PathBuf;

/// One loaded source file.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The name shown in messages (the path as the user gave it, or `<stdin>`).
    pub name: String,
    /// The path on disk, if the file came from disk (used to resolve relative imports).
    pub path: Option<PathBuf>,
    pub text: String,
    line_starts: Vec<usize>,
}

/// A 0-based line and a 0-based column counted in UTF-16 code units (LSP).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineCol {
    pub line: u32,
    pub character: u32,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, path: Option<PathBuf>, text: impl Into<String>) -> Self {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile {
            name: name.into(),
            path,
            text,
            line_starts,
        }
    }

    /// The 0-based line holding byte `offset`.
    pub fn line_of(&self, offset: usize) -> usize {
        match self.line_starts.binary_search(&offset) {
            Ok(line) => line,
            Err(next) => next - 1,
        }
    }

    /// Byte offset -> (0-based line, UTF-16 column). Offsets inside a multi-byte
    /// character are rounded down to its start.
    pub fn line_col_utf16(&self, offset: usize) -> LineCol {
        let offset = offset.min(self.text.len());
        let line = self.line_of(offset);
        let start = self.line_starts[line];
        let mut character = 0u32;
        for (i, ch) in self.text[start..].char_indices() {
            if start + i >= offset {
                break;
            }
            character += ch.len_utf16() as u32;
        }
        LineCol {
            line: line as u32,
            character,
        }
    }

    /// Byte offset -> (1-based line, 1-based column in characters), for humans.
    pub fn line_col_human(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_of(offset);
        let start = self.line_starts[line];
        // An offset inside a multi-byte character counts as that character.
        let mut end = offset.max(start);
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        let column = self.text[start..end].chars().count();
        (line + 1, column + 1)
    }

    /// (0-based line, UTF-16 column) -> byte offset, clamped to the line's end.
    pub fn offset_of_utf16(&self, pos: LineCol) -> usize {
        let line = (pos.line as usize).min(self.line_starts.len() - 1);
        let start = self.line_starts[line];
        let end = self
            .line_starts
            .get(line + 1)
            .map(|&e| e - 1)
            .unwrap_or(self.text.len());
        let mut units = 0u32;
        for (i, ch) in self.text[start..end].char_indices() {
            if units >= pos.character {
                return start + i;
            }
            units += ch.len_utf16() as u32;
        }
        end
    }

    /// The byte range of 0-based line `line`, without its newline.
    pub fn line_range(&self, line: usize) -> std::ops::Range<usize> {
        let line = line.min(self.line_starts.len() - 1);
        let start = self.line_starts[line];
        let end = self
            .line_starts
            .get(line + 1)
            .map_or(self.text.len(), |&next| next - 1);
        start..end
    }

    pub fn line_count(&self) -> usize {
        self.line_starts.len()
    }
}

/// All files of one compilation: the root files and everything they import.
#[derive(Debug, Default, Clone)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn new() -> Self {
        SourceMap::default()
    }

    pub fn add(&mut self, file: SourceFile) -> FileId {
        self.files.push(file);
        FileId(self.files.len() as u32 - 1)
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn text(&self, span: Span) -> &str {
        // A span that is not on character boundaries (it never should be)
        // yields no text rather than a panic.
        self.get(span.file).text.get(span.range()).unwrap_or("")
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f))
    }

    /// Finds an already loaded file by its path on disk.
    pub fn find_path(&self, path: &std::path::Path) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.path.as_deref() == Some(path))
            .map(|i| FileId(i as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_count_surrogate_pairs_and_multibyte_chars() {
        // "é" is 2 bytes and 1 UTF-16 unit; "𝜇" is 4 bytes and 2 UTF-16 units.
        let f = SourceFile::new("t", None, "ab\n// é𝜇 x\nz");
        let x = f.text.find('x').unwrap();
        assert_eq!(
            f.line_col_utf16(x),
            LineCol {
                line: 1,
                character: 3 + 1 + 2 + 1
            }
        );
        assert_eq!(f.offset_of_utf16(f.line_col_utf16(x)), x);
        assert_eq!(f.line_col_human(x), (2, 7));
        let z = f.text.find('z').unwrap();
        assert_eq!(
            f.line_col_utf16(z),
            LineCol {
                line: 2,
                character: 0
            }
        );
    }
}

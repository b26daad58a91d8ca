//! The parser's limits and the cheap pre-scan that enforces the nesting limit
//! before any text reaches pest. pest's generated parser, its Pratt parser and
//! every later walk over the syntax tree recurse, so how deep a file may nest
//! is decided here, once, by counting brackets - never by the size of the
//! operating system's stack. docs/reliability.md lists every limit.

use crate::diag::Diagnostic;
use crate::span::{FileId, Span};

/// The largest source file the parser accepts, in bytes. A scenario is a few
/// kilobytes; the largest realistic one (a 2,000-line document) is 161 KB.
pub const MAX_FILE_BYTES: usize = 2 * 1024 * 1024;

/// The deepest nesting of `(`, `[`, `{` and `/*` the parser accepts.
pub const MAX_NESTING_DEPTH: usize = 32;

/// The deepest expression tree the parser builds: every operator, bracket,
/// call or list adds one level, and a chain `a + b + c` of n terms is n - 1
/// levels deep (it is a left-leaning tree). Later stages walk expressions
/// recursively; this bound keeps every such walk shallow.
pub const MAX_EXPRESSION_DEPTH: usize = 128;

/// The most syntax errors reported for one file; the parser stops after that.
pub const MAX_SYNTAX_ERRORS: usize = 100;

pub const CODE_FILE_TOO_LARGE: &str = "conv::syntax::file_too_large";
pub const CODE_TOO_DEEP: &str = "conv::syntax::too_deep";
pub const CODE_TOO_MANY_ERRORS: &str = "conv::syntax::too_many_errors";
pub const CODE_NUMBER_TOO_LARGE: &str = "conv::syntax::number_too_large";

/// The diagnostic for a file over [`MAX_FILE_BYTES`]; `bytes`, its size
/// when known (a stream is read only up to one byte past the limit).
pub fn file_too_large(file: FileId, bytes: Option<u64>) -> Diagnostic {
    let d = Diagnostic::error(
        CODE_FILE_TOO_LARGE,
        format!("the file is larger than {MAX_FILE_BYTES} bytes, the limit"),
    )
    .with_primary(Span::new(file, 0, 0), "this file is not parsed")
    .with_help(
        "a scenario is a few kilobytes: split shared definitions into files imported with `use`",
    );
    match bytes {
        Some(bytes) => d.with_note(format!("the file has {bytes} bytes")),
        None => d,
    }
}

/// A stretch of text that nests deeper than [`MAX_NESTING_DEPTH`]: the
/// parser skips it whole and reports it once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DeepRegion {
    /// Where the skipped text starts: the line of the top-level item holding it.
    pub start: usize,
    /// The bracket that goes one level too deep.
    pub at: usize,
    /// Where parsing resumes: the first line after the region that starts a
    /// top-level item (or the end of the text).
    pub end: usize,
}

impl DeepRegion {
    pub fn diagnostic(&self, file: FileId, text: &str) -> Diagnostic {
        let width = text[self.at..].chars().next().map_or(0, char::len_utf8);
        Diagnostic::error(
            CODE_TOO_DEEP,
            format!("brackets nest more than {MAX_NESTING_DEPTH} deep"),
        )
        .with_primary(
            Span::new(file, self.at, self.at + width),
            format!("this opens level {}", MAX_NESTING_DEPTH + 1),
        )
        .with_help(
            "split the expression into `let` constants, or close the brackets and comments that were left open",
        )
    }
}

/// Finds the first place at or after `from` where `(`, `[`, `{` or `/*`
/// nest deeper than [`MAX_NESTING_DEPTH`], skipping strings and line
/// comments. Runs in one pass over the bytes; `from` must start a line or
/// a top-level item (nesting depth 0 there).
pub fn find_deep_region(text: &str, from: usize) -> Option<DeepRegion> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut comment_depth = 0usize;
    // The start of the latest line at depth 0 that may begin a top-level item.
    let mut item_start = from;
    let mut i = from;
    let mut at = None;
    while i < bytes.len() {
        let c = bytes[i];
        if comment_depth > 0 {
            if bytes[i..].starts_with(b"*/") {
                comment_depth -= 1;
                depth -= 1;
                i += 2;
            } else if bytes[i..].starts_with(b"/*") {
                comment_depth += 1;
                depth += 1;
                if depth > MAX_NESTING_DEPTH && at.is_none() {
                    at = Some(i);
                }
                i += 2;
            } else {
                i += 1;
            }
            continue;
        }
        if c == b'\n' {
            i += 1;
            if at.is_some() && depth == 0 {
                break;
            }
            if depth == 0 && i < bytes.len() && begins_item(bytes[i]) {
                item_start = i;
            }
            continue;
        }
        match c {
            b'"' => {
                // A string ends at its closing quote or, unterminated, at the line's end.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                if i < bytes.len() && bytes[i] == b'"' {
                    i += 1;
                }
                continue;
            }
            b'/' if bytes[i..].starts_with(b"//") => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if bytes[i..].starts_with(b"/*") => {
                comment_depth += 1;
                depth += 1;
                if depth > MAX_NESTING_DEPTH && at.is_none() {
                    at = Some(i);
                }
                i += 2;
                continue;
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING_DEPTH && at.is_none() {
                    at = Some(i);
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    let at = at?;
    // Resume at the next line that begins an item (the loop stopped at a
    // line start with depth 0, or at the end of the text).
    let mut end = i.min(bytes.len());
    while end < bytes.len() && !begins_item(bytes[end]) {
        end = text[end..].find('\n').map_or(bytes.len(), |n| end + n + 1);
    }
    Some(DeepRegion {
        start: item_start,
        at,
        end: end.max(at + 1).min(bytes.len()),
    })
}

/// A line starting with a letter or `_` most likely starts a top-level item
/// (non-ASCII letters start with a byte >= 0x80, which counts too).
fn begins_item(byte: u8) -> bool {
    byte.is_ascii_alphabetic() || byte == b'_' || byte >= 0x80
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shallow_text_has_no_deep_region() {
        assert_eq!(find_deep_region("let a = ((1))\n", 0), None);
        // Brackets inside strings and comments do not count.
        let text = format!("let a = \"{}\" // {}\n", "(".repeat(100), "[".repeat(100));
        assert_eq!(find_deep_region(&text, 0), None);
    }

    #[test]
    fn the_region_spans_the_item_and_resumes_at_the_next() {
        let deep = "(".repeat(40) + &")".repeat(40);
        let text = format!("let a = 1\nlet b = {deep}\n  + 1\nlet c = 2\n");
        let region = find_deep_region(&text, 0).expect("too deep");
        assert_eq!(region.start, text.find("let b").unwrap());
        assert_eq!(
            region.at,
            text.find("let b").unwrap() + 8 + MAX_NESTING_DEPTH
        );
        assert_eq!(region.end, text.find("let c").unwrap());
    }

    #[test]
    fn nested_block_comments_count() {
        let text = "/*".repeat(33) + &"*/".repeat(33);
        let region = find_deep_region(&text, 0).expect("too deep");
        assert_eq!(region.at, 64);
        assert_eq!(region.end, text.len());
    }
}

//! The source text a rendered diagnostic shows: only the lines around its
//! labels, long lines cut to a window around the label, control characters
//! made visible. Rendering a diagnostic therefore costs what it shows, never
//! the size of the file (miette's own `str` source scans from the file's start
//! for every label, and prints whole lines: one diagnostic on a line of
//! 200,000 characters printed all of them, and a column beyond 65,535 made
//! its formatter panic). Reported lines and columns stay those of the file,
//! counted in characters like an editor does.

use crate::source::SourceFile;
use crate::span::Span;
use std::ops::Range;

/// Lines longer than this many characters are cut to a window.
pub const MAX_SHOWN_LINE_CHARS: usize = 160;
/// How many characters of a cut line are shown before the label's start.
const CHARS_BEFORE_LABEL: usize = 40;
/// A label covering more lines than this is shown on its first line only.
pub const MAX_LABEL_LINES: usize = 12;
/// Labels this many lines apart or fewer share one excerpt with the lines
/// between them; farther apart, each is shown with its own context.
const MAX_LINES_BETWEEN_LABELS: usize = 10;
/// The marker that stands for the cut part of a line.
const CUT: &str = "…";

/// One line of the excerpt.
#[derive(Debug, Clone)]
struct ExcerptLine {
    /// Byte range of the shown text in the excerpt (without cut marker or newline).
    range: Range<usize>,
    /// Where the next excerpt line starts (after this one's newline).
    full_end: usize,
    /// The 0-based line in the file.
    line: usize,
    /// The byte range of the file that is shown (the line or a window of it).
    shown: Range<usize>,
    /// The character column in the file of the first shown character.
    column: usize,
    /// Whether a cut marker stands before the shown text.
    cut_before: bool,
    /// The piece (a run of consecutive file lines) the line belongs to.
    piece: usize,
}

/// The excerpt of one file for one diagnostic.
#[derive(Debug)]
pub struct Excerpt {
    name: String,
    text: String,
    lines: Vec<ExcerptLine>,
}

/// The lines and column window one label needs.
#[derive(Debug, Clone)]
struct Piece {
    first: usize,
    last: usize,
    /// Byte-column window (relative to each line's start) on long lines;
    /// `None` shows long lines from their start.
    columns: Option<Range<usize>>,
}

impl Excerpt {
    /// Builds the excerpt of `file` that shows `spans`; returns it with each
    /// span translated into the excerpt's offsets.
    pub fn new(name: &str, file: &SourceFile, spans: &[Span]) -> (Excerpt, Vec<Range<usize>>) {
        let text = &file.text;
        let mut order: Vec<usize> = (0..spans.len()).collect();
        order.sort_by_key(|&i| spans[i].start);
        // The empty "line" after a final newline is context for no label.
        let last_line = file
            .line_count()
            .saturating_sub(if text.ends_with('\n') { 2 } else { 1 });
        // One piece per label, then neighbours merged.
        let mut pieces: Vec<Piece> = Vec::new();
        let mut piece_of = vec![0usize; spans.len()];
        for &i in &order {
            let span = spans[i];
            let start = (span.start as usize).min(text.len());
            let end = (span.end as usize).clamp(start, text.len());
            let start_line = file.line_of(start);
            let end_line = file.line_of(end).min(start_line + MAX_LABEL_LINES);
            let line_start = file.line_range(start_line).start;
            let label_column = start - line_start;
            let columns = label_column
                .checked_sub(CHARS_BEFORE_LABEL)
                .map(|from| from..label_column + MAX_SHOWN_LINE_CHARS);
            let piece = Piece {
                first: start_line.saturating_sub(1),
                last: (end_line + 1).min(last_line).max(end_line),
                columns,
            };
            match pieces.last_mut() {
                Some(prev)
                    if prev.last + 1 + MAX_LINES_BETWEEN_LABELS >= piece.first
                        && windows_meet(prev, &piece) =>
                {
                    prev.last = prev.last.max(piece.last);
                    prev.columns = match (&prev.columns, &piece.columns) {
                        (Some(a), Some(b)) => Some(a.start.min(b.start)..a.end.max(b.end)),
                        _ => None,
                    };
                }
                _ => pieces.push(piece),
            }
            piece_of[i] = pieces.len() - 1;
        }
        let mut excerpt = Excerpt {
            name: shown(name),
            text: String::new(),
            lines: Vec::new(),
        };
        for (p, piece) in pieces.iter().enumerate() {
            for line in piece.first..=piece.last {
                excerpt.push_line(file, line, piece.columns.clone(), p);
            }
        }
        let ranges = spans
            .iter()
            .enumerate()
            .map(|(i, span)| {
                let start = excerpt.map(file, piece_of[i], span.start as usize);
                let end = excerpt.map(file, piece_of[i], span.end as usize).max(start);
                start..end
            })
            .collect();
        (excerpt, ranges)
    }

    fn push_line(
        &mut self,
        file: &SourceFile,
        line: usize,
        columns: Option<Range<usize>>,
        piece: usize,
    ) {
        let whole = file.line_range(line);
        let text = &file.text[whole.clone()];
        let text = text.strip_suffix('\r').unwrap_or(text);
        let long = text.chars().count() > MAX_SHOWN_LINE_CHARS;
        let (from, to) = if long {
            let window = columns.unwrap_or(0..MAX_SHOWN_LINE_CHARS);
            (
                floor_boundary(text, window.start),
                floor_boundary(text, window.end.max(window.start)),
            )
        } else {
            (0, text.len())
        };
        let start = self.text.len();
        let cut_before = from > 0;
        if cut_before {
            self.text.push_str(CUT);
        }
        push_visible(&mut self.text, &text[from..to]);
        let shown_end = self.text.len();
        if to < text.len() {
            self.text.push_str(CUT);
        }
        self.text.push('\n');
        self.lines.push(ExcerptLine {
            range: start..shown_end,
            full_end: self.text.len(),
            line,
            shown: whole.start + from..whole.start + to,
            column: text[..from].chars().count(),
            cut_before,
            piece,
        });
    }

    /// A file offset in `piece` as an excerpt offset, clamped to what is shown.
    fn map(&self, file: &SourceFile, piece: usize, offset: usize) -> usize {
        let offset = offset.min(file.text.len());
        let line = file.line_of(offset);
        let in_piece = self.lines.iter().filter(|l| l.piece == piece);
        let Some(shown) = in_piece
            .clone()
            .find(|l| l.line == line)
            .or_else(|| in_piece.clone().next_back().filter(|l| l.line < line))
        else {
            return self.lines.first().map_or(0, |l| l.range.start);
        };
        if line > shown.line || offset >= shown.shown.end {
            return shown.range.end;
        }
        if offset <= shown.shown.start {
            return shown.range.start + if shown.cut_before { CUT.len() } else { 0 };
        }
        let mut out = String::new();
        push_visible(
            &mut out,
            &file.text[shown.shown.start..floor_boundary(&file.text, offset)],
        );
        shown.range.start + if shown.cut_before { CUT.len() } else { 0 } + out.len()
    }

    /// The last excerpt line of the piece that line `i` belongs to.
    fn piece_end(&self, i: usize) -> usize {
        let piece = self.lines[i].piece;
        let mut end = i;
        while end + 1 < self.lines.len() && self.lines[end + 1].piece == piece {
            end += 1;
        }
        end
    }

    /// The excerpt line holding excerpt offset `at`.
    fn line_at(&self, at: usize) -> usize {
        self.lines
            .partition_point(|l| l.full_end <= at)
            .min(self.lines.len().saturating_sub(1))
    }
}

/// Whether two pieces can share their lines: on a long line both labels must
/// fall in one window.
fn windows_meet(a: &Piece, b: &Piece) -> bool {
    match (&a.columns, &b.columns) {
        (None, None) => true,
        (Some(x), Some(y)) => x.start < y.end && y.start < x.end,
        (None, Some(y)) => y.start < MAX_SHOWN_LINE_CHARS,
        (Some(x), None) => x.start < MAX_SHOWN_LINE_CHARS,
    }
}

/// The largest char boundary at or below `at`.
fn floor_boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// Appends `text` with control characters replaced by visible pictures, so
/// that escape sequences in a source file never reach the terminal.
fn push_visible(out: &mut String, text: &str) {
    for c in text.chars() {
        out.push(visible(c));
    }
}

/// A control character as its Unicode control picture (U+2400 block), or
/// U+FFFD for the C1 controls; tabs stay.
pub fn visible(c: char) -> char {
    match c {
        '\t' => c,
        '\0'..='\x1f' => char::from_u32(0x2400 + c as u32).unwrap_or('\u{fffd}'),
        '\x7f' => '\u{2421}',
        '\u{80}'..='\u{9f}' => '\u{fffd}',
        _ => c,
    }
}

/// Text with every control character but newlines and tabs made visible.
pub fn shown(text: &str) -> String {
    text.chars()
        .map(|c| if c == '\n' { c } else { visible(c) })
        .collect()
}

impl miette::SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        if self.lines.is_empty() {
            return Err(miette::MietteError::OutOfBounds);
        }
        let start = span.offset();
        let end = start + span.len();
        let first = self.line_at(start);
        let last = self.line_at(end.saturating_sub(1).max(start));
        let piece = self.lines[first].piece;
        // A span across two pieces has no text of its own: miette then shows
        // the pieces separately.
        if self.lines[last].piece != piece || end > self.text.len() {
            return Err(miette::MietteError::OutOfBounds);
        }
        let mut from = first;
        while from > 0 && first - from < context_lines_before && self.lines[from - 1].piece == piece
        {
            from -= 1;
        }
        let mut to = last;
        while to + 1 < self.lines.len()
            && to - last < context_lines_after
            && self.lines[to + 1].piece == piece
        {
            to += 1;
        }
        let data_start = if context_lines_before == 0 {
            start
        } else {
            self.lines[from].range.start
        };
        let data_end = self.lines[to].full_end;
        let line = &self.lines[first];
        let column = if context_lines_before == 0 {
            let prefix = if line.cut_before { CUT.len() } else { 0 };
            let shown_from = (line.range.start + prefix).min(start);
            // `get`: a span miette made up that splits a character counts no further.
            line.column
                + self
                    .text
                    .get(shown_from..start.max(shown_from))
                    .map_or(0, |s| s.chars().count())
        } else {
            0
        };
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.clone(),
            &self.text.as_bytes()[data_start..data_end],
            (data_start, data_end - data_start).into(),
            self.lines[if context_lines_before == 0 {
                first
            } else {
                from
            }]
            .line,
            column,
            // miette merges two labels' contexts when the first's line count
            // reaches the second's line: counting to the end of the piece
            // merges exactly the labels of one piece.
            self.piece_end(to) - from + 1,
        )))
    }
}

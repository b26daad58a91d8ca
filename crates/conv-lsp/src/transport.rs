//! The base protocol of LSP: messages framed by a `Content-Length` header,
//! read from a byte stream that may hold anything. The reader never trusts
//! the stream: a header block without a usable `Content-Length`, a length
//! above [`MAX_CONTENT_LENGTH`], an overlong header line or garbage between
//! messages is reported as a [`Frame::Malformed`] and the reader looks for the
//! next `Content-Length:` header, so one bad message costs that message only.

use std::io::{self, BufRead, Read, Write};

/// The largest message body the server accepts: 64 MiB. A `.conv` document
/// is refused by the loader well below this; the cap exists so that a
/// corrupt or hostile header (`Content-Length: 99999999999`) cannot make the
/// server allocate more. A body is never allocated up front: it grows as its
/// bytes arrive, so a length that lies costs only the bytes really sent.
pub const MAX_CONTENT_LENGTH: usize = 64 * 1024 * 1024;

/// How much of one header line is kept. Longer lines are garbage (real
/// headers are a few dozen bytes); only their tail is kept, which is enough
/// to find a `Content-Length:` header glued to the end of garbage.
const MAX_HEADER_LINE: usize = 4096;

const CONTENT_LENGTH: &[u8] = b"content-length:";

/// One unit read from the stream.
#[derive(Debug, PartialEq, Eq)]
pub enum Frame {
    /// A body of exactly `Content-Length` bytes (not yet decoded).
    Body(Vec<u8>),
    /// Bytes that are not a well-framed message, with the reason. The reader
    /// has already moved on; the next frame starts at the next header.
    Malformed(String),
}

/// Reads frames from a byte stream.
pub struct FrameReader<R> {
    inner: R,
    /// The last frame was malformed and no message has been read since: the
    /// garbage that follows (the rest of the bad message) is skipped without
    /// a second report.
    resynchronising: bool,
    /// A frame read together with the one returned before it.
    queued: Option<Frame>,
}

impl<R: BufRead> FrameReader<R> {
    pub fn new(inner: R) -> Self {
        FrameReader {
            inner,
            resynchronising: false,
            queued: None,
        }
    }

    /// The next frame, or `None` at the end of the stream.
    pub fn next_frame(&mut self) -> io::Result<Option<Frame>> {
        if let Some(frame) = self.queued.take() {
            return Ok(Some(frame));
        }
        loop {
            let Some(header) = self.read_header_block()? else {
                return Ok(None);
            };
            let report = |this: &mut Self, reason: String| {
                let first = !this.resynchronising;
                this.resynchronising = true;
                first.then_some(Frame::Malformed(reason))
            };
            let length = match header.content_length {
                Some(Ok(n)) if n <= MAX_CONTENT_LENGTH => n,
                Some(Ok(n)) => {
                    let reason = format!(
                        "Content-Length {n} is above the limit of {MAX_CONTENT_LENGTH} bytes; \
                         the message is skipped"
                    );
                    if let Some(frame) = report(self, reason) {
                        return Ok(Some(frame));
                    }
                    continue;
                }
                Some(Err(text)) => {
                    let reason = format!("Content-Length `{text}` is not a byte count");
                    if let Some(frame) = report(self, reason) {
                        return Ok(Some(frame));
                    }
                    continue;
                }
                None => {
                    let reason =
                        "a header block without Content-Length; the message is skipped".to_string();
                    if let Some(frame) = report(self, reason) {
                        return Ok(Some(frame));
                    }
                    continue;
                }
            };
            let mut body = Vec::new();
            let read = (&mut self.inner)
                .take(length as u64)
                .read_to_end(&mut body)?;
            if read < length {
                // The stream ended inside the body: nothing more will come.
                return Ok(Some(Frame::Malformed(format!(
                    "the input ended after {read} of {length} body bytes"
                ))));
            }
            let report_garbage = header.garbage_before && !self.resynchronising;
            self.resynchronising = false;
            if report_garbage {
                // A message glued to garbage is still a message: the
                // garbage is reported first, the message follows.
                self.queued = Some(Frame::Body(body));
                return Ok(Some(Frame::Malformed(
                    "bytes that are not a message before a Content-Length header; skipped"
                        .to_string(),
                )));
            }
            return Ok(Some(Frame::Body(body)));
        }
    }

    /// Reads lines up to an empty line. `None` at the end of the stream
    /// before any header line.
    fn read_header_block(&mut self) -> io::Result<Option<Header>> {
        let mut header = Header::default();
        let mut any = false;
        loop {
            let Some(line) = self.read_line()? else {
                return Ok(if any { Some(header) } else { None });
            };
            let line = trim_line_end(&line.bytes);
            if line.is_empty() {
                if any {
                    return Ok(Some(header));
                }
                // Blank lines between messages are tolerated.
                continue;
            }
            any = true;
            let lower = line.to_ascii_lowercase();
            if let Some(at) = find(&lower, CONTENT_LENGTH) {
                header.garbage_before |= at > 0;
                let value = String::from_utf8_lossy(&line[at + CONTENT_LENGTH.len()..])
                    .trim()
                    .to_string();
                header.content_length = Some(value.parse::<usize>().map_err(|_| value));
            } else if !is_header_line(line) {
                // Other headers (Content-Type) are ignored; a line that is
                // no header at all is reported.
                header.garbage_before = true;
            }
        }
    }

    /// One line including its `\n`, keeping only the tail of overlong lines.
    fn read_line(&mut self) -> io::Result<Option<Line>> {
        let mut bytes = Vec::new();
        let mut any = false;
        loop {
            let available = match self.inner.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if available.is_empty() {
                return Ok(any.then_some(Line { bytes }));
            }
            any = true;
            let (chunk, done) = match available.iter().position(|&b| b == b'\n') {
                Some(i) => (&available[..=i], true),
                None => (available, false),
            };
            bytes.extend_from_slice(chunk);
            let used = chunk.len();
            self.inner.consume(used);
            if bytes.len() > 2 * MAX_HEADER_LINE {
                bytes.drain(..bytes.len() - MAX_HEADER_LINE);
            }
            if done {
                return Ok(Some(Line { bytes }));
            }
        }
    }
}

struct Line {
    bytes: Vec<u8>,
}

#[derive(Default)]
struct Header {
    content_length: Option<Result<usize, String>>,
    garbage_before: bool,
}

/// `Name: value` with a name of letters, digits and `-`.
fn is_header_line(line: &[u8]) -> bool {
    match line.iter().position(|&b| b == b':') {
        Some(colon) if colon > 0 => line[..colon]
            .iter()
            .all(|b| b.is_ascii_alphanumeric() || *b == b'-'),
        _ => false,
    }
}

fn trim_line_end(line: &[u8]) -> &[u8] {
    let mut end = line.len();
    while end > 0 && matches!(line[end - 1], b'\n' | b'\r') {
        end -= 1;
    }
    &line[..end]
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// Writes one message with its header and flushes, so that the client sees
/// it at once.
pub fn write_message(out: &mut dyn Write, body: &[u8]) -> io::Result<()> {
    write!(out, "Content-Length: {}\r\n\r\n", body.len())?;
    out.write_all(body)?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Frame> {
        let mut reader = FrameReader::new(input);
        let mut out = Vec::new();
        while let Some(f) = reader.next_frame().expect("in-memory reads do not fail") {
            out.push(f);
        }
        out
    }

    fn framed(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    #[test]
    fn reads_consecutive_messages() {
        let input = format!("{}{}", framed("{\"a\":1}"), framed("{}"));
        assert_eq!(
            frames(input.as_bytes()),
            vec![
                Frame::Body(b"{\"a\":1}".to_vec()),
                Frame::Body(b"{}".to_vec())
            ]
        );
    }

    #[test]
    fn an_oversized_length_is_skipped_without_allocating_it() {
        let input = format!(
            "Content-Length: 99999999999\r\n\r\n{{}}{}",
            framed("{\"b\":2}")
        );
        let got = frames(input.as_bytes());
        assert!(matches!(&got[0], Frame::Malformed(m) if m.contains("above the limit")));
        assert_eq!(got[1], Frame::Body(b"{\"b\":2}".to_vec()));
        assert_eq!(got.len(), 2);
    }

    #[test]
    fn a_missing_length_costs_only_its_message() {
        let input = format!(
            "Content-Type: application/json\r\n\r\n{{\"jsonrpc\":\"2.0\"}}{}",
            framed("{\"c\":3}")
        );
        let got = frames(input.as_bytes());
        assert!(matches!(&got[0], Frame::Malformed(m) if m.contains("without Content-Length")));
        assert_eq!(got[1], Frame::Body(b"{\"c\":3}".to_vec()));
    }

    #[test]
    fn headers_are_case_insensitive_and_lf_only_lines_work() {
        let got = frames(b"content-length: 2\n\n{}");
        assert_eq!(got, vec![Frame::Body(b"{}".to_vec())]);
    }

    #[test]
    fn a_non_numeric_length_is_reported() {
        let input = format!("Content-Length: many\r\n\r\n{}", framed("{}"));
        let got = frames(input.as_bytes());
        assert!(matches!(&got[0], Frame::Malformed(m) if m.contains("`many`")));
        assert_eq!(got[1], Frame::Body(b"{}".to_vec()));
    }

    #[test]
    fn a_truncated_body_is_reported_at_the_end() {
        let got = frames(b"Content-Length: 10\r\n\r\n{}");
        assert!(matches!(&got[0], Frame::Malformed(m) if m.contains("2 of 10")));
    }

    #[test]
    fn overlong_garbage_lines_are_bounded_and_skipped() {
        let mut input = vec![b'x'; 100_000];
        input.extend_from_slice(framed("{}").as_bytes());
        let got = frames(&input);
        assert!(matches!(&got[0], Frame::Malformed(m) if m.contains("not a message")));
        assert_eq!(got[1], Frame::Body(b"{}".to_vec()));
        assert_eq!(got.len(), 2);
    }
}

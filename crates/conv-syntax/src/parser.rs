//! The pest parser and the AST builder. Pest errors never reach the user raw:
//! they become `conv::syntax::*` diagnostics with an "expected ..." in words.
//! The file is parsed item by item, so one syntax error costs only the item it
//! is in, and every other item still reaches the checker.

use crate::ast::*;
use crate::diag::Diagnostic;
use crate::span::{FileId, Span};
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;
use std::sync::OnceLock;

#[derive(pest_derive::Parser)]
#[grammar = "../../../grammar/conv.pest"]
struct ConvParser;

/// The result of parsing one file: always a tree (possibly partial) plus every
/// syntax error found.
#[derive(Debug, Clone)]
pub struct Parsed {
    pub file: File,
    pub diagnostics: Vec<Diagnostic>,
}

pub const CODE_UNEXPECTED: &str = "conv::syntax::unexpected";
pub const CODE_UNTERMINATED_COMMENT: &str = "conv::syntax::unterminated_comment";
pub const CODE_UNTERMINATED_STRING: &str = "conv::syntax::unterminated_string";
pub const CODE_UNCLOSED_BLOCK: &str = "conv::syntax::unclosed_block";

/// Serialises pest parses: pest's error-detail switch is one global flag,
/// read when a parse starts, so a parse must set it and start without
/// another thread switching it in between.
static PEST_DETAIL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Parses one item. Literal tokens ("`}`", "`=`") in messages need pest's
/// attempt tracking, which makes a parse about twice as slow (the language
/// server checks on every change); an item is therefore parsed without it
/// first, and only an item that fails is parsed again with it, for its
/// message. A successful parse does not depend on the tracking, and the
/// failing parse is the same parse as before, so the tree and every message
/// are unchanged.
fn parse_item(rest: &str) -> Result<pest::iterators::Pairs<'_, Rule>, pest::error::Error<Rule>> {
    let _serial = PEST_DETAIL.lock().unwrap_or_else(|e| e.into_inner());
    pest::set_error_detail(false);
    ConvParser::parse(Rule::item_only, rest).or_else(|_| {
        pest::set_error_detail(true);
        ConvParser::parse(Rule::item_only, rest)
    })
}

pub fn parse(file: FileId, text: &str) -> Parsed {
    let mut items = Vec::new();
    let mut diagnostics = Vec::new();
    let mut pos = 0;
    loop {
        pos = match skip_trivia(text, pos) {
            Ok(p) => p,
            Err(start) => {
                diagnostics.push(
                    Diagnostic::error(CODE_UNTERMINATED_COMMENT, "unterminated block comment")
                        .with_primary(Span::new(file, start, start + 2), "this comment is never closed")
                        .with_help("close it with `*/` (block comments nest, so every `/*` needs its own `*/`)"),
                );
                text.len()
            }
        };
        if pos >= text.len() {
            break;
        }
        let rest = &text[pos..];
        match parse_item(rest) {
            Ok(mut pairs) => {
                let item_only = pairs.next().expect("item_only always yields one pair");
                let pair = item_only
                    .into_inner()
                    .next()
                    .expect("item_only holds one item");
                let end = pair.as_span().end();
                let builder = Builder { file, base: pos };
                items.push(builder.item(pair));
                pos += end;
            }
            Err(err) => {
                let (diag, at) = syntax_error(file, text, pos, &err);
                diagnostics.push(diag);
                pos = resync(text, pos, at);
            }
        }
    }
    Parsed {
        file: File {
            items,
            span: Span::new(file, 0, text.len()),
        },
        diagnostics,
    }
}

/// Skips whitespace and comments; `Err(start)` for an unterminated block comment.
fn skip_trivia(text: &str, mut pos: usize) -> Result<usize, usize> {
    let bytes = text.as_bytes();
    loop {
        while pos < bytes.len() && (bytes[pos] as char).is_ascii_whitespace() {
            pos += 1;
        }
        if text[pos..].starts_with('\u{FEFF}') {
            pos += '\u{FEFF}'.len_utf8();
            continue;
        }
        if text[pos..].starts_with("//") {
            pos = text[pos..]
                .find('\n')
                .map(|i| pos + i + 1)
                .unwrap_or(text.len());
            continue;
        }
        if text[pos..].starts_with("/*") {
            let start = pos;
            let mut depth = 0usize;
            loop {
                if pos >= bytes.len() {
                    return Err(start);
                }
                if text[pos..].starts_with("/*") {
                    depth += 1;
                    pos += 2;
                } else if text[pos..].starts_with("*/") {
                    depth -= 1;
                    pos += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    pos += text[pos..].chars().next().map_or(1, char::len_utf8);
                }
            }
            continue;
        }
        return Ok(pos);
    }
}

/// After an error in the item starting at `item_start`, the next line that
/// starts at column 0 with a letter: where a top-level item most likely begins.
/// The error's own line counts when it begins such an item (`let a =` followed
/// by a line `let b = 2` fails at the second `let`, which is fine).
fn resync(text: &str, item_start: usize, error_at: usize) -> usize {
    let error_at = error_at.min(text.len());
    let line_start = text[..error_at].rfind('\n').map_or(0, |i| i + 1);
    if line_start > item_start && begins_item(&text[line_start..]) {
        return line_start;
    }
    let mut offset = error_at.max(item_start + 1).min(text.len());
    while !text.is_char_boundary(offset) {
        offset += 1;
    }
    for (i, _) in text[offset..].match_indices('\n') {
        let line_start = offset + i + 1;
        if begins_item(&text[line_start..]) {
            return line_start;
        }
    }
    text.len()
}

fn begins_item(line: &str) -> bool {
    line.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

fn describe_rule(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::use_decl
        | Rule::let_decl
        | Rule::template_decl
        | Rule::probe_decl
        | Rule::item_only => "a top-level item (`use`, `let`, `template`, `probe` or a block)",
        Rule::block => "a block",
        Rule::field => "a field (`name = value`)",
        Rule::assertion => "an expectation (`value <= limit`)",
        Rule::label => "a block label",
        Rule::from_clause => "`from TEMPLATE`",
        Rule::expr
        | Rule::quantity
        | Rule::number
        | Rule::list
        | Rule::call
        | Rule::path
        | Rule::neg => "a value",
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::pow => "an operator",
        Rule::compare => "a comparison (`<=`, `>=`, `==`, `<`, `>`)",
        Rule::tolerance => "a tolerance (`+- 1 %`)",
        Rule::qualifier => "`per loop`, `per unit` or `per metre`",
        Rule::ident => "a name",
        Rule::string => "a string",
        Rule::integer => "a whole number",
        Rule::unit => "a unit",
        Rule::EOI => "end of file",
        _ => return None,
    })
}

fn syntax_error(
    file: FileId,
    text: &str,
    base: usize,
    err: &pest::error::Error<Rule>,
) -> (Diagnostic, usize) {
    let local = match err.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let at = base + local;
    let mut expected: Vec<String> = Vec::new();
    if let pest::error::ErrorVariant::ParsingError { positives, .. } = &err.variant {
        for rule in positives {
            if let Some(words) = describe_rule(*rule) {
                if !expected.iter().any(|e| e == words) {
                    expected.push(words.to_string());
                }
            }
        }
    }
    if let Some(attempts) = err.parse_attempts() {
        for token in attempts.expected_tokens() {
            let token = token.to_string();
            let words = format!("`{token}`");
            if expected.contains(&words) {
                continue;
            }
            if ["{", "}", "=", "(", ")", "[", "]", ","].contains(&token.as_str()) {
                expected.push(words);
            }
        }
    }
    let found = found_token(text, at);
    // Unterminated strings are common enough to deserve their own message.
    let line_start = text[..at.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let line_before = &text[line_start..at.min(text.len())];
    let line_end_at = text[at.min(text.len())..]
        .find('\n')
        .map_or(text.len(), |i| at + i);
    let opens_here = text[at.min(text.len())..line_end_at].starts_with('"')
        && !text[at + 1..line_end_at].contains('"');
    if line_before.matches('"').count() % 2 == 1 || opens_here {
        let quote = if opens_here {
            at
        } else {
            line_start + line_before.rfind('"').unwrap_or(0)
        };
        let line_end = text[quote..].find('\n').map_or(text.len(), |i| quote + i);
        return (
            Diagnostic::error(CODE_UNTERMINATED_STRING, "unterminated string")
                .with_primary(
                    Span::new(file, quote, line_end),
                    "this string has no closing `\"`",
                )
                .with_help("strings end on the line they start; add the closing quote"),
            line_end,
        );
    }
    if at >= text.len() && text[base..].contains('{') {
        let open = unclosed_brace(text, base);
        let mut d = Diagnostic::error(CODE_UNCLOSED_BLOCK, "unexpected end of file inside a block")
            .with_primary(
                Span::new(file, text.len(), text.len()),
                "the file ends here",
            )
            .with_help("add the missing `}`");
        if let Some(open) = open {
            d = d.with_secondary(
                Span::new(file, open, open + 1),
                "this block is never closed",
            );
        }
        return (d, at);
    }
    let expected_text = match expected.len() {
        0 => "something else".to_string(),
        1 => expected[0].clone(),
        _ => {
            let (last, first) = expected.split_last().expect("two or more");
            format!("{} or {}", first.join(", "), last)
        }
    };
    let end = (at + found.len_bytes).min(text.len()).max(at);
    let mut d = Diagnostic::error(
        CODE_UNEXPECTED,
        format!("expected {expected_text}, found {}", found.words),
    )
    .with_primary(
        Span::new(file, at, end),
        format!("expected {expected_text}"),
    );
    if let Some(help) = syntax_hint(&found.words, &expected) {
        d = d.with_help(help);
    }
    (d, at)
}

struct Found {
    words: String,
    len_bytes: usize,
}

fn found_token(text: &str, at: usize) -> Found {
    let rest = &text[at.min(text.len())..];
    let Some(c) = rest.chars().next() else {
        return Found {
            words: "end of file".into(),
            len_bytes: 0,
        };
    };
    if c == '\n' || c == '\r' {
        return Found {
            words: "end of line".into(),
            len_bytes: 0,
        };
    }
    let len = if c.is_alphanumeric() || c == '_' {
        rest.find(|ch: char| !(ch.is_alphanumeric() || ch == '_' || ch == '.'))
            .unwrap_or(rest.len())
    } else {
        c.len_utf8()
    };
    Found {
        words: format!("`{}`", &rest[..len]),
        len_bytes: len,
    }
}

fn syntax_hint(found: &str, expected: &[String]) -> Option<String> {
    if found == "`:`" {
        return Some("fields are written `name = value`, not `name: value`".into());
    }
    if found == "`;`" || found == "`,`" {
        return Some(
            "fields need no separator: put them on separate lines or separate them with spaces"
                .into(),
        );
    }
    if expected.iter().any(|e| e.contains("a value")) && found == "end of line" {
        return Some("a value must follow `=` on the same line".into());
    }
    None
}

/// The innermost `{` before `from` that is never closed (ignoring strings and comments roughly).
fn unclosed_brace(text: &str, from: usize) -> Option<usize> {
    let mut stack = Vec::new();
    let mut in_string = false;
    let bytes = text.as_bytes();
    let mut i = from;
    while i < bytes.len() {
        let c = bytes[i];
        if in_string {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' || c == b'\n' {
                in_string = false;
            }
        } else if c == b'"' {
            in_string = true;
        } else if bytes[i..].starts_with(b"//") {
            // Byte-wise, so a comment holding non-ASCII text never splits a character.
            i = bytes[i..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |n| i + n);
            continue;
        } else if c == b'{' {
            stack.push(i);
        } else if c == b'}' {
            stack.pop();
        }
        i += 1;
    }
    stack.last().copied()
}

fn pratt() -> &'static PrattParser<Rule> {
    static PRATT: OnceLock<PrattParser<Rule>> = OnceLock::new();
    PRATT.get_or_init(|| {
        PrattParser::new()
            .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
            .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
            .op(Op::prefix(Rule::neg))
            .op(Op::infix(Rule::pow, Assoc::Right))
    })
}

/// The children of a pair without keyword tokens.
fn children<'i>(pair: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
    pair.into_inner().filter(|p| {
        !matches!(
            p.as_rule(),
            Rule::kw_use
                | Rule::kw_let
                | Rule::kw_template
                | Rule::kw_probe
                | Rule::kw_per
                | Rule::kw_from
        )
    })
}

/// Builds AST nodes from pairs of one item, shifting spans by the item's offset.
struct Builder {
    file: FileId,
    base: usize,
}

impl Builder {
    /// The pair's span without the whitespace pest's implicit skipping may
    /// have left at its end (a rule ending in a repetition keeps it).
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        let trimmed = s.as_str().trim_end().len();
        Span::new(
            self.file,
            self.base + s.start(),
            self.base + s.start() + trimmed,
        )
    }

    fn ident(&self, pair: Pair<'_, Rule>) -> Ident {
        debug_assert_eq!(pair.as_rule(), Rule::ident);
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    fn item(&self, pair: Pair<'_, Rule>) -> Item {
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::use_decl => {
                let mut inner = children(pair);
                let first = inner.next().expect("use has a source");
                let source = if first.as_rule() == Rule::string {
                    let path_span = self.span(&first);
                    UseSource::File {
                        path: unescape(children(first).next().map_or("", |p| p.as_str())),
                        path_span,
                        name: inner.next().map(|p| self.ident(p)),
                    }
                } else {
                    let mut segs = vec![self.ident(first)];
                    segs.extend(inner.map(|p| self.ident(p)));
                    UseSource::Module(segs)
                };
                Item::Use(UseDecl { source, span })
            }
            Rule::let_decl => {
                let mut inner = children(pair);
                let name = self.ident(inner.next().expect("let name"));
                let value = self.expr(inner.next().expect("let value"));
                let span = span.with_end(value.span.end);
                Item::Let(LetDecl { name, value, span })
            }
            Rule::template_decl => {
                let mut inner = children(pair);
                let name = self.ident(inner.next().expect("template name"));
                let block = self.block(inner.next().expect("template block"));
                Item::Template(TemplateDecl { name, block, span })
            }
            Rule::probe_decl => {
                let mut inner = children(pair);
                let name = self.ident(inner.next().expect("probe name"));
                let target = self.expr(inner.next().expect("probe target"));
                let span = span.with_end(target.span.end);
                Item::Probe(ProbeDecl { name, target, span })
            }
            Rule::block => Item::Block(self.block(pair)),
            other => unreachable!("grammar yields no item {other:?}"),
        }
    }

    fn block(&self, pair: Pair<'_, Rule>) -> Block {
        let span = self.span(&pair);
        let mut inner = children(pair);
        let kind = self.ident(inner.next().expect("block kind"));
        let mut labels = Vec::new();
        let mut from = None;
        let mut entries = Vec::new();
        let mut header_end = kind.span.end;
        for p in inner {
            match p.as_rule() {
                Rule::label => {
                    let lspan = self.span(&p);
                    header_end = lspan.end;
                    let l = children(p).next().expect("label content");
                    let kind = match l.as_rule() {
                        Rule::string => {
                            LabelKind::Str(unescape(children(l).next().map_or("", |s| s.as_str())))
                        }
                        Rule::integer => LabelKind::Int(l.as_str().parse().unwrap_or(u64::MAX)),
                        _ => LabelKind::Ident(l.as_str().to_string()),
                    };
                    labels.push(BlockLabel { kind, span: lspan });
                }
                Rule::from_clause => {
                    let ident = self.ident(children(p).next().expect("from name"));
                    header_end = ident.span.end;
                    from = Some(ident);
                }
                Rule::field => entries.push(Entry::Field(self.field(p))),
                Rule::block => entries.push(Entry::Block(self.block(p))),
                Rule::assertion => entries.push(Entry::Assert(self.assertion(p))),
                other => unreachable!("grammar yields no block entry {other:?}"),
            }
        }
        let header_span = Span {
            file: self.file,
            start: kind.span.start,
            end: header_end,
        };
        Block {
            kind,
            labels,
            from,
            entries,
            span,
            header_span,
        }
    }

    fn field(&self, pair: Pair<'_, Rule>) -> Field {
        let span = self.span(&pair);
        let mut inner = children(pair);
        let name = self.ident(inner.next().expect("field name"));
        let value = self.expr(inner.next().expect("field value"));
        let per = inner
            .next()
            .map(|q| self.ident(children(q).next().expect("qualifier name")));
        // End at the last token, never at a comment pest skipped after it.
        let span = span
            .to(value.span)
            .with_end(per.as_ref().map_or(value.span.end, |p| p.span.end));
        Field {
            name,
            value,
            per,
            span,
        }
    }

    fn assertion(&self, pair: Pair<'_, Rule>) -> Assertion {
        let span = self.span(&pair);
        let mut inner = children(pair);
        let lhs = self.expr(inner.next().expect("assertion lhs"));
        let cmp = inner.next().expect("assertion compare");
        let compare_span = self.span(&cmp);
        let compare = match cmp.as_str() {
            "<=" => Compare::Le,
            ">=" => Compare::Ge,
            "<" => Compare::Lt,
            ">" => Compare::Gt,
            _ => Compare::Eq,
        };
        let rhs = self.expr(inner.next().expect("assertion rhs"));
        let tolerance = inner
            .next()
            .map(|t| self.expr(children(t).next().expect("tolerance value")));
        let span = span.with_end(tolerance.as_ref().map_or(rhs.span.end, |t| t.span.end));
        Assertion {
            lhs,
            compare,
            compare_span,
            rhs,
            tolerance,
            span,
        }
    }

    fn expr(&self, pair: Pair<'_, Rule>) -> Expr {
        debug_assert_eq!(pair.as_rule(), Rule::expr);
        pratt()
            .map_primary(|p| self.primary(p))
            .map_prefix(|op, rhs| Expr {
                span: self.span(&op).to(rhs.span),
                kind: ExprKind::Neg(Box::new(rhs)),
            })
            .map_infix(|lhs, op, rhs| {
                let bin = match op.as_rule() {
                    Rule::add => BinOp::Add,
                    Rule::sub => BinOp::Sub,
                    Rule::mul => BinOp::Mul,
                    Rule::div => BinOp::Div,
                    _ => BinOp::Pow,
                };
                Expr {
                    span: lhs.span.to(rhs.span),
                    kind: ExprKind::Binary {
                        op: bin,
                        op_span: self.span(&op),
                        lhs: Box::new(lhs),
                        rhs: Box::new(rhs),
                    },
                }
            })
            .parse(pair.into_inner())
    }

    fn primary(&self, pair: Pair<'_, Rule>) -> Expr {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::expr => {
                // A parenthesised expression; widen its span to the parentheses.
                let inner = self.expr(pair);
                return Expr {
                    span: inner.span,
                    kind: ExprKind::Paren(Box::new(inner)),
                };
            }
            Rule::quantity => {
                let mut inner = children(pair);
                let number = inner.next().expect("quantity number");
                let text = number.as_str().to_string();
                let value = text.parse::<f64>().unwrap_or(f64::NAN);
                let unit = inner.next().map(|u| UnitText {
                    text: u.as_str().to_string(),
                    span: self.span(&u),
                });
                ExprKind::Number { value, text, unit }
            }
            Rule::string => {
                ExprKind::Str(unescape(children(pair).next().map_or("", |s| s.as_str())))
            }
            Rule::list => ExprKind::List(children(pair).map(|p| self.expr(p)).collect()),
            Rule::call => {
                let mut inner = children(pair);
                let func = self.ident(inner.next().expect("call name"));
                ExprKind::Call {
                    func,
                    args: inner.map(|p| self.expr(p)).collect(),
                }
            }
            Rule::path => {
                let mut inner = children(pair);
                let root = self.ident(inner.next().expect("path root"));
                let rest = inner
                    .map(|seg| match seg.as_rule() {
                        Rule::member => {
                            PathSeg::Member(self.ident(children(seg).next().expect("member")))
                        }
                        _ => PathSeg::Index(self.expr(children(seg).next().expect("index"))),
                    })
                    .collect();
                ExprKind::Path { root, rest }
            }
            other => unreachable!("grammar yields no primary {other:?}"),
        };
        Expr { kind, span }
    }
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(other) => out.push(other),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

//! Parser for unit expressions such as `N*m*s/rad` or `m/s^2`.
//!
//! Grammar (no spaces anywhere):
//!
//! ```text
//! unit     = term (("*" | "/") term)*          evaluated left to right
//! term     = (atom | "(" unit ")") ("^" exponent)?
//! exponent = "-"? digits | "(" "-"? digits ("/" digits)? ")"
//! atom     = letters and "_" | "%" | "1"
//! ```
//!
//! The literal `1` is accepted as the dimensionless unit so that every
//! [`crate::Dimension::base_symbol`] (for example `1/s`) parses back.

use crate::rational::Rational;
use crate::units::{self, Scaled, Unit, UnknownUnit};
use std::fmt;
use std::ops::Range;

/// An error in a unit expression, located inside the parsed text.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitError {
    /// What went wrong.
    pub kind: UnitErrorKind,
    /// Byte range inside the text given to [`parse_unit`].
    pub range: Range<usize>,
}

/// The two ways a unit expression can be wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitErrorKind {
    /// An atom that names no unit.
    Unknown(UnknownUnit),
    /// Malformed expression; the message says what was expected.
    Syntax(String),
}

impl fmt::Display for UnitErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitErrorKind::Unknown(u) => write!(f, "{u}"),
            UnitErrorKind::Syntax(msg) => f.write_str(msg),
        }
    }
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.kind)
    }
}

impl std::error::Error for UnitError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            UnitErrorKind::Unknown(u) => Some(u),
            UnitErrorKind::Syntax(_) => None,
        }
    }
}

/// Parentheses deeper than this are rejected so that hostile input cannot
/// exhaust the stack of the recursive parser.
const MAX_DEPTH: usize = 64;

/// Parse a whole unit expression as written after a number, e.g.
/// "N*m*s/rad", "m/s^2", "kg*m^2", "N*m/rpm", "t/h", "N*m/(rad/s)", "m^-1",
/// "s^(1/2)".
pub fn parse_unit(text: &str) -> Result<Unit, UnitError> {
    let mut p = Parser {
        text,
        pos: 0,
        depth: 0,
    };
    if text.is_empty() {
        return Err(p.syntax("empty unit", 0..0));
    }
    let scaled = p.unit()?;
    if let Some(c) = p.peek() {
        let range = p.pos..p.pos + c.len_utf8();
        let msg = match c {
            ')' => "unmatched `)`".to_string(),
            '^' => "a power cannot be raised again; use parentheses, e.g. (m^2)^3".to_string(),
            c if c.is_whitespace() => "spaces are not allowed in a unit".to_string(),
            c => format!("expected `*` or `/` before `{c}`"),
        };
        return Err(p.syntax(&msg, range));
    }
    let unit = scaled.to_unit();
    if !unit.factor.is_finite() || unit.factor == 0.0 {
        return Err(p.syntax("unit factor is out of range", 0..text.len()));
    }
    Ok(unit)
}

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    depth: usize,
}

fn is_atom_start(c: char) -> bool {
    c.is_alphabetic() || c == '_' || c == '\u{b0}'
}

/// Digits may follow letters inside an atom only so that "m2" or "kgm2" is
/// reported as one unknown name with a "write m^2" hint.
fn is_atom_continue(c: char) -> bool {
    is_atom_start(c) || c.is_ascii_digit()
}

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.text[self.pos..].chars().next()
    }

    fn bump(&mut self) {
        if let Some(c) = self.peek() {
            self.pos += c.len_utf8();
        }
    }

    fn syntax(&self, msg: &str, range: Range<usize>) -> UnitError {
        UnitError {
            kind: UnitErrorKind::Syntax(msg.to_string()),
            range,
        }
    }

    /// Error for a missing operand or exponent: points at the offending
    /// character, or at the character before the end of input.
    fn expected(&self, what: &str, after: &str) -> UnitError {
        match self.peek() {
            Some(c) if c.is_whitespace() => self.syntax(
                "spaces are not allowed in a unit",
                self.pos..self.pos + c.len_utf8(),
            ),
            Some(c) => self.syntax(
                &format!("expected {what} after `{after}`, found `{c}`"),
                self.pos..self.pos + c.len_utf8(),
            ),
            None => {
                let start = self.pos.saturating_sub(after.len());
                self.syntax(&format!("expected {what} after `{after}`"), start..self.pos)
            }
        }
    }

    fn overflow(&self, start: usize) -> UnitError {
        self.syntax("exponent too large", start..self.pos)
    }

    fn unit(&mut self) -> Result<Scaled, UnitError> {
        let start = self.pos;
        let mut acc = self.term(None)?;
        while let Some(op) = self.peek().filter(|c| *c == '*' || *c == '/') {
            self.bump();
            let rhs = self.term(Some(op))?;
            let next = if op == '*' {
                acc.checked_mul(rhs)
            } else {
                acc.checked_div(rhs)
            };
            acc = next.ok_or_else(|| self.overflow(start))?;
        }
        Ok(acc)
    }

    fn term(&mut self, after: Option<char>) -> Result<Scaled, UnitError> {
        let start = self.pos;
        let base = match self.peek() {
            Some('(') => {
                if self.depth >= MAX_DEPTH {
                    return Err(self.syntax("parentheses nested too deeply", start..start + 1));
                }
                self.bump();
                self.depth += 1;
                let inner = self.unit()?;
                self.depth -= 1;
                if self.peek() != Some(')') {
                    return Err(match self.peek() {
                        Some(c) if c.is_whitespace() => self.syntax(
                            "spaces are not allowed in a unit",
                            self.pos..self.pos + c.len_utf8(),
                        ),
                        _ => self.syntax("unclosed `(`", start..start + 1),
                    });
                }
                self.bump();
                inner
            }
            Some('%') => {
                self.bump();
                self.atom(start)?
            }
            Some(c) if is_atom_start(c) => {
                while self.peek().is_some_and(is_atom_continue) {
                    self.bump();
                }
                self.atom(start)?
            }
            Some(c) if c.is_ascii_digit() => {
                while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                    self.bump();
                }
                if &self.text[start..self.pos] != "1" {
                    return Err(self.syntax(
                        "numbers are not allowed in a unit (only 1, as in 1/s)",
                        start..self.pos,
                    ));
                }
                Scaled::ONE
            }
            _ => {
                return Err(match after {
                    Some(op) => self.expected("a unit", &op.to_string()),
                    None => match self.peek() {
                        Some(c) => self.syntax(
                            &format!("expected a unit, found `{c}`"),
                            start..start + c.len_utf8(),
                        ),
                        None => self.syntax("expected a unit", start..start),
                    },
                });
            }
        };
        if self.peek() != Some('^') {
            return Ok(base);
        }
        self.bump();
        let r = self.exponent()?;
        base.checked_powr(r).ok_or_else(|| self.overflow(start))
    }

    fn atom(&self, start: usize) -> Result<Scaled, UnitError> {
        let name = &self.text[start..self.pos];
        units::lookup_scaled(name).ok_or_else(|| UnitError {
            kind: UnitErrorKind::Unknown(units::unknown(name)),
            range: start..self.pos,
        })
    }

    fn exponent(&mut self) -> Result<Rational, UnitError> {
        if self.peek() != Some('(') {
            return self.signed_integer("^").map(Rational::integer);
        }
        let open = self.pos;
        self.bump();
        let num = self.signed_integer("(")?;
        let mut den = 1;
        if self.peek() == Some('/') {
            self.bump();
            let den_start = self.pos;
            den = self.digits("/")?;
            if den == 0 {
                return Err(self.syntax("zero denominator in exponent", den_start..self.pos));
            }
        }
        if self.peek() != Some(')') {
            return Err(match self.peek() {
                Some(c) => self.syntax(
                    &format!("expected `)` to close the exponent, found `{c}`"),
                    self.pos..self.pos + c.len_utf8(),
                ),
                None => self.syntax("unclosed `(` in exponent", open..open + 1),
            });
        }
        self.bump();
        Ok(Rational::new(num, den))
    }

    fn signed_integer(&mut self, after: &str) -> Result<i32, UnitError> {
        if self.peek() == Some('-') {
            self.bump();
            Ok(-self.digits("-")?)
        } else {
            self.digits(after)
        }
    }

    fn digits(&mut self, after: &str) -> Result<i32, UnitError> {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.bump();
        }
        if start == self.pos {
            return Err(self.expected("an exponent", after));
        }
        self.text[start..self.pos]
            .parse()
            .map_err(|_| self.overflow(start))
    }
}

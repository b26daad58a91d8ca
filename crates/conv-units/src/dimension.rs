//! Dimensions as runtime vectors of rational exponents.

use crate::rational::Rational;
use std::fmt;
use std::ops::{Div, Mul};

/// Number of base dimensions, including angle.
pub const BASE_COUNT: usize = 8;

/// SI base-unit symbols, indexed like the exponent array.
const SYMBOLS: [&str; BASE_COUNT] = ["m", "kg", "s", "A", "K", "mol", "cd", "rad"];

/// Order in which base dimensions are printed (indices into the exponent
/// array). Mass comes first so that familiar symbols such as `kg*m^2/s^2`
/// come out in the order engineers write them.
const SYMBOL_ORDER: [usize; BASE_COUNT] = [1, 0, 2, 3, 4, 5, 6, 7];

const Z: Rational = Rational::ZERO;

/// Exponents over base dimensions: length, mass, time, electric current,
/// temperature, amount, luminous intensity, and ANGLE (kept distinct on
/// purpose: rpm vs Hz confusion is caught).
///
/// The exponent array is indexed in that order: 0 length, 1 mass, 2 time,
/// 3 current, 4 temperature, 5 amount, 6 luminous intensity, 7 angle.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Dimension {
    exps: [Rational; BASE_COUNT],
}

/// Builds a dimension with exponent one on base `i`, so the public
/// constants stay in sync with the index order.
const fn base(i: usize) -> Dimension {
    let mut exps = [Z; BASE_COUNT];
    exps[i] = Rational::ONE;
    Dimension { exps }
}

impl Dimension {
    /// Dimensionless.
    pub const NONE: Dimension = Dimension {
        exps: [Z; BASE_COUNT],
    };
    /// Length (m).
    pub const LENGTH: Dimension = base(0);
    /// Mass (kg).
    pub const MASS: Dimension = base(1);
    /// Time (s).
    pub const TIME: Dimension = base(2);
    /// Electric current (A).
    pub const CURRENT: Dimension = base(3);
    /// Thermodynamic temperature (K).
    pub const TEMPERATURE: Dimension = base(4);
    /// Amount of substance (mol).
    pub const AMOUNT: Dimension = base(5);
    /// Luminous intensity (cd).
    pub const LUMINOSITY: Dimension = base(6);
    /// Plane angle (rad), a base dimension here so that angular and cyclic
    /// rates cannot be mixed up silently.
    pub const ANGLE: Dimension = base(7);

    /// Builds a dimension from integer exponents in the documented index
    /// order; convenient for tables.
    pub const fn from_integers(e: [i32; BASE_COUNT]) -> Dimension {
        let mut exps = [Z; BASE_COUNT];
        let mut i = 0;
        while i < BASE_COUNT {
            exps[i] = Rational::integer(e[i]);
            i += 1;
        }
        Dimension { exps }
    }

    /// Builds a dimension from rational exponents in the documented index
    /// order.
    pub const fn from_exponents(exps: [Rational; BASE_COUNT]) -> Dimension {
        Dimension { exps }
    }

    /// The exponents in the documented index order.
    pub const fn exponents(self) -> [Rational; BASE_COUNT] {
        self.exps
    }

    /// Product of dimensions.
    ///
    /// # Panics
    /// Panics if an exponent overflows `i32`; see [`Dimension::checked_mul`].
    #[allow(clippy::should_implement_trait)]
    pub fn mul(self, o: Dimension) -> Dimension {
        self.checked_mul(o).expect("dimension exponent overflow")
    }

    /// Quotient of dimensions.
    ///
    /// # Panics
    /// Panics if an exponent overflows `i32`; see [`Dimension::checked_div`].
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, o: Dimension) -> Dimension {
        self.checked_div(o).expect("dimension exponent overflow")
    }

    /// Integer power.
    ///
    /// # Panics
    /// Panics if an exponent overflows `i32`.
    pub fn powi(self, n: i32) -> Dimension {
        self.powr(Rational::integer(n))
    }

    /// Rational power.
    ///
    /// # Panics
    /// Panics if an exponent overflows `i32`; see [`Dimension::checked_powr`].
    pub fn powr(self, r: Rational) -> Dimension {
        self.checked_powr(r).expect("dimension exponent overflow")
    }

    /// Square root (halves every exponent).
    pub fn sqrt(self) -> Dimension {
        self.powr(Rational::new(1, 2))
    }

    /// Product that reports exponent overflow instead of panicking.
    pub fn checked_mul(self, o: Dimension) -> Option<Dimension> {
        self.zip(o, Rational::checked_add)
    }

    /// Quotient that reports exponent overflow instead of panicking.
    pub fn checked_div(self, o: Dimension) -> Option<Dimension> {
        self.zip(o, Rational::checked_sub)
    }

    /// Rational power that reports exponent overflow instead of panicking.
    pub fn checked_powr(self, r: Rational) -> Option<Dimension> {
        let mut exps = self.exps;
        for e in &mut exps {
            *e = e.checked_mul(r)?;
        }
        Some(Dimension { exps })
    }

    fn zip(
        self,
        o: Dimension,
        f: impl Fn(Rational, Rational) -> Option<Rational>,
    ) -> Option<Dimension> {
        let mut exps = self.exps;
        for (e, b) in exps.iter_mut().zip(o.exps) {
            *e = f(*e, b)?;
        }
        Some(Dimension { exps })
    }

    /// True if every exponent is zero (angle included, so `rad` is not
    /// dimensionless).
    pub fn is_dimensionless(self) -> bool {
        self.exps.iter().all(|e| e.is_zero())
    }

    /// The exponent of angle.
    pub fn angle_exponent(self) -> Rational {
        self.exps[7]
    }

    /// Same dimension apart from the angle exponent (used to give an "angle
    /// missing" hint).
    pub fn eq_ignoring_angle(self, o: Dimension) -> bool {
        self.exps[..7] == o.exps[..7]
    }

    /// Symbol in SI base units, e.g. "kg*m^2/s^2", "m/s", "rad/s", "1" for
    /// dimensionless, "1/s". Deterministic order.
    ///
    /// Several denominator factors are grouped in parentheses
    /// (`kg/(m*s^2)`), so the result parses back with
    /// [`crate::parse_unit`] to the same dimension.
    pub fn base_symbol(self) -> String {
        let mut numer = Vec::new();
        let mut denom = Vec::new();
        for &i in &SYMBOL_ORDER {
            let e = self.exps[i];
            if e.is_zero() {
                continue;
            }
            let positive = e.num() > 0;
            // In i64: the magnitude of `i32::MIN` does not fit an i32.
            let mag = i64::from(e.num()).abs();
            let text = if mag == 1 && e.is_integer() {
                SYMBOLS[i].to_string()
            } else if e.is_integer() {
                format!("{}^{}", SYMBOLS[i], mag)
            } else {
                format!("{}^({}/{})", SYMBOLS[i], mag, e.den())
            };
            if positive {
                numer.push(text);
            } else {
                denom.push(text);
            }
        }
        let mut out = if numer.is_empty() {
            "1".to_string()
        } else {
            numer.join("*")
        };
        match denom.len() {
            0 => {}
            1 => {
                out.push('/');
                out.push_str(&denom[0]);
            }
            _ => {
                out.push_str("/(");
                out.push_str(&denom.join("*"));
                out.push(')');
            }
        }
        out
    }
}

impl Default for Dimension {
    fn default() -> Self {
        Dimension::NONE
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.base_symbol())
    }
}

impl Mul for Dimension {
    type Output = Dimension;
    fn mul(self, o: Dimension) -> Dimension {
        Dimension::mul(self, o)
    }
}

impl Div for Dimension {
    type Output = Dimension;
    fn div(self, o: Dimension) -> Dimension {
        Dimension::div(self, o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_symbols() {
        let d = Dimension::MASS * Dimension::LENGTH.powi(2) / Dimension::TIME.powi(2);
        assert_eq!(d.base_symbol(), "kg*m^2/s^2");
        assert_eq!((Dimension::LENGTH / Dimension::TIME).to_string(), "m/s");
        assert_eq!((Dimension::ANGLE / Dimension::TIME).to_string(), "rad/s");
        assert_eq!(Dimension::NONE.to_string(), "1");
        assert_eq!(Dimension::TIME.powi(-1).to_string(), "1/s");
        assert_eq!(Dimension::TIME.sqrt().to_string(), "s^(1/2)");
        assert_eq!(
            Dimension::TIME.powr(Rational::new(-3, 2)).to_string(),
            "1/s^(3/2)"
        );
        let p = Dimension::MASS / Dimension::LENGTH / Dimension::TIME.powi(2);
        assert_eq!(p.to_string(), "kg/(m*s^2)");
    }

    #[test]
    fn algebra() {
        let v = Dimension::LENGTH / Dimension::TIME;
        assert_eq!(v * Dimension::TIME, Dimension::LENGTH);
        assert_eq!(v.powi(0), Dimension::NONE);
        assert_eq!(Dimension::LENGTH.powi(2).sqrt(), Dimension::LENGTH);
        assert!(Dimension::NONE.is_dimensionless());
        assert!(!Dimension::ANGLE.is_dimensionless());
        assert_eq!(
            (Dimension::ANGLE / Dimension::TIME).angle_exponent(),
            Rational::ONE
        );
        assert_eq!(
            Dimension::LENGTH
                .checked_powr(Rational::integer(i32::MAX))
                .and_then(|d| d.checked_mul(Dimension::LENGTH)),
            None
        );
    }
}

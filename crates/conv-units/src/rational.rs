//! Exact rational exponents for dimensions.

use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Reduced rational exponent.
///
/// The fraction is always stored in lowest terms with a positive
/// denominator, so derived equality and hashing agree with numeric equality.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i32,
    den: i32,
}

/// Greatest common divisor on `i64`, used so that intermediate products of
/// two `i32` fractions cannot overflow before reduction.
const fn gcd(mut a: i64, mut b: i64) -> i64 {
    if a < 0 {
        a = -a;
    }
    if b < 0 {
        b = -b;
    }
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

impl Rational {
    /// Zero, the exponent of every base dimension of a dimensionless value.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// Builds `num / den` in lowest terms.
    ///
    /// # Panics
    /// Panics if `den` is zero or if the reduced value does not fit in `i32`
    /// (only possible for `i32::MIN` operands).
    pub const fn new(num: i32, den: i32) -> Rational {
        match Self::from_i64(num as i64, den as i64) {
            Some(r) => r,
            None => panic!("invalid rational: zero denominator or overflow"),
        }
    }

    /// Builds the integer `n`.
    pub const fn integer(n: i32) -> Rational {
        Rational { num: n, den: 1 }
    }

    /// Reduces an `i64` fraction and narrows it to `i32`, returning `None`
    /// on a zero denominator or overflow so callers can report it instead of
    /// panicking.
    const fn from_i64(num: i64, den: i64) -> Option<Rational> {
        if den == 0 {
            return None;
        }
        let g = gcd(num, den);
        let (mut n, mut d) = if g == 0 { (0, 1) } else { (num / g, den / g) };
        if d < 0 {
            n = -n;
            d = -d;
        }
        if n == 0 {
            d = 1;
        }
        if n < i32::MIN as i64 || n > i32::MAX as i64 || d > i32::MAX as i64 {
            return None;
        }
        Some(Rational {
            num: n as i32,
            den: d as i32,
        })
    }

    /// Numerator of the reduced fraction (carries the sign).
    pub const fn num(self) -> i32 {
        self.num
    }

    /// Denominator of the reduced fraction (always positive).
    pub const fn den(self) -> i32 {
        self.den
    }

    /// True for the zero exponent.
    pub const fn is_zero(self) -> bool {
        self.num == 0
    }

    /// True when the value is a whole number.
    pub const fn is_integer(self) -> bool {
        self.den == 1
    }

    /// The value as a float, for computing unit factors.
    pub fn to_f64(self) -> f64 {
        f64::from(self.num) / f64::from(self.den)
    }

    /// Addition that reports overflow instead of panicking.
    pub fn checked_add(self, o: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.wide(o);
        Self::from_i64(a * d + c * b, b * d)
    }

    /// Subtraction that reports overflow instead of panicking.
    pub fn checked_sub(self, o: Rational) -> Option<Rational> {
        self.checked_add(o.checked_neg()?)
    }

    /// Multiplication that reports overflow instead of panicking.
    pub fn checked_mul(self, o: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.wide(o);
        Self::from_i64(a * c, b * d)
    }

    /// Division that reports overflow or division by zero instead of
    /// panicking.
    pub fn checked_div(self, o: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.wide(o);
        Self::from_i64(a * d, b * c)
    }

    /// Negation that reports overflow (only for `i32::MIN`).
    pub fn checked_neg(self) -> Option<Rational> {
        Self::from_i64(-i64::from(self.num), i64::from(self.den))
    }

    fn wide(self, o: Rational) -> (i64, i64, i64, i64) {
        (
            i64::from(self.num),
            i64::from(self.den),
            i64::from(o.num),
            i64::from(o.den),
        )
    }
}

impl Default for Rational {
    fn default() -> Self {
        Rational::ZERO
    }
}

impl From<i32> for Rational {
    fn from(n: i32) -> Self {
        Rational::integer(n)
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

// The operator impls panic on overflow because exponents written by people
// are tiny; code handling untrusted input uses the `checked_*` methods.

impl Add for Rational {
    type Output = Rational;
    fn add(self, o: Rational) -> Rational {
        self.checked_add(o).expect("rational exponent overflow")
    }
}

impl Sub for Rational {
    type Output = Rational;
    fn sub(self, o: Rational) -> Rational {
        self.checked_sub(o).expect("rational exponent overflow")
    }
}

impl Mul for Rational {
    type Output = Rational;
    fn mul(self, o: Rational) -> Rational {
        self.checked_mul(o).expect("rational exponent overflow")
    }
}

impl Div for Rational {
    type Output = Rational;
    fn div(self, o: Rational) -> Rational {
        self.checked_div(o)
            .expect("rational division by zero or overflow")
    }
}

impl Neg for Rational {
    type Output = Rational;
    fn neg(self) -> Rational {
        self.checked_neg().expect("rational exponent overflow")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduces_and_normalises_sign() {
        assert_eq!(Rational::new(2, 4), Rational::new(1, 2));
        assert_eq!(Rational::new(3, -6).num(), -1);
        assert_eq!(Rational::new(3, -6).den(), 2);
        assert_eq!(Rational::new(0, -5), Rational::ZERO);
        assert!(Rational::new(0, 7).is_zero());
    }

    #[test]
    fn display() {
        assert_eq!(Rational::integer(2).to_string(), "2");
        assert_eq!(Rational::integer(-1).to_string(), "-1");
        assert_eq!(Rational::new(1, 2).to_string(), "1/2");
        assert_eq!(Rational::new(-2, 6).to_string(), "-1/3");
    }

    #[test]
    fn arithmetic() {
        let half = Rational::new(1, 2);
        let third = Rational::new(1, 3);
        assert_eq!(half + third, Rational::new(5, 6));
        assert_eq!(half - third, Rational::new(1, 6));
        assert_eq!(half * third, Rational::new(1, 6));
        assert_eq!(half / third, Rational::new(3, 2));
        assert_eq!(-half, Rational::new(-1, 2));
        assert_eq!(half + half, Rational::ONE);
    }

    #[test]
    fn checked_overflow_is_reported() {
        let big = Rational::integer(i32::MAX);
        assert_eq!(big.checked_add(Rational::ONE), None);
        assert_eq!(big.checked_mul(Rational::integer(2)), None);
        assert_eq!(Rational::ONE.checked_div(Rational::ZERO), None);
        assert_eq!(Rational::integer(i32::MIN).checked_neg(), None);
    }

    #[test]
    #[should_panic]
    fn zero_denominator_panics() {
        let _ = Rational::new(1, 0);
    }
}

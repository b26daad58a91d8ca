//! Significant-digit formatting.

use conv_units::sig;
use proptest::prelude::*;

#[test]
fn documented_cases() {
    assert_eq!(sig(84033.4, 5), "84033");
    assert_eq!(sig(0.180012, 3), "0.180");
    assert_eq!(sig(4.3199999, 4), "4.320");
    assert_eq!(sig(130086.0, 3), "130000");
    assert_eq!(sig(1.5e-6, 3), "1.50e-6");
}

#[test]
fn zero_sign_and_specials() {
    assert_eq!(sig(-0.0, 3), "0");
    assert_eq!(sig(0.0, 3), "0");
    assert_eq!(sig(-2.5, 2), "-2.5");
    assert_eq!(sig(-1.5e-6, 2), "-1.5e-6");
    assert_eq!(sig(f64::NAN, 3), "NaN");
    assert_eq!(sig(f64::INFINITY, 3), "inf");
    assert_eq!(sig(f64::NEG_INFINITY, 3), "-inf");
}

#[test]
fn exponent_boundaries() {
    assert_eq!(sig(1e-4, 3), "0.000100");
    assert_eq!(sig(9.99e-5, 3), "9.99e-5");
    assert_eq!(sig(9999999.0, 7), "9999999");
    assert_eq!(sig(1e7, 3), "1.00e7");
    assert_eq!(sig(1.23e8, 3), "1.23e8");
    // Rounding can carry into the next decade, which then needs an exponent.
    assert_eq!(sig(9999999.6, 3), "1.00e7");
    assert_eq!(sig(0.99996, 4), "1.000");
    assert_eq!(sig(2.5e-300, 2), "2.5e-300");
}

#[test]
fn digits_zero_means_one() {
    assert_eq!(sig(123.0, 0), "100");
    assert_eq!(sig(3.7, 1), "4");
    assert_eq!(sig(2e9, 1), "2e9");
}

proptest! {
    #[test]
    fn seventeen_digits_round_trip(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL) {
        let text = sig(x, 17);
        let back: f64 = text.parse().unwrap();
        let rel = ((back - x) / x).abs();
        prop_assert!(rel <= 1e-15, "{} -> {} -> {}", x, text, back);
    }

    #[test]
    fn digit_count_is_respected(x in -1e12f64..1e12, digits in 1usize..12) {
        prop_assume!(x != 0.0);
        let text = sig(x, digits);
        let mantissa = text.split('e').next().unwrap();
        let significant: String = mantissa
            .chars()
            .filter(char::is_ascii_digit)
            .skip_while(|c| *c == '0')
            .collect();
        // Trailing zeros of large integers are padding beyond the digits.
        prop_assert!(significant.len() >= digits, "{} {} {}", x, digits, text);
        if text.contains('.') || text.contains('e') {
            prop_assert_eq!(significant.len(), digits, "{} {} {}", x, digits, text);
        }
    }
}

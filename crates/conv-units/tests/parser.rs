//! Parser precedence, error kinds, error ranges and unknown-unit help.

use conv_units::{parse_unit, Dimension, Rational, UnitError, UnitErrorKind};

const L: Dimension = Dimension::LENGTH;
const M: Dimension = Dimension::MASS;
const T: Dimension = Dimension::TIME;
const A: Dimension = Dimension::ANGLE;

fn dim(text: &str) -> Dimension {
    parse_unit(text)
        .unwrap_or_else(|e| panic!("{text}: {e}"))
        .dim
}

fn factor(text: &str) -> f64 {
    parse_unit(text)
        .unwrap_or_else(|e| panic!("{text}: {e}"))
        .factor
}

fn err(text: &str) -> UnitError {
    match parse_unit(text) {
        Ok(u) => panic!("{text} parsed as {u}"),
        Err(e) => e,
    }
}

fn syntax(text: &str) -> (String, std::ops::Range<usize>) {
    let e = err(text);
    match e.kind {
        UnitErrorKind::Syntax(msg) => (msg, e.range),
        UnitErrorKind::Unknown(u) => {
            panic!("{text}: expected syntax error, got unknown {}", u.name)
        }
    }
}

fn unknown(text: &str) -> (conv_units::UnknownUnit, std::ops::Range<usize>) {
    let e = err(text);
    match e.kind {
        UnitErrorKind::Unknown(u) => (u, e.range),
        UnitErrorKind::Syntax(msg) => panic!("{text}: expected unknown unit, got {msg}"),
    }
}

#[test]
fn left_associative() {
    // (N/m)*s, not N/(m*s).
    let force = M * L / T.powi(2);
    assert_eq!(dim("N/m*s"), force / L * T);
    assert_eq!(dim("N*m*s/rad"), force * L * T / A);
    assert_eq!(dim("m/s/s"), L / T.powi(2));
    // (km/h)*min = 1000/3600 * 60 m.
    assert!((factor("km/h*min") - 1000.0 / 3600.0 * 60.0).abs() < 1e-12);
}

#[test]
fn power_binds_tightest() {
    assert_eq!(dim("m/s^2"), L / T.powi(2));
    assert_eq!(dim("kg*m^2"), M * L.powi(2));
    // The prefix is inside the atom, so km^2 is (1000 m)^2.
    assert_eq!(factor("km^2"), 1.0e6);
    assert_eq!(factor("mm^2"), 1.0e-6);
}

#[test]
fn parentheses() {
    assert_eq!(dim("N*m/(rad/s)"), M * L * L / T / A);
    assert_eq!(dim("m/(s*s)"), L / T.powi(2));
    assert_eq!(dim("(m/s)^2"), L.powi(2) / T.powi(2));
    assert_eq!(dim("((m))"), L);
    // (1000/3600)^2 = 1e6/12_960_000, which the parser rounds only once.
    assert_eq!(factor("(km/h)^2"), 1.0e6 / 12_960_000.0);
}

#[test]
fn negative_and_rational_exponents() {
    assert_eq!(dim("m^-1"), Dimension::NONE / L);
    assert_eq!(dim("m^(-2)"), Dimension::NONE / L.powi(2));
    assert_eq!(dim("s^(1/2)"), T.powr(Rational::new(1, 2)));
    assert_eq!(dim("m^(2/4)"), L.sqrt());
    assert_eq!(dim("s^(-3/2)"), T.powr(Rational::new(-3, 2)));
    assert_eq!(dim("m^0"), Dimension::NONE);
    assert_eq!(factor("km^-1"), 0.001);
    // sqrt(1e6 m^2) = 1000 m, with the power of ten halved exactly.
    assert_eq!(factor("km^(1/2)"), 1000.0f64.sqrt());
    assert_eq!(factor("Mm^(1/2)"), 1000.0);
    assert_eq!(dim("1/s"), Dimension::NONE / T);
    assert_eq!(dim("1"), Dimension::NONE);
}

#[test]
fn unknown_atom_range() {
    let (u, range) = unknown("N*mm*Xs");
    assert_eq!(u.name, "Xs");
    assert_eq!(range, 5..7);
    let (u, range) = unknown("kg/Nm");
    assert_eq!(u.name, "Nm");
    assert_eq!(range, 3..5);
    // Byte ranges, so a multi-byte atom before the error shifts it by two.
    let (u, range) = unknown("\u{b5}m/foo");
    assert_eq!(u.name, "foo");
    assert_eq!(range, 4..7);
}

#[test]
fn syntax_errors_and_ranges() {
    let (msg, range) = syntax("N**m");
    assert_eq!(range, 2..3);
    assert!(msg.contains("after `*`"), "{msg}");
    assert_eq!(syntax("").1, 0..0);
    assert_eq!(syntax("m/").1, 1..2);
    assert_eq!(syntax("*m").1, 0..1);
    assert_eq!(syntax("m)").1, 1..2);
    assert_eq!(syntax("(m/s").1, 0..1);
    assert_eq!(syntax("m^").1, 1..2);
    assert_eq!(syntax("m^x").1, 2..3);
    assert_eq!(syntax("m^(1/0)").1, 5..6);
    assert_eq!(syntax("m^(1/2").1, 2..3);
    assert_eq!(syntax("m s").1, 1..2);
    assert_eq!(syntax("m^2^3").1, 3..4);
    assert_eq!(syntax("2*m").1, 0..1);
    assert_eq!(syntax("m(s)").1, 1..2);
    assert_eq!(syntax("m^99999999999").1, 2..13);
    assert!(syntax("m s").0.contains("spaces"));
    assert!(syntax("m)").0.contains("unmatched"));
}

#[test]
fn hostile_input_is_an_error_not_a_panic() {
    let deep = format!("{}m{}", "(".repeat(1000), ")".repeat(1000));
    assert!(parse_unit(&deep).is_err());
    let big = "((((m^1000)^1000)^1000)^1000)";
    assert!(parse_unit(big).is_err());
    assert!(parse_unit("Qm^20").is_err());
    assert!(parse_unit("m^-2147483648").is_err());
    assert!(parse_unit("m^(1/2147483648)").is_err());
}

#[test]
fn hints_for_common_mistakes() {
    let cases = [
        ("Nm", "N*m"),
        ("kNm", "kN*m"),
        ("RPM", "rpm"),
        ("Rpm", "rpm"),
        ("sec", "write s"),
        ("secs", "write s"),
        ("mps", "m/s"),
        ("kph", "km/h"),
        ("tph", "t/h"),
        ("Kg", "kg"),
        ("KG", "kg"),
        ("\u{b0}", "deg"),
        ("kgm2", "kg*m^2"),
        ("degree", "deg"),
        ("degrees", "deg"),
        ("percent", "%"),
        ("T", "tesla is not supported"),
        ("m2", "m^2"),
        ("Ns", "N*s"),
    ];
    for (name, want) in cases {
        let (u, _) = unknown(name);
        let hint = u.hint.unwrap_or_else(|| panic!("{name}: no hint"));
        assert!(hint.contains(want), "{name}: hint {hint:?} lacks {want:?}");
    }
    assert_eq!(
        unknown("Nm").0.hint.as_deref(),
        Some("write N*m (units are joined with *)")
    );
}

#[test]
fn suggestions_are_close_and_limited() {
    let (u, _) = unknown("rmp");
    assert_eq!(u.suggestions.first().map(String::as_str), Some("rpm"));
    assert!(u.suggestions.len() <= 3);
    let (u, _) = unknown("KG");
    assert_eq!(u.suggestions.first().map(String::as_str), Some("kg"));
    let (u, _) = unknown("Pascal");
    assert!(u.suggestions.is_empty(), "{:?}", u.suggestions);
    let (u, _) = unknown("mim");
    assert!(
        u.suggestions.contains(&"min".to_string()),
        "{:?}",
        u.suggestions
    );
}

#[test]
fn error_messages_are_terse() {
    assert_eq!(err("Nm").to_string(), "unknown unit `Nm`");
    assert_eq!(err("N*Xs").to_string(), "unknown unit `Xs`");
    let e = err("N**m");
    assert_eq!(e.to_string(), "expected a unit after `*`, found `*`");
}

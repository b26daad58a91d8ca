//! Conversion table: every supported unit against a factor and dimension
//! derived by hand from the SI definitions.

use conv_units::{display_unit, lookup_atom, named_dimensions, parse_unit, Dimension};
use std::f64::consts::PI;

const L: Dimension = Dimension::LENGTH;
const M: Dimension = Dimension::MASS;
const T: Dimension = Dimension::TIME;
const A: Dimension = Dimension::ANGLE;

/// Relative comparison allowing a couple of roundings in composed units.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

fn check(text: &str, factor: f64, dim: Dimension) {
    let u = parse_unit(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert!(
        close(u.factor, factor),
        "{text}: factor {} but expected {factor}",
        u.factor
    );
    assert_eq!(u.dim, dim, "{text}: dimension {} but expected {dim}", u.dim);
}

#[test]
fn conversion_table() {
    let force = M * L / T.powi(2);
    let torque = force * L;
    let power = torque / T;
    let pressure = force / L.powi(2);
    let mass_flow = M / T;
    let rot_damping = torque * T / A;
    let cases: Vec<(&str, f64, Dimension)> = vec![
        ("m", 1.0, L),
        ("mm", 0.001, L),
        ("km", 1000.0, L),
        ("s", 1.0, T),
        ("ms", 0.001, T),
        ("min", 60.0, T),
        ("h", 3600.0, T),
        ("kg", 1.0, M),
        ("g", 0.001, M),
        ("t", 1000.0, M),
        ("N", 1.0, force),
        ("kN", 1000.0, force),
        ("MN", 1.0e6, force),
        ("N*m", 1.0, torque),
        ("kN*m", 1000.0, torque),
        ("W", 1.0, power),
        ("kW", 1000.0, power),
        ("MW", 1.0e6, power),
        ("J", 1.0, torque),
        ("kJ", 1000.0, torque),
        ("Pa", 1.0, pressure),
        ("MPa", 1.0e6, pressure),
        ("bar", 1.0e5, pressure),
        ("N/mm", 1000.0, force / L),
        ("rad", 1.0, A),
        ("deg", PI / 180.0, A),
        ("rev", 2.0 * PI, A),
        ("rpm", 2.0 * PI / 60.0, A / T),
        ("rps", 2.0 * PI, A / T),
        ("rev/s", 2.0 * PI, A / T),
        ("Hz", 1.0, Dimension::NONE / T),
        ("kHz", 1000.0, Dimension::NONE / T),
        ("%", 0.01, Dimension::NONE),
        ("m/s", 1.0, L / T),
        ("km/h", 1000.0 / 3600.0, L / T),
        ("m/s^2", 1.0, L / T.powi(2)),
        ("m/s^3", 1.0, L / T.powi(3)),
        ("kg/m", 1.0, M / L),
        ("t/h", 1000.0 / 3600.0, mass_flow),
        ("N/m", 1.0, M / T.powi(2)),
        ("N*s/m", 1.0, mass_flow),
        ("kg*m^2", 1.0, M * L * L),
        ("t*m^2", 1000.0, M * L * L),
        ("N*m*s/rad", 1.0, rot_damping),
        ("N*m/(rad/s)", 1.0, rot_damping),
        // 1 rpm = 2*pi/60 rad/s, so 1 N*m/rpm = 60/(2*pi) N*m*s/rad = 30/pi.
        ("N*m/rpm", 30.0 / PI, rot_damping),
        ("A", 1.0, Dimension::CURRENT),
        ("mA", 0.001, Dimension::CURRENT),
        ("K", 1.0, Dimension::TEMPERATURE),
        ("mol", 1.0, Dimension::AMOUNT),
        ("cd", 1.0, Dimension::LUMINOSITY),
        ("V", 1.0, power / Dimension::CURRENT),
        ("L", 0.001, L.powi(3)),
        ("mL", 1.0e-6, L.powi(3)),
        ("um", 1.0e-6, L),
        ("\u{b5}m", 1.0e-6, L),
        ("mrad", 0.001, A),
        ("deg/s", PI / 180.0, A / T),
    ];
    for (text, factor, dim) in cases {
        check(text, factor, dim);
    }
    // An independent decimal check of the hand-derived 30/pi value.
    let u = parse_unit("N*m/rpm").unwrap();
    assert!((u.factor - 9.549_296_585_513_72).abs() < 1e-12);
    assert!((parse_unit("t/h").unwrap().factor - 0.277_777_777_777_777_8).abs() < 1e-15);
}

#[test]
fn rpm_is_pi_over_thirty_exactly() {
    let rpm = lookup_atom("rpm").unwrap().factor;
    assert_eq!(rpm.to_bits(), (PI / 30.0).to_bits());
    assert_eq!(
        parse_unit("rpm").unwrap().factor.to_bits(),
        (PI / 30.0).to_bits()
    );
    let per_rpm = parse_unit("N*m/rpm").unwrap().factor;
    let diff = per_rpm.to_bits().abs_diff((30.0 / PI).to_bits());
    assert!(diff <= 1, "N*m/rpm is {diff} ulp from 30/pi");
}

#[test]
fn exact_decimal_factors() {
    // Powers of ten are rounded once, so these are bit-exact.
    assert_eq!(parse_unit("mm").unwrap().factor, 0.001);
    assert_eq!(parse_unit("mm^3").unwrap().factor, 1e-9);
    assert_eq!(parse_unit("kg").unwrap().factor, 1.0);
    assert_eq!(parse_unit("%").unwrap().factor, 0.01);
    assert_eq!(parse_unit("t/h").unwrap().factor, 1000.0 / 3600.0);
    assert_eq!(parse_unit("deg").unwrap().factor, PI / 180.0);
}

const PREFIXES: [(&str, i32); 25] = [
    ("q", -30),
    ("r", -27),
    ("y", -24),
    ("z", -21),
    ("a", -18),
    ("f", -15),
    ("p", -12),
    ("n", -9),
    ("u", -6),
    ("\u{b5}", -6),
    ("m", -3),
    ("c", -2),
    ("d", -1),
    ("da", 1),
    ("h", 2),
    ("k", 3),
    ("M", 6),
    ("G", 9),
    ("T", 12),
    ("P", 15),
    ("E", 18),
    ("Z", 21),
    ("Y", 24),
    ("R", 27),
    ("Q", 30),
];

#[test]
fn every_prefix_on_metre_and_newton() {
    let force = Dimension::MASS * L / T.powi(2);
    for (p, e) in PREFIXES {
        let expected: f64 = format!("1e{e}").parse().unwrap();
        for (base, dim) in [("m", L), ("N", force)] {
            let name = format!("{p}{base}");
            let u = lookup_atom(&name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(u.factor, expected, "{name}");
            assert_eq!(u.dim, dim, "{name}");
        }
    }
    // Gram is 1e-3 kg, so prefixes on g are shifted by three.
    assert_eq!(lookup_atom("mg").unwrap().factor, 1e-6);
    assert_eq!(lookup_atom("Mg").unwrap().factor, 1e3);
}

#[test]
fn exact_names_win_over_prefixes() {
    assert_eq!(lookup_atom("min").unwrap().dim, T);
    assert_eq!(lookup_atom("min").unwrap().factor, 60.0);
    assert_eq!(lookup_atom("cd").unwrap().dim, Dimension::LUMINOSITY);
    assert_eq!(lookup_atom("Pa").unwrap().factor, 1.0);
    assert_eq!(lookup_atom("h").unwrap().factor, 3600.0);
    assert_eq!(lookup_atom("t").unwrap().factor, 1000.0);
    assert_eq!(lookup_atom("ms").unwrap().dim, T);
    assert_eq!(lookup_atom("dam").unwrap().factor, 10.0);
    assert!(lookup_atom("T").is_err());
    assert!(lookup_atom("d").is_err());
    assert!(lookup_atom("da").is_err());
    assert!(lookup_atom("kt").is_err());
    assert!(lookup_atom("kmin").is_err());
    assert!(lookup_atom("krpm").is_err());
}

#[test]
fn display_units_round_trip() {
    let named = named_dimensions();
    assert!(named.len() >= 25);
    for (dim, name, unit) in named {
        assert_eq!(display_unit(dim), unit);
        let u = parse_unit(&unit).unwrap_or_else(|e| panic!("{name} [{unit}]: {e}"));
        assert_eq!(u.factor, 1.0, "{name} [{unit}]");
        assert_eq!(u.dim, dim, "{name} [{unit}]");
    }
}

#[test]
fn base_symbols_round_trip() {
    let dims = [
        Dimension::NONE,
        Dimension::NONE / T,
        M * L / T.powi(3),
        M / L / T.powi(2),
        M * L * L / T / A,
        T.sqrt(),
        L.powi(-2) / A.sqrt(),
    ];
    for d in dims {
        let s = d.base_symbol();
        let u = parse_unit(&s).unwrap_or_else(|e| panic!("{s}: {e}"));
        assert_eq!(u.factor, 1.0, "{s}");
        assert_eq!(u.dim, d, "{s}");
    }
}

#[test]
fn quantities() {
    let q = parse_unit("kN*m").unwrap().quantity(2.5);
    assert_eq!(q.value, 2500.0);
    assert_eq!(q.value_in(parse_unit("N*m").unwrap()), Some(2500.0));
    assert_eq!(q.value_in(parse_unit("N").unwrap()), None);
    assert_eq!(parse_unit("km").unwrap().to_string(), "1000 m");
    assert_eq!(parse_unit("N*m").unwrap().to_string(), "kg*m^2/s^2");
}

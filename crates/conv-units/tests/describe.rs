//! Dimension names, display units and angle-mismatch hints.

use conv_units::{describe, dimension_name, display_unit, mismatch_hint, parse_unit, Dimension};

const L: Dimension = Dimension::LENGTH;
const M: Dimension = Dimension::MASS;
const T: Dimension = Dimension::TIME;
const A: Dimension = Dimension::ANGLE;

#[test]
fn describe_named_dimensions() {
    let force = M * L / T.powi(2);
    assert_eq!(describe(force * L), "torque or energy [N*m]");
    assert_eq!(describe(force), "force [N]");
    assert_eq!(describe(A / T), "angular speed [rad/s]");
    assert_eq!(describe(Dimension::NONE / T), "frequency [Hz]");
    assert_eq!(describe(L / T), "speed [m/s]");
    assert_eq!(describe(Dimension::NONE), "dimensionless [1]");
    assert_eq!(
        describe(force * L * T / A),
        "rotational damping [N*m*s/rad]"
    );
    assert_eq!(describe(M * L * L), "moment of inertia [kg*m^2]");
    assert_eq!(describe(force / L.powi(2)), "pressure or stress [Pa]");
    assert_eq!(describe(force * L / T), "power [W]");
    assert_eq!(describe(M / L.powi(3)), "density [kg/m^3]");
    assert_eq!(describe(force * T), "momentum or impulse [N*s]");
    assert_eq!(describe(A / T.powi(2)), "angular acceleration [rad/s^2]");
}

#[test]
fn describe_unknown_dimension_gives_base_symbol() {
    assert_eq!(describe(M * L / T.powi(3)), "[kg*m/s^3]");
    assert_eq!(dimension_name(M * L / T.powi(3)), None);
    assert_eq!(display_unit(M * L / T.powi(3)), "kg*m/s^3");
}

#[test]
fn names_and_units() {
    assert_eq!(
        dimension_name(M * L * L / T.powi(2)),
        Some("torque or energy")
    );
    assert_eq!(display_unit(M * L * L / T / A), "N*m*s/rad");
    assert_eq!(display_unit(M * L * L / T.powi(2)), "N*m");
    // Damping and mass flow share a dimension and therefore an entry.
    assert_eq!(dimension_name(M / T), Some("damping or mass flow"));
    assert_eq!(
        parse_unit("t/h").unwrap().dim,
        parse_unit(&display_unit(M / T)).unwrap().dim
    );
}

#[test]
fn angle_is_kept_apart() {
    let with = parse_unit("N*m*s/rad").unwrap().dim;
    let without = parse_unit("N*m*s").unwrap().dim;
    assert_ne!(with, without);
    assert!(with.eq_ignoring_angle(without));
    assert!(!with.eq_ignoring_angle(parse_unit("N*s").unwrap().dim));
    assert_ne!(
        parse_unit("rad/s").unwrap().dim,
        parse_unit("Hz").unwrap().dim
    );
    assert!(parse_unit("rpm")
        .unwrap()
        .dim
        .eq_ignoring_angle(parse_unit("Hz").unwrap().dim));
    assert_eq!(with.angle_exponent().to_string(), "-1");
}

#[test]
fn mismatch_hints() {
    let rad_s = parse_unit("rad/s").unwrap().dim;
    let hz = parse_unit("Hz").unwrap().dim;
    let hint = mismatch_hint(rad_s, hz).unwrap();
    assert!(hint.contains("2*pi rad/s"), "{hint}");
    assert!(hint.contains("rpm"), "{hint}");
    let want = parse_unit("N*m*s/rad").unwrap().dim;
    let got = parse_unit("N*m*s").unwrap().dim;
    let hint = mismatch_hint(want, got).unwrap();
    assert!(hint.contains("N*m*s/rad"), "{hint}");
    assert!(mismatch_hint(Dimension::ANGLE, Dimension::NONE)
        .unwrap()
        .contains("deg"));
    assert_eq!(mismatch_hint(rad_s, rad_s), None);
    assert_eq!(mismatch_hint(rad_s, L), None);
}

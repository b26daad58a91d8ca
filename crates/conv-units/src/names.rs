//! Reverse look-up from dimensions to names and preferred units, used to
//! write readable diagnostics and reports.

use crate::dimension::Dimension;

const fn d(l: i32, m: i32, t: i32, a: i32) -> Dimension {
    Dimension::from_integers([l, m, t, 0, 0, 0, 0, a])
}

/// Named dimensions with their preferred display unit, in the order used
/// when listing them. Every display unit parses back to factor one.
const NAMED: [(Dimension, &str, &str); 30] = [
    (Dimension::NONE, "dimensionless", "1"),
    (Dimension::LENGTH, "length", "m"),
    (Dimension::MASS, "mass", "kg"),
    (Dimension::TIME, "time", "s"),
    (Dimension::ANGLE, "angle", "rad"),
    (Dimension::CURRENT, "electric current", "A"),
    (Dimension::TEMPERATURE, "temperature", "K"),
    (Dimension::AMOUNT, "amount of substance", "mol"),
    (Dimension::LUMINOSITY, "luminous intensity", "cd"),
    (d(1, 0, -1, 0), "speed", "m/s"),
    (d(1, 0, -2, 0), "acceleration", "m/s^2"),
    (d(1, 0, -3, 0), "jerk", "m/s^3"),
    (d(1, 1, -2, 0), "force", "N"),
    (d(2, 1, -2, 0), "torque or energy", "N*m"),
    (d(2, 1, -3, 0), "power", "W"),
    (d(-1, 1, -2, 0), "pressure or stress", "Pa"),
    (d(0, 1, -2, 0), "stiffness", "N/m"),
    // Damping and mass flow share a dimension, so they share an entry; the
    // damping unit is preferred because the model's parameters use it.
    (d(0, 1, -1, 0), "damping or mass flow", "N*s/m"),
    (d(2, 1, -1, -1), "rotational damping", "N*m*s/rad"),
    (d(2, 1, 0, 0), "moment of inertia", "kg*m^2"),
    (d(-1, 1, 0, 0), "mass per length", "kg/m"),
    (d(0, 0, -1, 1), "angular speed", "rad/s"),
    (d(0, 0, -2, 1), "angular acceleration", "rad/s^2"),
    (d(0, 0, -3, 1), "angular jerk", "rad/s^3"),
    (d(0, 0, -1, 0), "frequency", "Hz"),
    (d(2, 0, 0, 0), "area", "m^2"),
    (d(3, 0, 0, 0), "volume", "m^3"),
    (d(-3, 1, 0, 0), "density", "kg/m^3"),
    (d(1, 1, -1, 0), "momentum or impulse", "N*s"),
    (
        Dimension::from_integers([2, 1, -3, -1, 0, 0, 0, 0]),
        "voltage",
        "V",
    ),
];

fn lookup(dim: Dimension) -> Option<(&'static str, &'static str)> {
    NAMED
        .iter()
        .find(|(nd, _, _)| *nd == dim)
        .map(|(_, n, u)| (*n, *u))
}

/// All named dimensions with their names and preferred units, for listings
/// and round-trip tests.
pub fn named_dimensions() -> Vec<(Dimension, &'static str, String)> {
    NAMED
        .iter()
        .map(|(dim, name, unit)| (*dim, *name, unit.to_string()))
        .collect()
}

/// The name of a dimension, e.g. "torque or energy", if it has one.
pub fn dimension_name(d: Dimension) -> Option<&'static str> {
    lookup(d).map(|(n, _)| n)
}

/// Preferred unit symbol, e.g. "N*m", "N*m*s/rad", else the base symbol.
pub fn display_unit(d: Dimension) -> String {
    match lookup(d) {
        Some((_, u)) => u.to_string(),
        None => d.base_symbol(),
    }
}

/// Reverse look-up for messages: the name(s) of a dimension and its
/// preferred display unit, e.g. "torque or energy [N*m]"; unnamed
/// dimensions give only the base symbol, e.g. "[kg*m/s^3]".
pub fn describe(d: Dimension) -> String {
    match lookup(d) {
        Some((n, u)) => format!("{n} [{u}]"),
        None => format!("[{}]", d.base_symbol()),
    }
}

/// A fix-it hint when `found` differs from `expected` only by angle.
///
/// Because angle is a base dimension, a speed written in Hz or a rotational
/// damping written as N*m*s is rejected; this says what to write instead.
/// Returns `None` when the dimensions are equal or differ in more than angle.
pub fn mismatch_hint(expected: Dimension, found: Dimension) -> Option<String> {
    if expected == found || !expected.eq_ignoring_angle(found) {
        return None;
    }
    let hz = d(0, 0, -1, 0);
    let angular_speed = d(0, 0, -1, 1);
    if found == hz && expected == angular_speed {
        return Some(
            "1 Hz is one cycle per second = 2*pi rad/s; write rev/s or rpm (or rad/s)".to_string(),
        );
    }
    if found == angular_speed && expected == hz {
        return Some(
            "a frequency has no angle: 1 rev/s = 1 Hz; write Hz or 1/s, or divide by rev"
                .to_string(),
        );
    }
    if found.is_dimensionless() && expected == Dimension::ANGLE {
        return Some("angles need a unit: write rad, deg or rev".to_string());
    }
    let want = display_unit(expected);
    let diff = expected.angle_exponent() - found.angle_exponent();
    let what = if diff.num() > 0 {
        "is missing an angle"
    } else {
        "has an extra angle"
    };
    Some(format!(
        "the unit {what} (angle is a dimension here, rad^{diff} apart); write {want}"
    ))
}

//! Units and dimensions for convc.
//!
//! This is the only crate that knows unit names. It parses the unit text
//! written after a number in a `.conv` file (`12 kN*m`, `0.5 m/s^2`,
//! `1480 rpm`) into a [`Unit`] (an SI factor and a runtime [`Dimension`]),
//! names dimensions for diagnostics ([`describe`]) and formats numbers
//! identically on every machine ([`sig`]).
//!
//! # Why angle is a base dimension
//!
//! SI treats the radian as dimensionless, which makes `rad/s` and `Hz` the
//! same dimension even though 1 Hz (one cycle per second) is 2*pi rad/s. In
//! a conveyor start-up scenario a motor speed typed as `25 Hz` where an
//! angular speed is expected would then be accepted and be wrong by a factor
//! of 2*pi. Here angle is an eighth base dimension, so `rad/s` and `Hz`
//! differ, and so do `N*m*s/rad` and `N*m*s`; the mistake becomes a
//! dimension error. The price is that users must write angles explicitly,
//! so messages must say how to fix the mismatch: [`mismatch_hint`] gives
//! text such as "1 Hz is one cycle per second = 2*pi rad/s; write rev/s or
//! rpm", and [`Dimension::eq_ignoring_angle`] lets callers detect the case.
//!
//! Units are purely multiplicative (no Celsius), and every factor is exact
//! in the sense that it is a single correctly rounded `f64` wherever the
//! chain of operations allows it (for example 1 rpm is exactly
//! `std::f64::consts::PI / 30.0`).

mod dimension;
mod format;
mod names;
mod parse;
mod rational;
mod units;

pub use dimension::{Dimension, BASE_COUNT};
pub use format::sig;
pub use names::{describe, dimension_name, display_unit, mismatch_hint, named_dimensions};
pub use parse::{parse_unit, UnitError, UnitErrorKind};
pub use rational::Rational;
pub use units::{lookup_atom, Quantity, Unit, UnknownUnit};

//! Forward-mode dual numbers for the drive chain.
//!
//! The drive's right-hand side (motor curve, clutch law, TCU feedback with its
//! algebraic loop, phase-dependent torque schedules) is written once over
//! [`D`]; evaluating it yields the values and their exact partial derivatives
//! with respect to time and the drive's inputs in one pass. The Jacobian rows
//! of the drive states and the explicit time derivative needed for the jerk
//! then cannot disagree with the right-hand side.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Number of independent variables: see the `I_*` constants.
pub const N: usize = 7;
/// Time.
pub const I_T: usize = 0;
/// Motor speed.
pub const I_WM: usize = 1;
/// AMT input-shaft speed.
pub const I_WI: usize = 2;
/// AMT output-shaft speed.
pub const I_WO: usize = 3;
/// Dry-clutch actuator travel.
pub const I_XA: usize = 4;
/// Tension difference `F_1 - F_2` at the drive pulley (the belt's pull on
/// the drive, before the reducer turns it into a torque).
pub const I_L: usize = 5;
/// Integral state of a VFD's PI speed loop.
pub const I_Z: usize = 6;

/// A value and its gradient with respect to the `N` inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct D {
    pub v: f64,
    pub d: [f64; N],
}

impl D {
    /// A constant: zero gradient.
    pub const fn c(v: f64) -> D {
        D { v, d: [0.0; N] }
    }

    /// Input variable number `i` with value `v`.
    pub fn var(v: f64, i: usize) -> D {
        let mut d = [0.0; N];
        d[i] = 1.0;
        D { v, d }
    }

    /// `f(self)` given `f(v)` and `f'(v)`: the chain rule.
    pub fn map(self, value: f64, slope: f64) -> D {
        let mut d = self.d;
        for x in &mut d {
            *x *= slope;
        }
        D { v: value, d }
    }

    pub fn exp(self) -> D {
        let e = self.v.exp();
        self.map(e, e)
    }

    pub fn tanh(self) -> D {
        let th = conv_model::resistance::saturating_tanh(self.v);
        self.map(th, 1.0 - th * th)
    }

    /// Clamps the value to `[low, high]`; outside the range the result is the
    /// constant bound (the derivative of the active branch).
    pub fn clamp(self, low: f64, high: f64) -> D {
        if self.v < low {
            D::c(low)
        } else if self.v > high {
            D::c(high)
        } else {
            self
        }
    }
}

impl Add for D {
    type Output = D;
    fn add(self, o: D) -> D {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d) {
            *x += y;
        }
        D { v: self.v + o.v, d }
    }
}

impl Sub for D {
    type Output = D;
    fn sub(self, o: D) -> D {
        self + (-o)
    }
}

impl Neg for D {
    type Output = D;
    fn neg(self) -> D {
        self * -1.0
    }
}

impl Mul for D {
    type Output = D;
    fn mul(self, o: D) -> D {
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = self.d[i] * o.v + self.v * o.d[i];
        }
        D { v: self.v * o.v, d }
    }
}

impl Div for D {
    type Output = D;
    fn div(self, o: D) -> D {
        let mut d = [0.0; N];
        let inv = 1.0 / o.v;
        for (i, x) in d.iter_mut().enumerate() {
            *x = (self.d[i] - self.v * inv * o.d[i]) * inv;
        }
        D { v: self.v * inv, d }
    }
}

impl Add<f64> for D {
    type Output = D;
    fn add(self, o: f64) -> D {
        D {
            v: self.v + o,
            d: self.d,
        }
    }
}

impl Sub<f64> for D {
    type Output = D;
    fn sub(self, o: f64) -> D {
        self + (-o)
    }
}

impl Mul<f64> for D {
    type Output = D;
    fn mul(self, o: f64) -> D {
        let mut d = self.d;
        for x in &mut d {
            *x *= o;
        }
        D { v: self.v * o, d }
    }
}

impl Div<f64> for D {
    type Output = D;
    fn div(self, o: f64) -> D {
        self * (1.0 / o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_composite() {
        // f(x, y) = tanh(x) * y / (1 + x y), checked against the hand-derived
        // partials at one point.
        let (x0, y0) = (0.3, 2.0);
        let x = D::var(x0, 0);
        let y = D::var(y0, 1);
        let f = x.tanh() * y / (x * y + 1.0);
        let th = x0.tanh();
        let den = 1.0 + x0 * y0;
        let dfdx = ((1.0 - th * th) * y0 * den - th * y0 * y0) / (den * den);
        let dfdy = (th * den - th * y0 * x0) / (den * den);
        assert!((f.v - th * y0 / den).abs() < 1e-15);
        assert!((f.d[0] - dfdx).abs() < 1e-14);
        assert!((f.d[1] - dfdy).abs() < 1e-14);
    }
}

//! The belt's running resistance: how much each segment carries and how it
//! depends on the belt's speed. One law, used by the ring (`ring::discretise`
//! puts each segment's share on its units), so by the statics, the design
//! checks and the simulator alike (`conv_sim::model` multiplies each node's
//! share by [`SpeedLaw::factor`]).
//!
//! Per segment, in this order (docs/model.md, "Running resistance"):
//! 1. the segment's own `resistance`, when written;
//! 2. with a `din22101` block, the DIN 22101 (2011) / ISO 5048 main
//!    resistance of the strand, `F_H,s = f L g (q_R + (q_B + q_G) cos delta)`
//!    (summed over the carrying and the return strand this is the standard's
//!    `f L g (q_RO + q_RU + (2 q_B + q_G) cos delta)`), plus its share of the
//!    secondary resistance `F_N` in proportion to `F_H,s` (`F_N = (C - 1)
//!    sum F_H` with the coefficient C, or written out);
//! 3. else its share of the belt's total `resistance` by moving mass;
//!
//! and in every case plus its `special_resistance` (skirts, scrapers: the
//! standard's F_S). The slope resistance `F_St = q_G H g` is not here: it is
//! each unit's gravity force (`ring::Node::gravity_force`).

use crate::ring::G;
use conv_sema::scenario::{Belt, Breakaway, SecondaryResistance, Segment};

/// DIN 22101 main resistance of one strand with friction factor `f`, N:
/// `f L g (q_R + (q_B + q_G) cos delta)`, with the per-metre masses `q` of
/// the segment (belt, load, idler rolls) and `sin delta = lift / L`. With
/// the totals `m = q L` this is `f g (m_R + (m_B + m_G) cos delta)`. `None`
/// without the segment's length.
pub fn main_resistance(segment: &Segment, friction_factor: f64) -> Option<f64> {
    let length = segment.length?.si;
    if length <= 0.0 {
        return None;
    }
    let sin = (segment.lift.si / length).clamp(-1.0, 1.0);
    let cos = (1.0 - sin * sin).sqrt();
    Some(friction_factor * G * (segment.idler_mass.si + (segment.mass.si + segment.load.si) * cos))
}

/// The running resistance of every segment of the belt, in the order of
/// `Belt::segments`, N (at full running speed; see the module text): its
/// units' share times their number.
pub fn segment_resistances(belt: &Belt) -> Vec<f64> {
    belt.segments()
        .zip(unit_resistances(belt))
        .map(|(s, unit)| unit * s.units.max(1) as f64)
        .collect()
}

/// The running resistance on each unit of every segment (units share their
/// segment's equally), in the order of `Belt::segments`, N. The share of the
/// belt's total is taken per unit's moving mass, the order of operations the
/// ring always used, so results without the new inputs stay bit for bit.
pub fn unit_resistances(belt: &Belt) -> Vec<f64> {
    let segments: Vec<&Segment> = belt.segments().collect();
    let main: Vec<Option<f64>> = segments
        .iter()
        .map(|s| match (&belt.din22101, s.resistance) {
            (Some(din), None) => main_resistance(s, din.friction_factor.si),
            _ => None,
        })
        .collect();
    let main_total: f64 = main.iter().flatten().sum();
    let secondary_total = match &belt.din22101 {
        Some(din) => match &din.secondary {
            SecondaryResistance::Coefficient(c) => (c.si - 1.0) * main_total,
            SecondaryResistance::Force(n) => n.si,
        },
        None => 0.0,
    };
    // The belt's total, less the segments' own, shared by moving mass among
    // the segments that give none (the checker refuses a total with a
    // `din22101` block, so the two never meet).
    let explicit: f64 = segments
        .iter()
        .filter_map(|s| s.resistance.map(|r| r.si))
        .sum();
    let shared_mass: f64 = segments
        .iter()
        .filter(|s| s.resistance.is_none())
        .map(|s| s.moving_mass())
        .sum();
    let remaining = belt.resistance.map_or(0.0, |r| r.si - explicit).max(0.0);
    segments
        .iter()
        .zip(&main)
        .map(|(s, main)| {
            let n = s.units.max(1) as f64;
            let unit = match (s.resistance, main) {
                (Some(r), _) => r.si / n,
                (None, Some(f_h)) if main_total > 0.0 => {
                    (f_h + secondary_total * f_h / main_total) / n
                }
                (None, Some(f_h)) => f_h / n,
                (None, None) if shared_mass > 0.0 => {
                    remaining * (s.moving_mass() / n) / shared_mass
                }
                (None, None) => 0.0,
            };
            unit + s.special_resistance.si / n
        })
        .collect()
}

/// How the running resistance depends on the belt's speed `v`: Coulomb
/// friction smoothed over `v_s`, `tanh(v / v_s)`, times the breakaway
/// factor `1 + (b - 1) exp(-|v| / v_b)`, which starts the first motion at
/// `b` times the running resistance and falls to it as the speed passes
/// `v_b` (1 without a breakaway). The factor is odd in `v` and has the sign
/// of `v`, so the resistance's power `F v` is never negative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedLaw {
    /// v_s, m/s.
    pub smoothing: f64,
    /// (b, v_b), if the belt has a breakaway.
    pub breakaway: Option<(f64, f64)>,
}

impl SpeedLaw {
    pub fn of(belt: &Belt) -> SpeedLaw {
        SpeedLaw {
            smoothing: belt.resistance_smoothing.si.max(f64::MIN_POSITIVE),
            breakaway: belt
                .breakaway
                .as_ref()
                .map(|Breakaway { factor, speed, .. }| {
                    (factor.si, speed.si.max(f64::MIN_POSITIVE))
                }),
        }
    }

    /// The factor on a node's running resistance at speed `v`, and its
    /// derivative with respect to `v` (for the Jacobian).
    // Inlined into conv-sim's right-hand side, which calls it once per
    // node (without `#[inline]` a non-generic function is not inlined
    // across crates).
    #[inline]
    pub fn factor(&self, v: f64) -> (f64, f64) {
        let th = saturating_tanh(v / self.smoothing);
        let dth = (1.0 - th * th) / self.smoothing;
        match self.breakaway {
            None => (th, dth),
            Some((b, vb)) => {
                let decay = (-v.abs() / vb).exp();
                let g = 1.0 + (b - 1.0) * decay;
                let dg = -(b - 1.0) * decay / vb * v.signum();
                (th * g, dth * g + th * dg)
            }
        }
    }
}

/// `tanh(x)`, without calling the library for an argument where the result
/// is `+-1` exactly. The smoothing laws divide a speed by a smoothing speed
/// of millimetres per second, so once the belt runs their argument is in the
/// hundreds or thousands and the answer is `+-1`; the library's `tanh`
/// (an `expm1` and a division) was 3 % of a 2,000-unit run
/// (docs/performance.md). From `|x| = 22` on, `1 - 2/(e^(2|x|) + 1)` rounds
/// to 1 in double precision (the library itself returns `+-(1 - tiny)`
/// there), so the result is bit for bit the library's.
#[inline]
pub fn saturating_tanh(x: f64) -> f64 {
    if x >= 22.0 {
        1.0
    } else if x <= -22.0 {
        -1.0
    } else {
        x.tanh()
    }
}

/// `tanh(x)` for an argument that is mostly small: below `|x| = 1/32` the
/// Taylor series to `x^9`, whose first dropped term is below
/// `9e-3 |x|^11`, a relative `8e-18` at the bound, far below half an ulp
/// (`1.1e-16`), so the result is within an ulp of the true `tanh` as the
/// library's is; above, the library. A shortening belt element's damper
/// saturates through `tanh(c psi |r| / E)`, whose argument is of the order
/// of 1e-3 and less in a taut belt; the library's `tanh` there was 6 % of
/// the paper run's instructions (docs/performance.md). Kept apart from
/// `saturating_tanh`, whose arguments are large: one more branch there
/// stops the resistance law from being inlined into the right-hand side.
#[inline(always)]
pub fn small_argument_tanh(x: f64) -> f64 {
    if x.abs() < 1.0 / 32.0 {
        let x2 = x * x;
        // 1 - x^2/3 + 2x^4/15 - 17x^6/315 + 62x^8/2835
        let p = 62.0 / 2835.0;
        let p = p * x2 - 17.0 / 315.0;
        let p = p * x2 + 2.0 / 15.0;
        let p = p * x2 - 1.0 / 3.0;
        x + x * x2 * p
    } else {
        x.tanh()
    }
}

#[cfg(test)]
mod tanh_tests {
    use super::{saturating_tanh, small_argument_tanh};

    /// The saturated shortcut gives the library's value on both sides of
    /// its threshold, bit for bit.
    #[test]
    fn agrees_with_the_library_bit_for_bit_where_saturated() {
        let mut x = 15.0_f64;
        while x < 40.0 {
            for v in [x, -x] {
                assert_eq!(saturating_tanh(v).to_bits(), v.tanh().to_bits(), "x = {v}");
            }
            x += 1.0 / 64.0;
        }
        for v in [
            0.0,
            1e-300,
            0.5,
            -3.0,
            21.999_999,
            1e6,
            -1e300,
            f64::INFINITY,
        ] {
            assert_eq!(saturating_tanh(v).to_bits(), v.tanh().to_bits(), "x = {v}");
        }
        assert!(saturating_tanh(f64::NAN).is_nan());
    }

    /// Below 1/32 the series is within an ulp of the library (both within
    /// an ulp of the true value), on a dense grid over both signs and right
    /// up to the bound; it and the library agree across the bound.
    #[test]
    fn the_series_agrees_with_the_library_within_an_ulp() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).abs();
        let mut worst = 0;
        for k in 1..=20_000 {
            let x = (k as f64) / 20_000.0 / 32.0 * (1.0 - 1e-15);
            for v in [x, -x, x * 1e-4, x * 1e-9] {
                worst = worst.max(ulps(small_argument_tanh(v), v.tanh()));
            }
        }
        assert!(worst <= 1, "{worst} ulps");
        let below = 1.0 / 32.0 - 1e-17;
        let above = 1.0 / 32.0;
        assert!(ulps(small_argument_tanh(below), below.tanh()) <= 1);
        assert_eq!(small_argument_tanh(above).to_bits(), above.tanh().to_bits());
    }
}

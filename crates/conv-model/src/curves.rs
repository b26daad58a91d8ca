//! Start-up acceleration curves: the four classical soft-start curves of
//! Li & Li (2022), section 2 (eq. 1-4) and the paper's segmented curve, one N = 4
//! trapezoid per gear (eq. 5).
//!
//! Every function takes the target speed `v_b` (m/s), the start time
//! `t_total` (s) and the time `t` (s) in SI units and returns SI values
//! (m/s^2, m/s^3, m/s). Outside `[0, T]` the acceleration and jerk are zero;
//! the speed is zero before the start and `v_b` after it, so a simulator can
//! evaluate the curves at any time without clamping first.
//!
//! At a kink the jerk is one-sided: it takes the value of the piece that
//! begins there (the triangular curve's jerk at `T/2` is already the falling
//! `-4 v_b / T^2`). The jerk is a step function at such points, and choosing
//! the piece that starts there keeps every piece half-open, `[start, end)`.

use conv_sema::scenario::CurveKind;

/// The trapezoid's `N` as the formulas use it. The paper requires `N >= 4`
/// (the programme check reports smaller values); the formulas stay finite and
/// keep their shape (ramp up, plateau, ramp down) for any `N >= 2`, because
/// then the two ramps of length `T/N` fit into `T`. Smaller values are raised
/// to 2 so that a bad input cannot divide by zero here.
fn trapezoid_n(n: u32) -> f64 {
    f64::from(n.max(2))
}

/// True when `t` lies in the start interval `[0, T]` of a well-formed curve.
fn inside(t_total: f64, t: f64) -> bool {
    t_total > 0.0 && (0.0..=t_total).contains(&t)
}

/// Acceleration of a classical curve (eq. 1-4) at time `t`, m/s^2.
pub fn classical_accel(kind: CurveKind, v_b: f64, t_total: f64, t: f64) -> f64 {
    if !inside(t_total, t) {
        return 0.0;
    }
    let tt = t_total;
    match kind {
        CurveKind::Sine => {
            std::f64::consts::PI * v_b / (2.0 * tt) * (std::f64::consts::PI * t / tt).sin()
        }
        CurveKind::Triangular => {
            if t <= tt / 2.0 {
                4.0 * v_b * t / (tt * tt)
            } else {
                4.0 * v_b * (1.0 / tt - t / (tt * tt))
            }
        }
        CurveKind::Trapezoid { n } => {
            let n = trapezoid_n(n);
            let t_s = tt / n;
            let a_p = n * v_b / ((n - 1.0) * tt);
            if t <= t_s {
                a_p * t / t_s
            } else if t < tt - t_s {
                a_p
            } else {
                a_p * (tt - t) / t_s
            }
        }
        CurveKind::Parabolic => 6.0 * v_b * (t / (tt * tt) - t * t / (tt * tt * tt)),
    }
}

/// Jerk (da/dt) of a classical curve at time `t`, m/s^3.
pub fn classical_jerk(kind: CurveKind, v_b: f64, t_total: f64, t: f64) -> f64 {
    if !inside(t_total, t) {
        return 0.0;
    }
    let tt = t_total;
    match kind {
        CurveKind::Sine => {
            let pi = std::f64::consts::PI;
            pi * pi * v_b / (2.0 * tt * tt) * (pi * t / tt).cos()
        }
        CurveKind::Triangular => {
            let j = 4.0 * v_b / (tt * tt);
            if t < tt / 2.0 {
                j
            } else {
                -j
            }
        }
        CurveKind::Trapezoid { n } => {
            let n = trapezoid_n(n);
            let t_s = tt / n;
            let j = n * n * v_b / ((n - 1.0) * tt * tt);
            if t < t_s {
                j
            } else if t < tt - t_s {
                0.0
            } else {
                -j
            }
        }
        CurveKind::Parabolic => 6.0 * v_b * (1.0 / (tt * tt) - 2.0 * t / (tt * tt * tt)),
    }
}

/// Speed of a classical curve at time `t`: the closed-form integral of
/// [`classical_accel`] from 0, m/s; `v_b` after `T`.
pub fn classical_speed(kind: CurveKind, v_b: f64, t_total: f64, t: f64) -> f64 {
    if t_total <= 0.0 {
        // A zero-length start is a step to the target speed.
        return if t >= 0.0 { v_b } else { 0.0 };
    }
    if t <= 0.0 {
        return 0.0;
    }
    if t >= t_total {
        return v_b;
    }
    let tt = t_total;
    let r = t / tt;
    match kind {
        CurveKind::Sine => v_b / 2.0 * (1.0 - (std::f64::consts::PI * r).cos()),
        CurveKind::Triangular => {
            if r <= 0.5 {
                2.0 * v_b * r * r
            } else {
                let q = 1.0 - r;
                v_b - 2.0 * v_b * q * q
            }
        }
        CurveKind::Trapezoid { n } => {
            let n = trapezoid_n(n);
            let t_s = tt / n;
            let a_p = n * v_b / ((n - 1.0) * tt);
            if t <= t_s {
                a_p * t * t / (2.0 * t_s)
            } else if t < tt - t_s {
                a_p * t_s / 2.0 + a_p * (t - t_s)
            } else {
                let q = tt - t;
                v_b - a_p * q * q / (2.0 * t_s)
            }
        }
        CurveKind::Parabolic => v_b * (3.0 * r * r - 2.0 * r * r * r),
    }
}

/// A peak value of a curve and the first time it occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePeak {
    pub value: f64,
    /// s from the start of the curve.
    pub at: f64,
}

/// Largest acceleration of a classical curve and when it first occurs.
pub fn peak_accel_at(kind: CurveKind, v_b: f64, t_total: f64) -> CurvePeak {
    if t_total <= 0.0 {
        return CurvePeak {
            value: f64::INFINITY,
            at: 0.0,
        };
    }
    let tt = t_total;
    match kind {
        CurveKind::Sine => CurvePeak {
            value: std::f64::consts::PI / 2.0 * v_b / tt,
            at: tt / 2.0,
        },
        CurveKind::Triangular => CurvePeak {
            value: 2.0 * v_b / tt,
            at: tt / 2.0,
        },
        CurveKind::Trapezoid { n } => {
            let n = trapezoid_n(n);
            CurvePeak {
                value: n / (n - 1.0) * v_b / tt,
                at: tt / n,
            }
        }
        CurveKind::Parabolic => CurvePeak {
            value: 1.5 * v_b / tt,
            at: tt / 2.0,
        },
    }
}

/// Largest jerk magnitude of a classical curve and when it first occurs.
/// Every classical curve starts with its largest jerk: the sine and
/// parabolic jerks fall from their value at `t = 0`, and the triangular and
/// trapezoidal jerks are steps that begin at `t = 0`.
pub fn peak_jerk_at(kind: CurveKind, v_b: f64, t_total: f64) -> CurvePeak {
    if t_total <= 0.0 {
        return CurvePeak {
            value: f64::INFINITY,
            at: 0.0,
        };
    }
    let tt2 = t_total * t_total;
    let value = match kind {
        CurveKind::Sine => std::f64::consts::PI * std::f64::consts::PI / 2.0 * v_b / tt2,
        CurveKind::Triangular => 4.0 * v_b / tt2,
        CurveKind::Trapezoid { n } => {
            let n = trapezoid_n(n);
            n * n / (n - 1.0) * v_b / tt2
        }
        CurveKind::Parabolic => 6.0 * v_b / tt2,
    };
    CurvePeak {
        value: value.abs(),
        at: 0.0,
    }
}

/// Largest acceleration of a classical curve, m/s^2.
pub fn peak_accel(kind: CurveKind, v_b: f64, t_total: f64) -> f64 {
    peak_accel_at(kind, v_b, t_total).value
}

/// Largest jerk magnitude of a classical curve, m/s^3.
pub fn peak_jerk(kind: CurveKind, v_b: f64, t_total: f64) -> f64 {
    peak_jerk_at(kind, v_b, t_total).value
}

/// One gear's N = 4 trapezoid of the segmented curve (eq. 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrapezoidSegment {
    /// T_sk: when the ramp starts, s.
    pub start: f64,
    /// T_k: how long the ramp lasts, s.
    pub ramp: f64,
    /// a_kmax: the plateau acceleration, m/s^2.
    pub a_max: f64,
}

impl TrapezoidSegment {
    /// Speed this segment adds over its whole ramp: 0.75 a_kmax T_k (the
    /// plateau lasts T_k / 2, the two quarter-length flanks add T_k / 8 each).
    pub fn speed_gain(&self) -> f64 {
        0.75 * self.a_max * self.ramp
    }

    /// Time since the segment started, when that lies within its ramp.
    fn local(&self, t: f64) -> Option<f64> {
        let tau = t - self.start;
        (self.ramp > 0.0 && (0.0..=self.ramp).contains(&tau)).then_some(tau)
    }

    pub fn accel(&self, t: f64) -> f64 {
        let Some(tau) = self.local(t) else {
            return 0.0;
        };
        let q = self.ramp / 4.0;
        if tau <= q {
            self.a_max * tau / q
        } else if tau < self.ramp - q {
            self.a_max
        } else {
            self.a_max * (self.ramp - tau) / q
        }
    }

    pub fn jerk(&self, t: f64) -> f64 {
        let Some(tau) = self.local(t) else {
            return 0.0;
        };
        let q = self.ramp / 4.0;
        if tau < q {
            self.a_max / q
        } else if tau < self.ramp - q {
            0.0
        } else {
            -self.a_max / q
        }
    }

    /// Speed added by this segment up to time `t` (closed form), m/s.
    pub fn speed(&self, t: f64) -> f64 {
        let tau = t - self.start;
        if tau <= 0.0 || self.ramp <= 0.0 {
            return 0.0;
        }
        let tk = self.ramp;
        let a = self.a_max;
        if tau >= tk {
            self.speed_gain()
        } else if tau <= tk / 4.0 {
            2.0 * a * tau * tau / tk
        } else if tau < 0.75 * tk {
            a * tk / 8.0 + a * (tau - tk / 4.0)
        } else {
            let q = tk - tau;
            self.speed_gain() - 2.0 * a * q * q / tk
        }
    }
}

/// The paper's segmented curve: one trapezoid per gear, zero acceleration in
/// between (hold, then shift). The segments must not overlap; where they do,
/// their accelerations simply add, which is what the sum of eq. 5's pieces
/// means.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SegmentedCurve {
    pub segments: Vec<TrapezoidSegment>,
}

impl SegmentedCurve {
    pub fn accel(&self, t: f64) -> f64 {
        self.segments.iter().map(|s| s.accel(t)).sum()
    }

    pub fn jerk(&self, t: f64) -> f64 {
        self.segments.iter().map(|s| s.jerk(t)).sum()
    }

    /// Designed belt speed at `t`: the sum of every segment's gain so far.
    /// The curve ignores the speed lost during shifts (power is cut then),
    /// because it is the target the TCU follows, not the belt's response.
    pub fn speed(&self, t: f64) -> f64 {
        self.segments.iter().map(|s| s.speed(t)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const KINDS: [CurveKind; 5] = [
        CurveKind::Sine,
        CurveKind::Triangular,
        CurveKind::Trapezoid { n: 4 },
        CurveKind::Trapezoid { n: 6 },
        CurveKind::Parabolic,
    ];

    /// Composite Simpson quadrature of `f` over `[a, b]` with `n` (even)
    /// intervals; independent of the closed-form speeds it checks.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut sum = f(a) + f(b);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(a + i as f64 * h);
        }
        sum * h / 3.0
    }

    #[test]
    fn every_classical_curve_integrates_to_the_target_speed() {
        let (v_b, tt) = (4.32, 30.0);
        for kind in KINDS {
            let v = simpson(|t| classical_accel(kind, v_b, tt, t), 0.0, tt, 240_000);
            assert!((v - v_b).abs() < 1e-6 * v_b, "{kind:?}: {v}");
        }
    }

    #[test]
    fn closed_form_speed_matches_quadrature() {
        let (v_b, tt) = (3.0, 12.0);
        for kind in KINDS {
            for i in 0..=24 {
                let t = tt * i as f64 / 24.0;
                let q = simpson(|s| classical_accel(kind, v_b, tt, s), 0.0, t, 24_000);
                let c = classical_speed(kind, v_b, tt, t);
                assert!((q - c).abs() < 1e-6, "{kind:?} at {t}: {q} vs {c}");
            }
            assert_eq!(classical_speed(kind, v_b, tt, tt + 1.0), v_b);
            assert_eq!(classical_speed(kind, v_b, tt, -1.0), 0.0);
            assert_eq!(classical_accel(kind, v_b, tt, -0.1), 0.0);
            assert_eq!(classical_accel(kind, v_b, tt, tt + 0.1), 0.0);
        }
    }

    #[test]
    fn peak_values_follow_the_formulas() {
        let (v_b, tt) = (2.0, 8.0);
        let a_unit = v_b / tt;
        let j_unit = v_b / (tt * tt);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * b.abs().max(1.0);
        // Sine: the amplitude of (pi v_b / 2T) sin(pi t / T) and of its derivative.
        assert!(close(
            peak_accel(CurveKind::Sine, v_b, tt),
            PI / 2.0 * a_unit
        ));
        assert!(close(
            peak_jerk(CurveKind::Sine, v_b, tt),
            PI * PI / 2.0 * j_unit
        ));
        // Triangular: 4 v_b t / T^2 at t = T/2, slope 4 v_b / T^2.
        assert!(close(
            peak_accel(CurveKind::Triangular, v_b, tt),
            2.0 * a_unit
        ));
        assert!(close(
            peak_jerk(CurveKind::Triangular, v_b, tt),
            4.0 * j_unit
        ));
        // Trapezoid: plateau N v_b / ((N-1) T), slope N^2 v_b / ((N-1) T^2).
        for n in [4u32, 5, 6, 10] {
            let nf = f64::from(n);
            let kind = CurveKind::Trapezoid { n };
            assert!(close(peak_accel(kind, v_b, tt), nf / (nf - 1.0) * a_unit));
            assert!(close(
                peak_jerk(kind, v_b, tt),
                nf * nf / (nf - 1.0) * j_unit
            ));
            assert!(close(peak_accel_at(kind, v_b, tt).at, tt / nf));
        }
        assert!(close(
            peak_accel(CurveKind::Trapezoid { n: 4 }, v_b, tt),
            4.0 / 3.0 * a_unit
        ));
        assert!(close(
            peak_jerk(CurveKind::Trapezoid { n: 4 }, v_b, tt),
            16.0 / 3.0 * j_unit
        ));
        // Parabolic: 6 v_b (t/T^2 - t^2/T^3) peaks at T/2 with 1.5 v_b / T.
        assert!(close(
            peak_accel(CurveKind::Parabolic, v_b, tt),
            1.5 * a_unit
        ));
        assert!(close(
            peak_jerk(CurveKind::Parabolic, v_b, tt),
            6.0 * j_unit
        ));
        // The peaks are really attained by the curves where they say.
        for kind in KINDS {
            let p = peak_accel_at(kind, v_b, tt);
            assert!(
                close(classical_accel(kind, v_b, tt, p.at), p.value),
                "{kind:?}"
            );
            let j = peak_jerk_at(kind, v_b, tt);
            assert!(close(classical_jerk(kind, v_b, tt, j.at).abs(), j.value));
            // No sample of the curve exceeds its stated peak.
            for i in 0..=1000 {
                let t = tt * i as f64 / 1000.0;
                assert!(classical_accel(kind, v_b, tt, t) <= p.value * (1.0 + 1e-12));
                assert!(classical_jerk(kind, v_b, tt, t).abs() <= j.value * (1.0 + 1e-12));
            }
        }
    }

    /// Sorts curves by a peak value, largest first.
    fn ranking(kinds: &[CurveKind], peak: impl Fn(CurveKind) -> f64) -> Vec<CurveKind> {
        let mut v = kinds.to_vec();
        v.sort_by(|a, b| peak(*b).total_cmp(&peak(*a)));
        v
    }

    #[test]
    fn rankings_match_the_paper() {
        let (v_b, tt) = (4.32, 20.0);
        for n in [4u32, 5, 6, 8] {
            let trap = CurveKind::Trapezoid { n };
            let kinds = [
                CurveKind::Sine,
                CurveKind::Triangular,
                trap,
                CurveKind::Parabolic,
            ];
            // Peak acceleration: triangular, sine, parabolic, trapezoidal.
            assert_eq!(
                ranking(&kinds, |k| peak_accel(k, v_b, tt)),
                vec![
                    CurveKind::Triangular,
                    CurveKind::Sine,
                    CurveKind::Parabolic,
                    trap
                ]
            );
            // Peak jerk: N = 4 parabolic first, N > 4 trapezoidal first.
            let expected = if n == 4 {
                vec![
                    CurveKind::Parabolic,
                    trap,
                    CurveKind::Sine,
                    CurveKind::Triangular,
                ]
            } else {
                vec![
                    trap,
                    CurveKind::Parabolic,
                    CurveKind::Sine,
                    CurveKind::Triangular,
                ]
            };
            assert_eq!(
                ranking(&kinds, |k| peak_jerk(k, v_b, tt)),
                expected,
                "N = {n}"
            );
        }
    }

    #[test]
    fn jerk_is_the_derivative_of_acceleration_away_from_kinks() {
        let (v_b, tt) = (1.5, 10.0);
        let h = 1e-6;
        for kind in KINDS {
            let kinks: Vec<f64> = match kind {
                CurveKind::Triangular => vec![tt / 2.0],
                CurveKind::Trapezoid { n } => {
                    vec![tt / f64::from(n), tt - tt / f64::from(n)]
                }
                CurveKind::Sine | CurveKind::Parabolic => vec![],
            };
            for i in 1..200 {
                let t = tt * i as f64 / 200.0 + 0.0123;
                if t >= tt - 2.0 * h || kinks.iter().any(|k| (t - k).abs() < 1e-3) {
                    continue;
                }
                let d = (classical_accel(kind, v_b, tt, t + h)
                    - classical_accel(kind, v_b, tt, t - h))
                    / (2.0 * h);
                let j = classical_jerk(kind, v_b, tt, t);
                assert!((d - j).abs() < 1e-5, "{kind:?} at {t}: {d} vs {j}");
            }
        }
    }

    #[test]
    fn segmented_curve_gains_three_quarters_of_a_max_times_ramp() {
        // The paper's gear 1 (4 s ramp, 0.18 m/s^2) and a later gear.
        let curve = SegmentedCurve {
            segments: vec![
                TrapezoidSegment {
                    start: 0.0,
                    ramp: 4.0,
                    a_max: 0.18,
                },
                TrapezoidSegment {
                    start: 9.9,
                    ramp: 6.0,
                    a_max: 0.1,
                },
            ],
        };
        let total = 0.75 * 0.18 * 4.0 + 0.75 * 0.1 * 6.0;
        let q = simpson(|t| curve.accel(t), 0.0, 20.0, 400_000);
        assert!((q - total).abs() < 1e-6, "{q}");
        assert!((curve.speed(30.0) - total).abs() < 1e-12);
        for i in 0..=200 {
            let t = 20.0 * i as f64 / 200.0;
            let q = simpson(|s| curve.accel(s), 0.0, t, 20_000);
            assert!((q - curve.speed(t)).abs() < 1e-6, "at {t}");
        }
        // Between the segments (hold and shift) nothing accelerates.
        assert_eq!(curve.accel(6.0), 0.0);
        assert_eq!(curve.jerk(6.0), 0.0);
        // Plateau and flank slopes of eq. 5.
        assert!((curve.accel(2.0) - 0.18).abs() < 1e-15);
        assert!((curve.jerk(0.5) - 4.0 * 0.18 / 4.0).abs() < 1e-15);
        assert!((curve.jerk(3.5) + 4.0 * 0.18 / 4.0).abs() < 1e-15);
        let h = 1e-6;
        for t in [0.3, 2.2, 3.6, 10.5, 13.0, 15.2] {
            let d = (curve.accel(t + h) - curve.accel(t - h)) / (2.0 * h);
            assert!((d - curve.jerk(t)).abs() < 1e-6, "at {t}");
        }
    }
}

//! The belt element's law: a tension-only Kelvin-Voigt element (docs/model.md,
//! "A belt that goes slack").
//!
//! A belt cannot push, so an element whose stretch falls below zero goes
//! slack and carries no tension. The corner of `max(k s, 0)` is smoothed over
//! a small stretch `delta` so that the right-hand side and its analytic
//! Jacobian stay continuous (CVODE's Newton iteration and error control need
//! both). With `u = (s + delta/2) / delta` clamped to `[0, 1]`:
//!
//! ```text
//! phi(s)  = 0 (u = 0),  delta (u^3 - u^4/2) (0 < u < 1),  s (u = 1)    elastic stretch
//! psi(s)  = phi'(s) = 3u^2 - 2u^3                                     smooth step 0 -> 1
//! U(s)    = k int phi = k delta^2 (u^4/4 - u^5/10),  k s^2/2 + k delta^2/40 above the band
//! E       = k phi(s)                                                   elastic tension
//! V       = c psi(s) r                       (r >= 0)                 damper tension
//!         = -E tanh(c psi(s) |r| / E)        (r < 0)
//! T       = E + V >= 0
//! ```
//!
//! Above the band (`s >= delta/2`, tension at least `k delta / 2`) the law is
//! the linear Kelvin-Voigt element exactly, except that a damper shortening
//! faster than the spring can follow cannot push: its force saturates at the
//! elastic tension, smoothly (`tanh`, which agrees with the linear damper to
//! third order in `c r / E`). `U` is the exact integral of the elastic
//! tension, so the power into an element `T r = U'(s) r + V r` splits into a
//! stored part and a dissipated part `V r`, which is `>= 0` in both branches:
//! a slack element neither stores nor dissipates energy wrongly, and the
//! energy balance closes with `U` as the stored energy.

/// The smoothing width as a stretch, m: the tension width `slack_smoothing`
/// (N) divided by the element's stiffness, so every element leaves the
/// linear law at the same tension, `slack_smoothing / 2`.
pub fn smoothing_stretch(tension_width: f64, stiffness: f64) -> f64 {
    tension_width / stiffness
}

/// `u`, the position in the smoothing band, clamped to `[0, 1]`.
fn band(s: f64, delta: f64) -> f64 {
    ((s + 0.5 * delta) / delta).clamp(0.0, 1.0)
}

/// `(phi, psi, psi')`: the elastic stretch, its slope and the slope's slope.
#[inline]
pub fn elastic(s: f64, delta: f64) -> (f64, f64, f64) {
    if s >= 0.5 * delta {
        return (s, 1.0, 0.0);
    }
    if s <= -0.5 * delta {
        return (0.0, 0.0, 0.0);
    }
    let u = band(s, delta);
    (
        delta * (u * u * u - 0.5 * u * u * u * u),
        u * u * (3.0 - 2.0 * u),
        6.0 * u * (1.0 - u) / delta,
    )
}

/// The stretch at which the elastic tension is `tension`, m (the inverse of
/// `k phi`; used for the pre-extension at rest). A tension of zero or less
/// gives the lower edge of the band: the element hangs just slack.
pub fn stretch_for_tension(tension: f64, stiffness: f64, delta: f64) -> f64 {
    let target = tension / stiffness;
    if target >= 0.5 * delta {
        return target;
    }
    if target <= 0.0 {
        return -0.5 * delta;
    }
    // phi is strictly increasing inside the band: bisection to roundoff.
    let (mut lo, mut hi) = (-0.5 * delta, 0.5 * delta);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if elastic(mid, delta).0 < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The element's stored elastic energy `U(s)`, J: the exact integral of its
/// elastic tension from the fully slack state.
pub fn stored_energy(s: f64, stiffness: f64, delta: f64) -> f64 {
    if s >= 0.5 * delta {
        return stiffness * (0.5 * s * s + delta * delta / 40.0);
    }
    let u = band(s, delta);
    let u4 = u * u * u * u;
    stiffness * delta * delta * (0.25 * u4 - 0.1 * u4 * u)
}

/// One element's tension and its partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementForce {
    /// Tension T = E + V, N (never negative).
    pub tension: f64,
    /// Power the damper dissipates, V r, W (never negative).
    pub dissipation: f64,
    /// dT/ds, N/m.
    pub by_stretch: f64,
    /// dT/dr, N*s/m.
    pub by_rate: f64,
}

/// The law at stretch `s` and stretch rate `r` for stiffness `k`, damping
/// `c` and smoothing stretch `delta`.
#[inline(always)]
pub fn force(s: f64, r: f64, k: f64, c: f64, delta: f64) -> ElementForce {
    let (phi, psi, dpsi) = elastic(s, delta);
    let e = k * phi;
    let de = k * psi;
    if r >= 0.0 {
        let v = c * psi * r;
        return ElementForce {
            tension: e + v,
            dissipation: v * r,
            by_stretch: de + c * dpsi * r,
            by_rate: c * psi,
        };
    }
    if e <= 0.0 || c == 0.0 || psi == 0.0 {
        return ElementForce {
            tension: e,
            dissipation: 0.0,
            by_stretch: de,
            by_rate: 0.0,
        };
    }
    // Shortening: V = -E tanh(z), z = -c psi r / E >= 0.
    let z = -c * psi * r / e;
    let th = conv_model::resistance::small_argument_tanh(z);
    let sech2 = 1.0 - th * th;
    let v = -e * th;
    // dz/ds = -c r (psi' E - psi E') / E^2.
    let dz_ds = -c * r * (dpsi * e - psi * de) / (e * e);
    ElementForce {
        tension: e + v,
        dissipation: v * r,
        by_stretch: de - de * th - e * sech2 * dz_ds,
        by_rate: c * psi * sech2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 2.0e6;
    const C: f64 = 3.0e5;
    const DELTA: f64 = 1.0e-4;

    /// The elastic tension is the derivative of the stored energy, at every
    /// stretch across the band (central differences).
    #[test]
    fn stored_energy_is_the_integral_of_the_elastic_tension() {
        for i in -30..=30 {
            let s = i as f64 * DELTA / 20.0;
            let h = DELTA * 1e-4;
            let numeric =
                (stored_energy(s + h, K, DELTA) - stored_energy(s - h, K, DELTA)) / (2.0 * h);
            let exact = K * elastic(s, DELTA).0;
            assert!(
                (numeric - exact).abs() <= 1e-6 * K * DELTA,
                "s {s}: dU/ds {numeric} vs k phi {exact}"
            );
        }
    }

    /// Tension never negative, dissipation never negative, and the partial
    /// derivatives agree with central differences, on a grid through the band
    /// and through r = 0 in both directions.
    #[test]
    fn tension_only_dissipative_and_differentiable() {
        for i in -30..=30 {
            for j in -20..=20 {
                let s = i as f64 * DELTA / 20.0 + 1e-9;
                let r = j as f64 * 1e-3 + 1e-7;
                let f = force(s, r, K, C, DELTA);
                assert!(f.tension >= 0.0, "s {s} r {r}: {f:?}");
                assert!(f.dissipation >= 0.0, "s {s} r {r}: {f:?}");
                let hs = DELTA * 1e-6;
                let hr = 1e-9;
                let ds = (force(s + hs, r, K, C, DELTA).tension
                    - force(s - hs, r, K, C, DELTA).tension)
                    / (2.0 * hs);
                let dr = (force(s, r + hr, K, C, DELTA).tension
                    - force(s, r - hr, K, C, DELTA).tension)
                    / (2.0 * hr);
                assert!(
                    (ds - f.by_stretch).abs() <= 1e-4 * K,
                    "s {s} r {r}: {ds} {f:?}"
                );
                assert!(
                    (dr - f.by_rate).abs() <= 1e-4 * C,
                    "s {s} r {r}: {dr} {f:?}"
                );
            }
        }
    }

    /// Above the band the element is the linear Kelvin-Voigt element while it
    /// lengthens: T = k s + c r.
    #[test]
    fn above_the_band_the_law_is_linear() {
        let f = force(10.0 * DELTA, 0.01, K, C, DELTA);
        assert_eq!(f.tension, K * 10.0 * DELTA + C * 0.01);
        assert_eq!(f.dissipation, C * 0.01 * 0.01);
    }

    /// The pre-extension inverts the elastic law inside the band too.
    #[test]
    fn stretch_for_tension_inverts_the_elastic_law() {
        for t in [1.0, 10.0, 50.0, 99.0, 100.0, 1000.0] {
            let s = stretch_for_tension(t, K, DELTA);
            assert!(
                (K * elastic(s, DELTA).0 - t).abs() <= 1e-9 * t.max(1.0),
                "{t}"
            );
        }
    }
}

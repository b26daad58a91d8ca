//! The loose side of a drive pulley when the drive's force rises faster than
//! the take-up can answer (used by `conv::design::pulley_slip`).
//!
//! Quasi-statics spreads a drive's force over the loop at once: the take-up
//! holds its element, and the loose side follows from the loop's balance.
//! But the take-up learns of a change at the pulley only when the tension
//! wave it starts has run along the loose strand to the take-up and its
//! answer has run back, `t_relief = 2 sum sqrt(m_j / k_j)` over the elements
//! between them (a wave crosses an element of mass `m_j` and stiffness `k_j`
//! in `sqrt(m_j / k_j)`: `L / c` with `c = sqrt(EA / m')`). A force that
//! rises by `dF` in less than that is taken, until the answer comes, from
//! the belt next to the pulley: the pulley's speed change sends a tension
//! wave into each strand, and each strand's tension changes by its
//! impedance `Z = sqrt(EA m')` times the speed change, so the loose side
//! gives up the part `Z_l / (Z_l + Z_t)` of `dF` and the tight side takes
//! the rest (a loaded loose strand, heavier, gives more). The estimate the
//! check uses:
//!
//! `F_2,wave = F_2,before - dF Z_l / (Z_l + Z_t)`,
//! `F_2 = F_2,qs - w max(0, F_2,qs - F_2,wave)`,
//! `w = min(1, t_relief / t_rise)`,
//!
//! with `F_2,qs` the quasi-static loose side at the judged moment,
//! `F_2,before` the loose side before the rise (the loop at rest before
//! gear 1 or a curve; coasting with every drive's torque interrupted during
//! a shift) and `t_rise` the time the force takes to rise: a quarter of the
//! ramp for a segmented gear (eq. 5: the plateau begins at `T_k / 4`), the
//! time to the peak acceleration for a curve. A slow rise (`w` near 0) keeps
//! the statics; a rise faster than the relief gets the whole drop. A fixed
//! take-up holds no tension anywhere: the answer is the wave's return round
//! the whole loop to the pulley's tight side. A drive pulley on the way is
//! counted as belt (a speed-held pulley reflects the wave rather than
//! answering it, so the relief is, if anything, later).
//!
//! In the lumped ring an element of stiffness `k_j` from the pulley to the
//! centre of the first unit (of mass `m_u`) is half a unit long, so
//! `EA m' = (k_j / 2) m_u`.
//!
//! Generated seed 7696 (a tail drive 1.37 km from its gravity take-up, a
//! 0.79 s ramp after a 1.5 s shift, its loose strand the loaded carry
//! strand): the run's loose side fell by 0.60 of the drive's force rise;
//! `Z_l / (Z_l + Z_t)` = 0.62 (docs/design-checks.md).

use crate::ring::{NodeKind, Ring};
use conv_sema::scenario::TakeUp;

/// What the belt does before a judged moment's force rise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Before {
    /// At rest: gear 1's ramp, a curve start.
    Rest,
    /// Coasting at `accel` (m/s^2, negative when it slows) with every
    /// drive's torque interrupted: a shift's neutral.
    Coasting { accel: f64 },
}

/// How fast a judged moment's drive forces rise, and from what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceRise {
    /// s: a quarter of the ramp (segmented), the time to the peak
    /// acceleration (curve).
    pub rise_time: f64,
    pub before: Before,
    /// The factor on the belt's inertia (`modal::peak_force_ratio`, at
    /// least 1): the judged point's acceleration is `load_factor` times the
    /// commanded `accel`.
    pub load_factor: f64,
    /// The commanded acceleration at the moment, m/s^2.
    pub accel: f64,
}

/// A fast rise's bound on one drive's loose side, with its inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LooseSideDrop {
    /// The quasi-static loose side at the judged moment, N.
    pub quasi_static: f64,
    /// The loose side before the rise, N.
    pub before: f64,
    /// The drive's force rise dF, N.
    pub force_rise: f64,
    /// `Z_l / (Z_l + Z_t)`: the loose side's part of a fast rise.
    pub loose_part: f64,
    /// The take-up's answer time `t_relief`, s.
    pub relief_time: f64,
    pub rise_time: f64,
}

impl LooseSideDrop {
    /// `w = min(1, t_relief / t_rise)`.
    pub fn weight(&self) -> f64 {
        if self.rise_time > 0.0 {
            (self.relief_time / self.rise_time).min(1.0)
        } else {
            1.0
        }
    }

    /// `F_2,wave`, N: the loose side a rise faster than the relief leaves.
    pub fn wave(&self) -> f64 {
        self.before - self.loose_part * self.force_rise
    }

    /// The loose side the check judges, N (see the module documentation);
    /// never above the quasi-static value.
    pub fn loose(&self) -> f64 {
        let drop = (self.quasi_static - self.wave()).max(0.0);
        self.quasi_static - self.weight() * drop
    }
}

/// `Z_l / (Z_l + Z_t)` at drive pulley `node`: the loose side (element
/// `node - 1`, downstream) and the tight side (element `node`), each
/// `Z^2 = EA m'`; 1/2 where neither side has an impedance.
pub fn loose_part(ring: &Ring, node: usize) -> f64 {
    let n = ring.elements.len();
    if n == 0 {
        return 0.5;
    }
    let impedance = |j: usize| {
        let e = &ring.elements[j];
        let far = if e.from == node { e.to } else { e.from };
        let far = &ring.nodes[far];
        // From the pulley to a unit's centre the element is half a unit
        // long; between two pulleys (a segment without units) it is the
        // whole segment, whose mass the far pulley's stands in for.
        let half = matches!(far.kind, NodeKind::Unit { .. });
        let k = if half { 0.5 * e.stiffness } else { e.stiffness };
        (k * far.mass).max(0.0).sqrt()
    };
    let (loose, tight) = (impedance((node + n - 1) % n), impedance(node % n));
    if loose + tight > 0.0 {
        loose / (loose + tight)
    } else {
        0.5
    }
}

/// The time the take-up's answer takes to reach drive pulley `node`'s
/// loose side, s: twice the wave's travel over the elements from the
/// pulley's loose side (element `node - 1`, downstream) up to the take-up
/// element, whose tension the take-up holds (0 when the loose side is the
/// take-up's element). A fixed take-up (or a ring without a take-up
/// element) holds no tension: the wave runs round the loop to the pulley's
/// tight side (element `node`) once.
pub fn relief_time(ring: &Ring, node: usize, take_up: &TakeUp) -> f64 {
    let n = ring.elements.len();
    if n == 0 {
        return 0.0;
    }
    let crossing = |j: usize| {
        let e = &ring.elements[j];
        let mass = 0.5 * (ring.nodes[e.from].mass + ring.nodes[e.to].mass);
        if e.stiffness > 0.0 {
            (mass / e.stiffness).sqrt()
        } else {
            f64::INFINITY
        }
    };
    let holds = match take_up {
        TakeUp::Gravity { .. } | TakeUp::Winch { .. } => ring.take_up_element,
        TakeUp::Fixed { .. } => None,
    };
    let mut travel = 0.0;
    for step in 1..=n {
        let j = (node + n - step) % n;
        if Some(j) == holds {
            return 2.0 * travel;
        }
        travel += crossing(j);
    }
    travel
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drop(quasi_static: f64, before: f64, force_rise: f64, relief: f64, rise: f64) -> f64 {
        LooseSideDrop {
            quasi_static,
            before,
            force_rise,
            loose_part: 0.5,
            relief_time: relief,
            rise_time: rise,
        }
        .loose()
    }

    #[test]
    fn a_rise_faster_than_the_relief_gives_the_wave_split() {
        // 42 kN before, 36 kN of rise split evenly: 42 - 18 = 24 kN.
        assert_eq!(drop(35e3, 42e3, 36e3, 1.6, 0.2), 24e3);
    }

    #[test]
    fn a_slow_rise_keeps_the_statics_in_proportion() {
        // Relief a quarter of the rise: a quarter of the 11 kN below statics.
        assert_eq!(drop(35e3, 42e3, 36e3, 1.0, 4.0), 35e3 - 0.25 * 11e3);
    }

    #[test]
    fn the_bound_is_never_above_the_statics() {
        // A loose side that would stay above the statics keeps them.
        assert_eq!(drop(30e3, 60e3, 10e3, 2.0, 0.1), 30e3);
    }
}

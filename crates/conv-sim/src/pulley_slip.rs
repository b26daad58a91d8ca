//! The belt on a drive pulley: its own speed, gripped by a regularised
//! Coulomb law (docs/model.md, "Drive-pulley slip").
//!
//! The belt lying on the pulley is a body of its own (the wrap mass `m_w`;
//! its states are the slip `s`, `u` against the rim: `layout`). The pulley
//! passes it the friction force
//!
//! ```text
//! F_grip = F_cap tanh(u / v_c),   u = v_rim - v_w,
//! F_cap  = F_slack (e^(mu alpha) - 1)      (eq. 14, PulleyParams::slip_capacity)
//! ```
//!
//! with `F_slack` the smaller of the two side tensions (the loose side while
//! the pulley drives, the tight side's role swaps when it brakes). The law's
//! slope at zero slip is the creep coefficient `F_cap / v_c`, finite, so the
//! Jacobian stays finite; far from zero slip it is Coulomb friction at the
//! Euler-Eytelwein capacity. While the pulley grips, the belt creeps at
//! `u = v_c artanh(F / F_cap)`, of the order of `v_c`; when the required
//! force exceeds the capacity, `u` grows without bound and the belt slips.
//! The heat `F_grip u = F_cap tanh(u / v_c) u` is never negative, term by
//! term in floating point (`F_cap >= 0`, and tanh keeps the sign of its
//! argument).
//!
//! One `PulleyGrip` belongs to each drive pulley; it knows nothing of the
//! drive chain behind it, which sees `F_grip` as its belt load.

use conv_model::drive::PulleyParams;
use conv_model::ring::{NodeKind, Ring};

/// While the slip speed stays below this many creep speeds, the pulley
/// grips: the friction law then passes at most tanh(3) = 99.5 % of the
/// capacity, so the belt still follows the rim. Beyond it the belt slips, and
/// the built-in verdict "no slip on the drive pulley" fails.
pub const GRIP_LIMIT_IN_CREEP_SPEEDS: f64 = 3.0;

/// When the segment lengths are not given the belt's mass per metre is not
/// known: the wrap then gets this share of the neighbouring unit's mass on
/// the side the belt runs onto the pulley. The wrap mass only sets how fast
/// the belt on the pulley follows the rim while it grips (time constant
/// `m_w v_c / F_cap`) and what little mass it adds; a hundredth of a unit is
/// the order of the belt really lying on a pulley: a 61 kg/m belt on a half
/// turn of 0.5 m radius is 96 kg, against the 5,788 kg return units of the
/// paper's conveyor (which gives no lengths: its wrap gets 58 kg).
pub const WRAP_SHARE_OF_UNIT: f64 = 0.01;

/// The friction coupling of one drive pulley with the belt on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulleyGrip {
    pub pulley: PulleyParams,
    /// m_w, the mass of the belt lying on the pulley, kg.
    pub wrap_mass: f64,
}

/// The friction force and its partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Grip {
    /// F_grip, N: on the belt in its direction of travel, and its reaction
    /// on the pulley rim.
    pub force: f64,
    /// F_cap, N.
    pub capacity: f64,
    /// d F_grip / d F_tight (the element that leaves the pulley).
    pub d_tight: f64,
    /// d F_grip / d F_loose (the element that runs onto the pulley).
    pub d_loose: f64,
    /// d F_grip / d u, N*s/m (the creep coefficient at zero slip).
    pub d_slip: f64,
}

impl PulleyGrip {
    /// The grip of drive pulley node `node` of `ring`; `pulley` is that
    /// drive's pulley. The wrap mass is the belt's mass per metre on the
    /// side that runs onto the pulley (its unit's lifted mass over the
    /// unit's length) times the arc `r_d alpha`; without segment lengths,
    /// `WRAP_SHARE_OF_UNIT` of that unit's mass.
    pub fn new(ring: &Ring, node: usize, pulley: PulleyParams) -> PulleyGrip {
        let n = ring.len();
        let onto = (node + n - 1) % n;
        let neighbour = &ring.nodes[onto];
        // The element between the unit and the pulley is half a unit long.
        let unit_length = match neighbour.kind {
            NodeKind::Unit { .. } => ring.elements[onto].length.map(|l| 2.0 * l),
            _ => None,
        };
        let arc = pulley.radius * pulley.wrap;
        let wrap_mass = match unit_length {
            Some(length) if length > 0.0 => neighbour.lifted_mass / length * arc,
            _ => WRAP_SHARE_OF_UNIT * neighbour.mass,
        };
        // A ring whose neighbour has no mass still needs an inertia for the
        // belt on the pulley; the runnable checks refuse massless units, so
        // this only guards hand-built rings.
        let wrap_mass = if wrap_mass > 0.0 {
            wrap_mass
        } else {
            WRAP_SHARE_OF_UNIT * ring.total_mass().max(1.0) / n as f64
        };
        PulleyGrip { pulley, wrap_mass }
    }

    /// The friction force at side tensions `tight` (the element leaving the
    /// pulley) and `loose` (the element running onto it) and slip speed
    /// `slip = v_rim - v_w`, m/s.
    pub fn grip(&self, tight: f64, loose: f64, slip: f64) -> Grip {
        let v_c = self.pulley.creep_speed;
        let slack = tight.min(loose);
        let capacity = self.pulley.slip_capacity(slack);
        // d F_cap / d F_slack: e^(mu alpha) - 1 while the slack side pulls.
        let d_capacity = if slack > 0.0 {
            self.pulley.slip_capacity(1.0)
        } else {
            0.0
        };
        let th = conv_model::resistance::saturating_tanh(slip / v_c);
        let force = capacity * th;
        let (d_tight, d_loose) = if tight < loose {
            (d_capacity * th, 0.0)
        } else {
            (0.0, d_capacity * th)
        };
        Grip {
            force,
            capacity,
            d_tight,
            d_loose,
            d_slip: capacity * (1.0 - th * th) / v_c,
        }
    }

    /// The friction's heat rate, W: `F_grip u >= 0`.
    pub fn heat(grip: &Grip, slip: f64) -> f64 {
        grip.force * slip
    }

    /// Whether a slip speed means the belt slips rather than creeps.
    pub fn slipping(&self, slip: f64) -> bool {
        slips(slip, self.pulley.creep_speed)
    }
}

/// Whether slip speed `slip` on a pulley of creep speed `creep_speed` is a
/// slip rather than creep (`GRIP_LIMIT_IN_CREEP_SPEEDS`).
pub fn slips(slip: f64, creep_speed: f64) -> bool {
    slip.abs() > GRIP_LIMIT_IN_CREEP_SPEEDS * creep_speed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grip() -> PulleyGrip {
        PulleyGrip {
            pulley: PulleyParams {
                radius: 0.5,
                wrap: std::f64::consts::PI,
                friction: 0.35,
                inertia: 0.0,
                creep_speed: 1e-3,
            },
            wrap_mass: 50.0,
        }
    }

    #[test]
    fn the_law_saturates_at_the_euler_eytelwein_capacity() {
        let g = grip();
        let loose = 30_000.0;
        let capacity = loose * ((0.35 * std::f64::consts::PI).exp() - 1.0);
        let far = g.grip(2.0 * loose, loose, 1.0);
        assert!((far.force - capacity).abs() < 1e-9 * capacity);
        assert_eq!(g.grip(2.0 * loose, loose, 0.0).force, 0.0);
        // The slope at zero slip is the documented creep coefficient.
        let at_zero = g.grip(2.0 * loose, loose, 0.0);
        assert!((at_zero.d_slip - capacity / 1e-3).abs() < 1e-6 * capacity);
        // Braking: the roles of the sides swap, the force changes sign.
        let braking = g.grip(loose, 2.0 * loose, -1.0);
        assert!((braking.force + capacity).abs() < 1e-9 * capacity);
        assert_eq!(g.grip(-5.0, loose, 1.0).force, 0.0);
    }

    #[test]
    fn derivatives_match_differences() {
        let g = grip();
        let (tight, loose, slip) = (70_000.0, 30_000.0, 1.3e-3);
        let at = g.grip(tight, loose, slip);
        let h = 1e-3;
        let dl = (g.grip(tight, loose + h, slip).force - g.grip(tight, loose - h, slip).force)
            / (2.0 * h);
        let hs = 1e-8;
        let ds = (g.grip(tight, loose, slip + hs).force - g.grip(tight, loose, slip - hs).force)
            / (2.0 * hs);
        assert!((at.d_loose - dl).abs() < 1e-6 * dl.abs());
        assert!((at.d_slip - ds).abs() < 1e-5 * ds.abs());
        assert_eq!(at.d_tight, 0.0);
        for u in [-2.0, -1e-3, 0.0, 1e-4, 3.0] {
            assert!(PulleyGrip::heat(&g.grip(tight, loose, u), u) >= 0.0);
        }
    }
}

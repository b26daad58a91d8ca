//! The second law at every output: every loss the model integrates is a
//! dissipation and must not be negative. A negative rate is not a property of
//! the scenario but a defect of the model or its event logic (as the clutch
//! that once transmitted torque against its slip), so it fails the run with
//! an internal error that names the quantity, the time and the phase, instead
//! of leaving a silent number in the energy balance.
//!
//! The bounds allow only what the construction cannot exclude:
//!
//! * belt damping `sum V_j r_j` (the tension-only element's damper force
//!   times its rate, `c_j psi r_j^2` or `E_j tanh(.) |r_j|`: `element_law`),
//!   resistance `sum F_r,i tanh(v_i/v_s) v_i`
//!   and the drive losses (`C_i w_i^2 + C_o w_o^2`, and the mesh and reducer
//!   losses, each a product whose factors have one sign by construction: see
//!   `Model::directed_efficiency`) are non-negative in floating point, term by
//!   term, so their bound is 0; so is the drive pulley's slip heat
//!   `F_cap tanh(u / v_c) u` (`pulley_slip`), with `F_cap >= 0`;
//! * the clutch heat `T_c (w_m - w_i)` has the sign of `slip_dir (w_m - w_i)`,
//!   which the run keeps non-negative (`run::align_slip_direction`) but can
//!   only resolve to the solver's accuracy: the slip is the difference of two
//!   speeds each known to its absolute tolerance, so a slip within
//!   `Model::slip_resolution` of zero has no reliable sign. The bound is
//!   `|T_c| * slip_resolution`. A slip that starts at zero and grows against
//!   `slip_dir` is no root the solver can see: in the release the ideal
//!   clutch stays stuck under its falling torque ramp, which starts above
//!   the torque held, and breaks away at a zero crossing in the direction of
//!   the torque needed; and while a slip that started from zero is within the
//!   resolution its lock root is shifted by the resolution
//!   (`Mode::leaving_lock`), so a slip growing against `slip_dir` is a root;
//! * the energy of an event is a kinetic-energy difference: a lock-up's
//!   speed alignment `1/2 J (w_before^2 - w_after^2)`, whose bound is
//!   `J |w| * slip_resolution` for the same reason, or the synchroniser's
//!   impact, written as `1/2 J_red w_rel^2` and so never negative
//!   (`synchroniser::impact`).

use conv_model::programme::PhaseKind;

/// The rates of the energy quadratures at one output, W.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossRates {
    pub clutch_heat: f64,
    pub drive_losses: f64,
    pub belt_damping: f64,
    pub resistance: f64,
    /// The drive pulley's friction heat `F_grip u` (`pulley_slip`).
    pub pulley_slip_heat: f64,
}

/// A loss found negative beyond its roundoff bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// What was negative, as the summary names it.
    pub quantity: &'static str,
    /// s.
    pub t: f64,
    pub phase: PhaseKind,
    /// The value (W for a rate, J for an event).
    pub value: f64,
    /// The roundoff bound it fell below (as a positive number).
    pub bound: f64,
}

/// Checks one output's loss rates; `clutch_bound` is `|T_c| *
/// slip_resolution`, W.
pub fn check_rates(
    rates: &LossRates,
    clutch_bound: f64,
    t: f64,
    phase: PhaseKind,
) -> Result<(), Violation> {
    let checks = [
        ("clutch heat rate", rates.clutch_heat, clutch_bound),
        ("drive loss rate", rates.drive_losses, 0.0),
        ("belt damping rate", rates.belt_damping, 0.0),
        ("resistance power", rates.resistance, 0.0),
        ("pulley slip heat rate", rates.pulley_slip_heat, 0.0),
    ];
    for (quantity, value, bound) in checks {
        // A NaN is no loss either.
        if value.is_nan() || value < -bound {
            return Err(Violation {
                quantity,
                t,
                phase,
                value,
                bound,
            });
        }
    }
    Ok(())
}

/// Checks the energy an event removed (J; positive is dissipated).
pub fn check_event(
    quantity: &'static str,
    energy: f64,
    bound: f64,
    t: f64,
    phase: PhaseKind,
) -> Result<(), Violation> {
    if energy >= -bound {
        Ok(())
    } else {
        Err(Violation {
            quantity,
            t,
            phase,
            value: energy,
            bound,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_negative_rate_is_named_and_roundoff_is_allowed() {
        let mut rates = LossRates {
            clutch_heat: -1e-3,
            ..LossRates::default()
        };
        assert!(check_rates(&rates, 1e-2, 1.0, PhaseKind::Ramp).is_ok());
        let v = check_rates(&rates, 1e-4, 2.5, PhaseKind::Touch).unwrap_err();
        assert_eq!(v.quantity, "clutch heat rate");
        assert_eq!((v.t, v.phase), (2.5, PhaseKind::Touch));
        rates.clutch_heat = 0.0;
        rates.drive_losses = -1e-12;
        let v = check_rates(&rates, 1.0, 0.0, PhaseKind::Hold).unwrap_err();
        assert_eq!(v.quantity, "drive loss rate");
        rates.drive_losses = f64::NAN;
        assert!(check_rates(&rates, 1.0, 0.0, PhaseKind::Hold).is_err());
        assert!(check_event("synchroniser energy", -2.0, 1.0, 0.0, PhaseKind::CloseGap).is_err());
    }
}

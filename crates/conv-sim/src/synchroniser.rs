//! The synchroniser of an AMT as what it is: a friction coupling that brings
//! the input shaft and the output side to one speed in the new gear before
//! the gear engages. Its action is short against every time constant of the
//! drive, so it is taken as an instantaneous plastic impact between the input
//! shaft (J_i, reflected through the new gear as J_i i_g^2) and the output
//! side at the output shaft (J_out, `DriveParams::output_side_inertia`). The
//! clutch is open when it acts, so the motor is not part of the impact, and
//! the belt is elastic and massless at node 0 (the pulley rim), so the output
//! side's speed may jump while the belt's positions and speeds stay put.
//!
//! An impact conserves the angular momentum about the output shaft and
//! dissipates, in the cone, the kinetic energy of the relative motion:
//!
//! ```text
//! w_o' = (J_i i_g w_i + J_out w_o) / (J_i i_g^2 + J_out),   w_i' = i_g w_o'
//! E = 1/2 (J_i i_g^2 J_out / (J_i i_g^2 + J_out)) (w_i / i_g - w_o)^2 >= 0
//! ```
//!
//! (docs/model.md, section 4). Before, the input shaft was set to `i_g w_o`
//! with the output side held, and its kinetic-energy change was booked as
//! the event's energy: negative, energy created, whenever the input shaft
//! had slowed in neutral below the new synchronous speed.

/// The speeds after the synchroniser's impact and the energy it dissipated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynchroniserImpact {
    /// Output-shaft speed after the impact, rad/s.
    pub output_speed: f64,
    /// Input-shaft speed after the impact, `i_g` times the output's, rad/s.
    pub input_speed: f64,
    /// Kinetic energy the cone dissipated, J (never negative).
    pub energy: f64,
}

/// The plastic impact of the input shaft (`input_inertia`, speed
/// `input_speed`) with the output side (`output_inertia`, speed
/// `output_speed`) through the new gear of ratio `ratio`. With no inertia on
/// either side (which `conv_model::runnable::check` refuses for a programme
/// that passes through neutral) the side with inertia keeps its speed.
pub fn impact(
    input_inertia: f64,
    output_inertia: f64,
    ratio: f64,
    input_speed: f64,
    output_speed: f64,
) -> SynchroniserImpact {
    let reflected = input_inertia * ratio * ratio;
    let total = reflected + output_inertia;
    if total <= 0.0 || ratio == 0.0 {
        return SynchroniserImpact {
            output_speed,
            input_speed: ratio * output_speed,
            energy: 0.0,
        };
    }
    let common = (input_inertia * ratio * input_speed + output_inertia * output_speed) / total;
    // The relative speed at the output shaft: what the cone's friction
    // brings to zero. Writing the loss through it (not as a difference of
    // kinetic energies) keeps its sign exact in floating point.
    let relative = input_speed / ratio - output_speed;
    let reduced = reflected * output_inertia / total;
    SynchroniserImpact {
        output_speed: common,
        input_speed: ratio * common,
        energy: 0.5 * reduced * relative * relative,
    }
}

/// How many time constants of the synchroniser's slip decay fit into the
/// `EngageGear` phase (e^-6: 0.25 % of the slip is left for the impact at
/// `CloseGap`).
pub const TIME_CONSTANTS: f64 = 6.0;

/// The synchroniser's viscous coefficient during `EngageGear`, N*m*s/rad:
/// `c_s = J_in / tau`, `tau = engage_duration / TIME_CONSTANTS`, sized for
/// the input shaft alone so that the slip decays at least that fast whatever
/// part of the belt follows the output side (docs/model.md, "Synchroniser").
/// Zero when the phase has no duration or the shaft no inertia.
pub fn coefficient(input_inertia: f64, engage_duration: f64) -> f64 {
    let tau = engage_duration / TIME_CONSTANTS;
    if tau <= 0.0 || input_inertia <= 0.0 {
        return 0.0;
    }
    input_inertia / tau
}

//! `conv::design::motor_nameplate`: an induction motor's nameplate power must
//! agree with its Kloss curve. The nameplate gives the rated torque
//!
//! T_N = P_N / n_N
//!
//! (rated power over rated speed, in rad/s), and the Kloss curve (eq. 25,
//! `drive::Kloss::torque`, the same function the simulator drives the motor
//! with) gives its own torque at the rated speed. The two describe the same
//! motor, so they must agree within the tolerance a real motor's rated point
//! has: IEC 60034-1 allows the rated slip to deviate by 20 %, and near
//! synchronous speed the torque is proportional to slip, so the torques may
//! differ by 20 %. Beyond that one of the four curve values (synchronous and
//! rated speed, breakdown torque, critical slip) or the power is probably
//! mistyped - kW for MW, rpm for rad/s - and the simulation would run a
//! different motor from the one on the plate. This is a warning: the
//! simulator uses the curve, not the power, and says so.
//!
//! For Li & Li (2022), table 2: T_N = 300 kW / 1485 rpm = 1929 N*m, the curve
//! gives 2026 N*m at 1485 rpm (s_N = 0.01, s_m = 0.0416): 5 % apart.

use crate::drive::{DriveParams, MotorModel};
use conv_sema::scenario::{Motor, Scenario};
use conv_syntax::Diagnostic;
use conv_units::sig;

pub const CODE: &str = "conv::design::motor_nameplate";

/// How far the curve's rated torque may lie from the nameplate's, as a
/// fraction of the nameplate's (IEC 60034-1: rated slip within 20 %).
pub const TOLERANCE: f64 = 0.2;

/// Every drive's motor is its own: each induction motor with a nameplate is
/// judged, and the warning names its drive.
pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    s.drives_in_loop()
        .iter()
        .filter_map(|p| drive_check(p.drive))
        .collect()
}

fn drive_check(d: &conv_sema::scenario::Drive) -> Option<Diagnostic> {
    let Motor::Induction(m) = &d.motor else {
        return None;
    };
    let power = m.rated_power?;
    let p = DriveParams::from_scenario(d).ok()?;
    let MotorModel::Kloss(kloss) = &p.motor else {
        return None;
    };
    let plate_torque = power.si / kloss.rated_speed;
    let curve_torque = kloss.torque(kloss.rated_speed);
    let deviation = (curve_torque - plate_torque) / plate_torque;
    if deviation.abs() <= TOLERANCE {
        return None;
    }
    let rpm = |w: f64| sig(w * 60.0 / (2.0 * std::f64::consts::PI), 4);
    Some(Diagnostic::warning(
        CODE,
        format!(
            "motor of drive `{}`: its Kloss curve gives {} N*m at the rated {} rpm, its nameplate {} N*m ({} W / {} rpm), {} % apart",
            d.name,
            sig(curve_torque, 4),
            rpm(kloss.rated_speed),
            sig(plate_torque, 4),
            sig(power.si, 4),
            rpm(kloss.rated_speed),
            sig(100.0 * deviation.abs(), 3)
        ),
    )
    .with_primary(power.span, "nameplate power")
    .with_secondary(m.breakdown_torque.span, "breakdown torque")
    .with_secondary(m.critical_slip.span, "critical slip")
    .with_secondary(m.rated_speed.span, "rated speed")
    .with_help(format!(
        "check the units and values of the motor's curve and nameplate: they describe the same motor and may differ by {} % at most (IEC 60034-1's tolerance on rated slip); the simulation drives the motor on its curve",
        sig(100.0 * TOLERANCE, 2)
    ))
    .with_note(format!(
        "inputs: rated power {} W, synchronous speed {} rpm, rated speed {} rpm, breakdown torque {} N*m, critical slip {}",
        sig(power.si, 4),
        rpm(kloss.synchronous_speed),
        rpm(kloss.rated_speed),
        sig(kloss.breakdown_torque, 4),
        sig(kloss.critical_slip, 3)
    )))
}

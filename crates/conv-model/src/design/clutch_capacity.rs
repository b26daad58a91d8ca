//! `conv::design::clutch_capacity`: the clutch must be able to move the belt
//! at all. In every gear the programme runs in, the torque the clutch can
//! transmit (a torque-controlled clutch's capacity; a dry clutch's eq. 7
//! torque at full travel) must at least hold the belt at the gear's designed
//! speed: the TCU's own eq. 23 (`drive::FeedForward::clutch_torque`) at zero
//! acceleration,
//!
//! T_hold = [ (C_i i_g^2 eta_g + C_o) w_o + (F_f + F_lift) r_d / (i_r eta_r) ] / (i_g eta_g)
//!
//! with w_o = v i_r / r_d. Below it the belt never reaches the gear's speed
//! (with a capacity of 1e-9 N*m it does not move at all), and the run would
//! only show a belt at rest. This is an error.
//!
//! The motor's side of the same question (its breakdown torque or torque
//! limit against the start's need, acceleration included) is
//! `conv::design::breakdown_torque`; this check reports the clutch only when
//! it is the weaker of the two, so that one shortfall is reported once.

use super::{nm, speed, BeltLoad};
use crate::drive::{ClutchModel, DriveParams};
use crate::programme::Programme;
use conv_sema::scenario::{Clutch, Scenario};
use conv_syntax::Diagnostic;
use conv_units::sig;

pub const CODE: &str = "conv::design::clutch_capacity";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let Some((_, d)) = s.programme_drive() else {
        return Vec::new();
    };
    let (Some(clutch), Ok(p), Ok(programme)) = (
        d.clutch.as_ref(),
        DriveParams::from_scenario(d),
        Programme::from_scenario(s),
    ) else {
        return Vec::new();
    };
    let capacity = p.clutch.capacity();
    if capacity >= p.motor.max_torque() {
        return Vec::new();
    }
    let whole = BeltLoad::of(s);
    let Some((index, _)) = s.programme_drive() else {
        return Vec::new();
    };
    let rho = p.rim_per_output_radian();
    // The first gear whose designed speed the clutch cannot hold, with the
    // programme drive's settled share of the belt's load at that speed.
    // The steps the run begins: a gear after a stop during the start is
    // never engaged.
    let short = programme.steps_begun().iter().find_map(|step| {
        let point = crate::load_sharing::OperatingPoint {
            time: step.hold_end,
            accel: 0.0,
            speed: step.designed_speed,
        };
        let load = super::breakdown_torque::drive_load(s, &whole, point, index)
            .map_or(whole, |(l, _, _)| l);
        let feed_forward = p.feed_forward(load.mass);
        let belt_force = load.resistance + load.lift;
        let output_speed = step.designed_speed / rho;
        let hold = feed_forward.clutch_torque(step.ratio, 0.0, output_speed, belt_force);
        (hold > capacity).then_some((step, hold, load))
    });
    let Some((step, hold, load)) = short else {
        return Vec::new();
    };
    let (span, what) = match clutch {
        Clutch::TorqueControlled { capacity, .. } => (capacity.span, "capacity"),
        Clutch::Dry(dry) => (dry.k1.span, "torque at full travel (eq. 7)"),
    };
    let kind = match p.clutch {
        ClutchModel::Dry(_) => "dry clutch",
        _ => "clutch",
    };
    let mut diag = Diagnostic::error(
        CODE,
        format!(
            "the {kind} of drive `{}` cannot move the belt in gear {}: it transmits at most {}, holding the belt at {} needs {}",
            d.name,
            step.gear_number,
            nm(capacity),
            speed(step.designed_speed),
            nm(hold)
        ),
    )
    .with_primary(span, format!("{what} {}", nm(capacity)));
    if let Some(g) = &d.gearbox {
        diag = diag.with_secondary(
            g.gears_span,
            format!("gear {} ratio {}", step.gear_number, sig(step.ratio, 4)),
        );
    }
    for r in super::pulley_slip::resistance_spans(s) {
        diag = diag.with_secondary(r, "running resistance");
    }
    vec![diag
        .with_help(format!(
            "give the clutch at least {} of {what} (the torque that holds the belt at the gear's designed speed: resistance, lift and shaft drag through gearbox and reducer), or lower the load",
            nm(hold)
        ))
        .with_note(format!(
            "inputs: resistance {} N, net lift {} N, gear {} ratio {}, reducer ratio {}, pulley radius {} m, designed speed {}, {kind} {}",
            sig(load.resistance, 4),
            sig(load.lift, 4),
            step.gear_number,
            sig(step.ratio, 4),
            sig(p.reducer.ratio, 4),
            sig(p.pulley.radius, 3),
            speed(step.designed_speed),
            nm(capacity)
        ))]
}

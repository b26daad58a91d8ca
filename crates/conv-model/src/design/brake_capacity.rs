//! `conv::design::brake_capacity` (warning): a `stop brake`'s brake too weak
//! to hold the loaded belt at rest. The brake is a Coulomb brake that holds
//! its shaft at rest up to its torque (docs/model.md, "The brake"). At rest
//! the regularised resistance is zero, so the loop statics put the belt's
//! whole net weight along the loop, `sum G_i` (`ring::Node::gravity_force`,
//! positive where it pulls the belt back, negative on a downhill conveyor
//! whose load pulls it forward), on the held pulley: the brake must hold
//! `r_d |sum G_i|` at the pulley shaft. Its torque referred to the pulley
//! shaft is `T_b` on the pulley, `i_r T_b` on the reducer's input and
//! `i_g i_r T_b` on the motor shaft (`i_g` the gear the stop is made in; the
//! efficiencies are 1 at rest, as in the model).
//!
//! Below it the brake cannot hold the belt: on a downhill conveyor it either
//! never stops it (the pull beyond the brake and the running resistance) or
//! stops it and lets it slide on again; the run shows it and the stop's
//! verdict (at rest at the end) fails. A warning, so that `simulate` still
//! runs the scenario and shows what happens.

use super::num;
use crate::drive::DriveParams;
use crate::programme::Programme;
use conv_sema::scenario::{Scenario, Shaft};
use conv_syntax::Diagnostic;

pub const CODE: &str = "conv::design::brake_capacity";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let Some(brake) = s.stop.as_ref().and_then(|stop| stop.brake.as_ref()) else {
        return Vec::new();
    };
    let Some((_, drive)) = s.programme_drive() else {
        return Vec::new();
    };
    let (Ok(params), Ok(programme)) = (
        DriveParams::from_scenario(drive),
        Programme::from_scenario(s),
    ) else {
        return Vec::new();
    };
    let gear_ratio = programme.steps.last().map_or(1.0, |step| step.ratio);
    let reducer_ratio = params.reducer.ratio;
    let to_pulley = match brake.on {
        Shaft::Pulley => 1.0,
        Shaft::ReducerInput => reducer_ratio,
        Shaft::Motor => gear_ratio * reducer_ratio,
    };
    let capacity_at_pulley = brake.torque.si * to_pulley;
    let ring = crate::ring::discretise(s);
    let net_weight: f64 = ring.nodes.iter().map(|n| n.gravity_force).sum();
    let radius = drive.pulley.radius.si;
    let needed = net_weight.abs() * radius;
    if capacity_at_pulley >= needed {
        return Vec::new();
    }
    let direction = if net_weight < 0.0 {
        "pulls it forward"
    } else {
        "pulls it back"
    };
    let least = needed / to_pulley;
    vec![Diagnostic::warning(
        CODE,
        format!(
            "the brake on the {} shaft of drive `{}` cannot hold the loaded belt at rest: it holds {} N*m at the pulley shaft, the belt's weight {} with {} N*m",
            brake.on.name(),
            drive.name,
            num(capacity_at_pulley, 4),
            direction,
            num(needed, 4)
        ),
    )
    .with_primary(brake.torque.span, format!("torque = {} N*m", num(brake.torque.si, 4)))
    .with_help(format!(
        "give the brake at least {} N*m on the {} shaft (the belt's net weight along the loop times the pulley radius, referred to that shaft)",
        num(least, 4),
        brake.on.name()
    ))
    .with_note(format!(
        "inputs: net weight along the loop sum G_i = {} N (negative pulls the belt forward), pulley radius {} m, brake torque {} N*m on the {} shaft, ratio to the pulley shaft {}",
        num(net_weight, 4),
        num(radius, 4),
        num(brake.torque.si, 4),
        brake.on.name(),
        num(to_pulley, 4)
    ))]
}

//! `conv::design::stop_condition` (warning): an event's condition asks for a
//! belt speed above the one the start drives the belt to (the programme's
//! last designed speed, `Programme::final_speed`). A speed condition fires
//! where the belt's speed rises to its limit (docs/model.md, "Events on a
//! condition"); a limit above the run speed is reached only by an overshoot
//! of the elastic belt, if at all, and a condition that never holds leaves
//! its stop or trip undone and fails the run (`stop.condition`,
//! `DRIVE.trip_condition`). Not decidable before the run - a stiff belt's
//! overshoot is a fraction of a per cent, a slack one's more - so a warning:
//! `simulate` runs it and the verdict says whether it held.

use super::num;
use crate::programme::Programme;
use conv_sema::scenario::{Condition, ConditionSignal, DriveQuantity, ProbeQuantity, Scenario};
use conv_syntax::Diagnostic;

pub const CODE: &str = "conv::design::stop_condition";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let Ok(programme) = Programme::from_scenario(s) else {
        return Vec::new();
    };
    let run_speed = programme.final_speed();
    let stop = s
        .stop
        .as_ref()
        .and_then(|stop| stop.trigger.condition())
        .map(|c| (c, format!("stop {}", stop_kind(s))));
    let trips = s.drives.iter().filter_map(|d| {
        let c = d.trip.as_ref()?.trigger.condition()?;
        Some((c, format!("trip of `{}`", d.name)))
    });
    stop.into_iter()
        .chain(trips)
        .filter_map(|(c, what)| above_run_speed(c, run_speed, &what))
        .collect()
}

fn stop_kind(s: &Scenario) -> &'static str {
    s.stop.as_ref().map_or("", |stop| stop.kind.name())
}

/// The warning for `c` when it is a belt speed rising to a limit above
/// `run_speed`, m/s.
fn above_run_speed(c: &Condition, run_speed: f64, what: &str) -> Option<Diagnostic> {
    let belt_speed = matches!(
        c.signal,
        ConditionSignal::Probe {
            quantity: ProbeQuantity::Speed,
            ..
        } | ConditionSignal::Drive {
            quantity: DriveQuantity::BeltSpeed,
            ..
        }
    );
    if !(belt_speed && c.rising() && c.value.si > run_speed) {
        return None;
    }
    Some(
        Diagnostic::warning(
            CODE,
            format!(
                "the {what}'s condition `{}` asks for more than the {} m/s the start drives the belt to",
                c.text,
                num(run_speed, 3)
            ),
        )
        .with_primary(c.value.span, format!("{} m/s", num(c.value.si, 3)))
        .with_help(format!(
            "the belt reaches it only by overshooting its run speed, if at all; a condition that never holds fails the run. Write a speed below {} m/s, or a time (`at = ...`)",
            num(run_speed, 3)
        ))
        .with_note(format!(
            "inputs: condition limit {} m/s, the programme's last designed speed {} m/s",
            num(c.value.si, 3),
            num(run_speed, 3)
        )),
    )
}

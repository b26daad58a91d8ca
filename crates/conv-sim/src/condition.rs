//! A stop on a condition (`stop coast { when { front.speed >= 4 m/s } }`,
//! docs/model.md, "Events on a condition"): the condition is a root
//! function of the state, `Model::condition_root`, which CVODE locates like
//! the clutch's and the holdback's roots. It is armed until it fires, once,
//! in the written direction; at the root the run plans its timeline with the
//! stop at that time (`Stop::fired_at`, `Timeline::with_stop_at`) and enters
//! the stop's phase by the very path a stop written `at = t` takes
//! (`run::simulate`). A condition that never holds within the run leaves the
//! stop undone, which fails the run (the verdict below): a scenario whose
//! stop never happened never passes.

use conv_sema::scenario::{
    Condition, ConditionSignal, DriveQuantity, ProbeQuantity, ProbeTarget, Scenario,
};

use crate::model::Model;
use crate::verdict::Verdict;
use crate::SimError;

/// What a condition's root reads of the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Watched {
    /// A belt node's speed, m/s (a drive pulley's: its rim's).
    NodeSpeed(usize),
    /// A belt node's position, m.
    NodePosition(usize),
    /// An element's tension, N (a probe's: the element on its downstream
    /// side, as the trace records).
    ElementTension(usize),
    /// Model drive `k`'s belt on its pulley, m/s (the rim's less the slip).
    DriveBeltSpeed(usize),
    /// Model drive `k`'s gearbox output shaft, rad/s.
    DriveOutputSpeed(usize),
}

/// A stop's condition as the model evaluates it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopCondition {
    pub watched: Watched,
    /// True for `>=`/`>` (the signal rises to the limit), false for
    /// `<=`/`<`.
    pub rising: bool,
    /// SI.
    pub limit: f64,
}

/// The condition of the scenario's stop, resolved to the model's places;
/// `None` for a stop at a time (or no stop).
pub fn of(s: &Scenario, model: &Model) -> Result<Option<StopCondition>, SimError> {
    let Some(condition) = s.stop.as_ref().and_then(|stop| stop.trigger.condition()) else {
        return Ok(None);
    };
    let missing = || {
        SimError::Invalid(format!(
            "the stop's condition `{}` names a place the model does not have",
            condition.text
        ))
    };
    let watched = match condition.signal {
        ConditionSignal::Probe { probe, quantity } => {
            let probe = s.probes.get(probe).ok_or_else(missing)?;
            let node = match probe.target {
                ProbeTarget::Unit { element, unit } => model.ring.unit_node(element, unit),
                ProbeTarget::Pulley { element } => model.ring.pulley_node(element),
            }
            .ok_or_else(missing)?;
            let n = model.ring.len();
            match quantity {
                ProbeQuantity::Speed => Watched::NodeSpeed(node),
                ProbeQuantity::Position => Watched::NodePosition(node),
                ProbeQuantity::Tension => Watched::ElementTension((node + n - 1) % n),
                // The lowering admits only the quantities of
                // `schema::CONDITION_PROBE_QUANTITIES`.
                ProbeQuantity::Acceleration | ProbeQuantity::Jerk => return Err(missing()),
            }
        }
        ConditionSignal::Drive { drive, quantity } => {
            let k = model
                .scenario_drives
                .iter()
                .position(|&index| index == drive)
                .ok_or_else(missing)?;
            match quantity {
                DriveQuantity::BeltSpeed => Watched::DriveBeltSpeed(k),
                DriveQuantity::OutputSpeed => Watched::DriveOutputSpeed(k),
                _ => return Err(missing()),
            }
        }
    };
    Ok(Some(StopCondition {
        watched,
        rising: condition.rising(),
        limit: condition.value.si,
    }))
}

/// The watched signal's value at state `y`, SI.
pub fn value(model: &Model, watched: Watched, y: &[f64]) -> f64 {
    match watched {
        Watched::NodeSpeed(i) => model.node_rim_speed(y, i),
        Watched::NodePosition(i) => model.node_rim_position(y, i),
        Watched::ElementTension(j) => model.element_tension(y, j),
        Watched::DriveBeltSpeed(k) => {
            let b = model.layout.drives[k];
            model.drive_rho(k) * y[b.output_speed] - y[b.pulley_slip_speed]
        }
        Watched::DriveOutputSpeed(k) => y[model.layout.drives[k].output_speed],
    }
}

/// The condition's root: positive while it does not hold, falling through
/// zero where the signal crosses the limit in the written direction
/// (`limit - x` for a rise, `x - limit` for a fall); 1 without a condition
/// and once the stop has begun (it fires once: the programme then has its
/// stop, `Programme::stop`).
pub fn root(model: &Model, y: &[f64]) -> f64 {
    match model.stop_condition {
        Some(c) if model.programme.stop.is_none() => {
            let x = value(model, c.watched, y);
            if c.rising {
                c.limit - x
            } else {
                x - c.limit
            }
        }
        _ => 1.0,
    }
}

/// The verdict of a run whose stop is on a condition: the condition held
/// within the run (and the stop happened, at `fired_at`). One that never
/// held fails the run - the stop it was to trigger never happened, and the
/// stop's own verdicts and values have nothing to judge - rather than
/// leaving a run without its stop looking like a pass.
pub fn verdict(condition: &Condition, fired_at: Option<f64>, until: f64) -> Verdict {
    let text = match fired_at {
        Some(t) => format!(
            "the stop's condition `{}` holds within the run (at {} s: the stop begins there)",
            condition.text,
            conv_units::sig(t, 4)
        ),
        None => format!(
            "the stop's condition `{}` holds within the run (it never did by {} s: the stop did not happen)",
            condition.text,
            conv_units::sig(until, 4)
        ),
    };
    let mut v = Verdict::at_most(
        text,
        "stop.condition".into(),
        if fired_at.is_some() { 0.0 } else { 1.0 },
        fired_at.unwrap_or(until),
        0.0,
    );
    v.unit = "1";
    v
}

/// The verdicts of the trips beside a stop on a condition: each trip comes
/// before the stop. A timed stop's trips are refused before the run when
/// they are not before it (`lower::attach_trips`); a condition's time is
/// only known now, and a trip after it never happened (every motor is off
/// from the stop), which must not pass unsaid.
pub fn trip_verdicts(s: &Scenario, fired_at: Option<f64>) -> Vec<Verdict> {
    let Some(stop_at) = fired_at else {
        return Vec::new();
    };
    s.drives
        .iter()
        .filter_map(|d| Some((d, d.trip.as_ref()?)))
        .map(|(d, trip)| {
            let mut v = Verdict::at_most(
                format!(
                    "the trip of `{}` at {} s comes before the stop at {} s (after it, every motor is already off)",
                    d.name,
                    conv_units::sig(trip.at.si, 4),
                    conv_units::sig(stop_at, 4)
                ),
                format!("{}.trip", d.name),
                trip.at.si,
                trip.at.si,
                stop_at,
            );
            v.unit = "s";
            v
        })
        .collect()
}

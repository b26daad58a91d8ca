//! A stop or a trip on a condition (`stop coast { when { front.speed >= 4
//! m/s } }`, docs/model.md, "Events on a condition"): the condition is a root
//! function of the state (`Model::condition_root`, `Model::trip_root`),
//! which CVODE locates like
//! the clutch's and the holdback's roots. It is armed until it fires, once,
//! in the written direction; at the root the run plans its timeline with the
//! stop at that time (`Stop::fired_at`, `Timeline::with_stop_at`) and enters
//! the stop's phase by the very path a stop written `at = t` takes
//! (`run::simulate`). A condition that never holds within the run leaves the
//! stop undone, which fails the run (the verdict below): a scenario whose
//! stop never happened never passes. A trip on a condition is made the trip
//! written at its root's time (`Trip::fired_at`), and the solver restarts
//! there as at a timed trip.

use conv_sema::scenario::{
    Condition, ConditionSignal, DriveQuantity, ProbeQuantity, ProbeTarget, Scenario,
};

use serde::Serialize;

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

/// An event's condition as the model evaluates it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatchedCondition {
    pub watched: Watched,
    /// True for `>=`/`>` (the signal rises to the limit), false for
    /// `<=`/`<`.
    pub rising: bool,
    /// SI.
    pub limit: f64,
}

/// The condition of the scenario's stop, resolved to the model's places;
/// `None` for a stop at a time (or no stop).
pub fn stop_condition(s: &Scenario, model: &Model) -> Result<Option<WatchedCondition>, SimError> {
    s.stop
        .as_ref()
        .and_then(|stop| stop.trigger.condition())
        .map(|c| resolve(s, model, c))
        .transpose()
}

/// Per model drive, the condition of its trip, if it trips on one.
pub fn trip_conditions(
    s: &Scenario,
    model: &Model,
) -> Result<Vec<Option<WatchedCondition>>, SimError> {
    model
        .trips
        .iter()
        .map(|trip| {
            trip.as_ref()
                .and_then(|t| t.trigger.condition())
                .map(|c| resolve(s, model, c))
                .transpose()
        })
        .collect()
}

/// `condition` resolved to the model's places.
fn resolve(
    s: &Scenario,
    model: &Model,
    condition: &Condition,
) -> Result<WatchedCondition, SimError> {
    let missing = || {
        SimError::Invalid(format!(
            "the condition `{}` names a place the model does not have",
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
    Ok(WatchedCondition {
        watched,
        rising: condition.rising(),
        limit: condition.value.si,
    })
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

/// A condition's crossing: positive while it does not hold, falling
/// through zero where the signal crosses the limit in the written direction
/// (`limit - x` for a rise, `x - limit` for a fall).
fn crossing(model: &Model, c: WatchedCondition, y: &[f64]) -> f64 {
    let x = value(model, c.watched, y);
    if c.rising {
        c.limit - x
    } else {
        x - c.limit
    }
}

/// The stop's condition root ([`crossing`]); 1 without a condition and once
/// the stop has begun (it fires once: the programme then has its stop,
/// `Programme::stop`).
pub fn root(model: &Model, y: &[f64]) -> f64 {
    match model.stop_condition {
        Some(c) if model.programme.stop.is_none() => crossing(model, c, y),
        _ => 1.0,
    }
}

/// Model drive `k`'s trip condition root ([`crossing`]); 1 without one and
/// once the trip has its time (it fires once: `Trip::fired_at`).
pub fn trip_root(model: &Model, k: usize, y: &[f64]) -> f64 {
    let pending = model.trips[k].as_ref().is_some_and(|t| t.at().is_none());
    match model.trip_conditions.get(k).copied().flatten() {
        Some(c) if pending => crossing(model, c, y),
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

/// The verdicts of the trips whose time, or whose stop's, only the run
/// knows: a trip on a condition held within the run (one that never did
/// fails: the trip did not happen), and each such trip - and each trip
/// beside a stop on a condition - comes before the stop (a timed trip of a
/// timed stop is refused before the run when it is not: `lower::attach_trips`;
/// a trip after the stop never happens, every motor being off from it,
/// which must not pass unsaid). `written` is the scenario as written, `run`
/// with each fired event's time (`Stop::fired_at`, `Trip::fired_at`),
/// `stop_at` when the stop began, if it did.
pub fn trip_verdicts(
    written: &Scenario,
    run: &Scenario,
    stop_at: Option<f64>,
    until: f64,
) -> Vec<Verdict> {
    let stop_on_condition = written
        .stop
        .as_ref()
        .is_some_and(|stop| stop.trigger.condition().is_some());
    let mut out = Vec::new();
    for (d, run_drive) in written.drives.iter().zip(&run.drives) {
        let (Some(trip), Some(run_trip)) = (d.trip.as_ref(), run_drive.trip.as_ref()) else {
            continue;
        };
        let fired_at = run_trip.at().map(|at| at.si);
        if let Some(condition) = trip.trigger.condition() {
            let text = match fired_at {
                Some(t) => format!(
                    "the trip condition of `{}`, `{}`, holds within the run (at {} s: the drive trips there)",
                    d.name,
                    condition.text,
                    conv_units::sig(t, 4)
                ),
                None => format!(
                    "the trip condition of `{}`, `{}`, holds within the run (it never did by {} s: the drive did not trip)",
                    d.name,
                    condition.text,
                    conv_units::sig(until, 4)
                ),
            };
            let mut v = Verdict::at_most(
                text,
                format!("{}.trip_condition", d.name),
                if fired_at.is_some() { 0.0 } else { 1.0 },
                fired_at.unwrap_or(until),
                0.0,
            );
            v.unit = "1";
            out.push(v);
        }
        let judged = stop_on_condition || trip.trigger.condition().is_some();
        if let (true, Some(at), Some(stop_at)) = (judged, fired_at, stop_at) {
            let mut v = Verdict::at_most(
                format!(
                    "the trip of `{}` at {} s comes before the stop at {} s (after it, every motor is already off)",
                    d.name,
                    conv_units::sig(at, 4),
                    conv_units::sig(stop_at, 4)
                ),
                format!("{}.trip", d.name),
                at,
                at,
                stop_at,
            );
            v.unit = "s";
            out.push(v);
        }
    }
    out
}

/// summary.json's `trips`: one drive's trip.
#[derive(Clone, Debug, Serialize)]
pub struct TripSummary {
    /// The drive that trips.
    pub drive: String,
    /// When it tripped, s: its `at`, or the time the run found its
    /// condition to hold; `None` for a condition that never held (the
    /// drive did not trip).
    pub at: Option<f64>,
    /// A trip on a condition: the condition as written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    /// tau, s.
    pub time_constant: f64,
}

/// The trips of the run, in the scenario's drive order: `written` as
/// written, `run` with each fired trip's time.
pub fn trip_summaries(written: &Scenario, run: &Scenario) -> Vec<TripSummary> {
    written
        .drives
        .iter()
        .zip(&run.drives)
        .filter_map(|(d, run_drive)| {
            let trip = d.trip.as_ref()?;
            Some(TripSummary {
                drive: d.name.clone(),
                at: run_drive.trip.as_ref().and_then(|t| t.at()).map(|at| at.si),
                condition: trip.trigger.condition().map(|c| c.text.clone()),
                time_constant: trip.time_constant.si,
            })
        })
        .collect()
}

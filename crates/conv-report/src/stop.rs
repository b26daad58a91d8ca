//! The stop after the start in the reports: what summary.json has of it
//! (`stop`, written by conv-sim's `stop.rs`), the row the report keeps
//! (numbers rounded) and the section every format prints. A run without a
//! stop has neither.

use serde::{Deserialize, Serialize};

use crate::report::{round, At};
use crate::run::{Peak, Summary};
use crate::text::{at, num, Section};

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct StopSummary {
    pub kind: String,
    pub at: Option<f64>,
    /// A stop on a condition: the condition as written.
    pub condition: Option<String>,
    pub speed_at_stop: Option<f64>,
    pub rest_speed: Option<f64>,
    pub rest_time: Option<f64>,
    pub stopping_time: Option<f64>,
    pub stopping_distance: Option<f64>,
    pub reverse_distance: Option<f64>,
    pub least_speed: Peak,
    pub strands: Vec<StrandStop>,
    pub take_up: Option<TakeUpStop>,
    pub holdbacks: Vec<HoldbackStop>,
    pub brake_heat: Option<f64>,
    pub peak_brake_power: Peak,
    pub ramp: Option<RampStop>,
}

/// A `stop ramp`'s curve and the belt's largest deviation from it.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct RampStop {
    pub curve: String,
    pub time: Option<f64>,
    pub speed_at_start: Option<f64>,
    pub largest_error: Peak,
}

/// The ramp as the report keeps it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RampRow {
    pub curve: String,
    pub time: Option<f64>,
    pub speed_at_start: Option<f64>,
    pub largest_error: At,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct HoldbackStop {
    pub drive: String,
    pub capacity: Option<f64>,
    pub peak_torque: Peak,
    pub final_torque: Option<f64>,
    pub locked_at_end: bool,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct StrandStop {
    pub segment: String,
    pub max_tension: Peak,
    pub min_tension: Peak,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct TakeUpStop {
    pub min_position: Peak,
    pub max_position: Peak,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StopRow {
    pub kind: String,
    pub at: Option<f64>,
    /// A stop on a condition: the condition as written (`at` is then when
    /// the run found it to hold); absent for a stop at a time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    pub speed_at_stop: Option<f64>,
    pub rest_time: Option<f64>,
    pub stopping_time: Option<f64>,
    pub stopping_distance: Option<f64>,
    pub reverse_distance: Option<f64>,
    pub least_speed: At,
    pub strands: Vec<StrandRow>,
    pub take_up: Option<(At, At)>,
    pub holdbacks: Vec<HoldbackRow>,
    /// A `stop brake`'s brake heat, J (absent for a coast).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub brake_heat: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_brake_power: Option<At>,
    /// A `stop ramp`'s ramp (absent for a coast or a brake).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp: Option<RampRow>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoldbackRow {
    pub drive: String,
    pub capacity: Option<f64>,
    pub peak_torque: At,
    pub final_torque: Option<f64>,
    pub locked_at_end: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrandRow {
    pub segment: String,
    pub max_tension: At,
    pub min_tension: At,
}

fn rounded(x: Option<f64>) -> Option<f64> {
    x.and_then(round)
}

fn peak(p: Peak) -> At {
    At {
        value: rounded(p.value),
        time: rounded(p.time),
    }
}

pub fn stop_row(summary: &Summary) -> Option<StopRow> {
    let s = summary.stop.as_ref()?;
    Some(StopRow {
        kind: s.kind.clone(),
        at: rounded(s.at),
        condition: s.condition.clone(),
        speed_at_stop: rounded(s.speed_at_stop),
        rest_time: rounded(s.rest_time),
        stopping_time: rounded(s.stopping_time),
        stopping_distance: rounded(s.stopping_distance),
        reverse_distance: rounded(s.reverse_distance),
        least_speed: peak(s.least_speed),
        strands: s
            .strands
            .iter()
            .map(|t| StrandRow {
                segment: t.segment.clone(),
                max_tension: peak(t.max_tension),
                min_tension: peak(t.min_tension),
            })
            .collect(),
        take_up: s
            .take_up
            .map(|t| (peak(t.min_position), peak(t.max_position))),
        holdbacks: s
            .holdbacks
            .iter()
            .map(|h| HoldbackRow {
                drive: h.drive.clone(),
                capacity: rounded(h.capacity),
                peak_torque: peak(h.peak_torque),
                final_torque: rounded(h.final_torque),
                locked_at_end: h.locked_at_end,
            })
            .collect(),
        brake_heat: rounded(s.brake_heat),
        peak_brake_power: s.brake_heat.map(|_| peak(s.peak_brake_power)),
        ramp: s.ramp.as_ref().map(|r| RampRow {
            curve: r.curve.clone(),
            time: rounded(r.time),
            speed_at_start: rounded(r.speed_at_start),
            largest_error: peak(r.largest_error),
        }),
    })
}

/// The "Stop" section: when and from what speed, how long and how far, a
/// run back, and each strand's tension range during the stop.
pub fn section(stop: &StopRow) -> Section {
    let mut s = Section {
        id: "stop",
        title: format!("Stop ({})", stop.kind),
        ..Section::default()
    };
    s.lines.push(match &stop.condition {
        Some(condition) => format!(
            "stop {} when `{condition}`: the condition held at {} s, from a mean belt speed of {} m/s",
            stop.kind,
            num(stop.at),
            num(stop.speed_at_stop)
        ),
        None => format!(
            "stop {} at {} s from a mean belt speed of {} m/s",
            stop.kind,
            num(stop.at),
            num(stop.speed_at_stop)
        ),
    });
    s.lines.push(match stop.stopping_time {
        Some(t) => format!(
            "the belt came to rest at {} s: stopping time {} s, stopping distance {} m",
            num(stop.rest_time),
            num(Some(t)),
            num(stop.stopping_distance)
        ),
        None => format!(
            "the belt did NOT come to rest before the run ended ({} m travelled after the stop)",
            num(stop.stopping_distance)
        ),
    });
    s.lines.push(match stop.reverse_distance {
        Some(d) if d > 0.0 => format!(
            "the belt on a drive pulley ran back {} m (least speed there {} (m/s @ s))",
            num(Some(d)),
            at(stop.least_speed, 1.0)
        ),
        _ => "the belt on the drive pulleys did not run back".into(),
    });
    if let Some(r) = &stop.ramp {
        s.lines.push(format!(
            "ramp: {} curve over {} s from {} m/s; largest deviation of the belt on the drive pulley from it {} (m/s @ s)",
            r.curve,
            num(r.time),
            num(r.speed_at_start),
            at(r.largest_error, 1.0)
        ));
    }
    if let Some((lo, hi)) = stop.take_up {
        s.lines.push(format!(
            "take-up carriage during the stop: min {} (m @ s), max {} (m @ s)",
            at(lo, 1.0),
            at(hi, 1.0)
        ));
    }
    if let (Some(heat), Some(power)) = (stop.brake_heat, stop.peak_brake_power) {
        s.lines.push(format!(
            "brake heat {} kJ, peak heat rate {} (kW @ s)",
            num(Some(heat * 1e-3)),
            at(power, 1e-3)
        ));
    }
    for h in &stop.holdbacks {
        s.lines.push(format!(
            "holdback of `{}`: peak torque {} (N*m @ s), {} N*m at the end ({}){}",
            h.drive,
            at(h.peak_torque, 1.0),
            num(h.final_torque),
            if h.locked_at_end { "locked" } else { "free" },
            match h.capacity {
                Some(c) => format!(", capacity {} N*m", num(Some(c))),
                None => String::new(),
            }
        ));
    }
    let mut t = crate::table::Table::new(&[
        ("strand", ""),
        ("max tension", "kN @ s"),
        ("min tension", "kN @ s"),
    ])
    .left(1);
    for strand in &stop.strands {
        t.push(vec![
            strand.segment.clone(),
            at(strand.max_tension, 1e-3),
            at(strand.min_tension, 1e-3),
        ]);
    }
    s.tables.push(t);
    s
}

//! The drive trips in the reports: what summary.json has of them (`trips`,
//! written by conv-sim's `condition.rs`), the rows the report keeps
//! (numbers rounded) and the section every format prints. A run without a
//! trip has neither.

use serde::{Deserialize, Serialize};

use crate::report::round;
use crate::run::Summary;
use crate::text::{num, Section};

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct TripSummary {
    pub drive: String,
    pub at: Option<f64>,
    pub condition: Option<String>,
    pub time_constant: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TripRow {
    pub drive: String,
    /// When it tripped, s; `None` for a condition that never held.
    pub at: Option<f64>,
    /// A trip on a condition: the condition as written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    pub time_constant: Option<f64>,
}

pub fn trip_rows(summary: &Summary) -> Vec<TripRow> {
    summary
        .trips
        .iter()
        .map(|t| TripRow {
            drive: t.drive.clone(),
            at: t.at.and_then(round),
            condition: t.condition.clone(),
            time_constant: t.time_constant.and_then(round),
        })
        .collect()
}

/// The "Trips" section: each drive that tripped, when (and on what
/// condition), and its torque's time constant.
pub fn section(trips: &[TripRow]) -> Section {
    let mut s = Section {
        id: "trips",
        title: "Drive trips".into(),
        ..Section::default()
    };
    for t in trips {
        s.lines.push(match (&t.condition, t.at) {
            (Some(condition), Some(_)) => format!(
                "`{}` tripped when `{condition}`: the condition held at {} s; its torque fell with tau = {} s",
                t.drive,
                num(t.at),
                num(t.time_constant)
            ),
            (Some(condition), None) => format!(
                "`{}` did NOT trip: its condition `{condition}` never held within the run",
                t.drive
            ),
            (None, _) => format!(
                "`{}` tripped at {} s; its torque fell with tau = {} s, the other drives going on",
                t.drive,
                num(t.at),
                num(t.time_constant)
            ),
        });
    }
    s
}

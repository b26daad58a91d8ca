//! The scenario's `expect` lines evaluated on the trace.

use conv_sema::scenario::{Aggregate, DriveQuantity, Expectation, ProbeQuantity, Scenario, Signal};
use conv_syntax::ast::Compare;
use serde::Serialize;

use crate::trace::Trace;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// The expectation as written.
    pub text: String,
    pub passed: bool,
    /// The aggregated value that decided, SI.
    pub value: f64,
    /// When it occurred (for max/min; the end for final).
    pub time: f64,
    /// The series that decided (for `belt.*`, the worst probe).
    pub series: String,
    pub compare: &'static str,
    pub target: f64,
    pub tolerance: f64,
    /// How far inside (positive) or outside (negative) the limit the value is.
    pub margin: f64,
}

fn probe_series(trace: &Trace, probe: usize, q: ProbeQuantity) -> Option<(String, &[f64])> {
    let p = trace.probes.get(probe)?;
    let (suffix, values) = match q {
        ProbeQuantity::Speed => ("speed", &p.speed),
        ProbeQuantity::Acceleration => ("acceleration", &p.acceleration),
        ProbeQuantity::Jerk => ("jerk", &p.jerk),
        ProbeQuantity::Tension => ("tension", &p.tension),
        ProbeQuantity::Position => ("position", &p.position),
    };
    Some((format!("{}.{suffix}", p.name), values))
}

fn drive_series(trace: &Trace, drive: usize, q: DriveQuantity) -> Option<(String, &[f64])> {
    let d = trace.drives.get(drive)?;
    let (suffix, values) = match q {
        DriveQuantity::SlipMargin => ("slip_margin", &d.slip_margin),
        DriveQuantity::TightTension => ("tight_tension", &d.tight_tension),
        DriveQuantity::LooseTension => ("loose_tension", &d.loose_tension),
        DriveQuantity::MotorSpeed => ("motor_speed", &d.motor_speed),
        DriveQuantity::MotorTorque => ("motor_torque", &d.motor_torque),
        DriveQuantity::ClutchTorque => ("clutch_torque", &d.clutch_torque),
        DriveQuantity::ClutchHeat => ("clutch_heat", &d.clutch_heat),
        DriveQuantity::OutputSpeed => ("output_speed", &d.output_speed),
        DriveQuantity::OutputAcceleration => ("output_acceleration", &d.output_acceleration),
        DriveQuantity::OutputJerk => ("output_jerk", &d.output_jerk),
    };
    Some((format!("{}.{suffix}", d.name), values))
}

/// Applies the aggregate; returns the value and its time.
fn aggregate(a: Aggregate, values: &[f64], time: &[f64]) -> Option<(f64, f64)> {
    let pairs = values.iter().copied().zip(time.iter().copied());
    match a {
        Aggregate::Max => pairs.fold(None, |best: Option<(f64, f64)>, (v, t)| match best {
            Some((b, _)) if b >= v => best,
            _ => Some((v, t)),
        }),
        Aggregate::Min => pairs.fold(None, |best: Option<(f64, f64)>, (v, t)| match best {
            Some((b, _)) if b <= v => best,
            _ => Some((v, t)),
        }),
        Aggregate::MaxAbs => pairs.fold(None, |best: Option<(f64, f64)>, (v, t)| match best {
            Some((b, _)) if b >= v.abs() => best,
            _ => Some((v.abs(), t)),
        }),
        Aggregate::Final => values.last().copied().zip(time.last().copied()),
    }
}

/// Signed distance from the limit: positive when the comparison holds.
fn margin(compare: Compare, value: f64, target: f64, tolerance: f64) -> f64 {
    match compare {
        Compare::Le | Compare::Lt => target + tolerance - value,
        Compare::Ge | Compare::Gt => value - (target - tolerance),
        Compare::Eq => tolerance - (value - target).abs(),
    }
}

fn holds(compare: Compare, m: f64) -> bool {
    match compare {
        Compare::Lt | Compare::Gt => m > 0.0,
        _ => m >= 0.0,
    }
}

fn evaluate_one(e: &Expectation, trace: &Trace) -> Verdict {
    let target = e.value.si;
    // An equality without a tolerance is read as "equal to the printed
    // precision of a double": a relative 1e-9.
    let tolerance = e.tolerance.map_or_else(
        || {
            if e.compare == Compare::Eq {
                1e-9 * target.abs().max(1e-300)
            } else {
                0.0
            }
        },
        |t| t.si,
    );
    let candidates: Vec<(String, &[f64])> = match &e.signal {
        Signal::Probe { probe, quantity } => {
            probe_series(trace, *probe, *quantity).into_iter().collect()
        }
        Signal::Belt(q) => (0..trace.probes.len())
            .filter_map(|p| probe_series(trace, p, *q))
            .collect(),
        Signal::Drive { drive, quantity } => {
            drive_series(trace, *drive, *quantity).into_iter().collect()
        }
    };
    // Over several probes the verdict is the worst one.
    let mut worst: Option<Verdict> = None;
    for (series, values) in candidates {
        let Some((value, time)) = aggregate(e.aggregate, values, &trace.time) else {
            continue;
        };
        let m = margin(e.compare, value, target, tolerance);
        let v = Verdict {
            text: e.text.clone(),
            passed: holds(e.compare, m),
            value,
            time,
            series,
            compare: e.compare.symbol(),
            target,
            tolerance,
            margin: m,
        };
        if worst.as_ref().is_none_or(|w| v.margin < w.margin) {
            worst = Some(v);
        }
    }
    worst.unwrap_or_else(|| Verdict {
        text: e.text.clone(),
        passed: false,
        value: f64::NAN,
        time: f64::NAN,
        series: "no recorded series".into(),
        compare: e.compare.symbol(),
        target,
        tolerance,
        margin: f64::NAN,
    })
}

pub fn evaluate(s: &Scenario, trace: &Trace) -> Vec<Verdict> {
    let mut out: Vec<Verdict> = s
        .expectations
        .iter()
        .map(|e| evaluate_one(e, trace))
        .collect();
    out.extend(trace.drives.iter().map(|d| slip_verdict(s, d, &trace.time)));
    out
}

/// The model keeps the belt stuck to the drive pulley (docs/model.md), so a
/// run in which the Euler-Eytelwein limit is exceeded fails with this
/// verdict, deciding value the least margin, time the first moment the
/// margin fell below `limits.min_slip_margin`.
fn slip_verdict(s: &Scenario, d: &crate::trace::DriveSeries, time: &[f64]) -> Verdict {
    let limit = s.limits.min_slip_margin.si;
    let first_below = d
        .slip_margin
        .iter()
        .zip(time)
        .find(|(m, _)| **m < limit)
        .map(|(_, t)| *t);
    let (least, least_time) = d
        .slip_margin
        .iter()
        .zip(time)
        .filter(|(m, _)| m.is_finite())
        .fold((f64::INFINITY, 0.0), |acc, (m, t)| {
            if *m < acc.0 {
                (*m, *t)
            } else {
                acc
            }
        });
    Verdict {
        text: format!(
            "no slip on the drive pulley of `{}` (slip margin >= {})",
            d.name, limit
        ),
        passed: first_below.is_none(),
        value: least,
        time: first_below.unwrap_or(least_time),
        series: format!("{}.slip_margin", d.name),
        compare: ">=",
        target: limit,
        tolerance: 0.0,
        margin: least - limit,
    }
}

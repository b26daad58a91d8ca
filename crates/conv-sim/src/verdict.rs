//! The scenario's `expect` lines evaluated on the trace, and the verdicts
//! every run carries (no slip on the drive pulley, the start completes).

use conv_sema::scenario::{
    Aggregate, DriveQuantity, Expectation, ProbeQuantity, Scenario, Signal, StandardValue, Start,
    TakeUpQuantity,
};
use conv_syntax::ast::Compare;
use serde::Serialize;

use crate::trace::{StrandPlace, Trace};
use conv_model::programme::{head_drive_index, Programme};
use conv_sema::fields::show;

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
    /// The SI unit of `value`, `target`, `tolerance` and `margin`: the unit
    /// of the deciding series in trace.csv's header (`rad/s` for an angular
    /// speed, `1` for a ratio), or the standard verdict's own (a safety
    /// factor); empty when no series was recorded.
    pub unit: &'static str,
    /// Why the verdict could not be judged (an input the scenario does not
    /// give); such a verdict neither passes nor fails and says so.
    pub not_applicable: Option<String>,
    /// A standard verdict (`standard.rs`: safety factor, sag, take-up,
    /// motor): a judgement of the design, not of the run's correctness.
    pub standard: bool,
}

impl Verdict {
    /// A built-in verdict that `value` (in the deciding series' unit, filled
    /// in later by [`fill_units`]) stays at or below `limit`: the run's
    /// carry-slack and take-up-stop verdicts.
    pub fn at_most(text: String, series: String, value: f64, time: f64, limit: f64) -> Verdict {
        let margin = limit - value;
        Verdict {
            text,
            passed: margin >= 0.0,
            value,
            time,
            series,
            compare: "<=",
            target: limit,
            tolerance: 0.0,
            margin,
            unit: "",
            not_applicable: None,
            standard: false,
        }
    }
}

/// The name of a probe quantity as the language writes it (`tension`).
pub fn probe_quantity_name(q: ProbeQuantity) -> &'static str {
    match q {
        ProbeQuantity::Speed => "speed",
        ProbeQuantity::Acceleration => "acceleration",
        ProbeQuantity::Jerk => "jerk",
        ProbeQuantity::Tension => "tension",
        ProbeQuantity::Position => "position",
    }
}

fn probe_series(trace: &Trace, probe: usize, q: ProbeQuantity) -> Option<(String, &[f64])> {
    let p = trace.probes.get(probe)?;
    let values = match q {
        ProbeQuantity::Speed => &p.speed,
        ProbeQuantity::Acceleration => &p.acceleration,
        ProbeQuantity::Jerk => &p.jerk,
        ProbeQuantity::Tension => &p.tension,
        ProbeQuantity::Position => &p.position,
    };
    Some((format!("{}.{}", p.name, probe_quantity_name(q)), values))
}

fn drive_series(trace: &Trace, drive: usize, q: DriveQuantity) -> Option<(String, &[f64])> {
    let d = trace.drives.iter().find(|d| d.index == drive)?;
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
        DriveQuantity::BeltSpeed => ("belt_speed", &d.belt_speed),
        DriveQuantity::PulleySlipSpeed => ("pulley_slip_speed", &d.pulley_slip_speed),
        DriveQuantity::PulleySlipDistance => ("pulley_slip_distance", &d.pulley_slip_distance),
        DriveQuantity::PulleySlipHeat => ("pulley_slip_heat", &d.pulley_slip_heat),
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
        // A standard value is one number of the run, never a series'.
        Aggregate::Value => None,
    }
}

/// The aggregate of one place of a strand, from its running aggregates.
fn strand_aggregate(a: Aggregate, p: &StrandPlace) -> Option<(f64, f64)> {
    if p.samples == 0 {
        return None;
    }
    Some(match a {
        Aggregate::Max => p.max,
        Aggregate::Min => p.min,
        Aggregate::MaxAbs => p.max_abs,
        Aggregate::Final => p.last,
        Aggregate::Value => return None,
    })
}

/// A standard verdict's value of the run (`standard::standard_value`):
/// value, time, and the series and place that decided; `None` when the run
/// recorded nothing to judge.
pub type StandardValues<'a> = dyn Fn(StandardValue) -> Option<(f64, f64, String)> + 'a;

/// Every candidate an expectation is judged on, each with its aggregated
/// value and time: one for a probe, drive or take-up signal; every probe for
/// `belt.*`; every place of the strand for `SEGMENT.*`; the run's one value
/// for a standard value.
fn candidates(
    e: &Expectation,
    trace: &Trace,
    standard: &StandardValues,
) -> Vec<(String, Option<(f64, f64)>)> {
    let over_series = |(name, values): (String, &[f64])| {
        let value = aggregate(e.aggregate, values, &trace.time);
        (name, value)
    };
    match &e.signal {
        Signal::Probe { probe, quantity } => probe_series(trace, *probe, *quantity)
            .into_iter()
            .map(over_series)
            .collect(),
        Signal::Belt(q) => strand_candidates(e, trace, None, *q),
        Signal::Drive { drive, quantity } => drive_series(trace, *drive, *quantity)
            .into_iter()
            .map(over_series)
            .collect(),
        Signal::TakeUp(quantity) => {
            let (name, values) = match quantity {
                TakeUpQuantity::Position => ("take_up.position", &trace.take_up_position),
                TakeUpQuantity::StopForce => ("take_up.stop_force", &trace.take_up_stop_force),
            };
            if values.is_empty() {
                Vec::new()
            } else {
                vec![over_series((name.to_string(), &values[..]))]
            }
        }
        Signal::Strand { element, quantity } => {
            strand_candidates(e, trace, Some(*element), *quantity)
        }
        Signal::Standard(value) => standard(*value)
            .map(|(value, time, series)| (series, Some((value, time))))
            .into_iter()
            .collect(),
    }
}

/// Every place of the recorded strand `element` (`None`: the whole belt)
/// with the expectation's aggregate.
fn strand_candidates(
    e: &Expectation,
    trace: &Trace,
    element: Option<usize>,
    quantity: ProbeQuantity,
) -> Vec<(String, Option<(f64, f64)>)> {
    trace
        .strands
        .iter()
        .filter(|s| s.element == element && s.quantity == quantity)
        .flat_map(|s| {
            s.places.iter().map(|p| {
                (
                    format!("{} at {}", s.name, p.name),
                    strand_aggregate(e.aggregate, p),
                )
            })
        })
        .collect()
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

fn evaluate_one(e: &Expectation, trace: &Trace, standard: &StandardValues) -> Verdict {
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
    // Over several candidates (probes, places of a strand) the verdict is
    // the worst one.
    let mut worst: Option<Verdict> = None;
    for (series, aggregated) in candidates(e, trace, standard) {
        let Some((value, time)) = aggregated else {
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
            // A standard value has its own unit (a safety factor is `1`);
            // a series' unit is its trace column's (`fill_units`).
            unit: match e.signal {
                Signal::Standard(value) => value.unit(),
                _ => "",
            },
            not_applicable: None,
            standard: false,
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
        unit: "",
        not_applicable: None,
        standard: false,
    })
}

/// The expectations and built-in verdicts of a run whose standard values are
/// not known (an expectation on one fails: nothing recorded decides it).
pub fn evaluate(s: &Scenario, trace: &Trace) -> Vec<Verdict> {
    evaluate_with(s, trace, &|_| None)
}

/// The expectations, with the run's standard values from `standard`, and
/// the built-in slip and start verdicts.
pub fn evaluate_with(s: &Scenario, trace: &Trace, standard: &StandardValues) -> Vec<Verdict> {
    let mut out: Vec<Verdict> = s
        .expectations
        .iter()
        .map(|e| evaluate_one(e, trace, standard))
        .collect();
    out.extend(trace.drives.iter().map(|d| slip_verdict(s, d, &trace.time)));
    // A stop during the start cuts the programme: the start never
    // completes and no TCU locks a clutch after it, so the verdicts that
    // judge the start's end are not applicable (with the reason); the
    // stop's own verdicts (`stop::verdicts`) judge the run.
    let cut = Programme::from_scenario(s)
        .ok()
        .and_then(|p| p.interrupted_at.map(|at| (at, p.end_of_start)));
    if let Some((at, end_of_start)) = cut {
        out.extend(interrupted_start_verdicts(s, trace, at, end_of_start));
        fill_units(&mut out, trace);
        return out;
    }
    out.extend(start_verdict(s, trace));
    // Every further clutch is judged; beside one, the programme drive's
    // clutch too: a locked further drive can hold the belt at its speed
    // while the programme drive's clutch slips on, and the start verdict,
    // which reads the belt, then passes (the generator's seed 7392).
    let has_clutch = |d: &&crate::trace::DriveSeries| {
        s.drives
            .iter()
            .any(|x| x.name == d.name && x.clutch.is_some())
    };
    let further_clutch = trace.drives.iter().skip(1).any(|d| has_clutch(&d));
    out.extend(
        trace
            .drives
            .iter()
            .enumerate()
            .filter(|(k, d)| has_clutch(d) && (*k > 0 || further_clutch))
            .map(|(_, d)| clutch_locked_verdict(d, &trace.time)),
    );
    fill_units(&mut out, trace);
    out
}

/// Gives every verdict without a unit of its own the unit of its deciding
/// series in the trace (the standard verdicts name theirs: a safety factor
/// is `1`); a series the trace does not record leaves it empty.
pub fn fill_units(verdicts: &mut [Verdict], trace: &Trace) {
    let columns = trace.columns();
    for v in verdicts.iter_mut().filter(|v| v.unit.is_empty()) {
        v.unit = columns
            .iter()
            .find(|c| c.name == v.series)
            .map_or("", |c| c.unit);
    }
}

/// Relative tolerance of the built-in verdict that the start completes: at
/// `end_of_start` the belt at the drive pulley must run within 2 % of the
/// programme's target speed. 2 % covers an induction motor's speed between
/// rated and synchronous (1 % for the paper's 1485 of 1500 rpm) with room for
/// the residual oscillation of the belt; a drive that stalls, a clutch that
/// cannot hold the belt or a speed loop that droops by several per cent
/// fails it (docs/model.md, section 4).
pub const START_SPEED_TOLERANCE: f64 = 0.02;

/// Every run must reach what its programme is for: the belt at the target
/// speed (a segmented start's last designed speed, a curve's target) by the
/// end of the start. The deciding value is the speed of the belt on the head
/// drive's pulley (the trace's `DRIVE.belt_speed`: the belt, not the rim,
/// which runs ahead of it when it slips) at the first output at or after
/// `end_of_start` at which the clutch is locked, at the latest when the
/// TCU's closing of the last slip ends (later than `end_of_start` only for a
/// last gear without a hold). A run that ends before the start does fails it.
fn start_verdict(s: &Scenario, trace: &Trace) -> Option<Verdict> {
    let head = head_drive_index(s);
    let programme = Programme::from_scenario(s).ok()?;
    let last = *programme.steps.last()?;
    let belt_target = last.designed_speed;
    let target = belt_target;
    let tolerance = START_SPEED_TOLERANCE * target.abs();
    let drive = trace.drives.first()?;
    // The TCU closes the slip left at the end of the last ramp within the
    // last hold; a last gear without a hold has it closed in the run, over
    // a quarter of its ramp after end_of_start (`slip_closing_time`), and
    // until then the belt runs at the speed the ramp's tracking reached. So
    // the belt is judged at the first output at or after end_of_start at
    // which the clutch is locked, and at the latest when that closing ends.
    let end_of_start = programme.end_of_start;
    // Only a segmented start through a clutch has a TCU closing a slip.
    let tcu_closes = matches!(s.start, Start::Segmented(_))
        && s.drives.get(head).is_some_and(|d| d.clutch.is_some());
    let closing_end = if tcu_closes {
        (last.ramp_start + last.ramp + crate::model::slip_closing_time(&last)).max(end_of_start)
    } else {
        end_of_start
    };
    // Output times are multiples of the output interval, which need not
    // divide end_of_start; roundoff must not skip the sample at it.
    let reached = |t: f64, limit: f64| t >= limit - 1e-9 * limit.abs().max(1.0);
    let at_end = (0..trace.time.len()).find(|&i| {
        let t = trace.time[i];
        reached(t, end_of_start) && (drive.clutch_slip[i] == 0.0 || reached(t, closing_end))
    });
    let by = if closing_end > end_of_start {
        format!(
            "by end_of_start ({}), or once its clutch has locked after it, by {} (the last gear has no hold: the TCU closes its slip in the run)",
            show(end_of_start, "s"),
            show(closing_end, "s")
        )
    } else {
        format!("by end_of_start ({})", show(end_of_start, "s"))
    };
    let mut text = format!(
        "the start completes: the belt at `{}` runs at {} +- {} % {by}",
        drive.name,
        show(belt_target, "m/s"),
        START_SPEED_TOLERANCE * 100.0,
    );
    let (value, time, margin) = match at_end {
        Some(i) => {
            let value = drive.belt_speed[i];
            (value, trace.time[i], tolerance - (value - target).abs())
        }
        None => {
            text.push_str(&format!(
                "; the run ends at {}, before the start does",
                show(trace.time.last().copied().unwrap_or(0.0), "s")
            ));
            let value = drive.belt_speed.last().copied().unwrap_or(f64::NAN);
            (
                value,
                trace.time.last().copied().unwrap_or(f64::NAN),
                f64::NAN,
            )
        }
    };
    Some(Verdict {
        text,
        passed: margin >= 0.0,
        value,
        time,
        series: format!("{}.belt_speed", drive.name),
        compare: "==",
        target,
        tolerance,
        margin,
        unit: "",
        not_applicable: None,
        standard: false,
    })
}

/// The start verdict and the clutch verdicts of a run whose start a stop at
/// `at` cuts before `end_of_start`: not applicable, each with the reason, so
/// that the report says why the start is not judged rather than leave it
/// out (or fail a start the scenario itself interrupts).
fn interrupted_start_verdicts(
    s: &Scenario,
    trace: &Trace,
    at: f64,
    end_of_start: f64,
) -> Vec<Verdict> {
    let reason = format!(
        "the stop at {} cuts the start, which was to end at {}: the start does not complete, the stop's verdicts judge the run",
        show(at, "s"),
        show(end_of_start, "s")
    );
    let not_applicable = |text: String, series: String| Verdict {
        text,
        passed: true,
        value: f64::NAN,
        time: f64::NAN,
        series,
        compare: "",
        target: f64::NAN,
        tolerance: 0.0,
        margin: f64::NAN,
        unit: "",
        not_applicable: Some(reason.clone()),
        standard: false,
    };
    let mut out = Vec::new();
    if let Some(drive) = trace.drives.first() {
        out.push(not_applicable(
            format!(
                "the start completes: the belt at `{}` runs at its target speed",
                drive.name
            ),
            format!("{}.belt_speed", drive.name),
        ));
    }
    // The clutches the run would judge at its end (`evaluate_with`).
    let has_clutch = |d: &crate::trace::DriveSeries| {
        s.drives
            .iter()
            .any(|x| x.name == d.name && x.clutch.is_some())
    };
    let further_clutch = trace.drives.iter().skip(1).any(has_clutch);
    for (k, d) in trace.drives.iter().enumerate() {
        if has_clutch(d) && (k > 0 || further_clutch) {
            out.push(not_applicable(
                format!("the clutch of `{}` is locked at the end of the run", d.name),
                format!("{}.clutch_slip", d.name),
            ));
        }
    }
    out
}

/// An AMT drive's clutch locked at the end of the run, for every clutch of
/// a run with several AMT drives. The start verdict judges the belt at the
/// programme drive: a further clutch too weak for its share slips on at its
/// capacity (heating for as long as the belt runs) while the belt reaches
/// its speed, and a locked further drive can hold the belt's speed while
/// the programme drive's clutch slips on. Judged at the last output, not at `end_of_start`:
/// under a curve start the TCU closes every slip only after the curve
/// (docs/model.md, section 4). Deciding value: the clutch's slip there,
/// rad/s (0 when locked).
fn clutch_locked_verdict(d: &crate::trace::DriveSeries, time: &[f64]) -> Verdict {
    let slip = d.clutch_slip.last().copied().unwrap_or(f64::NAN);
    let t = time.last().copied().unwrap_or(f64::NAN);
    // A locked clutch's slip is the difference of two equal speeds, 0 or a
    // roundoff of the motor speed (2.8e-14 rad/s at 157 rad/s seen); one
    // the TCU is still closing is many orders above it.
    let roundoff = 1e-12 * d.motor_speed.last().copied().unwrap_or(0.0).abs().max(1.0);
    Verdict {
        text: format!(
            "the clutch of `{}` is locked at the end of the run (clutch slip == 0, to roundoff)",
            d.name
        ),
        passed: slip.abs() <= roundoff,
        value: slip,
        time: t,
        series: format!("{}.clutch_slip", d.name),
        compare: "==",
        target: 0.0,
        tolerance: roundoff,
        margin: roundoff - slip.abs(),
        unit: "",
        not_applicable: None,
        standard: false,
    }
}

/// A run in which the Euler-Eytelwein limit is exceeded fails with this
/// verdict, deciding value the least margin, time the first moment the
/// margin fell below `limits.min_slip_margin` or the belt slipped on the
/// pulley. The belt's own speed on the pulley is modelled (`pulley_slip`):
/// while it slips, the friction passes the capacity and the tension
/// difference follows it, so the margin stays near 1, and the slip speed
/// beyond the creep regime is what says that the pulley slipped.
fn slip_verdict(s: &Scenario, d: &crate::trace::DriveSeries, time: &[f64]) -> Verdict {
    let limit = s.limits.min_slip_margin.si;
    let creep_speed = s
        .drives
        .iter()
        .find(|drive| drive.name == d.name)
        .map_or(f64::INFINITY, |drive| drive.pulley.creep_speed.si);
    let below = d
        .slip_margin
        .iter()
        .zip(time)
        .find(|(m, _)| **m < limit)
        .map(|(_, t)| *t);
    let slipped = d
        .pulley_slip_speed
        .iter()
        .zip(time)
        .find(|(u, _)| crate::pulley_slip::slips(**u, creep_speed))
        .map(|(_, t)| *t);
    let first_below = match (below, slipped) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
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
        unit: "",
        not_applicable: None,
        standard: false,
    }
}

//! The report's content, derived once from a run and rendered by every
//! format: the JSON report is this struct serialised (schema in
//! `docs/reports.md`), and the text, Markdown and HTML reports print it.
//!
//! Numbers are rounded to [`DIGITS`] significant digits when the report is
//! built, so that every format shows the same value and a snapshot does not
//! change with the last bits of a floating-point sum. Values that do not
//! exist (a slip margin while nothing is transmitted, a peak in an empty
//! window) are `None`, `null` in JSON and `-` in the tables.

use std::path::Path;

use serde::Serialize;

use crate::run::{NamedPeak, Run, Trace};

/// Bumped whenever a field of the JSON report is renamed, removed or changes
/// meaning; adding a field keeps the version.
pub const SCHEMA_VERSION: u32 = 1;

/// Significant digits kept in every reported number.
pub const DIGITS: usize = 6;

/// Conversion from rad/s to rpm.
pub const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;

/// Rounds to [`DIGITS`] significant digits; `None` for NaN and infinities.
pub fn round(x: f64) -> Option<f64> {
    if !x.is_finite() {
        return None;
    }
    conv_units::sig(x, DIGITS).parse().ok()
}

fn round_opt(x: Option<f64>) -> Option<f64> {
    x.and_then(round)
}

/// A value and when it happened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct At {
    pub value: Option<f64>,
    /// s.
    pub time: Option<f64>,
}

impl At {
    fn new(value: Option<f64>, time: Option<f64>) -> At {
        At {
            value: round_opt(value),
            time: round_opt(time),
        }
    }

    fn from_peak(p: crate::run::Peak) -> At {
        At::new(p.value, p.time)
    }
}

/// The peaks of one probe inside one gear window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbePeaks {
    pub probe: String,
    /// Largest |acceleration|, m/s^2.
    pub acceleration: At,
    /// Largest |jerk|, m/s^3.
    pub jerk: At,
    /// Largest tension, N.
    pub tension: At,
}

/// One gear step, from its ramp start to the end of its hold.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GearRow {
    pub gear: usize,
    /// s.
    pub start: f64,
    /// s.
    pub end: f64,
    /// m/s.
    pub designed_speed: Option<f64>,
    /// Head pulley rim speed at the end of the window, m/s.
    pub achieved_speed: Option<f64>,
    /// AMT output-shaft speed at the end of the window, rpm.
    pub output_speed_rpm: Option<f64>,
    pub probes: Vec<ProbePeaks>,
    /// Largest tight-side tension, N.
    pub tight_tension: At,
    /// Least slip margin of the drive pulley (1 = about to slip).
    pub least_slip_margin: At,
    /// Slip heat of the clutch engagement in this window, J.
    pub clutch_heat: Option<f64>,
    /// Largest |motor torque|, N*m.
    pub motor_peak_torque: At,
    /// Largest |AMT output-shaft jerk|, rad/s^3.
    pub output_peak_jerk: At,
    /// When the clutch locked, s.
    pub lock_time: Option<f64>,
}

/// One gear shift: power is cut from `start` to `end`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShiftRow {
    /// s.
    pub start: f64,
    /// s.
    pub end: f64,
    /// The gear engaged after the shift, 0 if the trace ends in neutral.
    pub into_gear: u32,
    /// Loss of the first probe's speed across the shift, m/s.
    pub speed_drop: Option<f64>,
    /// Largest |jerk| over the probes during the shift, m/s^3.
    pub peak_jerk: At,
}

/// One expectation of the scenario and the value that decided it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerdictRow {
    pub text: String,
    pub passed: bool,
    /// The series that decided (the worst probe for `belt.*`).
    pub series: String,
    /// Unit of `value`, `target` and `margin` (SI, from the trace header).
    pub unit: String,
    pub value: Option<f64>,
    /// s.
    pub time: Option<f64>,
    pub compare: String,
    pub target: Option<f64>,
    pub tolerance: Option<f64>,
    /// How far inside (positive) or outside (negative) the limit.
    pub margin: Option<f64>,
    /// `value` in rpm when the series is an angular speed.
    pub value_rpm: Option<f64>,
    /// Why a standard verdict could not be judged (an input not given); it
    /// then counts neither as passed nor as failed.
    pub not_applicable: Option<String>,
}

/// A final value of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FinalValue {
    pub name: String,
    pub unit: String,
    pub value: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlipRow {
    /// e^(mu alpha).
    pub euler_factor: Option<f64>,
    pub least_margin: At,
    /// s.
    pub first_slip_time: Option<f64>,
    pub samples_slipping: usize,
    /// The least pulley friction coefficient that avoids slip over the run.
    pub required_friction: Option<f64>,
    /// s: when the belt first slipped on the pulley (beyond its creep).
    pub first_belt_slip_time: Option<f64>,
    pub samples_belt_slipping: usize,
    /// m/s.
    pub max_slip_speed: At,
    /// W.
    pub max_slip_power: At,
    /// m.
    pub max_slip_distance: At,
    /// J.
    pub slip_heat: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TakeUpRow {
    /// m.
    pub min_position: At,
    /// m.
    pub max_position: At,
    /// m.
    pub travel: Option<f64>,
    pub travel_exceeded: bool,
}

/// Where the motor's work went, J.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyRow {
    pub motor_work: Option<f64>,
    pub stored_change: Option<f64>,
    pub clutch_heat: Option<f64>,
    pub drive_losses: Option<f64>,
    pub belt_damping: Option<f64>,
    pub resistance_work: Option<f64>,
    pub pulley_slip_heat: Option<f64>,
    pub events: Option<f64>,
    /// Work a winch take-up did on the belt, a source beside the motor's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub take_up_work: Option<f64>,
    pub relative_residual: Option<f64>,
}

/// A warning of the run, as summary.json has it, numbers rounded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WarningRow {
    pub code: String,
    pub message: String,
    pub place: String,
    pub time: Option<f64>,
    pub value: Option<f64>,
    pub unit: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeRow {
    pub element: usize,
    pub from: String,
    pub to: String,
    /// N.
    pub max: At,
    /// N.
    pub min: At,
}

/// Solver counters that do not depend on the machine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverRow {
    pub steps: i64,
    pub rhs_evals: i64,
    pub jac_evals: i64,
    pub reinits: u64,
    pub clutch_events: u64,
    pub states: usize,
}

/// A figure of the HTML report and the paper figure it corresponds to.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigureRef {
    pub id: String,
    pub title: String,
    pub paper: String,
}

/// Everything a report shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub schema_version: u32,
    pub scenario: String,
    /// The scenario file, when the caller named it.
    pub scenario_file: Option<String>,
    /// True when every expectation passed (and there is at least none failing).
    pub passed: bool,
    pub expectations_passed: usize,
    pub expectations_failed: usize,
    /// End of the start programme (last hold), s.
    pub start_duration: Option<f64>,
    /// End of the run, s.
    pub end_time: Option<f64>,
    pub samples: usize,
    pub probes: Vec<String>,
    pub drive: Option<String>,
    /// The drive has an AMT gear table: the report shows gears, shifts and
    /// the AMT output shaft.
    pub gearbox: bool,
    /// The drive has a clutch: the report shows its slip heat.
    pub clutch: bool,
    pub verdicts: Vec<VerdictRow>,
    /// The run's warnings (a slack belt), shown right after the verdicts.
    pub warnings: Vec<WarningRow>,
    pub finals: Vec<FinalValue>,
    pub gears: Vec<GearRow>,
    pub shifts: Vec<ShiftRow>,
    pub slip: Option<SlipRow>,
    pub take_up: Option<TakeUpRow>,
    /// Every element that went slack (`slack.rs`).
    pub slack: Vec<crate::slack::SlackRow>,
    /// The gravity take-up's end stops (`slack.rs`).
    pub take_up_stops: Option<crate::slack::StopRow>,
    /// The stop after the start (`stop.rs`); absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop: Option<crate::stop::StopRow>,
    /// The drive trips (`trip.rs`); absent without one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trips: Vec<crate::trip::TripRow>,
    pub energy: Option<EnergyRow>,
    pub envelope: Vec<EnvelopeRow>,
    pub solver: Option<SolverRow>,
    pub figures: Vec<FigureRef>,
    /// One row per drive when the belt has several (empty for one, whose
    /// values the final values and the slip section already show).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub drives: Vec<DriveRow>,
}

/// One drive of a belt with several: its tensions, torque and slip margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DriveRow {
    pub name: String,
    /// Final tight-side (arriving) and loose-side (leaving) tension, N.
    pub final_tight_tension: Option<f64>,
    pub final_loose_tension: Option<f64>,
    /// Largest tight-side tension, N.
    pub peak_tight_tension: At,
    /// Final motor torque, N*m.
    pub final_motor_torque: Option<f64>,
    /// Largest |motor torque|, N*m.
    pub peak_motor_torque: At,
    /// Least slip margin of its pulley (1 = about to slip).
    pub least_slip_margin: At,
    /// The built-in verdict "no slip on the drive pulley" of this drive.
    pub slip_passed: Option<bool>,
}

/// The per-drive rows of a run with several drives (`Report::drives`).
fn drive_rows(trace: &Trace, verdicts: &[VerdictRow]) -> Vec<DriveRow> {
    let names = trace.drives();
    if names.len() < 2 {
        return Vec::new();
    }
    let all = |_: usize| true;
    names
        .into_iter()
        .map(|d| {
            let values = |q: &str| trace.values(&format!("{d}.{q}")).unwrap_or(&[]);
            let last = |q: &str| round_opt(values(q).last().copied());
            let least = {
                let negated: Vec<f64> = values("slip_margin").iter().map(|m| -m).collect();
                let p = peak_max(trace, &negated, all);
                At::new(p.value.map(|v| -v), p.time)
            };
            let series = format!("{d}.slip_margin");
            DriveRow {
                final_tight_tension: last("tight_tension"),
                final_loose_tension: last("loose_tension"),
                peak_tight_tension: peak_max(trace, values("tight_tension"), all),
                final_motor_torque: last("motor_torque"),
                peak_motor_torque: peak_abs(trace, values("motor_torque"), all),
                least_slip_margin: least,
                slip_passed: verdicts
                    .iter()
                    .find(|v| v.series == series)
                    .map(|v| v.passed),
                name: d,
            }
        })
        .collect()
}

/// Largest |value| of `values` over the samples `keep` selects, first time
/// it occurs.
fn peak_abs(trace: &Trace, values: &[f64], keep: impl Fn(usize) -> bool) -> At {
    let mut best: Option<(f64, f64)> = None;
    for (i, &v) in values.iter().enumerate() {
        if !keep(i) || !v.is_finite() {
            continue;
        }
        let v = v.abs();
        if best.is_none_or(|(b, _)| v > b) {
            best = Some((v, trace.time[i]));
        }
    }
    At::new(best.map(|b| b.0), best.map(|b| b.1))
}

/// Largest signed value, first time it occurs.
fn peak_max(trace: &Trace, values: &[f64], keep: impl Fn(usize) -> bool) -> At {
    let mut best: Option<(f64, f64)> = None;
    for (i, &v) in values.iter().enumerate() {
        if !keep(i) || !v.is_finite() {
            continue;
        }
        if best.is_none_or(|(b, _)| v > b) {
            best = Some((v, trace.time[i]));
        }
    }
    At::new(best.map(|b| b.0), best.map(|b| b.1))
}

fn unit_of(trace: &Trace, series: &str) -> String {
    trace
        .column(series)
        .map_or_else(String::new, |c| c.unit.clone())
}

fn is_angular_speed(unit: &str) -> bool {
    unit == "rad/s"
}

/// Whether the drive has a gearbox and a clutch, from summary.json's
/// `drive`. A run written before that field existed says it by what it
/// recorded: shifts or several gear windows mean a gearbox, slip heat means
/// a clutch.
pub(crate) fn drive_parts(run: &Run) -> (bool, bool) {
    if let Some(d) = &run.summary.drive {
        return (d.gearbox, d.clutch);
    }
    let gearbox = run.summary.gears.len() > 1 || !run.trace.shift_windows().is_empty();
    let clutch = run.trace.drives().first().is_some_and(|d| {
        run.trace
            .values(&format!("{d}.clutch_heat"))
            .is_some_and(|v| v.iter().any(|&q| q > 0.0))
    });
    (gearbox, clutch)
}

/// Derives the report from a run; `scenario` is the scenario file to name.
pub fn build(run: &Run, scenario: Option<&Path>) -> Report {
    let trace = &run.trace;
    let summary = &run.summary;
    let probes = trace.probes();
    let drive = trace.drives().into_iter().next();
    let (gearbox, clutch) = drive_parts(run);
    let verdicts: Vec<VerdictRow> = summary
        .verdicts
        .iter()
        .map(|v| {
            let unit = v
                .unit
                .clone()
                .filter(|u| !u.is_empty())
                .unwrap_or_else(|| unit_of(trace, &v.series));
            VerdictRow {
                not_applicable: v.not_applicable.clone(),
                text: v.text.clone(),
                passed: v.passed,
                series: v.series.clone(),
                value: round_opt(v.value),
                time: round_opt(v.time),
                compare: v.compare.clone(),
                target: round_opt(v.target),
                tolerance: round_opt(v.tolerance),
                margin: round_opt(v.margin),
                value_rpm: if is_angular_speed(&unit) {
                    round_opt(v.value.map(|x| x * RPM_PER_RAD_S))
                } else {
                    None
                },
                unit,
            }
        })
        .collect();
    let drives = drive_rows(trace, &verdicts);
    let failed = verdicts.iter().filter(|v| !v.passed).count();
    let judged = verdicts
        .iter()
        .filter(|v| v.not_applicable.is_none())
        .count();

    let mut finals = Vec::new();
    let mut final_of = |name: String| {
        if let Some(c) = trace.column(&name) {
            let last = c.values.last().copied();
            finals.push(FinalValue {
                name: name.clone(),
                unit: c.unit.clone(),
                value: round_opt(last),
            });
            if is_angular_speed(&c.unit) {
                finals.push(FinalValue {
                    name,
                    unit: "rpm".into(),
                    value: round_opt(last.map(|x| x * RPM_PER_RAD_S)),
                });
            }
        }
    };
    for p in &probes {
        final_of(format!("{p}.speed"));
    }
    for p in &probes {
        final_of(format!("{p}.tension"));
    }
    if let Some(d) = &drive {
        for q in [
            "output_speed",
            "motor_speed",
            "tight_tension",
            "loose_tension",
        ] {
            final_of(format!("{d}.{q}"));
        }
        if clutch {
            final_of(format!("{d}.clutch_heat"));
        }
    }

    let output_speed = drive
        .as_ref()
        .and_then(|d| trace.values(&format!("{d}.output_speed")));
    let gears = summary
        .gears
        .iter()
        .map(|g| {
            // The summary's peaks, not the trace's: they include the state
            // on each side of every event between outputs (a clutch
            // lock-up's transient), which the trace's grid does not hold.
            let named = |peaks: &[NamedPeak], name: String| {
                peaks
                    .iter()
                    .find(|p| p.name == name)
                    .map_or_else(At::default, |p| At::new(p.value, p.time))
            };
            let probe_peaks = probes
                .iter()
                .map(|p| ProbePeaks {
                    probe: p.clone(),
                    acceleration: named(&g.peak_accelerations, format!("{p}.acceleration")),
                    jerk: named(&g.peak_jerks, format!("{p}.jerk")),
                    tension: named(&g.peak_tensions, format!("{p}.tension")),
                })
                .collect();
            let tight = g
                .peak_tensions
                .iter()
                .find(|p| p.name.ends_with(".tight_tension"))
                .map_or_else(At::default, |p| At::new(p.value, p.time));
            let rpm = output_speed.and_then(|w| {
                trace
                    .index_at(g.end)
                    .and_then(|i| w.get(i))
                    .map(|x| x * RPM_PER_RAD_S)
            });
            GearRow {
                gear: g.gear,
                start: round(g.start).unwrap_or(g.start),
                end: round(g.end).unwrap_or(g.end),
                designed_speed: round_opt(g.designed_speed),
                achieved_speed: round_opt(g.achieved_speed),
                output_speed_rpm: round_opt(rpm),
                probes: probe_peaks,
                tight_tension: tight,
                least_slip_margin: At::from_peak(g.least_slip_margin),
                // A drive without a clutch has no slip heat: absent, not 0.
                clutch_heat: round_opt(g.clutch_heat).filter(|_| clutch),
                motor_peak_torque: At::from_peak(g.motor_peak_torque),
                output_peak_jerk: At::from_peak(g.peak_output_jerk),
                lock_time: round_opt(g.lock_time),
            }
        })
        .collect();

    let first_speed = probes
        .first()
        .and_then(|p| trace.values(&format!("{p}.speed")));
    let shifts = trace
        .shift_windows()
        .into_iter()
        .map(|(start, end)| {
            let keep = |i: usize| {
                let t = trace.time[i];
                t >= start && t < end
            };
            let mut peak = At::default();
            for p in &probes {
                let j = peak_abs(
                    trace,
                    trace.values(&format!("{p}.jerk")).unwrap_or(&[]),
                    keep,
                );
                if j.value > peak.value {
                    peak = j;
                }
            }
            let speed_drop = first_speed.and_then(|v| {
                let i0 = trace.index_at(start)?;
                let i1 = trace.index_at(end)?;
                Some(v[i0] - v[i1])
            });
            ShiftRow {
                start: round(start).unwrap_or(start),
                end: round(end).unwrap_or(end),
                into_gear: trace.index_at(end).map_or(0, |i| trace.gear[i]),
                speed_drop: round_opt(speed_drop),
                peak_jerk: peak,
            }
        })
        .collect();

    Report {
        schema_version: SCHEMA_VERSION,
        scenario: summary.scenario.clone(),
        scenario_file: scenario.map(|p| p.display().to_string()),
        passed: failed == 0,
        expectations_passed: judged - failed,
        expectations_failed: failed,
        start_duration: round_opt(summary.end_of_start),
        end_time: round_opt(summary.end_time.or(trace.time.last().copied())),
        samples: trace.len(),
        probes: probes.clone(),
        drive,
        gearbox,
        clutch,
        verdicts,
        finals,
        gears,
        shifts,
        slip: summary.slip.as_ref().map(|s| SlipRow {
            euler_factor: round_opt(s.euler_factor),
            least_margin: At::from_peak(s.least_margin),
            first_slip_time: round_opt(s.first_slip_time),
            samples_slipping: s.samples_slipping,
            required_friction: round_opt(s.required_friction),
            first_belt_slip_time: round_opt(s.first_belt_slip_time),
            samples_belt_slipping: s.samples_belt_slipping,
            max_slip_speed: At::from_peak(s.max_slip_speed),
            max_slip_power: At::from_peak(s.max_slip_power),
            max_slip_distance: At::from_peak(s.max_slip_distance),
            slip_heat: round_opt(s.slip_heat),
        }),
        take_up: summary.take_up.as_ref().map(|t| TakeUpRow {
            min_position: At::from_peak(t.min_position),
            max_position: At::from_peak(t.max_position),
            travel: round_opt(t.travel),
            travel_exceeded: t.travel_exceeded,
        }),
        slack: crate::slack::slack_rows(summary),
        take_up_stops: crate::slack::stop_row(summary),
        stop: crate::stop::stop_row(summary),
        trips: crate::trip::trip_rows(summary),
        energy: summary.energy.as_ref().map(|e| EnergyRow {
            motor_work: round_opt(e.motor_work),
            stored_change: round_opt(e.stored_change),
            clutch_heat: round_opt(e.clutch_heat).filter(|_| clutch),
            drive_losses: round_opt(e.drive_losses),
            belt_damping: round_opt(e.belt_damping),
            resistance_work: round_opt(e.resistance_work),
            pulley_slip_heat: round_opt(e.pulley_slip_heat),
            events: round_opt(e.events),
            take_up_work: round_opt(e.take_up_work),
            // The residual is solver noise; three digits say all there is.
            relative_residual: e
                .relative_residual
                .and_then(|r| conv_units::sig(r, 3).parse().ok()),
        }),
        warnings: summary
            .warnings
            .iter()
            .map(|w| WarningRow {
                code: w.code.clone(),
                message: w.message.clone(),
                place: w.place.clone(),
                time: round_opt(w.time),
                value: round_opt(w.value),
                unit: w.unit.clone(),
            })
            .collect(),
        envelope: summary
            .envelope
            .iter()
            .map(|e| EnvelopeRow {
                element: e.element,
                from: e.from.clone(),
                to: e.to.clone(),
                max: At::from_peak(e.max),
                min: At::from_peak(e.min),
            })
            .collect(),
        solver: summary.stats.as_ref().map(|s| SolverRow {
            steps: s.steps,
            rhs_evals: s.rhs_evals,
            jac_evals: s.jac_evals,
            reinits: s.reinits,
            clutch_events: s.clutch_events,
            states: s.states,
        }),
        figures: crate::plot::figure_list(run)
            .into_iter()
            .map(|(id, title, paper)| FigureRef { id, title, paper })
            .collect(),
        drives,
    }
}

/// The JSON report, pretty-printed, ending in a newline.
pub fn render_json(report: &Report) -> String {
    let mut s =
        serde_json::to_string_pretty(report).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    s.push('\n');
    s
}

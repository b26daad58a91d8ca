//! Reading a run directory back: `trace.csv` with a small parser of our own
//! (numbers, phase names and `nan`/`inf`, never quoted) and `summary.json`
//! into structs that mirror the simulator's serde output. Numbers that the
//! simulator could not represent in JSON (an infinite slip margin, a peak
//! that never happened) arrive as `null` and are `None` here.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::ReportError;

/// One numeric column of the trace.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// `front.speed`, `head.tight_tension`, `command.acceleration`, ...
    pub name: String,
    /// The unit written in the header, e.g. `m/s^2`.
    pub unit: String,
    pub values: Vec<f64>,
}

/// The trace as recorded: one row per output sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// s.
    pub time: Vec<f64>,
    /// Programme phase of each sample (`ramp`, `hold`, `release`, ...).
    pub phase: Vec<String>,
    /// Engaged gear, 1-based; 0 in neutral.
    pub gear: Vec<u32>,
    pub columns: Vec<Column>,
}

/// Phases in which the drive delivers power; every other phase of the
/// programme is part of a gear shift (`PhaseKind::is_shift`, the model's own
/// list). A name no phase has is no power phase.
pub fn is_power_phase(phase: &str) -> bool {
    conv_model::programme::PhaseKind::from_name(phase).is_some_and(|k| !k.is_shift())
}

impl Trace {
    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    pub fn values(&self, name: &str) -> Option<&[f64]> {
        self.column(name).map(|c| c.values.as_slice())
    }

    /// Names of the prefixes that own a column with `suffix`, in header order.
    fn owners(&self, suffix: &str) -> Vec<String> {
        self.columns
            .iter()
            .filter_map(|c| c.name.strip_suffix(suffix))
            .filter(|p| !p.is_empty() && *p != "command")
            .map(str::to_string)
            .collect()
    }

    /// Probe names in the order the scenario declared them.
    pub fn probes(&self) -> Vec<String> {
        self.owners(".speed")
            .into_iter()
            .filter(|p| self.column(&format!("{p}.tension")).is_some())
            .collect()
    }

    /// Drive names (the recorded drives own a `tight_tension` column).
    pub fn drives(&self) -> Vec<String> {
        self.owners(".tight_tension")
    }

    /// The shift intervals: maximal runs of samples in a shift phase, as
    /// (first sample time, time of the next power sample). A shift that runs
    /// to the end of the trace ends at the last sample.
    pub fn shift_windows(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut start: Option<f64> = None;
        for (i, p) in self.phase.iter().enumerate() {
            let t = self.time[i];
            match (is_power_phase(p), start) {
                (false, None) => start = Some(t),
                (true, Some(s)) => {
                    out.push((s, t));
                    start = None;
                }
                _ => {}
            }
        }
        if let (Some(s), Some(&t)) = (start, self.time.last()) {
            out.push((s, t));
        }
        out
    }

    /// Index of the last sample at or before `t`, if any.
    pub fn index_at(&self, t: f64) -> Option<usize> {
        self.time.partition_point(|&x| x <= t).checked_sub(1)
    }
}

fn parse_number(field: &str) -> Option<f64> {
    // Rust's parser accepts `nan`, `inf` and `-inf` as the simulator writes them.
    field.trim().parse::<f64>().ok()
}

/// Splits `name[unit]` into its parts; a header without a unit has unit "1".
fn split_header(field: &str) -> (String, String) {
    match field
        .trim()
        .strip_suffix(']')
        .and_then(|f| f.split_once('['))
    {
        Some((name, unit)) => (name.to_string(), unit.to_string()),
        None => (field.trim().to_string(), "1".to_string()),
    }
}

/// Parses the text of a `trace.csv`; `path` only names the file in errors.
pub fn parse_trace(text: &str, path: &Path) -> Result<Trace, ReportError> {
    let err = |line: usize, message: String| ReportError::Trace {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let (_, header) = lines
        .next()
        .ok_or_else(|| err(1, "the file is empty; it needs a header line".into()))?;
    let fields: Vec<&str> = header.split(',').collect();
    if fields.len() < 3
        || split_header(fields[0]).0 != "time"
        || fields[1].trim() != "phase"
        || fields[2].trim() != "gear"
    {
        return Err(err(
            1,
            format!("the header must start with `time[s],phase,gear`, found `{header}`"),
        ));
    }
    let mut trace = Trace {
        columns: fields[3..]
            .iter()
            .map(|f| {
                let (name, unit) = split_header(f);
                Column {
                    name,
                    unit,
                    values: Vec::new(),
                }
            })
            .collect(),
        ..Trace::default()
    };
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let n = i + 1;
        let row: Vec<&str> = line.split(',').collect();
        if row.len() != fields.len() {
            return Err(err(
                n,
                format!("{} fields where the header has {}", row.len(), fields.len()),
            ));
        }
        let t = parse_number(row[0]).ok_or_else(|| err(n, format!("bad time `{}`", row[0])))?;
        let gear = row[2]
            .trim()
            .parse::<u32>()
            .map_err(|_| err(n, format!("bad gear `{}`", row[2])))?;
        trace.time.push(t);
        trace.phase.push(row[1].trim().to_string());
        trace.gear.push(gear);
        for (c, field) in trace.columns.iter_mut().zip(&row[3..]) {
            let v = parse_number(field)
                .ok_or_else(|| err(n, format!("bad number `{field}` in `{}`", c.name)))?;
            c.values.push(v);
        }
    }
    Ok(trace)
}

/// A value and when it happened; either may be `null` in the JSON.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct Peak {
    pub value: Option<f64>,
    pub time: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct NamedPeak {
    pub name: String,
    pub value: Option<f64>,
    pub time: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct SignalSummary {
    pub name: String,
    pub unit: String,
    pub final_value: Option<f64>,
    pub max: Option<f64>,
    pub max_time: Option<f64>,
    pub min: Option<f64>,
    pub min_time: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct GearSummary {
    pub gear: usize,
    pub start: f64,
    pub end: f64,
    pub designed_speed: Option<f64>,
    pub achieved_speed: Option<f64>,
    pub peak_acceleration: Peak,
    pub peak_jerk: Peak,
    pub peak_output_jerk: Peak,
    pub peak_tensions: Vec<NamedPeak>,
    pub peak_accelerations: Vec<NamedPeak>,
    pub peak_jerks: Vec<NamedPeak>,
    pub least_slip_margin: Peak,
    pub clutch_heat: Option<f64>,
    pub motor_peak_torque: Peak,
    pub lock_time: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct ElementEnvelope {
    pub element: usize,
    pub from: String,
    pub to: String,
    pub max: Peak,
    pub min: Peak,
    /// Centre of the element along the loop from the head, m, when every
    /// segment has a length.
    pub position: Option<f64>,
    /// The belt segment the element belongs to.
    pub segment: String,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct SlipSummary {
    pub euler_factor: Option<f64>,
    pub first_slip_time: Option<f64>,
    pub samples_slipping: usize,
    pub least_margin: Peak,
    pub required_friction: Option<f64>,
    pub creep_speed: Option<f64>,
    pub first_belt_slip_time: Option<f64>,
    pub samples_belt_slipping: usize,
    pub max_slip_speed: Peak,
    pub max_slip_power: Peak,
    pub max_slip_distance: Peak,
    pub slip_heat: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct TakeUpSummary {
    pub min_position: Peak,
    pub max_position: Peak,
    pub travel: Option<f64>,
    pub travel_exceeded: bool,
    pub stops: crate::slack::StopSummary,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct EnergyBalance {
    pub motor_work: Option<f64>,
    pub stored_change: Option<f64>,
    pub clutch_heat: Option<f64>,
    pub drive_losses: Option<f64>,
    pub belt_damping: Option<f64>,
    pub resistance_work: Option<f64>,
    pub pulley_slip_heat: Option<f64>,
    pub events: Option<f64>,
    /// Work a winch take-up did on the belt (only a winch take-up has it).
    pub take_up_work: Option<f64>,
    pub residual: Option<f64>,
    pub relative_residual: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct Verdict {
    pub text: String,
    pub passed: bool,
    pub value: Option<f64>,
    pub time: Option<f64>,
    pub series: String,
    pub compare: String,
    pub target: Option<f64>,
    pub tolerance: Option<f64>,
    pub margin: Option<f64>,
    /// The unit of value, target and margin when the series is not a trace
    /// column (a standard verdict's safety factor).
    pub unit: Option<String>,
    /// Why a standard verdict could not be judged; `None` when it was.
    pub not_applicable: Option<String>,
}

/// The solver counters; the report shows the deterministic ones only (wall
/// time differs from run to run).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct SolverStats {
    pub steps: i64,
    pub rhs_evals: i64,
    pub jac_evals: i64,
    pub reinits: u64,
    pub clutch_events: u64,
    pub states: usize,
}

/// What the recorded drive is made of (summary.json's `drive`).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct DriveSummary {
    pub name: String,
    /// `induction` or `vfd`.
    pub motor: String,
    pub clutch: bool,
    pub gearbox: bool,
    /// `segmented` or `curve`.
    pub start: String,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct Summary {
    /// summary.json's layout version (absent in runs written before it).
    pub schema_version: Option<u32>,
    pub scenario: String,
    /// Absent in a run written before summary.json had a schema version.
    pub drive: Option<DriveSummary>,
    pub end_time: Option<f64>,
    pub end_of_start: Option<f64>,
    pub signals: Vec<SignalSummary>,
    pub gears: Vec<GearSummary>,
    pub envelope: Vec<ElementEnvelope>,
    pub slip: Option<SlipSummary>,
    pub take_up: Option<TakeUpSummary>,
    /// The stop after the start; absent without one.
    pub stop: Option<crate::stop::StopSummary>,
    /// The drive trips; empty without one.
    pub trips: Vec<crate::trip::TripSummary>,
    pub slack: Vec<crate::slack::ElementSlack>,
    pub energy: Option<EnergyBalance>,
    pub stats: Option<SolverStats>,
    pub verdicts: Vec<Verdict>,
    pub warnings: Vec<RunWarning>,
    pub tension_limits: TensionLimits,
    /// The head motor's torque-speed curve, (rad/s, N*m).
    pub motor_curve: Vec<(f64, f64)>,
}

/// The allowable and sag-limit tensions of the standard verdicts, N.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct TensionLimits {
    pub allowable_start: Option<f64>,
    pub allowable_steady: Option<f64>,
    pub sag: Vec<SagLimit>,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct SagLimit {
    pub segment: String,
    pub start: Option<f64>,
    pub steady: Option<f64>,
}

/// A warning the run recorded (a belt that went slack): its code, sentence,
/// place, time and value.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(default)]
pub struct RunWarning {
    pub code: String,
    pub message: String,
    pub place: String,
    pub time: Option<f64>,
    pub value: Option<f64>,
    pub unit: String,
}

impl Summary {
    pub fn signal(&self, name: &str) -> Option<&SignalSummary> {
        self.signals.iter().find(|s| s.name == name)
    }
}

/// A run directory read back.
#[derive(Clone, Debug)]
pub struct Run {
    pub dir: PathBuf,
    pub trace: Trace,
    pub summary: Summary,
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads `dir/trace.csv` and `dir/summary.json`.
pub fn load(dir: &Path) -> Result<Run, ReportError> {
    let trace_path = dir.join("trace.csv");
    let summary_path = dir.join("summary.json");
    let trace = parse_trace(&read(&trace_path)?, &trace_path)?;
    let summary =
        serde_json::from_str(&read(&summary_path)?).map_err(|source| ReportError::Summary {
            path: summary_path.clone(),
            source,
        })?;
    Ok(Run {
        dir: dir.to_path_buf(),
        trace,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_header_units_and_special_numbers() {
        let text = "time[s],phase,gear,front.speed[m/s],head.slip_margin[1]\n\
                    0.000000,ramp,1,0.000000000e0,inf\n\
                    0.010000,release,1,1.5e-3,nan\n";
        let t = parse_trace(text, Path::new("t.csv")).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.columns[0].unit, "m/s");
        assert_eq!(t.columns[1].values[0], f64::INFINITY);
        assert!(t.columns[1].values[1].is_nan());
        assert_eq!(t.phase[1], "release");
        assert_eq!(t.shift_windows(), vec![(0.01, 0.01)]);
    }

    #[test]
    fn rejects_a_ragged_row_with_its_line_number() {
        let text = "time[s],phase,gear,a[m]\n0,ramp,1,1\n1,ramp,1\n";
        let e = parse_trace(text, Path::new("t.csv")).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
    }

    #[test]
    fn null_numbers_read_as_none() {
        let s: Summary = serde_json::from_str(
            r#"{"scenario":"x","end_time":1.0,"slip":{"least_margin":{"value":null,"time":0.0}}}"#,
        )
        .unwrap();
        assert_eq!(s.slip.unwrap().least_margin.value, None);
    }
}

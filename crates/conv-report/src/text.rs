//! The text and Markdown reports. Both print the same sections built by
//! [`sections`]; the HTML report reuses them too, so that a number never
//! differs between formats.

use conv_units::sig;

use crate::report::{At, Report};
use crate::table::Table;

/// Significant digits shown in tables: enough to compare with the paper's
/// printed values (0.337 m/s^3, 827.06 rpm to within 0.1 rpm) and no more.
pub const SHOWN: usize = 4;

/// A number for a table cell, "-" when absent.
pub fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |v| sig(v, SHOWN))
}

/// A number scaled by `factor` (for kN, kJ), "-" when absent.
pub fn scaled(x: Option<f64>, factor: f64) -> String {
    num(x.map(|v| v * factor))
}

/// "value unit @ time s" for a peak in running text, where no column
/// header names the units; a `unit` of "" or "1" is left out.
pub fn at_with_unit(p: At, factor: f64, unit: &str) -> String {
    let unit = if unit.is_empty() || unit == "1" {
        String::new()
    } else {
        format!(" {unit}")
    };
    match (p.value, p.time) {
        (Some(v), Some(t)) => format!("{}{unit} @ {} s", sig(v * factor, SHOWN), sig(t, SHOWN)),
        (Some(v), None) => format!("{}{unit}", sig(v * factor, SHOWN)),
        _ => "-".to_string(),
    }
}

/// "value @ time" for a peak in a table cell (the header gives the units).
pub fn at(p: At, factor: f64) -> String {
    match (p.value, p.time) {
        (Some(v), Some(t)) => format!("{} @ {}", sig(v * factor, SHOWN), sig(t, SHOWN)),
        (Some(v), None) => sig(v * factor, SHOWN),
        _ => "-".to_string(),
    }
}

/// A part of a report: a heading, lines of prose and tables.
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub id: &'static str,
    pub title: String,
    pub lines: Vec<String>,
    pub tables: Vec<Table>,
}

fn verdict_table(r: &Report) -> Table {
    let mut t = Table::new(&[
        ("verdict", ""),
        ("expectation", ""),
        ("deciding series", ""),
        ("value", ""),
        ("at", "s"),
        ("limit", ""),
        ("margin", ""),
    ])
    .left(3);
    for v in &r.verdicts {
        let unit = if v.unit.is_empty() || v.unit == "1" {
            String::new()
        } else {
            format!(" {}", v.unit)
        };
        let mut value = format!("{}{unit}", num(v.value));
        if let Some(rpm) = v.value_rpm {
            value.push_str(&format!(" ({} rpm)", sig(rpm, SHOWN)));
        }
        let limit = match v.tolerance {
            Some(tol) if tol > 0.0 => {
                format!(
                    "{} {} +- {}{unit}",
                    v.compare,
                    num(v.target),
                    num(Some(tol))
                )
            }
            _ => format!("{} {}{unit}", v.compare, num(v.target)),
        };
        if let Some(reason) = &v.not_applicable {
            t.push(vec![
                "N/A".into(),
                format!("{} ({reason})", v.text),
                v.series.clone(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
            ]);
            continue;
        }
        t.push(vec![
            if v.passed { "PASS" } else { "FAIL" }.into(),
            v.text.clone(),
            v.series.clone(),
            value,
            num(v.time),
            limit,
            format!("{}{unit}", num(v.margin)),
        ]);
    }
    t
}

/// One row per gear step (or the one step of a curve start): speeds and the
/// drive's peaks. A column is shown only for a part the drive has (the AMT
/// output speed with a gearbox, the slip heat with a clutch), and the
/// probes' peaks are in [`probe_table`], one row per gear and probe, so that
/// the table's width does not grow with the number of probes and it fits a
/// printed page.
fn gear_table(r: &Report) -> Table {
    let mut cols: Vec<(&str, &str)> = Vec::new();
    if r.gearbox {
        cols.push(("gear", ""));
    }
    cols.extend([
        ("window", "s"),
        ("designed speed", "m/s"),
        ("achieved speed", "m/s"),
    ]);
    if r.gearbox {
        cols.push(("AMT output", "rpm"));
    }
    if r.drive.is_some() {
        cols.push(("tight tension max", "kN @ s"));
    }
    cols.push(("least slip margin", "1 @ s"));
    if r.clutch {
        cols.push(("clutch heat", "kJ"));
    }
    cols.push(("motor peak torque", "N*m @ s"));
    let mut t = Table::new(&cols);
    for g in &r.gears {
        let mut row = Vec::new();
        if r.gearbox {
            row.push(g.gear.to_string());
        }
        row.extend([
            format!("{}-{}", sig(g.start, SHOWN), sig(g.end, SHOWN)),
            num(g.designed_speed),
            num(g.achieved_speed),
        ]);
        if r.gearbox {
            row.push(num(g.output_speed_rpm));
        }
        if r.drive.is_some() {
            row.push(at(g.tight_tension, 1e-3));
        }
        row.push(at(g.least_slip_margin, 1.0));
        if r.clutch {
            row.push(scaled(g.clutch_heat, 1e-3));
        }
        row.push(at(g.motor_peak_torque, 1.0));
        t.push(row);
    }
    t
}

/// The probes' peaks in each gear window (or the start's one window): one
/// row per window and probe.
fn probe_table(r: &Report) -> Table {
    let mut cols: Vec<(&str, &str)> = Vec::new();
    if r.gearbox {
        cols.push(("gear", ""));
    }
    cols.extend([
        ("probe", ""),
        ("peak accel @ t", "m/s^2 @ s"),
        ("peak jerk @ t", "m/s^3 @ s"),
        ("tension max @ t", "kN @ s"),
    ]);
    let words = cols.len() - 3;
    let mut t = Table::new(&cols).left(words);
    for g in &r.gears {
        for p in &g.probes {
            let mut row = Vec::new();
            if r.gearbox {
                row.push(g.gear.to_string());
            }
            row.extend([
                p.probe.clone(),
                at(p.acceleration, 1.0),
                at(p.jerk, 1.0),
                at(p.tension, 1e-3),
            ]);
            t.push(row);
        }
    }
    t
}

fn shift_table(r: &Report) -> Table {
    let mut t = Table::new(&[
        ("shift", ""),
        ("power cut", "s"),
        ("into gear", ""),
        ("speed drop", "m/s"),
        ("peak jerk @ t", "m/s^3 @ s"),
    ]);
    for (i, s) in r.shifts.iter().enumerate() {
        t.push(vec![
            (i + 1).to_string(),
            format!("{}-{}", sig(s.start, SHOWN), sig(s.end, SHOWN)),
            s.into_gear.to_string(),
            num(s.speed_drop),
            at(s.peak_jerk, 1.0),
        ]);
    }
    t
}

fn finals_table(r: &Report) -> Table {
    let mut t = Table::new(&[("quantity", ""), ("unit", ""), ("final value", "")]).left(2);
    for f in &r.finals {
        t.push(vec![f.name.clone(), f.unit.clone(), num(f.value)]);
    }
    t
}

fn envelope_table(r: &Report) -> Table {
    let mut t = Table::new(&[
        ("element", ""),
        ("from", ""),
        ("to", ""),
        ("max tension @ t", "kN @ s"),
        ("min tension @ t", "kN @ s"),
    ])
    .left(3);
    for e in &r.envelope {
        t.push(vec![
            e.element.to_string(),
            e.from.clone(),
            e.to.clone(),
            at(e.max, 1e-3),
            at(e.min, 1e-3),
        ]);
    }
    t
}

/// One row per drive of a belt with several.
fn drive_table(r: &Report) -> Table {
    let mut t = Table::new(&[
        ("drive", ""),
        ("final tight", "kN"),
        ("final loose", "kN"),
        ("peak tight", "kN @ s"),
        ("final torque", "N*m"),
        ("peak |torque|", "N*m @ s"),
        ("least slip margin", "@ s"),
        ("no slip", ""),
    ]);
    for d in &r.drives {
        t.push(vec![
            d.name.clone(),
            scaled(d.final_tight_tension, 1e-3),
            scaled(d.final_loose_tension, 1e-3),
            at(d.peak_tight_tension, 1e-3),
            num(d.final_motor_torque),
            at(d.peak_motor_torque, 1.0),
            at(d.least_slip_margin, 1.0),
            match d.slip_passed {
                Some(true) => "PASS".into(),
                Some(false) => "FAIL".into(),
                None => "-".into(),
            },
        ]);
    }
    t
}

fn energy_table(r: &Report) -> Option<Table> {
    let e = r.energy.as_ref()?;
    let mut t = Table::new(&[("energy", ""), ("value", "kJ")]);
    let mut rows = vec![("motor work", e.motor_work)];
    // A winch take-up's work on the belt is the other source.
    if e.take_up_work.is_some() {
        rows.push(("winch take-up work on the belt", e.take_up_work));
    }
    rows.push((
        "stored (kinetic + elastic + potential) change",
        e.stored_change,
    ));
    // A drive without a clutch has no slip heat to account for.
    if r.clutch {
        rows.push(("clutch slip heat", e.clutch_heat));
    }
    rows.extend([
        ("drive losses", e.drive_losses),
        ("belt damping", e.belt_damping),
        ("resistance work", e.resistance_work),
        ("drive pulley slip heat", e.pulley_slip_heat),
        ("lost at speed jumps (synchroniser, lock-up)", e.events),
    ]);
    for (name, v) in rows {
        t.push(vec![name.into(), scaled(v, 1e-3)]);
    }
    Some(t)
}

/// The report's sections in reading order: verdicts first.
pub fn sections(r: &Report) -> Vec<Section> {
    let mut out = Vec::new();
    let overall = if r.passed { "PASS" } else { "FAIL" };
    let mut head = Section {
        id: "run",
        title: format!("Start-up report: {}", r.scenario),
        ..Section::default()
    };
    if let Some(f) = &r.scenario_file {
        head.lines.push(format!("scenario file: {f}"));
    }
    head.lines.push(format!(
        "start duration {} s ({}); run to {} s, {} samples",
        num(r.start_duration),
        if r.gearbox {
            "end of the last hold"
        } else {
            "end of the start curve"
        },
        num(r.end_time),
        r.samples
    ));
    // A stop during the start cuts it: say so where the start's length is.
    if let (Some(at), Some(end)) = (r.stop.as_ref().and_then(|s| s.at), r.start_duration) {
        if at < end {
            head.lines.push(format!(
                "the stop at {} s cuts the start: its later phases never happen",
                num(Some(at))
            ));
        }
    }
    head.lines.push(format!(
        "expectations: {overall} ({} passed, {} failed)",
        r.expectations_passed, r.expectations_failed
    ));
    out.push(head);

    let mut verdicts = Section {
        id: "verdicts",
        title: "Expectations".into(),
        ..Section::default()
    };
    if r.verdicts.is_empty() {
        verdicts
            .lines
            .push("The scenario states no expectations.".into());
    } else {
        verdicts.tables.push(verdict_table(r));
    }
    out.push(verdicts);

    if !r.warnings.is_empty() {
        let mut warnings = Section {
            id: "warnings",
            title: "Warnings of the run".into(),
            ..Section::default()
        };
        for w in &r.warnings {
            warnings
                .lines
                .push(format!("warning[{}]: {}", w.code, w.message));
        }
        out.push(warnings);
    }

    if !r.gears.is_empty() {
        let mut tables = vec![gear_table(r)];
        if r.gears.iter().any(|g| !g.probes.is_empty()) {
            tables.push(probe_table(r));
        }
        out.push(Section {
            id: "gears",
            title: if r.gearbox {
                "Gears (ramp start to end of hold; shifts excluded)".into()
            } else {
                "Start (the start curve, from rest to its end)".into()
            },
            tables,
            ..Section::default()
        });
    }
    if !r.shifts.is_empty() {
        out.push(Section {
            id: "shifts",
            title: "Shifts (drive power interrupted)".into(),
            tables: vec![shift_table(r)],
            ..Section::default()
        });
    }
    out.push(Section {
        id: "finals",
        title: "Final values".into(),
        tables: vec![finals_table(r)],
        ..Section::default()
    });
    if !r.drives.is_empty() {
        out.push(Section {
            id: "drives",
            title: "Drives (tight side: the belt arriving at the pulley)".into(),
            tables: vec![drive_table(r)],
            ..Section::default()
        });
    }

    let mut slip = Section {
        id: "slip",
        title: "Drive pulley slip and take-up".into(),
        ..Section::default()
    };
    if let Some(s) = &r.slip {
        slip.lines.push(format!(
            "least slip margin {} (1 = about to slip), e^(mu alpha) = {}, friction needed to hold the whole run: {}",
            at_with_unit(s.least_margin, 1.0, ""),
            num(s.euler_factor),
            num(s.required_friction)
        ));
        slip.lines.push(match s.first_slip_time {
            Some(t) => format!(
                "the pulley would slip from {} s on ({} samples below margin 1)",
                sig(t, SHOWN),
                s.samples_slipping
            ),
            None => "the pulley never reached the slip limit".into(),
        });
        // A run directory from before the slip was simulated has no slip
        // speed: it says nothing of creep or slip then.
        let simulated_slip = s.max_slip_speed.value.is_some();
        slip.lines.extend(match s.first_belt_slip_time {
            _ if !simulated_slip => None,
            Some(t) => Some(format!(
                "the belt slipped on the pulley from {} s on ({} samples): slip speed up to {} m/s, slip distance up to {} m, slip power up to {} kW, slip heat {} kJ",
                sig(t, SHOWN),
                s.samples_belt_slipping,
                at(s.max_slip_speed, 1.0),
                at(s.max_slip_distance, 1.0),
                at(s.max_slip_power, 1e-3),
                scaled(s.slip_heat, 1e-3)
            )),
            None => Some(format!(
                "the belt crept on the pulley without slipping: creep speed up to {} m/s, creep heat {} kJ",
                at(s.max_slip_speed, 1.0),
                scaled(s.slip_heat, 1e-3)
            )),
        });
    }
    if let Some(t) = &r.take_up {
        slip.lines.push(format!(
            "take-up carriage travel: min {}, max {}, {}{}",
            at_with_unit(t.min_position, 1.0, "m"),
            at_with_unit(t.max_position, 1.0, "m"),
            // An unlimited travel (the default) is null in summary.json.
            match t.travel {
                Some(travel) if travel > 0.0 => format!("available {} m", num(Some(travel))),
                _ => "travel not limited".to_string(),
            },
            if t.travel_exceeded { " - EXCEEDED" } else { "" }
        ));
    }
    if !slip.lines.is_empty() {
        out.push(slip);
    }
    out.push(crate::slack::section(&r.slack, r.take_up_stops.as_ref()));
    if !r.trips.is_empty() {
        out.push(crate::trip::section(&r.trips));
    }
    if let Some(stop) = &r.stop {
        out.push(crate::stop::section(stop));
    }
    if let Some(t) = energy_table(r) {
        let mut s = Section {
            id: "energy",
            title: "Energy balance".into(),
            tables: vec![t],
            ..Section::default()
        };
        if let Some(e) = &r.energy {
            s.lines.push(format!(
                "relative residual {} (motor work minus everything it went into)",
                num(e.relative_residual)
            ));
        }
        out.push(s);
    }
    if !r.envelope.is_empty() {
        out.push(Section {
            id: "envelope",
            title: "Tension envelope along the belt".into(),
            tables: vec![envelope_table(r)],
            ..Section::default()
        });
    }
    if let Some(s) = &r.solver {
        out.push(Section {
            id: "solver",
            title: "Solver".into(),
            lines: vec![format!(
                "{} states, {} steps, {} right-hand sides, {} Jacobians, {} re-initialisations{}",
                s.states,
                s.steps,
                s.rhs_evals,
                s.jac_evals,
                s.reinits,
                if r.clutch {
                    format!(", {} clutch events", s.clutch_events)
                } else {
                    String::new()
                }
            )],
            ..Section::default()
        });
    }
    if !r.figures.is_empty() {
        out.push(Section {
            id: "figures",
            title: "Figures".into(),
            lines: r
                .figures
                .iter()
                .map(|f| format!("figures/{}.svg - {} ({})", f.id, f.title, f.paper))
                .collect(),
            ..Section::default()
        });
    }
    out
}

/// The plain-text report.
pub fn render_text(r: &Report) -> String {
    let mut out = String::new();
    for (i, s) in sections(r).iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&s.title);
        out.push('\n');
        out.push_str(&"=".repeat(s.title.chars().count()));
        out.push('\n');
        for l in &s.lines {
            out.push_str(l);
            out.push('\n');
        }
        for (k, t) in s.tables.iter().enumerate() {
            if k > 0 {
                out.push('\n');
            }
            out.push_str(&t.to_text(""));
        }
    }
    out
}

/// The Markdown report.
pub fn render_markdown(r: &Report) -> String {
    let mut out = String::new();
    for (i, s) in sections(r).iter().enumerate() {
        let level = if i == 0 { "#" } else { "##" };
        out.push_str(&format!("{level} {}\n\n", s.title));
        for l in &s.lines {
            out.push_str(&format!("- {l}\n"));
        }
        if !s.lines.is_empty() {
            out.push('\n');
        }
        for t in &s.tables {
            out.push_str(&t.to_markdown());
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_peak_in_running_text_puts_each_unit_on_its_number() {
        // Before, the take-up line read "min -0.1156 @ 10.58 m": the metre
        // sat on the time.
        let p = At {
            value: Some(-0.1156),
            time: Some(10.58),
        };
        assert_eq!(at_with_unit(p, 1.0, "m"), "-0.1156 m @ 10.58 s");
        assert_eq!(at_with_unit(p, 1.0, "1"), "-0.1156 @ 10.58 s");
        assert_eq!(at_with_unit(At::default(), 1.0, "m"), "-");
    }
}

//! The start programme as a timeline of phases.
//!
//! A segmented start (eq. 5) becomes, per gear step k: `Ramp` (one N = 4
//! trapezoid), `Hold`, and - between gears - the upshift sequence of
//! Li & Li 2022, section 4.1: `Release`, `Open`, `Neutral`, `Select`,
//! `EngageGear`, `CloseGap`, `Touch`. After the last hold a `Run` phase lasts
//! to `simulate.until`. A curve start (eq. 1-4) is one `Ramp` of the classical
//! curve followed by `Run`. The commanded belt acceleration, jerk and speed
//! are defined at every time; they are the TCU's target, not the belt's
//! response.

use conv_sema::scenario::{CurveKind, DriveLocation, Scenario, Start};

use crate::curves::{self, SegmentedCurve, TrapezoidSegment};
use crate::drive::{DriveError, DriveParams};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseKind {
    /// The belt accelerates along the gear's trapezoid (or the classical curve).
    Ramp,
    /// The gear's speed is held; the clutch closes.
    Hold,
    /// Clutch torque falls to zero.
    Release,
    /// Clutch open, no torque.
    Open,
    /// Gear lever to neutral: the input shaft is free of the output.
    Neutral,
    /// The new gate is selected.
    Select,
    /// The synchroniser brings the input shaft to the new gear's speed; the
    /// gear is engaged at the end of this phase.
    EngageGear,
    /// The clutch closes the release-bearing gap, no torque.
    CloseGap,
    /// Clutch torque rises to the touch (half-engagement) point.
    Touch,
    /// After the start: the drive runs on.
    Run,
}

impl PhaseKind {
    pub fn name(self) -> &'static str {
        match self {
            PhaseKind::Ramp => "ramp",
            PhaseKind::Hold => "hold",
            PhaseKind::Release => "release",
            PhaseKind::Open => "open",
            PhaseKind::Neutral => "neutral",
            PhaseKind::Select => "select",
            PhaseKind::EngageGear => "engage_gear",
            PhaseKind::CloseGap => "close_gap",
            PhaseKind::Touch => "touch",
            PhaseKind::Run => "run",
        }
    }

    /// True for the phases of an upshift, when drive power is interrupted.
    pub fn is_shift(self) -> bool {
        !matches!(self, PhaseKind::Ramp | PhaseKind::Hold | PhaseKind::Run)
    }

    /// True while the gear lever is out of gear: from `Neutral` to the end of
    /// `EngageGear`.
    pub fn is_neutral(self) -> bool {
        matches!(
            self,
            PhaseKind::Neutral | PhaseKind::Select | PhaseKind::EngageGear
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    /// s.
    pub start: f64,
    /// s.
    pub end: f64,
    /// Index into [`Programme::steps`] of the gear step this phase belongs to.
    /// Shift phases belong to the step they lead into.
    pub step: usize,
    /// The engaged gear (0-based index into the gearbox ratios), `None` in
    /// neutral.
    pub gear: Option<usize>,
}

impl Phase {
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// One gear step as planned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPlan {
    /// 1-based gear number as written.
    pub gear_number: usize,
    /// 0-based index into the gearbox ratios.
    pub gear: usize,
    /// i_g.
    pub ratio: f64,
    /// Belt speed at the motor's rated speed in this gear, m/s.
    pub designed_speed: f64,
    /// Designed speed gained in this step, m/s.
    pub speed_step: f64,
    /// a_kmax, m/s^2.
    pub a_max: f64,
    /// Whether `a_max` was written in the scenario rather than derived.
    pub a_max_given: bool,
    /// s.
    pub ramp_start: f64,
    /// T_k, s.
    pub ramp: f64,
    /// End of the hold, s.
    pub hold_end: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Segmented(SegmentedCurve),
    Curve {
        kind: CurveKind,
        target_speed: f64,
        time: f64,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Programme {
    pub phases: Vec<Phase>,
    pub steps: Vec<StepPlan>,
    pub command: Command,
    /// End of the last hold (segmented) or of the curve's ramp, s.
    pub end_of_start: f64,
    /// `simulate.until`, s.
    pub until: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ProgrammeError {
    Drive(DriveError),
    /// The start cannot be planned (a segmented start without a gearbox, a
    /// gear that does not exist, a non-positive duration).
    Invalid(String),
}

impl std::fmt::Display for ProgrammeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProgrammeError::Drive(e) => e.fmt(f),
            ProgrammeError::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ProgrammeError {}

/// The drive whose motor speed designs the start: the head drive, or the
/// first one.
pub fn head_drive_index(s: &Scenario) -> usize {
    s.drives
        .iter()
        .position(|d| d.at == DriveLocation::Head)
        .unwrap_or(0)
}

impl Programme {
    pub fn from_scenario(s: &Scenario) -> Result<Programme, ProgrammeError> {
        let drive = s
            .drives
            .get(head_drive_index(s))
            .ok_or_else(|| ProgrammeError::Invalid("the scenario has no drive".into()))?;
        let params = DriveParams::from_scenario(drive).map_err(ProgrammeError::Drive)?;
        let until = s.simulate.until.si;
        let mut phases = Vec::new();
        let mut steps = Vec::new();
        let command = match &s.start {
            Start::Segmented(seg) => {
                let gearbox = drive.gearbox.as_ref().ok_or_else(|| {
                    ProgrammeError::Invalid(format!(
                        "a segmented start needs a gearbox, and drive `{}` has none",
                        drive.name
                    ))
                })?;
                if seg.gears.is_empty() {
                    return Err(ProgrammeError::Invalid(
                        "a segmented start needs at least one gear step".into(),
                    ));
                }
                let shift = &gearbox.shift;
                let shift_phases = [
                    (PhaseKind::Release, shift.release.si),
                    (PhaseKind::Open, shift.open.si),
                    (PhaseKind::Neutral, shift.neutral.si),
                    (PhaseKind::Select, shift.select.si),
                    (PhaseKind::EngageGear, shift.engage_gear.si),
                    (PhaseKind::CloseGap, shift.close_gap.si),
                    (PhaseKind::Touch, shift.touch.si),
                ];
                let mut t = 0.0;
                let mut previous_speed = 0.0;
                let mut segments = Vec::new();
                for (k, step) in seg.gears.iter().enumerate() {
                    let gear = step
                        .gear
                        .checked_sub(1)
                        .filter(|&g| g < params.gearbox.ratios.len())
                        .ok_or_else(|| {
                            ProgrammeError::Invalid(format!(
                                "gear {} does not exist: the gearbox has {} gears",
                                step.gear,
                                params.gearbox.ratios.len()
                            ))
                        })?;
                    if step.ramp.si <= 0.0 || step.hold.si < 0.0 {
                        return Err(ProgrammeError::Invalid(format!(
                            "gear {}: the ramp must last a positive time and the hold must not be negative",
                            step.gear
                        )));
                    }
                    if k > 0 {
                        let old = steps.last().map(|p: &StepPlan| p.gear);
                        for (kind, duration) in shift_phases {
                            // Release and Open still have the old gear in; from
                            // Neutral to the end of EngageGear no gear is in;
                            // CloseGap and Touch run in the new gear.
                            let engaged = if kind.is_neutral() {
                                None
                            } else if matches!(kind, PhaseKind::Release | PhaseKind::Open) {
                                old
                            } else {
                                Some(gear)
                            };
                            if duration > 0.0 {
                                phases.push(Phase {
                                    kind,
                                    start: t,
                                    end: t + duration,
                                    step: k,
                                    gear: engaged,
                                });
                                t += duration;
                            }
                        }
                    }
                    let designed = params.designed_belt_speed(gear);
                    let speed_step = designed - previous_speed;
                    let (a_max, given) = match step.a_max {
                        Some(a) => (a.si, true),
                        None => (speed_step / (0.75 * step.ramp.si), false),
                    };
                    let ramp_start = t;
                    phases.push(Phase {
                        kind: PhaseKind::Ramp,
                        start: t,
                        end: t + step.ramp.si,
                        step: k,
                        gear: Some(gear),
                    });
                    t += step.ramp.si;
                    if step.hold.si > 0.0 {
                        phases.push(Phase {
                            kind: PhaseKind::Hold,
                            start: t,
                            end: t + step.hold.si,
                            step: k,
                            gear: Some(gear),
                        });
                        t += step.hold.si;
                    }
                    segments.push(TrapezoidSegment {
                        start: ramp_start,
                        ramp: step.ramp.si,
                        a_max,
                    });
                    steps.push(StepPlan {
                        gear_number: step.gear,
                        gear,
                        ratio: params.gearbox.ratios[gear],
                        designed_speed: designed,
                        speed_step,
                        a_max,
                        a_max_given: given,
                        ramp_start,
                        ramp: step.ramp.si,
                        hold_end: t,
                    });
                    previous_speed = designed;
                }
                Command::Segmented(SegmentedCurve { segments })
            }
            Start::Curve(curve) => {
                if curve.time.si <= 0.0 {
                    return Err(ProgrammeError::Invalid(
                        "the start curve must last a positive time".into(),
                    ));
                }
                // A curve start uses one ratio throughout: the gear whose
                // designed speed is closest to the target (the only gear
                // without a gearbox).
                let target = curve.target_speed.si;
                let gear = (0..params.gearbox.ratios.len())
                    .min_by(|&a, &b| {
                        let da = (params.designed_belt_speed(a) - target).abs();
                        let db = (params.designed_belt_speed(b) - target).abs();
                        da.total_cmp(&db)
                    })
                    .unwrap_or(0);
                phases.push(Phase {
                    kind: PhaseKind::Ramp,
                    start: 0.0,
                    end: curve.time.si,
                    step: 0,
                    gear: Some(gear),
                });
                let a_max = curves::peak_accel(curve.kind, target, curve.time.si);
                steps.push(StepPlan {
                    gear_number: gear + 1,
                    gear,
                    ratio: params.gearbox.ratios[gear],
                    designed_speed: target,
                    speed_step: target,
                    a_max,
                    a_max_given: false,
                    ramp_start: 0.0,
                    ramp: curve.time.si,
                    hold_end: curve.time.si,
                });
                Command::Curve {
                    kind: curve.kind,
                    target_speed: target,
                    time: curve.time.si,
                }
            }
        };
        let end_of_start = phases.last().map_or(0.0, |p| p.end);
        if until > end_of_start {
            let last = phases.last().copied();
            phases.push(Phase {
                kind: PhaseKind::Run,
                start: end_of_start,
                end: until,
                step: steps.len().saturating_sub(1),
                gear: last.and_then(|p| p.gear),
            });
        }
        // A run shorter than the programme simply ends early.
        phases.retain(|p| p.start < until);
        if let Some(last) = phases.last_mut() {
            last.end = last.end.min(until);
        }
        Ok(Programme {
            phases,
            steps,
            command,
            end_of_start,
            until,
        })
    }

    /// Index of the phase in force at `t`: the one with `start <= t < end`;
    /// the last phase also owns its end, and times before the start belong to
    /// the first phase.
    pub fn phase_index_at(&self, t: f64) -> usize {
        let after = self.phases.partition_point(|p| p.start <= t);
        after.saturating_sub(1)
    }

    pub fn phase_at(&self, t: f64) -> &Phase {
        &self.phases[self.phase_index_at(t)]
    }

    /// Commanded belt acceleration, m/s^2.
    pub fn accel(&self, t: f64) -> f64 {
        match &self.command {
            Command::Segmented(c) => c.accel(t),
            Command::Curve {
                kind,
                target_speed,
                time,
            } => curves::classical_accel(*kind, *target_speed, *time, t),
        }
    }

    /// Commanded belt jerk, m/s^3.
    pub fn jerk(&self, t: f64) -> f64 {
        match &self.command {
            Command::Segmented(c) => c.jerk(t),
            Command::Curve {
                kind,
                target_speed,
                time,
            } => curves::classical_jerk(*kind, *target_speed, *time, t),
        }
    }

    /// Commanded (designed) belt speed, m/s.
    pub fn speed(&self, t: f64) -> f64 {
        match &self.command {
            Command::Segmented(c) => c.speed(t),
            Command::Curve {
                kind,
                target_speed,
                time,
            } => curves::classical_speed(*kind, *target_speed, *time, t),
        }
    }

    /// The belt speed the start ends at, m/s.
    pub fn final_speed(&self) -> f64 {
        self.steps.last().map_or(0.0, |s| s.designed_speed)
    }
}

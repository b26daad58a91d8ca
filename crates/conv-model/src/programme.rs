//! The start programme: the timeline (`conv_sema::timeline`, the one
//! place the phases' times are planned) with the gears engaged in each
//! phase, the designed belt speeds of the programme drive and the commanded
//! belt acceleration, jerk and speed at every time. These are the TCU's
//! target, not the belt's response. A segmented start follows eq. 5 (one
//! N = 4 trapezoid per gear, the upshift sequence of Li & Li 2022,
//! section 4.1, between gears); a curve start, eq. 1-4, is one ramp of the
//! classical curve. After the start a `Run` phase lasts to `simulate.until`.

use conv_sema::scenario::{CurveKind, Drive, Scenario, Start};
use conv_sema::timeline::Timeline;
pub use conv_sema::timeline::{PhaseKind, SHIFT_SEQUENCE};
pub use conv_sema::timeline::{TimedBrake, TimedRamp, TimedStop};

use crate::curves::{self, SegmentedCurve, TrapezoidSegment};
use crate::drive::{DriveError, DriveParams};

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
    /// The stop (`stop coast { at = ... }`), if any: from its time on, every
    /// drive's motor is off.
    pub stop: Option<TimedStop>,
    /// When a stop during the start cut it short, s (the timeline's
    /// `interrupted_at`): `phases` has no ramp, hold or shift after it, and
    /// `steps` keeps every planned step (the TCU's plan; the command and
    /// the VFD's reference are scaled by its final speed).
    pub interrupted_at: Option<f64>,
    /// How many of `steps` begin (`Timeline::steps_begun`).
    begun_steps: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ProgrammeError {
    Drive(DriveError),
    /// The start cannot be planned: the first of the timeline's
    /// `conv::design::programme` diagnostics (the checker reports them all),
    /// or a scenario without a drive.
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

/// The index of the drive whose motor speed designs the start
/// (`conv_sema::timeline::programme_drive`); 0 for a scenario without drives.
pub fn head_drive_index(s: &Scenario) -> usize {
    s.programme_drive().map_or(0, |(i, _)| i)
}

/// The gear a curve start runs in throughout: the one whose designed speed
/// is closest to the target (the only gear without a gearbox), 0-based.
pub fn curve_gear(params: &DriveParams, target: f64) -> usize {
    (0..params.gearbox.ratios.len())
        .min_by(|&a, &b| {
            let da = (params.designed_belt_speed(a) - target).abs();
            let db = (params.designed_belt_speed(b) - target).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(0)
}

impl Programme {
    pub fn from_scenario(s: &Scenario) -> Result<Programme, ProgrammeError> {
        let (_, drive) = s
            .programme_drive()
            .ok_or_else(|| ProgrammeError::Invalid("the scenario has no drive".into()))?;
        Programme::plan(s, drive)
    }

    fn plan(s: &Scenario, drive: &Drive) -> Result<Programme, ProgrammeError> {
        let params = DriveParams::from_scenario(drive).map_err(ProgrammeError::Drive)?;
        let timeline = Timeline::plan(&s.start, Some(drive))
            .and_then(|t| t.with_stop(s.stop.as_ref()))
            .map_err(|problems| {
                ProgrammeError::Invalid(problems.first().map_or_else(
                    || "the start cannot be planned".into(),
                    |d| d.message.clone(),
                ))
            })?;
        let until = s.simulate.until.si;
        let mut steps: Vec<StepPlan> = Vec::new();
        let command = match &s.start {
            Start::Segmented(seg) => {
                let mut previous_speed = 0.0;
                let mut segments = Vec::new();
                for (step, timed) in seg.gears.iter().zip(&timeline.steps) {
                    // The timeline accepts only gears 1, 2, 3, ... that the
                    // gearbox has.
                    let gear = step.gear - 1;
                    let designed = params.designed_belt_speed(gear);
                    let speed_step = designed - previous_speed;
                    let (a_max, given) = match step.a_max {
                        Some(a) => (a.si, true),
                        None => (speed_step / (0.75 * timed.ramp), false),
                    };
                    segments.push(TrapezoidSegment {
                        start: timed.ramp_start,
                        ramp: timed.ramp,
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
                        ramp_start: timed.ramp_start,
                        ramp: timed.ramp,
                        hold_end: timed.hold_end,
                    });
                    previous_speed = designed;
                }
                Command::Segmented(SegmentedCurve { segments })
            }
            Start::Curve(curve) => {
                let target = curve.target_speed.si;
                let gear = curve_gear(&params, target);
                steps.push(StepPlan {
                    gear_number: gear + 1,
                    gear,
                    ratio: params.gearbox.ratios[gear],
                    designed_speed: target,
                    speed_step: target,
                    a_max: curves::peak_accel(curve.kind, target, curve.time.si),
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
        let mut phases: Vec<Phase> = Vec::new();
        for p in timeline.phases_until(until) {
            let gear = steps[p.step].gear;
            let previous = p.step.checked_sub(1).map(|k| steps[k].gear);
            // Release and Open still have the old gear in; from Neutral
            // to the end of EngageGear no gear is in; CloseGap, Touch and
            // the step's own phases run in the new gear. A stop keeps the
            // gear (or neutral) of the phase it cuts: without power the
            // AMT's shift actuator does not move (docs/model.md, "Stops
            // during the start").
            let engaged = if p.kind.is_stop() {
                phases.last().map_or(Some(gear), |before| before.gear)
            } else if p.kind.is_neutral() {
                None
            } else if matches!(p.kind, PhaseKind::Release | PhaseKind::Open) {
                previous
            } else {
                Some(gear)
            };
            phases.push(Phase {
                kind: p.kind,
                start: p.start,
                end: p.end,
                step: p.step,
                gear: engaged,
            });
        }
        Ok(Programme {
            phases,
            steps,
            command,
            end_of_start: timeline.end_of_start,
            until,
            stop: timeline.stop,
            interrupted_at: timeline.interrupted_at,
            begun_steps: timeline.steps_begun().len(),
        })
    }

    /// When the start's phases end, s: `end_of_start`, or the stop's time
    /// when a stop cuts the start short (`Timeline::start_ends`).
    pub fn start_ends(&self) -> f64 {
        self.interrupted_at.unwrap_or(self.end_of_start)
    }

    /// The planned steps the run begins (`Timeline::steps_begun`): all of
    /// them, or with a stop during the start those up to the one in force
    /// at the stop. The design checks judge these and no others.
    pub fn steps_begun(&self) -> &[StepPlan] {
        &self.steps[..self.begun_steps.min(self.steps.len())]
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

    /// Commanded belt acceleration, m/s^2: the start curve's, and in a ramp
    /// stop the ramp's (`ramp_share`'s rate times the start's commanded
    /// speed at the stop).
    pub fn accel(&self, t: f64) -> f64 {
        match self.stop_ramp_share(t) {
            Some((_, rate)) => self.start_speed(self.ramp_start()) * rate,
            None => match &self.command {
                Command::Segmented(c) => c.accel(t),
                Command::Curve {
                    kind,
                    target_speed,
                    time,
                } => curves::classical_accel(*kind, *target_speed, *time, t),
            },
        }
    }

    /// Commanded belt jerk, m/s^3 (in a ramp stop the ramp's).
    pub fn jerk(&self, t: f64) -> f64 {
        match self.stop.and_then(|s| s.ramp).filter(|r| t >= r.start) {
            Some(r) => {
                -self.start_speed(r.start)
                    * curves::classical_jerk(r.curve, 1.0, r.time, t - r.start)
            }
            None => match &self.command {
                Command::Segmented(c) => c.jerk(t),
                Command::Curve {
                    kind,
                    target_speed,
                    time,
                } => curves::classical_jerk(*kind, *target_speed, *time, t),
            },
        }
    }

    /// Commanded (designed) belt speed, m/s: the start curve's, and from a
    /// ramp stop on the start's commanded speed at the stop times the
    /// ramp's share (`ramp_share`), falling to zero. The one command the
    /// VFDs' speed references, the trace's `command` columns and the ramp's
    /// verdict read.
    pub fn speed(&self, t: f64) -> f64 {
        match self.stop_ramp_share(t) {
            Some((share, _)) => self.start_speed(self.ramp_start()) * share,
            None => self.start_speed(t),
        }
    }

    /// The start curve's commanded belt speed, m/s, without a ramp stop.
    fn start_speed(&self, t: f64) -> f64 {
        match &self.command {
            Command::Segmented(c) => c.speed(t),
            Command::Curve {
                kind,
                target_speed,
                time,
            } => curves::classical_speed(*kind, *target_speed, *time, t),
        }
    }

    /// When a ramp stop begins, s (infinite without one).
    fn ramp_start(&self) -> f64 {
        self.stop
            .and_then(|s| s.ramp)
            .map_or(f64::INFINITY, |r| r.start)
    }

    /// A ramp stop's share of the speed reference at `t` and its rate,
    /// 1/s (`ramp_share`), from the stop on; `None` before it and without a
    /// ramp stop.
    pub fn stop_ramp_share(&self, t: f64) -> Option<(f64, f64)> {
        self.stop
            .and_then(|s| s.ramp)
            .filter(|r| t >= r.start)
            .map(|r| ramp_share(&r, t))
    }

    /// The belt speed the start ends at, m/s.
    pub fn final_speed(&self) -> f64 {
        self.steps.last().map_or(0.0, |s| s.designed_speed)
    }

    /// The TCU's ramp re-plan (docs/model.md, "Ramp re-plan"): the factor
    /// on step `step`'s trapezoid when its ramp starts at belt speed `speed`
    /// (m/s), `(v_design,k - v) / (0.75 a_kmax T_k)`, so that the ramp ends
    /// at the designed speed in spite of the speed a shift lost. 1 for a
    /// written `a_max` (never scaled) and for a curve start. The simulator
    /// applies it at each ramp's start from the measured speed; the design
    /// checks from the speed a shift can leave (`conv::design::pulley_slip`).
    pub fn ramp_scale(&self, step: usize, speed: f64) -> f64 {
        let Some(plan) = self.steps.get(step) else {
            return 1.0;
        };
        if plan.a_max_given || !matches!(self.command, Command::Segmented(_)) {
            return 1.0;
        }
        let gain = 0.75 * plan.a_max * plan.ramp;
        if gain <= 0.0 {
            return 1.0;
        }
        ((plan.designed_speed - speed) / gain).max(0.0)
    }
}

/// The share of its value at the stop that a ramp stop's speed reference
/// keeps at `t`, and its rate, 1/s: the start curve of unit target speed
/// read backwards, `r(t) = 1 - S_1(t - t_stop)` with `S_1` the curve's speed
/// for `v_b = 1` over the ramp's `T` (eq. 1-4), and `r_dot = -a_1(t -
/// t_stop)`. 1 before the ramp, 0 from its end on (docs/model.md, "The
/// ramp stop").
pub fn ramp_share(ramp: &TimedRamp, t: f64) -> (f64, f64) {
    let tau = t - ramp.start;
    if tau < 0.0 {
        (1.0, 0.0)
    } else if tau >= ramp.time {
        (0.0, 0.0)
    } else {
        (
            1.0 - curves::classical_speed(ramp.curve, 1.0, ramp.time, tau),
            -curves::classical_accel(ramp.curve, 1.0, ramp.time, tau),
        )
    }
}

//! The start programme's timeline: when each phase of the start begins and
//! ends. It is computed here, in one place, because the lowering needs its
//! end (`end_of_start` in `simulate { until = ... }`) before the scenario
//! exists, and the model's `Programme` (which adds gears and speeds), the
//! design checks, the simulator, the verdicts and the reports all build on
//! it. A programme that cannot be planned is reported here, as
//! `conv::design::programme` diagnostics, and nowhere else is it repaired or
//! guessed at.
//!
//! A segmented start (eq. 5) becomes, per gear step k: `Ramp`, `Hold` (if it
//! lasts), and - between gears - the upshift sequence of Li & Li 2022,
//! section 4.1 ([`ShiftTiming::phases`]). A curve start (eq. 1-4) is one
//! `Ramp`. After the start a `Run` phase lasts to `simulate.until`
//! ([`Timeline::phases_until`]). A stop follows the run, or - a power
//! failure during the start - cuts the start at its time
//! ([`Timeline::with_stop`]): the phases after it never happen, and
//! everything that judges the start reads the cut from here
//! ([`Timeline::interrupted_at`], [`Timeline::start_ends`],
//! [`Timeline::steps_begun`]).
//!
//! The rules a plannable programme obeys: ramps last a positive time (a zero
//! ramp is an infinite acceleration), holds and shift phases are not negative
//! (time does not run backwards), the trapezoid has N >= 4 (the paper's
//! curve; below 4 the flanks take more than half the start), the target speed
//! is positive, and the gear steps are numbered 1, 2, 3, ... in order and no
//! more than the gearbox has: the AMT upshifts one gear at a time.

use crate::codes;
use crate::scenario::{
    CurveKind, Drive, DriveLocation, ShiftTiming, Start, Stop, StopKind, Trigger, Val,
};
use conv_syntax::Diagnostic;
use conv_units::sig;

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
    /// After a `stop coast` (and a `stop brake` before its brake acts): the
    /// power is off and the belt runs down.
    Coast,
    /// A `stop brake` once its brake acts: the power is off and the brake
    /// holds the programme drive's pulley shaft back.
    Brake,
    /// A `stop ramp`: the power stays on, and every drive with a speed loop
    /// follows a reference falling along the ramp's curve to zero (and
    /// staying there once the ramp is over).
    RampDown,
}

impl PhaseKind {
    /// The phase's name in traces and reports; for a shift phase, also the
    /// field of the `shift` block that sets its duration.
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
            PhaseKind::Coast => "coast",
            PhaseKind::Brake => "brake",
            PhaseKind::RampDown => "ramp_down",
        }
    }

    /// Every phase kind, in the order a start runs them.
    pub const ALL: [PhaseKind; 13] = [
        PhaseKind::Ramp,
        PhaseKind::Hold,
        PhaseKind::Release,
        PhaseKind::Open,
        PhaseKind::Neutral,
        PhaseKind::Select,
        PhaseKind::EngageGear,
        PhaseKind::CloseGap,
        PhaseKind::Touch,
        PhaseKind::Run,
        PhaseKind::Coast,
        PhaseKind::Brake,
        PhaseKind::RampDown,
    ];

    /// The phase kind [`name`](Self::name) gives `name`, if any (traces name
    /// their phases).
    pub fn from_name(name: &str) -> Option<PhaseKind> {
        PhaseKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// True for the phases of an upshift, when drive power is interrupted.
    pub fn is_shift(self) -> bool {
        !matches!(
            self,
            PhaseKind::Ramp
                | PhaseKind::Hold
                | PhaseKind::Run
                | PhaseKind::Coast
                | PhaseKind::Brake
                | PhaseKind::RampDown
        )
    }

    /// True for the phases of a stop: from the stop's time on, whatever its
    /// kind (what the stop's summary, verdicts and rest root judge).
    pub fn is_stop(self) -> bool {
        matches!(
            self,
            PhaseKind::Coast | PhaseKind::Brake | PhaseKind::RampDown
        )
    }

    /// True for the phases in which the drives have no power: a coast or a
    /// brake stop (a ramp stop keeps the power on; its drives follow the
    /// ramp's speed reference).
    pub fn is_power_off(self) -> bool {
        matches!(self, PhaseKind::Coast | PhaseKind::Brake)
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

/// The upshift sequence in the order the TCU runs it.
pub const SHIFT_SEQUENCE: [PhaseKind; 7] = [
    PhaseKind::Release,
    PhaseKind::Open,
    PhaseKind::Neutral,
    PhaseKind::Select,
    PhaseKind::EngageGear,
    PhaseKind::CloseGap,
    PhaseKind::Touch,
];

impl ShiftTiming {
    /// The shift phases with their durations, in [`SHIFT_SEQUENCE`] order:
    /// the one list every user of the shift sequence reads.
    pub fn phases(&self) -> [(PhaseKind, &Val); 7] {
        SHIFT_SEQUENCE.map(|kind| {
            let v = match kind {
                PhaseKind::Release => &self.release,
                PhaseKind::Open => &self.open,
                PhaseKind::Neutral => &self.neutral,
                PhaseKind::Select => &self.select,
                PhaseKind::EngageGear => &self.engage_gear,
                PhaseKind::CloseGap => &self.close_gap,
                // `SHIFT_SEQUENCE` holds only shift phases; `Touch` is its last.
                _ => &self.touch,
            };
            (kind, v)
        })
    }

    /// The duration of one whole shift sequence, s.
    pub fn total(&self) -> f64 {
        self.phases().iter().map(|(_, v)| v.si).sum()
    }
}

/// The drive that runs the start programme: the one at the head pulley, else
/// the first written. The ring puts it at node 0, and its motor, gearbox and
/// reducer set the designed belt speeds.
pub fn programme_drive(drives: &[Drive]) -> Option<(usize, &Drive)> {
    crate::scenario::drives_in_loop(drives)
        .into_iter()
        .find(|p| p.place == DriveLocation::Head)
        .map(|p| (p.index, p.drive))
        .or_else(|| drives.first().map(|d| (0, d)))
}

/// One phase of the timeline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedPhase {
    pub kind: PhaseKind,
    /// s.
    pub start: f64,
    /// s.
    pub end: f64,
    /// Index into [`Timeline::steps`] of the step this phase belongs to.
    /// Shift phases belong to the step they lead into; `Run` to the last.
    pub step: usize,
}

/// One step of the start: a gear step of a segmented start, or the curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedStep {
    /// The gear number as written (1-based); `None` for a curve start.
    pub gear_number: Option<usize>,
    /// When the ramp starts, s.
    pub ramp_start: f64,
    /// T_k (or the curve's T), s.
    pub ramp: f64,
    /// End of the hold (the ramp's end without one), s.
    pub hold_end: f64,
}

/// The timeline of a plannable start programme.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// Ramps, holds and shifts, in time order, without the `Run` phase.
    pub phases: Vec<TimedPhase>,
    pub steps: Vec<TimedStep>,
    /// End of the last hold (segmented) or of the curve, s.
    pub end_of_start: f64,
    /// The stop, if the programme has one: after the start, or during it.
    pub stop: Option<TimedStop>,
    /// When a stop during the start cut it short (the stop's time, before
    /// `end_of_start`), s; `None` when the start runs to its end. `phases`
    /// then ends at this time: the phases after it never happen, and
    /// `steps` still holds every planned step (the TCU's plan, whose
    /// speeds the command and the VFD's reference are scaled by), of which
    /// [`steps_begun`](Self::steps_begun) are the ones that began.
    pub interrupted_at: Option<f64>,
    /// A stop on a condition (`stop coast { when { ... } }`) whose time the
    /// run has not found yet: its kind. The timeline is then planned as if
    /// the stop might never come - every step may begin, and the run lasts
    /// to `simulate.until` - which is what the design checks judge (every
    /// step that may begin); once the condition holds at `t`, the run's
    /// timeline is [`with_stop_at`](Self::with_stop_at) that time, the very
    /// timeline a stop written `at = t` has.
    pub pending_stop: Option<StopKind>,
}

/// The stop on the timeline: its kind and when it begins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedStop {
    pub kind: StopKind,
    /// s, after the run's start: after `end_of_start`, or during the start
    /// (then [`Timeline::interrupted_at`]).
    pub at: f64,
    /// A braked stop's brake.
    pub brake: Option<TimedBrake>,
    /// A ramp stop's speed curve.
    pub ramp: Option<TimedRamp>,
}

/// A `stop ramp`'s speed curve on the timeline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedRamp {
    pub curve: CurveKind,
    /// When the ramp begins (the stop's `at`), s.
    pub start: f64,
    /// T, its duration, s (positive: `stop_problems`).
    pub time: f64,
}

impl TimedRamp {
    /// When the reference reaches zero, s.
    pub fn end(&self) -> f64 {
        self.start + self.time
    }
}

/// A `stop brake`'s brake on the timeline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedBrake {
    /// The programme drive's shaft it acts on.
    pub on: crate::scenario::Shaft,
    /// Full torque at that shaft, N*m.
    pub torque: f64,
    /// When it begins to act (`at + delay`), s.
    pub start: f64,
    /// How long its torque takes to rise to full, s.
    pub ramp: f64,
}

impl TimedBrake {
    /// The fraction of its full torque the brake applies at `t`, and its
    /// rate, 1/s: 0 before `start`, rising linearly over `ramp`, 1 after.
    pub fn share(&self, t: f64) -> (f64, f64) {
        if t < self.start {
            (0.0, 0.0)
        } else if self.ramp > 0.0 && t < self.start + self.ramp {
            ((t - self.start) / self.ramp, 1.0 / self.ramp)
        } else {
            (1.0, 0.0)
        }
    }
}

impl Timeline {
    /// The timeline of the scenario's start, run by its programme drive.
    pub fn of(s: &crate::scenario::Scenario) -> Result<Timeline, Vec<Diagnostic>> {
        Timeline::plan(&s.start, programme_drive(&s.drives).map(|(_, d)| d))?
            .with_stop(s.stop.as_ref())
    }

    /// This start's timeline with `stop`, or every reason the stop cannot
    /// be planned, as `conv::design::programme` errors. `stop.at` may be
    /// written relative to `end_of_start`, which the start's plan gives. A
    /// stop during the start (a power failure on a ramp or in a shift) cuts
    /// the start there: the phase in force at `at` ends at `at`, the phases
    /// after it are dropped (they never happen: no further ramp, hold or
    /// shift phase, no clutch command of the TCU), and
    /// [`interrupted_at`](Self::interrupted_at) records the cut, which the
    /// design checks, the verdicts and the reports read.
    ///
    /// A stop on a condition has no time yet: the timeline keeps the whole
    /// start and records the stop as [`pending_stop`](Self::pending_stop).
    pub fn with_stop(self, stop: Option<&Stop>) -> Result<Timeline, Vec<Diagnostic>> {
        let Some(stop) = stop else {
            return Ok(self);
        };
        match &stop.trigger {
            Trigger::At(at) => self.with_stop_at(stop, at),
            Trigger::When(_) => Ok(Timeline {
                pending_stop: Some(stop.kind),
                ..self
            }),
        }
    }

    /// This start's timeline with `stop` at `at`: its written time, or the
    /// time the run found its condition to hold (`at`'s span is then the
    /// condition's). One path for both, so that a stop on a condition
    /// happens exactly as a stop written at that time.
    pub fn with_stop_at(mut self, stop: &Stop, at: &Val) -> Result<Timeline, Vec<Diagnostic>> {
        let problems = stop_problems(stop, at);
        if !problems.is_empty() {
            return Err(problems);
        }
        self.pending_stop = None;
        let at_val = at;
        let at = at.si;
        if at < self.end_of_start {
            self.phases.retain(|p| p.start < at);
            if let Some(last) = self.phases.last_mut() {
                last.end = last.end.min(at);
            }
            self.interrupted_at = Some(at);
        }
        self.stop = Some(TimedStop {
            kind: stop.kind,
            at: at_val.si,
            brake: stop.brake.as_ref().map(|b| TimedBrake {
                on: b.on,
                torque: b.torque.si,
                start: at_val.si + b.delay.si.max(0.0),
                ramp: b.ramp.si.max(0.0),
            }),
            ramp: stop.ramp.as_ref().map(|r| TimedRamp {
                curve: r.curve,
                start: at_val.si,
                time: r.time.si,
            }),
        });
        Ok(self)
    }

    /// The timeline of `start` run by `drive` (the programme drive), or every
    /// reason it cannot be planned, as `conv::design::programme` errors.
    pub fn plan(start: &Start, drive: Option<&Drive>) -> Result<Timeline, Vec<Diagnostic>> {
        let problems = problems(start, drive);
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut phases = Vec::new();
        let mut steps = Vec::new();
        match start {
            Start::Segmented(seg) => {
                // `problems` found a gearbox on the drive.
                let shift = drive.and_then(|d| d.gearbox.as_ref()).map(|g| &g.shift);
                let mut t = 0.0;
                for (k, step) in seg.gears.iter().enumerate() {
                    if k > 0 {
                        for (kind, duration) in shift.iter().flat_map(|s| s.phases()) {
                            if duration.si > 0.0 {
                                phases.push(TimedPhase {
                                    kind,
                                    start: t,
                                    end: t + duration.si,
                                    step: k,
                                });
                                t += duration.si;
                            }
                        }
                    }
                    let ramp_start = t;
                    phases.push(TimedPhase {
                        kind: PhaseKind::Ramp,
                        start: t,
                        end: t + step.ramp.si,
                        step: k,
                    });
                    t += step.ramp.si;
                    if step.hold.si > 0.0 {
                        phases.push(TimedPhase {
                            kind: PhaseKind::Hold,
                            start: t,
                            end: t + step.hold.si,
                            step: k,
                        });
                        t += step.hold.si;
                    }
                    steps.push(TimedStep {
                        gear_number: Some(step.gear),
                        ramp_start,
                        ramp: step.ramp.si,
                        hold_end: t,
                    });
                }
            }
            Start::Curve(curve) => {
                phases.push(TimedPhase {
                    kind: PhaseKind::Ramp,
                    start: 0.0,
                    end: curve.time.si,
                    step: 0,
                });
                steps.push(TimedStep {
                    gear_number: None,
                    ramp_start: 0.0,
                    ramp: curve.time.si,
                    hold_end: curve.time.si,
                });
            }
        }
        let end_of_start = phases.last().map_or(0.0, |p| p.end);
        Ok(Timeline {
            phases,
            steps,
            end_of_start,
            stop: None,
            interrupted_at: None,
            pending_stop: None,
        })
    }

    /// When the start's phases end on this timeline, s: `end_of_start`, or
    /// the stop's time when a stop cuts the start short. The windows "during
    /// the start" (the start's extremes, its rms torque, its slack) end here.
    pub fn start_ends(&self) -> f64 {
        self.interrupted_at.unwrap_or(self.end_of_start)
    }

    /// The planned steps the run begins: every step without a stop during
    /// the start; with one, the steps up to the one in force at the stop (a
    /// step begins with the shift that leads into it). A design check judges
    /// these and no others: the steps after the cut never happen.
    pub fn steps_begun(&self) -> &[TimedStep] {
        &self.steps[..begun_step_count(&self.phases, self.steps.len(), self.interrupted_at)]
    }

    /// The phases of a run that ends at `until`: a `Run` phase after the
    /// start, and a run shorter than the programme simply ends early (the
    /// phases after `until` are dropped, the last one is cut at it).
    pub fn phases_until(&self, until: f64) -> Vec<TimedPhase> {
        let mut phases = self.phases.clone();
        // The run and the stop belong to the last step that began (a stop
        // during the start: the step in force at the stop).
        let last_step = self.steps_begun().len().saturating_sub(1);
        // The drive runs on from the start's end to the stop (if any), and
        // the stop's phase lasts to the end of the run; a stop at the
        // start's end has no `Run` phase before it.
        let stop_at = self.stop.map_or(f64::INFINITY, |s| s.at);
        let run_end = until.min(stop_at);
        if run_end > self.end_of_start {
            phases.push(TimedPhase {
                kind: PhaseKind::Run,
                start: self.end_of_start,
                end: run_end,
                step: last_step,
            });
        }
        if let Some(stop) = self.stop {
            // The power goes off at the stop; a brake acts from its start
            // (after its delay): the phases are the coast up to there and
            // the brake after it.
            let brake_start = stop.brake.map_or(f64::INFINITY, |b| b.start);
            if until > stop.at && brake_start > stop.at && stop.ramp.is_none() {
                phases.push(TimedPhase {
                    kind: PhaseKind::Coast,
                    start: stop.at,
                    end: until.min(brake_start),
                    step: last_step,
                });
            }
            if stop.ramp.is_some() {
                // A ramp stop is one phase: the drives follow the falling
                // reference, and after the ramp its zero.
                if until > stop.at {
                    phases.push(TimedPhase {
                        kind: PhaseKind::RampDown,
                        start: stop.at,
                        end: until,
                        step: last_step,
                    });
                }
            } else if until > brake_start {
                phases.push(TimedPhase {
                    kind: PhaseKind::Brake,
                    start: brake_start,
                    end: until,
                    step: last_step,
                });
            }
        }
        phases.retain(|p| p.start < until);
        if let Some(last) = phases.last_mut() {
            last.end = last.end.min(until);
        }
        phases
    }
}

/// Every reason `start`, run by `drive`, cannot be planned.
fn problems(start: &Start, drive: Option<&Drive>) -> Vec<Diagnostic> {
    let code = codes::DESIGN_PROGRAMME;
    let mut out = Vec::new();
    match start {
        Start::Segmented(seg) => {
            let Some(g) = drive.and_then(|d| d.gearbox.as_ref()) else {
                let mut d = Diagnostic::error(
                    code,
                    "a segmented start needs a gearbox on the head drive",
                )
                .with_primary(seg.span, "segmented start, one ramp per gear")
                .with_help(
                    "add a `gearbox` to the head drive, or start with a classical curve instead",
                );
                if let Some(drive) = drive {
                    d = d.with_secondary(drive.span, "this drive has no gearbox");
                }
                out.push(d.with_note("inputs: start = segmented, head drive gearbox = none"));
                return out;
            };
            if seg.gears.is_empty() {
                out.push(
                    Diagnostic::error(code, "the segmented start has no gear steps")
                        .with_primary(seg.span, "no `gear` steps")
                        .with_help(
                            "add `gear 1 { ramp = ..., hold = ... }` and the following gears",
                        )
                        .with_note("inputs: 0 gear steps"),
                );
            }
            // Numbering: the first step that breaks 1, 2, 3, ... is reported;
            // later ones would only repeat the same mistake.
            if let Some((i, gs)) = seg
                .gears
                .iter()
                .enumerate()
                .find(|(i, gs)| gs.gear != i + 1)
            {
                let expected = i + 1;
                let mut d = Diagnostic::error(
                    code,
                    format!(
                        "gear step {expected} is numbered gear {}; steps must be gear 1, 2, 3, ... in order",
                        gs.gear
                    ),
                )
                .with_primary(gs.span, format!("expected `gear {expected}` here"));
                if let Some(prev) = i.checked_sub(1).and_then(|p| seg.gears.get(p)) {
                    d = d.with_secondary(prev.span, format!("previous step: gear {}", prev.gear));
                }
                out.push(
                    d.with_help(format!(
                        "the AMT upshifts one gear at a time: number this step `gear {expected}`"
                    ))
                    .with_note(format!(
                        "inputs: step {expected} of {} is gear {}",
                        seg.gears.len(),
                        gs.gear
                    )),
                );
            }
            if seg.gears.len() > g.gears.len() {
                let first_extra = &seg.gears[g.gears.len()];
                out.push(
                    Diagnostic::error(
                        code,
                        format!(
                            "the programme has {} gear steps but the gearbox has {} gears",
                            seg.gears.len(),
                            g.gears.len()
                        ),
                    )
                    .with_primary(first_extra.span, "no such gear in the gearbox")
                    .with_secondary(g.gears_span, format!("{} gear ratios", g.gears.len()))
                    .with_help("remove the extra gear steps, or add their ratios to the gearbox")
                    .with_note(format!(
                        "inputs: {} gear steps, {} gears",
                        seg.gears.len(),
                        g.gears.len()
                    )),
                );
            }
            for gs in &seg.gears {
                if !positive(gs.ramp.si) {
                    out.push(non_positive(
                        &gs.ramp,
                        format!("gear {} ramp", gs.gear),
                        "a ramp must last a positive time: its plateau acceleration is the speed step over 0.75 times the ramp",
                    ));
                }
                if !non_negative(gs.hold.si) {
                    out.push(negative(&gs.hold, format!("gear {} hold", gs.gear)));
                }
            }
            for (kind, v) in g.shift.phases() {
                if !non_negative(v.si) {
                    out.push(negative(v, format!("shift phase `{}`", kind.name())));
                }
            }
        }
        Start::Curve(c) => {
            if let CurveKind::Trapezoid { n } = c.kind {
                if n < 4 {
                    out.push(
                        Diagnostic::error(
                            code,
                            format!("trapezoid start curve with N = {n}; N must be at least 4"),
                        )
                        .with_primary(c.kind_span, format!("N = {n}"))
                        .with_help(
                            "use N >= 4 (eq. 3: the flanks last T/N each, so N < 4 leaves less than half the start on the plateau)",
                        )
                        .with_note(format!("inputs: N = {n}")),
                    );
                }
            }
            if !positive(c.time.si) {
                out.push(non_positive(
                    &c.time,
                    "start time".to_string(),
                    "the curve's peak acceleration grows as 1/T",
                ));
            }
            if !positive(c.target_speed.si) {
                out.push(
                    Diagnostic::error(
                        code,
                        format!(
                            "target speed is {} m/s; it must be positive",
                            sig(c.target_speed.si, 3)
                        ),
                    )
                    .with_primary(c.target_speed.span, "target speed")
                    .with_help("set the belt speed the start should reach")
                    .with_note(format!(
                        "inputs: target speed {} m/s",
                        sig(c.target_speed.si, 3)
                    )),
                );
            }
        }
    }
    out
}

/// How many of `step_count` planned steps begin on a timeline whose start
/// phases are `phases`: all without a cut, else up to the step of the last
/// phase (the one the cut ends).
fn begun_step_count(phases: &[TimedPhase], step_count: usize, cut: Option<f64>) -> usize {
    match (cut, phases.last()) {
        (Some(_), Some(last)) => (last.step + 1).min(step_count),
        _ => step_count,
    }
}

/// Every reason `stop` cannot be planned: it must begin after the run's
/// start (t = 0). At t = 0 there is no start to cut and no motion to stop;
/// before it, time would run backwards. Any later time is a stop: after the
/// start, or during it (a power failure on a ramp or in a shift).
fn stop_problems(stop: &Stop, at: &Val) -> Vec<Diagnostic> {
    let code = codes::DESIGN_PROGRAMME;
    let span = at.span;
    let at = at.si;
    let what = format!("stop {}", stop.kind.name());
    if !positive(at) {
        return vec![Diagnostic::error(
            code,
            format!("the {what} is at {}; it must be after the run starts (t = 0)", secs(at)),
        )
        .with_primary(span, format!("at = {}", secs(at)))
        .with_secondary(stop.kind_span, "this stop")
        .with_help("`at` counts from the run's start (t = 0): write a time after it, during the start (`at = 12 s`, a power failure on the ramp) or after it (`at = end_of_start + 10 s`)")
        .with_note(format!("inputs: stop at {}", secs(at)))];
    }
    let mut out = Vec::new();
    if let Some(ramp) = &stop.ramp {
        if !positive(ramp.time.si) {
            out.push(non_positive(
                &ramp.time,
                "stop ramp time".to_string(),
                "the ramp's peak deceleration grows as 1/T",
            ));
        }
        if let CurveKind::Trapezoid { n } = ramp.curve {
            if n < 4 {
                out.push(
                    Diagnostic::error(
                        code,
                        format!("trapezoid stop ramp with N = {n}; N must be at least 4"),
                    )
                    .with_primary(ramp.curve_span, format!("N = {n}"))
                    .with_help(
                        "use N >= 4 (eq. 3: the flanks last T/N each, so N < 4 leaves less than half the ramp on the plateau)",
                    )
                    .with_note(format!("inputs: N = {n}")),
                );
            }
        }
    }
    out
}

/// The stop of a programme when it begins at or after the run's end
/// `until` (`simulate.until`): the run would end before the stop, which
/// would then be silently ignored.
/// A stop on a condition has no time to judge here: one that never holds
/// within the run fails the run instead (docs/model.md, "Events on a
/// condition").
pub fn stop_beyond_run(stop: &Stop, until: &Val) -> Option<Diagnostic> {
    let at = stop.at()?;
    (at.si >= until.si).then(|| {
        Diagnostic::error(
            codes::DESIGN_PROGRAMME,
            format!(
                "the stop {} at {} is not before the run ends at {}",
                stop.kind.name(),
                secs(at.si),
                secs(until.si)
            ),
        )
        .with_primary(at.span, format!("at = {}", secs(at.si)))
        .with_secondary(until.span, format!("until = {}", secs(until.si)))
        .with_help("end the run well after the stop: the run ends when the belt is at rest, so `until` is only its limit (e.g. `until = end_of_start + 120 s`)")
        .with_note(format!(
            "inputs: stop at {}, until = {}",
            secs(at.si),
            secs(until.si)
        ))
    })
}

/// True for a positive number; false for zero, negatives and NaN, so that a
/// NaN input is reported rather than silently passed.
fn positive(x: f64) -> bool {
    x > 0.0
}

/// True for zero or a positive number; false for negatives and NaN.
fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// s, three significant digits.
pub(crate) fn secs(t: f64) -> String {
    format!("{} s", sig(t, 3))
}

fn non_positive(v: &Val, what: String, why: &str) -> Diagnostic {
    Diagnostic::error(
        codes::DESIGN_PROGRAMME,
        format!("{what} is {}; it must be positive", secs(v.si)),
    )
    .with_primary(v.span, format!("{what} = {}", secs(v.si)))
    .with_help(format!("give the {what} a positive duration ({why})"))
    .with_note(format!("inputs: {what} = {}", secs(v.si)))
}

fn negative(v: &Val, what: String) -> Diagnostic {
    Diagnostic::error(
        codes::DESIGN_PROGRAMME,
        format!("{what} is {}; it must not be negative", secs(v.si)),
    )
    .with_primary(v.span, format!("{what} = {}", secs(v.si)))
    .with_help(format!("give the {what} a duration of zero or more"))
    .with_note(format!("inputs: {what} = {}", secs(v.si)))
}

//! `conv::design::pulley_slip`: the head drive pulley must transmit the
//! start's peak drive force without slipping (Euler-Eytelwein, eq. 13-15, 19).
//!
//! - Quasi-statics at the designed peak acceleration a (the largest plateau
//!   of a segmented start, the peak of a curve): the whole belt accelerates
//!   together, so every node carries its resistance, its gravity force and
//!   `m_i a`, and the loop's statics (`statics::running_tensions`, the same
//!   tensions the simulator settles to) give every element's tension.
//! - Loose side F_2: the element that runs onto the drive pulley. A gravity
//!   take-up holds its own element at F_t / 2 (it carries two strands); a
//!   fixed take-up holds the loop's length, so its pretension sets the loop's
//!   total stretch and, running, the loose side falls below the pretension
//!   by as much as the tight side rises (weighted by compliance).
//! - Tight side F_1 = F_2 + F_f + F_lift + m_b a, with m_b every mass of the
//!   loop the start accelerates (belt, load, idler rolls, non-driven
//!   pulleys) and F_lift the gravity component of inclined segments. The
//!   belt's internal spring and damper forces of eq. 19 are left out:
//!   quasi-statically the whole belt moves together.
//! - Capacity F_dmax = F_2 (e^(mu alpha) - 1) (eq. 14); margin =
//!   F_dmax / (F_1 - F_2). The pulley slips when the margin is below 1; the
//!   check warns below `limits.min_slip_margin` (the simulator then shows
//!   the slip, and its slip verdict fails the run).
//! - The least friction coefficient that holds: mu_min = ln(F_1 / F_2) / alpha.
//!
//! Several drives. Each drive's pulley is judged with its own share
//! `F_k` of the drive force, the split `load_sharing::splits` gives for the
//! run's load-sharing law, and with the side tensions the same loop statics
//! give at its own pulley when every further drive pulls its share at its
//! node (`statics::running_tensions_with_drives`): the tight side is the
//! element arriving at the pulley, the loose side `F_2` the one leaving it,
//! and the margin is `F_2 (e^(mu alpha) - 1) / F_k`. The split changes where
//! a further drive switches on, so besides the peak the check looks at each
//! `start_delay` inside the start, just before the drive starts (the others
//! carry its share) and as it starts, and reports each drive at its least
//! margin. One drive keeps the peak alone, with `F_k` the whole force.

use super::loose_side_drop::{self, Before, ForceRise, LooseSideDrop};
use super::{accel, gear_plan, kn, num, BeltLoad};
use crate::curves::peak_accel_at;
use crate::drive::euler_eytelwein_capacity;
use crate::load_sharing::{self, LoadSplit, OperatingPoint, ShareLaw};
use crate::ring::Ring;
use crate::{modal, ring, statics};
use conv_sema::scenario::{BeltElement, Drive, Scenario, Start, TakeUp};
use conv_syntax::{Diagnostic, Span};
use conv_units::sig;

pub const CODE: &str = "conv::design::pulley_slip";

/// Below this a pulley friction coefficient is not a belt-on-pulley value:
/// bare steel pulleys start at about 0.25 (DIN 22101), so a tenth of that is
/// certainly something else.
const LOW_FRICTION: f64 = 0.1;

/// The force balance of the drive pulley at the designed peak acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipBudget {
    /// F_2 at the peak, N.
    pub loose: f64,
    /// The take-up's strand tension at rest, N: F_t / 2 or the pretension.
    /// `loose` moves one for one with it.
    pub strand: f64,
    /// F_f, N.
    pub resistance: f64,
    /// Gravity against travel on inclined segments, N.
    pub lift: f64,
    /// m_b, kg.
    pub mass: f64,
    /// Designed peak belt acceleration, m/s^2.
    pub accel: f64,
    /// mu between belt and pulley.
    pub friction: f64,
    /// alpha, rad.
    pub wrap: f64,
    /// The part of the belt's drive force this drive's pulley transmits,
    /// `F_k / (F_f + F_lift + m_b a)` (`load_sharing`): 1 for the only drive.
    pub share: f64,
    /// At a moment whose force rises faster than the take-up answers: the
    /// bound `loose` is (`loose_side_drop`), with its inputs.
    pub fast_rise: Option<LooseSideDrop>,
}

impl SlipBudget {
    /// F_1 - F_2 the start needs of this pulley: its share of
    /// `F_f + F_lift + m_b a`, N.
    pub fn drive_force(&self) -> f64 {
        self.share * (self.resistance + self.lift + self.mass * self.accel)
    }

    /// F_1, N.
    pub fn tight(&self) -> f64 {
        self.loose + self.drive_force()
    }

    /// The slacker of the pulley's two sides, N: the side leaving the
    /// pulley (`loose`) while the drive pulls, the side arriving while it
    /// holds the belt back (a downhill conveyor, `drive_force() < 0`): then
    /// the pulley brakes the belt and the arriving side is the slack one.
    pub fn slack_side(&self) -> f64 {
        self.loose.min(self.tight())
    }

    /// F_dmax = F_slack (e^(mu alpha) - 1), N: what friction can transmit
    /// either way.
    pub fn capacity(&self) -> f64 {
        euler_eytelwein_capacity(self.friction, self.wrap, self.slack_side().max(0.0))
    }

    /// F_dmax / |F_1 - F_2|; infinite when the belt needs no force from this
    /// pulley. A pulley that holds a downhill belt back is judged like one
    /// that drives: friction must transmit the force either way.
    pub fn margin(&self) -> f64 {
        let need = self.drive_force().abs();
        if need == 0.0 {
            f64::INFINITY
        } else {
            self.capacity() / need
        }
    }

    /// The least friction coefficient that holds F_1 / F_2:
    /// ln(F_1 / F_2) / alpha; infinite without loose-side tension.
    pub fn mu_min(&self) -> f64 {
        self.mu_for_margin(1.0)
    }

    /// The least friction coefficient that gives `margin`:
    /// ln(1 + margin (F_1 - F_2) / F_2) / alpha.
    pub fn mu_for_margin(&self, margin: f64) -> f64 {
        let need = self.drive_force().abs();
        let slack = self.slack_side();
        if need == 0.0 {
            0.0
        } else if slack <= 0.0 || self.wrap <= 0.0 {
            f64::INFINITY
        } else {
            (1.0 + margin * need / slack).ln() / self.wrap
        }
    }

    /// The least loose-side tension that gives `margin` at this friction:
    /// margin (F_1 - F_2) / (e^(mu alpha) - 1), N, while the drive pulls;
    /// while it holds the belt back the arriving side is the slack one and
    /// lies `|F_1 - F_2|` below the loose side, which must be that much
    /// higher.
    pub fn loose_for_margin(&self, margin: f64) -> f64 {
        // The capacity per newton of slack-side tension, e^(mu alpha) - 1.
        let e = euler_eytelwein_capacity(self.friction, self.wrap, 1.0);
        let need = self.drive_force();
        if e <= 0.0 {
            f64::INFINITY
        } else if need >= 0.0 {
            margin * need / e
        } else {
            margin * -need / e - need
        }
    }

    /// The take-up strand tension at rest that gives `margin`, N: the loop's
    /// statics are linear, so the loose side at the peak moves one for one
    /// with the strand tension.
    pub fn strand_for_margin(&self, margin: f64) -> f64 {
        self.loose_for_margin(margin) + (self.strand - self.loose)
    }
}

/// The tensions of drive `drive`'s two sides, `(tight, loose)`, N, when the
/// drives pull as `split` says: the loop's statics at the split's
/// acceleration with every further drive's force at its node.
pub fn pulley_sides(
    s: &Scenario,
    ring: &Ring,
    split: &LoadSplit,
    drive: usize,
) -> Option<(f64, f64)> {
    let node = ring.drive_node(drive)?;
    let forces: Vec<(usize, f64)> = split
        .shares
        .iter()
        .filter_map(|d| Some((ring.drive_node(d.drive)?, d.force)))
        .filter(|(n, _)| *n != 0)
        .collect();
    let tensions =
        statics::running_tensions_with_drives(ring, &s.take_up, split.point.accel, &forces);
    let n = tensions.len();
    if n == 0 {
        return None;
    }
    Some((tensions[node], tensions[(node + n - 1) % n]))
}

/// Where the designed peak acceleration comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct PeakSource {
    /// "gear 1" or "sine curve"; for a moment at a start delay, "moment
    /// before drive `tail` starts (t = 5 s)".
    pub what: String,
    pub span: Span,
    /// The designed peak (false for a moment at a start delay).
    pub is_peak: bool,
    /// How fast the drives' forces rise to this moment's (a gear's plateau,
    /// a curve's peak); `None` where the check keeps the statics.
    pub rise: Option<ForceRise>,
    /// A gear's plateau the TCU re-plans after a shift.
    pub replan: Option<Replan>,
    /// Steady running after a `trip`: the tripped drives are off.
    pub after_trip: bool,
}

/// The TCU's re-plan of a gear's ramp as the check expects it
/// (`Programme::ramp_scale`): the shift before the ramp interrupts every
/// drive's torque, so the belt coasts at `-(F_f + F_lift) / m_b` from the
/// end of the previous hold to the ramp's start, and the TCU scales the
/// trapezoid to make up the speed lost. The coast without any drive's torque
/// is the most a shift can lose (torque in the release and touch phases, or a
/// drive that does not shift, only loses less), so the re-planned plateau is
/// the largest the run can ask.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Replan {
    /// The gear's designed plateau a_kmax, m/s^2.
    pub designed_accel: f64,
    /// The belt speed the shift leaves at the ramp's start, m/s.
    pub entry_speed: f64,
}

impl PeakSource {
    /// "gear 1 peak", "sine curve peak", or the start-delay moment.
    pub fn moment(&self) -> String {
        if self.is_peak {
            format!("{} peak", self.what)
        } else {
            self.what.clone()
        }
    }
}

/// The moments of the start at which the drives' pulleys are judged: each
/// gear's plateau as the TCU re-plans it after its shift (`Replan`; the
/// designed plateau for gear 1 and a written `a_max`), a curve's peak, steady
/// running after the start and, with several drives, each further drive's
/// `start_delay` inside the start, just before and as it switches on.
pub fn judged_points(
    s: &Scenario,
    ring: &Ring,
    load: &BeltLoad,
) -> Vec<(OperatingPoint, PeakSource)> {
    let mut points = Vec::new();
    // The belt's lowest mode with the drive pulleys held, the condition of a
    // start (`conv::design::belt_waves`): a rise shorter than a few of its
    // periods overshoots (`modal::ramp_load_factor`).
    let held = modal::belt_modes_held(s, ring);
    // The programme, planned once for every moment below.
    let programme = crate::programme::Programme::from_scenario(s).ok();
    let (period, zeta) = (held.fundamental_period(), held.fundamental_damping());
    // Only ever raised: a pulse short against the period pulls less than
    // statics in this one-mode picture, but the higher modes answer it
    // more fully, so statics stays the floor.
    let load_factor = |shape: &dyn Fn(f64) -> f64, duration: f64| {
        period.map_or(1.0, |t| {
            modal::peak_force_ratio(shape, duration, t, zeta.unwrap_or(0.0)).max(1.0)
        })
    };
    match &s.start {
        Start::Segmented(seg) => {
            let plan = gear_plan(s);
            // Coasting with every drive's torque interrupted.
            let coast = if load.mass > 0.0 {
                -(load.resistance + load.lift) / load.mass
            } else {
                0.0
            };
            let mut previous_hold_end: Option<f64> = None;
            for (p, planned) in plan
                .iter()
                .zip(programme.iter().flat_map(|pr| pr.steps_begun()))
            {
                let hold_end = previous_hold_end.replace(planned.hold_end);
                if !(p.ramp.si > 0.0 && p.a_max.is_finite()) {
                    continue;
                }
                let (a, replan, before) = match (hold_end, &programme) {
                    (Some(end), Some(pr)) => {
                        let entry = (p.v_start + coast * (p.start - end)).max(0.0);
                        let a = p.a_max * pr.ramp_scale(p.step, entry);
                        let replan = (a != p.a_max).then_some(Replan {
                            designed_accel: p.a_max,
                            entry_speed: entry,
                        });
                        (a, replan, Before::Coasting { accel: coast })
                    }
                    _ => (p.a_max, None, Before::Rest),
                };
                let entry = replan.map_or(p.v_start, |r| r.entry_speed);
                let factor = load_factor(&modal::trapezoid_shape(p.ramp.si), p.ramp.si);
                // The plateau runs from a quarter to three quarters of the
                // ramp (eq. 5, N = 4); the drives on at its start carry it,
                // and the belt's inertia as its lowest mode overshoots.
                points.push((
                    OperatingPoint {
                        time: p.start + 0.25 * p.ramp.si,
                        accel: factor * a,
                        speed: entry + 0.125 * a * p.ramp.si,
                    },
                    PeakSource {
                        what: format!("gear {}", p.gear),
                        span: p.ramp.span,
                        is_peak: true,
                        rise: Some(ForceRise {
                            rise_time: 0.25 * p.ramp.si,
                            before,
                            load_factor: factor,
                            accel: a,
                        }),
                        replan,
                        after_trip: false,
                    },
                ));
            }
            if points.is_empty() {
                points.push((
                    OperatingPoint {
                        time: 0.0,
                        accel: 0.0,
                        speed: 0.0,
                    },
                    PeakSource {
                        what: "no ramp".to_string(),
                        span: seg.span,
                        is_peak: true,
                        rise: None,
                        replan: None,
                        after_trip: false,
                    },
                ));
            }
        }
        Start::Curve(c) => {
            let (a, at) = if c.time.si > 0.0 {
                let peak = peak_accel_at(c.kind, c.target_speed.si, c.time.si);
                (peak.value, peak.at)
            } else {
                (0.0, 0.0)
            };
            let v = if c.time.si > 0.0 {
                crate::curves::classical_speed(c.kind, c.target_speed.si, c.time.si, at)
            } else {
                0.0
            };
            let factor = if c.time.si > 0.0 {
                let (kind, target, time) = (c.kind, c.target_speed.si, c.time.si);
                let shape = move |t: f64| crate::curves::classical_accel(kind, target, time, t) / a;
                load_factor(&shape, time)
            } else {
                1.0
            };
            points.push((
                OperatingPoint {
                    time: at,
                    accel: factor * a,
                    speed: v,
                },
                PeakSource {
                    what: format!("{} curve", c.kind.name()),
                    span: c.time.span,
                    is_peak: true,
                    rise: (at > 0.0).then_some(ForceRise {
                        rise_time: at,
                        before: Before::Rest,
                        load_factor: factor,
                        accel: a,
                    }),
                    replan: None,
                    after_trip: false,
                },
            ));
        }
    }
    // Steady running at the programme's final speed: where a downhill belt
    // needs the most holding back (no acceleration helps the pulley), and
    // for a driving belt never the least margin, so the peak stays the
    // judged moment there.
    // With a trip the belt runs settled twice: with every drive on, up to
    // the first trip after the start, and without the tripped drives, whose
    // load the others take (`load_sharing`, `ShareLaw::Tripped`).
    if let Some(point) = load_sharing::settled_point(s) {
        let span = match &s.start {
            Start::Segmented(seg) => seg.span,
            Start::Curve(c) => c.target_speed.span,
        };
        let end_of_start = programme.as_ref().map_or(0.0, |p| p.start_ends());
        let trips: Vec<(&str, &conv_sema::scenario::Trip)> = s
            .drives
            .iter()
            .filter_map(|d| Some((d.name.as_str(), d.trip.as_ref()?)))
            .collect();
        // A trip on a condition may come at any time: only a timed one
        // bounds the running with every drive on.
        let first_trip = trips
            .iter()
            .filter_map(|(_, t)| t.at().map(|at| at.si))
            .reduce(f64::min);
        if first_trip.is_none_or(|at| at > end_of_start) {
            let time = first_trip.map_or(point.time, |at| at - 1e-9 * at.max(1.0));
            points.push((
                OperatingPoint { time, ..point },
                PeakSource {
                    what: "steady running after the start".to_string(),
                    span,
                    is_peak: false,
                    rise: None,
                    replan: None,
                    after_trip: false,
                },
            ));
        }
        if let Some((_, last)) = trips.last() {
            let tripped: Vec<String> = trips
                .iter()
                .map(|(name, t)| match t.at() {
                    Some(at) => format!("`{name}` at {}", super::secs(at.si)),
                    None => format!("`{name}` on its condition"),
                })
                .collect();
            points.push((
                point,
                PeakSource {
                    what: format!("steady running after the trip of {}", tripped.join(", ")),
                    span: last.span,
                    is_peak: false,
                    rise: None,
                    replan: None,
                    after_trip: true,
                },
            ));
        }
    }
    if s.drives.len() < 2 {
        return points;
    }
    let Some(programme) = programme else {
        return points;
    };
    for d in &s.drives {
        let t = d.start_delay.si;
        // A drive that would switch on after a stop during the start never
        // does.
        if !(t > 0.0 && t < programme.start_ends()) {
            continue;
        }
        let accel = programme.accel(t);
        let speed = programme.speed(t);
        // Just before: the simulator switches a drive on at `t >= delay`.
        let before = t - 1e-9 * t.max(1.0);
        for (time, when) in [(before, "moment before"), (t, "moment")] {
            points.push((
                OperatingPoint { time, accel, speed },
                PeakSource {
                    what: format!("{when} drive `{}` starts (t = {})", d.name, super::secs(t)),
                    span: d.start_delay.span,
                    is_peak: false,
                    rise: None,
                    replan: None,
                    after_trip: false,
                },
            ));
        }
    }
    points
}

/// Drive `drive`'s slip budget at one operating point of `split`, reached
/// by `rise` (`None`: quasi-statically).
fn budget_at(
    s: &Scenario,
    ring: &Ring,
    load: &BeltLoad,
    split: &LoadSplit,
    drive: usize,
    rise: Option<&ForceRise>,
) -> Option<SlipBudget> {
    let d = s.drives.get(drive)?;
    let (_, quasi_static) = pulley_sides(s, ring, split, drive)?;
    let node = ring.drive_node(drive)?;
    let force = split.fraction(drive) * split.belt_force;
    let fast_rise = rise.filter(|_| force > 0.0).map(|rise| {
        let before = match rise.before {
            Before::Rest => statics::rest_tensions(ring, &s.take_up),
            Before::Coasting { accel } => statics::running_tensions(ring, &s.take_up, accel),
        };
        let n = before.len();
        LooseSideDrop {
            quasi_static,
            before: before[(node + n - 1) % n],
            // Before the rise the drive's torque is interrupted (a shift) or
            // the belt is at rest: the whole force is the rise.
            force_rise: force,
            loose_part: loose_side_drop::loose_part(ring, node),
            relief_time: loose_side_drop::relief_time(ring, node, &s.take_up),
            rise_time: rise.rise_time,
        }
    });
    let loose = fast_rise.map_or(quasi_static, |f| f.loose());
    Some(SlipBudget {
        loose,
        strand: s.take_up.strand_tension(),
        resistance: load.resistance,
        lift: load.lift,
        mass: load.mass,
        accel: split.point.accel,
        friction: d.pulley.friction.si,
        wrap: d.pulley.wrap.si,
        share: split.fraction(drive),
        fast_rise,
    })
}

/// One drive's slip budget at its least margin over the judged points
/// (`judged_points`), with the law that gave its share.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveSlip {
    /// Index into `Scenario::drives`.
    pub drive: usize,
    pub budget: SlipBudget,
    pub source: PeakSource,
    pub law: ShareLaw,
    /// The split the budget was read from.
    pub split: LoadSplit,
}

/// Every drive's slip budget at its least margin, in loop order.
pub fn drive_slips(s: &Scenario) -> Vec<DriveSlip> {
    let ring = ring::discretise(s);
    let load = BeltLoad::of_ring(s, &ring);
    let points: Vec<(Vec<LoadSplit>, PeakSource)> = judged_points(s, &ring, &load)
        .into_iter()
        .map(|(point, source)| (load_sharing::splits(s, &load, point), source))
        .collect();
    let mut out = Vec::new();
    for placed in s.drives_in_loop() {
        let mut worst: Option<DriveSlip> = None;
        for (splits, source) in &points {
            let Some(split) = load_sharing::judging_split(splits, placed.index) else {
                continue;
            };
            let Some(budget) =
                budget_at(s, &ring, &load, split, placed.index, source.rise.as_ref())
            else {
                continue;
            };
            let law = split.share(placed.index).map_or(ShareLaw::Alone, |d| d.law);
            if worst
                .as_ref()
                .is_none_or(|w| budget.margin() < w.budget.margin())
            {
                worst = Some(DriveSlip {
                    drive: placed.index,
                    budget,
                    source: source.clone(),
                    law,
                    split: split.clone(),
                });
            }
        }
        out.extend(worst);
    }
    out
}

/// The programme drive's slip budget and where its peak acceleration comes
/// from.
pub fn slip_budget(s: &Scenario) -> Option<(SlipBudget, PeakSource)> {
    let (index, _) = s.programme_drive()?;
    drive_slips(s)
        .into_iter()
        .find(|d| d.drive == index)
        .map(|d| (d.budget, d.source))
}

/// Drive `drive`'s budget in settled running at the programme's final speed
/// with every drive on (`load_sharing::settled_point`).
pub fn settled_budget(s: &Scenario, drive: usize) -> Option<SlipBudget> {
    let ring = ring::discretise(s);
    let load = BeltLoad::of_ring(s, &ring);
    let point = load_sharing::settled_point(s)?;
    let splits = load_sharing::splits(s, &load, point);
    let split = load_sharing::judging_split(&splits, drive)?;
    budget_at(s, &ring, &load, split, drive, None)
}

/// The spans that set the belt's resistance: the total, or the segments'
/// own values.
pub(crate) fn resistance_spans(s: &Scenario) -> Vec<Span> {
    let mut spans: Vec<Span> = s.belt.resistance.iter().map(|r| r.span).collect();
    spans.extend(s.belt.elements.iter().filter_map(|e| match e {
        BeltElement::Segment(seg) => seg.resistance.map(|r| r.span),
        BeltElement::Pulley(_) => None,
    }));
    spans
}

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    drive_slips(s)
        .iter()
        .filter_map(|slip| {
            let d = s.drives.get(slip.drive)?;
            report(s, d, slip)
        })
        .collect()
}

/// The diagnostic for one drive's pulley, if its least margin is below the
/// required one.
fn report(s: &Scenario, d: &Drive, slip: &DriveSlip) -> Option<Diagnostic> {
    let b = slip.budget;
    let source = &slip.source;
    let limit = s.limits.min_slip_margin;
    let margin = b.margin();
    if margin >= limit.si {
        return None;
    }
    // With one drive its loose side is the take-up's strand; with several
    // the loose side of each pulley follows from the loop's statics.
    let on_pulley = if s.drives.len() > 1 {
        format!(" on `{}`'s loose side", d.name)
    } else {
        " per strand".to_string()
    };
    let (take_up_span, take_up_text, take_up_what) = match &s.take_up {
        TakeUp::Gravity { force, .. } => (
            force.span,
            format!(
                "take-up force {} gives F_2 = {}{on_pulley}",
                kn(force.si),
                kn(b.loose)
            ),
            "gravity take-up force F_t".to_string(),
        ),
        TakeUp::Winch { set_tension, .. } => (
            set_tension.span,
            format!(
                "winch set tension {} gives F_2 = {}{on_pulley}",
                kn(set_tension.si),
                kn(b.loose)
            ),
            "winch set tension T_set".to_string(),
        ),
        TakeUp::Fixed { pretension, .. } => (
            pretension.span,
            format!(
                "pretension {}; the loop's length is fixed, so at the peak the loose side falls to F_2 = {}",
                kn(pretension.si),
                kn(b.loose)
            ),
            format!(
                "fixed take-up pretension {} (loop length fixed, loop statics at a)",
                kn(pretension.si)
            ),
        ),
    };
    let slips = margin < 1.0;
    let message = if slips {
        format!(
            "drive `{}` would slip at the {}: slip margin {} (the pulley holds {} of the {} needed{})",
            d.name,
            source.moment(),
            num(margin, 3),
            kn(b.capacity()),
            kn(b.drive_force().abs()),
            if b.drive_force() < 0.0 {
                " to hold the belt back"
            } else {
                ""
            }
        )
    } else {
        format!(
            "drive `{}` has slip margin {} at the {}, below the required {}",
            d.name,
            num(margin, 3),
            source.moment(),
            num(limit.si, 3)
        )
    };
    let mu_min = b.mu_min();
    // Holding a downhill belt back, the pulley needs most in steady running:
    // a gentler start does not help, a brake or a second drive does.
    let holding_back = b.drive_force() < 0.0;
    let mu_text = if mu_min.is_finite() {
        format!(
            "the least friction coefficient that holds is mu = {}",
            num(mu_min, 3)
        )
    } else if holding_back {
        "no friction coefficient holds without tension on the arriving (slack) side".to_string()
    } else {
        "no friction coefficient holds without loose-side tension".to_string()
    };
    let lengthen = match &s.start {
        _ if source.after_trip => "have another drive take the tripped drive's share".to_string(),
        _ if holding_back => "share the holding back with a further drive".to_string(),
        Start::Segmented(_) if source.is_peak => format!("lengthen {}'s ramp", source.what),
        _ => "lengthen the start".to_string(),
    };
    let raise = match &s.take_up {
        TakeUp::Gravity { .. } => {
            format!("take-up force {}", kn(2.0 * b.strand_for_margin(limit.si)))
        }
        TakeUp::Fixed { .. } => format!("pretension {}", kn(b.strand_for_margin(limit.si))),
        TakeUp::Winch { .. } => format!("set tension {}", kn(b.strand_for_margin(limit.si))),
    };
    // A friction coefficient this low is no belt-on-pulley value (bare
    // steel gives about 0.25, lagging 0.35-0.4); it is usually DIN 22101's
    // fictitious friction factor f of the idlers written in the wrong place
    // (docs/model.md section 8).
    let low_mu = if b.friction < LOW_FRICTION {
        format!(
            "; mu = {} is far below any belt-on-pulley friction (0.25-0.4) and looks like a rolling-resistance factor (DIN 22101's f)",
            num(b.friction, 3)
        )
    } else {
        String::new()
    };
    let help = format!(
        "{mu_text} ({}/alpha); for margin {} use mu >= {} (lagging), raise the loose-side tension to {} ({raise}), or {lengthen}{low_mu}",
        if holding_back { "ln(F_2/F_1)" } else { "ln(F_1/F_2)" },
        num(limit.si, 3),
        num(b.mu_for_margin(limit.si), 3),
        kn(b.loose_for_margin(limit.si)),
    );
    // A warning, not an error: the simulator models the slip (conv-sim's
    // `pulley_slip`), so the run shows what the slip does, and its built-in
    // verdict "no slip on the drive pulley" fails it.
    let mut diag = Diagnostic::warning(CODE, message)
        .with_primary(
            d.pulley.friction.span,
            format!(
                "mu = {} holds {}, margin {}",
                num(b.friction, 3),
                kn(b.capacity()),
                num(margin, 3)
            ),
        )
        .with_secondary(
            d.pulley.wrap.span,
            format!(
                "wrap {} rad ({} deg)",
                sig(b.wrap, 4),
                sig(b.wrap.to_degrees(), 4)
            ),
        )
        .with_secondary(take_up_span, take_up_text)
        .with_secondary(
            source.span,
            if source.is_peak {
                match source.rise.filter(|r| r.load_factor >= 1.005) {
                    Some(r) => format!(
                        "{} sets the peak {}, x {} as the belt's lowest mode overshoots",
                        source.what,
                        accel(r.accel),
                        num(r.load_factor, 3)
                    ),
                    None => format!("{} sets the peak {}", source.what, accel(b.accel)),
                }
            } else if source.after_trip {
                "the trip leaves the belt to the other drives".to_string()
            } else if b.accel == 0.0 && holding_back {
                format!(
                    "{}: the belt runs at its final speed, held back",
                    source.what
                )
            } else {
                format!("the start's acceleration is {} then", accel(b.accel))
            },
        );
    for span in resistance_spans(s) {
        diag = diag.with_secondary(span, format!("resistance F_f = {}", kn(b.resistance)));
    }
    if !limit.defaulted {
        diag = diag.with_secondary(limit.span, format!("required margin {}", num(limit.si, 3)));
    }
    let mut note = format!(
        "inputs: {take_up_what} -> F_2 = {}, F_f = {}, m_b = {} kg, a = {} ({}), ",
        kn(b.loose),
        kn(b.resistance),
        sig(b.mass, 6),
        accel(b.accel),
        source.what
    );
    if b.lift != 0.0 {
        note.push_str(&format!("F_lift = {}, ", kn(b.lift)));
    }
    let capacity_text = if holding_back {
        // F_1 - F_2 < 0: the arriving side is the slack one.
        "holding the belt back, F_1 is the slack side; capacity F_1 (e^(mu alpha) - 1)"
    } else {
        "capacity F_2 (e^(mu alpha) - 1)"
    };
    if let Some(r) = source.rise.filter(|r| r.load_factor >= 1.005) {
        note.push_str(&format!(
            "the belt's inertia taken at a = {} x {} (the peak pulley force over the quasi-static one of the belt's lowest mode with the drive held, its period and damping as conv::design::belt_waves has them, driven by the ramp's acceleration), ",
            accel(r.accel),
            num(r.load_factor, 3)
        ));
    }
    if let Some(r) = source.replan {
        note.push_str(&format!(
            "a re-planned by the TCU after the shift (designed {}; coasting without torque the shift leaves the belt at {}), ",
            accel(r.designed_accel),
            super::speed(r.entry_speed)
        ));
    }
    if let Some(f) = b.fast_rise.filter(|f| f.loose() < f.quasi_static) {
        note.push_str(&format!(
            "the force rises by dF = {} in {} and the take-up's answer takes {} to reach the pulley: F_2 = F_2,qs - w (F_2,qs - (F_2,before - dF Z_l / (Z_l + Z_t))) = {} with F_2,qs = {}, F_2,before = {}, Z_l / (Z_l + Z_t) = {}, w = {}, ",
            kn(f.force_rise),
            super::secs(f.rise_time),
            super::secs(f.relief_time),
            kn(f.loose()),
            kn(f.quasi_static),
            kn(f.before),
            num(f.loose_part, 3),
            num(f.weight(), 3)
        ));
    }
    note.push_str(&format!(
        "F_1 = {}, mu = {}, alpha = {} rad; {capacity_text} = {}, margin = {}, mu_min = {}",
        kn(b.tight()),
        num(b.friction, 3),
        sig(b.wrap, 4),
        kn(b.capacity()),
        num(margin, 3),
        num(mu_min, 3)
    ));
    if s.drives.len() > 1 {
        // The split behind this drive's share, drive by drive.
        let shares: Vec<String> = slip
            .split
            .shares
            .iter()
            .filter_map(|share| {
                let other = s.drives.get(share.drive)?;
                Some(format!(
                    "`{}` {} ({})",
                    other.name,
                    kn(share.force),
                    share.law.describe()
                ))
            })
            .collect();
        note.push_str(&format!(
            "; {} drives share F_f + F_lift + m_b a = {}: {}; this pulley carries share {} of it, F_1 - F_2 = {}",
            s.drives.len(),
            kn(slip.split.belt_force),
            shares.join(", "),
            num(b.share, 3),
            kn(b.drive_force())
        ));
    }
    Some(diag.with_help(help).with_note(note))
}

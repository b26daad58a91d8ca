//! The standard verdicts every run carries beside the scenario's `expect`
//! lines: the belt safety factor, the sag of every strand, the take-up's
//! travel and the motor (torque within its curve, thermal load over the
//! start). Each is judged on the run's own extremes (`summary`), the
//! formulas are `conv_model::standard`'s. A verdict whose input the scenario
//! does not give says so - not applicable, with the reason - and never
//! passes silently (docs/reports.md, "Standard verdicts").

use conv_model::drive::MotorModel;
use conv_model::standard::{
    allowable_tension, belt_kind_name, din22101_safety_factors, lift_off_tension, rms_over,
    sag_ratio, sag_tension, vfd_available_torque,
};
use conv_sema::fields::show;
use conv_sema::scenario::{BeltClassKind, BeltElement, Motor, Scenario, Segment, StandardValue};

use crate::model::{Model, TakeUpModel};
use crate::summary::{ElementEnvelope, Extremes, Peak, Summary};
use crate::trace::Trace;
use crate::verdict::Verdict;
use serde::Serialize;

/// The belt's inputs the standard verdicts need, read from the scenario in
/// this one place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeltRating {
    /// Rated breaking strength of the whole belt, N, if the belt's class
    /// and width give it.
    pub rated_strength: Option<f64>,
    /// The class's kind, which picks the default safety factors.
    pub kind: Option<BeltClassKind>,
}

/// The belt's rating as the scenario gives it: its class and width give
/// the rated strength (`Belt::rated_strength`) and the kind.
pub fn belt_rating(s: &Scenario) -> BeltRating {
    BeltRating {
        rated_strength: s.belt.rated_strength.map(|v| v.si),
        kind: s.belt.class.as_ref().map(|c| c.kind),
    }
}

/// The distance between the idler sets of belt element `element` (a
/// segment), m, if its idlers are given.
pub fn idler_pitch(s: &Scenario, element: usize) -> Option<f64> {
    match s.belt.elements.get(element)? {
        BeltElement::Segment(seg) => seg.idler_pitch(),
        BeltElement::Pulley(_) => None,
    }
}

/// The safety factors a run is judged against, (after the start, during
/// it): the scenario's `limits`, else the defaults for the belt's kind
/// (`din22101_safety_factors`, with their sources), and where they came
/// from.
fn safety_limits(s: &Scenario, kind: Option<BeltClassKind>) -> Option<(f64, f64, String)> {
    let written = (
        s.limits.min_safety_factor.map(|v| v.si),
        s.limits.min_safety_factor_start.map(|v| v.si),
    );
    let defaults = kind.map(din22101_safety_factors);
    let steady = written.0.or(defaults.map(|d| d.0))?;
    let start = written.1.or(defaults.map(|d| d.1))?;
    let source = match (written, kind) {
        ((Some(_), Some(_)), _) => "limits".to_string(),
        (_, Some(k)) => format!(
            "the defaults for {} belts where not in limits; the start default is not verified against DIN 22101",
            belt_kind_name(k)
        ),
        _ => "limits".to_string(),
    };
    Some((steady, start, source))
}

/// Every standard verdict of a run.
pub fn verdicts(s: &Scenario, model: &Model, trace: &Trace, summary: &Summary) -> Vec<Verdict> {
    let rating = belt_rating(s);
    let mut out = vec![safety_factor_verdict(
        rating,
        safety_limits(s, rating.kind),
        &summary.envelope,
    )];
    for (i, e) in s.belt.elements.iter().enumerate() {
        let BeltElement::Segment(seg) = e else {
            continue;
        };
        let mass_per_metre = seg.length.map(|l| seg.travelling_mass() / l.si);
        let sag = SagInputs {
            segment: &seg.name,
            mass_per_metre,
            pitch: idler_pitch(s, i),
            ratio_steady: s.limits.max_sag_ratio.si,
            ratio_start: s.limits.max_sag_ratio_start.si,
        };
        out.push(sag_verdict(&sag, &summary.envelope));
        if let Some(radius) = seg.concave_radius {
            out.push(concave_curve_verdict(seg, radius, &summary.envelope));
        }
    }
    out.push(take_up_verdict(model, summary));
    out.extend(motor_verdicts(s, model, trace));
    for v in &mut out {
        v.standard = true;
    }
    out
}

/// The limit lines of the tension envelope: the allowable tension (rated
/// strength over the safety factor) and each strand's sag-limit tension,
/// during the start and after it, N; absent where an input is not given.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TensionLimits {
    pub allowable_start: Option<f64>,
    pub allowable_steady: Option<f64>,
    pub sag: Vec<SagLimit>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SagLimit {
    pub segment: String,
    pub start: f64,
    pub steady: f64,
}

/// The lines the report draws over the tension envelope.
pub fn tension_limits(s: &Scenario) -> TensionLimits {
    let rating = belt_rating(s);
    let allowable = rating
        .rated_strength
        .zip(safety_limits(s, rating.kind))
        .map(|(rated, (steady, start, _))| {
            (
                allowable_tension(rated, start),
                allowable_tension(rated, steady),
            )
        });
    let sag = s
        .belt
        .elements
        .iter()
        .enumerate()
        .filter_map(|(i, e)| {
            let BeltElement::Segment(seg) = e else {
                return None;
            };
            let m = seg.travelling_mass() / seg.length?.si;
            let a = idler_pitch(s, i)?;
            Some(SagLimit {
                segment: seg.name.clone(),
                start: sag_tension(m, a, s.limits.max_sag_ratio_start.si),
                steady: sag_tension(m, a, s.limits.max_sag_ratio.si),
            })
        })
        .collect();
    TensionLimits {
        allowable_start: allowable.map(|a| a.0),
        allowable_steady: allowable.map(|a| a.1),
        sag,
    }
}

/// The motor's torque-speed curve as (speed rad/s, torque N*m) points from
/// standstill to synchronous speed (induction, eq. 25) or to twice rated
/// speed (VFD: limit, then constant power), for the torque-speed figure.
pub fn motor_curve(model: &Model) -> Vec<(f64, f64)> {
    const POINTS: usize = 200;
    let (top, torque): (f64, Box<dyn Fn(f64) -> f64>) = match &model.drive.motor {
        MotorModel::Kloss(k) => (k.synchronous_speed, Box::new(move |w| k.torque(w))),
        MotorModel::Vfd(v) => (
            2.0 * v.rated_speed,
            Box::new(move |w| vfd_available_torque(v.max_torque, v.rated_speed, w)),
        ),
    };
    (0..=POINTS)
        .map(|i| {
            let w = top * i as f64 / POINTS as f64;
            (w, torque(w))
        })
        .collect()
}

fn not_applicable(text: String, series: &str, reason: String) -> Verdict {
    Verdict {
        text,
        passed: true,
        value: f64::NAN,
        time: f64::NAN,
        series: series.to_string(),
        compare: "",
        target: f64::NAN,
        tolerance: 0.0,
        margin: f64::NAN,
        unit: "",
        not_applicable: Some(reason),
        standard: false,
    }
}

/// One window's judgement: deciding value, its time, the limit, the
/// margin, and which window.
struct Judged {
    value: f64,
    time: f64,
    target: f64,
    margin: f64,
    window: &'static str,
    place: String,
}

/// Of the candidates, the one furthest on the wrong side relative to its
/// own limit (the windows have different limits).
fn worst(candidates: Vec<Judged>) -> Option<Judged> {
    candidates
        .into_iter()
        .min_by(|a, b| (a.margin / a.target.abs()).total_cmp(&(b.margin / b.target.abs())))
}

/// The windows a run is judged in, in the order of `windows`.
const WINDOW_NAMES: [&str; 2] = ["during the start", "after the start"];

fn windows(e: &ElementEnvelope) -> [(Option<Extremes>, &'static str); 2] {
    [
        (e.during_start, WINDOW_NAMES[0]),
        (e.after_start, WINDOW_NAMES[1]),
    ]
}

/// The safety factor of one element in one window.
struct ElementFactor {
    /// 0 during the start, 1 after it (`WINDOW_NAMES`).
    window: usize,
    value: f64,
    time: f64,
    place: String,
}

/// The belt safety factor (rated strength over the peak tension) of every
/// element in each window it has outputs in; an element that never pulls
/// has an infinite factor.
fn safety_factors(rated: f64, envelope: &[ElementEnvelope]) -> Vec<ElementFactor> {
    let mut out = Vec::new();
    for e in envelope {
        for (window, (extremes, _)) in windows(e).into_iter().enumerate() {
            let Some(w) = extremes else { continue };
            let value = if w.max.value > 0.0 {
                rated / w.max.value
            } else {
                f64::INFINITY
            };
            out.push(ElementFactor {
                window,
                value,
                time: w.max.time,
                place: place(e),
            });
        }
    }
    out
}

fn place(e: &ElementEnvelope) -> String {
    format!("{} -> {}", e.from, e.to)
}

/// Belt safety factor: the rated strength over the peak tension of any
/// element, at least `min_safety_factor_start` during the start (a
/// momentary load) and `min_safety_factor` after it.
pub fn safety_factor_verdict(
    rating: BeltRating,
    limits: Option<(f64, f64, String)>,
    envelope: &[ElementEnvelope],
) -> Verdict {
    let title = "belt safety factor (rated strength / peak tension)";
    let Some(rated) = rating.rated_strength else {
        return not_applicable(
            format!("{title}: not applicable"),
            "belt.tension",
            "the belt has no rated strength: give its class and width".into(),
        );
    };
    let Some((steady, start, source)) = limits else {
        return not_applicable(
            format!("{title}: not applicable"),
            "belt.tension",
            "no safety factor to judge against: the belt's class has no kind and `limits` gives neither `min_safety_factor` nor `min_safety_factor_start`".into(),
        );
    };
    let limits = [start, steady];
    let candidates = safety_factors(rated, envelope)
        .into_iter()
        .map(|f| Judged {
            value: f.value,
            time: f.time,
            target: limits[f.window],
            margin: f.value - limits[f.window],
            window: WINDOW_NAMES[f.window],
            place: f.place,
        })
        .collect();
    let text = format!(
        "{title} >= {} during the start, >= {} after it ({source}); allowable tension {} and {}",
        show(start, "1"),
        show(steady, "1"),
        show(allowable_tension(rated, start), "N"),
        show(allowable_tension(rated, steady), "N"),
    );
    let Some(w) = worst(candidates) else {
        return no_samples(text, "belt.tension");
    };
    Verdict {
        text: format!("{text}; decided {}", w.window),
        passed: w.margin >= 0.0,
        value: w.value,
        time: w.time,
        series: format!("belt.tension at {}", w.place),
        compare: ">=",
        target: w.target,
        tolerance: 0.0,
        margin: w.margin,
        unit: "1",
        not_applicable: None,
        standard: false,
    }
}

fn no_samples(text: String, series: &str) -> Verdict {
    Verdict {
        text: format!("{text}; the run recorded no output"),
        passed: false,
        value: f64::NAN,
        time: f64::NAN,
        series: series.to_string(),
        compare: "",
        target: f64::NAN,
        tolerance: 0.0,
        margin: f64::NAN,
        unit: "",
        not_applicable: None,
        standard: false,
    }
}

/// What the sag verdict of one strand needs.
pub struct SagInputs<'a> {
    pub segment: &'a str,
    /// m', belt plus load per metre of the strand, kg/m (`None` without a length).
    pub mass_per_metre: Option<f64>,
    /// a, m.
    pub pitch: Option<f64>,
    pub ratio_steady: f64,
    pub ratio_start: f64,
}

/// Sag of one strand: its least tension against the tension that keeps the
/// sag ratio within `max_sag_ratio_start` during the start and
/// `max_sag_ratio` after it (`conv_model::standard::sag_tension`).
pub fn sag_verdict(inputs: &SagInputs, envelope: &[ElementEnvelope]) -> Verdict {
    let series = format!("{}.tension", inputs.segment);
    let title = format!("sag of `{}` between idler sets", inputs.segment);
    let Some(m) = inputs.mass_per_metre else {
        return not_applicable(
            format!("{title}: not applicable"),
            &series,
            "the segment has no length, so no mass per metre".into(),
        );
    };
    let Some(a) = inputs.pitch else {
        return not_applicable(
            format!("{title}: not applicable"),
            &series,
            "the segment has no idler pitch: give its idler sets".into(),
        );
    };
    let t_start = sag_tension(m, a, inputs.ratio_start);
    let t_steady = sag_tension(m, a, inputs.ratio_steady);
    let mut candidates = Vec::new();
    for e in envelope.iter().filter(|e| e.segment == inputs.segment) {
        for ((window, name), limit) in windows(e).into_iter().zip([t_start, t_steady]) {
            let Some(w) = window else { continue };
            candidates.push(Judged {
                value: w.min.value,
                time: w.min.time,
                target: limit,
                margin: w.min.value - limit,
                window: name,
                place: place(e),
            });
        }
    }
    let text = format!(
        "{title}: least tension >= {} (h/a <= {} %) during the start, >= {} (h/a <= {} %) after it, for m' = {} at a = {}",
        show(t_start, "N"),
        conv_units::sig(inputs.ratio_start * 100.0, 4),
        show(t_steady, "N"),
        conv_units::sig(inputs.ratio_steady * 100.0, 4),
        show(m, "kg/m"),
        show(a, "m"),
    );
    let Some(w) = worst(candidates) else {
        return no_samples(text, &series);
    };
    Verdict {
        text: format!("{text}; decided {}", w.window),
        passed: w.margin >= 0.0,
        value: w.value,
        time: w.time,
        series: format!("{series} at {}", w.place),
        compare: ">=",
        target: w.target,
        tolerance: 0.0,
        margin: w.margin,
        unit: "N",
        not_applicable: None,
        standard: false,
    }
}

/// The belt stays on its idlers in the concave vertical curve of segment
/// `seg` (radius `radius`, m): the peak tension of any of the strand's
/// elements over the whole run (one limit: lifting off is as bad during the
/// start as after it) at most `conv_model::standard::lift_off_tension`.
pub fn concave_curve_verdict(seg: &Segment, radius: f64, envelope: &[ElementEnvelope]) -> Verdict {
    let series = format!("{}.tension", seg.name);
    let title = format!(
        "belt on its idlers in the concave curve of `{}` (R = {})",
        seg.name,
        show(radius, "m")
    );
    let Some(length) = seg.length.map(|l| l.si).filter(|l| *l > 0.0) else {
        return not_applicable(
            format!("{title}: not applicable"),
            &series,
            "the segment has no length, so no mass per metre".into(),
        );
    };
    let m = seg.travelling_mass() / length;
    let sin = (seg.lift.si / length).clamp(-1.0, 1.0);
    let cos = (1.0 - sin * sin).sqrt();
    let limit = lift_off_tension(m, radius, cos);
    let text = format!(
        "{title}: peak tension <= R m' g cos delta = {} for m' = {}",
        show(limit, "N"),
        show(m, "kg/m")
    );
    // The peak of every element of the strand in either window.
    let Some((peak, at)) = envelope
        .iter()
        .filter(|e| e.segment == seg.name)
        .flat_map(|e| {
            windows(e)
                .into_iter()
                .filter_map(move |(w, _)| w.map(|w| (w.max, e)))
        })
        .max_by(|a, b| a.0.value.total_cmp(&b.0.value))
    else {
        return no_samples(text, &series);
    };
    let mut v = Verdict::at_most(
        text,
        format!("{series} at {}", place(at)),
        peak.value,
        peak.time,
        limit,
    );
    v.unit = "N";
    v
}

/// The gravity take-up's carriage stays within its travel either way.
fn take_up_verdict(model: &Model, summary: &Summary) -> Verdict {
    let title = "take-up travel within its limit";
    let (travel, lo, hi) = match (&model.take_up, &summary.take_up) {
        (TakeUpModel::Fixed { .. }, _) => {
            return not_applicable(
                format!("{title}: not applicable"),
                "take_up.position",
                "a fixed take-up does not travel".into(),
            )
        }
        (TakeUpModel::Gravity { travel, .. }, Some(t)) => (*travel, t.min_position, t.max_position),
        (TakeUpModel::Gravity { .. }, None) => {
            return no_samples(title.into(), "take_up.position");
        }
    };
    if !travel.is_finite() {
        return not_applicable(
            format!("{title}: not applicable"),
            "take_up.position",
            if model.take_up_winch().is_some() {
                "the winch take-up's `travel` is not given (unlimited)".into()
            } else {
                "the gravity take-up's `travel` is not given (unlimited)".into()
            },
        );
    }
    take_up_judgement(title, travel, lo, hi)
}

/// The larger excursion of the carriage either way against `travel`.
pub fn take_up_judgement(title: &str, travel: f64, lo: Peak, hi: Peak) -> Verdict {
    let (value, time) = largest_excursion(lo, hi);
    Verdict {
        text: format!("{title}: |carriage travel| <= {}", show(travel, "m")),
        passed: value <= travel,
        value,
        time,
        series: "take_up.position".into(),
        compare: "<=",
        target: travel,
        tolerance: 0.0,
        margin: travel - value,
        unit: "m",
        not_applicable: None,
        standard: false,
    }
}

/// The carriage's larger excursion either way from its least and largest
/// positions: (|travel|, time).
fn largest_excursion(lo: Peak, hi: Peak) -> (f64, f64) {
    if hi.value.abs() >= lo.value.abs() {
        (hi.value.abs(), hi.time)
    } else {
        (lo.value.abs(), lo.time)
    }
}

/// Every drive's motor against its curve (the further drives' too: a
/// follower's torque is clamped to its limit, not to its constant-power
/// curve above rated speed), and every drive's rms torque over the start
/// against its own rated torque: a further drive's motor has its own
/// nameplate, and its share of the start can overload it while the
/// programme drive's passes.
fn motor_verdicts(s: &Scenario, model: &Model, trace: &Trace) -> Vec<Verdict> {
    if trace.drives.is_empty() {
        return Vec::new();
    }
    let mut out = Vec::new();
    // The motor is judged against its curve while it has power: from a
    // stop on it has none, and an induction motor running down below its
    // breakdown speed without power is no stall (it failed the verdict at
    // every stop of a Kloss motor). A ramp stop keeps the power on, and
    // the VFDs that follow it stay judged against their curves.
    let powered = match model.programme.stop {
        Some(stop) if stop.ramp.is_none() => trace.time.partition_point(|&t| t <= stop.at),
        _ => trace.time.len(),
    };
    for (k, d) in trace.drives.iter().enumerate().take(model.drive_count()) {
        out.push(motor_curve_verdict(
            d,
            &model.chain(k, None).drive.motor,
            &trace.time[..powered],
        ));
    }
    for k in 0..trace.drives.len().min(model.drive_count()) {
        out.push(thermal_verdict(s, model, trace, k));
    }
    out
}

/// One drive's motor against its torque-speed curve.
/// `time` is the outputs judged (those with power), a prefix of the trace's.
fn motor_curve_verdict(d: &crate::trace::DriveSeries, motor: &MotorModel, time: &[f64]) -> Verdict {
    let n = time.len();
    let name = &d.name;
    match motor {
        MotorModel::Kloss(k) => {
            // On the Kloss curve the torque rises with the slip only up to
            // s_m; beyond it (below the breakdown speed) a load the motor
            // cannot carry slows it further, toward a stall.
            let breakdown_speed = k.synchronous_speed * (1.0 - k.critical_slip);
            least_series_verdict(
                format!(
                    "motor of `{name}` on the stable part of its curve: speed >= the breakdown speed n_1 (1 - s_m) = {} ({})",
                    show(breakdown_speed, "rpm"),
                    // The verdict's value and target are the trace
                    // column's SI rad/s: the limit in both units lets a
                    // reader compare the value line with it.
                    show(breakdown_speed, "rad/s")
                ),
                format!("{name}.motor_speed"),
                &d.motor_speed[..n],
                time,
                breakdown_speed,
            )
        }
        MotorModel::Vfd(v) => {
            // The share of the available torque (limit up to rated speed,
            // constant power above) the motor used, at its largest.
            let used: Vec<f64> = d.motor_torque[..n]
                .iter()
                .zip(&d.motor_speed)
                .map(|(t, w)| t.abs() / vfd_available_torque(v.max_torque, v.rated_speed, *w))
                .collect();
            let (value, time) = largest(&used, time);
            Verdict {
                text: format!(
                    "motor of `{name}` within its curve: |torque| / available torque <= 1 ({} up to {}, constant power above)",
                    show(v.max_torque, "N*m"),
                    show(v.rated_speed, "rpm")
                ),
                passed: value <= 1.0 + 1e-9,
                value,
                time,
                series: format!("{name}.motor_torque"),
                compare: "<=",
                target: 1.0,
                tolerance: 1e-9,
                margin: 1.0 + 1e-9 - value,
                unit: "1",
                not_applicable: None,
                standard: false,
            }
        }
    }
}

fn largest(values: &[f64], time: &[f64]) -> (f64, f64) {
    values
        .iter()
        .zip(time)
        .fold((f64::NEG_INFINITY, f64::NAN), |acc, (v, t)| {
            if *v > acc.0 {
                (*v, *t)
            } else {
                acc
            }
        })
}

fn least_series_verdict(
    text: String,
    series: String,
    values: &[f64],
    time: &[f64],
    limit: f64,
) -> Verdict {
    let negated: Vec<f64> = values.iter().map(|v| -v).collect();
    let (least, at) = largest(&negated, time);
    let value = -least;
    Verdict {
        text,
        passed: value >= limit,
        value,
        time: at,
        series,
        compare: ">=",
        target: limit,
        tolerance: 0.0,
        margin: value - limit,
        // A trace column: its own unit (rad/s, shown in rpm).
        unit: "",
        not_applicable: None,
        standard: false,
    }
}

/// Model drive `k`'s rated motor torque and where it comes from: the
/// nameplate's `rated_power / rated_speed` (IEC 60034-1's rated torque),
/// else the Kloss curve's torque at the rated speed; a VFD motor has none.
/// The scenario's drive is found by the trace's name for model drive `k`
/// (the model orders the programme drive first, the file need not).
fn rated_torque(
    s: &Scenario,
    model: &Model,
    trace: &Trace,
    k: usize,
) -> Option<(f64, &'static str)> {
    let name = &trace.drives.get(k)?.name;
    let drive = s.drives.iter().find(|d| &d.name == name)?;
    match (&drive.motor, &model.chain(k, None).drive.motor) {
        (Motor::Induction(m), MotorModel::Kloss(k)) => Some(match m.rated_power {
            Some(p) => (p.si / k.rated_speed, "rated_power / rated_speed"),
            None => (k.torque(k.rated_speed), "the Kloss curve at rated_speed"),
        }),
        _ => None,
    }
}

/// Model drive `k`'s rms motor torque from 0 to `end_of_start` (to the
/// stop, when a stop during the start cuts it) and the time the window ends
/// at (the run's end, if earlier).
fn start_rms_torque(model: &Model, trace: &Trace, k: usize) -> Option<(f64, f64)> {
    let d = trace.drives.get(k)?;
    let end = model.programme.start_ends();
    let rms = rms_over(&trace.time, &d.motor_torque, end)?;
    let ran_to = trace.time.last().copied().unwrap_or(0.0).min(end);
    Some((rms, ran_to))
}

/// The value a standard verdict judges, for an expectation on it
/// (`safety_factor.start >= 5.4`): (value, time, the series and place that
/// decided), computed by the same functions as the verdicts; `None` when
/// the run recorded nothing that decides it.
pub fn standard_value(
    value: StandardValue,
    s: &Scenario,
    model: &Model,
    trace: &Trace,
    summary: &Summary,
) -> Option<(f64, f64, String)> {
    match value {
        StandardValue::SafetyFactorStart | StandardValue::SafetyFactorSteady => {
            let window = usize::from(value == StandardValue::SafetyFactorSteady);
            let rated = belt_rating(s).rated_strength?;
            let name = if window == 0 { "start" } else { "steady" };
            safety_factors(rated, &summary.envelope)
                .into_iter()
                .filter(|f| f.window == window)
                .min_by(|a, b| a.value.total_cmp(&b.value))
                .map(|f| {
                    (
                        f.value,
                        f.time,
                        format!("safety_factor.{name} at {}", f.place),
                    )
                })
        }
        StandardValue::SagRatio { element } => {
            let BeltElement::Segment(seg) = s.belt.elements.get(element)? else {
                return None;
            };
            let m = seg.travelling_mass() / seg.length?.si;
            let a = idler_pitch(s, element)?;
            let least = summary
                .envelope
                .iter()
                .filter(|e| e.segment == seg.name)
                .min_by(|x, y| x.min.value.total_cmp(&y.min.value))?;
            Some((
                sag_ratio(m, a, least.min.value),
                least.min.time,
                format!("sag.{} at {}", seg.name, place(least)),
            ))
        }
        StandardValue::TakeUpTravel => {
            let t = summary.take_up.as_ref()?;
            let (travel, time) = largest_excursion(t.min_position, t.max_position);
            Some((travel, time, "take_up.travel".into()))
        }
        StandardValue::MotorRmsTorque => {
            let (rms, until) = start_rms_torque(model, trace, 0)?;
            let drive = &trace.drives.first()?.name;
            Some((rms, until, format!("motor.rms_torque at {drive}")))
        }
        // A run without a stop (which the checker refuses), or for the
        // stopping time one whose belt is not at rest by the end, has no such
        // value: the expectation fails with NaN, as the stop's own verdict
        // does, rather than compare a time the belt never stopped in.
        // A stop on a condition that never held has no stop summary: NaN.
        StandardValue::StopAt => {
            let stop = summary.stop.as_ref()?;
            Some((stop.at, stop.at, "stop.at".into()))
        }
        StandardValue::StopTime => {
            let stop = summary.stop.as_ref()?;
            Some((stop.stopping_time?, stop.rest_time?, "stop.time".into()))
        }
        StandardValue::StopDistance => {
            let stop = summary.stop.as_ref()?;
            let time = stop.rest_time.unwrap_or(summary.end_time);
            Some((stop.stopping_distance, time, "stop.distance".into()))
        }
        StandardValue::StopReverseDistance => {
            let stop = summary.stop.as_ref()?;
            Some((
                stop.reverse_distance,
                summary.end_time,
                "stop.reverse_distance".into(),
            ))
        }
        StandardValue::StopBrakeHeat => {
            let stop = summary.stop.as_ref()?;
            Some((stop.brake_heat?, summary.end_time, "stop.brake_heat".into()))
        }
        StandardValue::StopRampError => {
            let ramp = summary.stop.as_ref()?.ramp.as_ref()?;
            Some((
                ramp.largest_error.value,
                ramp.largest_error.time,
                "stop.ramp_error".into(),
            ))
        }
    }
}

/// Thermal load of model drive `k`'s motor: the rms torque over the start
/// (`conv_model::standard::rms_over`) at most its rated torque.
fn thermal_verdict(s: &Scenario, model: &Model, trace: &Trace, k: usize) -> Verdict {
    let Some(d) = trace.drives.get(k) else {
        return no_samples("motor thermal load".into(), "motor_torque");
    };
    let series = format!("{}.motor_torque", d.name);
    let title = format!(
        "motor of `{}`: rms torque over the start <= rated torque",
        d.name
    );
    let Some((rated, source)) = rated_torque(s, model, trace, k) else {
        return not_applicable(
            format!("{title}: not applicable"),
            &series,
            "a VFD motor has no rated torque in the scenario (its `max_torque` is the drive's limit, not a thermal rating)".into(),
        );
    };
    let Some((rms, ran_to)) = start_rms_torque(model, trace, k) else {
        return no_samples(title, &series);
    };
    Verdict {
        text: format!(
            "{title} ({} from {source}), over 0 to {}",
            show(rated, "N*m"),
            show(ran_to, "s")
        ),
        passed: rms <= rated,
        value: rms,
        time: ran_to,
        series,
        compare: "<=",
        target: rated,
        tolerance: 0.0,
        margin: rated - rms,
        unit: "N*m",
        not_applicable: None,
        standard: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use conv_sema::scenario::Val;

    fn element(segment: &str, start: (f64, f64), after: (f64, f64)) -> ElementEnvelope {
        let ex = |(min, max): (f64, f64), t: f64| Extremes {
            max: Peak {
                value: max,
                time: t,
            },
            min: Peak {
                value: min,
                time: t,
            },
        };
        ElementEnvelope {
            element: 0,
            from: "a".into(),
            to: "b".into(),
            max: Peak::default(),
            min: Peak::default(),
            final_value: 0.0,
            position: None,
            length: None,
            segment: segment.into(),
            during_start: Some(ex(start, 1.0)),
            after_start: Some(ex(after, 9.0)),
        }
    }

    #[test]
    fn safety_factor_takes_the_window_furthest_below_its_limit() {
        // Rated 1000 kN. During the start the peak is 200 kN: factor 5
        // against 4.8 (4 % above). After it 140 kN: 7.143 against 6.7
        // (6.6 % above). The start decides, value 5, margin 0.2.
        let rating = BeltRating {
            rated_strength: Some(1.0e6),
            kind: Some(BeltClassKind::SteelCord),
        };
        let env = [element("carry", (1e4, 2.0e5), (1e4, 1.4e5))];
        let v = safety_factor_verdict(rating, Some((6.7, 4.8, "test".into())), &env);
        assert!(v.passed && v.not_applicable.is_none());
        assert!((v.value - 5.0).abs() < 1e-12, "{}", v.value);
        assert!((v.margin - 0.2).abs() < 1e-12);
        assert_eq!(v.time, 1.0);
        // A steady peak of 160 kN (6.25 < 6.7) fails after the start.
        let env = [element("carry", (1e4, 2.0e5), (1e4, 1.6e5))];
        let v = safety_factor_verdict(rating, Some((6.7, 4.8, "test".into())), &env);
        assert!(!v.passed);
        assert!((v.value - 6.25).abs() < 1e-12);
        assert_eq!(v.time, 9.0);
    }

    #[test]
    fn safety_factor_without_rating_is_not_applicable_not_a_pass() {
        let rating = BeltRating {
            rated_strength: None,
            kind: None,
        };
        let v = safety_factor_verdict(rating, None, &[element("carry", (0.0, 1.0), (0.0, 1.0))]);
        assert!(v.not_applicable.is_some());
        assert!(v.text.contains("not applicable"));
    }

    #[test]
    fn sag_against_the_parabola_tension() {
        // m' = 60 kg/m, a = 1.5 m: T_sag = 60 g 1.5 / (8 h/a) = 11,032 N at
        // 1 %, 5,516 N at 2 %. Least tension 6 kN during the start passes
        // (margin 484 N), 10 kN after it fails (1,032 N short).
        let inputs = SagInputs {
            segment: "carry",
            mass_per_metre: Some(60.0),
            pitch: Some(1.5),
            ratio_steady: 0.01,
            ratio_start: 0.02,
        };
        let g = 9.80665;
        let steady = 60.0 * g * 1.5 / 0.08;
        let env = [
            element("carry", (6.0e3, 5e4), (1.0e4, 5e4)),
            element("return", (1.0, 5e4), (1.0, 5e4)),
        ];
        let v = sag_verdict(&inputs, &env);
        assert!(!v.passed);
        assert_eq!(v.value, 1.0e4);
        assert!((v.target - steady).abs() < 1e-9);
        assert!((v.margin - (1.0e4 - steady)).abs() < 1e-9);
        // The return strand's elements are not the carry's.
        let env = [element("carry", (6.0e3, 5e4), (1.2e4, 5e4))];
        let v = sag_verdict(&inputs, &env);
        assert!(v.passed, "{v:?}");
        assert!((v.margin - (6.0e3 - steady / 2.0)).abs() < 1e-9);
        let no_pitch = SagInputs {
            pitch: None,
            ..inputs
        };
        assert!(sag_verdict(&no_pitch, &env).not_applicable.is_some());
    }

    #[test]
    fn concave_curve_against_the_radial_balance() {
        // 60 kg/m on the level through R = 500 m: T_lift = 500 x 60 x g =
        // 294,199.5 N. A peak of 250 kN passes (44,199.5 N inside), one of
        // 300 kN fails; on a 30 % grade (sin 0.3) the weight normal to the
        // route is cos = sqrt(0.91) of it.
        let g = 9.80665;
        let seg = |lift: f64| Segment {
            name: "carry".into(),
            span: conv_syntax::Span::default(),
            mass: Val::new(6000.0, conv_syntax::Span::default()),
            load: Val::new(0.0, conv_syntax::Span::default()),
            load_per_metre: Some(0.0),
            idler_mass: Val::new(0.0, conv_syntax::Span::default()),
            units: 4,
            units_span: conv_syntax::Span::default(),
            length: Some(Val::new(100.0, conv_syntax::Span::default())),
            lift: Val::new(lift, conv_syntax::Span::default()),
            resistance: None,
            idlers: None,
            special_resistance: Val::new(0.0, conv_syntax::Span::default()),
            concave_radius: Some(500.0),
        };
        let env = [element("carry", (1e4, 2.0e5), (1e4, 2.5e5))];
        let v = concave_curve_verdict(&seg(0.0), 500.0, &env);
        assert!(v.passed, "{v:?}");
        assert!((v.target - 500.0 * 60.0 * g).abs() < 1e-6, "{}", v.target);
        assert!((v.margin - (500.0 * 60.0 * g - 2.5e5)).abs() < 1e-6);
        assert_eq!((v.value, v.time, v.unit), (2.5e5, 9.0, "N"));
        let env = [element("carry", (1e4, 3.0e5), (1e4, 2.5e5))];
        assert!(!concave_curve_verdict(&seg(0.0), 500.0, &env).passed);
        let steep = concave_curve_verdict(&seg(30.0), 500.0, &env);
        assert!((steep.target - 500.0 * 60.0 * g * 0.91f64.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn take_up_travel_either_way() {
        let p = |value: f64, time: f64| Peak { value, time };
        let v = take_up_judgement("t", 1.5, p(-0.2, 1.0), p(1.2, 2.0));
        assert!(v.passed);
        assert_eq!((v.value, v.time), (1.2, 2.0));
        let v = take_up_judgement("t", 1.5, p(-1.6, 3.0), p(1.2, 2.0));
        assert!(!v.passed);
        assert!((v.margin + 0.1).abs() < 1e-12);
    }
}

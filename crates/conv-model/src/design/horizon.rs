//! `conv::design::horizon` (warning): the simulation should run at least to
//! the end of the start programme, or it stops before the start is over and
//! the report judges a belt that is still accelerating; and, with a `stop
//! ramp`, at least to the ramp's end, where its speed reference reaches
//! zero.

use super::{gear_plan, secs};
use conv_sema::scenario::{Scenario, Start};
use conv_sema::timeline::Timeline;
use conv_syntax::{Diagnostic, Span};

pub const CODE: &str = "conv::design::horizon";

/// When the start programme ends, s - the timeline's `end_of_start`, the
/// very number `until = end_of_start` resolves to - and the input that ends
/// it (the last hold, or the curve's time). `None` when the programme cannot
/// be planned (`conv::design::programme` reports why), and when a stop cuts
/// the start short.
pub fn programme_end(s: &Scenario) -> Option<(f64, Span)> {
    let timeline = Timeline::of(s).ok()?;
    // A stop during the start cuts it: the run need reach only the stop,
    // which `timeline::stop_beyond_run` demands, and warning that the whole
    // start is not simulated would ask for phases that never happen.
    if timeline.interrupted_at.is_some() {
        return None;
    }
    let end = timeline.end_of_start;
    let span = match &s.start {
        Start::Segmented(seg) => seg.gears.last()?.hold.span,
        Start::Curve(c) => c.time.span,
    };
    Some((end, span))
}

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let mut out = ramp_stop_check(s);
    out.extend(start_check(s));
    out
}

/// A `stop ramp` whose speed reference reaches zero only after the run
/// ends: the run judges a belt still being ramped down (its rest verdict
/// fails), so say so before it runs.
fn ramp_stop_check(s: &Scenario) -> Vec<Diagnostic> {
    let (Some(stop), Ok(timeline)) = (s.stop.as_ref(), Timeline::of(s)) else {
        return Vec::new();
    };
    let (Some(ramp), Some(written)) = (timeline.stop.and_then(|t| t.ramp), stop.ramp.as_ref())
    else {
        return Vec::new();
    };
    let until = s.simulate.until;
    let end = ramp.end();
    if until.si >= end - 1e-9 * end.abs().max(1.0) {
        return Vec::new();
    }
    vec![Diagnostic::warning(
        CODE,
        format!(
            "the simulation stops at {}, {} before the ramp stop's speed reference reaches zero at {}",
            secs(until.si),
            secs(end - until.si),
            secs(end)
        ),
    )
    .with_primary(until.span, format!("until = {}", secs(until.si)))
    .with_secondary(
        written.time.span,
        format!("the ramp lasts {} from the stop at {}", secs(ramp.time), secs(ramp.start)),
    )
    .with_help(format!(
        "run until well beyond {} (the ramp's end plus the time the belt takes to settle at rest), so that the stop's verdicts judge a belt at rest",
        secs(end)
    ))
    .with_note(format!(
        "inputs: simulate.until = {}, stop at {}, ramp time {}: the reference reaches zero at {}",
        secs(until.si),
        secs(ramp.start),
        secs(ramp.time),
        secs(end)
    ))]
}

fn start_check(s: &Scenario) -> Vec<Diagnostic> {
    let Some((end, end_span)) = programme_end(s) else {
        return Vec::new();
    };
    let until = s.simulate.until;
    // `until = end_of_start` is the timeline's own number; the relative
    // tolerance keeps an `until` written out as the sum of the durations
    // (added in another order) from warning on round-off.
    if until.si >= end - 1e-9 * end.abs().max(1.0) {
        return Vec::new();
    }
    let short = end - until.si;
    let what = match &s.start {
        Start::Segmented(_) => "end of the last hold",
        Start::Curve(_) => "end of the start curve",
    };
    let mut note = format!(
        "inputs: simulate.until = {}, programme end = {} ({what})",
        secs(until.si),
        secs(end)
    );
    if let (Start::Segmented(_), Some((_, g))) = (&s.start, super::segmented_gearbox(s)) {
        let plan = gear_plan(s);
        let ramps: f64 = plan.iter().map(|p| p.ramp.si.max(0.0)).sum();
        let holds: f64 = plan.iter().map(|p| p.hold.si.max(0.0)).sum();
        let shifts = plan.len().saturating_sub(1);
        note.push_str(&format!(
            " = ramps {} + holds {} + {shifts} shifts of {}",
            secs(ramps),
            secs(holds),
            secs(g.shift.total())
        ));
    }
    vec![Diagnostic::warning(
        CODE,
        format!(
            "the simulation stops at {}, {} before the start programme ends at {}",
            secs(until.si),
            secs(short),
            secs(end)
        ),
    )
    .with_primary(until.span, format!("until = {}", secs(until.si)))
    .with_secondary(
        end_span,
        format!("the programme ends here, at {}", secs(end)),
    )
    .with_help(format!(
        "run until at least {} (`until = end_of_start`), so that the whole start is simulated",
        secs(end)
    ))
    .with_note(note)]
}

//! Bounds on what a checked scenario may ask of the machine, enforced before
//! any design check builds a model or the simulator allocates a trace: the
//! number of lumped belt units, and the size of the recorded output. Both
//! are errors on the text that sets them, so `convc check` never says ok to
//! a run that would exhaust memory. docs/reliability.md lists the limits.

use crate::codes;
use crate::scenario::{BeltElement, Scenario, TakeUp};
use conv_syntax::{Diagnostic, Span};
use conv_units::sig;

/// The most lumped units one segment may be cut into (the schema's range of
/// `units`; see `schema.rs`).
pub const MAX_UNITS_PER_SEGMENT: usize = 10_000;

/// The most lumped units of the whole belt. The simulator's cost grows
/// linearly in units; 100,000 is the largest size its benchmark runs
/// (`conv-cvode/benches/reference.rs`; under 1 GB resident,
/// docs/performance.md).
pub const MAX_UNITS_TOTAL: usize = 100_000;

/// The most recorded values (samples x series) a run may produce without
/// `--allow-large-output`: 20 million values are 160 MB in memory and about
/// 400 MB of trace.csv.
pub const MAX_OUTPUT_VALUES: f64 = 2.0e7;

/// The most integrator steps a run may be made to take, and the most the
/// simulator lets CVODE take between two outputs (conv-sim's
/// `Options::max_steps`). `max_step` caps every step, so a run needs at
/// least `until / max_step` of them: with `max_step = 1 ns`, `check` once
/// said ok to a run that `simulate` then failed ("too much work") or that
/// would have taken days. The paper's start needs about 2,000 forced steps
/// at the default 50 ms; 200,000 allow `max_step = 0.5 ms` over 100 s.
pub const MAX_SOLVER_STEPS: usize = 200_000;

/// The least number of steps `max_step` forces on the run, `until / max_step`.
pub fn forced_steps(scenario: &Scenario) -> f64 {
    let max_step = scenario.simulate.max_step.si;
    let until = scenario.simulate.until.si;
    if max_step > 0.0 && until.is_finite() {
        (until / max_step).ceil()
    } else {
        f64::INFINITY
    }
}

/// The series recorded at every output sample. This mirrors the recorder
/// (conv-sim's `Trace`: time, phase, gear, commanded acceleration and speed;
/// five per probe; fifteen per drive; the take-up carriage's position and
/// stop force, counted whenever the take-up is a gravity or winch one, so
/// the count may be two above what is recorded, never below); a test in
/// crates/convc/tests/limits.rs compares it with a real trace.
pub fn recorded_series(scenario: &Scenario) -> usize {
    const ALWAYS: usize = 5;
    const PER_PROBE: usize = 5;
    const PER_DRIVE: usize = 15;
    const PER_TAKE_UP: usize = 2;
    let take_up = PER_TAKE_UP
        * usize::from(matches!(
            scenario.take_up,
            TakeUp::Gravity { .. } | TakeUp::Winch { .. }
        ));
    ALWAYS + PER_PROBE * scenario.probes.len() + PER_DRIVE * scenario.drives.len() + take_up
}

/// The number of output samples: one every `output_every` from 0 to `until`.
pub fn output_samples(scenario: &Scenario) -> f64 {
    let every = scenario.simulate.output_every.si;
    let until = scenario.simulate.until.si;
    if every > 0.0 && until.is_finite() {
        (until / every).floor() + 1.0
    } else {
        f64::INFINITY
    }
}

/// The resource limits of a checked scenario, as diagnostics.
pub fn check(scenario: &Scenario, allow_large_output: bool) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let segments: Vec<(usize, Span)> = scenario
        .belt
        .elements
        .iter()
        .filter_map(|e| match e {
            BeltElement::Segment(s) => Some((s.units, s.units_span)),
            BeltElement::Pulley(_) => None,
        })
        .collect();
    let total: usize = segments.iter().map(|(n, _)| *n).sum();
    if total > MAX_UNITS_TOTAL {
        let mut d = Diagnostic::error(
            codes::LIMIT_UNITS,
            format!("the belt has {total} units in all; the limit is {MAX_UNITS_TOTAL}"),
        )
        .with_help("cut the segments into fewer, longer units: the model's size and the solver's cost grow with the unit count");
        let mut largest = segments.clone();
        largest.sort_by_key(|(n, _)| std::cmp::Reverse(*n));
        for (i, (n, span)) in largest.iter().take(3).enumerate() {
            d = if i == 0 {
                d.with_primary(*span, format!("{n} units"))
            } else {
                d.with_secondary(*span, format!("{n} units"))
            };
        }
        out.push(d);
    }
    let samples = output_samples(scenario);
    let series = recorded_series(scenario);
    let values = samples * series as f64;
    if !allow_large_output && values > MAX_OUTPUT_VALUES {
        let sim = &scenario.simulate;
        let mut d = Diagnostic::error(
            codes::LIMIT_OUTPUT_SIZE,
            format!(
                "the run would record {} values ({} samples of {series} series); the limit is {}",
                sig(values, 3),
                sig(samples, 3),
                sig(MAX_OUTPUT_VALUES, 3)
            ),
        )
        .with_help("raise `output_every`, shorten `until` or record fewer probes; `--allow-large-output` lifts the limit");
        // Point at what the user wrote: the sampling interval if given, else the horizon.
        d = match (sim.output_every.defaulted, sim.until.defaulted) {
            (false, true) => d.with_primary(sim.output_every.span, "one sample this often"),
            (false, false) => d
                .with_primary(sim.output_every.span, "one sample this often")
                .with_secondary(sim.until.span, "until this time"),
            (true, false) => d.with_primary(sim.until.span, "until this time"),
            (true, true) => d.with_primary(sim.span, "this simulation"),
        };
        out.push(d);
    }
    let steps = forced_steps(scenario);
    if steps > MAX_SOLVER_STEPS as f64 {
        let sim = &scenario.simulate;
        let mut d = Diagnostic::error(
            codes::LIMIT_STEPS,
            format!(
                "`max_step` forces at least {} integrator steps (until / max_step); the limit is {}",
                sig(steps, 3),
                sig(MAX_SOLVER_STEPS as f64, 3)
            ),
        )
        .with_help(format!(
            "raise `max_step` to at least {} ms (the default is 50 ms) or shorten `until`",
            sig(1e3 * sim.until.si / MAX_SOLVER_STEPS as f64, 3)
        ));
        d = if sim.max_step.defaulted {
            d.with_primary(sim.until.span, "until this time")
        } else {
            d.with_primary(sim.max_step.span, "no step longer than this")
                .with_secondary(sim.until.span, "until this time")
        };
        out.push(d);
    }
    out
}

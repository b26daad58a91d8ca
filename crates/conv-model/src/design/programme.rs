//! `conv::design::programme`: the start programme must be one the model can
//! run. Ramps last a positive time (a zero ramp is an infinite acceleration),
//! holds and shift phases are not negative (time does not run backwards),
//! the trapezoid has N >= 4 (the paper's curve; below 4 the flanks take more
//! than half the start), and the gear steps are numbered 1, 2, 3, ... in order
//! and no more than the gearbox has: the AMT upshifts one gear at a time.

use super::{head_drive, secs};
use conv_sema::scenario::{CurveKind, Scenario, Start, Val};
use conv_syntax::Diagnostic;
use conv_units::sig;

pub const CODE: &str = "conv::design::programme";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    match &s.start {
        Start::Segmented(seg) => {
            let gearbox = head_drive(s).and_then(|(_, d)| d.gearbox.as_ref());
            let Some(g) = gearbox else {
                let mut d = Diagnostic::error(
                    CODE,
                    "a segmented start needs a gearbox on the head drive",
                )
                .with_primary(seg.span, "segmented start, one ramp per gear")
                .with_help(
                    "add a `gearbox` to the head drive, or start with a classical curve instead",
                );
                if let Some((_, drive)) = head_drive(s) {
                    d = d.with_secondary(drive.span, "this drive has no gearbox");
                }
                out.push(d.with_note("inputs: start = segmented, head drive gearbox = none"));
                return out;
            };
            if seg.gears.is_empty() {
                out.push(
                    Diagnostic::error(CODE, "the segmented start has no gear steps")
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
                    CODE,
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
                        CODE,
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
                if !super::positive(gs.ramp.si) {
                    out.push(non_positive(
                        &gs.ramp,
                        format!("gear {} ramp", gs.gear),
                        "a ramp must last a positive time: its plateau acceleration is the speed step over 0.75 times the ramp",
                    ));
                }
                if !super::non_negative(gs.hold.si) {
                    out.push(negative(&gs.hold, format!("gear {} hold", gs.gear)));
                }
            }
            let sh = &g.shift;
            for (name, v) in [
                ("release", &sh.release),
                ("open", &sh.open),
                ("neutral", &sh.neutral),
                ("select", &sh.select),
                ("engage_gear", &sh.engage_gear),
                ("close_gap", &sh.close_gap),
                ("touch", &sh.touch),
            ] {
                if !super::non_negative(v.si) {
                    out.push(negative(v, format!("shift phase `{name}`")));
                }
            }
        }
        Start::Curve(c) => {
            if let CurveKind::Trapezoid { n } = c.kind {
                if n < 4 {
                    out.push(
                        Diagnostic::error(
                            CODE,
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
            if !super::positive(c.time.si) {
                out.push(non_positive(
                    &c.time,
                    "start time".to_string(),
                    "the curve's peak acceleration grows as 1/T",
                ));
            }
            if !super::positive(c.target_speed.si) {
                out.push(
                    Diagnostic::error(
                        CODE,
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

fn non_positive(v: &Val, what: String, why: &str) -> Diagnostic {
    Diagnostic::error(
        CODE,
        format!("{what} is {}; it must be positive", secs(v.si)),
    )
    .with_primary(v.span, format!("{what} = {}", secs(v.si)))
    .with_help(format!("give the {what} a positive duration ({why})"))
    .with_note(format!("inputs: {what} = {}", secs(v.si)))
}

fn negative(v: &Val, what: String) -> Diagnostic {
    Diagnostic::error(
        CODE,
        format!("{what} is {}; it must not be negative", secs(v.si)),
    )
    .with_primary(v.span, format!("{what} = {}", secs(v.si)))
    .with_help(format!("give the {what} a duration of zero or more"))
    .with_note(format!("inputs: {what} = {}", secs(v.si)))
}

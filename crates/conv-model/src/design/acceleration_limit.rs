//! `conv::design::acceleration_limit`: the designed belt acceleration must
//! stay within `limits.max_acceleration`.
//!
//! Segmented start (eq. 5): gear k's designed belt speed is
//! v_k = n_rated / (i_g,k i_r) r_d (v_0 = 0), and its N = 4 trapezoid gains
//! 0.75 a_max T_k, so the plateau acceleration is
//! a_max = (v_k - v_(k-1)) / (0.75 T_k). Where `a_max` is written, the TCU
//! follows that value instead, so it is the one checked (a written value that
//! disagrees with the speed step is `conv::design::a_max_mismatch`).
//! Curve start: the classical curve's peak acceleration (`peak_accel`).
//! A `stop ramp`: its curve's peak deceleration from the speed at the stop.

use super::{accel, gear_plan, gear_step_inputs, rated_speed, rpm, secs, speed};
use crate::curves::peak_accel_at;
use conv_sema::scenario::{Scenario, Start};
use conv_syntax::Diagnostic;
use conv_units::sig;

pub const CODE: &str = "conv::design::acceleration_limit";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let mut out = start_check(s);
    out.extend(ramp_stop_check(s));
    out
}

/// A `stop ramp`'s peak deceleration: its curve read backwards from the
/// speed the programme commands at the stop, `peak_accel` of that curve to
/// that speed over the ramp's time, judged against the same limit as the
/// start (the load on the belt does not care which way it is pushed).
fn ramp_stop_check(s: &Scenario) -> Vec<Diagnostic> {
    let limit = s.limits.max_acceleration;
    let Some(written) = s.stop.as_ref().and_then(|st| st.ramp.as_ref()) else {
        return Vec::new();
    };
    let Ok(programme) = crate::programme::Programme::from_scenario(s) else {
        return Vec::new();
    };
    let Some(ramp) = programme.stop.and_then(|st| st.ramp) else {
        return Vec::new();
    };
    if !super::positive(ramp.time) {
        return Vec::new();
    }
    // The command just before the ramp begins.
    let from = programme.speed(ramp.start - 1e-9 * ramp.start.abs().max(1.0));
    let peak = peak_accel_at(ramp.curve, from, ramp.time);
    if peak.value <= limit.si {
        return Vec::new();
    }
    let min_time = ramp.time * peak.value / limit.si;
    vec![Diagnostic::error(
        CODE,
        format!(
            "the {} ramp stop decelerates the belt at up to {}, above the {} limit",
            ramp.curve.name(),
            accel(peak.value),
            accel(limit.si)
        ),
    )
    .with_primary(
        written.time.span,
        format!("{} to stop from {}", secs(ramp.time), speed(from)),
    )
    .with_secondary(written.curve_span, format!("{} curve", ramp.curve.name()))
    .with_secondary(limit.span, format!("limit {}", accel(limit.si)))
    .with_help(format!(
        "lengthen the ramp to at least {}, use a curve with a lower peak than the {}'s, or raise `limits.max_acceleration`",
        secs(min_time),
        ramp.curve.name()
    ))
    .with_note(format!(
        "inputs: {} ramp from {} at the stop ({}), time {}, peak deceleration {} at {} into the ramp, limit {}",
        ramp.curve.name(),
        speed(from),
        secs(ramp.start),
        secs(ramp.time),
        accel(peak.value),
        secs(peak.at),
        accel(limit.si)
    ))]
}

fn start_check(s: &Scenario) -> Vec<Diagnostic> {
    let limit = s.limits.max_acceleration;
    let mut out = Vec::new();
    match &s.start {
        Start::Segmented(_) => {
            let Some((_, d)) = s.programme_drive() else {
                return out;
            };
            for p in gear_plan(s) {
                if !(p.ramp.si > 0.0 && p.a_max.is_finite()) || p.a_max <= limit.si {
                    continue;
                }
                let step = p.step_speed();
                let source = if p.written_a_max.is_some() {
                    "as written"
                } else {
                    "from the speed step"
                };
                // The shortest ramp that keeps the plateau at the limit:
                // T_k = step / (0.75 a_limit).
                let min_ramp = step / (0.75 * limit.si);
                let mut diag = Diagnostic::error(
                    CODE,
                    format!(
                        "gear {} accelerates the belt at {}, above the {} limit",
                        p.gear,
                        accel(p.a_max),
                        accel(limit.si)
                    ),
                )
                .with_primary(
                    p.ramp.span,
                    format!("{} ramp for a {} speed step", secs(p.ramp.si), speed(step)),
                )
                .with_secondary(
                    p.ratio.span,
                    format!("gear {} ratio {}", p.gear, sig(p.ratio.si, 4)),
                )
                .with_secondary(
                    d.reducer.ratio.span,
                    format!("reducer ratio {}", sig(d.reducer.ratio.si, 4)),
                )
                .with_secondary(
                    d.pulley.radius.span,
                    format!("pulley radius {} m", sig(d.pulley.radius.si, 3)),
                )
                .with_secondary(
                    rated_speed(d).span,
                    format!("rated speed {}", rpm(rated_speed(d).si)),
                )
                .with_secondary(limit.span, format!("limit {}", accel(limit.si)));
                if let Some(a) = p.written_a_max {
                    diag = diag.with_secondary(a.span, format!("a_max = {}", accel(a.si)));
                }
                let help = if p.written_a_max.is_some() {
                    format!(
                        "lower `a_max` to at most {} and lengthen the ramp to at least {} so that the gear still reaches {}, or raise `limits.max_acceleration`",
                        accel(limit.si),
                        secs(min_ramp),
                        speed(p.v_end)
                    )
                } else {
                    format!(
                        "lengthen gear {}'s ramp to at least {} (a_max = step / (0.75 T_k)), or raise `limits.max_acceleration`",
                        p.gear,
                        secs(min_ramp)
                    )
                };
                out.push(diag.with_help(help).with_note(format!(
                    "inputs: {}, a_max = {} ({source}), limit {}",
                    gear_step_inputs(d, &p),
                    accel(p.a_max),
                    accel(limit.si)
                )));
            }
        }
        Start::Curve(c) => {
            if !super::positive(c.time.si) {
                return out;
            }
            let peak = peak_accel_at(c.kind, c.target_speed.si, c.time.si);
            if peak.value <= limit.si {
                return out;
            }
            // The peak scales as 1/T, so the shortest start time at the limit
            // is T * peak / limit.
            let min_time = c.time.si * peak.value / limit.si;
            out.push(
                Diagnostic::error(
                    CODE,
                    format!(
                        "the {} start curve peaks at {}, above the {} limit",
                        c.kind.name(),
                        accel(peak.value),
                        accel(limit.si)
                    ),
                )
                .with_primary(
                    c.time.span,
                    format!("{} to reach {}", secs(c.time.si), speed(c.target_speed.si)),
                )
                .with_secondary(c.target_speed.span, format!("target speed {}", speed(c.target_speed.si)))
                .with_secondary(c.kind_span, format!("{} curve", c.kind.name()))
                .with_secondary(limit.span, format!("limit {}", accel(limit.si)))
                .with_help(format!(
                    "lengthen the start to at least {}, or use a curve with a lower peak (trapezoid, then parabolic)",
                    secs(min_time)
                ))
                .with_note(format!(
                    "inputs: {} curve, target speed {}, time {}, peak acceleration {} at t = {}, limit {}",
                    c.kind.name(),
                    speed(c.target_speed.si),
                    secs(c.time.si),
                    accel(peak.value),
                    secs(peak.at),
                    accel(limit.si)
                )),
            );
        }
    }
    out
}

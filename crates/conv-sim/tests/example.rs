//! The paper's example as the checker lowers it from
//! `examples/li2022/amt-8-gear.conv`.

mod common;

use std::path::Path;

fn load(name: &str) -> conv_sema::scenario::Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/li2022")
        .join(name);
    let checked = conv_sema::check_file(&path).expect("example readable");
    checked
        .scenario
        .unwrap_or_else(|| panic!("example does not lower: {:#?}", checked.diagnostics))
}

#[test]
fn amt_8_gear_example_reaches_the_paper_end_state() {
    let s = load("amt-8-gear.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let last = r.trace.len() - 1;
    let d = &r.trace.drives[0];
    let front = r.trace.probes[0].speed[last];
    assert!((front - 4.32).abs() < 0.01 * 4.32, "final speed {front}");
    let rpm = d.output_speed[last] / common::RPM;
    assert!((rpm - 827.06).abs() < 0.005 * 827.06, "output {rpm} rpm");
    for v in &r.verdicts {
        println!(
            "{} -> {} ({}, value {})",
            v.text, v.passed, v.series, v.value
        );
    }
}

/// Every gear's peaks (belt acceleration and jerk at the probes, the
/// output shaft's jerk) at the example's tolerances agree with a run at a
/// hundred times tighter tolerances within 2 %: the peaks are converged
/// quantities, not artefacts of where an output happens to fall. The
/// output shaft's jerk peaks right after each clutch lock-up, in a
/// transient that decays within about a millisecond; sampled on the 10 ms
/// output grid only, gear 5's read 792 rad/s^3 at the example's tolerances
/// against 57.9 at rtol = atol/m = 1e-9, and gear 1's 239 against a true
/// 21,900 just after its lock-up. The peaks now see the state on both sides
/// of every event (`Recorder::record_event_instant`); docs/validation.md,
/// "Peaks at events".
#[test]
fn gear_peaks_agree_with_a_run_at_tighter_tolerances() {
    let s = load("amt-8-gear.conv");
    let mut tight = s.clone();
    tight.simulate.rtol.si = s.simulate.rtol.si / 100.0;
    tight.simulate.atol.si = s.simulate.atol.si / 100.0;
    let run = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let reference = conv_sim::simulate(&tight, &mut |_| {}).expect("runs");
    assert_eq!(run.summary.gears.len(), 8);
    for (k, (g, r)) in run
        .summary
        .gears
        .iter()
        .zip(&reference.summary.gears)
        .enumerate()
    {
        for (what, value, converged) in [
            (
                "belt acceleration",
                g.peak_acceleration.value,
                r.peak_acceleration.value,
            ),
            ("belt jerk", g.peak_jerk.value, r.peak_jerk.value),
            (
                "output-shaft jerk",
                g.peak_output_jerk.value,
                r.peak_output_jerk.value,
            ),
        ] {
            let deviation = (value - converged).abs() / converged.abs();
            assert!(
                deviation < 0.02,
                "gear {}: peak {what} {value} against {converged} at tighter tolerances ({:.1} %)",
                k + 1,
                100.0 * deviation
            );
        }
    }
}

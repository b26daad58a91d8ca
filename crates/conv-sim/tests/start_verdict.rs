//! The built-in verdict "the start completes" judges the belt where the
//! programme, as the TCU runs it, has reached its goal: at end_of_start, or,
//! when the last gear has no hold, once the TCU has closed the last slip in
//! the run (the clutch locks, within a quarter of the last ramp;
//! docs/model.md, section 4).

mod common;

use conv_model::programme::Programme;

#[test]
fn a_last_gear_without_a_hold_is_judged_after_the_tcu_has_closed_its_slip() {
    // Seed 7064: gear 4's ramp is 20 s with no hold, so the TCU closes the
    // remaining slip in the run by end_of_start + 20 s / 4 = end_of_start +
    // 5 s. Before, the verdict judged the belt at end_of_start, while the
    // clutch still slipped, and failed the run at 97.6 % of the target.
    let s = common::load_scenario("tests/scenarios/seed-7064-last-gear-without-hold.conv");
    let programme = Programme::from_scenario(&s).expect("programme");
    let last = *programme.steps.last().expect("gears");
    assert_eq!(last.hold_end, last.ramp_start + last.ramp, "no last hold");
    let closing_end = programme.end_of_start + last.ramp / 4.0;
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("the run completes");
    let verdict = r
        .verdicts
        .iter()
        .find(|v| v.text.starts_with("the start completes"))
        .expect("the built-in start verdict");
    assert!(
        verdict.time > programme.end_of_start + 1.0 && verdict.time <= closing_end + 1e-9,
        "judged at {} s: after end_of_start {} s, when the clutch has locked, by {closing_end} s",
        verdict.time,
        programme.end_of_start
    );
    assert!(verdict.text.contains("no hold"), "{}", verdict.text);
    assert!(verdict.passed, "{verdict:?}");
    // At that time the clutch has locked: the TCU's closing is over.
    let t = &r.trace;
    let i = t
        .time
        .iter()
        .position(|&x| x >= verdict.time - 1e-9)
        .expect("an output at the verdict's time");
    assert_eq!(t.drives[0].clutch_slip[i], 0.0, "locked at {} s", t.time[i]);
}

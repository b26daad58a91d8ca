//! The TCU closes the clutch slip in every hold (docs/model.md, "Closing the
//! slip"), also when the motor has rotor inertia and its speed moves during
//! the hold. The programme asks for a locked clutch at the end of each hold
//! (the paper's start ends locked); the expected state is "no slip", not a
//! value taken from a run.

mod common;

use conv_model::programme::PhaseKind;
use conv_sema::scenario::Start;

/// The clutch slip at the last output of gear `gear`'s (1-based) hold.
fn slip_at_end_of_hold(r: &conv_sim::SimResult, gear: u32) -> (f64, f64, f64) {
    let t = &r.trace;
    let d = &t.drives[0];
    let i = (0..t.len())
        .rev()
        .find(|&i| t.phase[i] == PhaseKind::Hold && t.gear[i] == gear)
        .unwrap_or_else(|| panic!("no output in gear {gear}'s hold"));
    (d.clutch_slip[i], d.motor_speed[i], t.time[i])
}

#[test]
fn a_vfd_with_rotor_inertia_behind_a_dry_clutch_locks_in_gear_1s_hold() {
    // Gear 1: 2.49 s ramp, 0.80 s hold. Before the fix the clutch still
    // slipped 1.96 rad/s at the end of the hold: the motor sped up by 3 rad/s
    // during the hold, and the constant closing acceleration planned from
    // the slip at the hold's start did not follow it.
    let s = common::load_scenario("tests/scenarios/seed-7005-vfd-rotor-inertia-dry.conv");
    let Start::Segmented(seg) = &s.start else {
        panic!("a segmented start")
    };
    assert!(seg.gears[0].hold.si > 0.7, "gear 1 has a 0.80 s hold");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("the run completes");
    let (slip, motor, time) = slip_at_end_of_hold(&r, 1);
    assert!(
        slip.abs() <= 1e-6 * motor.abs(),
        "gear 1: the clutch still slips {slip} rad/s at {time} s, the end of its hold"
    );
    let lock = r.summary.gears[0]
        .lock_time
        .expect("the clutch locks in gear 1's window");
    assert!(lock <= r.summary.gears[0].end, "locked at {lock} s");
}

#[test]
fn an_induction_motor_with_rotor_inertia_locks_in_every_long_hold() {
    // Generated seed 7633 (tests/generated): 7.2 kg*m^2 of rotor inertia,
    // holds of 0.98 s (gear 2) and 1.40 s (gear 3) after ramps longer than
    // the belt's period; the clutch is to be locked at the end of both.
    let s = common::load_scenario(
        "../../tests/generated/seed_7633_hold_does_not_lock_with_rotor_inertia.conv",
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("the run completes");
    for gear in [2, 3] {
        let (slip, motor, time) = slip_at_end_of_hold(&r, gear);
        assert!(
            slip.abs() <= 1e-6 * motor.abs(),
            "gear {gear}: the clutch still slips {slip} rad/s at {time} s, the end of its hold"
        );
    }
}

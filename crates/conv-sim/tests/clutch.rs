//! The clutch through the shifts of a segmented start: a slipping clutch
//! transmits torque only in the direction of its slip (so its heat never
//! decreases), the programme opens it, and the synchroniser never moves the
//! motor. Each case reproduces a silently wrong run of issue 7 (findings 1
//! and 2); the expected values follow from the second law and from the
//! programme's own commanded speed, not from earlier output.

mod common;

use conv_model::programme::PhaseKind;
use conv_sema::scenario::{Scenario, Start};

fn run(s: &Scenario) -> conv_sim::SimResult {
    conv_sim::simulate(s, &mut |_| {}).expect("simulation runs")
}

/// The clutch heat is an integral of a non-negative rate: it never falls by
/// more than the integration tolerance, and it ends non-negative.
fn assert_heat_never_falls(r: &conv_sim::SimResult) {
    let heat = &r.trace.drives[0].clutch_heat;
    let total = r.summary.energy.clutch_heat;
    assert!(total >= 0.0, "clutch heat ends at {total} J");
    let scale = heat.iter().fold(1.0_f64, |m, &h| m.max(h.abs()));
    for (i, pair) in heat.windows(2).enumerate() {
        assert!(
            pair[1] >= pair[0] - 1e-6 * scale,
            "clutch heat falls from {} J to {} J at t = {} s",
            pair[0],
            pair[1],
            r.trace.time[i + 1]
        );
    }
}

/// The belt reaches the programme's final commanded speed.
fn assert_reaches_command(r: &conv_sim::SimResult, within: f64) {
    let t = &r.trace;
    let last = t.len() - 1;
    let command = t.commanded_speed[last];
    let speed = t.probes[0].speed[last];
    assert!(command > 1.0, "the programme commands {command} m/s");
    assert!(
        (speed - command).abs() <= within * command,
        "the belt ends at {speed} m/s for a command of {command} m/s"
    );
}

#[test]
fn paper_programme_with_a_shorter_second_hold_keeps_the_clutch_heat_positive() {
    // Gear 2's hold shortened from 3 s to 2 s: before the fix the ideal
    // clutch slipped "negatively" from the second shift on, clutch heat ended
    // at about -0.78 MJ and the belt sat near 0 m/s from about 20 s.
    let mut s = common::load_scenario("../../examples/li2022/amt-8-gear.conv");
    let Start::Segmented(seg) = &mut s.start else {
        panic!("the paper's start is segmented")
    };
    assert_eq!(seg.gears[1].hold.si, 3.0, "gear 2 holds 3 s in the paper");
    seg.gears[1].hold.si = 2.0;
    let r = run(&s);
    assert_heat_never_falls(&r);
    assert_reaches_command(&r, 0.01);
}

#[test]
fn level_450m_amt_start_with_an_ideal_clutch_reaches_its_speed() {
    // Before the fix the clutch heat ended at -0.50 MJ.
    let s = common::load_scenario("tests/scenarios/level-450m-amt4.conv");
    let r = run(&s);
    assert_heat_never_falls(&r);
    assert_reaches_command(&r, 0.01);
}

#[test]
fn dry_clutch_opens_when_the_programme_opens_it() {
    let s = common::load_scenario("tests/scenarios/level-450m-amt4-dry.conv");
    let r = run(&s);
    let t = &r.trace;
    let d = &t.drives[0];
    let gears = match &s.start {
        Start::Segmented(seg) => seg.gears.len(),
        Start::Curve(_) => unreachable!(),
    };
    // The synchroniser matches the input shaft to the new gear; the motor,
    // behind the open clutch, stays near its no-load speed. A clutch still
    // locked at close_gap has no slip and drags the motor along (before the
    // fix: 157 to -37.7 rad/s at the jump).
    let mut close_gap_outputs = 0;
    for i in 0..t.len() {
        if t.phase[i] == PhaseKind::CloseGap {
            close_gap_outputs += 1;
            assert!(
                d.clutch_slip[i].abs() > 1.0,
                "the clutch does not slip at t = {} s in close_gap (slip {} rad/s)",
                t.time[i],
                d.clutch_slip[i]
            );
        }
        assert!(
            d.motor_speed[i] > 0.0,
            "the motor runs backwards at t = {} s ({} rad/s)",
            t.time[i],
            d.motor_speed[i]
        );
    }
    assert!(close_gap_outputs >= gears - 1, "close_gap was recorded");
    // With rotor inertia the motor speed cannot jump: between outputs it
    // changes by at most (T_max + clutch capacity) / J_m per output interval.
    let jm = 1.3;
    let bound = (2040.0 + 2784.0) / jm * s.simulate.output_every.si;
    for i in 1..t.len() {
        let change = (d.motor_speed[i] - d.motor_speed[i - 1]).abs();
        assert!(
            change <= bound,
            "the motor speed jumps by {change} rad/s at t = {} s",
            t.time[i]
        );
    }
    assert_heat_never_falls(&r);
    assert_reaches_command(&r, 0.01);
}

#[test]
fn dry_clutch_without_rotor_inertia_locks_at_the_end_of_its_holds() {
    // Without rotor inertia the motor's speed is the Kloss curve's speed for
    // the clutch torque, so where the slip reaches zero the torque the
    // locked system needs is exactly the clutch's limit. Roundoff then made
    // the lock fail, and a break-away root "found" at the same instant with
    // the limit rising (not falling) opened it again; the clutch slipped on
    // with its torque against the slip. The second-law check failed the
    // fixture's run at 11.03 s in gear 1's hold.
    let s = common::load_scenario("../../tests/fixtures/ok/dry_clutch.conv");
    let r = run(&s);
    assert_heat_never_falls(&r);
    for (k, gear) in r.summary.gears.iter().enumerate() {
        let lock = gear
            .lock_time
            .unwrap_or_else(|| panic!("gear {} never locked", k + 1));
        assert!(lock <= gear.end, "gear {} locked at {lock} s", k + 1);
    }
}

#[test]
fn ideal_clutch_released_while_the_belt_pulls_the_drive_stays_stuck_until_the_ramp_lets_go() {
    // At mu = 0.42 the belt has slipped on the drive pulley and, in gear 3's
    // hold, pulls the drive forward (F_1 < F_2): the torque the locked clutch
    // carries falls through zero at the release. Before the fix the ideal
    // clutch opened at the release's start in the direction of the small
    // positive torque it held, the input shaft ran ahead of the motor, and
    // the run failed its second-law check (clutch heat rate -7.6e-2 W at
    // 20.43 s; at HEAD's creep speed mu = 0.4 no longer reaches this).
    let mut s = common::load_scenario("tests/scenarios/level-450m-amt4.conv");
    s.drives[0].pulley.friction.si = 0.42;
    let r = run(&s);
    assert!(
        r.summary.energy.pulley_slip_heat > 0.0,
        "the belt slips on the drive pulley at mu = 0.42"
    );
    assert_heat_never_falls(&r);
    assert_reaches_command(&r, 0.02);
}

/// Drive `k`'s clutch heat never falls by more than the integration
/// tolerance and ends non-negative.
fn assert_drive_heat_never_falls(r: &conv_sim::SimResult, k: usize) {
    let heat = &r.trace.drives[k].clutch_heat;
    let scale = heat.iter().fold(1.0_f64, |m, &h| m.max(h.abs()));
    assert!(
        *heat.last().unwrap() >= 0.0,
        "drive {k}'s clutch heat ends negative"
    );
    for (i, pair) in heat.windows(2).enumerate() {
        assert!(
            pair[1] >= pair[0] - 1e-6 * scale,
            "drive {k}'s clutch heat falls from {} J to {} J at t = {} s",
            pair[0],
            pair[1],
            r.trace.time[i + 1]
        );
    }
}

#[test]
fn ideal_tail_clutch_released_at_a_near_zero_torque_stays_stuck_while_the_locked_system_allows() {
    // The generator's seed 7579 (tests/generated): the tail's locked ideal
    // clutch enters the release into gear 3 at 6.1764 s holding 0.112 N*m.
    // A converged explicit integration of the locked system from that state
    // (the fixture's header) has the needed torque below the falling ramp
    // from 0.9 us on, 0.083 N*m against the ramp's 0.110 N*m at 2 ms, so the
    // consistent state is stuck: the clutch may not slip at the first output
    // of the release (6.18 s, 3.6 ms in). Before the fix it opened forward at
    // once, the slip ran backwards, and the run failed its second-law check
    // (clutch heat rate -7.4e-3 W at 6.22 s).
    let s = common::load_scenario(
        "../../tests/generated/seed_7579_tail_amt_clutch_heat_rate_negative_in_release.conv",
    );
    let r = run(&s);
    let t = &r.trace;
    let i = t
        .time
        .iter()
        .position(|&x| (x - 6.18).abs() < 1e-9)
        .expect("an output at 6.18 s");
    assert_eq!(t.phase[i], PhaseKind::Release, "6.18 s is in the release");
    assert_eq!(
        t.drives[1].clutch_slip[i], 0.0,
        "the tail's clutch is stuck"
    );
    for k in 0..2 {
        assert_drive_heat_never_falls(&r, k);
    }
    let residual = r.summary.energy.relative_residual;
    assert!(residual.abs() < 1e-3, "energy residual {residual}");
}

#[test]
fn ideal_head_clutch_without_rotor_inertia_locks_in_the_run_beside_a_locked_tail() {
    // The generator's seed 7533 (tests/generated): both Kloss motors without
    // rotor inertia; the tail's clutch locks in gear 4's ramp and holds the
    // belt's speed, and the head's clutch still slips after the last hold.
    // A motor without inertia turns at its curve's speed for the torque the
    // clutch draws, so the slip closes only when the clutch draws T_m(w_i);
    // the run's law moves the request to T_m(w_i - b) over the hold's
    // slip-closing time (half of gear 4's 5 s hold), at which the motor
    // turns b below the input shaft: the slip must cross zero (the clutch
    // locks) by end_of_start + 2.5 s, and stay locked. Before the fix it
    // still slipped 5.73e-3 rad/s at the end of the run.
    let s = common::load_scenario(
        "../../tests/generated/seed_7533_head_clutch_without_rotor_inertia_does_not_lock_beside_a_locked_tail.conv",
    );
    let programme = conv_model::programme::Programme::from_scenario(&s).expect("a programme");
    let run_start = programme
        .phases
        .iter()
        .find(|p| p.kind == PhaseKind::Run)
        .expect("a run phase")
        .start;
    let r = run(&s);
    let t = &r.trace;
    let slip = &t.drives[0].clutch_slip;
    let locked_from = (0..t.len())
        .rev()
        .take_while(|&i| slip[i] == 0.0)
        .last()
        .expect("the head's clutch is locked at the end");
    assert!(
        t.time[locked_from] <= run_start + 2.5 + 1e-9,
        "the head's clutch locks at {} s, the run starts at {run_start} s",
        t.time[locked_from]
    );
    for k in 0..2 {
        assert_drive_heat_never_falls(&r, k);
    }
    let residual = r.summary.energy.relative_residual;
    assert!(residual.abs() < 1e-3, "energy residual {residual}");
}

#[test]
fn a_dry_clutch_asked_for_no_torque_waits_at_its_touch_point_and_the_newton_iteration_converges() {
    // The generator's seed 7002 (tests/generated): the tail's dry clutch is
    // asked for about no torque in its holds. Its travel command jumped from
    // the touch point to fully open as the request passed zero, and the run
    // took 41,443 steps with 35,109 nonlinear convergence failures. With a
    // continuous right-hand side and its analytic Jacobian the Newton
    // iteration converges in its few iterations nearly always: at most one
    // failure per hundred steps (the fixed run has one).
    let s = common::load_scenario(
        "../../tests/generated/seed_7002_dry_clutch_command_jumps_at_a_zero_request.conv",
    );
    let r = run(&s);
    let (steps, failures) = (r.stats.steps, r.stats.nonlin_conv_fails);
    assert!(
        failures * 100 <= steps,
        "{failures} nonlinear convergence failures in {steps} steps"
    );
    for k in 0..2 {
        assert_drive_heat_never_falls(&r, k);
    }
}

#[test]
fn a_slipping_dry_clutch_is_commanded_fully_open_out_of_gear() {
    // The touch-point hold for a request of no torque (seed 7002) applies in
    // gear only: in the phases in which the programme opens the clutch its
    // command is travel 0, so the actuator relaxes towards 0 at
    // x_dot = -x / tau_a. (Held at the touch point in neutral, 22 of the
    // generator's 100 CI cases broke: negative clutch heat and chatter in
    // the neutral phase.)
    let s = common::load_scenario("tests/scenarios/level-450m-amt4-dry.conv");
    let mut model = conv_sim::model::Model::new(&s).expect("model builds");
    let conv_model::drive::ClutchModel::Dry(dry) = model.drive_params(0).clutch.clone() else {
        panic!("the scenario's clutch is dry")
    };
    let actuator = model.layout.actuator.expect("an actuator state");
    let mut y = model.initial_state();
    y[actuator] = 0.5 * (dry.touch_point + dry.max_travel);
    for kind in [PhaseKind::Open, PhaseKind::Neutral, PhaseKind::Select] {
        model.mode.phase = kind;
        model.mode.gear = None;
        model.mode.locked = false;
        let d = model.drive_now(1.0, &y);
        let expected = -y[actuator] / dry.actuator_time;
        assert!(
            (d.actuator_dot.v - expected).abs() <= 1e-12 * expected.abs(),
            "{kind:?}: actuator rate {} against {expected}",
            d.actuator_dot.v
        );
    }
}

#[test]
fn a_dry_clutch_still_past_its_touch_point_sticks_in_neutral() {
    // The generator's seed 7677 (tests/generated): in neutral the dry
    // clutch's actuator is still past the touch point, and its friction drags
    // the light input shaft to the motor's speed. Not allowed to stick there,
    // the clutch passed through and its slip ran against its direction (the
    // run stopped on a clutch heat rate of -24.5 W at 4.32 s) or chattered.
    // Sticking, the clutch heat never falls.
    let s = common::load_scenario(
        "../../tests/generated/seed_7677_dry_clutch_slips_against_its_direction_in_neutral.conv",
    );
    let r = run(&s);
    assert_heat_never_falls(&r);
    let residual = r.summary.energy.relative_residual;
    assert!(residual.abs() < 1e-3, "energy residual {residual}");
}

#[test]
fn a_slipping_dry_clutchs_actuator_rate_is_continuous_where_its_request_passes_zero() {
    // The right-hand side of seed 7002's failing Newton iterations: a
    // slipping dry clutch in a hold whose request passes zero. On a level
    // belt at rest (w_o = 0) with no closing acceleration eq. 23 gives no
    // torque, so the request is the feedback alone, K (0 - w_o_dot), with
    // w_o_dot the plant's at the clutch's torque, zero below the touch point:
    // it has the sign of the belt's pull on the rim, which the belt's slip
    // speed on the pulley sets (u = +-1e-3 creep speeds). Either way the
    // command is at the touch point (a small positive request a little past
    // it), x_dot = (x0 - x) / tau_a to within 1 % of x0 / tau_a; before, a
    // negative request commanded travel 0, x_dot = -x / tau_a, a jump of
    // x0 / tau_a between two states 2e-3 creep speeds apart.
    let s = common::load_scenario("tests/scenarios/level-450m-amt4-dry.conv");
    let mut model = conv_sim::model::Model::new(&s).expect("model builds");
    let conv_model::drive::ClutchModel::Dry(dry) = model.drive_params(0).clutch.clone() else {
        panic!("the scenario's clutch is dry")
    };
    model.mode.phase = PhaseKind::Hold;
    model.mode.gear = Some(0);
    model.mode.ratio = model.drive_params(0).gearbox.ratios[0];
    model.mode.locked = false;
    model.mode.closing_accel = 0.0;
    model.mode.closing_feedback = None;
    let l = model.layout.clone();
    let actuator = l.actuator.expect("an actuator state");
    let mut y = model.initial_state();
    y[l.output_speed] = 0.0;
    y[l.input_speed] = 0.0;
    y[actuator] = 0.5 * dry.touch_point;
    let creep = model.grip.pulley.creep_speed;
    let mut accelerations = Vec::new();
    for u in [1e-3 * creep, -1e-3 * creep] {
        y[l.pulley_slip_speed] = u;
        let d = model.drive_now(1.0, &y);
        accelerations.push(d.output_dot.v);
        let expected = (dry.touch_point - y[actuator]) / dry.actuator_time;
        assert!(
            (d.actuator_dot.v - expected).abs() <= 0.01 * dry.touch_point / dry.actuator_time,
            "u = {u}: actuator rate {} against {expected}",
            d.actuator_dot.v
        );
    }
    assert!(
        accelerations[0] * accelerations[1] < 0.0,
        "the request changes sign between the two states: output accelerations {accelerations:?}"
    );
}

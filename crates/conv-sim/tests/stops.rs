//! Stops after the start (`stop coast`): the coast-down of a nearly rigid
//! belt against the hand value, the stopping wave's travel time, and the
//! energy balance through the stop. Expected values are derived by hand
//! here from the scenario files' inputs.

mod common;

/// 1500 rpm in rad/s.
const RATED_SPEED: f64 = 1500.0 * std::f64::consts::PI / 30.0;

#[test]
fn a_rigid_level_belt_coasts_to_rest_in_the_hand_time() {
    let s = common::load_scenario("tests/scenarios/coast-rigid-level.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    // The inputs of tests/scenarios/coast-rigid-level.conv.
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let (rotor, reducer, pulley) = (2.0, 20.0, 50.0);
    let belt = 3000.0 + 3000.0;
    let tail = 300.0;
    // Without segment lengths the belt on the drive pulley is a hundredth
    // of the unit that runs onto it (docs/model.md, "Wrap mass"): 1000 kg.
    let wrap = 0.01 * 3000.0 / 3.0;
    // Each shaft's inertia seen at the belt: J (omega / v)^2, the motor
    // turning i_r / r_d per metre of belt, reducer and pulley 1 / r_d.
    let reflected =
        rotor * (reducer_ratio / radius).powi(2) + (reducer + pulley) / (radius * radius);
    let moving_mass = belt + tail + wrap + reflected;
    let resistance = 2000.0;
    // The resistance law is F_r tanh(v / v_s) (docs/model.md, section 5),
    // so M v' = -F_r tanh(v / v_s) takes the belt from v_0 to the rest
    // speed v_s in (M v_s / F_r) (ln sinh(v_0 / v_s) - ln sinh 1), which for
    // v_0 >> v_s is (M / F_r) (v_0 - v_s (ln 2 + ln sinh 1)).
    let v_s: f64 = 0.01;
    let hand = moving_mass / resistance * (speed - v_s * (2f64.ln() + 1f64.sinh().ln()));
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    let measured = stop.stopping_time.expect("the belt came to rest");
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "stopping time {measured} s, by hand {hand} s (M = {moving_mass} kg)"
    );
    // The stopping distance of a uniform deceleration: v_0 t / 2.
    let distance = speed * hand / 2.0;
    assert!(
        (stop.stopping_distance - distance).abs() <= 0.02 * distance,
        "stopping distance {} m, by hand {distance} m",
        stop.stopping_distance
    );
    // The run ends at rest, not at `until`.
    assert!((r.summary.end_time - stop.rest_time.unwrap()).abs() < 1e-9);
    assert!(r.summary.end_time < s.simulate.until.si);
    assert!(stop.reverse_distance < 1e-3, "{stop:?}");
    // The power is off: no motor torque after the stop.
    let head = &r.trace.drives[0];
    for (t, torque) in r.trace.time.iter().zip(&head.motor_torque) {
        if *t > stop.at + 1e-9 {
            assert_eq!(*torque, 0.0, "motor torque {torque} N*m at {t} s");
        }
    }
    let balance = &r.summary.energy;
    assert!(
        balance.relative_residual.abs() < 1e-3,
        "energy balance {balance:?}"
    );
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

/// The time of the steepest fall of `tension` after `from` and before `to`:
/// the centre of a falling tension front as it passes.
fn steepest_fall(time: &[f64], tension: &[f64], from: f64, to: f64) -> f64 {
    let mut best = (f64::INFINITY, f64::NAN);
    for i in 1..time.len() {
        if time[i - 1] < from || time[i] > to {
            continue;
        }
        let rate = (tension[i] - tension[i - 1]) / (time[i] - time[i - 1]);
        if rate < best.0 {
            best = (rate, 0.5 * (time[i] + time[i - 1]));
        }
    }
    best.1
}

#[test]
fn the_stopping_wave_reaches_the_tail_after_l_over_c() {
    let s = common::load_scenario("tests/scenarios/stopping-wave.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    // The inputs of tests/scenarios/stopping-wave.conv: EA = 30 MN, the
    // belt's 30 kg/m alone moving, c = sqrt(EA / m').
    let c = (30e6_f64 / 30.0).sqrt();
    // The probes' tensions are the elements before them: head to
    // carry.unit[1] (centre a quarter of a 20 m unit from the head) and
    // carry.unit[100] to the tail pulley (a quarter unit before the tail,
    // 2000 m out), so the front travels 2000 m - 2 x 5 m between them.
    let distance = 2000.0 - 10.0;
    let hand = distance / c;
    let stop_at = r.summary.stop.as_ref().expect("a stop").at;
    let series = |name: &str| {
        &r.trace
            .probes
            .iter()
            .find(|p| p.name == name)
            .expect("the probe")
            .tension
    };
    let (head, tail) = (series("head_end"), series("tail_end"));
    // The power-off drops the tight side's tension at the head at once (a
    // 25 kN front); the front reaches the tail before its reflection could
    // come back (2 L / c after the stop).
    let at_head = steepest_fall(&r.trace.time, head, stop_at, stop_at + 2.0 * hand);
    let at_tail = steepest_fall(&r.trace.time, tail, stop_at, stop_at + 2.0 * hand);
    let step_head = head[r.trace.time.iter().position(|&t| t >= stop_at).unwrap()]
        - head[r
            .trace
            .time
            .iter()
            .position(|&t| t >= at_head + 0.2)
            .unwrap()];
    assert!(step_head > 20e3, "the head's tension fell by {step_head} N");
    let measured = at_tail - at_head;
    assert!(
        (measured - hand).abs() <= 0.05 * hand,
        "the front took {measured} s from head to tail, L / c = {hand} s"
    );
    let balance = &r.summary.energy;
    assert!(
        balance.relative_residual.abs() < 1e-3,
        "energy balance {balance:?}"
    );
    // Not at rest by the end: the run does not pass silently.
    let at_rest = r
        .verdicts
        .iter()
        .find(|v| v.series == "stop.at_rest")
        .expect("the rest verdict");
    assert!(!at_rest.passed);
    assert!(r.summary.stop.as_ref().unwrap().stopping_time.is_none());
}

#[test]
fn flywheels_lengthen_the_coast_down_by_their_reflected_inertia() {
    let plain = common::load_scenario("tests/scenarios/coast-rigid-level.conv");
    let pulley = "    pulley  { radius = 0.5 m   friction = 0.35   inertia = 50 kg*m^2 }";
    let flywheels = format!(
        "{pulley}\n    flywheel motor {{ inertia = 1 kg*m^2 }}\n    flywheel reducer_input {{ inertia = 0.5 kg*m^2 }}"
    );
    let with_flywheels = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(pulley, &flywheels)],
    );
    let time = |s: &conv_sema::scenario::Scenario| {
        let r = conv_sim::simulate(s, &mut |_| {}).expect("runs");
        assert!(r.summary.energy.relative_residual.abs() < 1e-3);
        r.summary.stop.unwrap().stopping_time.expect("at rest")
    };
    let (without, with) = (time(&plain), time(&with_flywheels));
    // Without a gearbox both shafts turn at motor speed, i_r / r_d rad per
    // metre of belt: 1.5 kg*m^2 adds 1.5 (i_r / r_d)^2 kg to the moving mass
    // of the first test, and the stopping time grows in proportion.
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let per_metre = reducer_ratio / radius;
    let moving_mass =
        6000.0 + 300.0 + 10.0 + 2.0 * per_metre * per_metre + 70.0 / (radius * radius);
    let added = 1.5 * per_metre * per_metre;
    let hand = without * (moving_mass + added) / moving_mass;
    assert!(
        (with - hand).abs() <= 0.02 * hand,
        "with flywheels {with} s, by hand {hand} s (without {without} s)"
    );
}

#[test]
fn a_holdback_holds_an_inclined_loaded_belt_with_the_torque_statics_gives() {
    let s = common::load_scenario("tests/scenarios/incline-holdback.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    // The inputs of tests/scenarios/incline-holdback.conv: 100 kg/m of
    // load over 100 m lifted 10 m; the belt's own weight goes up one strand
    // and down the other. At rest the regularised resistance is zero, so
    // each unit's equilibrium T_(i-1) - T_i = G_i summed round the loop puts
    // the whole net weight on the drive pulley, F_1 - F_2 = m_load g H / L
    // times L, and the holdback holds (F_1 - F_2) r_d at the pulley shaft.
    let g = 9.80665;
    let net_weight = 100.0 * 100.0 * g * 10.0 / 100.0;
    let resistance = 0.02 * g * 100.0 * (2.0 * 30.0 + 100.0);
    assert!(
        net_weight > resistance,
        "without a holdback the belt runs back"
    );
    let hand = net_weight * 0.5;
    let stop = r.summary.stop.as_ref().expect("a stop");
    let holdback = stop.holdbacks.first().expect("the head's holdback");
    assert!(holdback.locked_at_end, "{holdback:?}");
    // The belt held on the locked pulley creeps back on the lagging at a
    // small speed, at which the resistance takes a fraction of a per cent.
    assert!(
        (holdback.final_torque - hand).abs() <= 0.01 * hand,
        "holdback torque {} N*m, statics {hand} N*m",
        holdback.final_torque
    );
    assert!(stop.rest_time.is_some(), "{stop:?}");
    assert!(stop.reverse_distance < 0.01, "{stop:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
    assert!(r.summary.energy.relative_residual.abs() < 1e-3);
}

#[test]
fn without_a_holdback_the_inclined_belt_runs_back_and_fails_its_verdict() {
    let s = common::scenario_edited(
        "tests/scenarios/incline-holdback.conv",
        &[("    holdback { capacity = 6 kN*m }\n", "")],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    // The net weight beyond the resistance accelerates it backwards: it has
    // run back metres by the end, and is not at rest.
    assert!(stop.reverse_distance > 1.0, "{stop:?}");
    assert!(stop.rest_time.is_none());
    let reverse = r
        .verdicts
        .iter()
        .find(|v| v.series == "stop.reverse_speed")
        .expect("the reverse-run verdict");
    assert!(!reverse.passed, "{reverse:?}");
    assert!(r.summary.energy.relative_residual.abs() < 1e-3);
}

#[test]
fn a_belt_already_at_rest_when_the_stop_begins_is_at_rest_then() {
    // A start to 5 mm/s leaves the belt below the rest speed v_s = 10 mm/s:
    // the rest root has no crossing to find, and the belt is at rest at
    // the stop's time (before, the run went on to `until` and failed the
    // verdict of a belt that had never moved).
    // The drive's designed speed and the start's target, both 5 mm/s.
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[
            (
                "reducer { ratio = 1500 rpm * 0.5 m / (4 m/s)",
                "reducer { ratio = 1500 rpm * 0.5 m / (5 mm/s)",
            ),
            ("target = 4 m/s", "target = 5 mm/s"),
        ],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    assert_eq!(stop.rest_time, Some(stop.at), "{stop:?}");
    assert_eq!(stop.stopping_time, Some(0.0));
    assert!((r.summary.end_time - stop.at).abs() < 1e-9);
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_brake_after_a_delay_stops_the_belt_in_the_hand_time_and_its_heat_is_the_hand_share() {
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            "stop brake { at = end_of_start + 2 s   torque = 2 kN*m   delay = 1 s }",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    // The moving mass of the coast-down test, M = 9674.25 kg, and its
    // resistance, 2000 N. For the 1 s delay the belt coasts: v_1 = v_0 -
    // F_f / M; then the brake's 2 kN*m at the 0.5 m pulley adds 4000 N (a
    // Coulomb brake: its full torque while the belt moves), and under both
    // the belt reaches the rest speed v_s after (M / F)(v_1 - v_s) (the
    // resistance's tanh(v / v_s) is within 1 % of 1 down to 2.7 v_s; the
    // rest of the way is a few milliseconds).
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let per_metre = reducer_ratio / radius;
    let moving_mass =
        6000.0 + 300.0 + 10.0 + 2.0 * per_metre * per_metre + 70.0 / (radius * radius);
    let (resistance, brake) = (2000.0, 2000.0 / radius);
    let v_s: f64 = 0.01;
    let v_1 = speed - resistance * 1.0 / moving_mass;
    let force = resistance + brake;
    let hand = 1.0 + moving_mass / force * (v_1 - v_s);
    let stop = r.summary.stop.as_ref().expect("a stop");
    let measured = stop.stopping_time.expect("at rest");
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "braked stop {measured} s, by hand {hand} s"
    );
    // The kinetic energy at the brake's start, 1/2 M v_1^2, goes to the
    // resistance and the brake in proportion to their forces.
    let heat = 0.5 * moving_mass * v_1 * v_1 * brake / force;
    let measured_heat = stop.brake_heat.expect("a brake");
    assert!(
        (measured_heat - heat).abs() <= 0.02 * heat,
        "brake heat {measured_heat} J, by hand {heat} J"
    );
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    assert!(r
        .trace
        .phase
        .contains(&conv_model::programme::PhaseKind::Brake));
}

/// The moving mass of tests/scenarios/brake-rigid-downhill.conv, kg: belt,
/// load, tail pulley, the belt on the drive pulley and the drive's inertias
/// reflected to the belt.
fn downhill_moving_mass() -> f64 {
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let per_metre = reducer_ratio / radius;
    let belt = 30.0 * 400.0;
    let load = 100.0 * 200.0;
    let tail = 300.0;
    // The belt on the 180 deg arc: the return strand's 30 kg/m over r_d pi
    // (docs/model.md, "Wrap mass").
    let wrap = 30.0 * radius * std::f64::consts::PI;
    let reflected = 2.0 * per_metre * per_metre + (20.0 + 50.0) / (radius * radius);
    belt + load + tail + wrap + reflected
}

#[test]
fn a_brake_stops_a_downhill_belt_in_the_hand_time_and_holds_it() {
    let s = common::load_scenario("tests/scenarios/brake-rigid-downhill.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let moving_mass = downhill_moving_mass();
    // The load's weight along the loop: 100 kg/m over a 20 m fall (the
    // belt's own weight goes down one strand and up the other), pulling the
    // belt forward; the resistance, 2000 N, holds it back.
    let pull = 100.0 * 9.80665 * 20.0;
    let resistance = 2000.0;
    // The power is off at the stop: for the 1 s delay the pull, less the
    // resistance, speeds the belt up; then the brake's 15 kN*m at the
    // 0.5 m pulley, 30 kN at the belt, decelerates it at
    // (F_b - G + F_f) / M to rest.
    let stop = r.summary.stop.as_ref().expect("a stop");
    let v_0 = stop.speed_at_stop;
    let v_1 = v_0 + (pull - resistance) / moving_mass * 1.0;
    let brake = 15000.0 / 0.5;
    let deceleration = (brake - pull + resistance) / moving_mass;
    let hand = 1.0 + v_1 / deceleration;
    // The brake sticks when the pulley stops: the belt is at rest then.
    let measured = stop.stopping_time.expect("at rest");
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "braked stop {measured} s, by hand {hand} s (M = {moving_mass} kg)"
    );
    // The brake's heat is its force times the distance it slid:
    // F_b v_1^2 / (2 a).
    let heat = brake * v_1 * v_1 / (2.0 * deceleration);
    let measured_heat = stop.brake_heat.expect("a brake");
    assert!(
        (measured_heat - heat).abs() <= 0.02 * heat,
        "brake heat {measured_heat} J, by hand {heat} J"
    );
    // Stuck, the brake holds the belt to the end of the run (26 s after
    // the stop): the belt on the pulley does not creep on, and the torque
    // it holds is what the statics give, the pull at the pulley's radius
    // (the regularised resistance is zero at rest).
    assert!(r.summary.end_time > stop.rest_time.unwrap() + 20.0);
    let head = &r.trace.drives[0];
    let last = head.belt_speed.len() - 1;
    assert!(
        head.belt_speed[last].abs() < 1e-3,
        "{}",
        head.belt_speed[last]
    );
    assert!(stop.stopping_distance < v_1 * hand, "{stop:?}");
    let held = stop.brake_held_torque.expect("the brake holds at the end");
    let statics = pull * 0.5;
    assert!(
        (held - statics).abs() <= 0.02 * statics,
        "held torque {held} N*m, by hand {statics} N*m"
    );
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_brake_weaker_than_the_downhill_pull_cannot_hold_the_belt() {
    // 9.6 kN*m at the 0.5 m pulley is 19.2 kN at the belt: with the
    // running resistance's 2 kN it slows the belt down (19.2 + 2 > 19.6
    // kN), but it cannot hold the whole pull, 9.8 kN*m, alone: the
    // regularised resistance, zero at rest, balances the rest of the pull,
    // 0.41 kN, at a creep speed v_s artanh(0.41 / 2) = 2.1 mm/s, and the
    // belt creeps on downhill: the brake never sticks and the stop's
    // verdict fails. The design check says so before the run.
    let s = common::scenario_edited(
        "tests/scenarios/brake-rigid-downhill.conv",
        &[
            ("torque = 15 kN*m", "torque = 9.6 kN*m"),
            (
                "until = end_of_start + 40 s",
                "until = end_of_start + 160 s",
            ),
        ],
    );
    let warnings = conv_model::design::check(&s);
    assert!(
        warnings
            .iter()
            .any(|d| d.code == conv_model::design::brake_capacity::CODE),
        "{warnings:#?}"
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    assert_eq!(stop.rest_time, None, "{stop:?}");
    assert_eq!(stop.brake_held_torque, None, "{stop:?}");
    let at_rest = r
        .verdicts
        .iter()
        .find(|v| v.series == "stop.at_rest")
        .expect("the at-rest verdict");
    assert!(!at_rest.passed, "{at_rest:?}");
    // The creep speed by hand, below the rest speed but not at rest.
    let creep = 0.01 * ((100.0 * 9.80665 * 20.0 - 19200.0) / 2000.0f64).atanh();
    assert!(
        (stop.least_speed.value - creep).abs() <= 0.02 * creep,
        "{stop:?}, creep by hand {creep} m/s"
    );
    let head = &r.trace.drives[0];
    assert!(*head.belt_speed.last().unwrap() > 0.0);
    // Sliding on, the brake heat stays a loss and the balance closes.
    assert!(stop.brake_heat.unwrap() > 0.0);
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
}

#[test]
fn on_a_long_elastic_downhill_belt_the_brake_sticks_breaks_away_and_holds() {
    // examples/stops/downhill-brake.conv: the brake on the reducer's input
    // stops the drive pulley while the 1 km belt behind it still moves; the
    // stretched carrying strand breaks the stuck brake away again
    // (stick-slip) before it holds the belt for good.
    let s = common::load_scenario("../../examples/stops/downhill-brake.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    let head = &r.trace.drives[0];
    let brake_start = stop.at + 1.0;
    let stuck: Vec<bool> = r
        .trace
        .time
        .iter()
        .zip(&head.output_speed)
        .map(|(&t, &w)| t > brake_start && w == 0.0)
        .collect();
    // Stuck, let go, stuck again.
    let first = stuck.iter().position(|&s| s).expect("the brake sticks");
    let away = stuck[first..]
        .iter()
        .position(|&s| !s)
        .expect("breaks away")
        + first;
    assert!(head.output_speed[away] > 0.0, "it slides on forward");
    assert!(stuck[away..].iter().any(|&s| s), "and sticks again");
    assert!(*stuck.last().unwrap(), "stuck at the end");
    // Held at the end with about what the statics give: the load's pull,
    // 120 kg/m x g x 80 m, at the pulley's radius, referred to the
    // reducer's input (within 10 %: the long belt's stretch is still
    // relaxing under the regularised resistance).
    let reducer_ratio = 1485.0 * std::f64::consts::PI / 30.0 * 0.4 / 3.15;
    let statics = 120.0 * 9.80665 * 80.0 * 0.4 / reducer_ratio;
    let held = stop.brake_held_torque.expect("stuck at the end");
    assert!(
        (held - statics).abs() <= 0.1 * statics,
        "held {held} N*m, statics {statics} N*m"
    );
    // Through every stick and slide the brake heat is a loss and the
    // balance closes.
    assert!(stop.brake_heat.unwrap() > 0.0);
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_brake_holds_an_inclined_belt_against_running_back() {
    // examples/stops/incline-runback.conv (no holdback), stopped by a brake
    // of 10 kN*m on the pulley shaft after 0.5 s: the load's weight and the
    // brake stop the belt, the brake sticks as the pulley stops, and it then
    // holds the belt against its weight, with the torque against turning
    // back (negative) that the statics give: the net weight,
    // 300 t/h / 2.5 m/s over a 40 m lift, at the 0.5 m pulley.
    let s = common::scenario_edited(
        "../../examples/stops/incline-runback.conv",
        &[(
            "stop coast { at = end_of_start + 10 s }",
            "stop brake { at = end_of_start + 10 s   torque = 10 kN*m   delay = 0.5 s }",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    assert!(stop.rest_time.is_some(), "{stop:?}");
    assert!(stop.reverse_distance < 0.01, "{stop:?}");
    let statics = -(300_000.0 / 3600.0 / 2.5) * 9.80665 * 40.0 * 0.5;
    let held = stop.brake_held_torque.expect("stuck at the end");
    assert!(
        (held - statics).abs() <= 0.02 * statics.abs(),
        "held {held} N*m, statics {statics} N*m"
    );
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    // The stop's own verdicts (the file's expectation is for its coast).
    for series in ["stop.at_rest", "stop.reverse_speed"] {
        let v = r.verdicts.iter().find(|v| v.series == series).unwrap();
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_brake_on_the_high_speed_shaft_acts_as_its_torque_times_the_reducer_ratio_on_the_pulley() {
    // tests/scenarios/brake-rigid-downhill.conv has no gearbox and a
    // reducer of 100 % efficiency: 15 kN*m / i_r on the motor shaft or on
    // the reducer's input is the pulley's 15 kN*m, and the stop is the same.
    let reducer_ratio = RATED_SPEED * 0.5 / 4.0;
    let high_speed = format!("torque = {} N*m", 15000.0 / reducer_ratio);
    let pulley = common::load_scenario("tests/scenarios/brake-rigid-downhill.conv");
    let on_pulley = conv_sim::simulate(&pulley, &mut |_| {}).expect("runs");
    let reference = on_pulley.summary.stop.as_ref().unwrap();
    for shaft in ["motor", "reducer_input"] {
        let s = common::scenario_edited(
            "tests/scenarios/brake-rigid-downhill.conv",
            &[("torque = 15 kN*m", &format!("on = {shaft}   {high_speed}"))],
        );
        let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
        let stop = r.summary.stop.as_ref().unwrap();
        let (time, reference_time) = (
            stop.stopping_time.expect("at rest"),
            reference.stopping_time.unwrap(),
        );
        assert!(
            (time - reference_time).abs() <= 1e-3 * reference_time,
            "on {shaft}: {time} s, on the pulley {reference_time} s"
        );
        let (heat, reference_heat) = (stop.brake_heat.unwrap(), reference.brake_heat.unwrap());
        assert!(
            (heat - reference_heat).abs() <= 1e-3 * reference_heat,
            "on {shaft}: {heat} J, on the pulley {reference_heat} J"
        );
        // Held at its shaft with the pulley's torque over i_r.
        let held = stop.brake_held_torque.expect("stuck");
        let expected = reference.brake_held_torque.unwrap() / reducer_ratio;
        assert!(
            (held - expected).abs() <= 1e-3 * expected,
            "on {shaft}: held {held} N*m, expected {expected} N*m"
        );
        assert!(r.summary.energy.relative_residual.abs() < 1e-3);
    }
}

#[test]
fn a_power_failure_half_way_through_the_start_coasts_down_from_the_speed_reached() {
    // The rigid level belt of the coast-down test above, its 8 s triangular
    // start cut by a power failure at 4 s: every drive's power goes off
    // there, the rest of the start never happens, and the belt coasts down
    // from the speed the start had reached.
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            "stop coast { at = 4 s }",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let reflected = 2.0 * (reducer_ratio / radius).powi(2) + (20.0 + 50.0) / (radius * radius);
    let moving_mass = 3000.0 + 3000.0 + 300.0 + 0.01 * 3000.0 / 3.0 + reflected;
    let resistance = 2000.0;
    // The triangular curve's acceleration is symmetric about T / 2, so half
    // the target speed is reached half-way: v_0 = 2 m/s at 4 s. A VFD that
    // follows its curve on a rigid belt runs within a per cent of it.
    let v0 = speed / 2.0;
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    assert!((stop.at - 4.0).abs() < 1e-12, "{stop:?}");
    assert!(
        (stop.speed_at_stop - v0).abs() <= 0.01 * v0,
        "speed at the failure {} m/s, the curve's {v0} m/s",
        stop.speed_at_stop
    );
    // The same coast-down law as above from v_0 instead of the full speed.
    let v_s: f64 = 0.01;
    let hand = moving_mass / resistance * (v0 - v_s * (2f64.ln() + 1f64.sinh().ln()));
    let measured = stop.stopping_time.expect("the belt came to rest");
    eprintln!(
        "power failure at 4 s: v_0 {} m/s, stopping time {measured} s (hand {hand} s), distance {} m (hand {} m)",
        stop.speed_at_stop,
        stop.stopping_distance,
        v0 * hand / 2.0
    );
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "stopping time {measured} s, by hand {hand} s (M = {moving_mass} kg)"
    );
    let distance = v0 * hand / 2.0;
    assert!(
        (stop.stopping_distance - distance).abs() <= 0.02 * distance,
        "stopping distance {} m, by hand {distance} m",
        stop.stopping_distance
    );
    // The start's phases end at the failure: the programme has no ramp
    // after 4 s, and no motor torque after it.
    let programme = conv_model::programme::Programme::from_scenario(&s).expect("plans");
    assert_eq!(programme.interrupted_at, Some(4.0));
    assert!(programme
        .phases
        .iter()
        .all(|p| p.kind.is_stop() || p.end <= 4.0 + 1e-12));
    let head = &r.trace.drives[0];
    for (t, torque) in r.trace.time.iter().zip(&head.motor_torque) {
        if *t > 4.0 + 1e-9 {
            assert_eq!(*torque, 0.0, "motor torque {torque} N*m at {t} s");
        }
    }
    // It ends at rest, far below `until` and before the start would have
    // ended (8 s + the ~6 s coast-down is beyond it: the run ends at rest).
    assert!((r.summary.end_time - stop.rest_time.unwrap()).abs() < 1e-9);
    let balance = &r.summary.energy;
    assert!(
        balance.relative_residual.abs() < 1e-3,
        "energy balance {balance:?}"
    );
    // The start's end is not judged (it never comes); the stop is.
    let start = r
        .verdicts
        .iter()
        .find(|v| v.text.starts_with("the start completes"))
        .expect("the start verdict");
    assert!(start.not_applicable.is_some(), "{start:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_power_failure_in_a_shifts_neutral_leaves_the_belt_to_coast_without_the_gearbox_input() {
    // The Li & Li conveyor of examples/stops/power-failure-during-start.conv
    // losing its power at 9.25 s, in the first shift's `neutral` phase
    // (gear 1's 4 s ramp and 5 s hold, then release, open and neutral of
    // 0.1 s each). Without power the AMT's shift actuator does not move: no
    // gear is engaged for the rest of the run, so the belt coasts with the
    // output side alone - the gearbox input shaft and the motor take no part.
    let s = common::scenario_edited(
        "../../examples/stops/power-failure-during-start.conv",
        &[(
            "stop coast { at = 0.5 * end_of_start }",
            "stop coast { at = 9.25 s }",
        )],
    );
    let programme = conv_model::programme::Programme::from_scenario(&s).expect("plans");
    let coast = programme.phases.last().expect("phases");
    assert!(coast.kind.is_stop() && coast.gear.is_none(), "{coast:?}");
    assert_eq!(
        programme.steps_begun().len(),
        2,
        "gear 1 and the shift into gear 2"
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    // The inputs: belt, load and tail pulley, 249,571 kg; the reducer and
    // the gearbox's output (31.5 + 10 kg*m^2) at r_d = 0.5 m, 166 kg; the belt
    // on the drive pulley, a hundredth of a 5787.6 kg return unit; no
    // gearbox input (0.135 kg*m^2 x (i_g i_r / r_d)^2 = 27.5 t in gear 1,
    // which would lengthen the stop by 11 %).
    let moving_mass = 79695.0 + 109368.0 + 2632.0 + 57876.0 + 41.5 / 0.25 + 0.01 * 5787.6;
    // The output shaft's drag, 0.03 N*m*s/rad at w_o = v i_r / r_d, is
    // 0.03 (i_r / r_d)^2 v = 12 v N at the belt: under 0.02 % of F_f.
    let resistance = 50819.0;
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    let v0 = stop.speed_at_stop;
    let v_s: f64 = 0.01;
    let hand = moving_mass / resistance * (v0 - v_s * (2f64.ln() + 1f64.sinh().ln()));
    let measured = stop.stopping_time.expect("the belt came to rest");
    eprintln!("power failure in neutral: v_0 {v0} m/s, stopping time {measured} s (hand {hand} s)");
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "stopping time {measured} s, by hand {hand} s (M = {moving_mass} kg)"
    );
    let balance = &r.summary.energy;
    assert!(
        balance.relative_residual.abs() < 1e-3,
        "energy balance {balance:?}"
    );
    // The stop's own verdicts (the example's expectations are for its
    // failure half-way through the start, not this one).
    for series in ["stop.at_rest", "stop.reverse_speed"] {
        let v = r
            .verdicts
            .iter()
            .find(|v| v.series == series)
            .expect(series);
        assert!(v.passed, "{v:?}");
    }
}

/// The moving mass of tests/scenarios/coast-rigid-level.conv, kg: belt,
/// tail pulley, the belt on the drive pulley and the drive's shafts
/// reflected to the belt (as derived in the coast-down test above).
fn rigid_level_moving_mass() -> f64 {
    let (speed, radius) = (4.0, 0.5);
    let reducer_ratio = RATED_SPEED * radius / speed;
    let reflected = 2.0 * (reducer_ratio / radius).powi(2) + (20.0 + 50.0) / (radius * radius);
    3000.0 + 3000.0 + 300.0 + 0.01 * 3000.0 / 3.0 + reflected
}

/// The value of `series` at `t`, linearly interpolated between outputs.
fn at_time(time: &[f64], series: &[f64], t: f64) -> f64 {
    let i = time.partition_point(|&x| x <= t).clamp(1, time.len() - 1);
    let (t0, t1) = (time[i - 1], time[i]);
    series[i - 1] + (series[i] - series[i - 1]) * (t - t0) / (t1 - t0)
}

#[test]
fn a_stop_on_a_speed_condition_fires_where_the_curve_reaches_it_and_coasts_in_the_hand_time() {
    // The rigid level belt of the coast-down test, its 8 s triangular start
    // cut by a power failure when the belt at `front` reaches 1 m/s.
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            "stop coast { when { front.speed >= 1 m/s } }\nprobe front = carry.unit[1]",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    // By hand: the triangular curve is v = 2 v_b (t / T)^2 up to T / 2, so
    // it reaches 1 m/s at t = T / sqrt(2 v_b / 1 m/s) = 8 s / sqrt(8) =
    // 2.828 s; the VFD runs the rigid belt within a per cent of its curve.
    let hand_fire = 8.0 / 8f64.sqrt();
    assert!(
        (stop.at - hand_fire).abs() <= 0.01 * hand_fire,
        "the condition held at {} s, the curve reaches 1 m/s at {hand_fire} s",
        stop.at
    );
    assert_eq!(stop.condition.as_deref(), Some("front.speed >= 1 m/s"));
    // The root is where the probe's recorded speed crosses 1 m/s (to the
    // solver's tolerance and the interpolation between 10 ms outputs).
    let front = &r.trace.probes[0];
    let crossing = at_time(&r.trace.time, &front.speed, stop.at);
    assert!(
        (crossing - 1.0).abs() <= 1e-3,
        "probe speed {crossing} m/s at the root"
    );
    let before = r.trace.time.partition_point(|&t| t < stop.at) - 1;
    assert!(front.speed[before] < 1.0, "{}", front.speed[before]);
    // The coast-down from 1 m/s: M v' = -F_r tanh(v / v_s) to the rest
    // speed, (M / F_r) (v_0 - v_s (ln 2 + ln sinh 1)), within 2 %.
    let (moving_mass, resistance, v_s) = (rigid_level_moving_mass(), 2000.0, 0.01f64);
    let hand = moving_mass / resistance * (1.0 - v_s * (2f64.ln() + 1f64.sinh().ln()));
    let measured = stop.stopping_time.expect("the belt came to rest");
    eprintln!(
        "condition held at {} s (hand {hand_fire} s); stopping time {measured} s (hand {hand} s)",
        stop.at
    );
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "stopping time {measured} s, by hand {hand} s (M = {moving_mass} kg)"
    );
    // No motor torque after it; energy balance and (the run would fail
    // otherwise) the second law hold through the event.
    let head = &r.trace.drives[0];
    for (t, torque) in r.trace.time.iter().zip(&head.motor_torque) {
        if *t > stop.at + 1e-9 {
            assert_eq!(*torque, 0.0, "motor torque {torque} N*m at {t} s");
        }
    }
    let balance = &r.summary.energy;
    assert!(
        balance.relative_residual.abs() < 1e-3,
        "energy balance {balance:?}"
    );
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
    assert!(r.verdicts.iter().any(|v| v.series == "stop.condition"));
    // The run's timeline is the one of a stop at that time: the start's
    // end is not judged (the stop cut it).
    let start = r
        .verdicts
        .iter()
        .find(|v| v.text.starts_with("the start completes"))
        .expect("the start verdict");
    assert!(start.not_applicable.is_some(), "{start:?}");

    // One path: the same stop written at the time the condition held
    // stops the belt the same way (the solver's histories differ only by
    // where each integration was restarted).
    let timed = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            &format!(
                "stop coast {{ at = {:.17} s }}\nprobe front = carry.unit[1]",
                stop.at
            ),
        )],
    );
    let rt = conv_sim::simulate(&timed, &mut |_| {}).expect("runs");
    let timed_stop = rt.summary.stop.as_ref().expect("a stop summary");
    assert!((timed_stop.at - stop.at).abs() < 1e-12);
    for (a, b, what) in [
        (
            stop.speed_at_stop,
            timed_stop.speed_at_stop,
            "speed at the stop",
        ),
        (
            measured,
            timed_stop.stopping_time.expect("at rest"),
            "stopping time",
        ),
        (
            stop.stopping_distance,
            timed_stop.stopping_distance,
            "stopping distance",
        ),
    ] {
        assert!(
            (a - b).abs() <= 1e-4 * b.abs(),
            "{what}: on the condition {a}, timed {b}"
        );
    }
}

#[test]
fn a_stop_condition_that_never_holds_fails_the_run() {
    // The belt runs at 4 m/s for about a minute: its `front` never travels
    // 1 km, so the stop never happens - and the run says so.
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            "stop coast { when { front.position >= 1 km } }\nprobe front = carry.unit[1]",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    assert!(r.summary.stop.is_none(), "{:?}", r.summary.stop);
    let condition = r
        .verdicts
        .iter()
        .find(|v| v.series == "stop.condition")
        .expect("the condition's verdict");
    assert!(!condition.passed, "{condition:?}");
    assert!(condition.text.contains("never"), "{}", condition.text);
    // The run went on to `until` with the power on.
    assert!((r.summary.end_time - s.simulate.until.si).abs() < 1e-9);
    let head = &r.trace.drives[0];
    assert!(head.motor_torque.last().is_some_and(|t| *t > 0.0));
}

#[test]
fn a_braked_stop_on_a_position_condition_after_the_start_fires_and_brakes_in_the_hand_time() {
    // The rigid level belt, braked when its `front` has travelled 30 m: the
    // 8 s triangular start covers v_b T / 2 = 16 m, and the remaining 14 m
    // at 4 m/s take 3.5 s, so the condition holds at 11.5 s, in the run
    // after the start. Then the power is off: 0.5 s of coasting at
    // F_f / M, and from there the 3 kN*m brake on the 0.5 m pulley adds
    // 6 kN to the 2 kN resistance.
    let s = common::scenario_edited(
        "tests/scenarios/coast-rigid-level.conv",
        &[(
            "stop coast { at = end_of_start + 2 s }",
            "stop brake { when { front.position >= 30 m }   torque = 3 kN*m   delay = 0.5 s }\nprobe front = carry.unit[1]",
        )],
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    assert!(
        (stop.at - 11.5).abs() <= 0.01 * 11.5,
        "held at {} s",
        stop.at
    );
    let moving_mass = rigid_level_moving_mass();
    let v1 = 4.0 - 2000.0 / moving_mass * 0.5;
    let hand = 0.5 + moving_mass * v1 / (2000.0 + 3000.0 / 0.5);
    let measured = stop.stopping_time.expect("at rest");
    assert!(
        (measured - hand).abs() <= 0.02 * hand,
        "stopping time {measured} s, by hand {hand} s"
    );
    assert!(r.summary.energy.relative_residual.abs() < 1e-3);
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_falling_speed_condition_fires_where_the_speed_falls_to_it_in_a_shifts_dip() {
    // examples/stops/power-failure-at-speed.conv's stiff AMT start with the
    // power failure written as a fall: `front.speed <= 1.25 m/s` holds at
    // t = 0 (the belt at rest), so it fires only where the speed falls to
    // 1.25 m/s after having risen above it. Gear 4's designed speed is
    // 1.325 m/s (the example's comments); in the 0.9 s shift to gear 5 the
    // belt runs without drive torque and slows at about F / M = 0.2 m/s^2,
    // so it falls through 1.25 m/s in that shift, and nowhere before.
    let s = common::scenario_edited(
        "../../examples/stops/power-failure-at-speed.conv",
        &[(
            "stop coast { when { front.speed >= 1.5 m/s } }",
            "stop coast { when { front.speed <= 1.25 m/s } }",
        )],
    );
    let planned = conv_model::programme::Programme::from_scenario(&s).expect("plans");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r
        .summary
        .stop
        .as_ref()
        .expect("the condition held: a stop summary");
    let phase = planned.phase_at(stop.at);
    assert!(
        phase.kind.is_shift() && phase.step == 4,
        "held at {} s in {phase:?}, not in the shift to gear 5",
        stop.at
    );
    let front = &r.trace.probes[0];
    let crossing = at_time(&r.trace.time, &front.speed, stop.at);
    assert!(
        (crossing - 1.25).abs() <= 2e-3,
        "probe speed {crossing} m/s at the root"
    );
    // In the written direction: the speed had risen above the limit before,
    // and falls through it here.
    let before = r.trace.time.partition_point(|&t| t < stop.at);
    assert!(front.speed[..before].iter().any(|&v| v > 1.3));
    assert!(
        front.speed[before - 1] > 1.25,
        "{}",
        front.speed[before - 1]
    );
    assert!(r.summary.energy.relative_residual.abs() < 1e-3);
    // The run's own stop verdicts (the file's expectations are for its
    // stop at 1.5 m/s).
    for series in ["stop.at_rest", "stop.reverse_speed", "stop.condition"] {
        let v = r
            .verdicts
            .iter()
            .find(|v| v.series == series)
            .unwrap_or_else(|| panic!("no verdict {series}"));
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_vfd_ramps_a_rigid_level_belt_down_the_sine_with_the_hand_torque() {
    let s = common::load_scenario("tests/scenarios/ramp-rigid-level.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop summary");
    assert_eq!(stop.kind, "ramp");
    // The inputs: 4 m/s, a 10 s sine ramp from the stop at 10 s; the
    // motor turns i_r / r_d radians per metre of belt.
    let (v_0, ramp, at) = (4.0, 10.0, 10.0);
    let (speed, radius) = (4.0, 0.5);
    let metres_per_radian = radius / (RATED_SPEED * radius / speed);
    let mass = rigid_level_moving_mass();
    let resistance = 2000.0;
    let pi = std::f64::consts::PI;
    // Eq. 1 read backwards: v = v_0 (1 + cos(pi tau / T)) / 2, its
    // deceleration pi v_0 / (2 T) sin(pi tau / T). The motor drives every
    // inertia and the belt: T_m = (F_r - M a) r_d / i_r (the belt far
    // above the rest speed, so tanh(v / v_s) = 1; efficiencies of 100 %).
    let head = &r.trace.drives[0];
    let peak_torque = (resistance - mass * pi * v_0 / (2.0 * ramp)) * metres_per_radian;
    let mut checked = 0;
    for (i, &t) in r.trace.time.iter().enumerate() {
        let tau = t - at;
        if !(0.1 * ramp..=0.9 * ramp).contains(&tau) {
            continue;
        }
        let decel = pi * v_0 / (2.0 * ramp) * (pi * tau / ramp).sin();
        let hand = (resistance - mass * decel) * metres_per_radian;
        let torque = head.motor_torque[i];
        assert!(
            (torque - hand).abs() <= 0.01 * peak_torque.abs(),
            "motor torque {torque} N*m at {t} s, by hand {hand} N*m"
        );
        // The belt on the pulley follows the ramp within the speed loop's
        // error, which is about the torque's change over the proportional
        // gain: under 160 N*m / 3000 N*m*s/rad at the motor, 1.4 mm/s at
        // the belt.
        let ramp_speed = v_0 * (1.0 + (pi * tau / ramp).cos()) / 2.0;
        assert!(
            (head.belt_speed[i] - ramp_speed).abs() < 2e-3,
            "belt speed {} m/s at {t} s, ramp {ramp_speed} m/s",
            head.belt_speed[i]
        );
        checked += 1;
    }
    assert!(checked > 700, "{checked} outputs on the ramp");
    let error = stop.ramp.as_ref().expect("a ramp").largest_error.value;
    assert!(error < 2e-3, "largest ramp error {error} m/s");
    // At rest when the mean speed falls to v_s = 0.01 m/s: the ramp's speed
    // is v_s at tau = (T / pi) acos(2 v_s / v_0 - 1); the belt travels the
    // ramp's integral, v_0 T / 2, less the little left below v_s.
    let v_s = 0.01;
    let hand_time = ramp / pi * (2.0 * v_s / v_0 - 1.0).acos();
    let measured = stop.stopping_time.expect("at rest");
    assert!(
        (measured - hand_time).abs() <= 0.01 * hand_time,
        "stopping time {measured} s, by hand {hand_time} s"
    );
    let distance = v_0 * ramp / 2.0;
    assert!(
        (stop.stopping_distance - distance).abs() <= 0.01 * distance,
        "stopping distance {} m, by hand {distance} m",
        stop.stopping_distance
    );
    assert!(stop.reverse_distance < 1e-3, "{stop:?}");
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

#[test]
fn a_ramp_stop_beyond_the_vfd_torque_limit_decelerates_at_the_limit_rate() {
    let s = common::load_scenario("tests/scenarios/ramp-rigid-downhill-limit.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let stop = r.summary.stop.as_ref().expect("a stop");
    let mass = downhill_moving_mass();
    let (speed, radius) = (4.0, 0.5);
    let metres_per_radian = radius / (RATED_SPEED * radius / speed);
    // The load's pull (100 kg/m over a 20 m fall), the resistance, and the
    // VFD's 700 N*m limit at the belt: generating at its limit it holds the
    // belt back with 700 / (r_d / i_r) N, so the belt decelerates at
    // a = (F_lim - G + F_f) / M, not the ramp's up to pi v_0 / (2 T).
    let pull = 100.0 * 9.80665 * 20.0;
    let resistance = 2000.0;
    let limit = 700.0;
    let force = limit / metres_per_radian;
    let a_limit = (force - pull + resistance) / mass;
    let (v_0, ramp, at) = (4.0, 4.0, 32.0);
    let pi = std::f64::consts::PI;
    assert!(pi * v_0 / (2.0 * ramp) > 3.0 * a_limit);
    // The belt follows the ramp until the ramp asks for more than the limit
    // gives, at tau_1 = (T / pi) asin(2 T a / (pi v_0)); from there it
    // decelerates at the limit's rate to the rest speed.
    let tau_1 = ramp / pi * (2.0 * ramp * a_limit / (pi * v_0)).asin();
    let v_1 = v_0 * (1.0 + (pi * tau_1 / ramp).cos()) / 2.0;
    let v_s = 0.01;
    let hand_time = tau_1 + (v_1 - v_s) / a_limit;
    let measured = stop.stopping_time.expect("at rest");
    assert!(
        (measured - hand_time).abs() <= 0.02 * hand_time,
        "stopping time {measured} s, by hand {hand_time} s (a = {a_limit} m/s^2)"
    );
    // On the way the motor is at its generating limit, and the belt's
    // deceleration is the limit's: a straight line of slope -a between 1 s
    // after the stop and 1 s before rest.
    let head = &r.trace.drives[0];
    let window: Vec<usize> = (0..r.trace.time.len())
        .filter(|&i| {
            let t = r.trace.time[i];
            t > at + 1.0 && t < at + measured - 1.0
        })
        .collect();
    assert!(window.len() > 1000);
    for &i in &window {
        let torque = head.motor_torque[i];
        assert!(
            (torque + limit).abs() <= 1e-6 * limit,
            "motor torque {torque} N*m at {} s, limit -{limit} N*m",
            r.trace.time[i]
        );
    }
    let (first, last) = (window[0], *window.last().unwrap());
    let slope = (head.belt_speed[last] - head.belt_speed[first])
        / (r.trace.time[last] - r.trace.time[first]);
    assert!(
        (slope + a_limit).abs() <= 0.02 * a_limit,
        "deceleration {} m/s^2, by hand {a_limit} m/s^2",
        -slope
    );
    // The ramp's largest error: after the ramp's deceleration falls back
    // below the limit's, at tau_2 = T - tau_1, the belt starts to gain on
    // the ramp again, so the gap is widest there.
    let tau_2 = ramp - tau_1;
    let gap = v_1 - a_limit * (tau_2 - tau_1) - v_0 * (1.0 + (pi * tau_2 / ramp).cos()) / 2.0;
    let error = stop.ramp.as_ref().expect("a ramp").largest_error.value;
    assert!(
        (error - gap).abs() <= 0.02 * gap,
        "largest ramp error {error} m/s, by hand {gap} m/s"
    );
    // At rest the limit (27.5 kN at the belt) holds the belt against the
    // pull less the resistance: the run ends at rest, not back.
    assert!(stop.reverse_distance < 1e-3, "{stop:?}");
    let balance = &r.summary.energy;
    assert!(balance.relative_residual.abs() < 1e-3, "{balance:?}");
    for v in r.verdicts.iter().filter(|v| v.series.starts_with("stop.")) {
        assert!(v.passed, "{v:?}");
    }
}

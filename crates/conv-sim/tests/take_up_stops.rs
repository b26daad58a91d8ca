//! Take-up end stops: a gravity carriage whose travel is shorter than the
//! settled travel reaches its stop, is held there, and the stop carries the
//! force the loop statics give for a belt path fixed at the stop. Before the
//! stops were modelled the carriage went on past its travel (the summary
//! only said `travel_exceeded`).

mod common;

use conv_model::{ring, statics};
use conv_sema::scenario::TakeUp;

#[test]
fn a_carriage_held_at_its_stop_carries_the_force_statics_gives() {
    let s = common::load_scenario("tests/scenarios/short-travel.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let TakeUp::Gravity { force, travel, .. } = &s.take_up else {
        panic!("a gravity take-up")
    };
    let (force, travel) = (force.si, travel.si);
    let ring = ring::discretise(&s);
    // Running freely, the settled carriage would take up more belt than the
    // stop allows: it must end at the upper stop.
    let free = statics::running_tensions(&ring, &s.take_up, 0.0);
    let free_travel = statics::take_up_travel(&ring, &s.take_up, &free);
    assert!(free_travel > travel, "{free_travel} m vs {travel} m");
    // Held at +travel, the path is fixed: the node displacements cancel round
    // the ring, so sum T_j / k_j = sum T_rest,j / k_j + 2 travel. The running
    // profile is the free one shifted by a constant (each node's equilibrium
    // fixes only tension differences): T_j = T_tu + (T_free,j - F_t / 2).
    let rest = statics::rest_tensions(&ring, &s.take_up);
    let compliance: f64 = ring.elements.iter().map(|e| 1.0 / e.stiffness).sum();
    let rest_stretch: f64 = rest
        .iter()
        .zip(&ring.elements)
        .map(|(t, e)| t / e.stiffness)
        .sum();
    let profile_stretch: f64 = free
        .iter()
        .zip(&ring.elements)
        .map(|(t, e)| (t - force / 2.0) / e.stiffness)
        .sum();
    let take_up_tension = (rest_stretch + 2.0 * travel - profile_stretch) / compliance;
    // The counterweight presses the carriage onto the upper stop with what
    // the two strands do not carry.
    let expected = force - 2.0 * take_up_tension;
    assert!(expected > 0.0);

    let take_up = r.summary.take_up.as_ref().expect("take-up summary");
    let stops = &take_up.stops;
    assert_eq!(stops.held_at_end, Some(travel), "{stops:?}");
    assert!(take_up.travel_exceeded);
    assert_eq!(stops.hits, 1, "reached once and held: {stops:?}");
    assert_eq!(r.trace.take_up_position.last().copied(), Some(travel));
    assert!(
        r.trace.take_up_position.iter().all(|y| y.abs() <= travel),
        "the carriage never passes its stop"
    );
    assert!(
        (stops.final_force - expected).abs() <= 0.005 * expected,
        "stop force {} N, statics {expected} N",
        stops.final_force
    );
    let series_end = r.trace.take_up_stop_force.last().copied().unwrap_or(0.0);
    assert_eq!(series_end, stops.final_force);
    // The built-in verdict reports the stop force against its limit.
    let verdict = r
        .verdicts
        .iter()
        .find(|v| v.series == "take_up.stop_force")
        .expect("stop verdict");
    assert_eq!(verdict.value, stops.peak_force.value);
    assert!(verdict.passed, "1 MN allowed: {verdict:?}");

    // The impact and the hold keep the energy balance closed and every loss
    // non-negative (the second law is checked at every output by the run).
    let e = &r.summary.energy;
    assert!(e.relative_residual.abs() <= 1e-3, "{e:?}");
    assert!(
        e.events >= 0.0 && e.belt_damping >= 0.0 && e.resistance_work >= 0.0,
        "{e:?}"
    );
}

/// Without a stop force allowed (the default limit 0 N), the same run fails
/// the built-in verdict, deciding value the peak stop force.
#[test]
fn a_carriage_at_its_stop_fails_the_default_verdict() {
    let mut s = common::load_scenario("tests/scenarios/short-travel.conv");
    s.limits.max_take_up_stop_force = common::v(0.0);
    s.simulate.until = common::v(12.0);
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let verdict = r
        .verdicts
        .iter()
        .find(|v| v.series == "take_up.stop_force")
        .expect("stop verdict");
    assert!(!verdict.passed && verdict.value > 0.0, "{verdict:?}");
}

/// examples/variants/short-take-up.conv: the carriage reaches its stop in
/// the acceleration and is let go when the belt runs at speed; it then
/// settles where the free running statics put it (inside its travel).
#[test]
fn the_example_carriage_is_let_go_and_settles_at_the_free_running_travel() {
    let s = common::load_scenario("../../examples/variants/short-take-up.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let TakeUp::Gravity { travel, .. } = &s.take_up else {
        panic!("a gravity take-up")
    };
    let ring = ring::discretise(&s);
    let free = statics::running_tensions(&ring, &s.take_up, 0.0);
    let settled = statics::take_up_travel(&ring, &s.take_up, &free);
    assert!(settled < travel.si, "{settled} m within {} m", travel.si);
    let stops = &r.summary.take_up.as_ref().expect("take-up").stops;
    assert!(stops.hits >= 1 && stops.peak_force.value > 0.0, "{stops:?}");
    assert_eq!(stops.held_at_end, None, "let go: {stops:?}");
    let last = r.trace.take_up_position.last().copied().unwrap_or(f64::NAN);
    assert!(
        (last - settled).abs() <= 0.02 * settled,
        "final travel {last} m, statics {settled} m"
    );
    assert!(r.verdicts.iter().all(|v| v.passed), "{:?}", r.verdicts);
    assert!(r.summary.energy.relative_residual.abs() <= 1e-3);
}

/// A carriage whose travel is exactly where the free running statics settle
/// it: running, the stop force `F_t - 2 T_tu` at `+travel` is zero, so the
/// belt's oscillations about that state hold the carriage and let it go
/// again and again, the force turning back as soon as it is let go. The
/// generator's seed 7231 (tests/generated): there the free root `travel -
/// |y|` started at exactly zero after a release, CVODE set it aside and took
/// it back negative, and the carriage ran out to 11 times its travel. By
/// statics it can end only at its travel (held, or free at the point the free
/// statics give, which is the same); it must never pass it.
#[test]
fn a_carriage_let_go_where_the_force_turns_back_never_passes_its_stop() {
    let mut s = common::load_scenario("../../examples/variants/short-take-up.conv");
    let ring = ring::discretise(&s);
    let free = statics::running_tensions(&ring, &s.take_up, 0.0);
    let settled = statics::take_up_travel(&ring, &s.take_up, &free);
    assert!(settled > 0.0, "{settled} m");
    let TakeUp::Gravity { travel, .. } = &mut s.take_up else {
        panic!("a gravity take-up")
    };
    *travel = common::v(settled);
    s.limits.max_take_up_stop_force = common::v(1e9);
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let worst = r
        .trace
        .take_up_position
        .iter()
        .fold(0.0_f64, |m, y| m.max(y.abs()));
    assert!(
        worst <= settled * (1.0 + 1e-9),
        "the carriage reached {worst} m, its stop is at {settled} m"
    );
    let stops = &r.summary.take_up.as_ref().expect("take-up").stops;
    assert!(stops.hits >= 1, "{stops:?}");
    let last = r.trace.take_up_position.last().copied().unwrap_or(f64::NAN);
    assert!(
        (last - settled).abs() <= 0.02 * settled,
        "final travel {last} m, statics {settled} m"
    );
    let e = &r.summary.energy;
    assert!(e.relative_residual.abs() <= 1e-3 && e.events >= 0.0, "{e:?}");
}

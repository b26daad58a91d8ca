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
/// again and again, the force turning back as soon as it is let go (the
/// situation of the generator's seed 7231, whose own fixture is in
/// tests/generated; this smaller case ran right before the fix too, the
/// state-level test below is the one that pins the fix). By statics it can
/// end only at its travel (held, or free at the point the free statics give,
/// which is the same); it must never pass it.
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
    assert!(
        e.relative_residual.abs() <= 1e-3 && e.events >= 0.0,
        "{e:?}"
    );
}

/// The mechanism of seed 7231 at one state: a carriage held at `+travel`
/// whose strands pull harder than the counterweight (`2 T_tu > F_t`, the
/// stop force negative) is let go at the stop, at rest, where `travel - |y|`
/// is exactly zero. CVODE sets a root function that is zero at the start of
/// an integration aside and takes it back with whatever sign it finds, so
/// the root after the release must be nonzero: by the leaving root of
/// docs/model.md it is `max(0, travel (2 T_tu - F_t) / F_t) > 0`.
#[test]
fn a_carriage_let_go_at_its_stop_has_a_root_that_does_not_start_at_zero() {
    use conv_sim::model::{Model, TakeUpModel};
    let s = common::load_scenario("../../examples/variants/short-take-up.conv");
    let mut model = Model::new(&s).expect("a model");
    let (
        Some((cy, cv)),
        TakeUpModel::Gravity {
            element,
            force,
            travel,
            ..
        },
    ) = (model.layout.carriage, model.take_up)
    else {
        panic!("a gravity carriage")
    };
    let mut y = model.initial_state();
    // At rest the strands carry the counterweight (2 T_tu = F_t); moved out
    // to the stop with the belt still, the take-up element is stretched
    // further by 2 travel, so the strands pull it back off the stop.
    y[cy] = travel;
    y[cv] = 0.0;
    let tension = model.element_tension(&y, element);
    assert!(
        2.0 * tension > force,
        "2 T = {} N, F_t = {force} N",
        2.0 * tension
    );
    model.take_up_stop = Some(travel);
    assert!(
        conv_sim::take_up::root(&model, &y) < 0.0,
        "the release root"
    );
    let (event, energy) = conv_sim::take_up::apply(&mut model, &mut y).expect("an event");
    assert_eq!(
        event,
        conv_sim::take_up::StopEvent::Released { stop: travel }
    );
    assert_eq!(energy, 0.0);
    assert_eq!(y[cy], travel, "let go from the stop");
    let expected = travel * (2.0 * tension - force) / force;
    let root = conv_sim::take_up::root(&model, &y);
    assert!(
        root > 0.0 && (root - expected).abs() <= 1e-12 * expected,
        "root {root} m, expected {expected} m"
    );
    // Moved in (the belt unchanged), the carriage is inside its travel: the
    // ordinary root `travel - |y|` takes over, away from zero.
    y[cy] = 0.5 * travel;
    assert!(conv_sim::take_up::leave_stop_if_inside(&mut model, &y));
    assert_eq!(conv_sim::take_up::root(&model, &y), 0.5 * travel);
}

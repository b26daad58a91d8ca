//! The discretised belt loop against the continuous belt it models: its
//! length, its stiffness readings, its statics and its lowest natural
//! frequencies, each against a value derived by hand, and the order in which
//! the lumped model converges as the units get finer.

mod common;

use common::*;
use conv_model::modal::{belt_modes, belt_modes_held};
use conv_model::ring::{discretise, G};
use conv_model::statics;
use conv_sema::scenario::{BeltElement, End, Location, Per, Spread, TakeUp, Val};
use std::f64::consts::PI;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// Strand length, m.
const L: f64 = 800.0;
/// Belt mass per metre, kg/m.
const MU: f64 = 60.0;
/// EA, N.
const EA: f64 = 2.0e8;

/// A uniform belt: head, a carry strand of `units` units, a massless tail
/// pulley, a return strand of `units` units, both strands `L` long with mass
/// `MU` per metre, EA given per metre, a fixed take-up at the loose side and
/// a drive without inertia (no gearbox, reducer and pulley without inertia),
/// so that the drive pulley node carries no mass either.
fn uniform_belt(units: usize) -> Fixture {
    let mut f = paper_resolved();
    for e in &mut f.s.belt.elements {
        match e {
            BeltElement::Segment(seg) => {
                seg.units = units;
                seg.length = Some(Val::new(L, seg.span));
                seg.mass.si = MU * L;
                seg.load.si = 0.0;
            }
            BeltElement::Pulley(p) => p.mass.si = 0.0,
        }
    }
    f.s.belt.stiffness = Spread {
        value: Val::new(EA, f.span("belt.stiffness")),
        per: Per::Metre,
    };
    f.s.belt.damping = Spread {
        value: Val::new(0.0, f.span("belt.damping")),
        per: Per::Metre,
    };
    f.s.take_up = TakeUp::Fixed {
        span: f.span("take_up"),
        pretension: Val::new(30_000.0, f.span("take_up.force")),
        at: Location {
            element: 2,
            end: End::End,
            span: f.span("take_up.at"),
        },
    };
    let d = &mut f.s.drives[0];
    d.gearbox = None;
    d.clutch = None;
    d.reducer.inertia.si = 0.0;
    d.pulley.inertia.si = 0.0;
    f
}

/// Wave speed of the uniform belt, m/s.
fn wave_speed() -> f64 {
    (EA / MU).sqrt()
}

#[test]
fn the_modelled_loop_is_exactly_as_long_as_the_route() {
    // Two strands of different lengths and unit counts, a tail pulley and a
    // bend segment: the elements must add up to the segments' lengths, and
    // the element next to a pulley is half a unit long.
    let mut f = uniform_belt(7);
    if let BeltElement::Segment(seg) = &mut f.s.belt.elements[2] {
        seg.length = Some(Val::new(1234.5, seg.span));
        seg.units = 13;
    }
    let r = discretise(&f.s);
    let route = L + 1234.5;
    let modelled = r.loop_length().expect("every segment has a length");
    assert!(close(modelled, route, 1e-12), "{modelled} m vs {route} m");
    // Element 0: head -> carry.unit[1], half of a carry unit.
    assert!(close(r.elements[0].length.unwrap(), L / 7.0 / 2.0, 1e-12));
    assert!(close(r.elements[1].length.unwrap(), L / 7.0, 1e-12));
    // Element 7: carry.unit[7] -> tail, half a carry unit; element 8:
    // tail -> return.unit[1], half a return unit.
    assert!(close(r.elements[7].length.unwrap(), L / 14.0, 1e-12));
    assert!(close(r.elements[8].length.unwrap(), 1234.5 / 26.0, 1e-12));
    // Per metre: EA / l per element.
    for e in &r.elements {
        assert!(close(e.stiffness, EA / e.length.unwrap(), 1e-12));
    }
}

#[test]
fn every_reading_of_the_stiffness_spreads_its_compliance_by_length() {
    // Per loop K: the loop's elements in series have compliance 1/K, and each
    // element its share by length (both with and without segment lengths).
    let mut f = uniform_belt(5);
    f.s.belt.stiffness.per = Per::Loop;
    f.s.belt.stiffness.value.si = 1.0e5;
    let r = discretise(&f.s);
    let compliance: f64 = r.elements.iter().map(|e| 1.0 / e.stiffness).sum();
    assert!(close(compliance, 1.0 / 1.0e5, 1e-12));
    for e in &r.elements {
        let share = e.length.unwrap() / (2.0 * L);
        assert!(close(1.0 / e.stiffness, share / 1.0e5, 1e-12));
    }
    for e in &mut f.s.belt.elements {
        if let BeltElement::Segment(seg) = e {
            seg.length = None;
        }
    }
    let r = discretise(&f.s);
    assert!(r.loop_length().is_none());
    let compliance: f64 = r.elements.iter().map(|e| 1.0 / e.stiffness).sum();
    assert!(close(compliance, 1.0 / 1.0e5, 1e-12));
    // Without lengths every unit counts as equally long: 10 units, so an
    // element between two units is 10 K and one next to a pulley 20 K.
    assert!(close(r.elements[0].stiffness, 20.0 * 1.0e5, 1e-12));
    assert!(close(r.elements[1].stiffness, 10.0 * 1.0e5, 1e-12));
    // Per unit k: an element between two units is one unit, k; an element
    // next to a pulley half a unit, 2 k.
    f.s.belt.stiffness.per = Per::Unit;
    let r = discretise(&f.s);
    assert!(close(r.elements[0].stiffness, 2.0e5, 1e-12));
    assert!(close(r.elements[1].stiffness, 1.0e5, 1e-12));
}

#[test]
fn settled_gravity_take_up_travel_follows_from_the_strand_tensions() {
    // A gravity take-up at the loose side holds it at F_t/2 at rest and
    // running; the carriage takes up the loop's extra stretch. Running,
    // walking upstream from the loose side the tension grows linearly by
    // the return strand's resistance R_r up to the tail, then by R_c along
    // the carry strand, so 2 y = (L R_r / 2 + L (R_r + R_c / 2)) / EA. With
    // the resistance shared by moving mass and equal strands,
    // R_r = R_c = F / 2 and y = L F / (2 EA). The lumped loop gives it for
    // any number of units: the tension is constant over each element and
    // equals the continuous tension at the element's midpoint.
    for units in [2, 5, 10, 40] {
        let mut f = uniform_belt(units);
        f.s.take_up = TakeUp::Gravity {
            span: f.span("take_up"),
            force: Val::new(60_000.0, f.span("take_up.force")),
            mass: Val::new(2_000.0, f.span("take_up.mass")),
            travel: Val::new(f64::INFINITY, f.span("take_up.travel")),
            at: f.s.take_up.at(),
        };
        let resistance = 50_819.0;
        let expected = L * resistance / (2.0 * EA);
        let r = discretise(&f.s);
        let running = statics::running_tensions(&r, &f.s.take_up, 0.0);
        let y = statics::take_up_travel(&r, &f.s.take_up, &running);
        assert!(
            close(y, expected, 1e-10),
            "{units} units: travel {y} m vs statics {expected} m"
        );
        // The loose side stays at F_t / 2 and the tight side is F_t/2 + F.
        assert!(close(*running.last().unwrap(), 30_000.0, 1e-12));
        assert!(close(running[0], 30_000.0 + resistance, 1e-12));
    }
}

#[test]
fn lowest_mode_of_a_uniform_loop_converges_at_second_order() {
    // Drive without inertia and a fixed take-up: the belt is a free ring of
    // length 2 L, whose lowest elastic mode is w = 2 pi c / (2 L),
    // c = sqrt(EA / mu). The observed order of the lumped model's error,
    // log2(e(N) / e(2 N)), must be about 2.
    let exact = 2.0 * PI * wave_speed() / (2.0 * L);
    let error = |units: usize| {
        let f = uniform_belt(units);
        let r = discretise(&f.s);
        let w = belt_modes(&f.s, &r).omegas[0];
        (w - exact).abs() / exact
    };
    let errors: Vec<f64> = [4, 8, 16, 32].iter().map(|&n| error(n)).collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(order >= 1.8, "observed order {order} (errors {errors:?})");
    }
    assert!(errors[3] < 1e-3, "{errors:?}");
}

#[test]
fn held_drive_gives_the_fixed_end_chain() {
    // Drive pulley held and a fixed take-up: the loop is a chain of M = 2 N
    // equal masses m = mu l (l = 2 L / M) fixed at both ends, with springs
    // k = EA / l between units and 2 k (half a unit) at the ends; the massless
    // tail pulley joins its two half-unit elements into one unit. Its modes
    // are u_i = sin(j pi (i - 1/2) / M), w_j = 2 sqrt(k / m) sin(j pi / (2 M)),
    // tending to the fixed-fixed string's pi c / (2 L).
    for units in [3, 10] {
        let f = uniform_belt(units);
        let r = discretise(&f.s);
        let modes = belt_modes_held(&f.s, &r);
        let m_count = 2 * units;
        let l = 2.0 * L / m_count as f64;
        let (k, m) = (EA / l, MU * l);
        for j in 1..=3 {
            let w = 2.0 * (k / m).sqrt() * (j as f64 * PI / (2.0 * m_count as f64)).sin();
            assert!(
                close(modes.omegas[j - 1], w, 1e-9),
                "{units} units, mode {j}: {} vs {w}",
                modes.omegas[j - 1]
            );
        }
        // Held, the period is twice the free ring's: a fixed-fixed string of
        // length 2 L against a free ring of the same length.
        let free = belt_modes(&f.s, &r).fundamental_period().unwrap();
        let held = modes.fundamental_period().unwrap();
        assert!(held > free, "{held} s vs {free} s");
        let string = 2.0 * PI / (PI * wave_speed() / (2.0 * L));
        assert!(close(held, string, 0.02), "{held} s vs {string} s");
    }
}

#[test]
fn idler_rolls_add_inertia_and_resistance_share_but_no_lift() {
    // An overland conveyor of 1.8 km rising 5 degrees toward the head:
    // 45 kg/m of belt and load on the carry strand and 10 kg/m of idler
    // rolls (reduced to the belt) on each strand. The lift is the weight of
    // what travels, m g sin(delta) L; the rolls turn in place. Written into
    // `mass` (the old reading) they would add 10/45 = 22 % to the carry
    // strand's false lift.
    let mut f = uniform_belt(12);
    let length = 1800.0;
    let rise = length * 5.0_f64.to_radians().sin();
    for e in &mut f.s.belt.elements {
        if let BeltElement::Segment(seg) = e {
            seg.length = Some(Val::new(length, seg.span));
            seg.idler_mass.si = 10.0 * length;
            if seg.name == "carry" {
                seg.mass.si = 20.0 * length;
                seg.load.si = 25.0 * length;
                seg.lift.si = -rise;
            } else {
                seg.mass.si = 20.0 * length;
                seg.load.si = 0.0;
                seg.lift.si = rise;
            }
        }
    }
    let r = discretise(&f.s);
    let lift: f64 = r.nodes.iter().map(|n| n.gravity_force).sum();
    let expected = (45.0 - 20.0) * length * G * rise / length;
    assert!(close(lift, expected, 1e-12), "{lift} N vs {expected} N");
    // Inertia: every mass turns at belt speed.
    let inertia: f64 = r.nodes.iter().map(|n| n.mass).sum();
    assert!(close(inertia, (45.0 + 10.0 + 20.0 + 10.0) * length, 1e-12));
    assert!(close(f.s.belt.total_mass(), inertia, 1e-12));
    // Resistance by moving mass, idler rolls included: 55 of 85 kg/m on the
    // carry strand.
    let carry: f64 = r.nodes[1..=12].iter().map(|n| n.resistance).sum();
    assert!(close(carry, 50_819.0 * 55.0 / 85.0, 1e-12));
}

//! The loop's statics against the simulator's settled state: the take-up
//! travel and the running tensions a long settled run ends with, derived by
//! hand from the node balances (docs/model.md, section 5), and the same
//! tensions from `conv_model::statics`, the formula the design checks use.

mod common;

use common::*;
use conv_model::{ring, statics};
use conv_sema::scenario::*;

/// Strand length, m.
const L: f64 = 1000.0;
/// EA of the belt, N: the per-loop stiffness of the small conveyor
/// (812,500 N/m for the 2 L loop) written per metre.
const EA: f64 = 812_500.0 * 2.0 * L;
/// Units per strand.
const UNITS: usize = 10;

/// The small conveyor (`small_scenario`) with strands of length `L`, `UNITS`
/// units each and the belt's stiffness and damping per metre.
fn measured_belt(until: f64) -> Scenario {
    let mut s = small_scenario(until);
    s.belt = paper_belt(81_250.0, UNITS);
    for e in &mut s.belt.elements {
        if let BeltElement::Segment(seg) = e {
            seg.length = Some(v(L));
        }
    }
    s.belt.stiffness = Spread {
        value: v(EA),
        per: Per::Metre,
    };
    s.belt.damping = Spread {
        value: v(11_928.0 * 10.0 * 2.0 * L),
        per: Per::Metre,
    };
    s.probes = vec![probe("front", 0, 1)];
    s
}

fn run(s: &Scenario) -> conv_sim::SimResult {
    conv_sim::simulate(s, &mut |_| {}).expect("simulation runs")
}

/// Resistance of the carry and the return strand, N: the paper's 50,819 N
/// shared by moving mass (carry 79,695 + 109,368 kg, return 57,876 kg).
fn strand_resistances() -> (f64, f64) {
    let (carry, ret) = (79_695.0 + 109_368.0, 57_876.0);
    let f = 50_819.0;
    (f * carry / (carry + ret), f * ret / (carry + ret))
}

#[test]
fn settled_gravity_take_up_travel_is_the_loops_extra_stretch() {
    // The take-up holds the loose side (the element onto the head) at F_t/2,
    // at rest and running, so the carriage takes up the whole extra stretch
    // of the loop: 2 y = int (T_run(s) - T_rest(s)) / EA ds. At rest the
    // level loop is at F_t/2 everywhere. Running, walking upstream from the
    // loose side the tension grows linearly by the return strand's R_r up to
    // the tail, and then by the carry strand's R_c up to the head. So
    // int dT ds = L R_r / 2 + L (R_r + R_c / 2) and
    // y = L (1.5 R_r + 0.5 R_c) / (2 EA).
    let (r_c, r_r) = strand_resistances();
    let expected = L * (1.5 * r_r + 0.5 * r_c) / (2.0 * EA);
    let r = run(&measured_belt(60.0));
    let y = *r.trace.take_up_position.last().expect("a gravity take-up");
    assert!(
        (y - expected).abs() < 2e-3 * expected,
        "take-up travel {y} m vs statics {expected} m"
    );
}

#[test]
fn settled_fixed_take_up_loses_loose_side_tension() {
    // A fixed take-up keeps the loop's path length: the sum of the element
    // extensions is what the pretension P made it at rest, so the mean
    // tension over the loop (all elements have the same EA) stays P. Running,
    // the tension profile above the loose side F_2 is the one of the
    // gravity case: its mean over the two equal strands is
    // (R_r / 2 + R_r + R_c / 2) / 2 = 0.75 R_r + 0.25 R_c, so
    // F_2 = P - 0.75 R_r - 0.25 R_c.
    let pretension = 40_000.0;
    let mut s = measured_belt(60.0);
    s.take_up = TakeUp::Fixed {
        span: Default::default(),
        pretension: v(pretension),
        at: s.take_up.at(),
    };
    let (r_c, r_r) = strand_resistances();
    let by_hand = pretension - 0.75 * r_r - 0.25 * r_c;
    // The loop statics the design checks read give the same value.
    let ring = ring::discretise(&s);
    let tensions = statics::running_tensions(&ring, &s.take_up, 0.0);
    let from_statics = *tensions.last().expect("elements");
    assert!(
        (from_statics - by_hand).abs() < 1e-9 * pretension,
        "statics {from_statics} N vs by hand {by_hand} N"
    );
    let r = run(&s);
    let d = &r.trace.drives[0];
    let loose = *d.loose_tension.last().expect("outputs");
    let tight = *d.tight_tension.last().expect("outputs");
    assert!(
        (loose - by_hand).abs() < 2e-3 * pretension,
        "settled loose side {loose} N vs statics {by_hand} N"
    );
    assert!(
        (tight - (by_hand + r_c + r_r)).abs() < 2e-3 * pretension,
        "settled tight side {tight} N"
    );
}

#[test]
fn idler_rolls_turn_with_the_belt_but_are_not_lifted() {
    // The tail sits 20 m below the head: the carry strand (listed head to
    // tail) has lift -20 m and its belt climbs towards the head, the return
    // strand (tail to head) has lift +20 m and its belt runs down to the
    // tail. The carry strand also has idler rolls whose reduced mass is
    // 30,000 kg. Settled, the drive force balances the resistance and the
    // lift of what travels: F_1 - F_2 = F_f + g (20 m / L) (m_carry -
    // m_return) with m the belt and load only; the rolls turn in place. The
    // energy balance closes with the rolls' kinetic energy.
    let mut s = measured_belt(60.0);
    let lift = 20.0;
    for e in &mut s.belt.elements {
        if let BeltElement::Segment(seg) = e {
            if seg.name == "carry" {
                seg.lift = v(-lift);
                seg.idler_mass = v(30_000.0);
            } else {
                seg.lift = v(lift);
            }
        }
    }
    let (m_carry, m_return) = (79_695.0 + 109_368.0, 57_876.0);
    let expected = 50_819.0 + ring::G * lift / L * (m_carry - m_return);
    let r = run(&s);
    let d = &r.trace.drives[0];
    let drive_force = d.tight_tension.last().unwrap() - d.loose_tension.last().unwrap();
    assert!(
        (drive_force - expected).abs() < 2e-3 * expected,
        "F1 - F2 = {drive_force} N vs {expected} N"
    );
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() < 1e-3,
        "energy residual {} of {} J",
        e.residual,
        e.motor_work
    );
}

//! The synchroniser (docs/model.md, section 4): a coupling of the input shaft
//! and the output side over `engage_gear`, then a plastic impact of what slip
//! is left, which conserves the angular momentum about the output shaft; it
//! never creates energy. Before, it set the input
//! shaft to the new synchronous speed with the output side held, and an input
//! shaft that had slowed in neutral below that speed was given energy from
//! nowhere (issue 7, generated seeds 7024 and 7071: "event energy negative").

mod common;

use conv_model::drive::DriveParams;
use conv_model::programme::PhaseKind;
use conv_sim::synchroniser::impact;

#[test]
fn impact_conserves_momentum_and_dissipates_the_relative_motion() {
    // J_i = 0.5 kg*m^2 at 10 rad/s, J_out = 3 kg*m^2 at 20 rad/s, i_g = 2:
    // the input shaft is slower than its synchronous speed 40 rad/s.
    // Momentum about the output shaft: 0.5 * 2 * 10 + 3 * 20 = 70 N*m*s over
    // J_i i_g^2 + J_out = 2 + 3 = 5 kg*m^2 gives w_o' = 14 rad/s, w_i' = 28.
    // Kinetic energy 25 + 600 = 625 J before, 0.5 * 0.5 * 28^2 + 0.5 * 3 *
    // 14^2 = 196 + 294 = 490 J after: 135 J lost, which is also
    // 1/2 (2 * 3 / 5) (10/2 - 20)^2 = 0.6 * 225.
    let jump = impact(0.5, 3.0, 2.0, 10.0, 20.0);
    assert!((jump.output_speed - 14.0).abs() < 1e-12, "{jump:?}");
    assert!((jump.input_speed - 28.0).abs() < 1e-12, "{jump:?}");
    assert!((jump.energy - 135.0).abs() < 1e-9, "{jump:?}");
    // The input shaft faster than synchronous (a downshift-like case): 0.5 *
    // 2 * 60 + 3 * 20 = 120 over 5 gives 24 rad/s; energy 1/2 * 1.2 * (30 -
    // 20)^2 = 60 J, again lost, not gained.
    let jump = impact(0.5, 3.0, 2.0, 60.0, 20.0);
    assert!((jump.output_speed - 24.0).abs() < 1e-12, "{jump:?}");
    assert!((jump.input_speed - 48.0).abs() < 1e-12, "{jump:?}");
    assert!((jump.energy - 60.0).abs() < 1e-9, "{jump:?}");
    // Already synchronous: nothing moves, nothing is lost.
    let jump = impact(0.5, 3.0, 2.0, 40.0, 20.0);
    assert_eq!(jump.output_speed, 20.0);
    assert_eq!(jump.energy, 0.0);
}

#[test]
fn a_long_neutral_with_the_input_shaft_run_down_gives_no_energy_from_the_synchroniser() {
    // The input shaft's drag (1 N*m*s/rad on 0.1 kg*m^2) stops it within the
    // 2 s neutral; the synchroniser then has to bring it up to the new gear's
    // speed. Before the fix the run stopped with conv::sim::second_law (the
    // event energy negative at the first close_gap).
    let s = common::load_scenario("tests/scenarios/level-450m-amt4-long-neutral.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("the run completes");
    let e = &r.summary.energy;
    assert!(e.events >= 0.0, "event energy {} J", e.events);
    let gross = e.motor_work.abs() + e.events.abs();
    assert!(
        e.residual.abs() <= 1e-4 * gross,
        "energy residual {} J of {} J",
        e.residual,
        gross
    );
    // The synchroniser works over `engage_gear` (docs/model.md,
    // "Synchroniser"): when the gear is engaged at the close_gap entry, the
    // input shaft turns with the new gear and the output side hardly jumps -
    // the plastic impact only removes the remainder of at most e^-6 of the
    // slip. Before the coupling, the whole slip was removed by the impact
    // and the output speed jumped by up to twice its value.
    let params = DriveParams::from_scenario(&s.drives[0]).expect("drive");
    let (ji, jout) = (params.gearbox.input_inertia, params.output_side_inertia());
    let t = &r.trace;
    let d = &t.drives[0];
    let mut checked = 0;
    for i in 1..t.len() {
        if t.phase[i] != PhaseKind::CloseGap || t.phase[i - 1] == PhaseKind::CloseGap {
            continue;
        }
        let ratio = params.gearbox.ratios[t.gear[i] as usize - 1];
        let input_before = d.motor_speed[i - 1] - d.clutch_slip[i - 1];
        let slip_before = input_before - ratio * d.output_speed[i - 1];
        let input_after = d.motor_speed[i] - d.clutch_slip[i];
        assert!(
            (input_after - ratio * d.output_speed[i]).abs() <= 1e-6 * input_after.abs() + 1e-9,
            "at {} s the input shaft is not synchronous",
            t.time[i]
        );
        // What an impact of the slip left at the last output of engage_gear
        // would move the output side by: small, because that slip is.
        let remainder = impact(ji, jout, ratio, input_before, d.output_speed[i - 1]);
        let jump = (remainder.output_speed - d.output_speed[i - 1]).abs();
        assert!(
            jump <= 0.05 * d.output_speed[i - 1].abs() + 1e-6,
            "at {} s the synchroniser left a slip of {slip_before} rad/s for the impact (output jump {jump} rad/s)",
            t.time[i]
        );
        checked += 1;
    }
    assert_eq!(checked, 3, "three shifts, three synchronised gears");
}

//! The paper's dynamics against the rigid limit: a stiffness sweep
//! (docs/validation.md).

mod common;

#[test]
fn gear_1_peak_tension_approaches_the_rigid_belt_value() {
    // Quasi-static front tension at gear 1's plateau for a rigid belt:
    // loose side + F_f + m_b a_max (Li & Li 2022, section 4.2).
    let a_max = 1485.0 * common::RPM / (14.28 * 10.0) * 0.5 / 3.0;
    let rigid = 66_540.0 / 2.0 + 50_819.0 + 249_571.0 * a_max;
    let mut peaks = Vec::new();
    for factor in [1.0, 10.0, 100.0] {
        let mut s = common::li2022_scenario();
        s.belt.stiffness.value.si *= factor;
        let r = conv_sim::simulate(&s, &mut |_| {}).unwrap();
        let front = r.summary.gears[0]
            .peak_tensions
            .iter()
            .find(|p| p.name == "front.tension")
            .unwrap()
            .value;
        peaks.push(front);
    }
    // The elastic belt overshoots; stiffening it brings the peak down
    // towards the rigid value.
    assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
    assert!(peaks[0] > 1.15 * rigid, "{peaks:?} vs {rigid}");
    assert!(
        (peaks[2] - rigid).abs() < 0.1 * rigid,
        "{peaks:?} vs {rigid}"
    );
}

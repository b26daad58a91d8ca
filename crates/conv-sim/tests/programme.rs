//! The paper's start programme as a timeline (Li & Li 2022, section 4.1).

mod common;

use conv_model::programme::{PhaseKind, Programme};

#[test]
fn paper_timeline() {
    let s = common::li2022_scenario();
    let p = Programme::from_scenario(&s).unwrap();
    // Ramps 46 s, holds 5 + 7 * 3 s, seven shifts of 0.9 s.
    assert!((p.end_of_start - 78.3).abs() < 1e-9, "{}", p.end_of_start);
    assert_eq!(p.steps.len(), 8);
    let designed = [0.54, 0.73, 0.99, 1.32, 1.78, 2.38, 3.20, 4.32];
    for (plan, d) in p.steps.iter().zip(designed) {
        assert!(
            (plan.designed_speed - d).abs() < 0.006,
            "{} vs {d}",
            plan.designed_speed
        );
    }
    // Gear 1: 0.5445 m/s in 4 s gives a_max = v / (0.75 T) = 0.18 m/s^2.
    assert!((p.steps[0].a_max - 0.5445 / 3.0).abs() < 1e-3);
    // Every step gains its designed speed.
    assert!((p.speed(p.end_of_start) - p.steps[7].designed_speed).abs() < 1e-9);
    let shifts = p
        .phases
        .iter()
        .filter(|ph| ph.kind == PhaseKind::Release)
        .count();
    assert_eq!(shifts, 7);
    // Neutral decouples; the new gear is in from close_gap on.
    let neutral = p
        .phases
        .iter()
        .find(|ph| ph.kind == PhaseKind::Neutral)
        .unwrap();
    assert_eq!(neutral.gear, None);
    let close = p
        .phases
        .iter()
        .find(|ph| ph.kind == PhaseKind::CloseGap)
        .unwrap();
    assert_eq!(close.gear, Some(1));
    assert_eq!(p.phase_at(80.0).kind, PhaseKind::Run);
    assert_eq!(p.phase_at(0.0).kind, PhaseKind::Ramp);
    assert_eq!(p.phase_at(4.5).kind, PhaseKind::Hold);
    // Phases tile the run without gaps.
    for w in p.phases.windows(2) {
        assert!((w[0].end - w[1].start).abs() < 1e-12);
    }
    assert!((p.phases.last().unwrap().end - 83.3).abs() < 1e-9);
}

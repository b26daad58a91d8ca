//! Scenarios built by hand for the simulator's tests: the paper's conveyor
//! (Li & Li 2022, section 4.1 and table 2, with the readings of docs/model.md section 8 that
//! docs/model.md documents) and a small conveyor for fast physics checks.

#![allow(dead_code)]

use conv_sema::scenario::*;
use conv_syntax::ast::Compare;
use conv_syntax::Span;

pub const RPM: f64 = std::f64::consts::PI / 30.0;

pub fn v(si: f64) -> Val {
    Val::new(si, Span::default())
}

fn sp() -> Span {
    Span::default()
}

pub fn paper_motor() -> Motor {
    Motor::Induction(InductionMotor {
        span: sp(),
        synchronous_speed: v(1500.0 * RPM),
        rated_speed: v(1485.0 * RPM),
        breakdown_torque: v(4456.67),
        critical_slip: v(0.0416),
        rotor_inertia: v(0.0),
        rated_power: Some(v(300e3)),
    })
}

pub fn shift_timing() -> ShiftTiming {
    ShiftTiming {
        span: sp(),
        release: v(0.1),
        open: v(0.1),
        neutral: v(0.1),
        select: v(0.1),
        engage_gear: v(0.2),
        close_gap: v(0.1),
        touch: v(0.2),
    }
}

pub fn paper_gearbox(damping: f64) -> Gearbox {
    Gearbox {
        span: sp(),
        input_inertia: v(0.135),
        output_inertia: v(10.0),
        input_damping: v(damping),
        output_damping: v(damping),
        efficiency: v(1.0),
        gears: [14.28, 10.62, 7.87, 5.87, 4.375, 3.26, 2.43, 1.8]
            .iter()
            .map(|&g| v(g))
            .collect(),
        gears_span: sp(),
        shift: shift_timing(),
    }
}

pub fn drive(
    motor: Motor,
    clutch: Option<Clutch>,
    gearbox: Option<Gearbox>,
    friction: f64,
) -> Drive {
    Drive {
        name: "head".into(),
        span: sp(),
        at: DriveLocation::Head,
        motor,
        clutch,
        gearbox,
        reducer: Reducer {
            span: sp(),
            ratio: v(10.0),
            inertia: v(31.5),
            efficiency: v(1.0),
        },
        pulley: DrivePulley {
            span: sp(),
            radius: v(0.5),
            wrap: v(std::f64::consts::PI),
            friction: v(friction),
            inertia: v(0.0),
            creep_speed: v(1e-3),
        },
        start_delay: v(0.0),
        follows: None,
        flywheels: Vec::new(),
        holdback: None,
        trip: None,
    }
}

pub fn segment(name: &str, mass: f64, load: f64, units: usize) -> BeltElement {
    BeltElement::Segment(Segment {
        name: name.into(),
        span: sp(),
        mass: v(mass),
        load: v(load),
        idler_mass: v(0.0),
        units,
        units_span: sp(),
        length: None,
        lift: v(0.0),
        resistance: None,
        load_per_metre: None,
        idlers: None,
        special_resistance: v(0.0),
        concave_radius: None,
    })
}

pub fn pulley(name: &str, mass: f64) -> BeltElement {
    BeltElement::Pulley(LoopPulley {
        name: name.into(),
        span: sp(),
        mass: v(mass),
    })
}

/// The paper's belt: 10 carry and 10 return units, the tail pulley,
/// k_b and C_b per loop.
pub fn paper_belt(stiffness: f64, units: usize) -> Belt {
    Belt {
        span: sp(),
        elements: vec![
            segment("carry", 79_695.0, 109_368.0, units),
            pulley("tail", 2632.0),
            segment("return", 57_876.0, 0.0, units),
        ],
        stiffness: Spread {
            value: v(stiffness),
            per: Per::Loop,
        },
        damping: Spread {
            value: v(11_928.0),
            per: Per::Loop,
        },
        resistance: Some(v(50_819.0)),
        resistance_smoothing: v(0.01),
        slack_smoothing: None,
        width: None,
        rated_strength: None,
        class: None,
        din22101: None,
        breakaway: None,
    }
}

/// Gravity take-up at the end of the return strand (the loose side).
pub fn gravity_take_up(force: f64) -> TakeUp {
    TakeUp::Gravity {
        span: sp(),
        force: v(force),
        mass: v(3000.0),
        travel: v(2.0),
        at: Location {
            element: 2,
            end: End::End,
            span: sp(),
        },
    }
}

pub fn paper_programme() -> Start {
    let ramps = [4.0, 4.0, 4.0, 4.0, 6.0, 6.0, 8.0, 10.0];
    Start::Segmented(Segmented {
        span: sp(),
        gears: ramps
            .iter()
            .enumerate()
            .map(|(k, &ramp)| GearStep {
                gear: k + 1,
                span: sp(),
                ramp: v(ramp),
                hold: v(if k == 0 { 5.0 } else { 3.0 }),
                a_max: None,
            })
            .collect(),
        feedback_gain: v(1.0),
    })
}

pub fn simulate_block(until: f64, output_every: f64) -> Simulate {
    Simulate {
        span: sp(),
        until: v(until),
        output_every: v(output_every),
        rtol: v(1e-6),
        atol: v(1e-6),
        max_step: v(0.0),
    }
}

pub fn limits() -> Limits {
    Limits {
        max_acceleration: v(0.3),
        min_slip_margin: v(1.0),
        min_ramp_periods: v(3.0),
        max_drag_fraction: v(0.2),
        max_carry_slack_time: v(0.0),
        max_take_up_stop_force: v(0.0),
        min_safety_factor: None,
        min_safety_factor_start: None,
        max_sag_ratio: v(0.01),
        max_sag_ratio_start: v(0.02),
    }
}

pub fn probe(name: &str, element: usize, unit: usize) -> Probe {
    Probe {
        name: name.into(),
        span: sp(),
        target: ProbeTarget::Unit { element, unit },
    }
}

/// The paper's start: 78.3 s of programme plus 5 s of run. Shaft damping
/// 0.03 N*m*s/rad, pulley mu 0.35, clutch capacity = motor breakdown torque,
/// no rotor inertia (as `examples/li2022/amt-8-gear.conv`, but with the
/// rubber-lagging friction the brief asks for).
pub fn li2022_scenario() -> Scenario {
    Scenario {
        name: "li2022-amt-8-gear".into(),
        title: None,
        span: sp(),
        drives: vec![drive(
            paper_motor(),
            Some(Clutch::TorqueControlled {
                span: sp(),
                capacity: v(4456.67),
            }),
            Some(paper_gearbox(0.03)),
            // mu: the pulley grips through the whole start (the rigid-pulley
            // run needed 0.54), so the belt's dynamics are the paper's, whose
            // model keeps the belt on the pulley; slip: tests/pulley_slip.rs.
            0.6,
        )],
        belt: paper_belt(81_250.0, 10),
        take_up: gravity_take_up(66_540.0),
        start: paper_programme(),
        stop: None,
        simulate: simulate_block(78.3 + 5.0, 0.01),
        limits: limits(),
        probes: vec![probe("front", 0, 1), probe("rear", 0, 10)],
        expectations: vec![
            Expectation {
                span: sp(),
                text: "final(front.speed)".into(),
                aggregate: Aggregate::Final,
                signal: Signal::Probe {
                    probe: 0,
                    quantity: ProbeQuantity::Speed,
                },
                compare: Compare::Eq,
                value: v(4.32),
                tolerance: Some(v(0.0432)),
            },
            Expectation {
                span: sp(),
                text: "max(belt.acceleration)".into(),
                aggregate: Aggregate::Max,
                signal: Signal::Belt(ProbeQuantity::Acceleration),
                compare: Compare::Le,
                value: v(0.3),
                tolerance: None,
            },
        ],
    }
}

/// A small conveyor for fast physics checks: 3 + 3 units, one gear, a short
/// segmented start, long enough afterwards to settle.
pub fn small_scenario(until: f64) -> Scenario {
    let mut gearbox = paper_gearbox(0.03);
    gearbox.gears = vec![v(14.28), v(7.87)];
    Scenario {
        name: "small".into(),
        title: None,
        span: sp(),
        drives: vec![drive(
            paper_motor(),
            Some(Clutch::TorqueControlled {
                span: sp(),
                capacity: v(4456.67),
            }),
            Some(gearbox),
            // mu: the pulley grips (least margin 1.5); at 0.45 its gear-1
            // start slips briefly (margin 0.96), which these tests are not about.
            0.6,
        )],
        belt: paper_belt(81_250.0 * 10.0, 3),
        take_up: gravity_take_up(66_540.0),
        start: Start::Segmented(Segmented {
            span: sp(),
            gears: vec![
                GearStep {
                    gear: 1,
                    span: sp(),
                    ramp: v(4.0),
                    hold: v(3.0),
                    a_max: None,
                },
                GearStep {
                    gear: 2,
                    span: sp(),
                    ramp: v(4.0),
                    hold: v(3.0),
                    a_max: None,
                },
            ],
            feedback_gain: v(1.0),
        }),
        stop: None,
        simulate: simulate_block(until, 0.01),
        limits: limits(),
        probes: vec![probe("front", 0, 1), probe("rear", 0, 3)],
        expectations: Vec::new(),
    }
}

/// A scenario file of this crate (`tests/scenarios/...`), through the real
/// front end; panics with the diagnostics if it does not lower.
pub fn load_scenario(relative: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    let checked = conv_sema::check_file(&path).expect("scenario readable");
    checked
        .scenario
        .unwrap_or_else(|| panic!("scenario does not lower: {:#?}", checked.diagnostics))
}

/// `relative` (a scenario of this crate) with each `(from, to)` replaced,
/// through the real front end.
pub fn scenario_edited(relative: &str, edits: &[(&str, &str)]) -> conv_sema::scenario::Scenario {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(dir.join(relative)).expect("readable");
    for (from, to) in edits {
        assert!(text.contains(from), "{relative} has no `{from}`");
        text = text.replace(from, to);
    }
    // One file per edit: the tests run in parallel.
    static EDITS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let edit = EDITS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(relative.replace('/', "_"))
        .with_extension(format!("edited-{edit}.conv"));
    std::fs::write(&path, text).expect("writable");
    let checked = conv_sema::check_file(&path).expect("readable");
    checked
        .scenario
        .unwrap_or_else(|| panic!("does not lower: {:#?}", checked.diagnostics))
}

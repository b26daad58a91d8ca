//! Scenarios for the design-check tests, built in Rust with one distinct
//! dummy span per input so that a test can assert which input a diagnostic
//! points at.
//!
//! `paper(..)` is the conveyor of Li & Li (2022) (Li & Li 2022, section 4.1 and table 2):
//! table 2's parameters, eta = 1, the eight-gear programme of section 7. The
//! paper gives m_p only as the total of all pulleys, so it sits on the tail
//! pulley; the loop has 22 nodes (head, 10 carry units, tail, 10 return units)
//! and so 22 elements, like the paper's lumped model (Li & Li 2022, section 4.1: ten units per strand). k_b and
//! C_b are whole-loop values (docs/model.md section 8). The gravity take-up sits
//! on the loose side next to the head; its moving mass is the counterweight
//! F_t / g, since a gravity take-up's force is its counterweight's weight.
//! Inputs the paper does not give and no static check reads (the clutch's
//! capacity, the carriage's travel, the motor rotor's inertia behind the
//! clutch) are infinite or zero so that a check that did read them would show
//! it at once.

#![allow(dead_code)]

use conv_model::ring::G;
use conv_sema::scenario::*;
use conv_syntax::{FileId, Span};
use std::collections::HashMap;
use std::f64::consts::PI;

pub const RPM: f64 = 2.0 * PI / 60.0;

/// 5 N*m/rpm, the paper's printed C_i and C_o, in N*m*s/rad.
pub const PRINTED_DAMPING: f64 = 5.0 / RPM;
/// The project's resolved reading of C_i and C_o, N*m*s/rad.
pub const RESOLVED_DAMPING: f64 = 0.03;

pub const GEARS: [f64; 8] = [14.28, 10.62, 7.87, 5.87, 4.375, 3.26, 2.43, 1.8];
pub const RAMPS: [f64; 8] = [4.0, 4.0, 4.0, 4.0, 6.0, 6.0, 8.0, 10.0];
pub const HOLDS: [f64; 8] = [5.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0];

/// A scenario and the span of every input, by name.
pub struct Fixture {
    pub s: Scenario,
    spans: HashMap<String, Span>,
}

impl Fixture {
    pub fn span(&self, name: &str) -> Span {
        *self
            .spans
            .get(name)
            .unwrap_or_else(|| panic!("no input named {name}"))
    }

    /// The name of the input at `span`, for readable assertion failures.
    pub fn name_of(&self, span: Span) -> String {
        self.spans
            .iter()
            .find(|(_, s)| **s == span)
            .map_or_else(|| format!("{span:?}"), |(n, _)| n.clone())
    }
}

/// Hands out distinct spans.
struct Spanner {
    next: usize,
    spans: HashMap<String, Span>,
}

impl Spanner {
    fn at(&mut self, name: &str) -> Span {
        let span = Span::new(FileId(0), self.next, self.next + 3);
        self.next += 4;
        assert!(
            self.spans.insert(name.to_string(), span).is_none(),
            "{name} twice"
        );
        span
    }

    fn val(&mut self, name: &str, si: f64) -> Val {
        Val::new(si, self.at(name))
    }
}

/// The paper's conveyor with input/output damping `damping` (N*m*s/rad) and
/// pulley friction `mu`.
pub fn paper(damping: f64, mu: f64) -> Fixture {
    let mut sp = Spanner {
        next: 0,
        spans: HashMap::new(),
    };
    let motor = Motor::Induction(InductionMotor {
        span: sp.at("motor"),
        synchronous_speed: sp.val("motor.synchronous_speed", 1500.0 * RPM),
        rated_speed: sp.val("motor.rated_speed", 1485.0 * RPM),
        breakdown_torque: sp.val("motor.breakdown_torque", 4456.67),
        critical_slip: sp.val("motor.critical_slip", 0.0416),
        rotor_inertia: sp.val("motor.rotor_inertia", 0.0),
        rated_power: Some(sp.val("motor.rated_power", 300e3)),
    });
    let clutch = Some(Clutch::TorqueControlled {
        span: sp.at("clutch"),
        capacity: sp.val("clutch.capacity", f64::INFINITY),
    });
    let gearbox_span = sp.at("gearbox");
    let gears: Vec<Val> = GEARS
        .iter()
        .enumerate()
        .map(|(k, g)| sp.val(&format!("gear[{}]", k + 1), *g))
        .collect();
    let gearbox = Some(Gearbox {
        span: gearbox_span,
        input_inertia: sp.val("gearbox.input_inertia", 0.135),
        output_inertia: sp.val("gearbox.output_inertia", 10.0),
        input_damping: sp.val("gearbox.input_damping", damping),
        output_damping: sp.val("gearbox.output_damping", damping),
        efficiency: sp.val("gearbox.efficiency", 1.0),
        gears,
        gears_span: sp.at("gearbox.gears"),
        shift: ShiftTiming {
            span: sp.at("shift"),
            release: sp.val("shift.release", 0.1),
            open: sp.val("shift.open", 0.1),
            neutral: sp.val("shift.neutral", 0.1),
            select: sp.val("shift.select", 0.1),
            engage_gear: sp.val("shift.engage_gear", 0.2),
            close_gap: sp.val("shift.close_gap", 0.1),
            touch: sp.val("shift.touch", 0.2),
        },
    });
    let drive = Drive {
        name: "head".to_string(),
        span: sp.at("drive"),
        at: DriveLocation::Head,
        motor,
        clutch,
        gearbox,
        reducer: Reducer {
            span: sp.at("reducer"),
            ratio: sp.val("reducer.ratio", 10.0),
            inertia: sp.val("reducer.inertia", 31.5),
            efficiency: sp.val("reducer.efficiency", 1.0),
        },
        pulley: DrivePulley {
            span: sp.at("pulley"),
            radius: sp.val("pulley.radius", 0.5),
            wrap: sp.val("pulley.wrap", PI),
            friction: sp.val("pulley.friction", mu),
            inertia: sp.val("pulley.inertia", 0.0),
            creep_speed: sp.val("pulley.creep_speed", 1e-3),
        },
        start_delay: sp.val("start_delay", 0.0),
        follows: None,
        flywheels: Vec::new(),
        holdback: None,
        trip: None,
    };
    let segment = |sp: &mut Spanner, name: &str, mass: f64, load: f64| Segment {
        name: name.to_string(),
        span: sp.at(name),
        mass: sp.val(&format!("{name}.mass"), mass),
        load: sp.val(&format!("{name}.load"), load),
        idler_mass: sp.val(&format!("{name}.idler_mass"), 0.0),
        units: 10,
        units_span: sp.at(&format!("{name}.units")),
        length: None,
        lift: sp.val(&format!("{name}.lift"), 0.0),
        resistance: None,
        load_per_metre: None,
        idlers: None,
        special_resistance: sp.val(&format!("{name}.special_resistance"), 0.0),
        concave_radius: None,
    };
    let carry = segment(&mut sp, "carry", 79_695.0, 109_368.0);
    let tail = LoopPulley {
        name: "tail".to_string(),
        span: sp.at("tail"),
        mass: sp.val("tail.mass", 2_632.0),
    };
    let ret = segment(&mut sp, "return", 57_876.0, 0.0);
    let belt = Belt {
        span: sp.at("belt"),
        elements: vec![
            BeltElement::Segment(carry),
            BeltElement::Pulley(tail),
            BeltElement::Segment(ret),
        ],
        stiffness: Spread {
            value: sp.val("belt.stiffness", 81_250.0),
            per: Per::Loop,
        },
        damping: Spread {
            value: sp.val("belt.damping", 11_928.0),
            per: Per::Loop,
        },
        resistance: Some(sp.val("belt.resistance", 50_819.0)),
        resistance_smoothing: sp.val("belt.resistance_smoothing", 0.01),
        slack_smoothing: None,
        width: None,
        rated_strength: None,
        class: None,
        din22101: None,
        breakaway: None,
    };
    let take_up = TakeUp::Gravity {
        span: sp.at("take_up"),
        force: sp.val("take_up.force", 66_540.0),
        mass: sp.val("take_up.mass", 66_540.0 / G),
        travel: sp.val("take_up.travel", f64::INFINITY),
        at: Location {
            element: 2,
            end: End::End,
            span: sp.at("take_up.at"),
        },
    };
    let start_span = sp.at("start");
    let steps: Vec<GearStep> = (0..8)
        .map(|k| GearStep {
            gear: k + 1,
            span: sp.at(&format!("step[{}]", k + 1)),
            ramp: sp.val(&format!("step[{}].ramp", k + 1), RAMPS[k]),
            hold: sp.val(&format!("step[{}].hold", k + 1), HOLDS[k]),
            a_max: None,
        })
        .collect();
    let start = Start::Segmented(Segmented {
        span: start_span,
        gears: steps,
        feedback_gain: sp.val("start.feedback_gain", 1.0),
    });
    let limits_span = sp.at("limits");
    let limits = Limits {
        max_acceleration: Val::default_at(0.3, limits_span),
        min_slip_margin: Val::default_at(1.0, limits_span),
        min_ramp_periods: Val::default_at(3.0, limits_span),
        max_drag_fraction: Val::default_at(0.2, limits_span),
        max_carry_slack_time: Val::default_at(0.0, limits_span),
        max_take_up_stop_force: Val::default_at(0.0, limits_span),
        min_safety_factor: None,
        min_safety_factor_start: None,
        max_sag_ratio: Val::default_at(0.01, limits_span),
        max_sag_ratio_start: Val::default_at(0.02, limits_span),
    };
    let simulate = Simulate {
        span: sp.at("simulate"),
        // Ramps 46 s + holds 26 s + 7 shifts of 0.9 s = 78.3 s.
        until: sp.val("simulate.until", 78.3),
        output_every: sp.val("simulate.output_every", 0.01),
        rtol: sp.val("simulate.rtol", 1e-6),
        atol: sp.val("simulate.atol", 1e-9),
        max_step: sp.val("simulate.max_step", 0.01),
    };
    Fixture {
        s: Scenario {
            name: "li2022-amt-8-gear".to_string(),
            title: None,
            span: sp.at("scenario"),
            drives: vec![drive],
            belt,
            take_up,
            start,
            stop: None,
            simulate,
            limits,
            probes: Vec::new(),
            expectations: Vec::new(),
        },
        spans: sp.spans,
    }
}

/// Table 2 as printed: C_i = C_o = 5 N*m/rpm, mu = 0.02.
pub fn paper_printed() -> Fixture {
    paper(PRINTED_DAMPING, 0.02)
}

/// The project's resolution: C_i = C_o = 0.03 N*m*s/rad, a typical lagged
/// pulley's mu = 0.35 (which slips, docs/model.md section 8).
pub fn paper_resolved() -> Fixture {
    paper(RESOLVED_DAMPING, 0.35)
}

/// The resolved scenario on a pulley with mu = 0.5, which holds.
pub fn paper_holding() -> Fixture {
    paper(RESOLVED_DAMPING, 0.5)
}

/// Replaces the start with a classical curve.
pub fn with_curve(f: &mut Fixture, kind: CurveKind, v_b: f64, t: f64) {
    let base = f.spans.values().map(|s| s.end as usize).max().unwrap_or(0) + 1;
    let mut sp = Spanner {
        next: base,
        spans: HashMap::new(),
    };
    f.s.start = Start::Curve(CurveStart {
        span: sp.at("curve"),
        kind,
        kind_span: sp.at("curve.kind"),
        target_speed: sp.val("curve.target_speed", v_b),
        time: sp.val("curve.time", t),
    });
    f.spans.extend(sp.spans);
}

pub fn step_mut(f: &mut Fixture, gear: usize) -> &mut GearStep {
    match &mut f.s.start {
        Start::Segmented(seg) => &mut seg.gears[gear - 1],
        Start::Curve(_) => panic!("not a segmented start"),
    }
}

pub fn gearbox_mut(f: &mut Fixture) -> &mut Gearbox {
    f.s.drives[0]
        .gearbox
        .as_mut()
        .expect("the paper's drive has a gearbox")
}

/// Sets a limit to a written value, at its own span.
pub fn set_limit(f: &mut Fixture, name: &str, si: f64) {
    let base = f.spans.values().map(|s| s.end as usize).max().unwrap_or(0) + 1;
    let span = Span::new(FileId(0), base, base + 3);
    f.spans.insert(format!("limits.{name}"), span);
    let v = Val::new(si, span);
    let l = &mut f.s.limits;
    match name {
        "max_acceleration" => l.max_acceleration = v,
        "min_slip_margin" => l.min_slip_margin = v,
        "min_ramp_periods" => l.min_ramp_periods = v,
        "max_drag_fraction" => l.max_drag_fraction = v,
        "max_carry_slack_time" => l.max_carry_slack_time = v,
        "max_take_up_stop_force" => l.max_take_up_stop_force = v,
        other => panic!("no limit {other}"),
    }
}

/// Sets an input to a written value, keeping its span.
pub fn written(v: &mut Val, si: f64) {
    v.si = si;
    v.defaulted = false;
}

/// A written a_max for gear step `gear`, at its own span.
pub fn set_a_max(f: &mut Fixture, gear: usize, si: f64) {
    let base = f.spans.values().map(|s| s.end as usize).max().unwrap_or(0) + 1;
    let span = Span::new(FileId(0), base, base + 3);
    f.spans.insert(format!("step[{gear}].a_max"), span);
    step_mut(f, gear).a_max = Some(Val::new(si, span));
}

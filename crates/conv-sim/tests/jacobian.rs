//! The analytic Jacobian against central finite differences of the
//! right-hand side, at pseudo-random states in every clutch and gear mode.

mod common;

use conv_cvode::JacobianMut;
use conv_model::programme::PhaseKind;
use conv_sema::scenario::*;
use conv_sim::model::Model;

/// A small deterministic generator, so the test is reproducible.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// How the belt on the drive pulley moves against the rim.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Wrap {
    /// As the belt next to it: a slip of either sign, mostly beyond creep.
    LikeTheBelt,
    /// Within a creep speed of the rim, where the friction law is steep.
    Creeping,
    /// Five creep speeds behind the rim: the belt slips, the law is nearly
    /// saturated (and still has a slope a difference can see).
    Slipping,
}

/// Odd trials put the belt inside the resistance smoothing band (|v| < v_s),
/// where the tanh's slope is large, with the drive pulley's rim slowed to a
/// tenth (a rim at full speed past a belt at rest shortens the elements next
/// to it so fast that their tension-only dampers saturate, and the central
/// differences then lose the digits the comparison needs); even trials run
/// it at speed. `wrap` sets the belt on the drive pulley against the rim. With
/// `slack`, one element is put inside the slack smoothing band
/// (`element_law`), where the law is nonlinear in both stretch and rate.
fn random_state(model: &Model, rng: &mut Lcg, slow: bool, wrap: Wrap, slack: bool) -> Vec<f64> {
    let l = &model.layout;
    let mut y = model.initial_state();
    y[l.motor_speed] = 150.0 + 5.0 * rng.next();
    y[l.output_speed] = (8.0 + 2.0 * rng.next()) * if slow { 0.1 } else { 1.0 };
    y[l.input_speed] = y[l.output_speed] * model.mode.ratio;
    y[l.output_angle] = 3.0 * rng.next();
    if let Some(a) = l.actuator {
        y[a] = 0.006 + 0.003 * rng.next();
    }
    if let Some(z) = l.speed_loop {
        y[z] = 400.0 * rng.next();
    }
    for i in 1..l.nodes {
        y[l.node_x[i]] = 0.01 * rng.next() + y[l.output_angle] * model.rho;
        y[l.node_v[i]] = if slow {
            0.5 * model.smoothing * rng.next()
        } else {
            0.4 + 0.05 * rng.next()
        };
    }
    if let Some((cy, cv)) = l.carriage {
        y[cy] = 0.01 * rng.next();
        y[cv] = 0.01 * rng.next();
    }
    let rim = model.rho * y[l.output_speed];
    y[l.pulley_slip_distance] = 0.01 * rng.next();
    y[l.pulley_slip_speed] = match wrap {
        Wrap::LikeTheBelt => rim - y[l.node_v[1]],
        Wrap::Creeping => 0.5 * model.grip.pulley.creep_speed * rng.next(),
        Wrap::Slipping => 5.0 * model.grip.pulley.creep_speed,
    };
    if wrap == Wrap::Slipping {
        assert!(model.grip.slipping(model.pulley_slip_speed(&y)));
    }
    if slack {
        // Element j's stretch x_j - x_{j+1} + e_j at 0.3 delta below zero.
        let j = l.nodes / 2;
        y[l.node_x[j + 1]] = y[l.node_x[j]] + model.pre_extension[j] + 0.3 * model.slack_stretch[j];
    }
    y
}

fn check(model: &mut Model, label: &str) {
    let n = model.layout.len;
    let active = model.layout.quadrature;
    let mut rng = Lcg(0x5eed);
    let wraps = [Wrap::LikeTheBelt, Wrap::Creeping, Wrap::Slipping];
    for trial in 0..6 {
        // Trials 4 and 5 put an element inside the slack band, at speed and
        // slow.
        let y = random_state(
            model,
            &mut rng,
            trial % 2 == 1,
            wraps[trial / 2],
            trial >= 4,
        );
        let t = model.mode.phase_start + 0.3 * (model.mode.phase_end - model.mode.phase_start);
        let mut dense = vec![0.0; n * n];
        {
            let mut jac = JacobianMut::from_dense(&mut dense, n);
            model.eval_jacobian(t, &y, &mut jac);
        }
        // The entries must also fit the band the solver is given.
        let mut band = vec![0.0; JacobianMut::band_buffer_len(n, model.upper, model.lower)];
        {
            let mut jac = JacobianMut::from_band(&mut band, n, model.upper, model.lower);
            model.eval_jacobian(t, &y, &mut jac);
        }
        // A belt displacement's step stays well inside the slack smoothing
        // band: a step of 1.5 % of its width (the usual 1e-6 relative step
        // on the paper belt) cost central differences 4e-4 of the slope there,
        // since the band's polynomial has a large third derivative; the
        // analytic slope was right. Other columns keep the usual step, which
        // roundoff needs.
        let band_width = model
            .slack_stretch
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        for col in 0..n {
            let mut h = 1e-6 * y[col].abs().max(1e-3);
            if model.layout.node_x.contains(&col) {
                h = h.min(1e-4 * band_width);
            }
            let mut plus = y.clone();
            let mut minus = y.clone();
            plus[col] += h;
            minus[col] -= h;
            let mut fp = vec![0.0; n];
            let mut fm = vec![0.0; n];
            model.eval_rhs(t, &plus, &mut fp);
            model.eval_rhs(t, &minus, &mut fm);
            for row in 0..active {
                let fd = (fp[row] - fm[row]) / (2.0 * h);
                let an = dense[col * n + row];
                let scale = fd.abs().max(an.abs()).max(1e-6);
                assert!(
                    (fd - an).abs() <= 1e-5 * scale + 1e-7,
                    "{label}, trial {trial}: d({})/d({}) analytic {an} vs difference {fd}",
                    model.layout.name(row, &names(model)),
                    model.layout.name(col, &names(model)),
                );
            }
        }
        // Nothing depends on the quadratures: their columns are zero.
        for col in active..n {
            for row in 0..n {
                assert_eq!(dense[col * n + row], 0.0);
            }
        }
    }
}

fn names(model: &Model) -> Vec<String> {
    model.ring.nodes.iter().map(|n| n.name.clone()).collect()
}

fn enter(model: &mut Model, kind: PhaseKind, gear: Option<usize>, locked: bool) {
    let phase = *model
        .programme
        .phases
        .iter()
        .find(|p| p.kind == kind)
        .expect("phase exists");
    model.mode.phase = kind;
    model.mode.phase_start = phase.start;
    model.mode.phase_end = phase.end;
    model.mode.gear = gear;
    model.mode.ratio = model.drive.gearbox.ratios[gear.unwrap_or(0)];
    model.mode.locked = locked;
    model.mode.release_torque = 800.0;
    model.mode.closing_accel = 0.5;
}

#[test]
fn torque_controlled_clutch_in_every_mode() {
    let mut s = common::small_scenario(20.0);
    // A rotor inertia, so that the motor speed is a state of its own.
    if let Motor::Induction(m) = &mut s.drives[0].motor {
        m.rotor_inertia = common::v(4.5);
    }
    let mut model = Model::new(&s).unwrap();
    for (kind, gear, locked) in [
        (PhaseKind::Ramp, Some(0), false),
        (PhaseKind::Ramp, Some(0), true),
        (PhaseKind::Hold, Some(0), false),
        (PhaseKind::Release, Some(0), false),
        (PhaseKind::Neutral, None, false),
        (PhaseKind::Touch, Some(1), false),
    ] {
        enter(&mut model, kind, gear, locked);
        check(&mut model, &format!("{kind:?} locked={locked}"));
    }
}

#[test]
fn massless_motor_and_paper_belt() {
    let s = common::li2022_scenario();
    let mut model = Model::new(&s).unwrap();
    enter(&mut model, PhaseKind::Ramp, Some(0), false);
    check(&mut model, "paper ramp");
    enter(&mut model, PhaseKind::Hold, Some(0), true);
    check(&mut model, "paper hold locked");
}

#[test]
fn dry_clutch_with_actuator() {
    let mut s = common::small_scenario(20.0);
    s.drives[0].clutch = Some(Clutch::Dry(DryClutch {
        span: Default::default(),
        facing_friction: common::v(0.3),
        k1: common::v(6.0e5),
        k2: common::v(2.0e7),
        k3: common::v(0.0),
        touch_point: common::v(0.002),
        max_travel: common::v(0.012),
        actuator_time: common::v(0.05),
    }));
    if let Motor::Induction(m) = &mut s.drives[0].motor {
        m.rotor_inertia = common::v(4.5);
    }
    let mut model = Model::new(&s).unwrap();
    for (kind, gear, locked) in [
        (PhaseKind::Ramp, Some(0), false),
        (PhaseKind::Hold, Some(0), true),
        (PhaseKind::Release, Some(0), true),
    ] {
        enter(&mut model, kind, gear, locked);
        check(&mut model, &format!("dry {kind:?} locked={locked}"));
    }
}

/// Gear and reducer efficiencies below 1 are applied against the direction
/// of power flow; the random belt displacements give tension differences of
/// both signs, so both directions are exercised.
#[test]
fn efficiencies_below_one_in_every_mode() {
    let mut s = common::small_scenario(20.0);
    if let Motor::Induction(m) = &mut s.drives[0].motor {
        m.rotor_inertia = common::v(4.5);
    }
    s.drives[0].reducer.efficiency = common::v(0.93);
    if let Some(g) = &mut s.drives[0].gearbox {
        g.efficiency = common::v(0.9);
    }
    let mut model = Model::new(&s).unwrap();
    for (kind, gear, locked) in [
        (PhaseKind::Ramp, Some(0), false),
        (PhaseKind::Ramp, Some(0), true),
        (PhaseKind::Release, Some(0), false),
        (PhaseKind::Neutral, None, false),
        (PhaseKind::Touch, Some(1), false),
    ] {
        enter(&mut model, kind, gear, locked);
        check(&mut model, &format!("eta < 1, {kind:?} locked={locked}"));
    }
}

/// The VFD's PI speed loop: its integral state has a row and a column.
#[test]
fn vfd_speed_loop() {
    let mut s = common::small_scenario(20.0);
    s.drives[0] = common::drive(
        Motor::Vfd(VfdMotor {
            span: Default::default(),
            rated_speed: common::v(150.0),
            max_torque: common::v(3000.0),
            rotor_inertia: common::v(2.0),
            droop: common::v(0.0),
            speed_gain: common::v(200.0),
            integral_time: common::v(0.7),
        }),
        None,
        None,
        0.45,
    );
    s.drives[0].reducer.efficiency = common::v(0.95);
    s.start = Start::Curve(CurveStart {
        span: Default::default(),
        kind: CurveKind::Sine,
        kind_span: Default::default(),
        target_speed: common::v(4.0),
        time: common::v(20.0),
    });
    let mut model = Model::new(&s).unwrap();
    assert!(model.layout.speed_loop.is_some());
    enter(&mut model, PhaseKind::Ramp, None, true);
    model.mode.gear = Some(0);
    check(&mut model, "vfd ramp");
}

#[test]
fn band_is_narrow_and_independent_of_belt_length() {
    let short = Model::new(&common::small_scenario(5.0)).unwrap();
    let long = Model::new(&common::li2022_scenario()).unwrap();
    assert_eq!((short.upper, short.lower), (long.upper, long.lower));
    assert!(long.upper + long.lower + 1 < long.layout.len / 2);
}

#[test]
fn winch_take_up() {
    // The winch's drum row: `w' = (w_cmd(T_tu) - w) / tau_w`, through the
    // take-up element's tension and the carriage speed.
    let s = common::load_scenario("tests/scenarios/winch.conv");
    let mut model = Model::new(&s).unwrap();
    assert!(model.take_up_winch().is_some() && model.layout.take_up_work.is_some());
    enter(&mut model, PhaseKind::Ramp, None, true);
    model.mode.gear = Some(0);
    check(&mut model, "winch ramp");
}

#[test]
fn holdback_locked() {
    // A locked holdback zeroes the rows of the shafts it holds (`Chain::held`)
    // and its torque is a linear function of the free chain's acceleration;
    // the Jacobian must follow it in a coast after the start (the motor off)
    // and while the drive runs, with the clutch locked and slipping.
    let mut s = common::small_scenario(20.0);
    if let Motor::Induction(m) = &mut s.drives[0].motor {
        m.rotor_inertia = common::v(4.5);
    }
    s.drives[0].holdback = Some(Holdback {
        span: conv_syntax::Span::default(),
        capacity: None,
    });
    // The small scenario's start ends at 14.9 s.
    s.stop = Some(Stop {
        span: conv_syntax::Span::default(),
        kind: StopKind::Coast,
        kind_span: conv_syntax::Span::default(),
        trigger: Trigger::At(common::v(16.0)),
        brake: None,
        ramp: None,
    });
    let mut model = Model::new(&s).unwrap();
    for (kind, locked) in [
        (PhaseKind::Coast, true),
        (PhaseKind::Run, true),
        (PhaseKind::Run, false),
    ] {
        enter(&mut model, kind, Some(1), locked);
        model.mode.holdback_locked = true;
        check(
            &mut model,
            &format!("{kind:?}, holdback locked, clutch locked={locked}"),
        );
    }
}

fn braked(mut s: Scenario, on: Shaft) -> Scenario {
    s.stop = Some(Stop {
        span: conv_syntax::Span::default(),
        kind: StopKind::Brake,
        kind_span: conv_syntax::Span::default(),
        trigger: Trigger::At(common::v(15.0)),
        brake: Some(Brake {
            on,
            on_span: conv_syntax::Span::default(),
            torque: common::v(5000.0),
            delay: common::v(0.5),
            ramp: common::v(10.0),
        }),
        ramp: None,
    });
    s
}

#[test]
fn brake() {
    // A `stop brake`'s Coulomb torque, ramped in time, against the slide's
    // direction (`Chain::brake_sliding_torque`), on the pulley shaft or the
    // reducer's input (loading the output shaft) both ways; and stuck, the
    // chain held as by a holdback with the brake's torque a linear function
    // of the free chain's acceleration (`Chain::held`).
    for on in [Shaft::Pulley, Shaft::ReducerInput] {
        let mut model = Model::new(&braked(common::small_scenario(20.0), on)).unwrap();
        for locked in [true, false] {
            for (stuck, direction) in [(false, 1.0), (false, -1.0), (true, 1.0)] {
                enter(&mut model, PhaseKind::Brake, Some(1), locked);
                model.mode.brake_locked = stuck;
                model.mode.brake_slip_dir = direction;
                check(
                    &mut model,
                    &format!("brake on {on:?}, stuck={stuck}, direction {direction}, clutch locked={locked}"),
                );
            }
        }
    }
}

#[test]
fn brake_on_the_motor_shaft() {
    // A brake on the motor shaft of a drive without a clutch takes its
    // torque from the motor's, through the gear mesh to the belt.
    // tests/scenarios/coast-rigid-level.conv: a VFD with rotor inertia, a
    // reducer, no clutch; its stop at 10 s (the start ends at 8 s).
    let mut s = common::load_scenario("tests/scenarios/coast-rigid-level.conv");
    s = braked(s, Shaft::Motor);
    if let Some(stop) = &mut s.stop {
        stop.trigger = Trigger::At(common::v(10.0));
    }
    let mut model = Model::new(&s).unwrap();
    for (stuck, direction) in [(false, 1.0), (false, -1.0), (true, 1.0)] {
        enter(&mut model, PhaseKind::Brake, Some(0), true);
        model.mode.brake_locked = stuck;
        model.mode.brake_slip_dir = direction;
        check(
            &mut model,
            &format!("brake on the motor, stuck={stuck}, direction {direction}"),
        );
    }
}

#[test]
fn coast_during_the_start() {
    // A stop during the start (the small scenario's start ends at 14.9 s):
    // the clutch keeps the clamp it had (`Mode::stop_clutch_torque`), a
    // slipping one passing that torque, a locked one holding up to it; a
    // motor without rotor inertia passes none. In gear and in neutral.
    for rotor in [4.5, 0.0] {
        let mut s = common::small_scenario(20.0);
        if let Motor::Induction(m) = &mut s.drives[0].motor {
            m.rotor_inertia = common::v(rotor);
        }
        s.stop = Some(Stop {
            span: conv_syntax::Span::default(),
            kind: StopKind::Coast,
            kind_span: conv_syntax::Span::default(),
            trigger: Trigger::At(common::v(5.0)),
            brake: None,
            ramp: None,
        });
        let mut model = Model::new(&s).unwrap();
        assert_eq!(model.programme.interrupted_at, Some(5.0));
        for (gear, locked) in [(Some(1), true), (Some(1), false), (None, false)] {
            enter(&mut model, PhaseKind::Coast, gear, locked);
            model.mode.stop_clutch_torque = 900.0;
            check(
                &mut model,
                &format!(
                    "coast in the start, rotor {rotor}, gear {gear:?}, clutch locked={locked}"
                ),
            );
        }
    }
}

#[test]
fn ramp_stop() {
    // A `stop ramp`: the power stays on and the VFD's speed loop follows the
    // falling reference (`Chain::vfd_reference`), a function of time only,
    // so the rows are the running VFD's; checked on the ramp (0.3 of the
    // phase, which lasts to `until`, is inside the 10 s sine ramp) and the
    // loop's integral rate with it. tests/scenarios/coast-rigid-level.conv:
    // a VFD with rotor inertia, a reducer, no clutch.
    let mut s = common::load_scenario("tests/scenarios/coast-rigid-level.conv");
    s.stop = Some(Stop {
        span: conv_syntax::Span::default(),
        kind: StopKind::Ramp,
        kind_span: conv_syntax::Span::default(),
        trigger: Trigger::At(common::v(10.0)),
        brake: None,
        ramp: Some(StopRamp {
            curve: CurveKind::Sine,
            curve_span: conv_syntax::Span::default(),
            time: common::v(20.0),
        }),
    });
    s.simulate.until = common::v(40.0);
    let mut model = Model::new(&s).unwrap();
    enter(&mut model, PhaseKind::RampDown, Some(0), true);
    check(&mut model, "ramp stop, VFD on the sine ramp");
}

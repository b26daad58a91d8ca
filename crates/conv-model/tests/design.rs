//! Design checks against the paper's conveyor (Li & Li 2022, section 4.1 and table 2, read as docs/model.md section 8 says)
//! and variants of it: every check has a passing and a failing case, with the
//! expected numbers worked out by hand from the paper's inputs.

mod common;

use common::*;
use conv_model::design::{self, breakdown_torque, implausible_drag, pulley_slip};
use conv_model::modal::{belt_modes, belt_modes_held};
use conv_model::ring::discretise;
use conv_sema::scenario::{CurveKind, Per, TakeUp};
use conv_syntax::{Diagnostic, Severity, Span};
use std::f64::consts::PI;

fn only<'a>(diags: &'a [Diagnostic], code: &str) -> Vec<&'a Diagnostic> {
    diags.iter().filter(|d| d.code == code).collect()
}

fn primary(d: &Diagnostic) -> Span {
    d.primary_span().expect("a primary label")
}

fn has_secondary(d: &Diagnostic, span: Span) -> bool {
    d.labels.iter().any(|l| !l.primary && l.span == span)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// Every diagnostic of every check follows the house rules: a primary
/// label, help, and an `inputs:` note.
fn well_formed(diags: &[Diagnostic]) {
    for d in diags {
        assert!(d.labels.iter().any(|l| l.primary), "{}: no primary", d.code);
        assert!(d.help.is_some(), "{}: no help", d.code);
        assert!(
            d.notes.iter().any(|n| n.starts_with("inputs: ")),
            "{}: no inputs note",
            d.code
        );
    }
}

// Gear 1 by hand: 1485 rpm = 155.509 rad/s; v_1 = 155.509 / (14.28 * 10) * 0.5
// = 0.544499 m/s; a_1 = 0.544499 / (0.75 * 4) = 0.181500 m/s^2.
const V1: f64 = 0.544_499;
const A1: f64 = 0.181_500;

/// The pulley's peak force over the quasi-static one when a segmented
/// gear's trapezoid (a ramp of `ramp` s: a quarter rising, a half held, a
/// quarter falling) drives the belt's lowest mode (period `period`, damping
/// ratio `zeta`), by superposing the mode's answers to a ramp input instead
/// of integrating (the check's way, `modal::peak_force_ratio`): for `u = t`
/// the stretch answers `r(t) / w^2` with `r(t) = t - 2 zeta / w + e^(-zeta w
/// t) (A cos w_d t + B sin w_d t)`, `A = 2 zeta / w`, `B = (2 zeta^2 - 1) /
/// w_d`, and the pulley pulls `m (r + (2 zeta / w) r')`; the trapezoid is
/// `(u(t) - u(t - t_r) - u(t - 3 t_r) + u(t - 4 t_r)) / t_r`, `t_r` = ramp / 4.
fn mode_factor(ramp: f64, period: f64, zeta: f64) -> f64 {
    let w = 2.0 * PI / period;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let (a, b) = (2.0 * zeta / w, (2.0 * zeta * zeta - 1.0) / wd);
    let pull = |t: f64| {
        if t <= 0.0 {
            return 0.0;
        }
        let e = (-zeta * w * t).exp();
        let (c, s) = ((wd * t).cos(), (wd * t).sin());
        let r = t - a + e * (a * c + b * s);
        let r_rate = 1.0 + e * ((-zeta * w * a + wd * b) * c + (-zeta * w * b - wd * a) * s);
        r + 2.0 * zeta / w * r_rate
    };
    let rise = ramp / 4.0;
    let n = 200_000;
    (0..=n)
        .map(|i| {
            let t = (ramp + 2.0 * period) * i as f64 / n as f64;
            (pull(t) - pull(t - rise) - pull(t - 3.0 * rise) + pull(t - ramp)) / rise
        })
        .fold(1.0, f64::max)
}

/// The paper's gear-1 factor (its 4 s ramp on the held belt's lowest mode,
/// `belt_modes_held`: T_1 = 5.85 s, zeta_1 = 0.0789): 1.744.
fn paper_mode_factor(f: &Fixture) -> f64 {
    let modes = belt_modes_held(&f.s, &discretise(&f.s));
    mode_factor(
        4.0,
        modes.fundamental_period().expect("an elastic mode"),
        modes.fundamental_damping().expect("an elastic mode"),
    )
}

#[test]
fn gear_plan_reproduces_the_papers_designed_speeds() {
    let f = paper_resolved();
    let plan = design::gear_plan(&f.s);
    assert_eq!(plan.len(), 8);
    assert!(close(plan[0].v_end, V1, 1e-5));
    assert!(close(plan[0].a_max, A1, 1e-5));
    // Section 7's designed speeds, printed to two decimals; the paper's
    // rounding is not consistent (gear 3's 0.98798 is printed 0.99, gear 6's
    // 2.38510 is printed 2.38), so each must lie within 0.006 m/s.
    let printed = [0.54, 0.73, 0.99, 1.32, 1.78, 2.38, 3.20, 4.32];
    for (p, v) in plan.iter().zip(printed) {
        assert!((p.v_end - v).abs() < 0.006, "gear {}: {}", p.gear, p.v_end);
    }
    // Gear 8 by hand: 155.509 / 18 * 0.5 = 4.31969 m/s; the step from gear 7
    // (155.509 / 24.3 * 0.5 = 3.19977 m/s) over 0.75 * 10 s is 0.149323 m/s^2.
    assert!(close(plan[7].v_end, 4.319_69, 1e-5));
    assert!(close(plan[7].a_max, 0.149_323, 1e-5));
    // Ramps 46 s, holds 26 s, 7 shifts of 0.9 s: the start ends at 78.3 s.
    let end = design::horizon::programme_end(&f.s).map(|e| e.0);
    assert!(close(end.unwrap_or(0.0), 78.3, 1e-12));
    // Gear 8's ramp starts after 7 ramps (36 s), 7 holds (23 s) and 7 shifts
    // (6.3 s): at 65.3 s.
    assert!(close(plan[7].start, 65.3, 1e-12));
}

#[test]
fn the_papers_programme_passes_its_own_checks() {
    // All but the pulley's grip: at mu = 0.5 the quasi-static margin is 1.32,
    // but gear 1's ramp rings the belt's lowest mode (below).
    let f = paper_holding();
    let diags = design::check(&f.s);
    for code in [
        design::programme::CODE,
        design::horizon::CODE,
        design::acceleration_limit::CODE,
        design::a_max_mismatch::CODE,
        breakdown_torque::CODE,
        implausible_drag::CODE,
    ] {
        assert!(only(&diags, code).is_empty(), "{code}: {diags:#?}");
    }
    well_formed(&diags);
}

#[test]
fn acceleration_limit_flags_the_gear_above_the_limit() {
    let mut f = paper_resolved();
    set_limit(&mut f, "max_acceleration", 0.15);
    let diags = design::acceleration_limit::check(&f.s);
    // Only gear 1 (0.1815 m/s^2) is above 0.15; gear 8 has 0.1493.
    assert_eq!(diags.len(), 1, "{diags:#?}");
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Error);
    assert_eq!(d.code, "conv::design::acceleration_limit");
    assert_eq!(
        primary(d),
        f.span("step[1].ramp"),
        "{}",
        f.name_of(primary(d))
    );
    for input in [
        "gear[1]",
        "reducer.ratio",
        "pulley.radius",
        "motor.rated_speed",
        "limits.max_acceleration",
    ] {
        assert!(has_secondary(d, f.span(input)), "{input}");
    }
    assert!(d.message.contains("0.181 m/s^2"), "{}", d.message);
    assert!(d.message.contains("0.150 m/s^2"), "{}", d.message);
    // The shortest ramp at the limit: 0.544499 / (0.75 * 0.15) = 4.84 s.
    assert!(
        d.help.as_deref().unwrap_or("").contains("4.84 s"),
        "{:?}",
        d.help
    );
    assert!(
        d.notes[0].contains("speed step 0 m/s -> 0.544 m/s"),
        "{:?}",
        d.notes
    );
    well_formed(&diags);
}

#[test]
fn acceleration_limit_checks_the_peak_of_a_classical_curve() {
    let mut f = paper_resolved();
    // Sine to 4.32 m/s in 20 s peaks at pi/2 * 4.32 / 20 = 0.339 m/s^2 > 0.3.
    with_curve(&mut f, CurveKind::Sine, 4.32, 20.0);
    let diags = design::acceleration_limit::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert_eq!(primary(&diags[0]), f.span("curve.time"));
    assert!(has_secondary(&diags[0], f.span("curve.target_speed")));
    assert!(
        diags[0].message.contains("0.339 m/s^2"),
        "{}",
        diags[0].message
    );
    // T_min = 20 s * 0.339292 / 0.3 = 22.6 s.
    assert!(diags[0].help.as_deref().unwrap_or("").contains("22.6 s"));
    // In 30 s the peak is 0.226 m/s^2: passes.
    with_curve(&mut f, CurveKind::Sine, 4.32, 30.0);
    assert!(design::acceleration_limit::check(&f.s).is_empty());
}

#[test]
fn a_max_mismatch_accepts_rounding_and_rejects_a_wrong_value() {
    let mut f = paper_resolved();
    // The paper's 0.18 for gear 1 is 0.83 % below 0.1815: within 1 %.
    set_a_max(&mut f, 1, 0.18);
    assert!(design::a_max_mismatch::check(&f.s).is_empty());
    // Gear 3 by hand: v_3 = 155.509 / 78.7 * 0.5 = 0.987985 m/s, v_2 =
    // 155.509 / 106.2 * 0.5 = 0.732151 m/s; a = 0.255834 / 3 = 0.0852778.
    set_a_max(&mut f, 3, 0.1);
    let diags = design::a_max_mismatch::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Error);
    assert_eq!(primary(d), f.span("step[3].a_max"));
    assert!(has_secondary(d, f.span("step[3].ramp")));
    assert!(has_secondary(d, f.span("gear[3]")));
    assert!(
        d.message.contains("should be 0.0853 m/s^2"),
        "{}",
        d.message
    );
    assert!(d
        .help
        .as_deref()
        .unwrap_or("")
        .contains("a_max = 0.08528 m/s^2"));
    // With 0.1 the ramp ends at 0.732151 + 0.75 * 0.1 * 4 = 1.03 m/s.
    assert!(d.help.as_deref().unwrap_or("").contains("1.03 m/s"));
    well_formed(&diags);
}

#[test]
fn slip_margin_of_the_papers_own_parameters() {
    // Li & Li 2022, section 4.2 and table 2: F_2 = 33,270 N, F_f = 50,819 N,
    // m_b = 249,571 kg, a = 0.18 m/s^2, alpha = pi, mu = 0.35.
    let b = pulley_slip::SlipBudget {
        loose: 33_270.0,
        strand: 33_270.0,
        resistance: 50_819.0,
        lift: 0.0,
        mass: 249_571.0,
        accel: 0.18,
        friction: 0.35,
        wrap: PI,
        share: 1.0,
        fast_rise: None,
    };
    // By hand: m_b a = 44,922.78 N, so F_1 - F_2 = 95,741.78 N and
    // F_1 = 129,011.78 N. e^(0.35 pi) = e^1.099557 = 3.002837, so the capacity
    // is 33,270 * 2.002837 = 66,634.4 N and the margin 66,634.4 / 95,741.78
    // = 0.69598: the belt slips. mu_min = ln(129,011.78 / 33,270) / pi
    // = ln(3.877721) / pi = 1.355226 / pi = 0.43139.
    assert!(close(b.drive_force(), 95_741.78, 1e-9));
    assert!(close(b.tight(), 129_011.78, 1e-9));
    assert!(close(b.capacity(), 66_634.4, 1e-5));
    assert!(close(b.margin(), 0.695_98, 1e-4));
    assert!(close(b.mu_min(), 0.431_39, 1e-4));
    // At mu_min the pulley just holds.
    let at_min = pulley_slip::SlipBudget {
        friction: b.mu_min(),
        ..b
    };
    assert!(close(at_min.margin(), 1.0, 1e-12));
}

#[test]
fn a_pulley_holding_a_downhill_belt_back_is_judged_on_its_arriving_side() {
    // tests/fixtures/design/pulley_slip_downhill_holding_back.conv in steady
    // running: F_f = 25.50 kN, F_lift = -78.26 kN, a = 0, the take-up holds
    // the leaving side at 60 kN. By hand: F_1 - F_2 = -52.76 kN, so the
    // arriving side F_1 = 7.24 kN is the slack one; e^(0.35 x 7 pi / 6) - 1
    // = e^1.282817 - 1 = 2.606786, capacity 7.24 x 2.606786 = 18.8731 kN,
    // margin 18.8731 / 52.76 = 0.357717; mu_min = ln(60 / 7.24) / (7 pi / 6)
    // = 2.114721 / 3.665191 = 0.576975. The least loose side for margin 1:
    // the arriving side must reach 52.76 / 2.606786 = 20.2395 kN, so the
    // leaving side 20.2395 + 52.76 = 72.9995 kN.
    let wrap = 7.0 * PI / 6.0;
    let b = pulley_slip::SlipBudget {
        loose: 60_000.0,
        strand: 60_000.0,
        resistance: 25_500.0,
        lift: -78_260.0,
        mass: 119_400.0,
        accel: 0.0,
        friction: 0.35,
        wrap,
        share: 1.0,
        fast_rise: None,
    };
    assert!(close(b.drive_force(), -52_760.0, 1e-12));
    assert!(close(b.slack_side(), 7_240.0, 1e-9));
    assert!(close(b.capacity(), 18_873.1, 1e-5));
    assert!(close(b.margin(), 0.357_717, 1e-5));
    assert!(close(b.mu_min(), 0.576_975, 1e-5));
    assert!(close(b.loose_for_margin(1.0), 72_999.5, 1e-5));
    // At mu_min and at that loose side the pulley just holds.
    let at_min = pulley_slip::SlipBudget {
        friction: b.mu_min(),
        ..b
    };
    assert!(close(at_min.margin(), 1.0, 1e-12));
    let raised = pulley_slip::SlipBudget {
        loose: b.loose_for_margin(1.0),
        ..b
    };
    assert!(close(raised.margin(), 1.0, 1e-12));
}

#[test]
fn pulley_slip_warns_of_the_resolved_scenario_at_mu_035() {
    let f = paper_resolved();
    let diags = pulley_slip::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    // A warning: the simulator models the slip and its verdict fails the run.
    assert_eq!(d.severity, Severity::Warning);
    assert_eq!(primary(d), f.span("pulley.friction"));
    for input in [
        "pulley.wrap",
        "take_up.force",
        "belt.resistance",
        "step[1].ramp",
    ] {
        assert!(has_secondary(d, f.span(input)), "{input}");
    }
    // By hand with the programme's a_1 = 0.181500: m_b a = 45,297.1 N, and
    // quasi-statically F_1 - F_2 = 96,116.1 N (margin 0.69327, the paper's
    // section 4.2 numbers give 0.696). The 4 s ramp rings the belt's lowest
    // mode: the pulley pulls the belt's inertia times the mode factor,
    // 1.74425, so F_1 - F_2 = 50,819 + 1.74425 x 45,297.1 = 129,829 N, F_1 =
    // 163,099 N; capacity 66,634.4 N; margin 0.51325; mu_min = ln(163,099 /
    // 33,270) / pi = 0.50603.
    let factor = paper_mode_factor(&f);
    assert!(close(factor, 1.744, 1e-3), "{factor}");
    let (b, _) = pulley_slip::slip_budget(&f.s).expect("a head drive");
    assert!(close(b.accel, factor * A1, 1e-4), "{}", b.accel);
    assert!(d.message.contains("slip margin 0.513"), "{}", d.message);
    assert!(
        d.message.contains("66.63 kN of the 129.8 kN"),
        "{}",
        d.message
    );
    let help = d.help.as_deref().unwrap_or("");
    assert!(help.contains("mu = 0.506"), "{help}");
    // Loose side for margin 1: 129,829 / 2.002837 = 64,823 N, take-up 129.6 kN.
    assert!(
        help.contains("64.82 kN") && help.contains("129.6 kN"),
        "{help}"
    );
    assert!(d.notes[0].contains("F_1 = 163.1 kN"), "{:?}", d.notes);
    assert!(d.notes[0].contains("x 1.74"), "{:?}", d.notes);
    well_formed(&diags);
}

#[test]
fn pulley_slip_at_mu_05_holds_the_statics_but_not_the_belts_mode() {
    // e^(0.5 pi) = 4.810477; capacity 33,270 * 3.810477 = 126,775 N over
    // the 96,116 N quasi-statics needs: margin 1.319. But the ramp rings the
    // belt's lowest mode (factor 1.74425): 129,829 N needed, margin 0.97648
    // (the simulated start slips: examples/li2022/amt-8-gear.conv, mu 0.45).
    let f = paper_holding();
    let factor = paper_mode_factor(&f);
    let (b, _) = pulley_slip::slip_budget(&f.s).expect("a head drive");
    let quasi_static = pulley_slip::SlipBudget { accel: A1, ..b };
    assert!(close(quasi_static.margin(), 1.3190, 1e-4));
    let need = 50_819.0 + factor * 249_571.0 * A1;
    assert!(close(b.margin(), 126_775.0 / need, 1e-4), "{}", b.margin());
    assert!(close(b.margin(), 0.97648, 1e-4), "{}", b.margin());
    let diags = pulley_slip::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(
        diags[0].message.contains("slip margin 0.976"),
        "{}",
        diags[0].message
    );
    // Requiring margin 1.5 names the limit.
    let mut f = paper_holding();
    set_limit(&mut f, "min_slip_margin", 1.5);
    let diags = pulley_slip::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(has_secondary(&diags[0], f.span("limits.min_slip_margin")));
}

#[test]
fn pulley_slip_at_the_printed_mu_suggests_a_misplaced_factor() {
    // mu = 0.02: e^(0.02 pi) - 1 = 0.064847, capacity 2,157.5 N, margin
    // 0.0224 quasi-statically; over the 129,829 N the belt's mode asks for
    // (factor 1.74425), 0.0166.
    let f = paper_printed();
    let diags = pulley_slip::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(
        diags[0].message.contains("slip margin 0.0166"),
        "{}",
        diags[0].message
    );
    assert!(diags[0].help.as_deref().unwrap_or("").contains("DIN 22101"));
}

/// The paper's conveyor at mu = 0.5 with a fixed take-up of `pretension` at
/// the loose side instead of the gravity one.
fn fixed_take_up(pretension: f64) -> Fixture {
    let mut f = paper_holding();
    let at = f.s.take_up.at();
    let span = f.span("take_up.force");
    f.s.take_up = TakeUp::Fixed {
        span: f.span("take_up"),
        pretension: conv_sema::scenario::Val::new(pretension, span),
        at,
    };
    f
}

#[test]
fn a_fixed_take_up_loses_loose_side_tension_at_the_peak() {
    // A fixed take-up keeps the loop's length, so the loop's total stretch
    // sum T_j / k_j stays what the pretension P made it: on the level belt,
    // the compliance-weighted mean tension stays P. At the gear-1 peak every
    // node carries its resistance and m_i a; walking upstream from the loose
    // side F_2 the tension grows by the return strand's R_r = F_r + m_r a,
    // then the tail's W_t = m_t a, then the carry strand's R_c. The 20 units
    // are equally long (no lengths given), so with the units at the centres
    // of their lengths the mean over the loop is 0.75 R_r + 0.5 W_t +
    // 0.25 R_c, and F_2 = P - that. The ramp rings the belt's lowest mode
    // (without the carriage a mode of its own: factor 1.609 here), so the
    // belt's inertia is taken at that factor times a_1.
    let pretension = 100_000.0;
    let f = fixed_take_up(pretension);
    let a = paper_mode_factor(&f) * A1;
    let (m_c, m_r, m_t) = (79_695.0 + 109_368.0, 57_876.0, 2_632.0);
    let f_f = 50_819.0;
    let r_c = f_f * m_c / (m_c + m_r) + m_c * a;
    let r_r = f_f * m_r / (m_c + m_r) + m_r * a;
    let w_t = m_t * a;
    let loose = pretension - 0.75 * r_r - 0.5 * w_t - 0.25 * r_c;
    let (b, _) = pulley_slip::slip_budget(&f.s).expect("a head drive");
    assert!(close(b.accel, a, 1e-4), "{} vs {a}", b.accel);
    assert!(close(b.loose, loose, 1e-4), "F_2 = {} vs {loose}", b.loose);
    assert_eq!(b.strand, pretension);
    // The tight side is F_2 + F_f + m_b a, and the margin follows from it:
    // 100 kN - 45.52 kN = 54.48 kN, capacity 54.48 kN * (e^(0.5 pi) - 1) =
    // 207.6 kN for 123.7 kN: margin 1.68 (the pretension alone would give
    // 3.08, the statics without the belt's mode 2.56).
    let need = f_f + (m_c + m_r + m_t) * a;
    assert!(close(b.tight(), loose + need, 1e-4));
    assert!(
        close(b.margin(), loose * 3.810_477 / need, 1e-4),
        "margin {}",
        b.margin()
    );
    assert!(close(b.margin(), 1.678, 1e-3), "margin {}", b.margin());
    assert!(pulley_slip::check(&f.s).is_empty());
}

#[test]
fn a_low_fixed_pretension_slips_and_says_what_holds() {
    // 40 kN of pretension leaves 40 - 45.52 kN on the loose side at the
    // peak (the previous test's loop, the belt's mode included): nothing, so
    // nothing holds (margin 0). The pretension that gives margin 1 is
    // 123.69 / 3.8105 + 45.52 = 77.98 kN (without the belt's mode it was
    // 60.59 kN).
    let f = fixed_take_up(40_000.0);
    let diags = pulley_slip::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert!(d.message.contains("slip margin 0 "), "{}", d.message);
    let help = d.help.as_deref().unwrap_or("");
    assert!(help.contains("(pretension 77.9"), "{help}");
    assert!(has_secondary(d, f.span("take_up.force")));
    well_formed(&diags);
}

#[test]
fn breakdown_torque_flags_the_printed_damping() {
    let f = paper_printed();
    let diags = breakdown_torque::check(&f.s);
    assert_eq!(diags.len(), 1, "one diagnostic for the worst gear");
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Error);
    // Gear 8 at the end of its plateau: v = 3.19977 + 0.625 * 0.149323 * 10
    // = 4.13304 m/s, w_o = 82.661 rad/s, w_o_dot = 2.98645 rad/s^2.
    // J_o = 10 + (31.5 + 249,571 * 0.25) / 100 = 634.2428 kg*m^2.
    // Inertia (0.135 * 3.24 + 634.2428) * 2.98645 / 1.8 = 1053.0 N*m;
    // damping (47.7465 * 3.24 + 47.7465) * 82.661 / 1.8 = 9296.8 N*m;
    // resistance 50,819 * 0.5 / 10 / 1.8 = 1411.6 N*m; total 11,761 N*m.
    assert!(
        d.message.starts_with("gear 8 needs 11760 N*m"),
        "{}",
        d.message
    );
    assert!(d.message.contains("breakdown torque 4457 N*m"));
    // Damping dominates, C_i's share (7,104 N*m) more than C_o's.
    assert_eq!(
        primary(d),
        f.span("gearbox.input_damping"),
        "{}",
        f.name_of(primary(d))
    );
    assert!(has_secondary(d, f.span("motor.breakdown_torque")));
    assert!(has_secondary(d, f.span("gear[8]")));
    // Every gear is short; the others are secondary labels on their ramps.
    for k in 1..=7 {
        assert!(
            has_secondary(d, f.span(&format!("step[{k}].ramp"))),
            "gear {k}"
        );
    }
    // Gear 1 by hand: v = 0.625 * 0.1815 * 4 = 0.45375 m/s, w_o = 9.075 rad/s;
    // damping (47.7465 * 203.918 + 47.7465) * 9.075 / 14.28 = 6217.8 N*m,
    // inertia (0.135 * 203.918 + 634.2428) * 3.63 / 14.28 = 168.2 N*m,
    // resistance 2540.95 / 14.28 = 177.9 N*m: 6564 N*m.
    assert!(d.notes[0].contains("gear 1 6564 N*m"), "{:?}", d.notes);
    well_formed(&diags);
}

#[test]
fn breakdown_torque_passes_the_resolved_damping() {
    let f = paper_resolved();
    assert!(breakdown_torque::check(&f.s).is_empty());
    // Gear 8 by hand as above with C = 0.03: damping 0.03 * 4.24 * 82.661 / 1.8
    // = 5.841 N*m, total 1053.0 + 5.8 + 1411.6 = 2470.5 N*m.
    let needs = breakdown_torque::gear_needs(&f.s);
    assert_eq!(needs.len(), 8);
    assert!(close(needs[7].1.total(), 2470.5, 1e-4), "{:?}", needs[7]);
    assert!(close(needs[0].1.total(), 350.07, 1e-4), "{:?}", needs[0]);
}

#[test]
fn breakdown_torque_points_at_a_ramp_that_is_too_short() {
    let mut f = paper_resolved();
    // Gear 1 in 0.1 s: a = 0.544499 / 0.075 = 7.25999 m/s^2, w_o_dot =
    // 145.2 rad/s^2; inertia (27.529 + 634.243) * 145.2 / 14.28 = 6728.8 N*m.
    step_mut(&mut f, 1).ramp.si = 0.1;
    let diags = breakdown_torque::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert_eq!(primary(&diags[0]), f.span("step[1].ramp"));
    assert!(
        diags[0].message.starts_with("gear 1 needs 69"),
        "{}",
        diags[0].message
    );
}

#[test]
fn implausible_drag_flags_the_printed_damping() {
    let f = paper_printed();
    let diags = implausible_drag::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Error);
    assert_eq!(primary(d), f.span("gearbox.input_damping"));
    assert!(has_secondary(d, f.span("gearbox.output_damping")));
    assert!(has_secondary(d, f.span("motor.breakdown_torque")));
    // By hand: 5 N*m/rpm * 1485 rpm = 7425 N*m on the input shaft alone (the
    // reference's ~7,400 N*m, beyond the 4,457 N*m breakdown torque); C_o at
    // 825 rpm is 4125 N*m on the output shaft, 2291.7 N*m at the motor: 9716.7
    // N*m. Rated torque: s_r = 15 / 1500 = 0.01, 2 * 4456.67 / (0.01/0.0416 +
    // 0.0416/0.01) = 8913.34 / 4.400385 = 2025.6 N*m; fraction 4.797.
    let b = implausible_drag::drag(&f.s.drives[0]).expect("a gearbox");
    assert!(close(b.input, 7425.0, 1e-9));
    assert!(close(b.output_at_shaft, 4125.0, 1e-9));
    assert!(close(b.total(), 9716.67, 1e-6));
    assert!(close(b.reference, 2025.58, 1e-5));
    assert!(b.input > 4456.67, "beyond the breakdown torque on its own");
    assert!(
        d.message.contains("9717 N*m") && d.message.contains("4.80 times"),
        "{}",
        d.message
    );
    assert!(d.message.contains("rated torque 2026 N*m"));
    // Scaled to 20 %: 47.7465 * 0.2 / 4.79698 = 1.991 N*m*s/rad.
    assert!(d
        .help
        .as_deref()
        .unwrap_or("")
        .contains("C_i = 1.991 N*m*s/rad"));
    assert!(d.notes[0].contains("7425 N*m"), "{:?}", d.notes);
    well_formed(&diags);
}

#[test]
fn implausible_drag_passes_the_resolved_damping() {
    // 0.03 * 155.509 + 0.03 * 86.394 / 1.8 = 4.665 + 1.440 = 6.105 N*m,
    // 0.30 % of the rated torque.
    let f = paper_resolved();
    assert!(implausible_drag::check(&f.s).is_empty());
    let b = implausible_drag::drag(&f.s.drives[0]).expect("a gearbox");
    assert!(close(b.total(), 6.105_16, 1e-5));
    assert!(close(b.fraction(), 0.003_014, 1e-3));
    // The Kloss curve at rated slip is the rated torque.
    let kloss = conv_model::drive::Kloss {
        synchronous_speed: 1500.0 * RPM,
        rated_speed: 1485.0 * RPM,
        breakdown_torque: 4456.67,
        critical_slip: 0.0416,
    };
    assert!(close(kloss.torque(kloss.rated_speed), 2025.58, 1e-5));
}

#[test]
fn programme_passes_and_fails() {
    let f = paper_resolved();
    assert!(design::programme::check(&f.s).is_empty());

    let mut f = paper_resolved();
    step_mut(&mut f, 2).ramp.si = 0.0;
    step_mut(&mut f, 4).hold.si = -1.0;
    gearbox_mut(&mut f).shift.select.si = -0.1;
    let diags = design::programme::check(&f.s);
    let spans: Vec<Span> = diags.iter().map(primary).collect();
    assert_eq!(
        spans,
        vec![
            f.span("step[2].ramp"),
            f.span("step[4].hold"),
            f.span("shift.select")
        ],
        "{diags:#?}"
    );
    assert!(diags.iter().all(|d| d.severity == Severity::Error));
    well_formed(&diags);

    // Gears 1, 3, ...: the first wrong number is reported at its step.
    let mut f = paper_resolved();
    step_mut(&mut f, 2).gear = 3;
    let diags = design::programme::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert_eq!(primary(&diags[0]), f.span("step[2]"));
    assert!(has_secondary(&diags[0], f.span("step[1]")));

    // Nine steps for eight gears.
    let mut f = paper_resolved();
    if let conv_sema::scenario::Start::Segmented(seg) = &mut f.s.start {
        let mut extra = seg.gears[7].clone();
        extra.gear = 9;
        seg.gears.push(extra);
    }
    let diags = design::programme::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(diags[0]
        .message
        .contains("9 gear steps but the gearbox has 8 gears"));
    assert!(has_secondary(&diags[0], f.span("gearbox.gears")));

    // A trapezoid curve needs N >= 4.
    let mut f = paper_resolved();
    with_curve(&mut f, CurveKind::Trapezoid { n: 3 }, 4.32, 40.0);
    let diags = design::programme::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert_eq!(primary(&diags[0]), f.span("curve.kind"));
    with_curve(&mut f, CurveKind::Trapezoid { n: 4 }, 4.32, 40.0);
    assert!(design::programme::check(&f.s).is_empty());
}

#[test]
fn horizon_warns_by_how_much_the_run_is_short() {
    let f = paper_resolved();
    assert!(design::horizon::check(&f.s).is_empty());
    let mut f = paper_resolved();
    f.s.simulate.until.si = 60.0;
    let diags = design::horizon::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Warning);
    assert_eq!(primary(d), f.span("simulate.until"));
    assert!(has_secondary(d, f.span("step[8].hold")));
    // 78.3 - 60 = 18.3 s.
    assert!(
        d.message.contains("18.3 s before") && d.message.contains("78.3 s"),
        "{}",
        d.message
    );
    assert!(
        d.notes[0].contains("ramps 46.0 s + holds 26.0 s + 7 shifts of 0.900 s"),
        "{:?}",
        d.notes
    );
    // A curve start ends at T.
    with_curve(&mut f, CurveKind::Parabolic, 4.32, 70.0);
    let diags = design::horizon::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(
        diags[0].message.contains("10.0 s before"),
        "{}",
        diags[0].message
    );
}

#[test]
fn belt_modes_of_a_uniform_fixed_take_up_loop() {
    // One segment of n = 9 equal units of 1000 kg, no pulleys, a fixed
    // take-up and a drive without inertia (no gearbox, nothing turning): the
    // drive pulley node carries no mass and joins its two half-unit elements
    // (2 k_e each, k_e = 9 k_loop for a unit) into one unit's spring k_e, so
    // the free belt is a ring of 9 equal masses and equal springs:
    // w_1 = 2 sqrt(k_e / m) sin(pi / 9).
    let mut f = paper_resolved();
    let seg_span = f.span("carry");
    let mut seg = match &f.s.belt.elements[0] {
        conv_sema::scenario::BeltElement::Segment(s) => s.clone(),
        conv_sema::scenario::BeltElement::Pulley(_) => unreachable!("carry is a segment"),
    };
    seg.units = 9;
    seg.mass.si = 9_000.0;
    seg.load.si = 0.0;
    seg.span = seg_span;
    f.s.belt.elements = vec![conv_sema::scenario::BeltElement::Segment(seg)];
    let at = conv_sema::scenario::Location {
        element: 0,
        end: conv_sema::scenario::End::End,
        span: f.span("take_up.at"),
    };
    f.s.take_up = TakeUp::Fixed {
        span: f.span("take_up"),
        pretension: conv_sema::scenario::Val::new(10_000.0, f.span("take_up.force")),
        at,
    };
    let d = &mut f.s.drives[0];
    d.gearbox = None;
    d.reducer.inertia.si = 0.0;
    let k_loop = 81_250.0;
    let c_loop = 11_928.0;
    let r = discretise(&f.s);
    assert_eq!(r.len(), 10);
    let modes = belt_modes(&f.s, &r);
    let w1 = 2.0 * (9.0 * k_loop / 1000.0_f64).sqrt() * (PI / 9.0).sin();
    assert!(
        close(modes.omegas[0], w1, 1e-10),
        "{} vs {w1}",
        modes.omegas[0]
    );
    // Damping proportional to stiffness: zeta_1 = (c / k) w_1 / 2.
    assert!(close(
        modes.damping_ratios[0],
        c_loop / k_loop * w1 / 2.0,
        1e-10
    ));
}

#[test]
fn belt_waves_warns_once_for_the_papers_short_ramps() {
    let f = paper_resolved();
    let r = discretise(&f.s);
    let modes = belt_modes_held(&f.s, &r);
    let t1 = modes.fundamental_period().expect("an elastic mode");
    let zeta = modes.fundamental_damping().expect("an elastic mode");
    // Stiffness and damping are both whole-loop values, so C = (c/k) K and
    // every mode's damping ratio is (c/k) w / 2 exactly.
    assert!(close(
        zeta,
        11_928.0 / 81_250.0 * (2.0 * PI / t1) / 2.0,
        1e-9
    ));
    // The check uses the held drive, whose period is the longer one.
    let free = belt_modes(&f.s, &r)
        .fundamental_period()
        .expect("an elastic mode");
    let fundamental = design::belt_waves::fundamental(&f.s).expect("a mode");
    assert!(close(fundamental.period, t1, 1e-12));
    assert_eq!(fundamental.free_period, Some(free));
    assert!(t1 > free, "held {t1} s vs free {free} s");
    // "Several seconds" (docs/validation.md): longer than 1 s, and so long
    // that the paper's 4 s ramps last fewer than 3 periods.
    assert!(t1 > 1.0 && 4.0 < 3.0 * t1, "T_1 = {t1}");
    let diags = design::belt_waves::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert_eq!(d.severity, Severity::Warning);
    // The shortest ramp (gear 1's 4 s; gears 2-4 tie and follow) is primary.
    assert_eq!(primary(d), f.span("step[1].ramp"));
    for k in 2..=4 {
        assert!(has_secondary(d, f.span(&format!("step[{k}].ramp"))));
    }
    assert!(has_secondary(d, f.span("belt.stiffness")));
    assert!(has_secondary(d, f.span("belt.damping")));
    let periods = 4.0 / t1;
    assert!(
        d.message.contains(&format!(
            "spans only {} fundamental",
            conv_units::sig(periods, 3)
        )),
        "{}",
        d.message
    );
    assert!(d.message.contains("with the drive pulley held"));
    // Ramps of 3 T_1 or more are not labelled.
    for k in 1..=8 {
        let labelled = d
            .labels
            .iter()
            .any(|l| l.span == f.span(&format!("step[{k}].ramp")));
        assert_eq!(labelled, RAMPS[k - 1] < 3.0 * t1, "gear {k}");
    }
    well_formed(&diags);
}

#[test]
fn belt_waves_flags_the_papers_gear_8_ramp_with_the_drive_held() {
    // In the run the drive holds the pulley rim; the belt is then a chain from
    // the rim round the loop to the take-up carriage (6785 kg) on the loose
    // side. A lower bound on its period by hand: the Rayleigh quotient of any
    // shape is at least w_1^2. Take the shape linear in the place along the
    // loop, phi = s / L_loop (0 at the rim on the tight side, 1 at the loose
    // side), with the carriage at -1/2 so that the take-up element stretches
    // like the others. Every element of length l_j and rate k_b L_loop / l_j
    // stretches by l_j / L_loop: the strain energy term is
    // sum k_j (l_j / L_loop)^2 = k_b = 81,250 N/m. The 20 units sit at the
    // centres of 20 equal lengths: sum m phi^2 = 18,906.3 kg * 332.5 / 400
    // (carry) + 2,632 kg * 0.25 (tail) + 5,787.6 kg * 2,332.5 / 400 (return)
    // + 6,785 kg / 4 (carriage) = 51,819 kg. So w_1^2 <= 1.568 s^-2 and
    // T_1 >= 5.02 s: the 10 s ramp of gear 8 spans at most 1.99 periods,
    // fewer than the 3 the check asks for. (With the drive free the check
    // found T_1 = 3.3 s and passed gear 8's ramp at 3.06 periods.)
    let f = paper_resolved();
    let t1 = design::belt_waves::fundamental(&f.s)
        .expect("a mode")
        .period;
    assert!(t1 >= 5.01, "T_1 = {t1} s");
    let diags = design::belt_waves::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert!(
        has_secondary(&diags[0], f.span("step[8].ramp")),
        "gear 8's 10 s ramp is not flagged: {:?}",
        diags[0].labels
    );
}

#[test]
fn belt_waves_passes_a_hundred_times_stiffer_belt() {
    // Stiffness x 100 divides every period by 10 (the masses are unchanged).
    let base = paper_resolved();
    let t1 = design::belt_waves::fundamental(&base.s)
        .expect("a mode")
        .period;
    let mut f = paper_resolved();
    f.s.belt.stiffness.value.si *= 100.0;
    let stiff = design::belt_waves::fundamental(&f.s)
        .expect("a mode")
        .period;
    assert!(close(stiff, t1 / 10.0, 1e-9), "{stiff} vs {t1}");
    assert!(design::belt_waves::check(&f.s).is_empty());
    // Reading the stiffness per unit instead of per loop makes every piece of
    // belt 20 times softer (a unit is a twentieth of the 20-unit loop): every
    // period grows by sqrt(20), and the warning stays.
    let mut f = paper_resolved();
    f.s.belt.stiffness.per = Per::Unit;
    let unit = design::belt_waves::fundamental(&f.s)
        .expect("a mode")
        .period;
    assert!(close(unit, t1 * 20.0_f64.sqrt(), 1e-9), "{unit} vs {t1}");
    assert_eq!(design::belt_waves::check(&f.s).len(), 1);
}

#[test]
fn check_runs_every_check_on_the_printed_and_resolved_scenarios() {
    let printed = design::check(&paper_printed().s);
    let codes: Vec<&str> = printed.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        vec![
            "conv::design::pulley_slip",
            "conv::design::breakdown_torque",
            "conv::design::implausible_drag",
            "conv::design::belt_waves",
        ]
    );
    well_formed(&printed);
    let resolved = design::check(&paper_resolved().s);
    let codes: Vec<&str> = resolved.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        vec!["conv::design::pulley_slip", "conv::design::belt_waves"]
    );
    // At mu = 0.5 the statics hold, the belt's ringing lowest mode does not.
    let holding = design::check(&paper_holding().s);
    let codes: Vec<&str> = holding.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        vec!["conv::design::pulley_slip", "conv::design::belt_waves"]
    );
}

/// The paper's belt driven directly by a VFD through the reducer (no clutch,
/// no gearbox), started on a sine curve to 4.32 m/s in 30 s.
fn vfd_sine(max_torque: f64) -> Fixture {
    let mut f = paper_holding();
    with_curve(&mut f, CurveKind::Sine, 4.32, 30.0);
    let motor = conv_sema::scenario::Motor::Vfd(conv_sema::scenario::VfdMotor {
        span: f.span("motor"),
        // 4.32 m/s * 10 / 0.5 m = 86.4 rad/s at the motor.
        rated_speed: conv_sema::scenario::Val::new(86.4, f.span("motor.rated_speed")),
        max_torque: conv_sema::scenario::Val::new(max_torque, f.span("motor.breakdown_torque")),
        rotor_inertia: conv_sema::scenario::Val::new(2.0, f.span("motor.rotor_inertia")),
        droop: conv_sema::scenario::Val::new(0.0, f.span("motor.rotor_inertia")),
        speed_gain: conv_sema::scenario::Val::new(1000.0, f.span("motor.critical_slip")),
        integral_time: conv_sema::scenario::Val::new(1.0, f.span("motor.critical_slip")),
    });
    let d = &mut f.s.drives[0];
    d.clutch = None;
    d.gearbox = None;
    d.motor = motor;
    f
}

#[test]
fn breakdown_torque_of_a_vfd_curve_start() {
    // The need peaks with the acceleration, at T/2: a = pi/2 * 4.32 / 30 =
    // 0.226195 m/s^2, w_o_dot = 4.52389 rad/s^2. J_o = (31.5 + 249,571 *
    // 0.25) / 100 = 624.2428 kg*m^2: 2824.0 N*m; resistance 2540.95 N*m; the
    // rotor (no clutch) 2 * 4.52389 = 9.05 N*m. Total 5374.0 N*m.
    let f = vfd_sine(5000.0);
    let diags = breakdown_torque::check(&f.s);
    assert_eq!(diags.len(), 1);
    let d = &diags[0];
    assert!(
        d.message
            .starts_with("the sine curve at t = 15.0 s needs 5374 N*m"),
        "{}",
        d.message
    );
    assert!(d.message.contains("torque limit 5000 N*m"));
    // The inertia term is the largest: the curve's time is primary.
    assert_eq!(primary(d), f.span("curve.time"));
    assert!(breakdown_torque::check(&vfd_sine(6000.0).s).is_empty());
    // No gearbox, no damping inputs: nothing for the drag check.
    assert!(implausible_drag::check(&f.s).is_empty());
    well_formed(&diags);
}

#[test]
fn belt_waves_on_a_curve_start() {
    // With the drive held the paper's belt rings at about 5.6 s: 30 s is
    // more than 5 periods, no warning; 8 s is fewer than 3.
    let f = vfd_sine(6000.0);
    assert!(design::belt_waves::check(&f.s).is_empty());
    let mut f = paper_holding();
    with_curve(&mut f, CurveKind::Parabolic, 4.32, 8.0);
    let diags = design::belt_waves::check(&f.s);
    assert_eq!(diags.len(), 1);
    assert_eq!(primary(&diags[0]), f.span("curve.time"));
    assert!(diags[0]
        .message
        .starts_with("the parabolic curve's 8.00 s ramp"));
}

//! `conv::design::breakdown_torque`: in every gear the motor must be able to
//! deliver the torque the start needs at its shaft - the breakdown torque of
//! an induction motor (the top of its Kloss curve), the torque limit of a VFD.
//!
//! The need is the TCU's feed-forward law, eq. 23, at the end of the ramp's
//! plateau (the plateau acceleration still acts and the speed, and with it
//! the damping torque, is highest):
//!
//! T_i = [ (J_i i_g^2 eta_g + J_o) w_o_dot + (C_i i_g^2 eta_g + C_o) w_o + T_f ] / (i_g eta_g)
//!
//! with J_o = J_t + (J_r + J_pulley + m_b r_d^2) / i_r^2,
//! T_f = (F_f + F_lift) r_d / (i_r eta_r) (eq. 22), w_o = v i_r / r_d and
//! w_o_dot = a i_r / r_d (eq. 20, 21). With a clutch the motor runs near its
//! rated speed while the clutch slips, so the rotor's inertia does not load
//! it; without a clutch the rotor accelerates with the belt and adds
//! J_m i_g w_o_dot. A curve start is checked at every point of the curve.

use super::{accel, gear_plan, nm, num, rot_damping, rpm, secs, speed, BeltLoad};
use crate::curves::{classical_accel, classical_speed};
use crate::drive::{ClutchModel, DriveParams};
use crate::load_sharing::{self, OperatingPoint, ShareLaw};
use conv_sema::scenario::{Drive, Motor, Scenario, Start, Val};
use conv_syntax::{Diagnostic, Span};
use conv_units::sig;

pub const CODE: &str = "conv::design::breakdown_torque";

/// Points at which a curve start is evaluated: enough that the sampled
/// maximum is within 1e-6 of the true one for these smooth curves.
const CURVE_SAMPLES: usize = 2000;

/// The torque the start needs at the motor shaft, by term, N*m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueNeed {
    /// Accelerating the belt, pulleys, reducer and gearbox.
    pub inertia: f64,
    /// Input-shaft damping C_i at the input shaft's speed.
    pub input_damping: f64,
    /// Output-shaft damping C_o at the output shaft's speed, reflected.
    pub output_damping: f64,
    /// Belt resistance and lift, T_f reflected.
    pub resistance: f64,
    /// Accelerating the motor rotor (only without a clutch).
    pub rotor: f64,
    /// Output shaft speed w_o, rad/s.
    pub output_speed: f64,
}

impl TorqueNeed {
    pub fn total(&self) -> f64 {
        self.inertia + self.input_damping + self.output_damping + self.resistance + self.rotor
    }
}

/// The torque drive `params` needs at its motor shaft in a gear of ratio
/// `i_g` (1 without a gearbox) at belt acceleration `a` and speed `v`: the
/// TCU's own feed-forward law (eq. 23, `FeedForward`, the one the simulator
/// runs) split by term, with the lift added to the resistance.
pub fn torque_need(load: &BeltLoad, params: &DriveParams, i_g: f64, a: f64, v: f64) -> TorqueNeed {
    let rho = params.rim_per_output_radian();
    let w_o = v / rho;
    let w_o_dot = a / rho;
    let ff = params.feed_forward(load.mass);
    TorqueNeed {
        inertia: ff.inertia_term(i_g) * w_o_dot,
        input_damping: ff.input_damping_term(i_g) * w_o,
        output_damping: ff.output_damping_term(i_g) * w_o,
        resistance: ff.resistance_term(i_g) * (load.resistance + load.lift),
        rotor: if matches!(params.clutch, ClutchModel::None) {
            params.motor_inertia * i_g * w_o_dot
        } else {
            0.0
        },
        output_speed: w_o,
    }
}

/// The most the motor can deliver, N*m, and the input that says so.
pub fn available_torque(d: &Drive) -> (Val, &'static str) {
    match &d.motor {
        Motor::Induction(m) => (m.breakdown_torque, "breakdown torque"),
        Motor::Vfd(m) => (m.max_torque, "torque limit"),
    }
}

/// One operating point that needs more than the motor has.
struct Shortfall {
    what: String,
    /// The drive's share of the belt's load at this point (1 alone).
    share: f64,
    law: ShareLaw,
    ramp: Val,
    i_g: Option<Val>,
    a: f64,
    v: f64,
    need: TorqueNeed,
}

/// Drive `drive`'s part of the belt's load at `point`: the whole load scaled
/// by its share of the drive force (`load_sharing`, the split that loads it
/// most where the law leaves the split open), and the law; `None` where the
/// drive's torque is not a need (off, or an induction motor whose torque is
/// its curve's and so never above its breakdown torque). The fraction
/// and the law come with it.
pub fn drive_load(
    s: &Scenario,
    load: &BeltLoad,
    point: OperatingPoint,
    drive: usize,
) -> Option<(BeltLoad, f64, ShareLaw)> {
    let splits = load_sharing::splits(s, load, point);
    let split = load_sharing::judging_split(&splits, drive)?;
    match split.share(drive)?.law {
        ShareLaw::Off | ShareLaw::Tripped { .. } | ShareLaw::Kloss => None,
        law => {
            let fraction = split.fraction(drive);
            Some((load.scaled(fraction), fraction, law))
        }
    }
}

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let whole = BeltLoad::of(s);
    let mut out = Vec::new();
    for (index, d) in s.drives.iter().enumerate() {
        // Drive parameters the schema refuses were reported there.
        let Ok(params) = DriveParams::from_scenario(d) else {
            continue;
        };
        let (available, available_what) = available_torque(d);
        let mut short: Vec<Shortfall> = Vec::new();
        match &s.start {
            Start::Segmented(_) => {
                for p in gear_plan(s) {
                    if !(p.ramp.si > 0.0 && p.a_max.is_finite()) {
                        continue;
                    }
                    // Each drive turns its own gearbox; a drive without one
                    // is coupled directly.
                    let i_g = match &d.gearbox {
                        Some(g) => match g.gears.get(p.gear - 1) {
                            Some(v) => Some(*v),
                            None => continue,
                        },
                        None => None,
                    };
                    let v = p.plateau_end_speed();
                    let point = OperatingPoint {
                        time: p.start + 0.75 * p.ramp.si,
                        accel: p.a_max,
                        speed: v,
                    };
                    let Some((load, share, law)) = drive_load(s, &whole, point, index) else {
                        continue;
                    };
                    let need = torque_need(&load, &params, i_g.map_or(1.0, |g| g.si), p.a_max, v);
                    if need.total() > available.si {
                        short.push(Shortfall {
                            share,
                            law,
                            what: format!("gear {}", p.gear),
                            ramp: p.ramp,
                            i_g,
                            a: p.a_max,
                            v,
                            need,
                        });
                    }
                }
            }
            Start::Curve(c) => {
                if !super::positive(c.time.si) {
                    continue;
                }
                // A curve start runs in one gear (see `curve_gear`).
                let i_g = super::curve_gear(d, c.target_speed.si);
                let worst = (0..=CURVE_SAMPLES)
                    .filter_map(|i| {
                        let t = c.time.si * i as f64 / CURVE_SAMPLES as f64;
                        let a = classical_accel(c.kind, c.target_speed.si, c.time.si, t);
                        let v = classical_speed(c.kind, c.target_speed.si, c.time.si, t);
                        let point = OperatingPoint {
                            time: t,
                            accel: a,
                            speed: v,
                        };
                        let (load, share, law) = drive_load(s, &whole, point, index)?;
                        Some((
                            t,
                            a,
                            v,
                            torque_need(&load, &params, i_g.map_or(1.0, |g| g.si), a, v),
                            (share, law),
                        ))
                    })
                    .max_by(|x, y| x.3.total().total_cmp(&y.3.total()));
                if let Some((t, a, v, need, (share, law))) = worst {
                    if need.total() > available.si {
                        short.push(Shortfall {
                            share,
                            law,
                            what: format!("the {} curve at t = {}", c.kind.name(), secs(t)),
                            ramp: c.time,
                            i_g,
                            a,
                            v,
                            need,
                        });
                    }
                }
            }
        }
        if let Some(diag) = report(s, d, available, available_what, &short) {
            out.push(diag);
        }
    }
    out
}

fn report(
    s: &Scenario,
    d: &Drive,
    available: Val,
    available_what: &str,
    short: &[Shortfall],
) -> Option<Diagnostic> {
    let worst = short
        .iter()
        .max_by(|a, b| a.need.total().total_cmp(&b.need.total()))?;
    let n = &worst.need;
    let damping = n.input_damping + n.output_damping;
    let resistance_span = s
        .belt
        .resistance
        .map(|r| r.span)
        .or_else(|| super::pulley_slip::resistance_spans(s).first().copied())
        .unwrap_or(s.belt.span);
    // The primary label goes on the input behind the largest term: that is
    // the one whose change moves the need most.
    let terms = [n.inertia, damping, n.resistance, n.rotor];
    let largest = terms
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    let g = d.gearbox.as_ref();
    let (primary_span, primary_label, help): (Span, String, String) = match (largest, g) {
        (1, Some(g)) => {
            let (val, name, t) = if n.input_damping >= n.output_damping {
                (g.input_damping, "input_damping", n.input_damping)
            } else {
                (g.output_damping, "output_damping", n.output_damping)
            };
            (
                val.span,
                format!("{name} = {} takes {}", rot_damping(val.si), nm(t)),
                format!(
                    "the gearbox damping alone needs {} of the {} available: check the value and unit of `{name}` (N*m*s/rad, i.e. N*m per rad/s; 1 N*m/rpm is 9.549 N*m*s/rad)",
                    nm(damping),
                    nm(available.si)
                ),
            )
        }
        (2, _) => (
            resistance_span,
            format!("resistance takes {}", nm(n.resistance)),
            format!(
                "the belt's resistance alone needs {} at the motor: a larger motor, a further drive or a higher total ratio is needed",
                nm(n.resistance)
            ),
        ),
        (3, _) => (
            motor_rotor_span(d),
            format!("rotor inertia takes {}", nm(n.rotor)),
            "accelerating the rotor takes most of the torque: lengthen the start, or add a clutch so the motor can run up first".to_string(),
        ),
        _ => (
            worst.ramp.span,
            format!("{} acceleration takes {}", accel(worst.a), nm(n.inertia)),
            format!(
                "lengthen the ramp of {}: the acceleration term ({}) falls in proportion to the ramp's length; or use a larger motor",
                worst.what,
                nm(n.inertia)
            ),
        ),
    };
    let mut diag = Diagnostic::error(
        CODE,
        format!(
            "{} needs {} at the motor shaft of drive `{}`, above its {} {}",
            worst.what,
            nm(n.total()),
            d.name,
            available_what,
            nm(available.si)
        ),
    )
    .with_primary(primary_span, primary_label)
    .with_secondary(
        available.span,
        format!("{available_what} {}", nm(available.si)),
    );
    if let Some(i_g) = worst.i_g {
        diag = diag.with_secondary(i_g.span, format!("gear ratio {}", sig(i_g.si, 4)));
    }
    if primary_span != worst.ramp.span {
        diag = diag.with_secondary(worst.ramp.span, format!("ramp {}", secs(worst.ramp.si)));
    }
    for other in short.iter().filter(|o| o.ramp.span != worst.ramp.span) {
        diag = diag.with_secondary(
            other.ramp.span,
            format!("{} also needs {}", other.what, nm(other.need.total())),
        );
    }
    let mut note = format!(
        "inputs: {} at a = {}, v = {} (output shaft {}), i_g = {}, eta_g = {}, i_r = {}, eta_r = {}, r_d = {} m, m_b = {} kg",
        worst.what,
        accel(worst.a),
        speed(worst.v),
        rpm(n.output_speed),
        worst.i_g.map_or_else(|| "1 (no gearbox)".to_string(), |g| sig(g.si, 4)),
        sig(g.map_or(1.0, |g| g.efficiency.si), 3),
        sig(d.reducer.ratio.si, 4),
        sig(d.reducer.efficiency.si, 3),
        sig(d.pulley.radius.si, 3),
        sig(BeltLoad::of(s).mass, 6),
    );
    if let Some(g) = g {
        note.push_str(&format!(
            ", J_i = {} kg*m^2, J_t = {} kg*m^2, C_i = {}, C_o = {}",
            sig(g.input_inertia.si, 4),
            sig(g.output_inertia.si, 4),
            rot_damping(g.input_damping.si),
            rot_damping(g.output_damping.si)
        ));
    }
    note.push_str(&format!(
        ", J_r = {} kg*m^2; need = inertia {} + damping {} + resistance {} + rotor {} = {} vs {available_what} {}",
        sig(d.reducer.inertia.si + d.pulley.inertia.si, 4),
        nm(n.inertia),
        nm(damping),
        nm(n.resistance),
        nm(n.rotor),
        nm(n.total()),
        nm(available.si)
    ));
    if s.drives.len() > 1 {
        note.push_str(&format!(
            "; {} drives share the belt's load, and `{}` carries share {} of it there ({})",
            s.drives.len(),
            d.name,
            num(worst.share, 3),
            worst.law.describe()
        ));
    }
    if short.len() > 1 {
        let list: Vec<String> = short
            .iter()
            .map(|o| format!("{} {}", o.what, nm(o.need.total())))
            .collect();
        note.push_str(&format!("; short in {}: {}", short.len(), list.join(", ")));
    }
    Some(diag.with_help(help).with_note(note))
}

fn motor_rotor_span(d: &Drive) -> Span {
    match &d.motor {
        Motor::Induction(m) => m.rotor_inertia.span,
        Motor::Vfd(m) => m.rotor_inertia.span,
    }
}

/// The head drive's need in every gear of a segmented start, for reports:
/// (gear, need, available), with its share of the belt's load.
pub fn gear_needs(s: &Scenario) -> Vec<(usize, TorqueNeed, f64)> {
    let Some((_, d)) = s.programme_drive() else {
        return Vec::new();
    };
    let Ok(params) = DriveParams::from_scenario(d) else {
        return Vec::new();
    };
    let available = available_torque(d).0.si;
    let whole = BeltLoad::of(s);
    let Some((index, _)) = s.programme_drive() else {
        return Vec::new();
    };
    gear_plan(s)
        .iter()
        .filter(|p| p.ramp.si > 0.0)
        .map(|p| {
            let i_g = p.ratio.si;
            let v = p.plateau_end_speed();
            let point = OperatingPoint {
                time: p.start + 0.75 * p.ramp.si,
                accel: p.a_max,
                speed: v,
            };
            let load = drive_load(s, &whole, point, index).map_or(whole, |(l, _, _)| l);
            (
                p.gear,
                torque_need(&load, &params, i_g, p.a_max, v),
                available,
            )
        })
        .collect()
}

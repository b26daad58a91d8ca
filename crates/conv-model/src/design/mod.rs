//! Static design checks: what can be said about a scenario before simulating
//! it. Each check has its own diagnostic code, points its primary label at the
//! input that decides the outcome, puts secondary labels on the other inputs
//! it used, says what to change, and lists the numbers it used in a note
//! (`inputs: ...`), all printed with fixed significant digits so that
//! messages are stable in snapshots.
//!
//! Shared conventions:
//! - The start programme belongs to the head drive (the drive at the head
//!   pulley, else the first drive): its motor's rated speed and its gearbox
//!   and reducer set the designed belt speed of every gear.
//! - With several drives, each check that concerns one drive's pulley, motor
//!   or chain judges every drive with its own share of the belt's load, the
//!   one `load_sharing::splits` gives for the run's load-sharing law
//!   (master-follower, droop, an induction motor's curve, start delays), and
//!   names that drive. Where the law leaves the split undetermined (two speed
//!   loops without droop) each drive is judged on the split that loads it
//!   most.
//! - Gear 1's ramp starts at t = 0 (T_s1 = 0 in eq. 5); each later ramp starts
//!   after the previous ramp, its hold and one full shift sequence.

pub mod a_max_mismatch;
pub mod acceleration_limit;
pub mod belt_waves;
pub mod brake_capacity;
pub mod breakdown_torque;
pub mod clutch_capacity;
pub mod holdback;
pub mod horizon;
pub mod implausible_drag;
pub mod loose_side_drop;
pub mod motor_nameplate;
pub mod programme;
pub mod pulley_slip;
pub mod stop_condition;
pub mod winch_set_tension;

use conv_sema::scenario::{Drive, Gearbox, Motor, Scenario, Start, Val};
use conv_syntax::{Diagnostic, Span};
use conv_units::sig;

/// Runs every design check, in the order a reader fixes things: the
/// programme's own consistency first, then speeds and accelerations, then
/// forces and torques, then the belt's dynamics.
pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    out.extend(programme::check(s));
    out.extend(horizon::check(s));
    out.extend(acceleration_limit::check(s));
    out.extend(a_max_mismatch::check(s));
    out.extend(pulley_slip::check(s));
    out.extend(winch_set_tension::check(s));
    out.extend(breakdown_torque::check(s));
    out.extend(clutch_capacity::check(s));
    out.extend(implausible_drag::check(s));
    out.extend(motor_nameplate::check(s));
    out.extend(holdback::check(s));
    out.extend(brake_capacity::check(s));
    out.extend(stop_condition::check(s));
    out.extend(belt_waves::check(s));
    out
}

/// The motor speed at which the drive runs at its designed belt speed, rad/s.
pub fn rated_speed(d: &Drive) -> &Val {
    match &d.motor {
        Motor::Induction(m) => &m.rated_speed,
        Motor::Vfd(m) => &m.rated_speed,
    }
}

/// The span of the motor block.
pub fn motor_span(d: &Drive) -> Span {
    match &d.motor {
        Motor::Induction(m) => m.span,
        Motor::Vfd(m) => m.span,
    }
}

/// The inertia on the motor shaft, kg*m^2: the rotor's and its flywheels'
/// (`Drive::motor_shaft_inertia`).
pub fn rotor_inertia(d: &Drive) -> f64 {
    d.motor_shaft_inertia()
}

/// The gear a curve start runs drive `d` in (`programme::curve_gear`, the
/// simulator's choice), or `None` without a gearbox (or with drive
/// parameters the schema refuses).
pub fn curve_gear(d: &Drive, target: f64) -> Option<Val> {
    let g = d.gearbox.as_ref()?;
    let params = crate::drive::DriveParams::from_scenario(d).ok()?;
    g.gears
        .get(crate::programme::curve_gear(&params, target))
        .copied()
}

/// One gear step of a segmented start, resolved against the head drive.
#[derive(Clone, Debug, PartialEq)]
pub struct GearPlan {
    /// Index into `Segmented::gears`.
    pub step: usize,
    /// The gear number as written (1-based).
    pub gear: usize,
    /// i_g of this gear.
    pub ratio: Val,
    /// Designed belt speed before the ramp (the previous step's gear), m/s.
    pub v_start: f64,
    /// Designed belt speed in this gear, m/s.
    pub v_end: f64,
    /// The plateau acceleration the speed step needs: step / (0.75 T_k), m/s^2.
    pub designed_a_max: f64,
    /// The plateau acceleration the TCU will follow: the written `a_max`
    /// where there is one, else `designed_a_max`, m/s^2.
    pub a_max: f64,
    /// When the ramp starts, s.
    pub start: f64,
    pub ramp: Val,
    pub hold: Val,
    /// The written `a_max`, if any.
    pub written_a_max: Option<Val>,
}

impl GearPlan {
    /// The designed speed step v_k - v_(k-1), m/s.
    pub fn step_speed(&self) -> f64 {
        self.v_end - self.v_start
    }

    /// Belt speed at the end of the plateau, when the plateau acceleration
    /// still acts and the speed (and with it the damping torque) is highest:
    /// v_(k-1) + a (T_k/8 + T_k/2), m/s.
    pub fn plateau_end_speed(&self) -> f64 {
        self.v_start + 0.625 * self.a_max * self.ramp.si
    }
}

/// The head drive's gearbox, when the start is segmented and there is one.
pub fn segmented_gearbox(s: &Scenario) -> Option<(&Drive, &Gearbox)> {
    let (_, d) = s.programme_drive()?;
    let g = d.gearbox.as_ref()?;
    matches!(s.start, Start::Segmented(_)).then_some((d, g))
}

/// The gear steps of a segmented start, in order, read off the simulator's
/// own [`Programme`](crate::programme::Programme) (its times, gears and
/// designed speeds) with the scenario's values and spans beside them: the
/// steps the run begins (`Programme::steps_begun`; a step a stop during the
/// start cuts is judged as planned, the steps after it not). Empty
/// for a curve start and for a programme that cannot be planned (the
/// checker reports that as `conv::design::programme` and builds no
/// scenario).
pub fn gear_plan(s: &Scenario) -> Vec<GearPlan> {
    let (Start::Segmented(seg), Some((_, g))) = (&s.start, segmented_gearbox(s)) else {
        return Vec::new();
    };
    let Ok(programme) = crate::programme::Programme::from_scenario(s) else {
        return Vec::new();
    };
    let mut plan = Vec::new();
    let mut v_prev = 0.0;
    // Only the steps the run begins: a stop during the start cuts the
    // programme, and the steps after it never happen.
    for (step, (gs, planned)) in seg.gears.iter().zip(programme.steps_begun()).enumerate() {
        let designed = planned.speed_step / (0.75 * planned.ramp);
        plan.push(GearPlan {
            step,
            gear: planned.gear_number,
            ratio: g.gears[planned.gear],
            v_start: v_prev,
            v_end: planned.designed_speed,
            designed_a_max: designed,
            a_max: planned.a_max,
            start: planned.ramp_start,
            ramp: gs.ramp,
            hold: gs.hold,
            written_a_max: gs.a_max,
        });
        v_prev = planned.designed_speed;
    }
    plan
}

pub use crate::load_sharing::{lift_force, BeltLoad};

/// True for a positive number; false for zero, negatives and NaN, so that a
/// NaN input is reported rather than silently passed.
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

// Number formatting for messages: every number goes through `sig` so that
// messages are identical on every machine.

/// m/s, three significant digits.
pub(crate) fn speed(v: f64) -> String {
    format!("{} m/s", sig(v, 3))
}

/// m/s^2, three significant digits.
pub(crate) fn accel(a: f64) -> String {
    format!("{} m/s^2", sig(a, 3))
}

/// s, three significant digits.
pub(crate) fn secs(t: f64) -> String {
    format!("{} s", sig(t, 3))
}

/// kN, four significant digits.
pub(crate) fn kn(f: f64) -> String {
    format!("{} kN", sig(f / 1000.0, 4))
}

/// N*m, four significant digits.
pub(crate) fn nm(t: f64) -> String {
    format!("{} N*m", sig(t, 4))
}

/// An angular speed in rpm, four significant digits.
pub(crate) fn rpm(w: f64) -> String {
    format!("{} rpm", sig(w * 60.0 / (2.0 * std::f64::consts::PI), 4))
}

/// A rotational damping coefficient in N*m*s/rad and in N*m/rpm (the unit the
/// paper printed), four significant digits each.
pub(crate) fn rot_damping(c: f64) -> String {
    format!(
        "{} N*m*s/rad ({} N*m/rpm)",
        sig(c, 4),
        sig(c * 2.0 * std::f64::consts::PI / 60.0, 4)
    )
}

/// A dimensionless number, `digits` significant digits.
pub(crate) fn num(x: f64, digits: usize) -> String {
    sig(x, digits)
}

/// The inputs behind a gear's designed speed step and ramp, as the notes of
/// the acceleration checks list them.
pub(crate) fn gear_step_inputs(d: &Drive, p: &GearPlan) -> String {
    format!(
        "rated speed {}, gear {} ratio {}, reducer ratio {}, pulley radius {} m, speed step {} -> {}, ramp {}",
        rpm(rated_speed(d).si),
        p.gear,
        conv_units::sig(p.ratio.si, 4),
        conv_units::sig(d.reducer.ratio.si, 4),
        conv_units::sig(d.pulley.radius.si, 3),
        speed(p.v_start),
        speed(p.v_end),
        secs(p.ramp.si)
    )
}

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
//! - With several drives, the belt's load (mass, resistance, lift) is shared
//!   equally among them. The static checks cannot know the real split, which
//!   depends on the drives' controllers; an equal split is the design intent
//!   of identical drives.
//! - Gear 1's ramp starts at t = 0 (T_s1 = 0 in eq. 5); each later ramp starts
//!   after the previous ramp, its hold and one full shift sequence.

pub mod a_max_mismatch;
pub mod acceleration_limit;
pub mod belt_waves;
pub mod breakdown_torque;
pub mod clutch_capacity;
pub mod horizon;
pub mod implausible_drag;
pub mod motor_nameplate;
pub mod programme;
pub mod pulley_slip;

use conv_sema::scenario::{Drive, DriveLocation, Gearbox, Motor, Scenario, Start, Val};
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
    out.extend(breakdown_torque::check(s));
    out.extend(clutch_capacity::check(s));
    out.extend(implausible_drag::check(s));
    out.extend(motor_nameplate::check(s));
    out.extend(belt_waves::check(s));
    out
}

/// The drive that runs the start programme: the one at the head pulley, else
/// the first (the same choice `ring::discretise` makes for node 0).
pub fn head_drive(s: &Scenario) -> Option<(usize, &Drive)> {
    s.drives
        .iter()
        .enumerate()
        .find(|(_, d)| d.at == DriveLocation::Head)
        .or_else(|| s.drives.first().map(|d| (0, d)))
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

/// The motor rotor's inertia, kg*m^2.
pub fn rotor_inertia(d: &Drive) -> f64 {
    match &d.motor {
        Motor::Induction(m) => m.rotor_inertia.si,
        Motor::Vfd(m) => m.rotor_inertia.si,
    }
}

/// Designed belt speed with gear ratio `i_g`: v = n_rated / (i_g i_r) r_d, m/s.
pub fn designed_speed(d: &Drive, i_g: f64) -> f64 {
    rated_speed(d).si / (i_g * d.reducer.ratio.si) * d.pulley.radius.si
}

/// The gear a curve start runs in: the one whose designed speed is closest
/// to the target speed (the simulator's programme makes the same choice), or
/// `None` without a gearbox.
pub fn curve_gear(d: &Drive, target: f64) -> Option<Val> {
    let g = d.gearbox.as_ref()?;
    g.gears.iter().copied().min_by(|a, b| {
        let da = (designed_speed(d, a.si) - target).abs();
        let db = (designed_speed(d, b.si) - target).abs();
        da.total_cmp(&db)
    })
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
    let (_, d) = head_drive(s)?;
    let g = d.gearbox.as_ref()?;
    matches!(s.start, Start::Segmented(_)).then_some((d, g))
}

/// The resolved gear steps of a segmented start, in order. Steps whose gear
/// number the gearbox does not have are left out (the programme check
/// reports them), and so the plan is empty for a curve start or a head drive
/// without a gearbox.
pub fn gear_plan(s: &Scenario) -> Vec<GearPlan> {
    let (Start::Segmented(seg), Some((d, g))) = (&s.start, segmented_gearbox(s)) else {
        return Vec::new();
    };
    let shift = g.shift.total();
    let mut plan = Vec::new();
    let mut v_prev = 0.0;
    let mut t = 0.0;
    for (step, gs) in seg.gears.iter().enumerate() {
        let Some(ratio) = gs.gear.checked_sub(1).and_then(|i| g.gears.get(i)) else {
            continue;
        };
        let v_end = designed_speed(d, ratio.si);
        let designed = (v_end - v_prev) / (0.75 * gs.ramp.si);
        if step > 0 {
            t += shift;
        }
        plan.push(GearPlan {
            step,
            gear: gs.gear,
            ratio: *ratio,
            v_start: v_prev,
            v_end,
            designed_a_max: designed,
            a_max: gs.a_max.map_or(designed, |a| a.si),
            start: t,
            ramp: gs.ramp,
            hold: gs.hold,
            written_a_max: gs.a_max,
        });
        t += gs.ramp.si.max(0.0) + gs.hold.si.max(0.0);
        v_prev = v_end;
    }
    plan
}

/// Share of the belt's load each drive carries (see the module docs).
pub fn load_share(s: &Scenario) -> f64 {
    1.0 / s.drives.len().max(1) as f64
}

/// The share of the belt's load one drive carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeltLoad {
    /// Every mass of the loop, kg.
    pub mass: f64,
    /// Running resistance F_f, N.
    pub resistance: f64,
    /// Gravity against travel on inclined segments, N.
    pub lift: f64,
}

impl BeltLoad {
    /// One drive's share of the scenario's belt load (see the module docs).
    pub fn of(s: &Scenario) -> BeltLoad {
        let r = crate::ring::discretise(s);
        let share = load_share(s);
        BeltLoad {
            mass: share * s.belt.total_mass(),
            resistance: share * r.total_resistance(),
            lift: share * lift_force(&r),
        }
    }
}

/// Total force along the belt that gravity adds against travel, N (the
/// lift forces of inclined segments; zero on a level belt).
pub fn lift_force(ring: &crate::ring::Ring) -> f64 {
    ring.nodes.iter().map(|n| n.gravity_force).sum()
}

/// True for a positive number; false for zero, negatives and NaN, so that a
/// NaN input is reported rather than silently passed.
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// True for zero or a positive number; false for negatives and NaN.
pub(crate) fn non_negative(x: f64) -> bool {
    x >= 0.0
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

//! A random but physically consistent conveyor, drawn from a seed, and its
//! `.conv` text. Every parameter that must fit the others is derived, not
//! drawn: the gear ratios from the belt speed, the ramps from an acceleration
//! within the limit, the motor's breakdown torque from the TCU's torque need
//! in every gear (the feed-forward law of eq. 23), the rated speed from the
//! Kloss curve at the settled load, the take-up force from the slip margin the
//! start needs (eq. 13), the belt damping from a damping ratio of the lowest
//! mode. A case that fails an invariant is therefore a bug, not a nonsense
//! input (docs/validation.md, "Generated scenarios").

use super::rng::SplitMix64;
use std::f64::consts::PI;
use std::fmt::Write;

/// Standard gravity, m/s^2 (the value of `g_n`).
pub const G_N: f64 = 9.80665;
const RPM: f64 = PI / 30.0;

#[derive(Clone, Debug)]
pub struct SegmentSpec {
    pub name: String,
    /// m.
    pub length: f64,
    /// Height gained from the listed start to the listed end, m.
    pub lift: f64,
    /// Belt, kg/m.
    pub belt: f64,
    /// Idler rollers (rotating, not lifted), kg/m.
    pub idlers: f64,
    /// Bulk load, kg/m.
    pub load: f64,
    pub units: usize,
}

#[derive(Clone, Debug)]
pub enum MotorSpec {
    Kloss {
        synchronous: f64,
        rated: f64,
        breakdown: f64,
        critical_slip: f64,
        rotor_inertia: f64,
    },
    Vfd {
        rated: f64,
        max_torque: f64,
        rotor_inertia: f64,
        speed_gain: Option<f64>,
    },
}

#[derive(Clone, Debug)]
pub enum ClutchSpec {
    TorqueControlled {
        capacity: f64,
    },
    Dry {
        friction: f64,
        k1: f64,
        k2: f64,
        k3: f64,
        touch_point: f64,
        max_travel: f64,
        actuator_time: f64,
    },
}

#[derive(Clone, Debug)]
pub struct GearboxSpec {
    pub input_inertia: f64,
    pub output_inertia: f64,
    pub input_damping: f64,
    pub output_damping: f64,
    pub efficiency: f64,
    pub gears: Vec<f64>,
    /// release, open, neutral, select, engage_gear, close_gap, touch (s);
    /// `None` keeps the paper's defaults.
    pub shift: Option<[f64; 7]>,
}

#[derive(Clone, Debug)]
pub enum StartSpec {
    Segmented {
        /// (ramp, hold) per gear, s.
        steps: Vec<(f64, f64)>,
        feedback_gain: Option<f64>,
    },
    Curve {
        /// `sine`, `triangular`, `trapezoid` (with `n`), `parabolic`.
        kind: &'static str,
        n: u32,
        time: f64,
    },
}

#[derive(Clone, Debug)]
pub enum TakeUpSpec {
    /// `travel` (m either way), when drawn short enough to reach an end
    /// stop in the start (issue 10).
    Gravity {
        force: f64,
        mass: f64,
        travel: Option<f64>,
    },
    Fixed {
        pretension: f64,
    },
    /// `take_up winch` (issue 8): the strand tension it holds, its tension
    /// loop's bandwidth (rad/s), its travel either way (m) and its carriage's
    /// speed limit (m/s).
    Winch {
        set_tension: f64,
        bandwidth: f64,
        travel: f64,
        speed_limit: f64,
    },
}

/// How a further drive at the tail shares the start (issue 8): what the
/// checker accepts today (`conv_model::runnable`), a direct VFD chain like
/// the head's under a curve start.
#[derive(Clone, Debug)]
pub enum SharingSpec {
    /// `follows = head`, `torque_ratio`.
    Follower { torque_ratio: f64 },
    /// Its own speed loop with `droop` (fraction), and the head's droop
    /// (0 for none).
    Droop { droop: f64, head_droop: f64 },
}

/// A second drive turning the tail pulley: the head's chain (motor,
/// reducer, pulley radius), its own lagging and wrap, the tail pulley's mass
/// as the pulley's inertia, and a start delay.
#[derive(Clone, Debug)]
pub struct TailDriveSpec {
    pub sharing: SharingSpec,
    /// s after the programme's t = 0 (0 for none).
    pub start_delay: f64,
    pub pulley_friction: f64,
    pub pulley_wrap_deg: f64,
    /// About its shaft: the tail pulley's mass at its rim, kg*m^2.
    pub pulley_inertia: f64,
}

impl TailDriveSpec {
    /// The largest part of the belt's drive force the tail can take:
    /// `r / (1 + r)` for a follower with a like chain, `d_h / (d_h + d_t)`
    /// for two drooping loops (torques in proportion to 1 / d), nothing
    /// beside a head without droop (its droop line gives no torque at the
    /// target).
    pub fn share(&self) -> f64 {
        match self.sharing {
            SharingSpec::Follower { torque_ratio } => torque_ratio / (1.0 + torque_ratio),
            SharingSpec::Droop { droop, head_droop } if head_droop > 0.0 => {
                head_droop / (head_droop + droop)
            }
            SharingSpec::Droop { .. } => 0.0,
        }
    }
}

/// A further AMT drive at the tail (issue 8, docs/model.md "Several AMT
/// drives"): a copy of the programme drive's chain scaled by `scale` in
/// torque, with its own pulley radius and a gear table scaled by
/// `gear_scale`, its reducer ratio derived so that every gear's designed
/// belt speed `n_rated r_d / (i_g i_r)` is the programme drive's. Every
/// torque, damping and inertia referred to the motor is `scale` times the
/// head's (the chain from motor to rim has the head's ratio in every gear),
/// so its rim capacity, and its share of the belt, is
/// `scale / (1 + scale)` of the two (`clutch_drive_shares`).
#[derive(Clone, Debug)]
pub struct FurtherAmtSpec {
    pub scale: f64,
    pub gear_scale: f64,
    pub motor: MotorSpec,
    pub clutch: ClutchSpec,
    pub gearbox: GearboxSpec,
    pub reducer_ratio: f64,
    pub reducer_inertia: f64,
    pub pulley_radius: f64,
    pub pulley_friction: f64,
    pub pulley_wrap_deg: f64,
    pub pulley_inertia: f64,
    /// The gear (index) the refused twin puts 3 % off its designed speed,
    /// and the factor it multiplies that gear's ratio by.
    pub mistuned_gear: usize,
    pub mistune: f64,
}

#[derive(Clone, Debug)]
pub struct Conveyor {
    pub seed: u64,
    /// Layout order from the head; the tail pulley follows segment
    /// `tail_after` (none for a one-segment loop).
    pub segments: Vec<SegmentSpec>,
    pub tail_after: Option<usize>,
    pub tail_mass: f64,
    /// EA, N (written `per metre`) or the loop's rate, N/m (`per loop`).
    pub stiffness_per_metre: bool,
    pub axial_rigidity: f64,
    /// Kelvin-Voigt relaxation time c/k, s.
    pub relaxation_time: f64,
    pub resistance: f64,
    pub target_speed: f64,
    pub motor: MotorSpec,
    pub clutch: Option<ClutchSpec>,
    pub gearbox: Option<GearboxSpec>,
    pub reducer_ratio: f64,
    pub reducer_inertia: f64,
    pub reducer_efficiency: f64,
    pub pulley_radius: f64,
    pub pulley_wrap_deg: f64,
    pub pulley_friction: f64,
    pub pulley_inertia: f64,
    pub take_up: TakeUpSpec,
    pub start: StartSpec,
    /// Simulated time after the end of the start, s.
    pub settle: f64,
    pub output_every: f64,
    /// Whether the language has a separate field for the idlers' rotating
    /// mass (finding 6 of issue 7); without it they go into `mass`.
    pub idler_field: Option<&'static str>,
    /// The same conveyor written from engineering inputs (issue 10), when
    /// drawn: the belt as a class and width, lifts as inclines, loads as a
    /// capacity at the belt's speed, idler masses as sets and a pitch.
    pub engineering: Option<EngineeringForm>,
    /// A second drive at the tail (issue 8), when drawn.
    pub tail_drive: Option<TailDriveSpec>,
    /// A further AMT drive at the tail under the programme's TCU (issue 8),
    /// when drawn.
    pub further_amt: Option<FurtherAmtSpec>,
}

/// How an engineering-form case writes its belt. Every input is an exact
/// rewriting of the quantities the plain form gives (to the 7 digits of
/// `num`), so the invariants, which read the checked scenario, hold the
/// same; what is new is the path through the front end (classes, `incline`,
/// `capacity`, `idlers`) and, with `damping_ratio`, through the ring's
/// lowest-mode damping.
#[derive(Clone, Debug)]
pub struct EngineeringForm {
    /// Belt width, m.
    pub width: f64,
    /// Idler pitch of the carrying and of the return strand, m.
    pub pitch_carry: f64,
    pub pitch_return: f64,
    /// Give the damping as the damping ratio of the lowest mode (the
    /// generator's zeta) instead of the relaxation time.
    pub damping_ratio: Option<f64>,
}

/// The language's segment field for idler mass, if it has one.
pub fn idler_field() -> Option<&'static str> {
    // CONVC_GENERATED_IDLER_FIELD=NAME writes the idlers into NAME even
    // where the language does not know it yet (to write a fixture for a
    // branch that adds it).
    if let Ok(name) = std::env::var("CONVC_GENERATED_IDLER_FIELD") {
        return Some(Box::leak(name.into_boxed_str()));
    }
    ["idler_mass", "idlers", "idler_rollers", "rollers"]
        .into_iter()
        .find(|name| conv_sema::schema::SEGMENT.field(name).is_some())
}

impl Conveyor {
    pub fn loop_length(&self) -> f64 {
        self.segments.iter().map(|s| s.length).sum()
    }

    /// Every mass that moves with the belt, kg (belt, load, idlers, tail).
    pub fn moving_mass(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| (s.belt + s.idlers + s.load) * s.length)
            .sum::<f64>()
            + self.tail_mass
    }

    /// Net force of gravity against travel on the belt and load, N. The belt
    /// travels from a segment's listed end to its start, so it climbs
    /// `-lift`; idlers do not travel and are not lifted.
    pub fn net_lift_force(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| -(s.belt + s.load) * G_N * s.lift)
            .sum()
    }

    pub fn carry_units(&self) -> usize {
        match self.tail_after {
            Some(t) => self.segments[..=t].iter().map(|s| s.units).sum(),
            None => self.segments[0].units,
        }
    }

    pub fn total_units(&self) -> usize {
        self.segments.iter().map(|s| s.units).sum()
    }

    /// The same conveyor with every segment cut into `factor` times as many units.
    pub fn refined(&self, factor: usize) -> Conveyor {
        let mut c = self.clone();
        for s in &mut c.segments {
            s.units *= factor;
        }
        c
    }

    /// The tail pulley's line in the belt: a driven pulley's inertia is its
    /// drive's, so it has no `mass` of its own.
    fn tail_pulley(&self) -> String {
        if self.tail_drive.is_some() || self.further_amt.is_some() {
            "pulley tail { }".to_string()
        } else {
            format!("pulley tail {{ mass = {} kg }}", num(self.tail_mass))
        }
    }

    /// The scenario as `.conv` text: what a user would write.
    pub fn to_conv(&self) -> String {
        let mut t = String::new();
        let w = &mut t;
        let _ = writeln!(
            w,
            "// Generated by crates/convc/tests/generated (seed {}).",
            self.seed
        );
        let _ = writeln!(
            w,
            "scenario \"generated-{}\" {{ title = \"generated conveyor\" }}\n",
            self.seed
        );
        let _ = writeln!(w, "drive head {{");
        let droop = match &self.tail_drive {
            Some(TailDriveSpec {
                sharing: SharingSpec::Droop { head_droop, .. },
                ..
            }) if *head_droop > 0.0 => format!("   droop = {} %", num(head_droop * 100.0)),
            _ => String::new(),
        };
        write_motor_clutch_gearbox(
            w,
            &self.motor,
            self.clutch.as_ref(),
            self.gearbox.as_ref(),
            &droop,
        );
        self.write_reducer_and_pulley(
            w,
            self.pulley_wrap_deg,
            self.pulley_friction,
            self.pulley_inertia,
        );
        let _ = writeln!(w, "}}\n");
        if let (
            Some(tail),
            MotorSpec::Vfd {
                rated,
                max_torque,
                rotor_inertia,
                speed_gain,
            },
        ) = (&self.tail_drive, &self.motor)
        {
            let _ = writeln!(w, "drive tail_drive {{\n    at = tail");
            let gain = speed_gain
                .map(|g| format!("   speed_gain = {} N*m*s/rad", num(g)))
                .unwrap_or_default();
            let droop = match tail.sharing {
                SharingSpec::Follower { torque_ratio } => {
                    let _ = writeln!(
                        w,
                        "    follows = head\n    torque_ratio = {}",
                        num(torque_ratio)
                    );
                    String::new()
                }
                SharingSpec::Droop { droop, .. } => format!("   droop = {} %", num(droop * 100.0)),
            };
            if tail.start_delay > 0.0 {
                let _ = writeln!(w, "    start_delay = {} s", num(tail.start_delay));
            }
            let _ = writeln!(
                w,
                "    motor vfd {{ rated_speed = {} rpm   max_torque = {} N*m   rotor_inertia = {} kg*m^2{gain}{droop} }}",
                num(rated / RPM),
                num(*max_torque),
                num(*rotor_inertia)
            );
            self.write_reducer_and_pulley(
                w,
                tail.pulley_wrap_deg,
                tail.pulley_friction,
                tail.pulley_inertia,
            );
            let _ = writeln!(w, "}}\n");
        }
        if let Some(f) = &self.further_amt {
            let _ = writeln!(w, "drive tail_drive {{\n    at = tail");
            write_motor_clutch_gearbox(w, &f.motor, Some(&f.clutch), Some(&f.gearbox), "");
            self.write_own_reducer_and_pulley(
                w,
                (f.reducer_ratio, f.reducer_inertia),
                f.pulley_radius,
                f.pulley_wrap_deg,
                f.pulley_friction,
                f.pulley_inertia,
            );
            let _ = writeln!(w, "}}\n");
        }
        let _ = writeln!(w, "belt {{");
        if let Some(e) = &self.engineering {
            self.write_engineering_belt(w, e);
        }
        for (i, s) in self.segments.iter().enumerate() {
            if let Some(e) = &self.engineering {
                self.write_engineering_segment(w, e, s);
                if self.tail_after == Some(i) {
                    let _ = writeln!(w, "    {}", self.tail_pulley());
                }
                continue;
            }
            let mass = match self.idler_field {
                Some(field) => format!(
                    "mass = {} kg/m   {field} = {} kg/m",
                    num(s.belt),
                    num(s.idlers)
                ),
                None => format!("mass = {} kg/m", num(s.belt + s.idlers)),
            };
            let load = if s.load > 0.0 {
                format!("   load = {} kg/m", num(s.load))
            } else {
                String::new()
            };
            let lift = if s.lift != 0.0 {
                format!("   lift = {} m", num(s.lift))
            } else {
                String::new()
            };
            let _ = writeln!(
                w,
                "    segment {} {{ {mass}{load}   length = {} m{lift}   units = {} }}",
                s.name,
                num(s.length),
                s.units
            );
            if self.tail_after == Some(i) {
                let _ = writeln!(w, "    {}", self.tail_pulley());
            }
        }
        if self.engineering.is_some() {
            // The class gives EA and the damping.
        } else if self.stiffness_per_metre {
            let _ = writeln!(
                w,
                "    stiffness = {} N/m per metre\n    damping = {} N*s/m per metre",
                num(self.axial_rigidity),
                num(self.axial_rigidity * self.relaxation_time)
            );
        } else {
            let k = self.axial_rigidity / self.loop_length();
            let _ = writeln!(
                w,
                "    stiffness = {} N/m per loop\n    damping = {} N*s/m per loop",
                num(k),
                num(k * self.relaxation_time)
            );
        }
        let _ = writeln!(w, "    resistance = {} N\n}}\n", num(self.resistance));
        let last = &self.segments[self.segments.len() - 1].name;
        match &self.take_up {
            TakeUpSpec::Gravity {
                force,
                mass,
                travel,
            } => {
                let travel = travel
                    .map(|y| format!("   travel = {} m", num(y)))
                    .unwrap_or_default();
                let _ = writeln!(
                    w,
                    "take_up gravity {{ force = {} N   mass = {} kg{travel}   at = {last}.end }}\n",
                    num(*force),
                    num(*mass)
                );
            }
            TakeUpSpec::Fixed { pretension } => {
                let _ = writeln!(
                    w,
                    "take_up fixed {{ pretension = {} N   at = {last}.end }}\n",
                    num(*pretension)
                );
            }
            TakeUpSpec::Winch {
                set_tension,
                bandwidth,
                travel,
                speed_limit,
            } => {
                let _ = writeln!(
                    w,
                    "take_up winch {{ set_tension = {} N   bandwidth = {} rad/s   travel = {} m   speed_limit = {} mm/s   at = {last}.end }}\n",
                    num(*set_tension),
                    num(*bandwidth),
                    num(*travel),
                    num(speed_limit * 1e3)
                );
            }
        }
        match &self.start {
            StartSpec::Segmented {
                steps,
                feedback_gain,
            } => {
                let _ = writeln!(w, "start segmented {{");
                if let Some(k) = feedback_gain {
                    let _ = writeln!(w, "    feedback_gain = {}", num(*k));
                }
                for (i, (ramp, hold)) in steps.iter().enumerate() {
                    let _ = writeln!(
                        w,
                        "    gear {} {{ ramp = {} s   hold = {} s }}",
                        i + 1,
                        num(*ramp),
                        num(*hold)
                    );
                }
                let _ = writeln!(w, "}}\n");
            }
            StartSpec::Curve { kind, n, time } => {
                let n = if *kind == "trapezoid" {
                    format!("   n = {n}")
                } else {
                    String::new()
                };
                let _ = writeln!(
                    w,
                    "start {kind} {{ target = {} m/s   time = {} s{n} }}\n",
                    num(self.target_speed),
                    num(*time)
                );
            }
        }
        let _ = writeln!(
            w,
            "simulate {{ until = end_of_start + {} s   output_every = {} ms }}\n",
            num(self.settle),
            num(self.output_every * 1e3)
        );
        let first = &self.segments[0];
        let carry_last = &self.segments[self.tail_after.unwrap_or(0)];
        let _ = writeln!(w, "probe front = {}.unit[1]", first.name);
        let _ = writeln!(
            w,
            "probe rear = {}.unit[{}]",
            carry_last.name, carry_last.units
        );
        t
    }
}

impl Conveyor {
    /// The belt's class, width and (for a capacity) design speed.
    /// A drive block's reducer and pulley lines: every drive has the
    /// conveyor's reducer and pulley radius, and its own wrap, friction and
    /// pulley inertia.
    fn write_reducer_and_pulley(&self, w: &mut String, wrap_deg: f64, friction: f64, inertia: f64) {
        self.write_own_reducer_and_pulley(
            w,
            (self.reducer_ratio, self.reducer_inertia),
            self.pulley_radius,
            wrap_deg,
            friction,
            inertia,
        );
    }

    /// A drive's reducer (ratio, inertia) and pulley lines; every drive has
    /// the conveyor's reducer efficiency.
    fn write_own_reducer_and_pulley(
        &self,
        w: &mut String,
        (ratio, reducer_inertia): (f64, f64),
        radius: f64,
        wrap_deg: f64,
        friction: f64,
        inertia: f64,
    ) {
        let _ = writeln!(
            w,
            "    reducer {{ ratio = {}   inertia = {} kg*m^2   efficiency = {} % }}",
            num(ratio),
            num(reducer_inertia),
            num(self.reducer_efficiency * 100.0)
        );
        let _ = writeln!(
            w,
            "    pulley  {{ radius = {} m   wrap = {} deg   friction = {}   inertia = {} kg*m^2 }}",
            num(radius),
            num(wrap_deg),
            num(friction),
            num(inertia)
        );
    }

    fn write_engineering_belt(&self, w: &mut String, e: &EngineeringForm) {
        let belt = self.segments[0].belt;
        let damping = match e.damping_ratio {
            Some(zeta) => format!("damping_ratio = {} %", num(zeta * 100.0)),
            None => format!("relaxation_time = {} s", num(self.relaxation_time)),
        };
        let _ = writeln!(
            w,
            "    class steel_cord {{ strength = 1000 N/mm   mass_per_area = {} kg/m^2   modulus = {} N/m   {damping} }}\n    width = {} m",
            num(belt / e.width),
            num(self.axial_rigidity / e.width),
            num(e.width)
        );
        if self.segments.iter().any(|s| s.load > 0.0) {
            let _ = writeln!(w, "    speed = {} m/s", num(self.target_speed));
        }
    }

    /// A segment with `incline`, `capacity` and `idlers` for its lift, load
    /// and idler mass.
    fn write_engineering_segment(&self, w: &mut String, e: &EngineeringForm, s: &SegmentSpec) {
        let incline = if s.lift != 0.0 {
            format!(
                "   incline = {} deg",
                num((s.lift / s.length).asin().to_degrees())
            )
        } else {
            String::new()
        };
        // q_G = Q / v: Q = q_G v, in kg/s.
        let capacity = if s.load > 0.0 {
            format!("   capacity = {} kg/s", num(s.load * self.target_speed))
        } else {
            String::new()
        };
        let pitch = if s.load > 0.0 || s.name.starts_with("carry") || s.name == "strand" {
            e.pitch_carry
        } else {
            e.pitch_return
        };
        let idlers = if s.idlers > 0.0 {
            format!(
                "\n        idlers {{ rotating_mass = {} kg   pitch = {} m }}",
                num(s.idlers * pitch),
                num(pitch)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            w,
            "    segment {} {{ length = {} m{incline}{capacity}   units = {}{idlers} }}",
            s.name,
            num(s.length),
            s.units
        );
    }
}

/// A drive's motor, clutch and gearbox lines (the programme drive's and a
/// further AMT drive's alike); `droop` is the VFD's droop field, if any.
fn write_motor_clutch_gearbox(
    w: &mut String,
    motor: &MotorSpec,
    clutch: Option<&ClutchSpec>,
    gearbox: Option<&GearboxSpec>,
    droop: &str,
) {
    match motor {
        MotorSpec::Kloss {
            synchronous,
            rated,
            breakdown,
            critical_slip,
            rotor_inertia,
        } => {
            let _ = writeln!(
                w,
                "    motor induction {{ synchronous_speed = {} rpm   rated_speed = {} rpm   breakdown_torque = {} N*m   critical_slip = {}   rotor_inertia = {} kg*m^2 }}",
                num(synchronous / RPM),
                num(rated / RPM),
                num(*breakdown),
                num(*critical_slip),
                num(*rotor_inertia)
            );
        }
        MotorSpec::Vfd {
            rated,
            max_torque,
            rotor_inertia,
            speed_gain,
        } => {
            let gain = speed_gain
                .map(|g| format!("   speed_gain = {} N*m*s/rad", num(g)))
                .unwrap_or_default();
            let _ = writeln!(
                w,
                "    motor vfd {{ rated_speed = {} rpm   max_torque = {} N*m   rotor_inertia = {} kg*m^2{gain}{droop} }}",
                num(rated / RPM),
                num(*max_torque),
                num(*rotor_inertia)
            );
        }
    }
    match clutch {
        Some(ClutchSpec::TorqueControlled { capacity }) => {
            let _ = writeln!(
                w,
                "    clutch torque_controlled {{ capacity = {} N*m }}",
                num(*capacity)
            );
        }
        Some(ClutchSpec::Dry {
            friction,
            k1,
            k2,
            k3,
            touch_point,
            max_travel,
            actuator_time,
        }) => {
            let _ = writeln!(
                w,
                "    clutch dry {{ facing_friction = {}   k1 = {} N   k2 = {} N/m   k3 = {} N/m^2   touch_point = {} mm   max_travel = {} mm   actuator_time = {} ms }}",
                num(*friction),
                num(*k1),
                num(*k2),
                num(*k3),
                num(touch_point * 1e3),
                num(max_travel * 1e3),
                num(actuator_time * 1e3)
            );
        }
        None => {}
    }
    if let Some(g) = gearbox {
        let gears: Vec<String> = g.gears.iter().map(|x| num(*x)).collect();
        let _ = writeln!(
            w,
            "    gearbox amt {{\n        input_inertia = {} kg*m^2   output_inertia = {} kg*m^2\n        input_damping = {} N*m*s/rad   output_damping = {} N*m*s/rad   efficiency = {} %\n        gears = [{}]",
            num(g.input_inertia),
            num(g.output_inertia),
            num(g.input_damping),
            num(g.output_damping),
            num(g.efficiency * 100.0),
            gears.join(", ")
        );
        if let Some(s) = &g.shift {
            let _ = writeln!(
                w,
                "        shift {{ release = {} ms   open = {} ms   neutral = {} ms   select = {} ms   engage_gear = {} ms   close_gap = {} ms   touch = {} ms }}",
                num(s[0] * 1e3),
                num(s[1] * 1e3),
                num(s[2] * 1e3),
                num(s[3] * 1e3),
                num(s[4] * 1e3),
                num(s[5] * 1e3),
                num(s[6] * 1e3)
            );
        }
        let _ = writeln!(w, "    }}");
    }
}

/// A number as `.conv` text, with 7 significant digits (enough for every
/// derived relation the invariants rely on: they read the checked values
/// back from the front end, not these).
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let s = format!("{:.6e}", x.abs());
    // Rust writes `1.234560e5`; the language reads `1.234560e5` too, but a
    // negative value must be written as a negation.
    if x < 0.0 {
        format!("-{s}")
    } else {
        s
    }
}

/// Which drive a case uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveKind {
    KlossTorqueControlled,
    KlossDry,
    VfdAmt,
    VfdCurve,
}

/// Draws the conveyor of one seed.
pub fn generate(seed: u64) -> Conveyor {
    let mut r = SplitMix64::new(seed ^ 0x5eed_c0de_0000_0000);
    let kind = {
        let x = r.unit();
        if x < 0.35 {
            DriveKind::KlossTorqueControlled
        } else if x < 0.6 {
            DriveKind::KlossDry
        } else if x < 0.75 {
            DriveKind::VfdAmt
        } else {
            DriveKind::VfdCurve
        }
    };
    let amt = kind != DriveKind::VfdCurve;

    // Geometry: the carrying strand (1 or 2 segments, head -> tail), the tail
    // pulley, the return strand (1 or 2 segments, tail -> head). One case in
    // ten is a single-segment loop.
    let carry_length = r.log_uniform(40.0, 1500.0);
    let single = r.chance(0.1);
    let (n_carry, n_return) = if single {
        (1, 0)
    } else {
        (r.int(1, 2), r.int(1, 2))
    };
    let belt = r.uniform(12.0, 50.0);
    let idlers_carry = r.uniform(4.0, 25.0);
    let idlers_return = r.uniform(2.0, 10.0);
    let load = if single || r.chance(0.15) {
        0.0
    } else {
        r.uniform(20.0, 160.0)
    };
    let friction_factor = r.uniform(0.012, 0.03);
    let loop_length = if single {
        carry_length
    } else {
        2.0 * carry_length
    };
    let resistance = friction_factor
        * G_N
        * if single {
            carry_length * (idlers_carry + belt)
        } else {
            carry_length * (idlers_carry + idlers_return + 2.0 * belt + load)
        };
    // Lift: the net force of gravity on the load, as a fraction of the
    // resistance. An AMT cannot brake (its clutch only drives), so a downhill
    // conveyor must still need drive power; a VFD can regenerate.
    let level = single || r.chance(0.3);
    let lift_ratio = if level {
        0.0
    } else if amt {
        r.uniform(-0.5, 1.0)
    } else {
        r.uniform(-1.5, 1.0)
    };
    // Height the load climbs toward the head.
    let mut climb = if load > 0.0 {
        lift_ratio * resistance / (load * G_N)
    } else if level {
        0.0
    } else {
        r.uniform(-0.1, 0.1) * carry_length
    };
    climb = climb.clamp(-0.2 * carry_length, 0.2 * carry_length);

    // Units: most cases are cut coarsely (fast), some finely, a few up to 60.
    let total_units = {
        let x = r.unit();
        if x < 0.7 {
            r.int(2, 12)
        } else if x < 0.95 {
            r.int(12, 30)
        } else {
            r.int(30, 60)
        }
    };
    let n_segments = n_carry + n_return;
    let total_units = total_units.max(n_segments);
    let mut units = vec![1usize; n_segments];
    for _ in n_segments..total_units {
        let i = r.int(0, n_segments - 1);
        units[i] += 1;
    }

    let mut segments = Vec::new();
    let split = |r: &mut SplitMix64, n: usize| -> Vec<f64> {
        if n == 1 {
            vec![1.0]
        } else {
            let f = r.uniform(0.2, 0.8);
            vec![f, 1.0 - f]
        }
    };
    let carry_lengths = split(&mut r, n_carry);
    let carry_lifts = split(&mut r, n_carry);
    for i in 0..n_carry {
        segments.push(SegmentSpec {
            name: if n_carry == 1 {
                if single {
                    "strand".into()
                } else {
                    "carry".into()
                }
            } else {
                format!("carry_{}", i + 1)
            },
            length: carry_length * carry_lengths[i],
            // The layout runs head -> tail, so the carry strand descends by
            // the height the load climbs toward the head.
            lift: -climb * carry_lifts[i],
            belt,
            idlers: idlers_carry,
            load,
            units: units[i],
        });
    }
    let return_lengths = split(&mut r, n_return);
    let return_lifts = split(&mut r, n_return);
    for i in 0..n_return {
        segments.push(SegmentSpec {
            name: if n_return == 1 {
                "return".into()
            } else {
                format!("return_{}", i + 1)
            },
            length: carry_length * return_lengths[i],
            lift: climb * return_lifts[i],
            belt,
            idlers: idlers_return,
            load: 0.0,
            units: units[n_carry + i],
        });
    }
    let tail_mass = if single {
        0.0
    } else {
        r.uniform(200.0, 3000.0)
    };

    let target_speed = r.uniform(1.5, 5.0);
    let pulley_radius = r.uniform(0.3, 0.7);
    let pulley_wrap_deg = r.uniform(180.0, 220.0);
    let pulley_friction = r.uniform(0.3, 0.45);
    let pulley_inertia = if r.chance(0.5) {
        0.0
    } else {
        r.uniform(20.0, 400.0)
    };
    let reducer_inertia = r.uniform(2.0, 40.0);
    let reducer_efficiency = if r.chance(0.5) {
        1.0
    } else {
        r.uniform(0.9, 0.99)
    };

    let mut c = Conveyor {
        seed,
        segments,
        tail_after: if single { None } else { Some(n_carry - 1) },
        tail_mass,
        stiffness_per_metre: r.chance(0.5),
        axial_rigidity: r.log_uniform(1.5e7, 2e8),
        relaxation_time: 0.0,
        resistance,
        target_speed,
        motor: MotorSpec::Vfd {
            rated: 0.0,
            max_torque: 0.0,
            rotor_inertia: 0.0,
            speed_gain: None,
        },
        clutch: None,
        gearbox: None,
        reducer_ratio: 1.0,
        reducer_inertia,
        reducer_efficiency,
        pulley_radius,
        pulley_wrap_deg,
        pulley_friction,
        pulley_inertia,
        take_up: TakeUpSpec::Fixed { pretension: 0.0 },
        start: StartSpec::Curve {
            kind: "sine",
            n: 4,
            time: 1.0,
        },
        settle: 0.0,
        output_every: *r.pick(&[0.02, 0.05, 0.1]),
        idler_field: idler_field(),
        engineering: None,
        tail_drive: None,
        further_amt: None,
    };
    let m_b = c.moving_mass();
    let lift_force = c.net_lift_force();

    // The lowest belt mode: a string of the loop's length, held at the drive
    // and free at a gravity take-up, has its period below 4 sqrt(m / k_loop)
    // (quarter wave); the damping is set by the ratio of that mode.
    let k_loop = c.axial_rigidity / loop_length;
    let period = 4.0 * (m_b / k_loop).sqrt();
    let omega = 2.0 * PI / period;
    let zeta = r.uniform(0.15, 0.6);
    c.relaxation_time = 2.0 * zeta / omega;

    // Acceleration and programme.
    let a_peak;
    if amt {
        let n_gears = r.int(2, 10);
        let spread = if n_gears == 2 {
            r.uniform(1.5, 4.0)
        } else {
            r.uniform(2.0, 20.0)
        };
        let top = r.uniform(1.0, 2.0);
        let weights: Vec<f64> = (1..n_gears).map(|_| r.uniform(0.5, 1.5)).collect();
        let total: f64 = weights.iter().sum();
        let mut gears = vec![top];
        for w in weights.iter().rev() {
            let next = gears[0] * (spread.ln() * w / total).exp();
            gears.insert(0, next);
        }
        // Designed speeds v_k = v_t i_top / i_k; ramp T_k = dv / (0.75 a_k).
        let mut steps = Vec::new();
        let mut previous = 0.0;
        let mut peak: f64 = 0.0;
        for &g in &gears {
            let v = target_speed * top / g;
            let a = r.log_uniform(0.03, 0.22);
            let ramp = ((v - previous) / (0.75 * a)).clamp(0.3, 20.0);
            peak = peak.max((v - previous) / (0.75 * ramp));
            let hold = if r.chance(0.15) {
                0.0
            } else {
                r.log_uniform(0.2, 6.0)
            };
            steps.push((ramp, hold));
            previous = v;
        }
        // A start completes by the end of its programme (the built-in
        // verdict of issue 7, finding 11): the top gear's hold must give the
        // TCU time to close the remaining slip, which it does over half the
        // hold (over a quarter of the ramp after the programme without one).
        if let Some(last) = steps.last_mut() {
            last.1 = last.1.max(1.0).max(last.0 / 4.0);
        }
        a_peak = peak;
        let shift = if r.chance(0.3) {
            let mut s = [0.0; 7];
            for x in &mut s {
                *x = r.uniform(0.05, 0.3);
            }
            Some(s)
        } else {
            None
        };
        let input_inertia = r.uniform(0.05, 0.5);
        let output_inertia = r.uniform(1.0, 20.0);
        let efficiency = if r.chance(0.5) {
            1.0
        } else {
            r.uniform(0.95, 0.99)
        };
        c.start = StartSpec::Segmented {
            steps,
            feedback_gain: if r.chance(0.3) {
                Some(r.uniform(0.5, 3.0))
            } else {
                None
            },
        };
        let synchronous = if r.chance(0.8) { 1500.0 } else { 1000.0 } * RPM;
        let vfd_rated = synchronous * r.uniform(0.985, 0.995);
        // The reducer ratio makes the top gear's designed speed the target:
        // v_t = n_rated r_d / (i_top i_r). For an induction motor n_rated
        // depends on the load (below), so iterate.
        let mut rated = vfd_rated;
        let critical_slip = r.uniform(0.03, 0.12);
        let torque_factor = r.uniform(1.6, 3.0);
        let rated_load_factor = r.uniform(1.0, 1.3);
        let rotor_inertia = if kind == DriveKind::VfdAmt || r.chance(0.5) {
            r.uniform(0.5, 10.0)
        } else {
            0.0
        };
        let mut breakdown = 0.0;
        let mut gb = GearboxSpec {
            input_inertia,
            output_inertia,
            input_damping: 0.0,
            output_damping: 0.0,
            efficiency,
            gears: gears.clone(),
            shift,
        };
        let damping_fraction = r.uniform(0.0, 0.02);
        for _ in 0..20 {
            c.reducer_ratio = rated * pulley_radius / (target_speed * top);
            // Steady torque at the motor in the top gear (no damping yet).
            let load_torque = (c.resistance + lift_force.max(0.0)) * pulley_radius
                / (c.reducer_ratio * reducer_efficiency);
            let steady = load_torque / (top * efficiency);
            // Shaft damping: a small fraction of the steady torque at rated speed.
            gb.input_damping = damping_fraction * steady / rated;
            gb.output_damping = damping_fraction * steady * top / rated;
            let need = torque_need(&c, &gb, m_b, lift_force, rated);
            breakdown = torque_factor * need.max(steady * 1.2);
            if kind == DriveKind::VfdAmt {
                break;
            }
            // Rated point: the settled load torque (plus a reserve) on the
            // stable branch of the Kloss curve, eq. 25.
            let drag =
                gb.input_damping * rated + gb.output_damping * rated / top / (top * efficiency);
            let rated_torque = rated_load_factor * (steady + drag);
            let ratio = breakdown / rated_torque;
            let slip = critical_slip * (ratio - (ratio * ratio - 1.0).sqrt());
            rated = synchronous * (1.0 - slip);
        }
        c.gearbox = Some(gb);
        c.motor = if kind == DriveKind::VfdAmt {
            MotorSpec::Vfd {
                rated,
                max_torque: breakdown,
                rotor_inertia,
                speed_gain: None,
            }
        } else {
            MotorSpec::Kloss {
                synchronous,
                rated,
                breakdown,
                critical_slip,
                rotor_inertia,
            }
        };
        let dry = kind == DriveKind::KlossDry || (kind == DriveKind::VfdAmt && r.chance(0.5));
        c.clutch = Some(if dry {
            let friction = r.uniform(0.25, 0.4);
            let touch_point = r.uniform(1e-3, 5e-3);
            let max_travel = touch_point + r.uniform(5e-3, 15e-3);
            let d = max_travel - touch_point;
            let capacity = breakdown * r.uniform(1.3, 2.0);
            let (f1, f2) = (r.uniform(0.3, 1.0), r.uniform(0.0, 1.0));
            let f3 = r.uniform(0.0, 1.0);
            let sum = f1 + f2 + f3;
            ClutchSpec::Dry {
                friction,
                k1: capacity * f1 / sum / (friction * d),
                k2: capacity * f2 / sum / (friction * d * d),
                k3: capacity * f3 / sum / (friction * d * d * d),
                touch_point,
                max_travel,
                // The actuator must have retracted before the gap closes:
                // eight time constants within open + neutral + select +
                // engage_gear leave e^-8 of the travel.
                actuator_time: r
                    .uniform(0.02, 0.1)
                    .min(shift.map_or(0.5, |s| s[1] + s[2] + s[3] + s[4]) / 8.0),
            }
        } else {
            ClutchSpec::TorqueControlled {
                capacity: breakdown * r.uniform(1.0, 1.5),
            }
        });
    } else {
        let (kind_name, peak_factor, n) = match r.int(0, 3) {
            0 => ("sine", PI / 2.0, 4),
            1 => ("triangular", 2.0, 4),
            2 => {
                let n = r.int(4, 8) as u32;
                ("trapezoid", n as f64 / (n as f64 - 1.0), n)
            }
            _ => ("parabolic", 1.5, 4),
        };
        let a = r.log_uniform(0.04, 0.22);
        let time = peak_factor * target_speed / a;
        a_peak = a;
        c.start = StartSpec::Curve {
            kind: kind_name,
            n,
            time,
        };
        let rated = *r.pick(&[1480.0, 1485.0, 990.0, 2970.0]) * RPM;
        c.reducer_ratio = rated * pulley_radius / target_speed;
        let rotor_inertia = r.uniform(0.5, 10.0);
        let rim = pulley_radius / c.reducer_ratio;
        let inertia_at_motor = rotor_inertia
            + (reducer_inertia + pulley_inertia) / (c.reducer_ratio * c.reducer_ratio)
            + m_b * rim * rim;
        let need = (c.resistance + lift_force.abs()) * rim / reducer_efficiency
            + inertia_at_motor * a / rim;
        let max_torque = need * r.uniform(1.6, 3.0);
        c.motor = MotorSpec::Vfd {
            rated,
            max_torque,
            rotor_inertia,
            speed_gain: if r.chance(0.2) {
                // Full torque at 5 % to 20 % speed error (the default is 10 %).
                Some(max_torque / (r.uniform(0.05, 0.2) * rated))
            } else {
                None
            },
        };
    }

    // A second drive (issue 8) comes from a stream of its own, so that every
    // other parameter of a seed is what it was before the tail drives
    // existed. Only what the checker accepts today: a direct VFD chain like
    // the head's at the tail pulley under a curve start, following the
    // head's torque or on a droop line of its own, maybe switched on late.
    let mut tail_stream = SplitMix64::new(seed ^ 0x7a11_d21e_0000_0000);
    if let (DriveKind::VfdCurve, Some(_), StartSpec::Curve { time, .. }) =
        (kind, c.tail_after, &c.start)
    {
        if tail_stream.chance(0.6) {
            let d = &mut tail_stream;
            let sharing = if d.chance(0.5) {
                SharingSpec::Follower {
                    torque_ratio: d.uniform(0.3, 1.0),
                }
            } else {
                // Small droops: the belt settles d T / T_lim below its
                // target, which must stay within the start verdict's 2 %.
                SharingSpec::Droop {
                    droop: d.uniform(0.005, 0.03),
                    head_droop: if d.chance(0.8) {
                        d.uniform(0.005, 0.03)
                    } else {
                        0.0
                    },
                }
            };
            let start_delay = if d.chance(0.3) {
                d.uniform(0.0, 0.3) * time
            } else {
                0.0
            };
            c.tail_drive = Some(TailDriveSpec {
                sharing,
                start_delay,
                pulley_friction: d.uniform(0.3, 0.45),
                pulley_wrap_deg: d.uniform(180.0, 200.0),
                pulley_inertia: c.tail_mass * pulley_radius * pulley_radius,
            });
        }
    }

    // Take-up: the loose side holds the start's drive force with a slip
    // margin of 2.5 to 4 (eq. 13), and keeps the belt in tension where it
    // hangs lowest at rest.
    let euler = (pulley_friction * pulley_wrap_deg.to_radians()).exp();
    // At rest the resistance is zero (it is smoothed through v = 0), so a
    // downhill belt hangs on the pulley with its whole net lift.
    let start_force = (c.resistance + lift_force.max(0.0)).max(-lift_force) + m_b * a_peak;
    // A gearbox whose synchroniser would jolt the belt harder than the start
    // itself pulls is not one an engineer would pair with this belt: its
    // input shaft is made light enough that the jolt's bound stays within
    // half the start's drive force (the force scales with J_i).
    let jolt = synchroniser_force(&c);
    if jolt > 0.5 * start_force {
        if let Some(g) = c.gearbox.as_mut() {
            g.input_inertia *= 0.5 * start_force / jolt;
        }
    }
    let drive_force = start_force.max(synchroniser_force(&c));
    // A further AMT drive at the tail (issue 8, "Several AMT drives"), from
    // a stream of its own, so that every other parameter of a seed is what it
    // was before: a copy of the programme drive's chain scaled by f in
    // torque (so its share of the belt is f / (1 + f)), with its own pulley
    // radius and a gear table scaled by c, and the reducer ratio that gives
    // every gear the programme drive's designed belt speed.
    let mut amt_stream = SplitMix64::new(seed ^ 0xa3d7_2d21_0000_0000);
    if let (true, Some(_), Some(head_gearbox), Some(head_clutch)) =
        (amt, c.tail_after, &c.gearbox, &c.clutch)
    {
        if amt_stream.chance(0.35) {
            c.further_amt = Some(further_amt_drive(
                &mut amt_stream,
                &c,
                head_gearbox,
                head_clutch,
            ));
        }
    }
    let margin = r.uniform(2.5, 4.0);
    let hang = c
        .segments
        .iter()
        .map(|s| s.belt * G_N * s.lift.abs())
        .sum::<f64>();
    // On a downhill belt at rest the head side is the low one, F_2 + G
    // (G < 0), so the loose side carries |G| on top.
    let mut loose = (margin * drive_force / (euler - 1.0) + (-lift_force).max(0.0))
        .max(3.0 * hang + c.resistance);
    // A tail drive's loose side is the return strand's tension less its own
    // pull F_k: the take-up's strand must give it F_k (1 + margin / (e^(mu
    // alpha) - 1)) (the return strand's own resistance left as a reserve).
    if let Some(tail) = &c.tail_drive {
        let tail_euler = (tail.pulley_friction * tail.pulley_wrap_deg.to_radians()).exp();
        let tail_force = tail.share() * drive_force;
        loose = loose.max(tail_force * (1.0 + margin / (tail_euler - 1.0)));
    }
    // A further AMT drive takes its share f / (1 + f) of the start's force,
    // and its own synchroniser pushes f times the head's jolt through its
    // pulley (the chain scaled by f, referred to the motor, as the head's).
    if let Some(f) = &c.further_amt {
        let tail_euler = (f.pulley_friction * f.pulley_wrap_deg.to_radians()).exp();
        let tail_force =
            (f.scale / (1.0 + f.scale) * start_force).max(f.scale * synchroniser_force(&c));
        loose = loose.max(tail_force * (1.0 + margin / (tail_euler - 1.0)));
    }
    c.take_up = if r.chance(0.7) {
        let force = 2.0 * loose;
        TakeUpSpec::Gravity {
            force,
            mass: force / G_N * r.uniform(0.3, 1.0),
            travel: None,
        }
    } else {
        // A fixed take-up keeps the loop's length, so the loose side falls
        // while the tight side rises: by about half the added drive force in
        // a uniform loop, twice that with the start's dynamic overshoot
        // (finding 8 of issue 7: the running loose side, not the pretension).
        TakeUpSpec::Fixed {
            pretension: loose + drive_force,
        }
    };
    // Settling after the start: six decay times of the lowest mode, at
    // least 5 s.
    // Without a hold after the last ramp the TCU closes the clutch's slip
    // over a quarter of that ramp, after the programme's end.
    let closing = match &c.start {
        StartSpec::Segmented { steps, .. } => steps.last().map_or(0.0, |(ramp, _)| ramp / 4.0),
        StartSpec::Curve { .. } => 0.0,
    };
    // A VFD's speed loop settles with the time constant J / K_p of the
    // whole drive reduced to the motor (the default gain gives full torque
    // at 10 % speed error).
    let speed_loop = match &c.motor {
        MotorSpec::Vfd {
            rated,
            max_torque,
            rotor_inertia,
            speed_gain,
        } => {
            let gain = speed_gain.unwrap_or(max_torque / (0.1 * rated));
            let ratio = c.reducer_ratio
                * c.gearbox
                    .as_ref()
                    .and_then(|g| g.gears.last().copied())
                    .unwrap_or(1.0);
            let rim = pulley_radius / ratio;
            let inertia = rotor_inertia
                + (reducer_inertia + pulley_inertia) / (ratio * ratio)
                + m_b * rim * rim;
            // A PI loop (integral time T_i, 1 s by default) on an inertia:
            // J s^2 + K s + K / T_i = 0 decays at K / 2J when underdamped and
            // near 1 / T_i when overdamped.
            (2.0 * inertia / gain).max(1.0)
        }
        MotorSpec::Kloss { .. } => 0.0,
    };
    c.settle = (6.0 / (zeta * omega))
        .max(12.0 * speed_loop)
        .clamp(5.0, 150.0)
        + closing;
    // A winch take-up in place of a counterweight (issue 8), from a stream of
    // its own: it holds the same strand tension, its tension error decays
    // as exp(-omega_b t) (docs/model.md), so the run settles for 12 / omega_b
    // more; its travel covers twice the stretch the start's whole drive
    // force could put into the loop, and its speed limit is drawn.
    let mut winch_stream = SplitMix64::new(seed ^ 0x3141_1c40_0000_0000);
    if let TakeUpSpec::Gravity { force, .. } = c.take_up {
        if winch_stream.chance(0.3) {
            let w = &mut winch_stream;
            let bandwidth = w.uniform(0.5, 3.0);
            let compliance = loop_length / c.axial_rigidity;
            // A winch lies between a take-up that holds its tension and a
            // fixed one (docs/model.md), and without a carriage inertia of
            // its own it reflects the belt's waves unlike a counterweight
            // (seed 7019 slipped at F_t / 2 in a ramp shorter than the belt's
            // period), so it is sized by the fixed take-up's rule: the loose
            // side plus the start's drive force.
            c.take_up = TakeUpSpec::Winch {
                set_tension: force / 2.0 + drive_force,
                bandwidth,
                travel: 2.0 * drive_force * compliance + 0.05,
                speed_limit: w.uniform(0.05, 0.5),
            };
            c.settle = c.settle.max(12.0 / bandwidth + closing);
        }
    }
    // A gravity take-up with a short `travel` (issue 10), from a stream of
    // its own: below the hand estimate of the settled excursion, so that the
    // carriage reaches its end stop in the start. Running, the tension rises
    // from the take-up round the loop by the resistance, on average by about
    // F_f / 2 over the loop's compliance L / EA; the carriage takes up both
    // strands, so it travels y ~ F_f L / (4 EA) (the lift is the same at rest
    // and running, and moves nothing). Held at its stop, the loop's length is
    // fixed and the loose side falls as a fixed take-up's does (finding 8 of
    // issue 7): the counterweight is made heavier by the start's drive force
    // on each strand, the fixed take-up's rule.
    let mut travel_stream = SplitMix64::new(seed ^ 0x57a0_7b1e_0000_0000);
    if let TakeUpSpec::Gravity { force, mass, .. } = c.take_up {
        if travel_stream.chance(0.3) {
            let excursion = c.resistance * loop_length / (4.0 * c.axial_rigidity);
            let heavier = (force + 2.0 * drive_force) / force;
            c.take_up = TakeUpSpec::Gravity {
                force: force * heavier,
                mass: mass * heavier,
                travel: Some(excursion * travel_stream.uniform(0.2, 0.8)),
            };
        }
    }
    // A third of the cases are written from engineering inputs (issue 10).
    // Their draws come from a stream of their own, so that every other
    // parameter of a seed is what it was before the engineering form
    // existed.
    let mut e = SplitMix64::new(seed ^ 0xe191_0ee2_0000_0000);
    if c.stiffness_per_metre && c.idler_field.is_some() && e.chance(1.0 / 3.0) {
        c.engineering = Some(EngineeringForm {
            width: e.uniform(0.65, 2.0),
            pitch_carry: e.uniform(1.0, 1.8),
            pitch_return: e.uniform(2.4, 4.0),
            damping_ratio: e.chance(0.5).then_some(zeta),
        });
    }
    c
}

/// The TCU's largest torque need at the motor shaft over the gears (eq. 23
/// at the end of each plateau, as `conv::design::breakdown_torque` takes it).
fn torque_need(c: &Conveyor, g: &GearboxSpec, m_b: f64, lift: f64, rated: f64) -> f64 {
    let StartSpec::Segmented { steps, .. } = &c.start else {
        return 0.0;
    };
    let (r_d, i_r) = (c.pulley_radius, c.reducer_ratio);
    let j_o =
        g.output_inertia + (c.reducer_inertia + c.pulley_inertia + m_b * r_d * r_d) / (i_r * i_r);
    let t_f = (c.resistance + lift.max(0.0)) * r_d / (i_r * c.reducer_efficiency);
    let mut previous = 0.0;
    let mut worst: f64 = 0.0;
    for (&i_g, &(ramp, _)) in g.gears.iter().zip(steps) {
        let v = rated * r_d / (i_g * i_r);
        let a = (v - previous) / (0.75 * ramp);
        let speed = previous + 0.625 * a * ramp;
        let w_o = speed * i_r / r_d;
        let alpha = a * i_r / r_d;
        let eta = g.efficiency;
        let need = ((g.input_inertia * i_g * i_g * eta + j_o) * alpha
            + (g.input_damping * i_g * i_g * eta + g.output_damping) * w_o
            + t_f)
            / (i_g * eta);
        worst = worst.max(need);
        previous = v;
    }
    worst
}

/// The largest belt force the synchroniser pushes through the drive pulley in
/// an upshift, N (docs/model.md, "Synchroniser"). In `EngageGear` it brings
/// the input shaft from the old gear's speed `i_k w_o` to the new one's
/// `i_(k+1) w_o` with a viscous torque `T_s = c_s slip`, `c_s = J_i / tau`,
/// `tau = t_engage / 6`; its reaction `i_(k+1) T_s` on the output side is
/// largest at the phase's start.
/// Taken whole as belt force at the rim (none of it kept by the output side's
/// inertia), this bounds the jolt, and the take-up is sized to hold it with
/// the same slip margin as the start's drive force.
fn synchroniser_force(c: &Conveyor) -> f64 {
    let Some(g) = &c.gearbox else {
        return 0.0;
    };
    let engage = g.shift.map_or(0.2, |s| s[4]);
    let top = *g.gears.last().expect("a gearbox has gears");
    g.gears
        .windows(2)
        .map(|pair| {
            let (old, new) = (pair[0], pair[1]);
            // Output speed at the old gear's designed belt speed.
            let output_speed = c.target_speed * top / old * c.reducer_ratio / c.pulley_radius;
            let slip = (old - new) * output_speed;
            let coefficient = conv_sim::synchroniser::coefficient(g.input_inertia, engage);
            new * coefficient * slip * c.reducer_ratio / c.pulley_radius
        })
        .fold(0.0, f64::max)
}

/// A further AMT drive for the conveyor `c` (see `FurtherAmtSpec`). With
/// the head's rated speed `n`, the designed belt speed of gear k is
/// `n r_d / (i_g,k i_r)`; the copy's gears are `c i_g,k` and its pulley
/// radius `r_t`, so `i_r,t = i_r r_t / (r_d c)` makes `i_g,t,k i_r,t / r_t =
/// i_g,k i_r / r_d` in every gear: the motor turns at the same speed for a
/// belt speed, and each torque referred to the motor scales by f. An
/// output-side quantity is referred to the motor through `1 / i_g^2`
/// (gearbox output) or `1 / (i_g i_r)^2` (reducer), hence the factors c^2
/// and (r_t / r_d)^2.
fn further_amt_drive(
    d: &mut SplitMix64,
    c: &Conveyor,
    head_gearbox: &GearboxSpec,
    head_clutch: &ClutchSpec,
) -> FurtherAmtSpec {
    let f = d.uniform(0.3, 1.0);
    let gear_scale = d.uniform(0.8, 1.25);
    let pulley_radius = d.uniform(0.3, 0.7);
    let radius_ratio = pulley_radius / c.pulley_radius;
    let motor = match &c.motor {
        MotorSpec::Kloss {
            synchronous,
            rated,
            breakdown,
            critical_slip,
            rotor_inertia,
        } => MotorSpec::Kloss {
            synchronous: *synchronous,
            rated: *rated,
            breakdown: f * breakdown,
            critical_slip: *critical_slip,
            rotor_inertia: f * rotor_inertia,
        },
        MotorSpec::Vfd {
            rated,
            max_torque,
            rotor_inertia,
            speed_gain,
        } => MotorSpec::Vfd {
            rated: *rated,
            max_torque: f * max_torque,
            rotor_inertia: f * rotor_inertia,
            speed_gain: speed_gain.map(|g| f * g),
        },
    };
    let clutch = match head_clutch {
        ClutchSpec::TorqueControlled { capacity } => ClutchSpec::TorqueControlled {
            capacity: f * capacity,
        },
        ClutchSpec::Dry {
            friction,
            k1,
            k2,
            k3,
            touch_point,
            max_travel,
            actuator_time,
        } => ClutchSpec::Dry {
            friction: *friction,
            k1: f * k1,
            k2: f * k2,
            k3: f * k3,
            touch_point: *touch_point,
            max_travel: *max_travel,
            actuator_time: *actuator_time,
        },
    };
    let g = head_gearbox;
    let gearbox = GearboxSpec {
        input_inertia: f * g.input_inertia,
        output_inertia: f * g.output_inertia * gear_scale * gear_scale,
        input_damping: f * g.input_damping,
        output_damping: f * g.output_damping * gear_scale * gear_scale,
        efficiency: g.efficiency,
        gears: g.gears.iter().map(|i| gear_scale * i).collect(),
        shift: g.shift,
    };
    let n_gears = gearbox.gears.len();
    FurtherAmtSpec {
        scale: f,
        gear_scale,
        motor,
        clutch,
        gearbox,
        reducer_ratio: c.reducer_ratio * radius_ratio / gear_scale,
        reducer_inertia: f * c.reducer_inertia * radius_ratio * radius_ratio,
        pulley_radius,
        pulley_friction: d.uniform(0.3, 0.45),
        pulley_wrap_deg: d.uniform(180.0, 200.0),
        pulley_inertia: c.tail_mass * pulley_radius * pulley_radius,
        mistuned_gear: d.int(0, n_gears - 1),
        // 1 / 1.03 and 1 / 0.97 put the designed speed 2.9 % and 3.1 % off,
        // three times `runnable`'s 1 % tolerance.
        mistune: if d.chance(0.5) { 1.03 } else { 0.97 },
    }
}

impl Conveyor {
    /// The same conveyor with the further AMT drive's gear `mistuned_gear`
    /// 3 % off the programme drive's designed speed: `runnable` must refuse
    /// it (`conv::model::unsupported`) rather than simulate it.
    pub fn mistuned(&self) -> Option<Conveyor> {
        let mut c = self.clone();
        let f = c.further_amt.as_mut()?;
        f.gearbox.gears[f.mistuned_gear] *= f.mistune;
        Some(c)
    }
}

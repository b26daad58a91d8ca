//! The checked scenario: what the checker hands to the model. Every physical
//! value is in SI base units (rad for angles, rad/s for angular speeds) and
//! carries the span of the text that set it, so that design checks and the
//! simulator can point back at the input. Optional inputs with defaults carry
//! the span of their block header.

use conv_syntax::Span;

/// A value in SI base units plus where it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Val {
    pub si: f64,
    pub span: Span,
    /// True when the value is the schema's default, not written by the user.
    pub defaulted: bool,
}

impl Val {
    pub fn new(si: f64, span: Span) -> Val {
        Val {
            si,
            span,
            defaulted: false,
        }
    }

    pub fn default_at(si: f64, span: Span) -> Val {
        Val {
            si,
            span,
            defaulted: true,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The label of the `scenario` block (`scenario "li2022-amt-8-gear"`).
    pub name: String,
    pub title: Option<String>,
    pub span: Span,
    /// Drives in the order written; at least one.
    pub drives: Vec<Drive>,
    pub belt: Belt,
    pub take_up: TakeUp,
    pub start: Start,
    /// What follows the start on the programme's one timeline: a stop at a
    /// time (`stop coast { at = 60 s }`), or none (the drive runs on to
    /// `simulate.until`).
    pub stop: Option<Stop>,
    pub simulate: Simulate,
    pub limits: Limits,
    pub probes: Vec<Probe>,
    pub expectations: Vec<Expectation>,
}

/// Design limits used by the static checks and by report verdicts.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Largest allowed belt acceleration (and a `stop ramp`'s deceleration); default 0.3 m/s^2 (the industrial limit the paper quotes).
    pub max_acceleration: Val,
    /// Least allowed drive-pulley slip margin F_2 (e^(mu alpha) - 1) / (F_1 - F_2); default 1.0.
    pub min_slip_margin: Val,
    /// A ramp should last at least this many fundamental belt periods; default 3.
    pub min_ramp_periods: Val,
    /// Damping torque at rated speed above this fraction of the motor's rated torque is implausible; default 0.2.
    pub max_drag_fraction: Val,
    /// Longest time any carry-strand element may be slack before
    /// `end_of_start`, s; default 0 s (the carry strand stays taut).
    pub max_carry_slack_time: Val,
    /// Largest force allowed on a gravity take-up's end stops, N; default
    /// 0 N (the carriage is not held at a stop).
    pub max_take_up_stop_force: Val,
    /// Least belt safety factor after the start, if written; otherwise the
    /// DIN 22101 value for the belt's class (`conv_model::standard`).
    pub min_safety_factor: Option<Val>,
    /// Least belt safety factor during the start, if written.
    pub min_safety_factor_start: Option<Val>,
    /// Largest sag ratio h/a between idler sets after the start; default 0.01.
    pub max_sag_ratio: Val,
    /// Largest sag ratio h/a during the start; default 0.02.
    pub max_sag_ratio_start: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    pub name: String,
    pub span: Span,
    /// Index into `Belt::elements` of the pulley this drive turns. The head
    /// drive (named `head`, or the first drive without `at`) turns the loop's
    /// start, which is `DriveLocation::Head`.
    pub at: DriveLocation,
    pub motor: Motor,
    pub clutch: Option<Clutch>,
    pub gearbox: Option<Gearbox>,
    pub reducer: Reducer,
    pub pulley: DrivePulley,
    /// How long after the programme's t = 0 this drive is switched on, s
    /// (`start_delay`; 0 for the programme drive, whose start is t = 0).
    pub start_delay: Val,
    /// VFD master-follower load sharing: this drive's torque command is
    /// `torque_ratio` times its master's (`follows`, `torque_ratio`).
    pub follows: Option<Follows>,
    /// Flywheels on the drive's shafts (`flywheel motor`, `flywheel
    /// reducer_input`), as written.
    pub flywheels: Vec<Flywheel>,
    /// A holdback (backstop) on the drive's pulley shaft, if it has one.
    pub holdback: Option<Holdback>,
    /// A `trip` of this drive, if the programme has one.
    pub trip: Option<Trip>,
}

/// A drive trip (`trip { drive = tail  at = 60 s  time_constant = 0.5 s }`):
/// from `at` the drive's motor torque is multiplied by
/// `exp(-(t - at) / tau)` (docs/model.md, "A drive trip").
#[derive(Clone, Debug, PartialEq)]
pub struct Trip {
    /// The `trip` block's header.
    pub span: Span,
    /// When the drive trips: at a time (`at`, s from the run's start), or
    /// when a condition first holds (`when { ... }`).
    pub trigger: Trigger,
    /// tau, s (0: the torque falls to zero at once).
    pub time_constant: Val,
}

impl Trip {
    /// The trip's time when it is written as one, or once the run has found
    /// its condition to hold (`fired_at`); `None` before.
    pub fn at(&self) -> Option<&Val> {
        self.trigger.at()
    }

    /// This trip written at `t` (s), the time the run found its condition
    /// to hold: from there it is the trip written `at = t` (the time's span
    /// is the condition's).
    pub fn fired_at(&self, t: f64) -> Trip {
        let span = match &self.trigger {
            Trigger::At(at) => at.span,
            Trigger::When(c) => c.span,
        };
        Trip {
            trigger: Trigger::At(Val::new(t, span)),
            ..self.clone()
        }
    }

    /// The factor on the drive's motor torque at `t`, with its rate in
    /// time: 1 before `at`, `exp(-(t - at) / tau)` from it (0 from `at` on
    /// for `tau = 0`); 1 while a trip on a condition has not fired.
    pub fn torque_factor(&self, t: f64) -> (f64, f64) {
        let Some(at) = self.at() else {
            return (1.0, 0.0);
        };
        let (at, tau) = (at.si, self.time_constant.si);
        if t < at {
            (1.0, 0.0)
        } else if tau > 0.0 {
            let factor = (-(t - at) / tau).exp();
            (factor, -factor / tau)
        } else {
            (0.0, 0.0)
        }
    }
}

/// A holdback (backstop): a one-way clutch on the drive pulley's shaft that
/// lets it turn forward and locks it against turning back (docs/model.md,
/// "Holdback").
#[derive(Clone, Debug, PartialEq)]
pub struct Holdback {
    pub span: Span,
    /// The torque it is rated to hold at the pulley shaft, N*m, if given
    /// (a verdict then judges the torque it held).
    pub capacity: Option<Val>,
}

/// A flywheel: extra inertia on one shaft of a drive, a common way to
/// lengthen a coast-down (docs/model.md, "Flywheels").
#[derive(Clone, Debug, PartialEq)]
pub struct Flywheel {
    pub span: Span,
    pub shaft: FlywheelShaft,
    /// kg*m^2, about its shaft.
    pub inertia: Val,
}

/// The shaft a flywheel sits on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlywheelShaft {
    /// The motor shaft: it turns with the rotor (`J_m`).
    Motor,
    /// The reducer's input shaft, the gearbox's output (`J_t`); without a
    /// gearbox the shaft between motor and reducer.
    ReducerInput,
}

/// A shaft of a drive a brake can act on (`stop brake { on = ... }`). The
/// names are the flywheels' labels (`flywheel motor`, `flywheel
/// reducer_input`) and the pulley's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shaft {
    /// The motor shaft, turning with the rotor at motor speed (behind the
    /// clutch from the belt's side).
    Motor,
    /// The reducer's input shaft, the gearbox's output (`w_o`).
    ReducerInput,
    /// The drive pulley's shaft, the reducer's output (`w_o / i_r`).
    Pulley,
}

impl Shaft {
    /// Every shaft, in power-flow order.
    pub const ALL: [Shaft; 3] = [Shaft::Motor, Shaft::ReducerInput, Shaft::Pulley];

    /// The shaft's name in the language.
    pub fn name(self) -> &'static str {
        match self {
            Shaft::Motor => "motor",
            Shaft::ReducerInput => "reducer_input",
            Shaft::Pulley => "pulley",
        }
    }

    /// The shaft called `name`, if any.
    pub fn from_name(name: &str) -> Option<Shaft> {
        Shaft::ALL.into_iter().find(|s| s.name() == name)
    }
}

impl Drive {
    /// The inertia on the motor shaft, kg*m^2: the rotor's and every
    /// flywheel's there. The one sum the model and the design checks read.
    pub fn motor_shaft_inertia(&self) -> f64 {
        let rotor = match &self.motor {
            Motor::Induction(m) => m.rotor_inertia.si,
            Motor::Vfd(m) => m.rotor_inertia.si,
        };
        rotor + self.flywheel_inertia(FlywheelShaft::Motor)
    }

    /// The flywheels' inertia on `shaft`, kg*m^2.
    pub fn flywheel_inertia(&self, shaft: FlywheelShaft) -> f64 {
        self.flywheels
            .iter()
            .filter(|f| f.shaft == shaft)
            .map(|f| f.inertia.si)
            .sum()
    }
}

/// `follows = MASTER` with `torque_ratio`: a follower VFD has no speed loop
/// of its own; its motor-torque command is `torque_ratio` times the master's.
#[derive(Clone, Debug, PartialEq)]
pub struct Follows {
    /// Index into `Scenario::drives` of the master.
    pub master: usize,
    /// Where `follows` is written.
    pub span: Span,
    /// Follower's motor-torque command per unit of the master's.
    pub torque_ratio: Val,
}

/// A drive with its place in the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedDrive<'a> {
    /// Index into `Scenario::drives` (the order written).
    pub index: usize,
    pub drive: &'a Drive,
    pub place: DriveLocation,
}

/// Every drive with its place, in running order around the loop from the
/// head pulley (drives at the same place keep the order written). This is
/// the one drive lookup: the programme drive
/// (`timeline::programme_drive`), the ring's drive nodes, the model's
/// preconditions and the design checks all ask it.
pub fn drives_in_loop(drives: &[Drive]) -> Vec<PlacedDrive<'_>> {
    let mut placed: Vec<PlacedDrive<'_>> = drives
        .iter()
        .enumerate()
        .map(|(index, drive)| PlacedDrive {
            index,
            drive,
            place: drive.at,
        })
        .collect();
    placed.sort_by_key(|p| match p.place {
        DriveLocation::Head => 0,
        DriveLocation::Pulley(element) => element + 1,
    });
    placed
}

impl Scenario {
    /// [`drives_in_loop`] of this scenario's drives.
    pub fn drives_in_loop(&self) -> Vec<PlacedDrive<'_>> {
        drives_in_loop(&self.drives)
    }

    /// The drive that runs the start programme, with its index into
    /// `drives` (`timeline::programme_drive`).
    pub fn programme_drive(&self) -> Option<(usize, &Drive)> {
        crate::timeline::programme_drive(&self.drives)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveLocation {
    /// The head pulley: the start (and end) of the loop.
    Head,
    /// A pulley in the loop, by index into `Belt::elements`.
    Pulley(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Motor {
    /// Three-phase induction motor on the Kloss curve (eq. 25).
    Induction(InductionMotor),
    /// A speed-controlled (VFD) motor whose speed follows the start curve,
    /// limited by its torque.
    Vfd(VfdMotor),
}

#[derive(Clone, Debug, PartialEq)]
pub struct InductionMotor {
    pub span: Span,
    /// n_1, rad/s.
    pub synchronous_speed: Val,
    /// Rated speed, rad/s.
    pub rated_speed: Val,
    /// T_max, N*m.
    pub breakdown_torque: Val,
    /// s_m, dimensionless.
    pub critical_slip: Val,
    /// kg*m^2.
    pub rotor_inertia: Val,
    /// Rated power, W, if given; the design check `motor_nameplate` holds it
    /// against the Kloss curve.
    pub rated_power: Option<Val>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct VfdMotor {
    pub span: Span,
    /// Motor speed at which the belt reaches the target speed, rad/s.
    pub rated_speed: Val,
    /// Torque limit of the drive, N*m.
    pub max_torque: Val,
    pub rotor_inertia: Val,
    /// Proportional gain of the speed loop, N*m per rad/s.
    pub speed_gain: Val,
    /// Integral time of the PI speed loop, s.
    pub integral_time: Val,
    /// Speed droop: the speed reference is lowered by `droop` x rated speed
    /// x (torque / max torque); 0 for none.
    pub droop: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Clutch {
    /// Delivers the torque the TCU's eq. 23 law asks for, up to `capacity`
    /// (the paper's own simulation, Li & Li 2022, section 4.1).
    TorqueControlled { span: Span, capacity: Val },
    /// Torque from actuator travel, eq. 7: mu [K1 d + K2 d^2 + K3 d^3], d = x - x0.
    Dry(DryClutch),
}

#[derive(Clone, Debug, PartialEq)]
pub struct DryClutch {
    pub span: Span,
    pub facing_friction: Val,
    /// N*m per m of travel beyond the touch point (K1 already includes the friction radius).
    pub k1: Val,
    pub k2: Val,
    pub k3: Val,
    /// x0, m.
    pub touch_point: Val,
    /// Full actuator travel, m.
    pub max_travel: Val,
    /// Actuator time constant, s.
    pub actuator_time: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Gearbox {
    pub span: Span,
    /// J_i, kg*m^2.
    pub input_inertia: Val,
    /// J_t (the paper's output-side inertia of the AMT), kg*m^2.
    pub output_inertia: Val,
    /// C_i, N*m*s/rad.
    pub input_damping: Val,
    /// C_o, N*m*s/rad.
    pub output_damping: Val,
    /// eta_g, 0..1.
    pub efficiency: Val,
    /// i_g per gear, gear 1 first; strictly decreasing.
    pub gears: Vec<Val>,
    pub gears_span: Span,
    pub shift: ShiftTiming,
}

/// The upshift sequence of Li & Li 2022, section 4.1, each phase a duration in s.
#[derive(Clone, Debug, PartialEq)]
pub struct ShiftTiming {
    pub span: Span,
    /// Clutch torque falls to zero.
    pub release: Val,
    /// Clutch open, no torque.
    pub open: Val,
    /// Gear lever to neutral.
    pub neutral: Val,
    /// Select the new gate.
    pub select: Val,
    /// Into the higher gear (synchroniser).
    pub engage_gear: Val,
    /// Clutch closes the bearing gap, no torque.
    pub close_gap: Val,
    /// Torque rises to the touch (half-engagement) point.
    pub touch: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Reducer {
    pub span: Span,
    /// i_r.
    pub ratio: Val,
    /// J_r at the reducer's output shaft, kg*m^2.
    pub inertia: Val,
    /// eta_r, 0..1.
    pub efficiency: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DrivePulley {
    pub span: Span,
    /// r_d, m.
    pub radius: Val,
    /// alpha, rad.
    pub wrap: Val,
    /// mu between belt and lagging.
    pub friction: Val,
    /// Pulley inertia about its shaft, kg*m^2 (0 when lumped in the belt mass).
    pub inertia: Val,
    /// v_c, the creep speed of the belt on the lagging, m/s: the slip speed
    /// at which the regularised Coulomb law passes 76 % (tanh 1) of the
    /// Euler-Eytelwein capacity (docs/model.md, "Drive-pulley slip").
    pub creep_speed: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Belt {
    pub span: Span,
    /// The loop in running order from the head pulley.
    pub elements: Vec<BeltElement>,
    pub stiffness: Spread,
    /// The belt's damping as written, or EA tau per metre from its class.
    /// For a class that gives a damping ratio instead (`Rheology::DampingRatio`)
    /// the damping depends on the belt's lowest mode, which only the ring
    /// knows: the value here is then NaN, and the ring's elements carry the
    /// damping (`conv_model::ring::discretise`) - read those, never this.
    pub damping: Spread,
    /// Total resistance F_f, N, spread over units in proportion to moving mass
    /// unless a segment gives its own.
    pub resistance: Option<Val>,
    /// Speed below which Coulomb resistance is smoothed (tanh(v / v_s)), m/s.
    pub resistance_smoothing: Val,
    /// Tension width over which an element's tension-only law is smoothed
    /// at slack, N (`T_delta`; default: 1 % of the take-up's strand tension
    /// at rest, `Belt::slack_smoothing_or_default`).
    pub slack_smoothing: Option<Val>,
    /// Belt width B, m, if given (needed by a belt `class`).
    pub width: Option<Val>,
    /// The belt's rated breaking strength, whole belt: the class's strength
    /// per width times `width`, N. `None` without a class.
    pub rated_strength: Option<Val>,
    /// The belt's specification (steel-cord or fabric class), if given: it
    /// supplies the belt's mass per metre, EA and damping.
    pub class: Option<BeltClass>,
    /// DIN 22101 / ISO 5048 running resistance, if given: each segment
    /// without its own `resistance` gets its main resistance, the loop the
    /// secondary resistances (`conv_model::resistance`).
    pub din22101: Option<Din22101>,
    /// Starting (breakaway) resistance above the running one, if given.
    pub breakaway: Option<Breakaway>,
}

/// A belt class: the numbers a belt specification (DIN 22131 / ISO 15236
/// steel-cord, DIN 22102 / ISO 14890 fabric) gives per unit width.
#[derive(Clone, Debug, PartialEq)]
pub struct BeltClass {
    pub span: Span,
    pub kind: BeltClassKind,
    /// Rated (minimum) breaking strength per width, N/m (`ST 2000` = 2000 N/mm).
    pub strength_per_width: Val,
    /// Mass of the belt per square metre, kg/m^2.
    pub mass_per_area: Val,
    /// Longitudinal elastic modulus per width (EA / B), N/m.
    pub modulus_per_width: Val,
    /// The belt's damping (its rheology), one of two ways.
    pub rheology: Rheology,
}

/// How a belt class gives its damping (a Kelvin-Voigt belt: the damper
/// force is `tau` times the spring's rate, `c = EA tau` per metre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rheology {
    /// `relaxation_time`: tau = c / k, s.
    RelaxationTime(Val),
    /// `damping_ratio`: zeta of the belt's lowest mode with the drive
    /// pulley's rim held (`conv_model::modal::belt_modes_held`), 1; the
    /// ring turns it into tau = 2 zeta / omega_1 (`conv_model::ring`).
    DampingRatio(Val),
}

impl BeltClass {
    /// The damping ratio of the lowest belt mode, when the class gives its
    /// damping that way.
    pub fn damping_ratio(&self) -> Option<f64> {
        match self.rheology {
            Rheology::DampingRatio(z) => Some(z.si),
            Rheology::RelaxationTime(_) => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BeltClassKind {
    SteelCord,
    Fabric,
}

impl BeltClass {
    /// q_B, the belt's mass per metre for width `width` (m), kg/m.
    pub fn mass_per_metre(&self, width: f64) -> f64 {
        self.mass_per_area.si * width
    }

    /// EA of the whole belt for width `width` (m), N.
    pub fn axial_stiffness(&self, width: f64) -> f64 {
        self.modulus_per_width.si * width
    }
}

/// DIN 22101 (2011) / ISO 5048 running resistance, section 5 of DIN 22101:
/// `F_H = f L g (q_RO + q_RU + (2 q_B + q_G) cos delta)` summed over the
/// strands, secondary resistances `F_N` as `(C - 1) F_H` or written out.
#[derive(Clone, Debug, PartialEq)]
pub struct Din22101 {
    pub span: Span,
    /// f, the artificial friction factor.
    pub friction_factor: Val,
    pub secondary: SecondaryResistance,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SecondaryResistance {
    /// C, with `F_H + F_N = C F_H`; 1 when neither is written.
    Coefficient(Val),
    /// F_N written out, N.
    Force(Val),
}

/// The resistance at the first motion is `factor` times the running one,
/// falling to the running value as the speed rises past `speed`
/// (`conv_model::resistance::speed_factor`).
#[derive(Clone, Debug, PartialEq)]
pub struct Breakaway {
    pub span: Span,
    /// Starting over running resistance, >= 1.
    pub factor: Val,
    /// Speed scale of the fall to the running value, m/s.
    pub speed: Val,
}

/// A set of idlers on a strand: the rotating mass of one set and the set
/// pitch give the rolls' mass per metre (`Segment::idler_mass`).
#[derive(Clone, Debug, PartialEq)]
pub struct IdlerSet {
    pub span: Span,
    /// Rotating mass of the rolls of one set, kg.
    pub rotating_mass: Val,
    /// Distance between sets along the strand, m.
    pub pitch: Val,
}

impl IdlerSet {
    /// q_R, the rolls' rotating mass per metre of strand, kg/m.
    pub fn mass_per_metre(&self) -> f64 {
        self.rotating_mass.si / self.pitch.si
    }
}

impl Belt {
    /// The slack smoothing width `T_delta`, N: the field when given, else 1 %
    /// of the strand tension the take-up sets at rest (docs/model.md, "A belt
    /// that goes slack").
    pub fn slack_smoothing_or_default(&self, take_up: &TakeUp) -> f64 {
        self.slack_smoothing
            .as_ref()
            .map_or(0.01 * take_up.strand_tension(), |v| v.si)
    }

    pub fn segments(&self) -> impl Iterator<Item = &Segment> {
        self.elements.iter().filter_map(|e| match e {
            BeltElement::Segment(s) => Some(s),
            BeltElement::Pulley(_) => None,
        })
    }

    /// Every mass the start accelerates in the loop: segments (belt, load
    /// and the idler rolls' reduced mass) and pulleys, kg.
    pub fn total_mass(&self) -> f64 {
        self.elements
            .iter()
            .map(|e| match e {
                BeltElement::Segment(s) => s.moving_mass(),
                BeltElement::Pulley(p) => p.mass.si,
            })
            .sum()
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.elements.iter().position(|e| e.name() == name)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum BeltElement {
    Segment(Segment),
    Pulley(LoopPulley),
}

impl BeltElement {
    pub fn name(&self) -> &str {
        match self {
            BeltElement::Segment(s) => &s.name,
            BeltElement::Pulley(p) => &p.name,
        }
    }

    pub fn span(&self) -> Span {
        match self {
            BeltElement::Segment(s) => s.span,
            BeltElement::Pulley(p) => p.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub name: String,
    pub span: Span,
    /// The belt itself, kg (a per-metre input is already multiplied by the
    /// length): it travels along the route, so it is accelerated and lifted.
    pub mass: Val,
    /// Bulk load carried, kg: travels with the belt, accelerated and lifted.
    pub load: Val,
    /// Rotating mass of the idler rolls reduced to the belt (each roll's
    /// J / r^2), kg: it turns at belt speed, so it adds inertia and shares
    /// the resistance, but it stays in place and is not lifted.
    pub idler_mass: Val,
    /// Number of lumped units this segment is cut into.
    pub units: usize,
    pub units_span: Span,
    /// m, if given (needed for per-metre inputs).
    pub length: Option<Val>,
    /// Lift over the segment (end minus start height), m; default 0.
    pub lift: Val,
    /// This segment's share of the resistance, N, if given.
    pub resistance: Option<Val>,
    /// Bulk load per metre q_G, kg/m, when the segment's length is known
    /// (from `load` per metre, a total over the length, or `capacity`).
    pub load_per_metre: Option<f64>,
    /// The strand's idler sets, if given (they set `idler_mass`); boxed to
    /// keep `BeltElement`'s variants of similar size.
    pub idlers: Option<Box<IdlerSet>>,
    /// Special resistances on this segment (skirts, scrapers), N: added to
    /// its running resistance however that is given; default 0.
    pub special_resistance: Val,
    /// Radius of the concave vertical curve the segment runs through (its
    /// centre of curvature above the belt), m, if it has one: the belt must
    /// not lift off its idlers there (`conv_model::standard::lift_off_tension`).
    /// The SI value only: a `Val`'s span would make `BeltElement`'s
    /// variants too different in size, and no diagnostic points at it.
    pub concave_radius: Option<f64>,
}

impl Segment {
    /// The mass that travels along the route and is lifted on an incline:
    /// belt plus load, kg.
    pub fn travelling_mass(&self) -> f64 {
        self.mass.si + self.load.si
    }

    /// The mass the belt's speed moves: belt, load and the idler rolls'
    /// reduced mass, kg (inertia, kinetic energy, share of the resistance).
    pub fn moving_mass(&self) -> f64 {
        self.travelling_mass() + self.idler_mass.si
    }

    /// Distance between the strand's idler sets, m, when its idlers are given.
    pub fn idler_pitch(&self) -> Option<f64> {
        self.idlers.as_ref().map(|i| i.pitch.si)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct LoopPulley {
    pub name: String,
    pub span: Span,
    /// Equivalent translating mass, kg.
    pub mass: Val,
}

/// A stiffness or damping value with its meaning made explicit.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// N/m for stiffness, N*s/m for damping.
    pub value: Val,
    pub per: Per,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Per {
    /// The spring rate of the whole loop: the elements in series have
    /// compliance 1 / value, each its share by length (`conv_model::ring`).
    Loop,
    /// The spring rate of one unit's length of belt: an element between two
    /// units has it, a half-unit element next to a pulley twice it.
    Unit,
    /// The spring rate of one metre of belt (EA / 1 m): an element of length l
    /// has value / (l / 1 m).
    Metre,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TakeUp {
    /// A gravity take-up: a carriage of `mass` pulled by `force` (counterweight),
    /// carrying two belt strands, at `at`.
    Gravity {
        span: Span,
        force: Val,
        mass: Val,
        /// Carriage travel available from its initial position, m (either way).
        travel: Val,
        at: Location,
    },
    /// A fixed (screw) take-up: the loop is pre-tensioned to `pretension` and
    /// its length is fixed.
    Fixed {
        span: Span,
        pretension: Val,
        at: Location,
    },
    /// A tension-controlled winch take-up: a carriage carrying two belt
    /// strands, moved by a winch whose closed tension loop of `bandwidth`
    /// drives the strand tension to `set_tension`, at no more than
    /// `speed_limit`, within `travel` either way (docs/model.md, "Winch
    /// take-up").
    Winch {
        span: Span,
        /// T_set, the strand tension the winch holds, N.
        set_tension: Val,
        /// omega_b, the tension loop's bandwidth, rad/s.
        bandwidth: Val,
        /// Carriage travel available from its initial position, m (either way).
        travel: Val,
        /// v_max, the carriage's largest speed, m/s.
        speed_limit: Val,
        at: Location,
    },
}

impl TakeUp {
    pub fn at(&self) -> Location {
        match self {
            TakeUp::Gravity { at, .. } | TakeUp::Fixed { at, .. } | TakeUp::Winch { at, .. } => *at,
        }
    }

    /// The tension each strand sees at the take-up when the belt is at rest, N.
    pub fn strand_tension(&self) -> f64 {
        match self {
            TakeUp::Gravity { force, .. } => force.si / 2.0,
            TakeUp::Fixed { pretension, .. } => pretension.si,
            TakeUp::Winch { set_tension, .. } => set_tension.si,
        }
    }

    /// Whether the take-up holds its strand tension at rest and in steady
    /// running (gravity, winch), rather than the loop's length (fixed).
    pub fn holds_tension(&self) -> bool {
        !matches!(self, TakeUp::Fixed { .. })
    }
}

/// A place in the loop: the start or end of an element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Location {
    pub element: usize,
    pub end: End,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    Start,
    End,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// Eq. 5: one N = 4 trapezoid per gear through an AMT.
    Segmented(Segmented),
    /// One classical curve (eq. 1-4) followed by a speed-controlled drive.
    Curve(CurveStart),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Segmented {
    pub span: Span,
    pub gears: Vec<GearStep>,
    /// Proportional gain of the TCU's feedback on output-shaft acceleration
    /// error, as a fraction of the feed-forward inertia term (dimensionless);
    /// default 1.
    pub feedback_gain: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GearStep {
    /// 1-based gear number as written (`gear 3 { ... }`).
    pub gear: usize,
    pub span: Span,
    /// T_k, s.
    pub ramp: Val,
    /// Run time after the ramp, s.
    pub hold: Val,
    /// Explicit a_kmax, m/s^2, if written.
    pub a_max: Option<Val>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    Sine,
    Triangular,
    Trapezoid { n: u32 },
    Parabolic,
}

impl CurveKind {
    /// The curves' names, as the start blocks' labels and a `stop ramp`'s
    /// `curve` write them.
    pub const NAMES: [&'static str; 4] = ["sine", "triangular", "trapezoid", "parabolic"];

    pub fn name(self) -> &'static str {
        match self {
            CurveKind::Sine => "sine",
            CurveKind::Triangular => "triangular",
            CurveKind::Trapezoid { .. } => "trapezoid",
            CurveKind::Parabolic => "parabolic",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CurveStart {
    pub span: Span,
    pub kind: CurveKind,
    pub kind_span: Span,
    /// v_b, m/s.
    pub target_speed: Val,
    /// T, s.
    pub time: Val,
}

/// A stop after the start (`stop coast { at = 60 s }`): the timeline's last
/// event (`conv_sema::timeline`).
#[derive(Clone, Debug, PartialEq)]
pub struct Stop {
    /// The block's header.
    pub span: Span,
    pub kind: StopKind,
    /// The span of the stop's type label (`coast`).
    pub kind_span: Span,
    /// When the stop begins: at a time (`at`), or when a condition on the
    /// run's state first holds (`when { ... }`).
    pub trigger: Trigger,
    /// The brake of a `stop brake`; `None` for a coast.
    pub brake: Option<Brake>,
    /// The speed curve of a `stop ramp`; `None` for a coast or a brake.
    pub ramp: Option<StopRamp>,
}

/// The speed curve of a `stop ramp`: the speed reference of every drive
/// with a speed loop falls from its value at the stop to zero along one of
/// the start curves (eq. 1-4, read backwards) over `time`.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRamp {
    /// The curve's shape (`curve = sine`; a trapezoid with its `n`).
    pub curve: CurveKind,
    /// The span of `curve`'s value.
    pub curve_span: Span,
    /// T, the ramp's duration, s.
    pub time: Val,
}

impl Stop {
    /// The stop's time when it is written as one (`at`); `None` for a stop
    /// on a condition, whose time only the run finds.
    pub fn at(&self) -> Option<&Val> {
        self.trigger.at()
    }

    /// This stop written at `t` (s), the time the run found its condition
    /// to hold: what the run's timeline is planned with, so that a stop on
    /// a condition happens exactly as a stop written `at = t` would (the
    /// time's span is the condition's).
    pub fn fired_at(&self, t: f64) -> Stop {
        let span = match &self.trigger {
            Trigger::At(at) => at.span,
            Trigger::When(c) => c.span,
        };
        Stop {
            trigger: Trigger::At(Val::new(t, span)),
            ..self.clone()
        }
    }
}

/// How a programme event (a stop) is triggered: at a time, or on a
/// condition. The event itself is the same either way: the simulator finds
/// a condition's time by root finding and then runs the event as written at
/// that time (docs/model.md, "Events on a condition").
#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// `at = 30 s`: s from the run's start (t = 0).
    At(Val),
    /// `when { front.speed >= 4 m/s }`.
    When(Condition),
}

impl Trigger {
    /// The time, when the trigger is one.
    pub fn at(&self) -> Option<&Val> {
        match self {
            Trigger::At(at) => Some(at),
            Trigger::When(_) => None,
        }
    }

    /// The condition, when the trigger is one.
    pub fn condition(&self) -> Option<&Condition> {
        match self {
            Trigger::At(_) => None,
            Trigger::When(c) => Some(c),
        }
    }
}

/// `front.speed >= 4 m/s`: a comparison of one signal's present value
/// with a limit, written like an expectation without an aggregate. It holds
/// from the first time the signal crosses the limit in the written
/// direction (`>=`, `>`: rising to it; `<=`, `<`: falling to it).
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// The comparison.
    pub span: Span,
    /// Its text as written (spaces collapsed), for reports.
    pub text: String,
    pub signal: ConditionSignal,
    /// `<=`, `<`, `>=` or `>` (the lowering refuses `==`).
    pub compare: conv_syntax::ast::Compare,
    /// The limit, SI.
    pub value: Val,
}

impl Condition {
    /// True when the condition is written as a rise to the limit (`>=`,
    /// `>`), false for a fall to it (`<=`, `<`).
    pub fn rising(&self) -> bool {
        matches!(
            self.compare,
            conv_syntax::ast::Compare::Ge | conv_syntax::ast::Compare::Gt
        )
    }
}

/// The signals a condition can watch: a function of the state the solver
/// integrates, so that its crossing is a root the solver locates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConditionSignal {
    /// `PROBE.speed`, `PROBE.position`, `PROBE.tension` (no acceleration or
    /// jerk: they are not functions of the state alone).
    Probe {
        probe: usize,
        quantity: ProbeQuantity,
    },
    /// `DRIVE.belt_speed`, `DRIVE.output_speed` of drive `drive` (index into
    /// `Scenario::drives`).
    Drive {
        drive: usize,
        quantity: DriveQuantity,
    },
}

/// The brake of a `stop brake` on a shaft of the programme drive.
#[derive(Clone, Debug, PartialEq)]
pub struct Brake {
    /// The shaft it acts on (`on`; the pulley shaft when not written).
    pub on: Shaft,
    /// The span of `on`'s value, or of the block's header when not written.
    pub on_span: Span,
    /// Its full torque at the shaft it is on, N*m.
    pub torque: Val,
    /// From the power-off to the brake's first torque, s.
    pub delay: Val,
    /// The torque rises linearly to full over this time, s (0: at once).
    pub ramp: Val,
}

/// How the belt is stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopKind {
    /// Power off: every drive's motor torque falls to zero at `at`, and the
    /// belt, pulleys and drive trains run down against the resistance.
    Coast,
    /// Power off at `at`, and a brake on a shaft of the programme drive
    /// (`Brake::on`) after a delay, its torque rising over a ramp.
    Brake,
    /// A speed-controlled stop: the power stays on, and every drive with a
    /// speed loop (a VFD) follows a reference falling along a curve
    /// (`StopRamp`) to zero within its torque limit.
    Ramp,
}

impl StopKind {
    pub fn name(self) -> &'static str {
        match self {
            StopKind::Coast => "coast",
            StopKind::Brake => "brake",
            StopKind::Ramp => "ramp",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Simulate {
    pub span: Span,
    /// End time, s (absolute; `end_of_start` already resolved).
    pub until: Val,
    pub output_every: Val,
    pub rtol: Val,
    /// Absolute tolerance on belt displacements, m; other states are scaled from it.
    pub atol: Val,
    pub max_step: Val,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub name: String,
    pub span: Span,
    pub target: ProbeTarget,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeTarget {
    /// Unit `unit` (1-based, as written) of belt element `element` (a segment).
    Unit { element: usize, unit: usize },
    /// A pulley of the loop (its translating mass).
    Pulley { element: usize },
}

/// `max_abs(front.acceleration) <= 0.3 m/s^2`.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    pub span: Span,
    /// The text of the left-hand side as written, for reports.
    pub text: String,
    pub aggregate: Aggregate,
    pub signal: Signal,
    pub compare: conv_syntax::ast::Compare,
    pub value: Val,
    /// Absolute tolerance in SI (a `%` tolerance is already multiplied out).
    pub tolerance: Option<Val>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    Max,
    Min,
    /// Largest absolute value.
    MaxAbs,
    /// The value at the end of the run.
    Final,
    /// No aggregate: a standard verdict's value (`safety_factor.start`,
    /// `sag.carry`, ...) is already one number of the run.
    Value,
}

/// A recorded time series an expectation or report can refer to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Signal {
    /// A probe quantity: `front.speed` etc.
    Probe {
        probe: usize,
        quantity: ProbeQuantity,
    },
    /// `belt.acceleration`, `belt.tension`, ...: a probe quantity over the
    /// whole belt - every node of the loop (units and pulleys), and for
    /// `tension` every element.
    Belt(ProbeQuantity),
    /// `carry.tension`, `return.speed`: a probe quantity over the whole of
    /// belt segment `element` (index into `Belt::elements`) - every one of
    /// its units, and for `tension` every element that touches one of them,
    /// from pulley to pulley.
    Strand {
        element: usize,
        quantity: ProbeQuantity,
    },
    /// `take_up.position`: the gravity take-up's carriage.
    TakeUp(TakeUpQuantity),
    /// `head.slip_margin`, `head.tight_tension`, ... of drive `drive`.
    Drive {
        drive: usize,
        quantity: DriveQuantity,
    },
    /// `safety_factor.start`, `sag.carry`, ...: the value a standard verdict
    /// judges (docs/reports.md, "Standard verdicts"), written without an
    /// aggregate.
    Standard(StandardValue),
}

/// The values of the standard verdicts an expectation can compare
/// (`schema::STANDARD_VALUES` names them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StandardValue {
    /// `safety_factor.start`: the least belt safety factor (rated strength
    /// over the peak tension of any element) up to `end_of_start`.
    SafetyFactorStart,
    /// `safety_factor.steady`: the same after `end_of_start`.
    SafetyFactorSteady,
    /// `sag.SEGMENT`: the largest sag ratio h/a of segment `element` (index
    /// into `Belt::elements`) over the run, at its least tension.
    SagRatio { element: usize },
    /// `take_up.travel`: the gravity take-up carriage's largest travel
    /// either way, m.
    TakeUpTravel,
    /// `motor.rms_torque`: the head drive's rms motor torque from 0 to
    /// `end_of_start`, N*m.
    MotorRmsTorque,
    /// `stop.at`: when the stop began, s (for a stop on a condition, when
    /// the condition held).
    StopAt,
    /// `stop.time`: from the stop to rest, s.
    StopTime,
    /// `stop.distance`: the belt's travel from the stop to rest, m.
    StopDistance,
    /// `stop.reverse_distance`: how far the belt ran back after the stop, m.
    StopReverseDistance,
    /// `stop.brake_heat`: a `stop brake`'s brake heat from the stop to the
    /// end of the run, J.
    StopBrakeHeat,
    /// `stop.ramp_error`: a `stop ramp`'s largest deviation of the belt's
    /// speed on the programme drive's pulley from the ramp's speed, m/s.
    StopRampError,
}

impl StandardValue {
    /// The owner and name of the value as `schema::STANDARD_VALUES` writes
    /// them (`sag`'s name is `SEGMENT` there).
    pub fn schema_name(self) -> (&'static str, &'static str) {
        match self {
            StandardValue::SafetyFactorStart => ("safety_factor", "start"),
            StandardValue::SafetyFactorSteady => ("safety_factor", "steady"),
            StandardValue::SagRatio { .. } => ("sag", "SEGMENT"),
            StandardValue::TakeUpTravel => ("take_up", "travel"),
            StandardValue::MotorRmsTorque => ("motor", "rms_torque"),
            StandardValue::StopAt => ("stop", "at"),
            StandardValue::StopTime => ("stop", "time"),
            StandardValue::StopDistance => ("stop", "distance"),
            StandardValue::StopReverseDistance => ("stop", "reverse_distance"),
            StandardValue::StopBrakeHeat => ("stop", "brake_heat"),
            StandardValue::StopRampError => ("stop", "ramp_error"),
        }
    }

    /// The value's SI unit (`schema::STANDARD_VALUES`).
    pub fn unit(self) -> &'static str {
        let (owner, name) = self.schema_name();
        crate::schema::STANDARD_VALUES
            .iter()
            .find(|(o, n, ..)| *o == owner && *n == name)
            .map_or("1", |(_, _, unit, _)| *unit)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeQuantity {
    Speed,
    Acceleration,
    Jerk,
    Tension,
    Position,
}

/// What is recorded of a gravity take-up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TakeUpQuantity {
    /// Carriage travel from its initial position, m (positive: the
    /// counterweight sinks, taking up belt).
    Position,
    /// Force on the end stop the carriage is held at, N (0 while it moves
    /// freely).
    StopForce,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveQuantity {
    SlipMargin,
    TightTension,
    LooseTension,
    MotorSpeed,
    MotorTorque,
    ClutchTorque,
    ClutchHeat,
    OutputSpeed,
    OutputAcceleration,
    OutputJerk,
    /// Speed of the belt on the drive pulley, m/s.
    BeltSpeed,
    /// Rim speed minus belt speed on the drive pulley, m/s.
    PulleySlipSpeed,
    /// How far the rim has run ahead of the belt on it, m.
    PulleySlipDistance,
    /// Heat of the belt's slip on the pulley, J.
    PulleySlipHeat,
}

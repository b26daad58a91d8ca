//! The assembled ODE: belt ring, take-up, drive chain, clutch and TCU.
//!
//! The equations, symbols and modelling choices are written out in
//! `docs/model.md`; the comments here say why the code is shaped as it is.

use conv_cvode::{JacobianMut, OdeSystem, RhsError};
use conv_model::drive::{ClutchModel, DriveParams, FeedForward, MotorModel};
use conv_model::programme::{head_drive_index, PhaseKind, Programme};
use conv_model::ring::{self, Ring};
use conv_sema::scenario::{Motor, Scenario, Shaft, Start, TakeUp};

use crate::dual::{D, I_L, I_T, I_WI, I_WM, I_WO, I_XA, I_Z};
use crate::layout::{self, DriveBlock, DriveSlots, Layout};
use crate::pulley_slip::{Grip, PulleyGrip};
use crate::SimError;

mod chain;
mod jacobian;
mod observe;

use jacobian::{band_of, Gradient};

/// Root function indices of the programme drive (model drive 0): its
/// clutch's lock-up and break-away, the slip reserve of its pulley (eq. 14).
/// Every further drive has the same three roots of its own, after the
/// take-up's, and every drive a fourth, the belt's slip on its pulley
/// beyond creep, after those (`Model::drive_roots`).
pub const ROOT_LOCK: usize = 0;
pub const ROOT_BREAKAWAY: usize = 1;
pub const ROOT_PULLEY_SLIP: usize = 2;
/// A gravity take-up's carriage reaching an end stop (free), or the force on
/// the stop it is held at reversing (held): `take_up::root`.
pub const ROOT_TAKE_UP: usize = 3;
/// The roots of the programme drive and the take-up.
const ROOTS: usize = 4;
/// How many roots each further drive adds besides its belt-slip root.
const ROOTS_PER_DRIVE: usize = 3;

/// The root indices of one drive (`Model::drive_roots`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveRoots {
    /// The clutch slip reaching zero in its direction.
    pub lock: usize,
    /// The clutch's holding limit falling below the torque it must hold.
    pub breakaway: usize,
    /// The pulley's slip reserve (eq. 14's margin less 1) reaching zero.
    pub pulley_slip: usize,
    /// The belt's slip speed on the pulley reaching the grip limit
    /// (`pulley_slip::GRIP_LIMIT_IN_CREEP_SPEEDS` creep speeds): the belt
    /// slips rather than creeps.
    pub belt_slip: usize,
}

/// The discrete part of the state: what the phase, gear and clutch are doing.
/// It only changes between integrations (the solver is re-initialised).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub phase: PhaseKind,
    pub phase_start: f64,
    pub phase_end: f64,
    /// Index into the programme's steps.
    pub step: usize,
    /// Engaged gear (0-based), `None` in neutral.
    pub gear: Option<usize>,
    /// Ratio of the engaged gear (of the last engaged one in neutral).
    pub ratio: f64,
    /// Clutch locked: motor and input shaft turn as one body.
    pub locked: bool,
    /// +1 while the motor runs faster than the input shaft, -1 otherwise.
    pub slip_dir: f64,
    /// The clutch has just started to slip from zero slip (a break-away, a
    /// pass-through) and its slip has not yet grown past
    /// `Model::slip_resolution` in `slip_dir`. The lock root
    /// `slip_dir (w_m - w_i)` starts at zero then, which the solver sets
    /// aside if it falls, so while this holds the lock root is shifted by
    /// the resolution and the break-away root watches the slip leave it
    /// (`Model::roots`, docs/model.md, "Lock-up and break-away").
    pub leaving_lock: bool,
    /// Clutch torque at the start of a release, N*m.
    pub release_torque: f64,
    /// An ideal clutch's torque while the power is off (a stop phase), N*m:
    /// without power the TCU commands nothing and the actuator holds the
    /// clamp where it was, so a slipping clutch passes the torque it passed
    /// at the stop and a locked one holds up to the limit it had then
    /// (docs/model.md, "Stops during the start"). Set on entering the stop.
    pub stop_clutch_torque: f64,
    /// Factor on the programme's ramp acceleration (the TCU's re-plan from
    /// the measured speed at the ramp start; 1 in gear 1).
    pub accel_scale: f64,
    /// Output-shaft acceleration the TCU asks for while it closes the
    /// remaining clutch slip in a hold or run, rad/s^2 (a motor without
    /// rotor inertia; see `closing_feedback`).
    pub closing_accel: f64,
    /// The TCU closes the measured slip (a motor with rotor inertia, whose
    /// speed moves during the hold): set at the hold's entry when a slip
    /// remains to be closed.
    pub closing_feedback: Option<SlipClosing>,
    /// The TCU closes the slip of a motor without rotor inertia on the
    /// motor's curve (`CurveClosing`): set at the run's entry when the
    /// clutch still slips after the last hold.
    pub closing_on_curve: Option<CurveClosing>,
    /// The drive's holdback is locked: its pulley (and every shaft geared to
    /// it) is held at rest (`Chain::drive_eval`, `holdback.rs`).
    pub holdback_locked: bool,
    /// A `stop brake`'s brake holds its shaft at rest (stuck; `brake.rs`):
    /// the chain is held as by a holdback (`Chain::held`), the brake
    /// carrying the torque.
    pub brake_locked: bool,
    /// The direction the braked shaft slides in while the brake is not
    /// stuck, +1 forward, -1 back: the Coulomb brake's torque opposes it.
    pub brake_slip_dir: f64,
}

/// The TCU's slip-closing law for a motor with rotor inertia
/// (docs/model.md, "Closing the slip"): the commanded output acceleration is
/// `(max(w_m - w_i, 0) + bias) / (i_g max(end - t, shortest))`, which closes
/// the slip the TCU measures, wherever the motor's speed goes, by `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipClosing {
    /// When the slip is to be closed, s.
    pub end: f64,
    /// The shortest remaining time the law divides by, s.
    pub shortest: f64,
    /// The slip the law aims beyond zero, rad/s (so that the slip crosses
    /// zero and the lock root fires, rather than approaching it).
    pub bias: f64,
}

/// The TCU's slip-closing law in the run for a motor without rotor inertia
/// whose clutch still slips after the last hold (docs/model.md, "Closing the
/// slip"). Such a motor turns at the speed its curve gives for the torque
/// the clutch draws, so the slip closes when the clutch draws the motor's
/// torque at the input shaft's speed, `T_m(w_i)`, and not before; the
/// constant output acceleration the hold planned only adds a fixed torque,
/// which beside a further drive that holds the belt's speed leaves the motor
/// a little faster than its input shaft for good (the generator's seed 7533).
/// The request moves linearly over `time` from the hold's law to the
/// motor's torque a `bias` below the input shaft's speed,
/// `T_m(w_i - bias)`, at which the motor turns slower than the input shaft:
/// the slip crosses zero and the lock root fires.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveClosing {
    /// When the run (and the blend) starts, s.
    pub start: f64,
    /// How long the blend takes, s (the hold's slip-closing time).
    pub time: f64,
    /// How far below the input shaft's speed the law aims the motor, rad/s.
    pub bias: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TakeUpModel {
    /// A carriage carrying the two strands of `element`: pulled by a
    /// counterweight's constant `force` (a gravity take-up), or, with
    /// `winch`, moved by a tension-controlled winch (`take_up::Winch`; then
    /// `force` is its set force `2 T_set` and `mass` 0, the drum moves the
    /// carriage).
    Gravity {
        element: usize,
        force: f64,
        mass: f64,
        travel: f64,
        winch: Option<crate::take_up::Winch>,
    },
    Fixed {
        element: usize,
    },
}

/// Everything derived from one evaluation of the drive chain.
#[derive(Clone, Copy, Debug)]
pub struct DriveEval {
    pub motor_dot: D,
    pub input_dot: D,
    pub output_dot: D,
    pub actuator_dot: D,
    pub motor_torque: D,
    /// Torque the clutch passes from motor to input shaft (the internal
    /// torque while locked), N*m.
    pub clutch_torque: D,
    /// Torque the clutch could pass without slipping (locked) or the torque
    /// it is set to pass (slipping), N*m.
    pub clutch_limit: f64,
    /// Power the gear mesh loses, W: `(1 - f_g) i_g w_o T_mesh`, with the
    /// efficiency factor `f_g` applied against the direction of power flow,
    /// so that it is >= 0 (0 in neutral).
    pub mesh_loss: f64,
    /// Power the reducer loses, W: `L w_o - (F_1 - F_2) v_rim >= 0`.
    pub reducer_loss: f64,
    /// Power the synchroniser's friction loses while it brings the input
    /// shaft to the new gear's speed, W: `T_s (w_i - i_g w_o) >= 0`
    /// (`synchroniser_torque`; 0 outside `EngageGear`).
    pub synchroniser_loss: f64,
    /// Rate of a VFD speed loop's integral state, N*m/s (0 without one).
    pub speed_loop_dot: D,
    /// Commanded output-shaft acceleration, rad/s^2 (for the trace).
    pub commanded_output_accel: f64,
    /// Motor speed, rad/s: the state, or for a motor without inertia behind
    /// a slipping clutch the speed its curve gives for the clutch torque.
    pub motor_speed: f64,
    /// The torque a locked holdback holds at the pulley shaft, N*m (positive
    /// against reverse rotation; 0 while it is free). Its value is what the
    /// holdback's release root watches.
    pub holdback_torque: D,
    /// The heat rate of a `stop brake`'s brake, W: its sliding torque times
    /// its shaft's speed, `T_b(t) s w >= 0` (`s` the slide's direction; 0
    /// while it holds).
    pub brake_loss: f64,
    /// The torque a stuck brake holds at its shaft, N*m (positive against
    /// forward rotation; 0 while it slides). Its break-away root compares
    /// it with the brake's torque.
    pub brake_held_torque: D,
}

/// One drive at the state `eval_rhs` last saw: its chain's evaluation and
/// its powers `(motor, clutch heat, drive losses, slip heat)`. `observe`
/// reads the evaluation for the drive rows of `J f` instead of evaluating
/// the chain a second time at the same state.
#[derive(Clone, Copy, Debug)]
struct DriveAtState {
    eval: DriveEval,
    powers: [f64; 4],
}

/// Which rows of the Jacobian [`Model::jacobian_entries`] walks.
#[derive(Clone, Copy, Debug)]
enum JacobianRows<'a> {
    /// Every row of the non-quadrature states (the band matrix CVODE
    /// factors); the tensions and the drive chains are evaluated afresh.
    All,
    /// What the jerks of an output read of `J f`: the speed rows of the
    /// listed belt nodes (every belt node when `nodes` is `None`) and each
    /// drive's output-shaft speed row, at the state the output's
    /// `eval_rhs` has just evaluated (its tensions, slopes and drive
    /// evaluations are reused, not computed again). The other rows are not
    /// walked: nothing reads them, and a row's entries come in the same
    /// order as in `All`, so the rows walked sum to the same bits.
    Jerks { nodes: Option<&'a [usize]> },
}

/// Observed quantities at one output time (`Model::observe`). The element
/// tensions are `Model::tensions`.
#[derive(Clone, Debug, Default)]
pub struct Observation {
    /// Node accelerations (node 0: the pulley rim), m/s^2, at the recorded
    /// nodes (`Model::record_only`) and the drive pulleys; 0 elsewhere.
    pub node_accel: Vec<f64>,
    /// Node jerks, m/s^3, at the same nodes.
    pub node_jerk: Vec<f64>,
    pub motor_speed: f64,
    pub motor_torque: f64,
    pub clutch_torque: f64,
    pub output_accel: f64,
    pub output_jerk: f64,
    pub commanded_belt_accel: f64,
    pub commanded_belt_speed: f64,
    /// The rates of the energy quadratures at this output (the very values
    /// the solver integrates), for the second-law check.
    pub losses: crate::second_law::LossRates,
    /// Per drive (as `Model::drive_count` numbers them): its own loss rates
    /// (belt damping and resistance 0; they belong to the belt), so that the
    /// second-law check holds each drive to itself, and what it reports.
    pub drives: Vec<DriveObservation>,
}

/// One drive at one output.
#[derive(Clone, Debug, Default)]
pub struct DriveObservation {
    pub losses: crate::second_law::LossRates,
    /// Motor power `T_m w_m`, W.
    pub motor_power: f64,
    pub motor_speed: f64,
    pub motor_torque: f64,
    pub clutch_torque: f64,
    /// Tight-side (the element arriving at the pulley) and loose-side
    /// tension, N.
    pub tight_tension: f64,
    pub loose_tension: f64,
    /// Output-shaft acceleration and jerk, rad/s^2, rad/s^3.
    pub output_accel: f64,
    pub output_jerk: f64,
}

/// One drive beside the programme drive (docs/model.md, "Several drives"):
/// its chain, the grip of its pulley, how it shares the load. The
/// programme drive's own data stay in `Model`'s fields (`drive`, `grip`,
/// `rho`, `feed_forward`, `mode`), where the paper's programme reads them;
/// `Model::chain` views either kind alike, so each formula of the chain is
/// written once, and `Model::mode_of` / `mode_mut` give the run's clutch
/// events either drive's discrete state.
#[derive(Clone, Debug)]
pub struct FurtherDrive {
    pub drive: DriveParams,
    pub grip: PulleyGrip,
    /// Eq. 23 with this drive's own inertias and its `share` of the belt's
    /// mass (`Model::new`).
    pub feed_forward: FeedForward,
    /// A direct drive (no clutch) is always locked in its only gear; a drive
    /// with a clutch and an AMT goes through the programme's phases as the
    /// programme drive does, with its own clutch state (`run::enter_phase`).
    pub mode: Mode,
    /// The fraction of the belt's mass and resistance its TCU law asks its
    /// clutch to drive (docs/model.md, "Several AMT drives"); 1 for a direct
    /// drive, whose law is unused.
    pub share: f64,
    /// `r_d / i_r`, m per rad of the output shaft.
    pub rho: f64,
    /// When the drive is switched on, s.
    pub start_delay: f64,
    /// A follower's `torque_ratio`: its motor-torque command per unit of
    /// the programme drive's.
    pub torque_ratio: Option<f64>,
}

/// The dual slot that carries a follower's dependence on its master's
/// torque command. A follower has no clutch, so the actuator's slot is free;
/// the Jacobian maps it onto the master's columns (`follower_entries`).
const I_MASTER_TORQUE: usize = I_XA;

/// One drive's chain as the model evaluates it: its parameters, its
/// discrete mode and its states, with the model's shared data (programme,
/// belt, smoothing) reached through `Deref`. The chain's methods read
/// `self.drive`, `self.mode`, `self.rho` exactly as they did when the model
/// had one drive; the fields of this view shadow the model's.
pub struct Chain<'a> {
    model: &'a Model,
    pub drive: &'a DriveParams,
    pub grip: &'a PulleyGrip,
    pub feed_forward: &'a FeedForward,
    pub mode: &'a Mode,
    pub rho: f64,
    pub block: DriveBlock,
    pub start_delay: f64,
    /// A follower's torque ratio and its master's torque command (a dual in
    /// time and `I_MASTER_TORQUE`).
    pub follows: Option<(f64, D)>,
    /// The fraction of the belt's mass and resistance this drive's TCU law
    /// drives (`FurtherDrive::share`, `Model::share`).
    pub share: f64,
    /// A `stop brake`'s brake on a shaft of this drive (the programme
    /// drive's only).
    pub brake: Option<conv_model::programme::TimedBrake>,
    /// This drive's `trip`, if it has one (`Model::trips`).
    pub trip: Option<&'a conv_sema::scenario::Trip>,
}

impl std::ops::Deref for Chain<'_> {
    type Target = Model;

    fn deref(&self) -> &Model {
        self.model
    }
}

pub struct Model {
    pub drive: DriveParams,
    /// The friction coupling of the head drive pulley with the belt on it.
    pub grip: PulleyGrip,
    pub feed_forward: FeedForward,
    /// The programme drive's share of the belt's mass and resistance in its
    /// TCU law: 1 unless further drives have clutches and AMTs
    /// (`FurtherDrive::share`).
    pub share: f64,
    /// The drives beside the programme drive, in loop order
    /// (`drives_in_loop`); model drive `k` is `further[k - 1]`.
    pub further: Vec<FurtherDrive>,
    /// Per model drive, its index into `Scenario::drives`.
    pub scenario_drives: Vec<usize>,
    /// Per model drive, its `trip` if the programme has one: from the trip
    /// its motor torque falls with the trip's time constant
    /// (`Chain::motor_torque`).
    pub trips: Vec<Option<conv_sema::scenario::Trip>>,
    /// A stop on a condition (`when { ... }`): what its root watches
    /// (`condition.rs`); armed until the programme has its stop.
    pub stop_condition: Option<crate::condition::WatchedCondition>,
    /// Per model drive, the condition of its trip on a condition: what its
    /// root watches until the trip has its time (`Model::trip_root`).
    pub trip_conditions: Vec<Option<crate::condition::WatchedCondition>>,
    pub ring: Ring,
    pub layout: Layout,
    pub programme: Programme,
    pub take_up: TakeUpModel,
    /// The end stop a gravity take-up's carriage is held at, as its position
    /// (`+travel` or `-travel`), m; `None` while it moves freely. A discrete
    /// state like `mode`, changed only at the take-up root (`take_up.rs`).
    pub take_up_stop: Option<f64>,
    /// The end stop a free carriage was let go at (or touched and left),
    /// m, until the run sees it inside its travel: while set, the take-up
    /// root is `take_up::leaving_root`, which does not start at zero.
    pub take_up_left: Option<f64>,
    pub mode: Mode,
    /// Per element, N/m and N*s/m.
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    /// Initial (pre-tension) extension per element, m.
    pub pre_extension: Vec<f64>,
    /// The stretch over which each element's tension-only law is smoothed at
    /// slack, m (`element_law`; `delta_j = T_delta / k_j`).
    pub slack_stretch: Vec<f64>,
    /// Per node (node 0 unused).
    pub mass: Vec<f64>,
    pub resistance: Vec<f64>,
    pub gravity: Vec<f64>,
    /// v_s of the tanh resistance, m/s.
    pub smoothing: f64,
    /// How each node's resistance depends on its speed (smoothing and
    /// breakaway), the one law of `conv_model::resistance`.
    pub resistance_law: conv_model::resistance::SpeedLaw,
    /// Total running resistance F_f, N.
    pub total_resistance: f64,
    /// Net gravity force opposing travel, N.
    pub total_gravity: f64,
    /// TCU feedback gain (fraction of the feed-forward inertia term).
    pub feedback_gain: f64,
    /// Whether the VFD's speed reference follows the start curve.
    vfd_follows_curve: bool,
    /// `r_d / i_r`, m per rad of the output shaft.
    pub rho: f64,
    /// The clutch slip below which its sign is not resolved, rad/s: the sum of
    /// the absolute tolerances of motor and input-shaft speed (set by the
    /// run; 0 until then).
    pub slip_resolution: f64,
    /// The run's relative tolerance `simulate.rtol`: an ideal clutch's
    /// release ramp starts this share of its capacity above the torque it
    /// held (`run::enter_phase_of`).
    pub relative_tolerance: f64,
    tension_buf: Vec<f64>,
    /// Every element's stretch at the state `fill_tensions` last saw (the
    /// slack recorder reads it rather than computing each stretch again).
    stretch_buf: Vec<f64>,
    /// `(dT/ds, dT/dr)` per element at the state `fill_tensions` last saw:
    /// the element law is nonlinear at slack, so its Jacobian entries depend
    /// on the state (`tension_gradient` reads them).
    slope_buf: Vec<(f64, f64)>,
    /// The rates at an output (`observe`). Not cleared between outputs:
    /// `eval_rhs` writes every state's rate, which state it writes being
    /// fixed by the layout (a test fills the buffer with NaN first).
    ydot_buf: Vec<f64>,
    /// Each drive at the state `eval_rhs` last saw.
    eval_buf: Vec<DriveAtState>,
    /// `J f` at an output (the jerks), one entry per state; 0 outside an
    /// output, so that an output clears only the rows it wrote
    /// (`jf_rows`), not the whole vector.
    jf_buf: Vec<f64>,
    /// The rows of `jf_buf` the current output wrote (with repeats).
    jf_rows: Vec<usize>,
    /// The last output's observation, its vectors kept from output to
    /// output (an output allocates nothing).
    observation: Observation,
    /// `recorded_nodes` as a list of the belt nodes it marks.
    recorded_list: Vec<usize>,
    /// Belt nodes whose acceleration and jerk are recorded (the probes and
    /// the head); `observe` evaluates `J f` for these rows only, so the cost
    /// of an output does not grow with the number of units beyond the
    /// tensions. Empty means every node.
    recorded_nodes: Vec<bool>,
    pub upper: usize,
    pub lower: usize,
}

impl Model {
    pub fn new(s: &Scenario) -> Result<Model, SimError> {
        let invalid = |m: String| Err(SimError::Invalid(m));
        // What the model needs beyond the language's own rules is decided in
        // one place, which `convc check` reports as diagnostics; a scenario
        // the checker accepted never fails here.
        let unrunnable: Vec<String> = conv_model::runnable::check(s)
            .into_iter()
            .filter(|d| d.is_error())
            .map(|d| d.message)
            .collect();
        if !unrunnable.is_empty() {
            return invalid(unrunnable.join("; "));
        }
        let head = head_drive_index(s);
        // The guards below restate rules of the schema and of
        // `conv::design::programme`, for scenarios built without the checker.
        let drive = DriveParams::from_scenario(&s.drives[head])
            .map_err(|e| SimError::Invalid(e.to_string()))?;
        let programme =
            Programme::from_scenario(s).map_err(|e| SimError::Invalid(e.to_string()))?;
        if programme.phases.is_empty() {
            return invalid("the run ends before it starts (simulate.until <= 0)".into());
        }
        if matches!(s.start, Start::Segmented(_)) && matches!(drive.clutch, ClutchModel::None) {
            return invalid(
                "a segmented start shifts gears, which needs a clutch in the drive".into(),
            );
        }
        let ring = ring::discretise(s);
        let n = ring.len();
        if ring
            .elements
            .iter()
            .any(|e| e.stiffness <= 0.0 || e.damping < 0.0)
        {
            return invalid("belt stiffness must be positive and damping not negative".into());
        }
        let ratio0 = drive.gearbox.ratios[programme.phases[0].gear.unwrap_or(0)];
        let take_up_element = ring.take_up_element.unwrap_or(n - 1);
        let take_up = match &s.take_up {
            TakeUp::Gravity {
                force,
                mass,
                travel,
                ..
            } => {
                if mass.si <= 0.0 || force.si <= 0.0 {
                    return invalid(
                        "a gravity take-up needs a positive force and carriage mass".into(),
                    );
                }
                TakeUpModel::Gravity {
                    element: take_up_element,
                    force: force.si,
                    mass: mass.si,
                    travel: travel.si,
                    winch: None,
                }
            }
            TakeUp::Winch { travel, .. } => {
                let stiffness: Vec<f64> = ring.elements.iter().map(|e| e.stiffness).collect();
                let winch = crate::take_up::Winch::new(&s.take_up, &stiffness)
                    .ok_or_else(|| SimError::Invalid("a winch take-up needs a positive set tension, bandwidth and speed limit".into()))?;
                TakeUpModel::Gravity {
                    element: take_up_element,
                    force: 2.0 * winch.set_tension,
                    mass: 0.0,
                    travel: travel.si,
                    winch: Some(winch),
                }
            }
            TakeUp::Fixed { pretension, .. } => {
                if pretension.si <= 0.0 {
                    return invalid("a fixed take-up needs a positive pretension".into());
                }
                TakeUpModel::Fixed {
                    element: take_up_element,
                }
            }
        };
        let carriage_nodes = match take_up {
            TakeUpModel::Gravity { element, .. } => Some((element, (element + 1) % n)),
            TakeUpModel::Fixed { .. } => None,
        };
        let dry = matches!(drive.clutch, ClutchModel::Dry(_));
        let speed_loop = matches!(drive.motor, MotorModel::Vfd(_));
        // The further drives, in loop order, each at its pulley's node.
        let mut slots = vec![DriveSlots {
            node: 0,
            dry_clutch: dry,
            speed_loop,
        }];
        let mut further_specs = Vec::new();
        for placed in s.drives_in_loop() {
            if placed.index == head {
                continue;
            }
            let params = DriveParams::from_scenario(placed.drive)
                .map_err(|e| SimError::Invalid(e.to_string()))?;
            let Some(node) = ring.drive_node(placed.index) else {
                return invalid(format!(
                    "drive `{}` turns no pulley of the loop",
                    placed.drive.name
                ));
            };
            let follows = placed.drive.follows.as_ref().map(|f| f.torque_ratio.si);
            slots.push(DriveSlots {
                node,
                dry_clutch: matches!(params.clutch, ClutchModel::Dry(_)),
                speed_loop: matches!(placed.drive.motor, Motor::Vfd(_)) && follows.is_none(),
            });
            further_specs.push((
                placed.index,
                node,
                params,
                follows,
                placed.drive.start_delay.si,
            ));
        }
        let mut layout = Layout::with_drives(n, &slots, carriage_nodes);
        if matches!(take_up, TakeUpModel::Gravity { winch: Some(_), .. }) {
            layout.take_up_work = Some(layout.len);
            layout.len += 1;
        }
        if further_specs
            .iter()
            .any(|(_, _, params, _, _)| !matches!(params.clutch, ClutchModel::None))
        {
            layout.drive_clutch_heat = (0..slots.len()).map(|k| layout.len + k).collect();
            layout.len += slots.len();
        }

        let stiffness: Vec<f64> = ring.elements.iter().map(|e| e.stiffness).collect();
        let damping: Vec<f64> = ring.elements.iter().map(|e| e.damping).collect();
        let mass: Vec<f64> = ring.nodes.iter().map(|n| n.mass).collect();
        let resistance: Vec<f64> = ring.nodes.iter().map(|n| n.resistance).collect();
        let gravity: Vec<f64> = ring.nodes.iter().map(|n| n.gravity_force).collect();

        // Static tensions at rest: the take-up element carries the strand
        // tension; walking away from it in both directions up to the drive
        // pulley, each node's equilibrium T_{i-1} = T_i + G_i fixes the next
        // (the loop's statics, shared with the design checks).
        let tension = conv_model::statics::rest_tensions(&ring, &s.take_up);
        let tension_width = s.belt.slack_smoothing_or_default(&s.take_up);
        let slack_stretch: Vec<f64> = stiffness
            .iter()
            .map(|&k| crate::element_law::smoothing_stretch(tension_width, k))
            .collect();
        let pre_extension: Vec<f64> = tension
            .iter()
            .zip(&stiffness)
            .zip(&slack_stretch)
            .map(|((&t, &k), &delta)| crate::element_law::stretch_for_tension(t, k, delta))
            .collect();

        // Node 0 is the head drive pulley (`ring::discretise`); the belt on
        // it is part of the mass the TCU's eq. 23 accelerates.
        let grip = PulleyGrip::new(&ring, 0, drive.pulley);
        let further_grips: Vec<PulleyGrip> = further_specs
            .iter()
            .map(|(_, node, params, _, _)| PulleyGrip::new(&ring, *node, params.pulley))
            .collect();
        let belt_mass = ring.total_mass()
            + grip.wrap_mass
            + further_grips.iter().map(|g| g.wrap_mass).sum::<f64>();
        // Drives with a clutch and an AMT all run the programme's TCU law
        // (docs/model.md, "Several AMT drives"): each asks its clutch for
        // its share of the belt's eq. 23, the shares in proportion to the
        // rim force each motor can give in the programme's first gear, so
        // that like drives share equally and the shares add up to the whole
        // belt. Without further clutch drives the programme drive's law
        // drives the whole belt, as it always has.
        let first_gear = programme.steps.first().map_or(0, |step| step.gear);
        let all_params: Vec<&DriveParams> = std::iter::once(&drive)
            .chain(further_specs.iter().map(|(_, _, params, _, _)| params))
            .collect();
        // The one formula the design checks use too (`load_sharing`).
        let shares = conv_model::load_sharing::clutch_drive_shares(first_gear, &all_params);
        let share = shares.as_ref().map_or(1.0, |shares| shares[0]);
        let feed_forward = drive.feed_forward(share * belt_mass);
        let feedback_gain = match &s.start {
            Start::Segmented(seg) => seg.feedback_gain.si,
            Start::Curve(_) => 1.0,
        };
        let vfd_follows_curve = matches!(s.start, Start::Curve(_));
        let first = programme.phases[0];
        // The motor is started unloaded behind an open clutch and waits at its
        // no-load speed; without a clutch (or with a VFD that performs the
        // curve itself) it starts from rest, coupled to the belt.
        let locked = matches!(drive.clutch, ClutchModel::None)
            || (vfd_follows_curve && matches!(drive.motor, MotorModel::Vfd(_)));
        let rho = drive.rim_per_output_radian();
        let mode = Mode {
            phase: first.kind,
            phase_start: first.start,
            phase_end: first.end,
            step: first.step,
            gear: first.gear,
            ratio: ratio0,
            locked,
            slip_dir: 1.0,
            leaving_lock: false,
            release_torque: 0.0,
            stop_clutch_torque: 0.0,
            accel_scale: 1.0,
            closing_accel: 0.0,
            closing_feedback: None,
            closing_on_curve: None,
            holdback_locked: false,
            brake_locked: false,
            brake_slip_dir: 1.0,
        };
        // The linear slopes until the first evaluation; `pattern` reads only
        // the columns.
        let initial_slopes: Vec<(f64, f64)> = stiffness
            .iter()
            .zip(&damping)
            .map(|(&k, &c)| (k, c))
            .collect();
        let mut scenario_drives = vec![head];
        let further_shares: Vec<Option<f64>> = (1..=further_specs.len())
            .map(|k| shares.as_ref().map(|shares| shares[k]))
            .collect();
        let further: Vec<FurtherDrive> = further_specs
            .into_iter()
            .zip(further_grips)
            .zip(further_shares)
            .map(
                |(((index, _, params, torque_ratio, start_delay), grip), belt_share)| {
                    scenario_drives.push(index);
                    let has_clutch = !matches!(params.clutch, ClutchModel::None);
                    let share = match belt_share {
                        Some(share) if has_clutch => share,
                        _ => 1.0,
                    };
                    // A drive with a clutch starts as the programme drive does:
                    // in the programme's first phase and gear (its own ratio),
                    // the clutch open unless a VFD performs the curve.
                    let mode = if has_clutch {
                        Mode {
                            ratio: params
                                .gearbox
                                .ratios
                                .get(first.gear.unwrap_or(0))
                                .copied()
                                .unwrap_or(params.gearbox.ratios[0]),
                            locked: vfd_follows_curve && matches!(params.motor, MotorModel::Vfd(_)),
                            ..mode.clone()
                        }
                    } else {
                        Mode {
                            phase: PhaseKind::Run,
                            phase_start: 0.0,
                            phase_end: f64::INFINITY,
                            step: 0,
                            gear: Some(0),
                            ratio: params.gearbox.ratios[0],
                            locked: true,
                            slip_dir: 1.0,
                            leaving_lock: false,
                            release_torque: 0.0,
                            stop_clutch_torque: 0.0,
                            accel_scale: 1.0,
                            closing_accel: 0.0,
                            closing_feedback: None,
                            closing_on_curve: None,
                            holdback_locked: false,
                            brake_locked: false,
                            brake_slip_dir: 1.0,
                        }
                    };
                    FurtherDrive {
                        feed_forward: params.feed_forward(share * belt_mass),
                        mode,
                        share,
                        rho: params.rim_per_output_radian(),
                        drive: params,
                        grip,
                        start_delay,
                        torque_ratio,
                    }
                },
            )
            .collect();
        let trips = scenario_drives
            .iter()
            .map(|&index| s.drives[index].trip.clone())
            .collect();
        let mut model = Model {
            further,
            share,
            scenario_drives,
            trips,
            stop_condition: None,
            trip_conditions: Vec::new(),
            grip,
            total_resistance: ring.total_resistance(),
            total_gravity: gravity.iter().sum(),
            drive,
            feed_forward,
            ring,
            layout,
            programme,
            take_up,
            take_up_stop: None,
            take_up_left: None,
            mode,
            stiffness,
            damping,
            pre_extension,
            slack_stretch,
            mass,
            resistance,
            gravity,
            smoothing: s.belt.resistance_smoothing.si.max(f64::MIN_POSITIVE),
            resistance_law: conv_model::resistance::SpeedLaw::of(&s.belt),
            feedback_gain,
            vfd_follows_curve,
            rho,
            slip_resolution: 0.0,
            relative_tolerance: s.simulate.rtol.si,
            tension_buf: vec![0.0; n],
            stretch_buf: vec![0.0; n],
            slope_buf: initial_slopes,
            ydot_buf: Vec::new(),
            eval_buf: Vec::new(),
            jf_buf: Vec::new(),
            jf_rows: Vec::new(),
            observation: Observation::default(),
            recorded_nodes: Vec::new(),
            recorded_list: Vec::new(),
            upper: 0,
            lower: 0,
        };
        let (upper, lower) = model.bandwidths();
        // A follower's rows depend on its master's torque command. Next to
        // the master in the state order (a tandem drive at the head) that
        // coupling is stiff - the two pulleys move as one through a short
        // piece of belt - and Newton's iteration needs it: the band is
        // widened to hold it when that at most doubles the band. Far away in
        // the order (a tail drive, half the ring away) it would make the band
        // the whole ring; there the soft belt between the two pulleys makes
        // the coupling weak, and it is left out (docs/model.md, "Several
        // drives"; docs/performance.md for the measurement).
        let (cross_upper, cross_lower) = band_of(&model.follower_pattern());
        let (upper, lower) = if cross_upper <= 2 * upper.max(1) && cross_lower <= 2 * lower.max(1) {
            (upper.max(cross_upper), lower.max(cross_lower))
        } else {
            (upper, lower)
        };
        model.upper = upper;
        model.lower = lower;
        model.ydot_buf = vec![0.0; model.layout.len];
        model.jf_buf = vec![0.0; model.layout.len];
        model.stop_condition = crate::condition::stop_condition(s, &model)?;
        model.trip_conditions = crate::condition::trip_conditions(s, &model)?;
        Ok(model)
    }

    /// The state at t = 0: belt at rest in static equilibrium with the
    /// take-up (the pre-extensions carry the tension), drive at rest, motor at
    /// its no-load speed when a clutch separates it from the belt.
    ///
    /// The belt on the drive pulley starts at the creep that lets the
    /// pulley's friction hold it against the tension difference at rest (an
    /// inclined belt's weight): `m_w v_w' = T_2 - T_1 + F_grip = 0`, solved
    /// for the slip speed by bisection (the left side rises with it). Started
    /// at zero slip instead, the belt on the pulley would be thrown by the
    /// whole difference over its small mass at the first instant. A
    /// difference beyond the capacity leaves it at zero: the belt slips from
    /// rest.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.layout.len];
        for k in 0..self.drive_count() {
            let chain = self.chain(k, None);
            if !chain.mode.locked {
                y[chain.block.motor_speed] = chain.drive.motor.no_load_speed();
            }
            let u = chain.block.pulley_slip_speed;
            let (tight_element, loose_element) = self.side_elements(chain.block.node);
            let balance = |y: &mut Vec<f64>, slip: f64| {
                y[u] = slip;
                let (tight, loose) = (
                    self.tension(y, tight_element),
                    self.tension(y, loose_element),
                );
                loose - tight + chain.grip.grip(tight, loose, slip).force
            };
            let reach = 20.0 * chain.grip.pulley.creep_speed;
            let (mut low, mut high) = (-reach, reach);
            if balance(&mut y, low) < 0.0 && balance(&mut y, high) > 0.0 {
                for _ in 0..100 {
                    let mid = 0.5 * (low + high);
                    if balance(&mut y, mid) < 0.0 {
                        low = mid;
                    } else {
                        high = mid;
                    }
                }
                y[u] = 0.5 * (low + high);
            } else {
                y[u] = 0.0;
            }
        }
        y
    }

    /// How many drives the model has: the programme drive (0) and the
    /// further ones.
    pub fn drive_count(&self) -> usize {
        1 + self.further.len()
    }

    /// Model drive `k`'s chain; `master` is the programme drive's torque
    /// command (`master_command`), which a follower needs.
    pub fn chain(&self, k: usize, master: Option<D>) -> Chain<'_> {
        let block = self.layout.drives[k];
        match k.checked_sub(1).and_then(|i| self.further.get(i)) {
            None => Chain {
                model: self,
                drive: &self.drive,
                grip: &self.grip,
                feed_forward: &self.feed_forward,
                mode: &self.mode,
                rho: self.rho,
                block,
                start_delay: 0.0,
                follows: None,
                share: self.share,
                brake: self.programme.stop.and_then(|s| s.brake),
                trip: self.trips[0].as_ref(),
            },
            Some(f) => Chain {
                model: self,
                drive: &f.drive,
                grip: &f.grip,
                feed_forward: &f.feed_forward,
                mode: &f.mode,
                rho: f.rho,
                block,
                start_delay: f.start_delay,
                follows: f
                    .torque_ratio
                    .map(|ratio| (ratio, master.unwrap_or(D::c(0.0)))),
                share: f.share,
                brake: None,
                trip: self.trips[k].as_ref(),
            },
        }
    }

    /// Where model drive `k`'s root functions are: the programme drive's
    /// first three are the constants `ROOT_LOCK`, `ROOT_BREAKAWAY`,
    /// `ROOT_PULLEY_SLIP`; a further drive's three follow the take-up's;
    /// the belt-slip roots of every drive come last, so that the indices of
    /// the roots a one-drive model always had do not move.
    pub fn drive_roots(&self, k: usize) -> DriveRoots {
        let belt_slip = ROOTS + ROOTS_PER_DRIVE * self.further.len() + k;
        match k.checked_sub(1) {
            None => DriveRoots {
                lock: ROOT_LOCK,
                breakaway: ROOT_BREAKAWAY,
                pulley_slip: ROOT_PULLEY_SLIP,
                belt_slip,
            },
            Some(i) => {
                let first = ROOTS + ROOTS_PER_DRIVE * i;
                DriveRoots {
                    lock: first,
                    breakaway: first + 1,
                    pulley_slip: first + 2,
                    belt_slip,
                }
            }
        }
    }

    /// Where the rest root is: after every drive's roots, so that the
    /// indices of the others do not move. It watches the belt's mean speed
    /// falling to the rest speed in a stop phase (`stop::at_rest`).
    pub fn rest_root(&self) -> usize {
        ROOTS + ROOTS_PER_DRIVE * self.further.len() + self.drive_count()
    }

    /// Where drive `k`'s holdback root is: after the rest root.
    pub fn holdback_root(&self, k: usize) -> usize {
        self.rest_root() + 1 + k
    }

    /// Where the brake's root is: after the holdbacks' (`brake.rs`).
    pub fn brake_root(&self) -> usize {
        self.holdback_root(0) + self.drive_count()
    }

    /// Where the stop's condition root is: after the brake's, so that the
    /// indices of the others do not move (`condition.rs`).
    pub fn condition_root(&self) -> usize {
        self.brake_root() + 1
    }

    /// Where model drive `k`'s trip condition root is: after the stop's.
    pub fn trip_root(&self, k: usize) -> usize {
        self.condition_root() + 1 + k
    }

    /// The speed of the shaft a `stop brake`'s brake is on, rad/s (0
    /// without a brake).
    pub fn braked_shaft_speed(&self, y: &[f64]) -> f64 {
        let b = self.layout.drives[0];
        match self.programme.stop.and_then(|s| s.brake).map(|b| b.on) {
            Some(Shaft::Motor) => y[b.motor_speed],
            Some(Shaft::ReducerInput) => y[b.output_speed],
            Some(Shaft::Pulley) => y[b.output_speed] / self.drive.reducer.ratio,
            None => 0.0,
        }
    }

    /// The brake's root (the programme drive's; 1 without a brake, outside
    /// the brake phase and while a holdback holds the shaft). Sliding, the
    /// braked shaft's speed in its slide's direction, `s w`, falling through
    /// zero as the brake stops it; stuck, its torque less the torque it
    /// holds, `T_b(t) - |T_held|`, falling through zero when it can hold no
    /// more (docs/model.md, "The brake").
    fn brake_root_value(&self, t: f64, y: &[f64]) -> f64 {
        if self.programme.stop.and_then(|s| s.brake).is_none()
            || self.mode.phase != PhaseKind::Brake
            || self.mode.holdback_locked
        {
            return 1.0;
        }
        if self.mode.brake_locked {
            let held = self.drive_now_of(0, t, y).brake_held_torque.v;
            self.chain(0, None).brake_capacity(t) - held.abs()
        } else {
            self.mode.brake_slip_dir * self.braked_shaft_speed(y)
        }
    }

    /// The output-shaft speed below which drive `k`'s free holdback locks,
    /// rad/s (as a negative speed): a thousandth of the rest speed at the
    /// rim. The root `w_o + w_lock` is then positive at rest and in forward
    /// motion, and falls through zero only when the shaft turns back.
    pub fn holdback_lock_speed(&self, k: usize) -> f64 {
        1e-3 * self.rest_speed() / self.drive_rho(k)
    }

    /// Drive `k`'s holdback root: 1 without a holdback; free, the output
    /// shaft's speed plus its lock speed (falling through zero as it turns
    /// back); locked, the torque it holds (falling through zero when the
    /// belt pulls forward again).
    fn holdback_root_value(&self, k: usize, t: f64, y: &[f64]) -> f64 {
        if self.drive_params(k).holdback.is_none() {
            return 1.0;
        }
        if self.mode_of(k).holdback_locked {
            self.drive_now_of(k, t, y).holdback_torque.v
        } else {
            y[self.layout.drives[k].output_speed] + self.holdback_lock_speed(k)
        }
    }

    /// The belt's mean speed, m/s: the momentum of its units over their
    /// mass (the drive pulleys' belt is left out, its mass is the pulley's).
    /// A long elastic belt's units oscillate about it as the stopping wave
    /// travels, so it is the speed at which the belt as a whole moves.
    pub fn mean_belt_speed(&self, y: &[f64]) -> f64 {
        let (mut momentum, mut mass) = (0.0, 0.0);
        for i in 0..self.layout.nodes {
            if self.layout.is_belt_node(i) {
                momentum += self.mass[i] * y[self.layout.node_v[i]];
                mass += self.mass[i];
            }
        }
        if mass > 0.0 {
            momentum / mass
        } else {
            0.0
        }
    }

    /// The belt speed below which a stopping belt is at rest, m/s: the
    /// resistance law's smoothing speed `v_s`. Below it the regularised
    /// Coulomb law `F_r tanh(v / v_s)` is a viscous drag `F_r v / v_s` that
    /// would let the belt creep towards rest for ever (exponentially, with
    /// the time constant `m v_s / F_r`), where real friction has stopped it.
    pub fn rest_speed(&self) -> f64 {
        self.smoothing
    }

    /// Model drive `k`'s discrete state (the programme drive's is `mode`).
    pub fn mode_of(&self, k: usize) -> &Mode {
        match k.checked_sub(1).and_then(|i| self.further.get(i)) {
            None => &self.mode,
            Some(f) => &f.mode,
        }
    }

    /// Model drive `k`'s discrete state, for the run's events.
    pub fn mode_mut(&mut self, k: usize) -> &mut Mode {
        match k.checked_sub(1) {
            Some(i) if i < self.further.len() => &mut self.further[i].mode,
            _ => &mut self.mode,
        }
    }

    /// Model drive `k`'s parameters.
    pub fn drive_params(&self, k: usize) -> &DriveParams {
        match k.checked_sub(1).and_then(|i| self.further.get(i)) {
            None => &self.drive,
            Some(f) => &f.drive,
        }
    }

    /// Whether model drive `k` has a clutch (and so goes through the
    /// programme's phases with clutch events of its own).
    pub fn has_clutch(&self, k: usize) -> bool {
        !matches!(self.drive_params(k).clutch, ClutchModel::None)
    }

    /// The master's torque command as a follower sees it: its value, its
    /// explicit rate in time, and a unit slot `I_MASTER_TORQUE` through
    /// which the follower's rows get their partial derivative by it.
    fn master_command(d: &DriveEval) -> D {
        let mut m = D::var(d.motor_torque.v, I_MASTER_TORQUE);
        m.d[I_T] = d.motor_torque.d[I_T];
        m
    }

    /// The element arriving at drive node `node` (its tight side while it
    /// drives) and the one leaving it (the loose side).
    pub fn side_elements(&self, node: usize) -> (usize, usize) {
        let n = self.layout.nodes;
        (node, (node + n - 1) % n)
    }

    /// Every drive's chain evaluated at the state, the belt load included,
    /// with its grip (`tensions` per element).
    pub fn drive_evals(&self, t: f64, y: &[f64], tensions: &[f64]) -> Vec<(Grip, DriveEval)> {
        let mut out = Vec::with_capacity(self.drive_count());
        let mut master = None;
        for k in 0..self.drive_count() {
            let chain = self.chain(k, master);
            let (tight, loose) = self.side_elements(chain.block.node);
            let grip = chain.grip.grip(
                tensions[tight],
                tensions[loose],
                y[chain.block.pulley_slip_speed],
            );
            let d = chain.drive_eval(t, y, grip.force);
            if k == 0 {
                master = Some(Model::master_command(&d));
            }
            out.push((grip, d));
        }
        out
    }

    pub fn take_up_element(&self) -> usize {
        match self.take_up {
            TakeUpModel::Gravity { element, .. } | TakeUpModel::Fixed { element } => element,
        }
    }

    /// Node `i`'s displacement; node 0's is the belt's on the drive pulley,
    /// the rim's less the slip (`pulley_slip`).
    /// Node `i`'s displacement and speed together (`node_x`, `node_v`),
    /// with one look-up of whether a drive turns it.
    #[inline]
    fn node_xv(&self, y: &[f64], i: usize) -> (f64, f64) {
        match self.layout.node_drive[i] {
            Some(k) => {
                let b = &self.layout.drives[k];
                let rho = self.drive_rho(k);
                (
                    rho * y[b.output_angle] - y[b.pulley_slip_distance],
                    rho * y[b.output_speed] - y[b.pulley_slip_speed],
                )
            }
            None => (y[self.layout.node_x[i]], y[self.layout.node_v[i]]),
        }
    }

    fn node_x(&self, y: &[f64], i: usize) -> f64 {
        match self.layout.node_drive[i] {
            Some(k) => {
                let b = &self.layout.drives[k];
                self.drive_rho(k) * y[b.output_angle] - y[b.pulley_slip_distance]
            }
            None => y[self.layout.node_x[i]],
        }
    }

    fn node_v(&self, y: &[f64], i: usize) -> f64 {
        match self.layout.node_drive[i] {
            Some(k) => {
                let b = &self.layout.drives[k];
                self.drive_rho(k) * y[b.output_speed] - y[b.pulley_slip_speed]
            }
            None => y[self.layout.node_v[i]],
        }
    }

    /// `r_d / i_r` of model drive `k`.
    pub fn drive_rho(&self, k: usize) -> f64 {
        match k.checked_sub(1) {
            None => self.rho,
            Some(i) => self.further[i].rho,
        }
    }

    /// Node `i`'s speed, m/s: a belt node's state, or the rim speed of a
    /// drive pulley (what the trace records for a probe there).
    pub fn node_rim_speed(&self, y: &[f64], i: usize) -> f64 {
        match self.layout.node_drive[i] {
            Some(k) => self.drive_rho(k) * y[self.layout.drives[k].output_speed],
            None => y[self.layout.node_v[i]],
        }
    }

    /// Node `i`'s position, m (a drive pulley's: its rim's travel).
    pub fn node_rim_position(&self, y: &[f64], i: usize) -> f64 {
        match self.layout.node_drive[i] {
            Some(k) => self.drive_rho(k) * y[self.layout.drives[k].output_angle],
            None => y[self.layout.node_x[i]],
        }
    }

    /// The slip speed on the drive pulley, `u = v_rim - v_w`, m/s: positive
    /// while the rim runs ahead of the belt on it.
    pub fn pulley_slip_speed(&self, y: &[f64]) -> f64 {
        y[self.layout.pulley_slip_speed]
    }

    /// The speed of the belt on the drive pulley, m/s.
    pub fn pulley_belt_speed(&self, y: &[f64]) -> f64 {
        self.node_v(y, 0)
    }

    /// The friction force the drive pulley passes to the belt at side
    /// tensions `tight` and `loose` (`pulley_slip`).
    pub fn pulley_grip(&self, y: &[f64], tight: f64, loose: f64) -> Grip {
        self.grip.grip(tight, loose, self.pulley_slip_speed(y))
    }

    /// Stretch of element `j` (m) and its rate (m/s); the take-up element's
    /// path is lengthened by twice the carriage travel.
    pub fn stretch(&self, y: &[f64], j: usize) -> (f64, f64) {
        let next = self.next_node(j);
        let mut s = self.node_x(y, j) - self.node_x(y, next) + self.pre_extension[j];
        let mut r = self.node_v(y, j) - self.node_v(y, next);
        if let (Some((cy, cv)), TakeUpModel::Gravity { element, .. }) =
            (self.layout.carriage, self.take_up)
        {
            if element == j {
                s += 2.0 * y[cy];
                r += 2.0 * y[cv];
            }
        }
        (s, r)
    }

    fn tension(&self, y: &[f64], j: usize) -> f64 {
        self.element_force(y, j).tension
    }

    /// Element `j`'s tension at the state, N.
    pub fn element_tension(&self, y: &[f64], j: usize) -> f64 {
        self.tension(y, j)
    }

    /// The node element `j` leads to: `(j + 1) % n` without the integer
    /// division, which showed in the profile of every right-hand side.
    fn next_node(&self, j: usize) -> usize {
        if j + 1 == self.layout.nodes {
            0
        } else {
            j + 1
        }
    }

    /// Element `j`'s tension-only law at the state (`element_law::force`).
    fn element_force(&self, y: &[f64], j: usize) -> crate::element_law::ElementForce {
        self.element_force_and_stretch(y, j).0
    }

    /// [`element_force`](Model::element_force) and the stretch it used.
    fn element_force_and_stretch(
        &self,
        y: &[f64],
        j: usize,
    ) -> (crate::element_law::ElementForce, f64) {
        let (s, r) = self.stretch(y, j);
        let force = crate::element_law::force(
            s,
            r,
            self.stiffness[j],
            self.damping[j],
            self.slack_stretch[j],
        );
        (force, s)
    }

    /// Every element's stretch, m, at the state of the last right-hand side
    /// (or [`observe`](Model::observe)): what [`stretch`](Model::stretch)
    /// gives for that state, without computing it again.
    pub fn last_stretches(&self) -> &[f64] {
        &self.stretch_buf
    }

    /// The state columns element `j`'s tension depends on, with the partial
    /// derivative of the tension for each, at the state `fill_tensions` last
    /// evaluated (the law's slopes `dT/ds`, `dT/dr`). A fixed-size value
    /// rather than a `Vec`, because the Jacobian asks for two gradients per
    /// node at every evaluation and at every output, and a heap allocation
    /// each time cost more than the arithmetic.
    fn tension_gradient(&self, j: usize) -> Gradient {
        let next = self.next_node(j);
        let (k, c) = self.slope_buf[j];
        let mut out = Gradient::default();
        for (node, sign) in [(j, 1.0), (next, -1.0)] {
            if let Some(drive) = self.layout.node_drive[node] {
                let b = &self.layout.drives[drive];
                let rho = self.drive_rho(drive);
                out.push(b.output_angle, sign * k * rho);
                out.push(b.output_speed, sign * c * rho);
                out.push(b.pulley_slip_distance, -sign * k);
                out.push(b.pulley_slip_speed, -sign * c);
            } else {
                out.push(self.layout.node_x[node], sign * k);
                out.push(self.layout.node_v[node], sign * c);
            }
        }
        if let (Some((cy, cv)), TakeUpModel::Gravity { element, .. }) =
            (self.layout.carriage, self.take_up)
        {
            if element == j {
                out.push(cy, 2.0 * k);
                out.push(cv, 2.0 * c);
            }
        }
        out
    }

    fn resistance_force(&self, i: usize, v: f64) -> (f64, f64) {
        let (factor, slope) = self.resistance_law.factor(v);
        (self.resistance[i] * factor, self.resistance[i] * slope)
    }
}

impl Model {
    /// Fills every element's tension and slopes and returns the power the
    /// dampers dissipate, `sum V_j r_j` (`element_law`), from one stretch
    /// evaluation per element.
    ///
    /// The stretches are those of [`stretch`](Model::stretch), computed in
    /// the same order of operations, but walking the ring once with each
    /// node's displacement and speed carried to the next element: calling
    /// `stretch` per element (two node look-ups with the drive-pulley and
    /// take-up cases each) was a third of the right-hand side's cost on long
    /// belts (docs/performance.md, "Reference CVODE program").
    fn fill_tensions(&mut self, y: &[f64]) -> f64 {
        let n = self.layout.nodes;
        let mut buf = std::mem::take(&mut self.tension_buf);
        let mut slopes = std::mem::take(&mut self.slope_buf);
        let mut stretches = std::mem::take(&mut self.stretch_buf);
        let mut damping_power = 0.0;
        // The carriage's element, or none (an index no element has): one
        // comparison per element instead of matching an option.
        let (carriage_element, cy, cv) = match (self.layout.carriage, self.take_up) {
            (Some((cy, cv)), TakeUpModel::Gravity { element, .. }) => (element, cy, cv),
            _ => (usize::MAX, 0, 0),
        };
        // Each node's displacement and speed (`node_xv`: a driven node's from
        // its drive's pulley) is looked up once and carried to the next
        // element.
        let (x0, v0) = self.node_xv(y, 0);
        let (mut x_here, mut v_here) = (x0, v0);
        let parameters = self
            .pre_extension
            .iter()
            .zip(&self.stiffness)
            .zip(&self.damping)
            .zip(&self.slack_stretch);
        for (j, (((slot, slope), stretch), (((&pre, &k), &c), &delta))) in buf
            .iter_mut()
            .zip(slopes.iter_mut())
            .zip(stretches.iter_mut())
            .zip(parameters)
            .enumerate()
            .take(n)
        {
            let (x_next, v_next) = if j + 1 == n {
                (x0, v0)
            } else {
                self.node_xv(y, j + 1)
            };
            let mut s = x_here - x_next + pre;
            let mut r = v_here - v_next;
            if j == carriage_element {
                s += 2.0 * y[cy];
                r += 2.0 * y[cv];
            }
            let f = crate::element_law::force(s, r, k, c, delta);
            *slot = f.tension;
            *slope = (f.by_stretch, f.by_rate);
            *stretch = s;
            damping_power += f.dissipation;
            (x_here, v_here) = (x_next, v_next);
        }
        self.tension_buf = buf;
        self.slope_buf = slopes;
        self.stretch_buf = stretches;
        damping_power
    }

    /// The right-hand side, also usable outside CVODE. Returns the
    /// programme drive's evaluation; every drive's is in `eval_buf`.
    pub fn eval_rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> DriveEval {
        let n = self.layout.nodes;
        let belt_damping = self.fill_tensions(y);
        let mut evals = std::mem::take(&mut self.eval_buf);
        evals.clear();
        let tensions = &self.tension_buf;
        let l = &self.layout;
        let mut master = None;
        // The drives' powers, summed over the drives into the quadratures.
        let mut totals = [0.0; 4];
        for k in 0..self.drive_count() {
            let chain = self.chain(k, master);
            let b = chain.block;
            let (tight, loose) = self.side_elements(b.node);
            let grip = chain
                .grip
                .grip(tensions[tight], tensions[loose], y[b.pulley_slip_speed]);
            let d = chain.drive_eval(t, y, grip.force);
            if k == 0 {
                master = Some(Model::master_command(&d));
            }
            ydot[b.motor_speed] = d.motor_dot.v;
            ydot[b.input_speed] = d.input_dot.v;
            ydot[b.output_angle] = y[b.output_speed];
            ydot[b.output_speed] = d.output_dot.v;
            if let Some(a) = b.actuator {
                ydot[a] = d.actuator_dot.v;
            }
            if let Some(z) = b.speed_loop {
                ydot[z] = d.speed_loop_dot.v;
            }
            // The belt on the drive pulley is pulled back by the tight side, on
            // by the loose side and the pulley's grip; the slip's rate is the
            // rim's acceleration less the belt's.
            ydot[b.pulley_slip_distance] = y[b.pulley_slip_speed];
            ydot[b.pulley_slip_speed] = chain.rho * d.output_dot.v
                - (tensions[loose] - tensions[tight] + grip.force) / chain.grip.wrap_mass;
            let p = chain.drive;
            let (wm, wi, wo) = (d.motor_speed, y[b.input_speed], y[b.output_speed]);
            let powers = [
                d.motor_torque.v * wm,
                if chain.mode.locked {
                    0.0
                } else {
                    d.clutch_torque.v * (wm - wi)
                },
                p.gearbox.input_damping * wi * wi
                    + p.gearbox.output_damping * wo * wo
                    + d.mesh_loss
                    + d.reducer_loss
                    + d.synchroniser_loss
                    + d.brake_loss,
                PulleyGrip::heat(&grip, y[b.pulley_slip_speed]),
            ];
            for (total, power) in totals.iter_mut().zip(powers) {
                *total += power;
            }
            if let Some(&own) = l.drive_slip_heat.get(k) {
                ydot[own] = powers[3];
            }
            if let Some(&own) = l.drive_clutch_heat.get(k) {
                ydot[own] = powers[1];
            }
            evals.push(DriveAtState { eval: d, powers });
        }
        let mut resistance_power = 0.0;
        for i in 1..n {
            if !l.is_belt_node(i) {
                continue;
            }
            let v = y[l.node_v[i]];
            let (friction, _) = self.resistance_force(i, v);
            resistance_power += friction * v;
            ydot[l.node_x[i]] = v;
            ydot[l.node_v[i]] =
                (tensions[i - 1] - tensions[i] - friction - self.gravity[i]) / self.mass[i];
        }
        if let (
            Some((cy, cv)),
            TakeUpModel::Gravity {
                element,
                force,
                mass,
                ..
            },
        ) = (l.carriage, self.take_up)
        {
            // Held at an end stop, the carriage does not move: the stop
            // carries the difference of the two forces (`take_up.rs`).
            if self.take_up_stop.is_some() {
                ydot[cy] = 0.0;
                ydot[cv] = 0.0;
            } else if let Some(w) = &self.take_up_winch() {
                ydot[cy] = y[cv];
                ydot[cv] = w.drum_accel(tensions[element], y[cv]).0;
            } else {
                ydot[cy] = y[cv];
                ydot[cv] = (force - 2.0 * tensions[element]) / mass;
            }
        }
        let q = l.quadrature;
        ydot[q + layout::Q_MOTOR] = totals[0];
        ydot[q + layout::Q_CLUTCH] = totals[1];
        ydot[q + layout::Q_DRIVE] = totals[2];
        ydot[q + layout::Q_BELT] = belt_damping;
        ydot[q + layout::Q_RESISTANCE] = resistance_power;
        ydot[q + layout::Q_PULLEY_SLIP] = totals[3];
        if let (Some(w), Some((_, cv))) = (l.take_up_work, l.carriage) {
            ydot[w] = 2.0 * tensions[self.take_up_element()] * y[cv];
        }
        let first = evals[0].eval;
        self.eval_buf = evals;
        first
    }

    /// The winch of a winch take-up, if the take-up is one.
    pub fn take_up_winch(&self) -> Option<crate::take_up::Winch> {
        match self.take_up {
            TakeUpModel::Gravity { winch, .. } => winch,
            TakeUpModel::Fixed { .. } => None,
        }
    }

    /// Kinetic plus potential energy of the whole system, J (spring energy
    /// of the pre-tensioned belt included, counterweight and lift potential
    /// measured from the initial position).
    pub fn stored_energy(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        let n = l.nodes;
        let mut e = 0.0;
        for k in 0..self.drive_count() {
            let chain = self.chain(k, None);
            let (b, p) = (chain.block, chain.drive);
            let (wm, wi, wo) = (y[b.motor_speed], y[b.input_speed], y[b.output_speed]);
            e += 0.5 * p.motor_inertia * wm * wm
                + 0.5 * p.gearbox.input_inertia * wi * wi
                + 0.5 * p.output_side_inertia() * wo * wo;
        }
        for i in 1..n {
            if !l.is_belt_node(i) {
                continue;
            }
            let v = y[l.node_v[i]];
            e += 0.5 * self.mass[i] * v * v + self.gravity[i] * y[l.node_x[i]];
        }
        for k in 0..self.drive_count() {
            let vw = self.node_v(y, l.drives[k].node);
            e += 0.5 * self.chain(k, None).grip.wrap_mass * vw * vw;
        }
        for j in 0..n {
            let (s, _) = self.stretch(y, j);
            e += crate::element_law::stored_energy(s, self.stiffness[j], self.slack_stretch[j]);
        }
        // The counterweight's potential; a winch's work is its own
        // quadrature (`Layout::take_up_work`).
        if let (
            Some((cy, cv)),
            TakeUpModel::Gravity {
                force,
                mass,
                winch: None,
                ..
            },
        ) = (l.carriage, self.take_up)
        {
            e += 0.5 * mass * y[cv] * y[cv] - force * y[cy];
        }
        e
    }

    /// Tight-side and loose-side tension of the head drive, N.
    pub fn drive_tensions(&self, y: &[f64]) -> (f64, f64) {
        (self.tension(y, 0), self.tension(y, self.layout.nodes - 1))
    }

    /// The programme drive's chain evaluated at a state, the belt load
    /// included.
    pub fn drive_now(&self, t: f64, y: &[f64]) -> DriveEval {
        self.drive_now_of(0, t, y)
    }

    /// Model drive `k`'s chain evaluated at a state, the belt load on its
    /// pulley included (a follower's master command read as zero: a
    /// follower has no clutch, whose events are what this serves).
    pub fn drive_now_of(&self, k: usize, t: f64, y: &[f64]) -> DriveEval {
        let chain = self.chain(k, None);
        let b = chain.block;
        let (tight, loose) = self.side_elements(b.node);
        let grip = chain.grip.grip(
            self.tension(y, tight),
            self.tension(y, loose),
            y[b.pulley_slip_speed],
        );
        chain.drive_eval(t, y, grip.force)
    }
}

impl OdeSystem for Model {
    fn len(&self) -> usize {
        self.layout.len
    }

    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        self.eval_rhs(t, y, ydot);
        if ydot.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(RhsError::Recoverable)
        }
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        self.eval_jacobian(t, y, jac);
        Ok(())
    }

    fn num_roots(&self) -> usize {
        self.trip_root(0) + self.drive_count()
    }

    /// Per drive: the clutch's lock-up (the slip reaching zero in its
    /// direction) and break-away (the holding limit falling below the
    /// torque the locked system needs), constant for a drive without a
    /// clutch; and the slip reserve of its pulley, positive while the pulley
    /// holds, and the grip limit less the belt's slip speed on it, positive
    /// while the belt creeps. Then the take-up's.
    fn roots(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        for k in 0..self.drive_count() {
            let DriveRoots {
                lock,
                breakaway,
                pulley_slip,
                belt_slip,
            } = self.drive_roots(k);
            let chain = self.chain(k, None);
            let b = chain.block;
            let (tight_element, loose_element) = self.side_elements(b.node);
            let (tight, loose) = (
                self.tension(y, tight_element),
                self.tension(y, loose_element),
            );
            g[pulley_slip] = chain.drive.pulley.slip_reserve(tight, loose);
            g[belt_slip] = crate::pulley_slip::GRIP_LIMIT_IN_CREEP_SPEEDS
                * chain.grip.pulley.creep_speed
                - y[b.pulley_slip_speed].abs();
            let no_clutch = matches!(chain.drive.clutch, ClutchModel::None);
            if no_clutch && (k > 0 || chain.mode.locked) {
                // A locked drive without a clutch has no limit to break
                // away from: its chain's evaluation would give these very
                // values (an infinite limit), so it is not made.
                g[lock] = 1.0;
                g[breakaway] = 1.0;
                continue;
            }
            // A slip that has just started from zero: the lock root is
            // shifted by the slip resolution, so that a slip growing against
            // its direction crosses it (the run then locks the clutch or
            // turns the direction: `run::lock_clutch`), and the break-away
            // root, unused while slipping, falls through zero when the slip
            // has grown past the resolution in its direction (the run then
            // goes back to the plain lock root).
            let slip_roots = |slip: f64| {
                let s = chain.mode.slip_dir * slip;
                if chain.mode.leaving_lock {
                    let r = self.slip_resolution;
                    (s + r, r - s)
                } else {
                    (s, 1.0)
                }
            };
            if !chain.mode.locked && chain.drive.motor_inertia > 0.0 {
                // A motor with rotor inertia behind a slipping clutch turns
                // at its state's speed, which is all the lock root reads:
                // the chain's evaluation is not needed for it.
                (g[lock], g[breakaway]) = slip_roots(y[b.motor_speed] - y[b.input_speed]);
                continue;
            }
            let grip = chain.grip.grip(tight, loose, y[b.pulley_slip_speed]);
            let d = chain.drive_eval(t, y, grip.force);
            if chain.mode.locked {
                g[lock] = 1.0;
                g[breakaway] = if d.clutch_limit.is_finite() {
                    d.clutch_limit - d.clutch_torque.v.abs()
                } else {
                    1.0
                };
            } else {
                (g[lock], g[breakaway]) = slip_roots(d.motor_speed - y[b.input_speed]);
            }
        }
        g[ROOT_TAKE_UP] = crate::take_up::root(self, y);
        g[self.rest_root()] = if self.mode.phase.is_stop() {
            self.mean_belt_speed(y) - self.rest_speed()
        } else {
            1.0
        };
        for k in 0..self.drive_count() {
            g[self.holdback_root(k)] = self.holdback_root_value(k, t, y);
        }
        g[self.brake_root()] = self.brake_root_value(t, y);
        g[self.condition_root()] = crate::condition::root(self, y);
        for k in 0..self.drive_count() {
            g[self.trip_root(k)] = crate::condition::trip_root(self, k, y);
        }
        Ok(())
    }
}

/// How long the TCU takes to close the clutch slip that remains at the end
/// of a gear's ramp (docs/model.md, "Closing the slip"): half the hold, or a
/// quarter of the ramp when the gear has no hold (the slip is then closed in
/// the next phase, for the last gear in the run after `end_of_start`).
pub fn slip_closing_time(plan: &conv_model::programme::StepPlan) -> f64 {
    let hold = plan.hold_end - (plan.ramp_start + plan.ramp);
    if hold > 0.0 {
        hold / 2.0
    } else {
        plan.ramp / 4.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model_of(relative: &str) -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
        let checked = conv_sema::check_file(&path).expect("scenario readable");
        let scenario = checked.scenario.expect("scenario lowers");
        Model::new(&scenario).expect("model builds")
    }

    /// `J f` in the rows `rows` walks, at the state `eval_rhs` last saw.
    fn product(model: &mut Model, t: f64, y: &[f64], ydot: &[f64], rows: JacobianRows) -> Vec<f64> {
        let quadrature = model.layout.quadrature;
        let mut out = vec![0.0; model.layout.len];
        model.jacobian_entries(t, y, rows, |row, col, v| {
            if col < quadrature {
                out[row] += v * ydot[col];
            }
        });
        out
    }

    /// The rows `JacobianRows::Jerks` walks (the belt nodes' speed rows and
    /// the output shafts' rows, with the drive evaluations of the last
    /// `eval_rhs`) sum to the same bits as those rows of the whole Jacobian
    /// walked afresh: `observe`'s jerks do not depend on which walk made
    /// them. Checked at states off the rest state (every state moved by a
    /// different small amount) in scenarios with each kind of drive: the
    /// paper's torque-controlled clutch behind a motor without inertia, a
    /// dry clutch, a VFD with a follower at the tail, two AMT drives.
    #[test]
    fn the_jerks_rows_are_the_jacobians_rows_bit_for_bit() {
        for file in [
            "../../examples/li2022/amt-8-gear.conv",
            "../../examples/two-drives/head-tail.conv",
            "../../examples/two-drives/head-tail-amt.conv",
            "../../examples/vfd-sine/vfd-sine.conv",
            "../../examples/variants/winch-take-up.conv",
            "tests/scenarios/head-tail-amt-dry.conv",
            "tests/scenarios/seed-7005-vfd-rotor-inertia-dry.conv",
        ] {
            let mut model = model_of(file);
            let len = model.layout.len;
            let mut y = model.initial_state();
            for (i, v) in y.iter_mut().enumerate() {
                *v += 1e-3 * (1.0 + (i as f64).sin());
            }
            let t = 0.37;
            let mut ydot = vec![0.0; len];
            model.eval_rhs(t, &y, &mut ydot);
            let every_node: Vec<usize> = (0..model.layout.nodes).collect();
            let jerks = product(
                &mut model,
                t,
                &y,
                &ydot,
                JacobianRows::Jerks {
                    nodes: Some(&every_node),
                },
            );
            let all = product(&mut model, t, &y, &ydot, JacobianRows::All);
            let l = &model.layout;
            let mut rows: Vec<usize> = (1..l.nodes)
                .filter(|&i| l.is_belt_node(i))
                .map(|i| l.node_v[i])
                .collect();
            rows.extend(l.drives.iter().map(|b| b.output_speed));
            for row in rows {
                assert_eq!(
                    jerks[row].to_bits(),
                    all[row].to_bits(),
                    "{file}: row {row}: {} against {}",
                    jerks[row],
                    all[row]
                );
            }
            // The rows are not trivially zero: the belt moves off its rest.
            assert!(all.iter().any(|v| *v != 0.0), "{file}: J f is zero");
        }
    }
}

//! How several drives share the belt's drive force: the one formula the
//! design checks judge each drive by (docs/model.md, "Load sharing in the
//! design checks"), written so that the simulator's reports can call it too.
//!
//! Quasi-statics. At a moment of the start the belt moves as one body at the
//! commanded acceleration `a` and speed `v`, so the drives together must pull
//! the belt's drive force
//!
//! ```text
//! F_b = F_f + F_lift + m_b a
//! ```
//!
//! (the same force `conv::design::pulley_slip` has always asked of the head
//! drive). Each drive `k` is its chain locked in its running gear (the
//! simulator's locked equation of section 2, forward efficiencies), so its
//! pulley force is affine in its motor torque `T_k`:
//!
//! ```text
//! F_k = (eta_r / rho) (eta_g i_g T_k - J_k w_o_dot - C_k w_o)
//! J_k = J_out + eta_g i_g^2 (J_i + J_m),  C_k = C_o + eta_g i_g^2 C_i
//! rho = r_d / i_r,  w_o = v / rho,  w_o_dot = a / rho
//! ```
//!
//! The load-sharing law of each drive (`ShareLaw`) then fixes the torques:
//!
//! - a follower (`follows`, `torque_ratio = r`): `T_k = r T_1`, `T_1` the
//!   programme drive's torque (the simulator's `Chain::motor_torque`);
//! - a VFD with `droop = d` on its own loop: settled (and at a constant
//!   acceleration, which its type-2 loop follows without error) it runs on
//!   its droop line `w_m = w_ref - c T`, `c = d n_rated / T_lim`, with
//!   `w_ref = n_rated v / v_target` and `w_m = i_g (v - delta) / rho`, `delta`
//!   the belt's lag behind the commanded speed, so
//!   `T_k = (kappa - mu) v / c + mu delta / c` with `kappa = n_rated / v_target`
//!   and `mu = i_g / rho`;
//! - an induction motor on a further drive: its Kloss torque at the motor
//!   speed the commanded belt speed gives;
//! - a drive before its `start_delay`: off, `T_k = 0` (its chain is dragged);
//! - a further drive from its `trip`'s `at`: off the same way (`Tripped`;
//!   its torque falls as `exp(-(t - at) / tau)`, and the others must carry
//!   the belt without it, which judging it off from `at` asks of them at
//!   once). The programme drive is never judged off: a trip of it takes its
//!   followers and its TCU's control down, and only the run shows where the
//!   belt goes then;
//! - the drive that closes the balance (`Closing`): the programme drive
//!   unless it droops (its TCU or speed loop makes the belt follow the
//!   programme, taking whatever the other drives leave), or a further VFD
//!   without droop (its integral pins `delta` so that its motor runs on its
//!   reference).
//!
//! With no closing drive `delta` is the unknown; with one, its torque is.
//! Either way `sum F_k = F_b` is one linear equation. Two or more closing
//! drives (speed loops without droop on one belt) leave the split
//! undetermined: the integrals share the load as their histories left them.
//! Then one split is returned per closing drive, in which that drive closes
//! the balance and the other closing drives hold their pulley force at zero
//! (`Undetermined`): each drive is judged on the split that gives it the
//! largest force (`judging_split`), which is conservative for every drive.
//!
//! Torques are not clamped to the motors' limits here: a share is what the
//! law asks of a drive, and `conv::design::breakdown_torque` compares it
//! with what the motor has.

use crate::drive::{ClutchModel, DriveParams, MotorModel};
use crate::programme::Programme;
use crate::ring::Ring;
use conv_sema::scenario::{Motor, Scenario};

/// The belt's load on the drives together: every mass the start accelerates,
/// the running resistance and the lift.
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
    /// The whole belt's load (`ring` is `ring::discretise(s)`).
    pub fn of_ring(s: &Scenario, ring: &Ring) -> BeltLoad {
        BeltLoad {
            mass: s.belt.total_mass(),
            resistance: ring.total_resistance(),
            lift: lift_force(ring),
        }
    }

    /// The whole belt's load.
    pub fn of(s: &Scenario) -> BeltLoad {
        BeltLoad::of_ring(s, &crate::ring::discretise(s))
    }

    /// `F_f + F_lift + m_b a`, N: the force the drives together pull at belt
    /// acceleration `accel`.
    pub fn drive_force(&self, accel: f64) -> f64 {
        self.resistance + self.lift + self.mass * accel
    }

    /// The part `fraction` of this load (one drive's share).
    pub fn scaled(&self, fraction: f64) -> BeltLoad {
        BeltLoad {
            mass: fraction * self.mass,
            resistance: fraction * self.resistance,
            lift: fraction * self.lift,
        }
    }
}

/// The shares of the belt's eq. 23 that the drives with a clutch and AMT
/// ask their clutches for (docs/model.md, "Several AMT drives"): in
/// proportion to the rim force each motor can give in the programme's first
/// gear `first_gear`, so that like drives share equally and the shares add
/// up to the whole belt. One entry per drive in `drives`, 0 for a drive
/// without a clutch. `None` when fewer than two drives have a clutch (or
/// none can pull): then the programme drive's law drives the whole belt.
/// The simulator's TCU (`conv_sim::model::Model::new`) and the design
/// checks (`ShareLaw::BeltShare`) both read it.
pub fn clutch_drive_shares(first_gear: usize, drives: &[&DriveParams]) -> Option<Vec<f64>> {
    let rim_capacity = |p: &DriveParams| -> f64 {
        if matches!(p.clutch, ClutchModel::None) {
            return 0.0;
        }
        let g = p.gearbox.ratios.get(first_gear).copied().unwrap_or(1.0);
        p.motor.max_torque() * g * p.gearbox.efficiency * p.reducer.ratio * p.reducer.efficiency
            / p.pulley.radius
    };
    let capacities: Vec<f64> = drives.iter().map(|p| rim_capacity(p)).collect();
    let total: f64 = capacities.iter().sum();
    let pulling = capacities.iter().filter(|&&c| c > 0.0).count();
    if pulling < 2 || total <= 0.0 {
        return None;
    }
    Some(capacities.iter().map(|c| c / total).collect())
}

/// Total force along the belt that gravity adds against travel, N (the
/// lift forces of inclined segments; zero on a level belt).
pub fn lift_force(ring: &Ring) -> f64 {
    ring.nodes.iter().map(|n| n.gravity_force).sum()
}

/// A moment of the start at which the shares are asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint {
    /// s after the programme's t = 0: decides which drives are switched on
    /// (a drive is on from its `start_delay`, as in the simulator).
    pub time: f64,
    /// Commanded belt acceleration, m/s^2.
    pub accel: f64,
    /// Commanded belt speed, m/s.
    pub speed: f64,
}

/// How a drive's torque is decided (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShareLaw {
    /// The only drive: it carries everything.
    Alone,
    /// It makes the belt follow the programme and takes what the others leave.
    Closing,
    /// `torque_ratio` times the programme drive's torque.
    Follower { ratio: f64 },
    /// On its droop line (`droop` as a fraction).
    Droop { droop: f64 },
    /// An induction motor on its Kloss curve at the belt's speed.
    Kloss,
    /// A further drive with a clutch and AMT: the TCU asks its clutch for
    /// this share of the belt's eq. 23 besides its own chain's inertia and
    /// damping (`clutch_drive_shares`), so its pulley puts `share` of the
    /// belt's drive force on the belt.
    BeltShare { share: f64 },
    /// Before its `start_delay`.
    Off,
    /// A further drive from its `trip` at `at` (s) on.
    Tripped { at: f64 },
    /// A speed loop without droop beside another: in this split it holds its
    /// pulley force at zero (another split lets it close the balance).
    Undetermined,
}

impl ShareLaw {
    /// A few words for diagnostics: "master-follower, torque_ratio 0.5".
    pub fn describe(&self) -> String {
        match self {
            ShareLaw::Alone => "the only drive".to_string(),
            ShareLaw::Closing => "speed control, takes the rest".to_string(),
            ShareLaw::Follower { ratio } => {
                format!(
                    "master-follower, torque_ratio {}",
                    conv_units::sig(*ratio, 3)
                )
            }
            ShareLaw::Droop { droop } => {
                format!("droop {} %", conv_units::sig(100.0 * droop, 3))
            }
            ShareLaw::Kloss => "induction motor on its Kloss curve".to_string(),
            ShareLaw::BeltShare { share } => format!(
                "clutch and AMT under the programme's TCU, {} % of the belt",
                conv_units::sig(100.0 * share, 3)
            ),
            ShareLaw::Off => "off before its start_delay".to_string(),
            ShareLaw::Tripped { at } if at.is_finite() => {
                format!("tripped at {} s", conv_units::sig(*at, 3))
            }
            ShareLaw::Tripped { .. } => "tripped on its condition".to_string(),
            ShareLaw::Undetermined => {
                "speed loop without droop beside another (split undetermined)".to_string()
            }
        }
    }
}

/// One drive's part of a split.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveShare {
    /// Index into `Scenario::drives`.
    pub drive: usize,
    pub law: ShareLaw,
    /// T_k at the motor shaft, N*m.
    pub motor_torque: f64,
    /// F_1 - F_2 at its pulley, N.
    pub force: f64,
}

/// How the drives share `belt_force` at one operating point.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadSplit {
    pub point: OperatingPoint,
    /// F_b = F_f + F_lift + m_b a, N; the shares' forces add up to it.
    pub belt_force: f64,
    /// One per drive, in loop order (`drives_in_loop`).
    pub shares: Vec<DriveShare>,
}

impl LoadSplit {
    pub fn share(&self, drive: usize) -> Option<&DriveShare> {
        self.shares.iter().find(|d| d.drive == drive)
    }

    /// Drive `drive`'s force as a fraction of the belt's, F_k / F_b (1 for
    /// the only drive exactly; 0 without a belt force).
    pub fn fraction(&self, drive: usize) -> f64 {
        match self.share(drive) {
            Some(d) if d.law == ShareLaw::Alone => 1.0,
            Some(d) if self.belt_force != 0.0 => d.force / self.belt_force,
            _ => 0.0,
        }
    }
}

/// A value affine in the split's one unknown: `per_unknown u + constant`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Affine {
    per_unknown: f64,
    constant: f64,
}

impl Affine {
    fn constant(value: f64) -> Affine {
        Affine {
            per_unknown: 0.0,
            constant: value,
        }
    }

    fn at(&self, u: f64) -> f64 {
        self.per_unknown * u + self.constant
    }
}

/// One drive's chain as the split needs it.
struct ChainLine {
    drive: usize,
    params: DriveParams,
    law: ShareLaw,
    /// `eta_r eta_g i_g / rho`: pulley force per N*m of motor torque, 1/m.
    per_torque: f64,
    /// `eta_r (J_k w_o_dot + C_k w_o) / rho`: what the chain itself takes, N.
    own: f64,
    /// `i_g / rho`: motor rad/s per m/s of belt.
    motor_per_belt: f64,
    /// `n_rated / v_target`: the reference's rad/s per m/s of command.
    reference_per_belt: f64,
}

impl ChainLine {
    /// The torque for pulley force `force`, N*m.
    fn torque_for(&self, force: f64) -> f64 {
        if self.per_torque > 0.0 {
            (force + self.own) / self.per_torque
        } else {
            0.0
        }
    }

    /// `c = d n_rated / T_lim` of a drooping VFD, rad/s per N*m.
    fn droop_slope(&self) -> f64 {
        match (&self.params.motor, self.law) {
            (MotorModel::Vfd(v), ShareLaw::Droop { droop }) if v.max_torque > 0.0 => {
                droop * v.rated_speed / v.max_torque
            }
            _ => 0.0,
        }
    }
}

/// The splits of the belt's drive force among the drives at `point`: one
/// when the laws decide it, one per closing drive when they leave it
/// undetermined (module documentation); empty when a drive's parameters
/// cannot be built (the checker reports that).
pub fn splits(s: &Scenario, load: &BeltLoad, point: OperatingPoint) -> Vec<LoadSplit> {
    let Some((programme_index, _)) = s.programme_drive() else {
        return Vec::new();
    };
    // A programme that cannot be planned is the checker's to report; the
    // split then takes the first gear and no speed reference.
    let programme = Programme::from_scenario(s).ok();
    let target = programme.as_ref().map_or(0.0, Programme::final_speed);
    let programme_gear = match &programme {
        Some(p) if !p.phases.is_empty() => {
            let step = p.phase_at(point.time).step;
            p.steps.get(step).map_or(0, |st| st.gear)
        }
        Some(p) => p.steps.first().map_or(0, |st| st.gear),
        None => 0,
    };
    let curve_start = matches!(s.start, conv_sema::scenario::Start::Curve(_));
    let placed = s.drives_in_loop();
    let alone = placed.len() == 1;
    let Ok(all_params) = placed
        .iter()
        .map(|p| DriveParams::from_scenario(p.drive))
        .collect::<Result<Vec<_>, _>>()
    else {
        return Vec::new();
    };
    let first_gear = programme
        .as_ref()
        .and_then(|p| p.steps.first())
        .map_or(0, |st| st.gear);
    let belt_shares = clutch_drive_shares(first_gear, &all_params.iter().collect::<Vec<_>>());
    let mut lines = Vec::with_capacity(placed.len());
    for (k, (p, params)) in placed.iter().zip(all_params).enumerate() {
        let has_clutch = !matches!(params.clutch, ClutchModel::None);
        let is_programme = p.index == programme_index;
        let own_loop_vfd = matches!(p.drive.motor, Motor::Vfd(_)) && p.drive.follows.is_none();
        let droop = match &p.drive.motor {
            Motor::Vfd(v) => v.droop.si,
            Motor::Induction(_) => 0.0,
        };
        let law = if alone {
            ShareLaw::Alone
        } else if !is_programme && point.time < p.drive.start_delay.si {
            ShareLaw::Off
        } else if let (false, Some(at)) = (
            is_programme,
            // A trip on a condition has no time before the run: it is
            // judged tripped in the settled running after the start only.
            p.drive
                .trip
                .as_ref()
                .map(|t| t.at().map_or(f64::INFINITY, |at| at.si))
                .filter(|&at| point.time >= at),
        ) {
            ShareLaw::Tripped { at }
        } else if let (false, true, Some(shares)) = (is_programme, has_clutch, &belt_shares) {
            ShareLaw::BeltShare { share: shares[k] }
        } else if let (false, Some(f)) = (is_programme, &p.drive.follows) {
            ShareLaw::Follower {
                ratio: f.torque_ratio.si,
            }
        } else if own_loop_vfd && droop > 0.0 && (curve_start || !is_programme) {
            ShareLaw::Droop { droop }
        } else if is_programme || own_loop_vfd {
            ShareLaw::Closing
        } else {
            ShareLaw::Kloss
        };
        // A clutch drive shifts with the programme drive (one TCU).
        let gear = if is_programme || has_clutch {
            programme_gear
        } else {
            0
        };
        let i_g = params.gearbox.ratios.get(gear).copied().unwrap_or(1.0);
        let rho = params.rim_per_output_radian();
        let eta_g = params.gearbox.efficiency;
        let eta_r = params.reducer.efficiency;
        let inertia = params.output_side_inertia()
            + eta_g * i_g * i_g * (params.gearbox.input_inertia + params.motor_inertia);
        let damping =
            params.gearbox.output_damping + eta_g * i_g * i_g * params.gearbox.input_damping;
        let own = eta_r * (inertia * point.accel / rho + damping * point.speed / rho) / rho;
        let reference_per_belt = if target > 0.0 {
            params.motor.rated_speed() / target
        } else {
            0.0
        };
        lines.push(ChainLine {
            drive: p.index,
            law,
            per_torque: eta_r * eta_g * i_g / rho,
            own,
            motor_per_belt: i_g / rho,
            reference_per_belt,
            params,
        });
    }
    let belt_force = load.drive_force(point.accel);
    let closing: Vec<usize> = (0..lines.len())
        .filter(|&k| lines[k].law == ShareLaw::Closing)
        .collect();
    if closing.len() <= 1 {
        return vec![solve(
            &lines,
            closing.first().copied(),
            programme_index,
            belt_force,
            point,
        )];
    }
    closing
        .iter()
        .map(|&j| {
            let mut these: Vec<ChainLine> = Vec::with_capacity(lines.len());
            for (k, line) in lines.iter().enumerate() {
                these.push(ChainLine {
                    drive: line.drive,
                    params: line.params.clone(),
                    law: if k != j && line.law == ShareLaw::Closing {
                        ShareLaw::Undetermined
                    } else {
                        line.law
                    },
                    per_torque: line.per_torque,
                    own: line.own,
                    motor_per_belt: line.motor_per_belt,
                    reference_per_belt: line.reference_per_belt,
                });
            }
            solve(&these, Some(j), programme_index, belt_force, point)
        })
        .collect()
}

/// The split in which `closing` (an index into `lines`), if any, closes the
/// balance `sum F_k = belt_force`.
fn solve(
    lines: &[ChainLine],
    closing: Option<usize>,
    programme_index: usize,
    belt_force: f64,
    point: OperatingPoint,
) -> LoadSplit {
    let v = point.speed;
    // The belt's lag behind the command, m/s: pinned by a closing VFD's
    // integral (its motor on its reference), zero behind a TCU or a motor on
    // its curve, the unknown when every speed loop droops.
    let lag: Option<f64> = match closing {
        Some(j) => {
            let line = &lines[j];
            let follows_curve = matches!(line.params.motor, MotorModel::Vfd(_))
                && line.reference_per_belt > 0.0
                && line.motor_per_belt > 0.0;
            Some(if follows_curve {
                v * (1.0 - line.reference_per_belt / line.motor_per_belt)
            } else {
                0.0
            })
        }
        None => None,
    };
    // Every torque but a follower's, affine in the unknown: the closing
    // drive's torque, or the lag.
    let own_torque = |k: usize| -> Affine {
        let line = &lines[k];
        match line.law {
            ShareLaw::Alone | ShareLaw::Closing => Affine {
                per_unknown: 1.0,
                constant: 0.0,
            },
            ShareLaw::Off | ShareLaw::Tripped { .. } => Affine::constant(0.0),
            ShareLaw::BeltShare { share } if line.per_torque > 0.0 => {
                Affine::constant((share * belt_force + line.own) / line.per_torque)
            }
            ShareLaw::BeltShare { .. } => Affine::constant(0.0),
            ShareLaw::Undetermined => Affine::constant(line.torque_for(0.0)),
            ShareLaw::Kloss => match &line.params.motor {
                MotorModel::Kloss(kloss) => Affine::constant(kloss.torque(line.motor_per_belt * v)),
                MotorModel::Vfd(_) => Affine::constant(0.0),
            },
            ShareLaw::Droop { .. } => {
                let c = line.droop_slope();
                if c <= 0.0 {
                    return Affine::constant(0.0);
                }
                let offset = (line.reference_per_belt - line.motor_per_belt) * v / c;
                match lag {
                    Some(lag) => Affine::constant(offset + line.motor_per_belt * lag / c),
                    None => Affine {
                        per_unknown: line.motor_per_belt / c,
                        constant: offset,
                    },
                }
            }
            ShareLaw::Follower { .. } => Affine::constant(0.0),
        }
    };
    let master = lines
        .iter()
        .position(|l| l.drive == programme_index)
        .map_or(Affine::constant(0.0), own_torque);
    let torques: Vec<Affine> = (0..lines.len())
        .map(|k| match lines[k].law {
            ShareLaw::Follower { ratio } => Affine {
                per_unknown: ratio * master.per_unknown,
                constant: ratio * master.constant,
            },
            _ => own_torque(k),
        })
        .collect();
    let forces: Vec<Affine> = lines
        .iter()
        .zip(&torques)
        .map(|(line, t)| Affine {
            per_unknown: line.per_torque * t.per_unknown,
            constant: line.per_torque * t.constant - line.own,
        })
        .collect();
    let per_unknown: f64 = forces.iter().map(|f| f.per_unknown).sum();
    let constant: f64 = forces.iter().map(|f| f.constant).sum();
    // Nothing adjusts (no drive closes and none droops): the belt does not
    // follow the programme, and the laws' forces are what they are.
    let u = if per_unknown != 0.0 {
        (belt_force - constant) / per_unknown
    } else {
        0.0
    };
    let shares = lines
        .iter()
        .zip(torques.iter().zip(&forces))
        .map(|(line, (t, f))| DriveShare {
            drive: line.drive,
            law: line.law,
            motor_torque: t.at(u),
            force: f.at(u),
        })
        .collect();
    LoadSplit {
        point,
        belt_force,
        shares,
    }
}

/// Of `splits`, the one drive `drive` is judged on: the one that gives it
/// the largest pulley force (the only one when the laws decide the split).
pub fn judging_split(splits: &[LoadSplit], drive: usize) -> Option<&LoadSplit> {
    splits.iter().max_by(|a, b| {
        let fa = a.share(drive).map_or(f64::NEG_INFINITY, |d| d.force);
        let fb = b.share(drive).map_or(f64::NEG_INFINITY, |d| d.force);
        fa.total_cmp(&fb)
    })
}

/// The settled running point of a scenario: the programme's final speed,
/// no acceleration, every drive switched on but those that trip (at `t =
/// infinity`, after every `start_delay` and every `trip`: the state the run
/// ends in). `None` when a stop during the
/// start cuts it: the belt never runs settled, and no check judges it there.
pub fn settled_point(s: &Scenario) -> Option<OperatingPoint> {
    let programme = Programme::from_scenario(s).ok()?;
    if programme.interrupted_at.is_some() {
        return None;
    }
    Some(OperatingPoint {
        time: f64::INFINITY,
        accel: 0.0,
        speed: programme.final_speed(),
    })
}

//! One drive's physical parameters in SI, derived from the checked scenario:
//! motor (Kloss curve, eq. 25, or a torque-limited VFD speed loop), clutch
//! (ideal torque-controlled, or dry with the eq. 7 travel curve), AMT gearbox
//! (eq. 6 and 8), reducer and drive pulley, plus the TCU's feed-forward clutch
//! torque of eq. 23.
//!
//! Speeds are angular speeds in rad/s of the shaft named; the AMT output shaft
//! is the reference shaft of the drive ("output side": gearbox output,
//! reducer and drive pulley turn rigidly together, the pulley at `1 / i_r` of
//! the output shaft's speed). A belt displacement at the drive pulley rim is
//! `r_d / i_r` metres per radian of the output shaft.

use conv_sema::scenario::{self, Clutch, Drive, FlywheelShaft, Motor};

/// Everything the simulator needs to know about one drive.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveParams {
    pub name: String,
    pub motor: MotorModel,
    /// Rotor inertia J_m, kg*m^2.
    pub motor_inertia: f64,
    pub clutch: ClutchModel,
    pub gearbox: GearboxParams,
    pub reducer: ReducerParams,
    pub pulley: PulleyParams,
    /// A holdback on the pulley shaft (`Some`, with its rated torque at the
    /// pulley shaft if given, N*m), or none.
    pub holdback: Option<Option<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MotorModel {
    Kloss(Kloss),
    Vfd(Vfd),
}

impl MotorModel {
    /// The speed the motor runs at when it is started unloaded, rad/s. An
    /// induction motor without drag settles at synchronous speed, where the
    /// Kloss torque is zero; a VFD holds its rated speed.
    pub fn no_load_speed(&self) -> f64 {
        match self {
            MotorModel::Kloss(k) => k.synchronous_speed,
            MotorModel::Vfd(v) => v.rated_speed,
        }
    }

    /// The largest torque the motor can deliver, N*m.
    pub fn max_torque(&self) -> f64 {
        match self {
            MotorModel::Kloss(k) => k.breakdown_torque,
            MotorModel::Vfd(v) => v.max_torque,
        }
    }

    /// Rated speed, rad/s: the speed the programme designs the belt speed with.
    pub fn rated_speed(&self) -> f64 {
        match self {
            MotorModel::Kloss(k) => k.rated_speed,
            MotorModel::Vfd(v) => v.rated_speed,
        }
    }
}

/// Induction motor on the Kloss curve (eq. 25).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kloss {
    /// n_1, rad/s.
    pub synchronous_speed: f64,
    /// Rated speed, rad/s.
    pub rated_speed: f64,
    /// T_max, N*m.
    pub breakdown_torque: f64,
    /// s_m.
    pub critical_slip: f64,
}

impl Kloss {
    /// Slip `s = (n_1 - n) / n_1`.
    pub fn slip(&self, speed: f64) -> f64 {
        (self.synchronous_speed - speed) / self.synchronous_speed
    }

    /// Eq. 25, `T_m = 2 T_max / (s / s_m + s_m / s)`, evaluated in the
    /// equivalent form `2 T_max s s_m / (s^2 + s_m^2)`. The two agree for every
    /// `s != 0`; the second has no division by `s`, so it is smooth through
    /// synchronous speed (where the torque is zero and its slope is
    /// `2 T_max / s_m`) and needs no special case. Above synchronous speed
    /// (`s < 0`) it gives the generator branch, antisymmetric in `s`.
    pub fn torque(&self, speed: f64) -> f64 {
        let s = self.slip(speed);
        let sm = self.critical_slip;
        2.0 * self.breakdown_torque * s * sm / (s * s + sm * sm)
    }

    /// The speed at which the motor delivers `torque` on the stable branch of
    /// the curve (|s| <= s_m), rad/s; `torque` beyond +-T_max gives the
    /// breakdown point. Needed for a motor without rotor inertia behind a
    /// slipping clutch, whose speed is then set by the torque it must deliver.
    pub fn speed_for_torque(&self, torque: f64) -> f64 {
        let ratio = (torque / self.breakdown_torque).clamp(-1.0, 1.0);
        // With x = s / s_m, eq. 25 reads ratio = 2 x / (1 + x^2); the root with
        // |x| <= 1 is x = ratio / (1 + sqrt(1 - ratio^2)), which stays accurate
        // for small torques (no cancellation).
        let x = ratio / (1.0 + (1.0 - ratio * ratio).sqrt());
        self.synchronous_speed * (1.0 - x * self.critical_slip)
    }

    /// `dT_m / d(speed)`, N*m*s/rad.
    pub fn torque_slope(&self, speed: f64) -> f64 {
        let s = self.slip(speed);
        let sm = self.critical_slip;
        let denominator = s * s + sm * sm;
        let dt_ds =
            2.0 * self.breakdown_torque * sm * (sm * sm - s * s) / (denominator * denominator);
        -dt_ds / self.synchronous_speed
    }
}

/// A speed-controlled motor: a PI speed loop whose torque is limited to
/// `max_torque` in both directions, with back-calculation anti-windup.
///
/// With the speed error `e = w_ref - w_m` and the integral state `z` (N*m):
///
/// ```text
/// T_u = K_p e + z                     unlimited torque
/// T_m = clamp(T_u, -T_lim, T_lim)     the torque the motor gives
/// z'  = (K_p / T_i) e + (T_m - T_u) / T_i
/// ```
///
/// Inside the limits `z` integrates the error, so a steady load is carried
/// with no speed error (a proportional loop alone droops by load / K_p).
/// At the limit the second term pulls `z` back toward the limit (tracking
/// time `T_i`), so the integral does not wind up during a saturated
/// acceleration and the loop leaves the limit without a long overshoot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vfd {
    /// Motor speed that corresponds to the belt's target speed, rad/s.
    pub rated_speed: f64,
    /// T_lim, N*m.
    pub max_torque: f64,
    /// K_p, N*m per rad/s.
    pub speed_gain: f64,
    /// T_i, s: the integral gain is `K_p / T_i`.
    pub integral_time: f64,
    /// d, the speed droop: the reference is lowered by
    /// `d w_rated T_m / T_lim` (docs/model.md, "Load sharing"); 0 for none.
    pub droop: f64,
}

impl Vfd {
    /// The speed at which the speed loop delivers `torque` for `reference`
    /// with integral state `integral`, rad/s (the torque limit clamps
    /// `torque` first): the inverse of `T = K_p (w_ref - w) + z`.
    pub fn speed_for_torque(&self, reference: f64, torque: f64, integral: f64) -> f64 {
        let torque = torque.clamp(-self.max_torque, self.max_torque);
        if self.speed_gain > 0.0 {
            reference - (torque - integral) / self.speed_gain
        } else {
            reference
        }
    }

    /// `K_p / T_i`, N*m per rad.
    pub fn integral_gain(&self) -> f64 {
        self.speed_gain / self.integral_time
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ClutchModel {
    /// No clutch: the motor is coupled to the gearbox input for good.
    None,
    /// Delivers the torque the TCU asks for, up to `capacity` N*m, while it
    /// slips (the paper's section 4.1 model).
    TorqueControlled { capacity: f64 },
    /// Torque from actuator travel (eq. 7) with a first-order actuator.
    Dry(DryClutch),
}

impl ClutchModel {
    /// The most torque the clutch can transmit, N*m (infinite without one).
    pub fn capacity(&self) -> f64 {
        match self {
            ClutchModel::None => f64::INFINITY,
            ClutchModel::TorqueControlled { capacity } => *capacity,
            ClutchModel::Dry(d) => d.torque_at(d.max_travel),
        }
    }
}

/// Eq. 7: `T = mu [K1 d + K2 d^2 + K3 d^3]`, `d = x - x0`, zero before the
/// touch point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DryClutch {
    pub facing_friction: f64,
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    /// x0, m.
    pub touch_point: f64,
    /// m.
    pub max_travel: f64,
    /// s.
    pub actuator_time: f64,
}

impl DryClutch {
    /// Transmissible torque at travel `x`, N*m.
    pub fn torque_at(&self, x: f64) -> f64 {
        let d = x - self.touch_point;
        if d <= 0.0 {
            0.0
        } else {
            self.facing_friction * d * (self.k1 + d * (self.k2 + d * self.k3))
        }
    }

    /// `dT / dx`, N*m per m.
    pub fn torque_slope(&self, x: f64) -> f64 {
        let d = x - self.touch_point;
        if d <= 0.0 {
            0.0
        } else {
            self.facing_friction * (self.k1 + d * (2.0 * self.k2 + 3.0 * d * self.k3))
        }
    }

    /// The travel that transmits `torque` (the inverse of eq. 7), clamped to
    /// `[0, max_travel]`; no torque asks for the clutch fully open (travel 0,
    /// before the touch point). The curve is increasing on the valid travel
    /// range (the checker requires non-negative K1..K3 with K1 > 0), so
    /// bisection followed by Newton steps finds the unique root.
    pub fn travel_for(&self, torque: f64) -> f64 {
        if torque <= 0.0 {
            return 0.0;
        }
        if torque >= self.torque_at(self.max_travel) {
            return self.max_travel;
        }
        let mut low = self.touch_point;
        let mut high = self.max_travel;
        // Bisection brackets the root safely, then Newton polishes it.
        for _ in 0..40 {
            let mid = 0.5 * (low + high);
            if self.torque_at(mid) < torque {
                low = mid;
            } else {
                high = mid;
            }
        }
        let mut x = 0.5 * (low + high);
        for _ in 0..3 {
            let slope = self.torque_slope(x);
            if slope <= 0.0 {
                break;
            }
            x = (x - (self.torque_at(x) - torque) / slope).clamp(low.min(high), high.max(low));
        }
        x
    }
}

/// The AMT (eq. 6): `gears` are the ratios i_g = w_i / w_o. A drive without a
/// gearbox gets one ratio of 1, no inertia, no damping and efficiency 1.
#[derive(Clone, Debug, PartialEq)]
pub struct GearboxParams {
    pub present: bool,
    pub ratios: Vec<f64>,
    /// J_i, kg*m^2.
    pub input_inertia: f64,
    /// J_t, kg*m^2.
    pub output_inertia: f64,
    /// C_i, N*m*s/rad.
    pub input_damping: f64,
    /// C_o, N*m*s/rad.
    pub output_damping: f64,
    /// eta_g.
    pub efficiency: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReducerParams {
    /// i_r.
    pub ratio: f64,
    /// J_r at the reducer's output (pulley) shaft, kg*m^2.
    pub inertia: f64,
    /// eta_r.
    pub efficiency: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulleyParams {
    /// r_d, m.
    pub radius: f64,
    /// alpha, rad.
    pub wrap: f64,
    /// mu between belt and lagging.
    pub friction: f64,
    /// About the pulley shaft, kg*m^2.
    pub inertia: f64,
    /// v_c, the belt's creep speed on the lagging, m/s (the regularised
    /// Coulomb law of the simulator's drive-pulley slip).
    pub creep_speed: f64,
}

impl PulleyParams {
    /// `e^(mu alpha)`: the largest tight-to-loose ratio without slip (eq. 13).
    pub fn euler_factor(&self) -> f64 {
        (self.friction * self.wrap).exp()
    }

    /// The most force the pulley transmits before it slips, with
    /// `slack_side` the tension of the less tight side (eq. 14), N:
    /// [`euler_eytelwein_capacity`].
    pub fn slip_capacity(&self, slack_side: f64) -> f64 {
        euler_eytelwein_capacity(self.friction, self.wrap, slack_side)
    }

    /// Slip margin `F_2 (e^(mu alpha) - 1) / (F_1 - F_2)` (eq. 14 over the
    /// transmitted force), with the roles of the sides swapped when the
    /// pulley brakes the belt. It is infinite when no force is transmitted;
    /// below 1 the pulley would slip.
    pub fn slip_margin(&self, tight: f64, loose: f64) -> f64 {
        let transmitted = (tight - loose).abs();
        if transmitted == 0.0 {
            f64::INFINITY
        } else {
            self.slip_capacity(tight.min(loose)) / transmitted
        }
    }

    /// Capacity minus transmitted force, N: positive while the pulley holds,
    /// zero at the slip limit (the simulator's root function for slip).
    pub fn slip_reserve(&self, tight: f64, loose: f64) -> f64 {
        self.slip_capacity(tight.min(loose)) - (tight - loose).abs()
    }
}

/// Eq. 14, Euler-Eytelwein: the most force a pulley with friction
/// coefficient `friction` and wrap angle `wrap` (rad) transmits to the belt
/// before it slips, `F_2 (e^(mu alpha) - 1)`, with `F_2 = slack_side` the
/// tension of the less tight side, N. The one place the formula is written:
/// the design check's slip budget, the simulator's slip root and the
/// recorded slip margin all call it.
pub fn euler_eytelwein_capacity(friction: f64, wrap: f64, slack_side: f64) -> f64 {
    // A slack side without tension grips nothing.
    slack_side.max(0.0) * ((friction * wrap).exp() - 1.0)
}

/// Why a scenario's drive cannot be turned into parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DriveError {
    pub drive: String,
    pub message: String,
}

impl std::fmt::Display for DriveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "drive `{}`: {}", self.drive, self.message)
    }
}

impl std::error::Error for DriveError {}

impl DriveParams {
    pub fn from_scenario(drive: &Drive) -> Result<DriveParams, DriveError> {
        let fail = |message: String| DriveError {
            drive: drive.name.clone(),
            message,
        };
        let (motor, motor_inertia) = match &drive.motor {
            Motor::Induction(m) => (
                MotorModel::Kloss(Kloss {
                    synchronous_speed: m.synchronous_speed.si,
                    rated_speed: m.rated_speed.si,
                    breakdown_torque: m.breakdown_torque.si,
                    critical_slip: m.critical_slip.si,
                }),
                drive.motor_shaft_inertia(),
            ),
            Motor::Vfd(m) => (
                MotorModel::Vfd(Vfd {
                    rated_speed: m.rated_speed.si,
                    max_torque: m.max_torque.si,
                    speed_gain: m.speed_gain.si,
                    integral_time: m.integral_time.si,
                    droop: m.droop.si,
                }),
                drive.motor_shaft_inertia(),
            ),
        };
        if let MotorModel::Kloss(k) = &motor {
            if k.synchronous_speed <= 0.0 || k.critical_slip <= 0.0 {
                return Err(fail(
                    "the Kloss curve needs a positive synchronous speed and critical slip".into(),
                ));
            }
        }
        if let MotorModel::Vfd(v) = &motor {
            if v.speed_gain <= 0.0 || v.integral_time <= 0.0 {
                return Err(fail(
                    "the VFD speed loop needs a positive gain and integral time".into(),
                ));
            }
        }
        let clutch = match &drive.clutch {
            None => ClutchModel::None,
            Some(Clutch::TorqueControlled { capacity, .. }) => ClutchModel::TorqueControlled {
                capacity: capacity.si,
            },
            Some(Clutch::Dry(d)) => ClutchModel::Dry(DryClutch {
                facing_friction: d.facing_friction.si,
                k1: d.k1.si,
                k2: d.k2.si,
                k3: d.k3.si,
                touch_point: d.touch_point.si,
                max_travel: d.max_travel.si,
                actuator_time: d.actuator_time.si,
            }),
        };
        if let ClutchModel::Dry(d) = &clutch {
            if d.actuator_time <= 0.0 || d.max_travel <= d.touch_point {
                return Err(fail(
                    "a dry clutch needs a positive actuator time and a full travel beyond its touch point"
                        .into(),
                ));
            }
        }
        if motor_inertia < 0.0 {
            return Err(fail("the rotor inertia must not be negative".into()));
        }
        let mut gearbox = match &drive.gearbox {
            Some(g) => gearbox_params(g),
            None => GearboxParams {
                present: false,
                ratios: vec![1.0],
                input_inertia: 0.0,
                output_inertia: 0.0,
                input_damping: 0.0,
                output_damping: 0.0,
                efficiency: 1.0,
            },
        };
        // A flywheel on the reducer's input shaft turns with the gearbox's
        // output (J_t); without a gearbox that shaft is the output side's.
        gearbox.output_inertia += drive.flywheel_inertia(FlywheelShaft::ReducerInput);
        if gearbox.ratios.is_empty() || gearbox.ratios.iter().any(|&r| r <= 0.0) {
            return Err(fail("the gearbox needs at least one positive ratio".into()));
        }
        let reducer = ReducerParams {
            ratio: drive.reducer.ratio.si,
            inertia: drive.reducer.inertia.si,
            efficiency: drive.reducer.efficiency.si,
        };
        let pulley = PulleyParams {
            radius: drive.pulley.radius.si,
            wrap: drive.pulley.wrap.si,
            friction: drive.pulley.friction.si,
            inertia: drive.pulley.inertia.si,
            creep_speed: drive.pulley.creep_speed.si,
        };
        if reducer.ratio <= 0.0 || pulley.radius <= 0.0 {
            return Err(fail(
                "the reducer ratio and the pulley radius must be positive".into(),
            ));
        }
        // The slipping pulley's friction law divides by the creep speed
        // (the schema's range says so too, for scenarios built without it).
        if pulley.creep_speed.is_nan() || pulley.creep_speed <= 0.0 {
            return Err(fail("the pulley's creep speed must be positive".into()));
        }
        if gearbox.efficiency <= 0.0 || reducer.efficiency <= 0.0 {
            return Err(fail("efficiencies must be positive".into()));
        }
        Ok(DriveParams {
            name: drive.name.clone(),
            motor,
            motor_inertia,
            clutch,
            gearbox,
            reducer,
            pulley,
            holdback: drive
                .holdback
                .as_ref()
                .map(|h| h.capacity.as_ref().map(|c| c.si)),
        })
    }

    /// Metres of belt at the pulley rim per radian of the AMT output shaft,
    /// `r_d / i_r`.
    pub fn rim_per_output_radian(&self) -> f64 {
        self.pulley.radius / self.reducer.ratio
    }

    /// The output side's own inertia at the AMT output shaft (gearbox output,
    /// reducer, pulley; the belt excluded because the simulator models it as
    /// elastic masses): `J_t + (J_r + J_p) / i_r^2`, kg*m^2.
    pub fn output_side_inertia(&self) -> f64 {
        let ir = self.reducer.ratio;
        self.gearbox.output_inertia + (self.reducer.inertia + self.pulley.inertia) / (ir * ir)
    }

    /// The designed belt speed in gear `gear` (0-based) at the motor's rated
    /// speed: `n_rated / (i_g i_r) * r_d`, m/s (Li & Li 2022, section 4.1).
    pub fn designed_belt_speed(&self, gear: usize) -> f64 {
        self.motor.rated_speed() / (self.gearbox.ratios[gear] * self.reducer.ratio)
            * self.pulley.radius
    }

    /// The TCU's model of the plant for eq. 23, with the whole conveyor's
    /// moving mass `belt_mass` (kg) lumped rigidly at the pulley rim.
    pub fn feed_forward(&self, belt_mass: f64) -> FeedForward {
        let ir = self.reducer.ratio;
        let r = self.pulley.radius;
        FeedForward {
            input_inertia: self.gearbox.input_inertia,
            input_damping: self.gearbox.input_damping,
            output_damping: self.gearbox.output_damping,
            efficiency: self.gearbox.efficiency,
            output_inertia: self.gearbox.output_inertia
                + (self.reducer.inertia + self.pulley.inertia + belt_mass * r * r) / (ir * ir),
            resistance_arm: r / (ir * self.reducer.efficiency),
        }
    }
}

fn gearbox_params(g: &scenario::Gearbox) -> GearboxParams {
    GearboxParams {
        present: true,
        ratios: g.gears.iter().map(|v| v.si).collect(),
        input_inertia: g.input_inertia.si,
        output_inertia: g.output_inertia.si,
        input_damping: g.input_damping.si,
        output_damping: g.output_damping.si,
        efficiency: g.efficiency.si,
    }
}

/// Eq. 23, the TCU's feed-forward clutch torque:
/// `T_i = [(J_i i_g^2 eta_g + J_o) w_o_dot + (C_i i_g^2 eta_g + C_o) w_o + T_f] / (i_g eta_g)`
/// with `J_o = J_t + (J_r + J_p + m_b r_d^2) / i_r^2` (the paper's eq. 22 with
/// the pulley's own inertia added; the paper lumps it into m_b) and
/// `T_f = F_f r_d / (i_r eta_r)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeedForward {
    /// J_i, kg*m^2.
    pub input_inertia: f64,
    /// C_i, N*m*s/rad.
    pub input_damping: f64,
    /// C_o, N*m*s/rad.
    pub output_damping: f64,
    /// eta_g.
    pub efficiency: f64,
    /// J_o including the rigid belt, kg*m^2.
    pub output_inertia: f64,
    /// `r_d / (i_r eta_r)`: turns a belt force into a torque at the AMT output, m.
    pub resistance_arm: f64,
}

impl FeedForward {
    /// Clutch torque per unit output-shaft acceleration in gear `ratio`:
    /// `(J_i i_g^2 eta_g + J_o) / (i_g eta_g)`, kg*m^2.
    pub fn inertia_term(&self, ratio: f64) -> f64 {
        (self.input_inertia * ratio * ratio * self.efficiency + self.output_inertia)
            / (ratio * self.efficiency)
    }

    /// Clutch torque per unit output-shaft speed: `(C_i i_g^2 eta_g + C_o) / (i_g eta_g)`,
    /// the sum of the input and output shafts' shares.
    pub fn damping_term(&self, ratio: f64) -> f64 {
        self.input_damping_term(ratio) + self.output_damping_term(ratio)
    }

    /// The input shaft's share of [`damping_term`](Self::damping_term):
    /// `C_i i_g^2 eta_g / (i_g eta_g) = C_i i_g`.
    pub fn input_damping_term(&self, ratio: f64) -> f64 {
        self.input_damping * ratio * ratio * self.efficiency / (ratio * self.efficiency)
    }

    /// The output shaft's share of [`damping_term`](Self::damping_term):
    /// `C_o / (i_g eta_g)`.
    pub fn output_damping_term(&self, ratio: f64) -> f64 {
        self.output_damping / (ratio * self.efficiency)
    }

    /// Clutch torque per newton of belt resistance: `r_d / (i_r eta_r) / (i_g eta_g)`, m.
    pub fn resistance_term(&self, ratio: f64) -> f64 {
        self.resistance_arm / (ratio * self.efficiency)
    }

    /// Eq. 23 for output-shaft acceleration `w_o_dot` (rad/s^2), speed `w_o`
    /// (rad/s) and belt resistance `resistance` (N), N*m. Generic so that the
    /// simulator evaluates the same law on its dual numbers (value and time
    /// derivative); the design checks call it with plain numbers.
    pub fn clutch_torque<T>(&self, ratio: f64, w_o_dot: T, w_o: T, resistance: T) -> T
    where
        T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
    {
        w_o_dot * self.inertia_term(ratio)
            + w_o * self.damping_term(ratio)
            + resistance * self.resistance_term(ratio)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_motor() -> Kloss {
        let rpm = std::f64::consts::PI / 30.0;
        Kloss {
            synchronous_speed: 1500.0 * rpm,
            rated_speed: 1485.0 * rpm,
            breakdown_torque: 4456.67,
            critical_slip: 0.0416,
        }
    }

    #[test]
    fn kloss_matches_eq_25_and_is_smooth_at_synchronous_speed() {
        let m = paper_motor();
        for s in [0.001, 0.0416, 0.2, 1.0] {
            let w = m.synchronous_speed * (1.0 - s);
            let eq25 = 2.0 * m.breakdown_torque / (s / m.critical_slip + m.critical_slip / s);
            assert!((m.torque(w) - eq25).abs() < 1e-9 * eq25);
        }
        // The breakdown torque is reached at the critical slip.
        let wm = m.synchronous_speed * (1.0 - m.critical_slip);
        assert!((m.torque(wm) - m.breakdown_torque).abs() < 1e-9);
        assert_eq!(m.torque(m.synchronous_speed), 0.0);
        // The inverse returns the stable-branch speed.
        for torque in [0.0, 10.0, 1500.0, 4000.0, -1500.0] {
            let w = m.speed_for_torque(torque);
            assert!(
                (m.torque(w) - torque).abs() < 1e-9 * m.breakdown_torque,
                "{torque}"
            );
            assert!(m.slip(w).abs() <= m.critical_slip);
        }
        // The slope at synchronous speed is -2 T_max / (s_m n_1).
        let expected = -2.0 * m.breakdown_torque / (m.critical_slip * m.synchronous_speed);
        assert!((m.torque_slope(m.synchronous_speed) - expected).abs() < 1e-9 * expected.abs());
        // The analytic slope agrees with a central difference.
        let w = 0.98 * m.synchronous_speed;
        let h = 1e-4;
        let fd = (m.torque(w + h) - m.torque(w - h)) / (2.0 * h);
        assert!((m.torque_slope(w) - fd).abs() < 1e-5 * fd.abs());
    }

    #[test]
    fn dry_clutch_inverse_round_trips() {
        let c = DryClutch {
            facing_friction: 0.3,
            k1: 6.0e5,
            k2: 2.0e7,
            k3: 1.0e8,
            touch_point: 0.002,
            max_travel: 0.012,
            actuator_time: 0.05,
        };
        assert_eq!(c.torque_at(0.001), 0.0);
        for torque in [1.0, 100.0, 1000.0] {
            let x = c.travel_for(torque);
            assert!((c.torque_at(x) - torque).abs() < 1e-9 * torque, "{torque}");
        }
        assert_eq!(c.travel_for(0.0), 0.0);
        assert_eq!(c.travel_for(1e12), c.max_travel);
    }

    #[test]
    fn feed_forward_is_eq_23() {
        let ff = FeedForward {
            input_inertia: 0.135,
            input_damping: 0.03,
            output_damping: 0.03,
            efficiency: 1.0,
            output_inertia: 10.0 + (31.5 + 249_571.0 * 0.25) / 100.0,
            resistance_arm: 0.5 / 10.0,
        };
        let g = 14.28;
        let (a, w, f) = (3.6, 20.0, 50_819.0);
        let expected =
            ((0.135 * g * g + ff.output_inertia) * a + (0.03 * g * g + 0.03) * w + f * 0.5 / 10.0)
                / g;
        assert!((ff.clutch_torque(g, a, w, f) - expected).abs() < 1e-9 * expected);
    }

    #[test]
    fn slip_margin_is_one_at_the_euler_limit() {
        let p = PulleyParams {
            radius: 0.5,
            wrap: std::f64::consts::PI,
            friction: 0.35,
            inertia: 0.0,
            creep_speed: 1e-3,
        };
        let loose = 30_000.0;
        let tight = loose * p.euler_factor();
        assert!((p.slip_margin(tight, loose) - 1.0).abs() < 1e-12);
        assert!(p.slip_margin(loose, loose).is_infinite());
    }
}

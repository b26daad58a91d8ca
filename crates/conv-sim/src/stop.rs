//! The stop after the start (`stop coast { at = ... }`, docs/model.md,
//! "Stops"): when a stopping belt is at rest, what the stop did to the belt
//! (stopping time and distance, each strand's peak and least tension, the
//! take-up's travel, a run back) as summary.json's `stop`, and the verdicts
//! every run with a stop carries.
//!
//! The power goes off at the stop's time (`Chain::motor_torque`); the belt
//! then runs down against its resistance. "At rest" is the belt's mean speed
//! (`Model::mean_belt_speed`) falling to the rest speed `v_s`
//! (`Model::rest_speed`), a root of the solver (`Model::rest_root`), and
//! only if the resistance can hold the belt there against its weight
//! ([`stays_at_rest`]); the run then ends. A belt that is not at rest by
//! `simulate.until` fails its verdict, as does one that runs back.

use serde::Serialize;

use crate::model::Model;
use crate::summary::Peak;
use crate::verdict::Verdict;

/// Whether a belt at the rest speed stays at rest: the net weight along the
/// loop `|sum G_i|` (an incline's load pulling it back, a decline's
/// forward) is no more than the resistance can hold, the running
/// resistance `F_f` times the breakaway factor `b` (1 without a
/// breakaway): Coulomb friction at rest holds any force up to its
/// breakaway value. The regularised law the solver integrates has no
/// static friction (`F_r tanh(v / v_s)` is zero at rest), so this is
/// decided here, where the run would otherwise let a level belt creep on
/// below `v_s` for ever and an incline's belt run back at once.
///
/// In a ramp stop the power stays on, and the drives' speed loops, whose
/// reference is zero once the ramp is over, hold the belt too, each up to
/// its torque limit ([`speed_loop_holding_force`]).
pub fn stays_at_rest(model: &Model) -> bool {
    let breakaway = model.resistance_law.breakaway.map_or(1.0, |(b, _)| b);
    model.total_gravity.abs()
        <= model.total_resistance * breakaway + speed_loop_holding_force(model)
}

/// The largest force at the belt the drives can hold it at rest with in a
/// ramp stop, N (0 in any other phase): each drive's torque limit through
/// its gear and reducer to its pulley's rim, `g T_lim / rho` (`rho = r_d /
/// i_r`). At rest every efficiency factor is 1 (`Chain::directed_efficiency`
/// is 1 at zero speed), so no efficiency enters. A follower gives its ratio
/// times the programme drive's limit, within its own (its torque is its
/// ratio times the master's command, clamped: `Chain::motor_torque`).
pub fn speed_loop_holding_force(model: &Model) -> f64 {
    if model.mode.phase != conv_model::programme::PhaseKind::RampDown {
        return 0.0;
    }
    let master_limit = model.drive_params(0).motor.max_torque();
    (0..model.drive_count())
        .map(|k| {
            let chain = model.chain(k, None);
            let own = chain.drive.motor.max_torque();
            let limit = match chain.follows {
                Some((ratio, _)) => (ratio.abs() * master_limit).min(own),
                None => own,
            };
            model.mode_of(k).ratio * limit / model.drive_rho(k)
        })
        .sum()
}

/// summary.json's `stop`: what happened from the stop's time to the end of
/// the run.
#[derive(Clone, Debug, Serialize)]
pub struct StopSummary {
    /// `coast`.
    pub kind: &'static str,
    /// When the stop began, s: its written `at`, or for a stop on a
    /// condition the time the run found the condition to hold.
    pub at: f64,
    /// The condition of a stop on a condition, as written
    /// (`front.speed >= 4 m/s`); `None` (and absent from summary.json)
    /// for a stop at a time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    /// The belt's mean speed when it began, m/s.
    pub speed_at_stop: f64,
    /// The rest speed `v_s` below which the belt counts as at rest, m/s.
    pub rest_speed: f64,
    /// When the belt came to rest, s; `None` if it had not by the end of the
    /// run (`simulate.until`).
    pub rest_time: Option<f64>,
    /// From the stop to rest, s; `None` without rest.
    pub stopping_time: Option<f64>,
    /// How far the belt (its mean position) travelled from the stop to rest,
    /// or to the end of the run without rest, m.
    pub stopping_distance: f64,
    /// The largest distance the belt on a drive pulley ran back after the
    /// stop, below the furthest position it had reached there, m; 0 when it
    /// never ran back. On the pulleys, not the belt's mean: once a holdback
    /// has caught the pulley, a long belt still springs back elastically by
    /// centimetres as its stretch relaxes, which is no run back.
    pub reverse_distance: f64,
    /// The least speed of the belt on any drive pulley after the stop, m/s
    /// (negative when it ran back).
    pub least_speed: Peak,
    /// Per belt segment, the peak and least tension of its elements during
    /// the stop, N.
    pub strands: Vec<StrandStop>,
    /// The take-up carriage's least and largest position during the stop,
    /// m from its position at rest (a gravity or winch take-up only).
    pub take_up: Option<TakeUpStop>,
    /// Every drive's holdback during the stop.
    pub holdbacks: Vec<HoldbackStop>,
    /// A `stop brake`'s brake heat from the stop to the end of the run, J:
    /// its heat rate `T_b,o w_o` integrated over the outputs by the
    /// trapezoid rule (the energy balance's `drive_losses` carries it
    /// exactly, as a quadrature); `None` for a coast.
    pub brake_heat: Option<f64>,
    /// The brake's largest heat rate, W (0 for a coast).
    pub peak_brake_power: Peak,
    /// The torque a stuck brake holds at its shaft at the end of the run,
    /// N*m (positive against forward rotation); `None` when the brake is not
    /// stuck then (it slides, or the stop is a coast).
    pub brake_held_torque: Option<f64>,
    /// A `stop ramp`'s curve and how closely the belt followed it; `None`
    /// for a coast or a brake.
    pub ramp: Option<RampStop>,
}

/// A ramp stop: the curve the speed reference falls along, and the belt's
/// largest deviation from it.
#[derive(Clone, Debug, Serialize)]
pub struct RampStop {
    /// The curve's name (`sine`, ...).
    pub curve: &'static str,
    /// T, the ramp's duration, s.
    pub time: f64,
    /// The ramp's speed at its start as a belt speed, m/s: the commanded
    /// belt speed at the stop (the designed run speed after the start),
    /// which the speed reference at the stop corresponds to.
    pub speed_at_start: f64,
    /// The largest `|v_belt - v_ramp(t)|` over the stop's outputs, m/s, of
    /// the belt on the programme drive's pulley (the speed its loop
    /// controls; the belt's mean also carries the elastic belt's waves and
    /// the take-up's slow swing), `v_ramp` 0 once the ramp is over, and
    /// when.
    pub largest_error: Peak,
}

/// One holdback during the stop.
#[derive(Clone, Debug, Serialize)]
pub struct HoldbackStop {
    /// The drive whose pulley shaft it is on.
    pub drive: String,
    /// Its rated torque, N*m, if given.
    pub capacity: Option<f64>,
    /// The largest torque it held at the pulley shaft, N*m (0 if it never
    /// locked).
    pub peak_torque: Peak,
    /// The torque it holds at the end of the run, N*m (0 when free).
    pub final_torque: f64,
    /// Whether it is locked at the end of the run.
    pub locked_at_end: bool,
}

/// One segment's tensions during the stop.
#[derive(Clone, Debug, Serialize)]
pub struct StrandStop {
    pub segment: String,
    pub max_tension: Peak,
    pub min_tension: Peak,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct TakeUpStop {
    pub min_position: Peak,
    pub max_position: Peak,
}

/// Builds the [`StopSummary`] from the outputs of the stop phase. It reads
/// the model's last observation (`Model::tensions`), so it is called right
/// after the recorder's `record` at every output.
pub struct StopRecorder {
    /// The segment of each element (`summary::element_segment`), or `None`
    /// for the few elements that belong to none.
    element_segment: Vec<Option<usize>>,
    segment_names: Vec<String>,
    summary: Option<StopSummary>,
    start_position: f64,
    /// Per drive, the furthest the belt on its pulley has travelled.
    furthest: Vec<f64>,
    /// The last output's time and brake heat rate, for the trapezoid rule.
    last_brake: Option<(f64, f64)>,
}

impl StopRecorder {
    pub fn new(s: &conv_sema::scenario::Scenario, model: &Model) -> StopRecorder {
        let n = model.ring.len();
        StopRecorder {
            element_segment: (0..n)
                .map(|j| crate::summary::element_segment(&model.ring, j))
                .collect(),
            segment_names: s
                .belt
                .elements
                .iter()
                .map(|e| e.name().to_string())
                .collect(),
            summary: None,
            start_position: 0.0,
            furthest: Vec::new(),
            last_brake: None,
        }
    }

    /// The stop begins at `t` (state `y`): the belt's speed and position
    /// then, from which the stopping distance counts. The tensions wait for
    /// the first output (the model's last observation may be older).
    pub fn begin(&mut self, t: f64, y: &[f64], model: &Model) {
        if self.summary.is_some() {
            // A later phase of the same stop (the brake after its delay):
            // the heat so far at the rate of the phase that ended, and the
            // rate from here on.
            self.add_brake_heat(t, None);
            self.last_brake = Some((t, brake_power(model, t, y)));
            return;
        }
        self.last_brake = Some((t, brake_power(model, t, y)));
        let position = mean_belt_position(model, y);
        self.start(t, y, model);
        self.start_position = position;
        self.furthest = (0..model.drive_count())
            .map(|k| belt_on_pulley(model, k, y).0)
            .collect();
    }

    fn start(&mut self, t: f64, y: &[f64], model: &Model) -> Option<&mut StopSummary> {
        let stop = model.programme.stop?;
        let speed = least_pulley_speed(model, y);
        let carriage = model.layout.carriage.map(|(cy, _)| y[cy]);
        Some(self.summary.get_or_insert_with(|| {
            let peak = |value| Peak { value, time: t };
            StopSummary {
                kind: stop.kind.name(),
                at: stop.at,
                condition: None,
                speed_at_stop: model.mean_belt_speed(y),
                rest_speed: model.rest_speed(),
                rest_time: None,
                stopping_time: None,
                stopping_distance: 0.0,
                reverse_distance: 0.0,
                least_speed: peak(speed),
                strands: Vec::new(),
                take_up: carriage.map(|c| TakeUpStop {
                    min_position: peak(c),
                    max_position: peak(c),
                }),
                holdbacks: (0..model.drive_count())
                    .filter_map(|k| {
                        let capacity = model.drive_params(k).holdback?;
                        Some(HoldbackStop {
                            drive: model.drive_params(k).name.clone(),
                            capacity,
                            peak_torque: peak(0.0),
                            final_torque: 0.0,
                            locked_at_end: false,
                        })
                    })
                    .collect(),
                brake_heat: stop.brake.map(|_| 0.0),
                peak_brake_power: peak(0.0),
                brake_held_torque: None,
                ramp: stop.ramp.map(|r| RampStop {
                    curve: r.curve.name(),
                    time: r.time,
                    speed_at_start: model.programme.speed(r.start),
                    largest_error: peak(0.0),
                }),
            }
        }))
    }

    /// Adds the brake heat from the last output to `t`, the rate at `t`
    /// being `power` (`None`: the last rate, for a phase that ends at `t`).
    fn add_brake_heat(&mut self, t: f64, power: Option<f64>) {
        let (Some(summary), Some((last_t, last_p))) = (self.summary.as_mut(), self.last_brake)
        else {
            return;
        };
        let p = power.unwrap_or(last_p);
        if let Some(heat) = &mut summary.brake_heat {
            *heat += 0.5 * (last_p + p) * (t - last_t);
        }
        if p > summary.peak_brake_power.value {
            summary.peak_brake_power = Peak { value: p, time: t };
        }
    }

    /// One output at `t` (state `y`); only the outputs of a stop phase count.
    pub fn record(&mut self, t: f64, y: &[f64], model: &Model) {
        if !model.mode.phase.is_stop() {
            return;
        }
        if self.summary.is_none() {
            self.begin(t, y, model);
        }
        let power = brake_power(model, t, y);
        self.add_brake_heat(t, Some(power));
        self.last_brake = Some((t, power));
        let speed = least_pulley_speed(model, y);
        let position = mean_belt_position(model, y);
        let tensions = model.tensions();
        let carriage = model.layout.carriage.map(|(cy, _)| y[cy]);
        let Some(summary) = self.summary.as_mut() else {
            return;
        };
        for (j, &tension) in tensions.iter().enumerate() {
            let Some(segment) = self.element_segment.get(j).copied().flatten() else {
                continue;
            };
            let name = &self.segment_names[segment];
            let strand = match summary.strands.iter_mut().position(|s| &s.segment == name) {
                Some(i) => &mut summary.strands[i],
                None => {
                    summary.strands.push(StrandStop {
                        segment: name.clone(),
                        max_tension: Peak {
                            value: tension,
                            time: t,
                        },
                        min_tension: Peak {
                            value: tension,
                            time: t,
                        },
                    });
                    summary.strands.last_mut().expect("just pushed")
                }
            };
            if tension > strand.max_tension.value {
                strand.max_tension = Peak {
                    value: tension,
                    time: t,
                };
            }
            if tension < strand.min_tension.value {
                strand.min_tension = Peak {
                    value: tension,
                    time: t,
                };
            }
        }
        if speed < summary.least_speed.value {
            summary.least_speed = Peak {
                value: speed,
                time: t,
            };
        }
        if let (Some(take_up), Some(c)) = (&mut summary.take_up, carriage) {
            if c < take_up.min_position.value {
                take_up.min_position = Peak { value: c, time: t };
            }
            if c > take_up.max_position.value {
                take_up.max_position = Peak { value: c, time: t };
            }
        }
        let with_holdback =
            (0..model.drive_count()).filter(|&k| model.drive_params(k).holdback.is_some());
        for (holdback, k) in summary.holdbacks.iter_mut().zip(with_holdback) {
            let torque = model.drive_now_of(k, t, y).holdback_torque.v;
            if torque > holdback.peak_torque.value {
                holdback.peak_torque = Peak {
                    value: torque,
                    time: t,
                };
            }
            holdback.final_torque = torque;
            holdback.locked_at_end = model.mode_of(k).holdback_locked;
        }
        for (k, furthest) in self.furthest.iter_mut().enumerate() {
            let at = belt_on_pulley(model, k, y).0;
            *furthest = furthest.max(at);
            summary.reverse_distance = summary.reverse_distance.max(*furthest - at);
        }
        summary.stopping_distance = position - self.start_position;
        if let Some(ramp) = &mut summary.ramp {
            let error = (belt_on_pulley(model, 0, y).1 - ramp_speed(model, t)).abs();
            if error > ramp.largest_error.value {
                ramp.largest_error = Peak {
                    value: error,
                    time: t,
                };
            }
        }
        summary.brake_held_torque = model
            .mode
            .brake_locked
            .then(|| model.drive_now_of(0, t, y).brake_held_torque.v);
    }

    /// The summary at the end of the run; `rest` is when the belt came to
    /// rest, if it did. `None` for a run without a stop, or one that ended
    /// before it.
    pub fn finish(mut self, rest: Option<f64>) -> Option<StopSummary> {
        if let (Some(summary), Some(t)) = (&mut self.summary, rest) {
            summary.rest_time = Some(t);
            summary.stopping_time = Some(t - summary.at);
        }
        self.summary
    }
}

/// The ramp's speed at `t` as a belt speed, m/s: the programme's command
/// (`Programme::speed`, the ramp from the stop on).
pub fn ramp_speed(model: &Model, t: f64) -> f64 {
    model.programme.speed(t)
}

/// The belt on drive `k`'s pulley: its travel (the rim's less the slip
/// distance), m, and its speed (the rim's less the slip speed), m/s.
fn belt_on_pulley(model: &Model, k: usize, y: &[f64]) -> (f64, f64) {
    let b = model.layout.drives[k];
    let rho = model.drive_rho(k);
    (
        rho * y[b.output_angle] - y[b.pulley_slip_distance],
        rho * y[b.output_speed] - y[b.pulley_slip_speed],
    )
}

/// The programme drive's brake heat rate at `t`, W (0 without a brake).
fn brake_power(model: &Model, t: f64, y: &[f64]) -> f64 {
    model.drive_now_of(0, t, y).brake_loss
}

/// The least speed of the belt on any drive pulley, m/s.
fn least_pulley_speed(model: &Model, y: &[f64]) -> f64 {
    (0..model.drive_count())
        .map(|k| belt_on_pulley(model, k, y).1)
        .fold(f64::INFINITY, f64::min)
}

/// The belt's mean position, m: its units' displacements weighted by their
/// mass, as `Model::mean_belt_speed` weights their speeds.
fn mean_belt_position(model: &Model, y: &[f64]) -> f64 {
    let l = &model.layout;
    let (mut moment, mut mass) = (0.0, 0.0);
    for i in 0..l.nodes {
        if l.is_belt_node(i) {
            moment += model.mass[i] * y[l.node_x[i]];
            mass += model.mass[i];
        }
    }
    if mass > 0.0 {
        moment / mass
    } else {
        0.0
    }
}

/// The verdicts of a run with a stop: the belt comes to rest before the run
/// ends, and it does not run back (the least speed of the belt on any drive
/// pulley after the stop no lower than minus the rest speed). A run that ended before its stop has
/// none (the lowering refuses a stop at or after `simulate.until`).
pub fn verdicts(model: &Model, summary: Option<&StopSummary>) -> Vec<Verdict> {
    let Some(stop) = summary else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let (rest, time) = match stop.rest_time {
        Some(t) => (1.0, t),
        None => (0.0, model.programme.until),
    };
    let mut at_rest = Verdict::at_most(
        format!(
            "the belt comes to rest after the stop {} (mean speed <= {} m/s before the run ends)",
            stop.kind,
            conv_units::sig(stop.rest_speed, 3)
        ),
        "stop.at_rest".into(),
        1.0 - rest,
        time,
        0.0,
    );
    at_rest.unit = "1";
    out.push(at_rest);
    let mut reverse = Verdict::at_most(
        "the belt does not run back after the stop (reverse speed on the drive pulleys <= the rest speed)".into(),
        "stop.reverse_speed".into(),
        -stop.least_speed.value,
        stop.least_speed.time,
        stop.rest_speed,
    );
    reverse.unit = "m/s";
    out.push(reverse);
    for holdback in &stop.holdbacks {
        if let Some(capacity) = holdback.capacity {
            let mut v = Verdict::at_most(
                format!(
                    "the holdback of `{}` holds within its capacity (torque <= {})",
                    holdback.drive,
                    conv_sema::fields::show(capacity, "N*m")
                ),
                format!("{}.holdback_torque", holdback.drive),
                holdback.peak_torque.value,
                holdback.peak_torque.time,
                capacity,
            );
            v.unit = "N*m";
            out.push(v);
        }
    }
    out
}

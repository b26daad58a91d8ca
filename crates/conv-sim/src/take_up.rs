//! A gravity take-up's end stops (docs/model.md, "Take-up stops").
//!
//! The carriage moves freely within `travel` of its position at rest. When
//! it reaches a stop (a root of `travel - |y|`), it stops there: a plastic
//! impact whose kinetic energy `1/2 m_c y_dot^2` is booked as event energy,
//! and it stays held while the net force presses it onto the stop. Held, the
//! stop carries
//!
//! ```text
//! F_stop = sign(y_stop) (F_t - 2 T_tu)   >= 0
//! ```
//!
//! the difference of the counterweight and the two strands (at the upper
//! stop the counterweight presses, at the lower one the belt pulls). The
//! carriage is let go when that force falls through zero (the belt lets it
//! go): the same root, now `F_stop`. Held or free, the root function is
//! positive between events, so CVODE finds each change as a zero crossing.
//!
//! A carriage let go at a stop (or touching it and leaving at once) is at
//! the stop, at rest: `travel - |y|` is exactly zero there, and CVODE sets a
//! root function that starts at exactly zero aside until it leaves zero,
//! then takes its sign as it finds it. If the force turns back before the
//! carriage has moved in, that sign is negative and the carriage passes its
//! stop with no crossing ever reported (the generator's seed 7231). So until
//! the run sees the carriage inside its travel (`leave_stop_if_inside`), the
//! free carriage's root is `leaving_root`,
//!
//! ```text
//! g = max(travel - sign(y_stop) y,  -travel F_stop / F_t)
//! ```
//!
//! (`F_stop` the force the stop would carry, `sign(y_stop) (F_t - 2 T_tu)`,
//! negative once let go; scaled by `travel / F_t` to metres). It is
//! positive at the release (the force is already past zero where CVODE
//! places the root), and it reaches zero only with the carriage at or beyond
//! the stop and the force pressing it on: a hit, whichever comes first.

use crate::model::{Model, TakeUpModel};

/// The carriage's position as recorded, m: its stop while held; free, its
/// state, except that near a stop (at the root of a hit, or just let go by
/// it: the states on each side of an event, `Recorder::record_event_instant`)
/// the solver's error can leave it a hair past the stop: seed 7231 read
/// 7.3e-12 m past a 0.2 mm travel at a clutch event, an output never did.
/// A hair is a millionth of the travel (nanometres), the solver's relative
/// accuracy at its default tolerance and far below any overtravel that
/// matters (the same seed once ran to 11 times its travel), which stays
/// visible.
pub fn recorded_position(model: &Model, y: &[f64], cy: usize) -> f64 {
    if let Some(stop) = model.take_up_stop {
        return stop;
    }
    let position = y[cy];
    if let TakeUpModel::Gravity { travel, .. } = model.take_up {
        let past = position.abs() - travel;
        if travel.is_finite() && past > 0.0 && past <= 1e-6 * travel {
            return travel.copysign(position);
        }
    }
    position
}

/// The take-up's root function: `travel - |y|` while free (1 without a
/// finite travel or a gravity carriage), the stop force while held.
pub fn root(model: &Model, y: &[f64]) -> f64 {
    let (Some((cy, _)), TakeUpModel::Gravity { travel, .. }) =
        (model.layout.carriage, model.take_up)
    else {
        return 1.0;
    };
    match (model.take_up_stop, model.take_up_left) {
        (Some(_), _) => stop_force(model, y),
        (None, Some(left)) if travel.is_finite() => leaving_root(model, y, left),
        (None, None) if travel.is_finite() => travel - y[cy].abs(),
        _ => 1.0,
    }
}

/// The free carriage's root while it leaves the stop `left` (m):
/// `max(travel - sign(left) y, -travel F_stop / F_t)`, with `F_stop` the
/// force that stop would carry (module docs). 1 without a gravity carriage.
pub fn leaving_root(model: &Model, y: &[f64], left: f64) -> f64 {
    let (
        Some((cy, _)),
        TakeUpModel::Gravity {
            travel,
            element,
            force,
            ..
        },
    ) = (model.layout.carriage, model.take_up)
    else {
        return 1.0;
    };
    let pressing = left.signum() * (force - 2.0 * model.element_tension(y, element));
    (travel - left.signum() * y[cy]).max(-travel * pressing / force)
}

/// Ends the leaving root once the carriage is inside its travel (`travel -
/// |y| > 0`, so the ordinary root starts away from zero). Returns whether it
/// did: the run then restarts the solver, whose root functions changed.
pub fn leave_stop_if_inside(model: &mut Model, y: &[f64]) -> bool {
    let (Some(_), Some((cy, _)), TakeUpModel::Gravity { travel, .. }) =
        (model.take_up_left, model.layout.carriage, model.take_up)
    else {
        return false;
    };
    if model.take_up_stop.is_some() || travel - y[cy].abs() <= 0.0 {
        return false;
    }
    model.take_up_left = None;
    true
}

/// The force on the end stop the carriage is held at, N (0 while it is
/// free): `sign(y_stop) (F_t - 2 T_tu)`, positive while the stop holds it.
pub fn stop_force(model: &Model, y: &[f64]) -> f64 {
    let (Some(stop), TakeUpModel::Gravity { element, force, .. }) =
        (model.take_up_stop, model.take_up)
    else {
        return 0.0;
    };
    let tension = model.element_tension(y, element);
    stop.signum() * (force - 2.0 * tension)
}

/// What a take-up root changed, for the run's event log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopEvent {
    /// The carriage reached a stop and is held there.
    Held { stop: f64 },
    /// The carriage reached a stop and leaves it at once (the force already
    /// pulls it away): it stopped, and moves on from rest.
    Touched { stop: f64 },
    /// The force on the stop reversed: the carriage is free again.
    Released { stop: f64 },
}

/// Applies a take-up root at the state `y` (changed in place). Returns the
/// event and the kinetic energy the impact dissipated (>= 0), or `None` if
/// the root was not the take-up's.
pub fn apply(model: &mut Model, y: &mut [f64]) -> Option<(StopEvent, f64)> {
    let (Some((cy, cv)), TakeUpModel::Gravity { travel, mass, .. }) =
        (model.layout.carriage, model.take_up)
    else {
        return None;
    };
    if let Some(stop) = model.take_up_stop {
        model.take_up_stop = None;
        model.take_up_left = Some(stop);
        return Some((StopEvent::Released { stop }, 0.0));
    }
    if !travel.is_finite() {
        return None;
    }
    let stop = if y[cy] >= 0.0 { travel } else { -travel };
    let energy = 0.5 * mass * y[cv] * y[cv];
    y[cy] = stop;
    y[cv] = 0.0;
    model.take_up_stop = Some(stop);
    model.take_up_left = None;
    if stop_force(model, y) > 0.0 {
        Some((StopEvent::Held { stop }, energy))
    } else {
        model.take_up_stop = None;
        model.take_up_left = Some(stop);
        Some((StopEvent::Touched { stop }, energy))
    }
}

/// The carriage's contact with its end stops over the run
/// (`TakeUpSummary::stops`).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct StopSummary {
    /// How many times the carriage reached a stop.
    pub hits: usize,
    /// When it first did, s.
    pub first_time: Option<f64>,
    /// Time held at a stop (outputs held times `output_every`), s.
    pub time_held: f64,
    /// The largest force on a stop at an output, N, and when.
    pub peak_force: crate::summary::Peak,
    /// The stop it is held at when the run ends (its position, m), if any,
    /// and the force on it then, N.
    pub held_at_end: Option<f64>,
    pub final_force: f64,
}

/// Builds the `StopSummary` from the events and the outputs.
#[derive(Clone, Debug)]
pub struct StopRecorder {
    summary: StopSummary,
    output_every: f64,
}

impl StopRecorder {
    pub fn new(output_every: f64) -> StopRecorder {
        StopRecorder {
            summary: StopSummary::default(),
            output_every,
        }
    }

    /// A take-up event at time `t`.
    pub fn note(&mut self, t: f64, event: StopEvent) {
        if matches!(event, StopEvent::Held { .. } | StopEvent::Touched { .. }) {
            self.summary.hits += 1;
            self.summary.first_time.get_or_insert(t);
        }
    }

    /// One output: the stop held at (if any) and the force on it.
    pub fn record(&mut self, t: f64, held: Option<f64>, force: f64) {
        if held.is_some() {
            self.summary.time_held += self.output_every;
        }
        if force > self.summary.peak_force.value {
            self.summary.peak_force = crate::summary::Peak {
                value: force,
                time: t,
            };
        }
        self.summary.held_at_end = held;
        self.summary.final_force = force;
    }

    pub fn hits(&self) -> usize {
        self.summary.hits
    }

    pub fn finish(self) -> StopSummary {
        self.summary
    }
}

/// The built-in verdict of a gravity take-up with a finite travel: the force
/// on its end stops stays at or below `limits.max_take_up_stop_force`
/// (default 0 N: the carriage must not be held at a stop, where the take-up
/// no longer sets the belt's tension). Its deciding value is the largest
/// stop force, at the time it occurred.
pub fn stop_verdict(s: &conv_sema::scenario::Scenario, stops: &StopSummary) -> crate::Verdict {
    let limit = s.limits.max_take_up_stop_force.si;
    let value = stops.peak_force.value;
    crate::Verdict::at_most(
        format!(
            "the take-up carriage is not held at its end stops (stop force <= {})",
            conv_sema::fields::show(limit, "N")
        ),
        "take_up.stop_force".into(),
        value,
        stops.peak_force.time,
        limit,
    )
}

/// A tension-controlled winch take-up (docs/model.md, "Winch take-up").
///
/// The winch's drum moves the carriage (the rope is taken as rigid, and the
/// drum's speed loop as a first-order lag): with the carriage speed `w`,
///
/// ```text
/// w_cmd = v_max tanh(K (T_set - T_tu) / (k_w v_max))
/// w'    = (w_cmd - w) / tau_w,     tau_w = 1 / (10 omega_b),   K = 0.9 omega_b
/// ```
///
/// `T_tu` the take-up element's tension and `k_w = 2 / sum_j (1 / k_j)` the
/// loop's quasi-static stiffness against the carriage (its travel `y`
/// lengthens the path by `2 y`, spread over every element at one tension
/// change). For small errors and changes slower than the belt's waves
/// `T_tu = T_0 + k_w y`, so the closed loop is
/// `tau_w y'' + y' + K y = ...`, whose poles `K` and `tau_w` put at exactly
/// `-omega_b` and `-9 omega_b`: a tension error decays as `exp(-omega_b t)`.
/// `|w_cmd| < v_max` and a first-order lag of it, started at rest, keep
/// `|w| < v_max` (the speed limit) by construction. At rest the carriage is
/// still only where `T_tu = T_set`. The winch's work on the belt is
/// `2 T_tu w` (`Layout::take_up_work`). Held at an end stop the carriage
/// does not move; the stop logic is the gravity take-up's with the set force
/// `2 T_set` for the counterweight's `F_t`, so the stop force is
/// `sign(y_stop) 2 (T_set - T_tu)`, positive while the tension loop drives
/// the carriage into the stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Winch {
    /// T_set, N.
    pub set_tension: f64,
    /// omega_b, rad/s.
    pub bandwidth: f64,
    /// v_max, m/s.
    pub speed_limit: f64,
    /// k_w, N/m.
    pub loop_stiffness: f64,
}

impl Winch {
    /// The winch of a `take_up winch` over a loop whose elements have the
    /// stiffnesses `stiffness` (N/m); `None` for another take-up or
    /// non-positive inputs.
    pub fn new(take_up: &conv_sema::scenario::TakeUp, stiffness: &[f64]) -> Option<Winch> {
        let conv_sema::scenario::TakeUp::Winch {
            set_tension,
            bandwidth,
            speed_limit,
            ..
        } = take_up
        else {
            return None;
        };
        let compliance: f64 = stiffness.iter().map(|k| 1.0 / k).sum();
        let winch = Winch {
            set_tension: set_tension.si,
            bandwidth: bandwidth.si,
            speed_limit: speed_limit.si,
            loop_stiffness: 2.0 / compliance,
        };
        let positive = [
            winch.set_tension,
            winch.bandwidth,
            winch.speed_limit,
            winch.loop_stiffness,
        ]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0);
        positive.then_some(winch)
    }

    /// tau_w, the drum speed loop's time constant, s.
    pub fn drum_time(&self) -> f64 {
        0.1 / self.bandwidth
    }

    /// K, the tension loop's gain, 1/s.
    pub fn gain(&self) -> f64 {
        0.9 * self.bandwidth
    }

    /// The commanded carriage speed at take-up tension `tension`, m/s, and
    /// its derivative by the tension, m/(s N).
    pub fn commanded_speed(&self, tension: f64) -> (f64, f64) {
        let x =
            self.gain() * (self.set_tension - tension) / (self.loop_stiffness * self.speed_limit);
        let th = x.tanh();
        let slope = -(1.0 - th * th) * self.gain() / self.loop_stiffness;
        (self.speed_limit * th, slope)
    }

    /// The carriage's acceleration `(w_cmd - w) / tau_w`, m/s^2, with its
    /// derivatives by the take-up tension and by the carriage speed.
    pub fn drum_accel(&self, tension: f64, speed: f64) -> (f64, f64, f64) {
        let tau = self.drum_time();
        let (command, slope) = self.commanded_speed(tension);
        ((command - speed) / tau, slope / tau, -1.0 / tau)
    }
}

#[cfg(test)]
mod tests {
    use super::Winch;

    #[test]
    fn the_winch_loop_has_its_poles_at_the_bandwidth_and_nine_times_it() {
        let w = Winch {
            set_tension: 1e4,
            bandwidth: 0.7,
            speed_limit: 0.02,
            loop_stiffness: 5e4,
        };
        // Quasi-static closed loop: tau y'' + y' + K y = 0, roots of
        // tau s^2 + s + K.
        let (tau, k) = (w.drum_time(), w.gain());
        let root = (1.0 - 4.0 * tau * k).sqrt();
        let slow = (-1.0 + root) / (2.0 * tau);
        let fast = (-1.0 - root) / (2.0 * tau);
        assert!((slow + w.bandwidth).abs() < 1e-12, "{slow}");
        assert!((fast + 9.0 * w.bandwidth).abs() < 1e-12, "{fast}");
        // For a small error the command is K (T_set - T) / k_w (a 1 N error
        // is 6.3e-4 of the saturating argument: tanh x = x (1 - x^2 / 3)).
        let (v, slope) = w.commanded_speed(w.set_tension - 1.0);
        assert!((v - k / w.loop_stiffness).abs() < 1e-6 * v);
        assert!((slope + k / w.loop_stiffness).abs() < 1e-6 * slope.abs());
        // However large the error, the command stays below the limit.
        assert!(w.commanded_speed(-1e9).0.abs() <= w.speed_limit);
    }
}

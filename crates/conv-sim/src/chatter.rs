//! The guard against events that repeat without the run making progress: a
//! clutch that locks and breaks away, a brake or holdback that sticks and
//! lets go, a take-up carriage that meets its end stop and leaves it, again
//! and again within one output interval. Each such event restarts the
//! solver, so a sequence of them that converges on one instant (stick-slip
//! at the edge of a brake's torque, say) would otherwise keep the run busy
//! without end. More than `LIMIT` events of one kind within one output
//! interval stop the run with a diagnostic (`SimError::ClutchChatter`,
//! `SimError::EventChatter`).

/// How many events of one kind may fall within one output interval.
pub const LIMIT: usize = 50;

/// The recent times of one kind of event.
#[derive(Debug, Default)]
pub struct Chatter {
    times: Vec<f64>,
}

impl Chatter {
    /// Notes an event at `t`. With more than `LIMIT` events, the last
    /// `LIMIT` of them within less than `interval` (the output interval),
    /// returns the time they took.
    pub fn note(&mut self, t: f64, interval: f64) -> Option<f64> {
        self.times.push(t);
        // Only the last LIMIT + 1 times can matter.
        if self.times.len() > 2 * LIMIT {
            self.times.drain(..self.times.len() - LIMIT - 1);
        }
        if self.times.len() <= LIMIT {
            return None;
        }
        let first = self.times[self.times.len() - LIMIT];
        (t - first < interval).then_some(t - first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_spread_over_the_outputs_never_chatter() {
        let mut c = Chatter::default();
        // One event per output interval for a long run.
        assert!((0..10_000).all(|i| c.note(i as f64 * 0.01, 0.01).is_none()));
    }

    #[test]
    fn the_event_after_the_limit_within_one_interval_is_chatter() {
        let mut c = Chatter::default();
        for i in 0..LIMIT {
            assert_eq!(c.note(1.0 + i as f64 * 1e-6, 0.01), None);
        }
        // The 51st: the last 50 took 50 x 1e-6 s.
        let window = c.note(1.0 + LIMIT as f64 * 1e-6, 0.01).expect("chatter");
        assert!(
            (window - (LIMIT - 1) as f64 * 1e-6).abs() < 1e-12,
            "{window}"
        );
    }
}

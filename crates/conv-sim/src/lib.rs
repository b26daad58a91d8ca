//! conv-sim: the start-up simulator. It assembles the ODE of one drive and
//! the belt loop (state layout, right-hand side, analytic banded Jacobian),
//! drives CVODE through the start programme phase by phase - applying the
//! discontinuities of gear changes, the synchroniser and clutch lock-up
//! between integrations - and records a trace, a summary and the verdicts of
//! the scenario's expectations. The model is described in `docs/model.md`.

pub mod brake;
mod chatter;
pub mod codes;
pub mod condition;
mod dual;
pub mod element_law;
pub mod holdback;
pub mod layout;
pub mod model;
mod output;
pub mod pulley_slip;
mod run;
pub mod run_dir;
pub mod second_law;
pub mod slack;
pub mod standard;
pub mod stop;
pub mod summary;
pub mod synchroniser;
pub mod take_up;
pub mod trace;
pub mod verdict;

pub use output::{scenario_hash, write_data, write_outputs};
pub use run::simulate;
pub use summary::Summary;
pub use trace::Trace;
pub use verdict::Verdict;

use conv_cvode::CvodeError;

/// Everything a run produces.
#[derive(Clone, Debug)]
pub struct SimResult {
    pub trace: Trace,
    pub summary: Summary,
    pub verdicts: Vec<Verdict>,
    pub stats: SolverStats,
}

/// Integrator counters summed over every re-initialisation, plus wall time.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SolverStats {
    pub steps: i64,
    pub rhs_evals: i64,
    pub jac_evals: i64,
    pub lin_setups: i64,
    pub err_test_fails: i64,
    pub nonlin_conv_fails: i64,
    pub root_evals: i64,
    /// Times CVODE was re-initialised (phase boundaries and clutch events).
    pub reinits: u64,
    /// Clutch lock-up and break-away events.
    pub clutch_events: u64,
    /// Number of states, and the band widths used (0, 0 for dense).
    pub states: usize,
    pub band_upper: usize,
    pub band_lower: usize,
    pub wall_time_s: f64,
}

impl SolverStats {
    fn add(&mut self, s: conv_cvode::Stats) {
        self.steps += s.steps;
        self.rhs_evals += s.rhs_evals;
        self.jac_evals += s.jac_evals;
        self.lin_setups += s.lin_setups;
        self.err_test_fails += s.err_test_fails;
        self.nonlin_conv_fails += s.nonlin_conv_fails;
        self.root_evals += s.root_evals;
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario passed the checker but cannot be simulated as given.
    #[error("the scenario cannot be simulated: {0}")]
    Invalid(String),
    /// CVODE gave up.
    #[error(
        "the solver failed at t = {t:.4} s in the {phase} phase of gear step {step}: {}",
        .source.plain()
    )]
    Solver {
        t: f64,
        phase: &'static str,
        /// 1-based gear step.
        step: usize,
        #[source]
        source: CvodeError,
    },
    /// The clutch locked and broke away again and again without the solver
    /// making progress: the lock-up logic cannot settle.
    #[error("the clutch chatters at t = {t:.4} s in the {phase} phase: {events} lock/break-away events within {window:.3e} s")]
    ClutchChatter {
        t: f64,
        phase: &'static str,
        events: usize,
        window: f64,
    },
    /// A brake or holdback stuck and let go, or the take-up carriage met
    /// its end stop and left it, again and again without the solver making
    /// progress (`chatter.rs`).
    #[error("{what} again and again at t = {t:.4} s in the {phase} phase: {events} events within {window:.3e} s")]
    EventChatter {
        /// What repeats: "the brake sticks and breaks away".
        what: String,
        t: f64,
        phase: &'static str,
        events: usize,
        window: f64,
    },
    /// A loss came out negative beyond roundoff: an internal error of the
    /// model (`second_law`), never a property of the scenario.
    #[error(
        "internal error: the {quantity} is negative ({value:.6e}, beyond the roundoff bound {bound:.3e}) at t = {t:.4} s in the {phase} phase; no result of this run can be trusted"
    )]
    SecondLaw {
        quantity: &'static str,
        t: f64,
        phase: &'static str,
        value: f64,
        bound: f64,
    },
}

impl From<second_law::Violation> for SimError {
    fn from(v: second_law::Violation) -> SimError {
        SimError::SecondLaw {
            quantity: v.quantity,
            t: v.t,
            phase: v.phase.name(),
            value: v.value,
            bound: v.bound,
        }
    }
}

impl SimError {
    /// The stable diagnostic code (`codes.rs`, docs/diagnostics.md).
    pub fn code(&self) -> &'static str {
        match self {
            SimError::Invalid(_) => codes::SIM_INVALID,
            SimError::Solver { .. } => codes::SIM_SOLVER,
            SimError::ClutchChatter { .. } => codes::SIM_CLUTCH_CHATTER,
            SimError::EventChatter { .. } => codes::SIM_EVENT_CHATTER,
            SimError::SecondLaw { .. } => codes::SIM_SECOND_LAW,
        }
    }

    /// The solver's own report of a failure (SUNDIALS' routine, flag and
    /// message), for the note under the diagnostic; `None` for the other
    /// errors.
    pub fn solver_detail(&self) -> Option<String> {
        match self {
            SimError::Solver { source, .. } => Some(source.detail()),
            _ => None,
        }
    }

    /// The likely cause of a solver failure, in plain words.
    pub fn likely_cause(&self) -> Option<&str> {
        match self {
            SimError::Solver {
                source: CvodeError::Solver { cause, .. },
                ..
            } => Some(cause),
            SimError::Solver {
                source: CvodeError::Callback { message, .. },
                ..
            } => Some(message),
            SimError::ClutchChatter { .. } => Some(
                "give the clutch a capacity clearly above (or below) the torque the locked drive needs in that phase, or a longer hold so that the slip closes more gently",
            ),
            SimError::EventChatter { .. } => Some(
                "give the brake or holdback a torque clearly above what holding the belt needs, a `ramp` that applies it more gently, or more belt damping; for a take-up, more travel",
            ),
            _ => None,
        }
    }
}

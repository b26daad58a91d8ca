//! Every diagnostic code a run can produce, in one place: the errors that
//! stop or fail a run and the warnings it records. Each has an entry in
//! docs/diagnostics.md (`convc explain CODE`); a test in
//! crates/convc/tests/fixtures.rs holds the two together. The checker's codes
//! are in conv-sema's `codes.rs`; these are found only by running.

/// The scenario passed the checker but the simulator cannot run it as given.
pub const SIM_INVALID: &str = "conv::sim::invalid";
/// The integrator (CVODE) gave up.
pub const SIM_SOLVER: &str = "conv::sim::solver";
/// The clutch locked and broke away again and again without progress.
pub const SIM_CLUTCH_CHATTER: &str = "conv::sim::clutch_chatter";
/// A brake or holdback stuck and let go, or the take-up carriage met its
/// stop and left it, again and again without progress.
pub const SIM_EVENT_CHATTER: &str = "conv::sim::event_chatter";
/// A loss rate came out negative beyond roundoff: an internal error.
pub const SIM_SECOND_LAW: &str = "conv::sim::second_law";
/// A belt element went slack (warning: a fact of the run, which the
/// carry-strand verdict judges).
pub const SIM_SLACK: &str = "conv::sim::slack";

/// Every runtime code, for the documentation test.
pub const ALL: &[&str] = &[
    SIM_INVALID,
    SIM_SOLVER,
    SIM_CLUTCH_CHATTER,
    SIM_EVENT_CHATTER,
    SIM_SECOND_LAW,
    SIM_SLACK,
];

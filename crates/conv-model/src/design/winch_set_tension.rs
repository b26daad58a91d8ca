//! `conv::design::winch_set_tension` (error): a winch take-up's set tension
//! must let the drive pulley hold the belt running at its speed.
//!
//! Once its loop has settled the winch holds its strand tension at `T_set`
//! (conv-sim's `take_up::Winch`), so the loop's running statics at zero
//! acceleration (`statics::running_tensions`, the simulator's own rest and
//! running profile) give the loose side `F_2` and the drive force
//! `F_1 - F_2 = F_f + F_lift`. The drive pulley holds it only if
//!
//! ```text
//! F_2 (e^(mu alpha) - 1) >= F_f + F_lift        (Euler-Eytelwein, eq. 14)
//! ```
//!
//! Below that the belt slips on the drive pulley for as long as it runs,
//! whatever the start does: the set tension is implausible for the conveyor
//! (a unit slip, kN for N, or a set tension copied from a shorter belt).
//! Why an error and not a warning like `pulley_slip` (which judges the start's
//! peak): a conveyor that cannot run at speed answers no start-up question,
//! and the simulation would only show a belt slipping for ever. The least set
//! tension that holds, `T_set + (F_f + F_lift) / (e^(mu alpha) - 1) - F_2`,
//! is in the help.

use super::pulley_slip::{settled_budget, SlipBudget};
use super::{kn, num};
use conv_sema::scenario::{Scenario, TakeUp};
use conv_syntax::Diagnostic;
use conv_units::sig;

pub const CODE: &str = "conv::design::winch_set_tension";

/// Each drive's force balance in steady running with the winch's set
/// tension, in loop order: its settled share of `F_f + F_lift`
/// (`load_sharing`) against the loose side the loop's statics give at its
/// pulley. Empty without a winch take-up.
pub fn running_budgets(s: &Scenario) -> Vec<(usize, SlipBudget)> {
    if !matches!(s.take_up, TakeUp::Winch { .. }) {
        return Vec::new();
    }
    s.drives_in_loop()
        .iter()
        .filter_map(|p| Some((p.index, settled_budget(s, p.index)?)))
        .collect()
}

/// The programme drive's budget in steady running (`running_budgets`).
pub fn running_budget(s: &Scenario) -> Option<SlipBudget> {
    let (index, _) = s.programme_drive()?;
    running_budgets(s)
        .into_iter()
        .find(|(k, _)| *k == index)
        .map(|(_, b)| b)
}

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    running_budgets(s)
        .into_iter()
        .filter_map(|(k, b)| report(s, k, &b))
        .collect()
}

fn report(s: &Scenario, drive: usize, b: &SlipBudget) -> Option<Diagnostic> {
    let (TakeUp::Winch { set_tension, .. }, Some(d)) = (&s.take_up, s.drives.get(drive)) else {
        return None;
    };
    let margin = b.margin();
    if margin >= 1.0 {
        return None;
    }
    let message = format!(
        "the winch's set tension {} is too low for drive `{}` to hold the belt running at speed: the pulley holds {} of the {} needed (margin {})",
        kn(set_tension.si),
        d.name,
        kn(b.capacity()),
        kn(b.drive_force()),
        num(margin, 3)
    );
    let help = format!(
        "raise `set_tension` to at least {} (loose side {}), or raise the pulley's friction to mu >= {}",
        kn(b.strand_for_margin(1.0)),
        kn(b.loose_for_margin(1.0)),
        num(b.mu_for_margin(1.0), 3)
    );
    let mut note = format!(
        "inputs: T_set = {} -> F_2 = {} in steady running, F_f = {}, F_lift = {}, mu = {}, alpha = {} rad; capacity F_2 (e^(mu alpha) - 1) = {}",
        kn(set_tension.si),
        kn(b.loose),
        kn(b.resistance),
        kn(b.lift),
        num(b.friction, 3),
        sig(b.wrap, 4),
        kn(b.capacity())
    );
    if s.drives.len() > 1 {
        note.push_str(&format!(
            "; {} drives share F_f + F_lift, and `{}` carries share {} of it settled (load_sharing)",
            s.drives.len(),
            d.name,
            num(b.share, 3)
        ));
    }
    Some(
        Diagnostic::error(CODE, message)
            .with_primary(
                set_tension.span,
                format!("holds F_2 = {} per strand", kn(b.loose)),
            )
            .with_secondary(
                d.pulley.friction.span,
                format!("mu = {} holds {}", num(b.friction, 3), kn(b.capacity())),
            )
            .with_help(help)
            .with_note(note),
    )
}

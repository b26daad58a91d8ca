//! `conv::design::holdback` (warning): a drive's holdback that can never
//! act, or one rated below the torque it must hold. A holdback locks the
//! pulley shaft against turning back (docs/model.md, "Holdback"); at rest
//! the regularised resistance is zero, so the loop statics put the belt's
//! whole net weight along the loop, `sum G_i` (`ring::Node::gravity_force`,
//! positive where it pulls the belt back), on the locked pulley:
//! `T_hb = r_d sum G_i` at its shaft.
//!
//! - Where `sum G_i <= 0` (a level or downhill conveyor) nothing pulls the
//!   belt back and the holdback never locks: it is probably meant for
//!   another conveyor, or a downhill conveyor that needs a brake instead.
//! - Where its `capacity` is below `r_d sum G_i`, it cannot hold the
//!   loaded belt at rest. The simulator lets a locked holdback hold any
//!   torque and judges the torque against the capacity in a verdict; this
//!   check says so before the run. With holdbacks on several drives each is
//!   judged on the whole weight: the one that locks first takes it all.

use super::num;
use conv_sema::scenario::Scenario;
use conv_syntax::Diagnostic;

pub const CODE: &str = "conv::design::holdback";

pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    if s.drives.iter().all(|d| d.holdback.is_none()) {
        return Vec::new();
    }
    let ring = crate::ring::discretise(s);
    let net_weight: f64 = ring.nodes.iter().map(|n| n.gravity_force).sum();
    let mut out = Vec::new();
    for drive in &s.drives {
        let Some(holdback) = &drive.holdback else {
            continue;
        };
        let radius = drive.pulley.radius.si;
        let torque = net_weight * radius;
        let note = format!(
            "inputs: net weight along the loop sum G_i = {} N (positive pulls the belt back), pulley radius {} m, torque at rest r_d sum G_i = {} N*m",
            num(net_weight, 4),
            num(radius, 4),
            num(torque, 4)
        );
        if net_weight <= 0.0 {
            out.push(
                Diagnostic::warning(
                    CODE,
                    format!(
                        "the holdback of drive `{}` never acts: the belt's weight does not pull it back",
                        drive.name
                    ),
                )
                .with_primary(holdback.span, "holdback")
                .with_help("a holdback is for an inclined conveyor whose load would run it back; a level conveyor does not need one, and a downhill conveyor, which its load runs forward, needs a brake (remove the holdback)")
                .with_note(note),
            );
            continue;
        }
        if let Some(capacity) = &holdback.capacity {
            if torque > capacity.si {
                out.push(
                    Diagnostic::warning(
                        CODE,
                        format!(
                            "the holdback of drive `{}` is rated for {} N*m, but the loaded belt at rest puts {} N*m on it",
                            drive.name,
                            num(capacity.si, 4),
                            num(torque, 4)
                        ),
                    )
                    .with_primary(capacity.span, format!("capacity = {} N*m", num(capacity.si, 4)))
                    .with_help(format!(
                        "choose a holdback rated for at least {} N*m at the pulley shaft (the belt's net weight times the pulley radius)",
                        num(torque, 4)
                    ))
                    .with_note(note),
                );
            }
        }
    }
    out
}

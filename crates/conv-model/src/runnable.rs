//! What the simulator needs of a checked scenario beyond the language's own
//! rules. `convc check` reports these conditions as diagnostics, and
//! `conv_sim::simulate` refuses a scenario for exactly the same ones by
//! calling [`check`], so that a scenario `convc check` accepts is one the
//! simulator runs (docs/diagnostics.md, "What the simulator needs").
//!
//! Every other precondition of the model is already a rule of the checker,
//! and the model's own guards (`DriveParams::from_scenario`,
//! `Programme::from_scenario`) can only fire for a scenario the checker has
//! rejected:
//! - positive stiffness, non-negative damping, positive take-up force,
//!   carriage mass and pretension, positive time step, `until`, ratios,
//!   radius, efficiencies, synchronous speed and critical slip: the schema's
//!   ranges (`conv::range::out_of_range`);
//! - a dry clutch's full travel beyond its touch point, a non-empty and
//!   decreasing gear table: `conv::range::*` in the lowering;
//! - a segmented start with a gearbox, gear steps 1, 2, 3, ... that the
//!   gearbox has, positive ramps and non-negative holds and shift phases, a
//!   positive curve time: `conv::design::programme`;
//! - a clutch with every gearbox (and so with every segmented start): the
//!   schema's block rules (`conv::schema::missing_block`).

use crate::drive::{ClutchModel, DriveParams};
use crate::programme::{head_drive_index, Programme};
use crate::ring::{self, NodeKind};
use conv_sema::scenario::{BeltElement, DriveLocation, Scenario};
use conv_syntax::{Diagnostic, Span};

/// A feature the language has but the simulator does not run yet.
pub const CODE_UNSUPPORTED: &str = "conv::model::unsupported";
/// A body of the drive chain that must have inertia has none.
pub const CODE_NO_INERTIA: &str = "conv::model::no_inertia";
/// A node of the belt loop without mass.
pub const CODE_NO_MASS: &str = "conv::model::no_mass";
/// A belt loop with fewer than two belt nodes besides the drive pulley.
pub const CODE_TOO_FEW_UNITS: &str = "conv::model::too_few_units";

/// Every reason the simulator cannot run `s`, as error diagnostics on the
/// text that causes it. Empty when it can.
pub fn check(s: &Scenario) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    several_drives(s, &mut out);
    drive_inertia(s, &mut out);
    belt_nodes(s, &mut out);
    out
}

/// One drive at the head pulley is what the model assembles (docs/model.md,
/// section 9); a second drive, or a single drive at another pulley, would be
/// silently left out.
fn several_drives(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let head = head_drive_index(s);
    for (i, d) in s.drives.iter().enumerate() {
        if i == head && d.at == DriveLocation::Head {
            continue;
        }
        let (message, label) = if s.drives.len() > 1 {
            (
                format!(
                    "several drives are not yet supported: drive `{}` would be left out of the simulation",
                    d.name
                ),
                "a further drive",
            )
        } else {
            (
                format!(
                    "a drive at a loop pulley is not yet supported: drive `{}` must turn the head pulley",
                    d.name
                ),
                "not at the head pulley",
            )
        };
        let mut diag = Diagnostic::error(CODE_UNSUPPORTED, message).with_primary(d.span, label);
        if i != head {
            if let Some(h) = s.drives.get(head) {
                diag = diag.with_secondary(h.span, "the drive the simulator runs");
            }
        }
        out.push(
            diag.with_help(
                "the simulator runs one drive, at the head pulley (the loop's start); remove this drive or merge it into the head drive until several drives are supported",
            )
            .with_note(format!("inputs: {} drive(s)", s.drives.len())),
        );
    }
}

/// The bodies of the drive chain the model integrates must have inertia
/// wherever they can turn on their own: the AMT's input shaft and its output
/// side (gearbox output, reducer, pulley) each turn alone while no gear is
/// engaged; while the clutch slips in gear, the input shaft and output side
/// turn together; without a clutch motor and output side are one body.
fn drive_inertia(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let Some(d) = s.drives.get(head_drive_index(s)) else {
        return;
    };
    // Invalid drive parameters are reported by the schema's ranges.
    let Ok(p) = DriveParams::from_scenario(d) else {
        return;
    };
    let output_side = p.output_side_inertia();
    // Written inertias get a label; a defaulted one would only underline
    // its block's header a second time.
    let pulley_labels = |mut diag: Diagnostic, with_pulley: bool| {
        for (v, what, wanted) in [
            (&d.reducer.inertia, "reducer inertia", true),
            (&d.pulley.inertia, "pulley inertia", with_pulley),
        ] {
            if wanted && !v.defaulted {
                diag = diag.with_secondary(v.span, what);
            }
        }
        diag
    };
    let inputs = format!(
        "inputs: rotor {} kg*m^2, gearbox input {} kg*m^2, output side (gearbox output + (reducer + pulley) / i_r^2) {} kg*m^2",
        conv_units::sig(p.motor_inertia, 4),
        conv_units::sig(p.gearbox.input_inertia, 4),
        conv_units::sig(output_side, 4)
    );
    match (&p.clutch, &d.gearbox) {
        (ClutchModel::None, _) => {
            // Motor, gearbox and output side turn as one body all the time.
            let eta = p.gearbox.efficiency;
            let g = p.gearbox.ratios[0];
            if output_side + eta * g * g * (p.gearbox.input_inertia + p.motor_inertia) <= 0.0 {
                let diag = Diagnostic::error(
                    CODE_NO_INERTIA,
                    format!(
                        "drive `{}` has no inertia: motor rotor, reducer and pulley are all 0 kg*m^2",
                        d.name
                    ),
                )
                .with_primary(
                    if d.pulley.inertia.defaulted { d.pulley.span } else { d.pulley.inertia.span },
                    "no pulley inertia",
                );
                out.push(
                    pulley_labels(diag, false)
                        .with_secondary(crate::design::motor_span(d), "no rotor inertia")
                        .with_help(
                            "give the drive pulley its `inertia` (about its shaft) or the motor its `rotor_inertia`: the model integrates the drive as a rigid body",
                        )
                        .with_note(inputs),
                );
            }
        }
        (_, Some(g)) => {
            let shifts_through_neutral = Programme::from_scenario(s)
                .map(|prog| prog.phases.iter().any(|ph| ph.gear.is_none()))
                .unwrap_or(false);
            if shifts_through_neutral {
                if p.gearbox.input_inertia <= 0.0 {
                    out.push(
                        Diagnostic::error(
                            CODE_NO_INERTIA,
                            format!("the AMT input shaft of drive `{}` has no inertia", d.name),
                        )
                        .with_primary(g.input_inertia.span, "0 kg*m^2")
                        .with_help(
                            "give the gearbox a positive `input_inertia`: between gears the input shaft turns on its own, driven by the clutch",
                        )
                        .with_note(inputs.clone()),
                    );
                }
                if output_side <= 0.0 {
                    let diag = Diagnostic::error(
                        CODE_NO_INERTIA,
                        format!(
                            "the output side of drive `{}` (gearbox output, reducer, pulley) has no inertia",
                            d.name
                        ),
                    )
                    .with_primary(g.output_inertia.span, "0 kg*m^2");
                    out.push(
                        pulley_labels(diag, true)
                            .with_help(
                                "give the gearbox a positive `output_inertia` (or the reducer or pulley an `inertia`): between gears the output side turns on its own, driven by the belt",
                            )
                            .with_note(inputs),
                    );
                }
            } else if output_side + p.gearbox.input_inertia <= 0.0 {
                let diag = Diagnostic::error(
                    CODE_NO_INERTIA,
                    format!(
                        "the gearbox, reducer and pulley of drive `{}` have no inertia",
                        d.name
                    ),
                )
                .with_primary(g.input_inertia.span, "0 kg*m^2")
                .with_secondary(g.output_inertia.span, "0 kg*m^2");
                out.push(
                    pulley_labels(diag, true)
                        .with_help(
                            "give the gearbox a positive `input_inertia` or `output_inertia`: while the clutch slips they turn on their own",
                        )
                        .with_note(inputs),
                );
            }
        }
        // The schema puts a gearbox after every clutch.
        (_, None) => {}
    }
}

/// Every node of the ring but the drive pulley is a mass the model
/// integrates: a node without mass has no equation of motion, and a ring of
/// two nodes has no belt between the pulley's two sides.
fn belt_nodes(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let r = ring::discretise(s);
    let mut reported: Vec<usize> = Vec::new();
    for node in r.nodes.iter().skip(1) {
        if node.mass > 0.0 {
            continue;
        }
        let element = match node.kind {
            NodeKind::Unit { element, .. } | NodeKind::Pulley { element } => element,
            NodeKind::DrivePulley { .. } => continue,
        };
        if reported.contains(&element) {
            continue;
        }
        reported.push(element);
        let diag = match s.belt.elements.get(element) {
            Some(BeltElement::Segment(seg)) => Diagnostic::error(
                CODE_NO_MASS,
                format!("segment `{}` has no mass: its units have nothing to move", seg.name),
            )
            .with_primary(seg.mass.span, "0 kg")
            .with_secondary(seg.load.span, "no load")
            .with_help("give the segment the mass of its belt (`mass = ... kg` or `... kg/m` with `length`)"),
            Some(BeltElement::Pulley(p)) => Diagnostic::error(
                CODE_NO_MASS,
                format!("loop pulley `{}` has no mass", p.name),
            )
            .with_primary(
                if p.mass.defaulted { p.span } else { p.mass.span },
                if p.mass.defaulted { "no `mass` given" } else { "0 kg" },
            )
            .with_help(
                "give the pulley its equivalent translating mass, `mass = ... kg` (its inertia over its radius squared): the model moves every pulley of the loop as a mass",
            ),
            None => continue,
        };
        out.push(diag.with_note(format!("inputs: node `{}` mass 0 kg", node.name)));
    }
    if r.len() < 3 {
        let units: usize = s.belt.segments().map(|seg| seg.units).sum();
        let mut diag = Diagnostic::error(
            CODE_TOO_FEW_UNITS,
            format!("the belt loop has {units} unit(s); the model needs at least two belt nodes besides the drive pulley"),
        );
        let spans: Vec<Span> = s.belt.segments().map(|seg| seg.units_span).collect();
        match spans.split_first() {
            Some((first, rest)) => {
                diag = diag.with_primary(*first, format!("{units} unit(s)"));
                for span in rest {
                    diag = diag.with_secondary(*span, "");
                }
            }
            None => diag = diag.with_primary(s.belt.span, "no units"),
        }
        out.push(
            diag.with_help("cut the belt into at least two units (`units = 2` or more), so that it has a tight and a loose side")
                .with_note(format!("inputs: {} node(s) in the loop", r.len())),
        );
    }
}

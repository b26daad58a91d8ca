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
    brake_shaft(s, &mut out);
    stop_ramp_drives(s, &mut out);
    out
}

/// A `stop ramp` is a speed reference, which only a drive with a speed loop
/// follows: a VFD straight on the belt (motor, reducer, pulley). A follower
/// follows its master's torque, as in the start, whatever its motor. An
/// induction motor on its Kloss curve has no speed control: with the power
/// on it drives the belt at its curve's speed, with the power off it coasts,
/// and either would be simulated as something other than the ramp written.
/// A drive with a clutch has its torque set by the TCU's clutch law, which
/// knows the start's curves but no ramp down; the VFD behind it runs at its
/// rated speed. Both are refused rather than silently coasted.
fn stop_ramp_drives(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let Some(stop) = s.stop.as_ref().filter(|stop| stop.ramp.is_some()) else {
        return;
    };
    for d in &s.drives {
        let why = if d.clutch.is_some() {
            Some((
                "it has a clutch, whose torque the TCU sets by the start's law, which has no ramp down",
                "a drive with a clutch",
            ))
        } else if d.follows.is_some() {
            None
        } else if matches!(d.motor, conv_sema::scenario::Motor::Induction(_)) {
            Some((
                "its induction motor runs on its torque-speed curve and has no speed control to follow the ramp",
                "an induction motor without speed control",
            ))
        } else {
            None
        };
        if let Some((why, label)) = why {
            out.push(
                Diagnostic::error(
                    CODE_UNSUPPORTED,
                    format!(
                        "a `stop ramp` cannot be followed by drive `{}`: {why}",
                        d.name
                    ),
                )
                .with_primary(d.span, label)
                .with_secondary(stop.kind_span, "a speed-controlled stop")
                .with_help("a ramp stop needs a speed loop on every drive that does not follow another: a `motor vfd` straight on the reducer; otherwise stop with `stop coast` or `stop brake`"),
            );
        }
    }
}

/// A `stop brake` on the motor shaft holds the belt only through the
/// clutch: the model holds a stuck brake's shaft with everything geared to
/// it (`Chain::held`), which for the motor shaft is the belt only when no
/// clutch can slip between them. On a drive with a clutch it would be
/// simulated as something it is not.
fn brake_shaft(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let Some(brake) = s.stop.as_ref().and_then(|stop| stop.brake.as_ref()) else {
        return;
    };
    let Some((_, d)) = s.programme_drive() else {
        return;
    };
    if brake.on == conv_sema::scenario::Shaft::Motor && d.clutch.is_some() {
        out.push(
            Diagnostic::error(
                CODE_UNSUPPORTED,
                format!(
                    "a brake on the motor shaft of drive `{}` is not yet supported: the drive has a clutch between the motor and the belt",
                    d.name
                ),
            )
            .with_primary(brake.on_span, "on the motor shaft, behind the clutch")
            .with_help("put the brake on the gearbox's output (`on = reducer_input`) or the pulley (`on = pulley`), or use a drive without a clutch"),
        );
    }
}

/// The drives the model assembles (docs/model.md, "Several drives"): the
/// programme drive at the head pulley (node 0), which runs the start
/// programme with whatever chain it has, and further drives at other
/// pulleys of the loop. A further drive is either direct (motor, reducer,
/// pulley), switched on at its `start_delay`, and either following the
/// programme drive's torque (`follows`) or running its own VFD speed loop on
/// the start curve (with `droop`), or an induction motor on its Kloss curve;
/// or it has a clutch and an AMT, and the one TCU shifts it through the
/// programme's phases beside the programme drive (docs/model.md, "Several
/// AMT drives"), which needs the programme drive to have a clutch too, the
/// gears the programme uses with the programme drive's designed speeds, no
/// start delay and no `follows`. Anything else would be silently simulated
/// as something it is not.
fn several_drives(s: &Scenario, out: &mut Vec<Diagnostic>) {
    let head = head_drive_index(s);
    let unsupported = |d: &conv_sema::scenario::Drive, message: String, label: &str, help: &str| {
        Diagnostic::error(CODE_UNSUPPORTED, message)
            .with_primary(d.span, label.to_string())
            .with_help(help.to_string())
            .with_note(format!("inputs: {} drive(s)", s.drives.len()))
    };
    if let Some(d) = s.drives.get(head) {
        if d.at != DriveLocation::Head {
            out.push(unsupported(
                d,
                format!(
                    "a drive at a loop pulley is not yet supported as the programme drive: drive `{}` must turn the head pulley",
                    d.name
                ),
                "not at the head pulley",
                "the programme drive (the one that runs the start) turns the head pulley, the loop's start; give the loop a drive at the head (`at = head`, the default)",
            ));
        }
        if d.start_delay.si > 0.0 {
            out.push(
                Diagnostic::error(
                    CODE_UNSUPPORTED,
                    format!(
                        "the programme drive `{}` cannot have a start delay: its start is the programme's t = 0",
                        d.name
                    ),
                )
                .with_primary(d.start_delay.span, "delay of the programme drive")
                .with_help("remove `start_delay` here, and delay the further drives instead"),
            );
        }
        if let Some(f) = &d.follows {
            out.push(
                Diagnostic::error(
                    CODE_UNSUPPORTED,
                    format!(
                        "the programme drive `{}` cannot follow another drive",
                        d.name
                    ),
                )
                .with_primary(f.span, "the programme drive is the master")
                .with_help(
                    "the programme drive controls the speed; let the further drives follow it",
                ),
            );
        }
    }
    let placed = s.drives_in_loop();
    for (k, p) in placed.iter().enumerate() {
        if let Some(earlier) = placed[..k].iter().find(|q| q.place == p.place) {
            out.push(
                unsupported(
                    p.drive,
                    format!(
                        "two drives at one pulley are not yet supported: drive `{}` turns the pulley drive `{}` turns",
                        p.drive.name, earlier.drive.name
                    ),
                    "a second drive on this pulley",
                    "give each drive its own pulley (a tandem drive: a second pulley in the loop with `at = PULLEY`), or merge the two into one drive",
                )
                .with_secondary(earlier.drive.span, "this drive turns it already"),
            );
        }
    }
    for p in &placed {
        if let DriveLocation::Pulley(element) = p.place {
            if let Some(BeltElement::Pulley(pulley)) = s.belt.elements.get(element) {
                if !pulley.mass.defaulted {
                    out.push(
                        Diagnostic::error(
                            CODE_UNSUPPORTED,
                            format!(
                                "the `mass` of pulley `{}` would be left out: drive `{}` turns it, and a driven pulley's inertia is its drive's",
                                pulley.name, p.drive.name
                            ),
                        )
                        .with_primary(pulley.mass.span, "mass of a driven pulley")
                        .with_secondary(p.drive.span, "the drive that turns it")
                        .with_help("remove `mass` here and give the drive's pulley block its `inertia` (about its shaft)"),
                    );
                }
            }
        }
    }
    let curve_start = matches!(s.start, conv_sema::scenario::Start::Curve(_));
    let programme_is_vfd = s
        .drives
        .get(head)
        .is_some_and(|d| matches!(d.motor, conv_sema::scenario::Motor::Vfd(_)));
    for d in &s.drives {
        if let (conv_sema::scenario::Motor::Vfd(v), Some(_)) = (&d.motor, &d.clutch) {
            if v.droop.si > 0.0 {
                out.push(
                    Diagnostic::error(
                        CODE_UNSUPPORTED,
                        format!(
                            "a VFD with droop behind a clutch is not yet supported: drive `{}`",
                            d.name
                        ),
                    )
                    .with_primary(v.droop.span, "droop behind a clutch")
                    .with_help(
                        "droop shares load between direct drives; remove `droop` or the clutch",
                    ),
                );
            }
        }
    }
    for (i, d) in s.drives.iter().enumerate() {
        if i == head {
            continue;
        }
        if d.clutch.is_some() || d.gearbox.is_some() {
            further_amt(s, head, d, out);
        }
        let is_vfd = matches!(d.motor, conv_sema::scenario::Motor::Vfd(_));
        // A VFD behind a clutch runs at its rated speed, as the programme
        // drive's does; the TCU's clutch performs the start.
        if is_vfd && !curve_start && d.clutch.is_none() {
            out.push(unsupported(
                d,
                format!(
                    "a further VFD drive needs a curve start: drive `{}` has no speed curve to follow in a segmented start",
                    d.name
                ),
                "VFD beside a segmented start",
                "start the belt on a curve (`start sine { ... }` and the like), or let this drive follow the programme drive's torque (`follows`) under a curve start",
            ));
        }
        if let Some(f) = &d.follows {
            let master = s.drives.get(f.master);
            if f.master != head {
                out.push(
                    Diagnostic::error(
                        CODE_UNSUPPORTED,
                        format!(
                            "drive `{}` follows `{}`, which is not the programme drive",
                            d.name,
                            master.map_or("?", |m| m.name.as_str())
                        ),
                    )
                    .with_primary(f.span, "not the programme drive")
                    .with_help("a follower follows the master that controls the speed: the programme drive at the head"),
                );
            }
            if !is_vfd || !programme_is_vfd {
                out.push(
                    Diagnostic::error(
                        CODE_UNSUPPORTED,
                        format!(
                            "master-follower sharing needs two VFDs: drive `{}` or its master has an induction motor on its Kloss curve",
                            d.name
                        ),
                    )
                    .with_primary(f.span, "torque following needs a VFD on both sides")
                    .with_help("give master and follower `motor vfd { ... }`, or remove `follows` and let the Kloss curve share the load"),
                );
            }
            if let conv_sema::scenario::Motor::Vfd(v) = &d.motor {
                if v.droop.si > 0.0 {
                    out.push(
                        Diagnostic::error(
                            CODE_UNSUPPORTED,
                            format!(
                                "drive `{}` follows a master's torque, so it has no speed loop for its `droop` to lower",
                                d.name
                            ),
                        )
                        .with_primary(v.droop.span, "droop of a follower")
                        .with_secondary(f.span, "follows the master's torque")
                        .with_help("remove `droop` (torque following shares the load by `torque_ratio`), or remove `follows` to share by droop"),
                    );
                }
            }
        }
    }
}

/// How far a further AMT drive's designed belt speed in a gear the
/// programme uses may lie from the programme drive's, as a fraction of it.
pub const DESIGNED_SPEED_TOLERANCE: f64 = 0.01;

/// What a further drive `d` with a clutch and an AMT needs: the one TCU
/// shifts every AMT drive at the programme's phase boundaries, so the
/// programme drive has a clutch and an AMT (a TCU) too; `d` has every gear
/// the programme engages, each giving the programme drive's designed belt
/// speed (the belt has one speed: with other overall ratios one clutch would
/// still slip, or brake the belt, when the other locks); its motor is of the
/// programme drive's kind (a locked VFD holds its rated speed, so a Kloss
/// motor's clutch beside it could not lock in the holds); and it starts with
/// the programme, its clutch commanded by the law, not following a master.
fn further_amt(
    s: &Scenario,
    head: usize,
    d: &conv_sema::scenario::Drive,
    out: &mut Vec<Diagnostic>,
) {
    let note = format!("inputs: {} drive(s)", s.drives.len());
    let Some(programme_drive) = s.drives.get(head) else {
        return;
    };
    if programme_drive.clutch.is_none() {
        out.push(
            Diagnostic::error(
                CODE_UNSUPPORTED,
                format!(
                    "drive `{}` has a clutch and an AMT, but the programme drive `{}` has none: no TCU shifts it",
                    d.name, programme_drive.name
                ),
            )
            .with_primary(d.span, "clutch and gearbox on a further drive")
            .with_secondary(programme_drive.span, "the programme drive, direct")
            .with_help("a further drive's clutch and AMT are shifted by the programme drive's TCU: give the programme drive a clutch and gearbox too, or drive this pulley directly (motor, reducer, pulley)")
            .with_note(note.clone()),
        );
        return;
    }
    // A VFD holds its rated speed once its clutch is locked, while an
    // induction motor runs at the speed its load gives it on its Kloss curve:
    // beside a locked VFD drive the belt runs at the designed speed, the
    // induction motor above it (its slip below the rated slip), and its
    // clutch slips through every hold instead of locking (the paper's
    // conveyor with a 200 kW Kloss head and a 100 kW VFD tail: about 1.3
    // rad/s of slip in the holds of gears 1 to 6), and once both are locked
    // the split is set by the VFD's speed loop, not by the motors' capacity.
    let kind = |m: &conv_sema::scenario::Motor| match m {
        conv_sema::scenario::Motor::Induction(i) => ("an induction motor", i.span),
        conv_sema::scenario::Motor::Vfd(v) => ("a VFD", v.span),
    };
    let (own_kind, own_span) = kind(&d.motor);
    let (master_kind, master_span) = kind(&programme_drive.motor);
    if own_kind != master_kind {
        out.push(
            Diagnostic::error(
                CODE_UNSUPPORTED,
                format!(
                    "drive `{}` has a clutch, an AMT and {own_kind}, but the programme drive `{}` has {master_kind}: the TCU shifts AMT drives of one motor kind",
                    d.name, programme_drive.name
                ),
            )
            .with_primary(own_span, own_kind)
            .with_secondary(master_span, master_kind)
            .with_help("give every AMT drive the same kind of motor (all `motor induction` or all `motor vfd`): a locked VFD holds its rated speed, so an induction motor's clutch beside it cannot lock in the holds and the start is not shared by the motors' capacity")
            .with_note(note.clone()),
        );
    }
    if let Some(f) = &d.follows {
        out.push(
            Diagnostic::error(
                CODE_UNSUPPORTED,
                format!(
                    "drive `{}` has a clutch and an AMT and cannot follow a master's torque: the TCU commands its clutch",
                    d.name
                ),
            )
            .with_primary(f.span, "follows behind a clutch")
            .with_help("remove `follows` (the TCU shares the start between the AMT drives by their motors' capacity), or remove the clutch and gearbox")
            .with_note(note.clone()),
        );
    }
    if d.start_delay.si > 0.0 {
        out.push(
            Diagnostic::error(
                CODE_UNSUPPORTED,
                format!(
                    "drive `{}` has a clutch and an AMT and cannot have a start delay: the TCU shifts it with the programme from t = 0",
                    d.name
                ),
            )
            .with_primary(d.start_delay.span, "delay of an AMT drive")
            .with_help("remove `start_delay`: its clutch stays open until the programme's first touch, which is its delayed start")
            .with_note(note.clone()),
        );
    }
    // Invalid parameters are reported by the schema's ranges, an
    // unplannable programme by `conv::design::programme`.
    let (Ok(own), Ok(master), Ok(programme)) = (
        DriveParams::from_scenario(d),
        DriveParams::from_scenario(programme_drive),
        Programme::from_scenario(s),
    ) else {
        return;
    };
    let gears_span = d.gearbox.as_ref().map_or(d.span, |g| g.gears_span);
    let mut reported = Vec::new();
    for step in &programme.steps {
        let gear = step.gear;
        if reported.contains(&gear) {
            continue;
        }
        reported.push(gear);
        if gear >= own.gearbox.ratios.len() {
            out.push(
                Diagnostic::error(
                    CODE_UNSUPPORTED,
                    format!(
                        "drive `{}` has {} gear(s), but the programme engages gear {}",
                        d.name,
                        own.gearbox.ratios.len(),
                        gear + 1
                    ),
                )
                .with_primary(gears_span, "its gear table")
                .with_help("give every AMT drive the gears the programme uses: the one TCU shifts them all together")
                .with_note(note.clone()),
            );
            break;
        }
        let wanted = master.designed_belt_speed(gear);
        let got = own.designed_belt_speed(gear);
        if (got - wanted).abs() > DESIGNED_SPEED_TOLERANCE * wanted.abs() {
            out.push(
                Diagnostic::error(
                    CODE_UNSUPPORTED,
                    format!(
                        "drive `{}` in gear {} drives the belt at {} m/s, the programme drive `{}` at {} m/s: the two clutches cannot both lock",
                        d.name,
                        gear + 1,
                        conv_units::sig(got, 4),
                        programme_drive.name,
                        conv_units::sig(wanted, 4)
                    ),
                )
                .with_primary(gears_span, "its gear table")
                .with_secondary(programme_drive.span, "the programme drive")
                .with_help(format!(
                    "the belt has one speed: give drive `{}` gear, reducer and pulley ratios whose designed speed n_rated r_d / (i_g i_r) is within {} % of the programme drive's in every gear the programme uses",
                    d.name,
                    DESIGNED_SPEED_TOLERANCE * 100.0
                ))
                .with_note(format!(
                    "inputs: gear {} ratio {} (programme drive {}), reducer {} ({}), pulley radius {} m ({} m)",
                    gear + 1,
                    conv_units::sig(own.gearbox.ratios[gear], 4),
                    conv_units::sig(master.gearbox.ratios[gear], 4),
                    conv_units::sig(own.reducer.ratio, 4),
                    conv_units::sig(master.reducer.ratio, 4),
                    conv_units::sig(own.pulley.radius, 4),
                    conv_units::sig(master.pulley.radius, 4)
                )),
            );
            break;
        }
    }
}

/// The bodies of the drive chain the model integrates must have inertia
/// wherever they can turn on their own: the AMT's input shaft and its output
/// side (gearbox output, reducer, pulley) each turn alone while no gear is
/// engaged; while the clutch slips in gear, the input shaft and output side
/// turn together; without a clutch motor and output side are one body.
fn drive_inertia(s: &Scenario, out: &mut Vec<Diagnostic>) {
    for d in &s.drives {
        chain_inertia(s, d, out);
    }
}

/// [`drive_inertia`] for one drive `d`.
fn chain_inertia(s: &Scenario, d: &conv_sema::scenario::Drive, out: &mut Vec<Diagnostic>) {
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

//! The checker's driver: scopes, field paths, and the typed lowering of every
//! block into the checked [`Scenario`]. It never stops at the first problem:
//! each block is lowered on its own, and the scenario is produced only when
//! nothing was wrong.

use crate::children::match_blocks;
use crate::codes;
use crate::eval::{builtins, Binding, Evaluator, Scope, Value};
use crate::fields::{self, show, Fields};
use crate::loader::Loaded;
use crate::merge::{merge, MBlock, MEntry, Templates};
use crate::scenario::*;
use crate::schema::{self, BlockSpec};
use crate::suggest;
use crate::timeline::{programme_drive, Timeline};
use conv_syntax::ast::{Expr, ExprKind, Item, PathSeg};
use conv_syntax::{Diagnostic, FileId, Span};
use conv_units::parse_unit;
use std::collections::HashMap;

mod engineering;
mod standard_expect;
use engineering::BeltContext;
mod load_cases;
pub use load_cases::LoadCase;

pub struct Lowered {
    pub scenario: Option<Scenario>,
    /// The file's load cases, each with its own scenario; empty when the
    /// file has no `load_case` (or had errors).
    pub load_cases: Vec<LoadCase>,
    pub diagnostics: Vec<Diagnostic>,
}

pub fn lower(loaded: &Loaded, root: FileId) -> Lowered {
    let mut diags = Vec::new();
    let (scopes, templates) = build_scopes(loaded, &mut diags);

    // Top-level blocks of the root file, with templates applied.
    let root_file = loaded.file(root);
    let blocks: Vec<MBlock> = root_file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Block(b) => Some(merge(b, root, &templates, &mut diags)),
            _ => None,
        })
        .collect();
    let matched = match_blocks(
        &mut diags,
        schema::TOP_LEVEL,
        blocks.iter(),
        None,
        !loaded.had_syntax_errors,
    );

    let mut field_paths = HashMap::new();
    for (spec, b) in &matched {
        index_fields(spec, b, &block_path(spec, b), &mut field_paths);
    }
    let is_unit = |name: &str| parse_unit(name).is_ok();
    let mut ev = Evaluator::new(&scopes, &field_paths, &is_unit);
    for (name, q) in builtins() {
        // Built-ins are in every scope unless a file defines the name itself.
        let _ = (name, q);
    }

    // Constants are checked even when unused, so a bad `let` is never silent.
    for item in &root_file.items {
        if let Item::Let(l) = item {
            ev.eval_def(&l.name.name, root, &l.value, l.span, l.value.span);
        }
    }

    let mut cx = Cx {
        case_inputs: None,
        ev,
        diags,
        sources: &loaded.sources,
        follows_names: Vec::new(),
    };
    let scenario = cx.scenario(&matched, loaded, root);
    let case_inputs = cx.case_inputs.take().flatten();
    let mut diagnostics = cx.diags;
    diagnostics.extend(cx.ev.diagnostics);
    let ok = !diagnostics.iter().any(|d| d.is_error())
        && !loaded.diagnostics.iter().any(|d| d.is_error());
    let scenario = if ok { scenario } else { None };
    let load_cases = match (&scenario, case_inputs) {
        (Some(base), Some(cases)) => load_cases::case_scenarios(base, cases),
        _ => Vec::new(),
    };
    Lowered {
        scenario,
        load_cases,
        diagnostics,
    }
}

/// The names and templates visible in every file of a compilation (the
/// language server resolves and evaluates with them too).
pub fn build_scopes(
    loaded: &Loaded,
    diags: &mut Vec<Diagnostic>,
) -> (HashMap<FileId, Scope>, Templates) {
    // Each file's own definitions first.
    let mut own_lets: HashMap<FileId, HashMap<String, Binding>> = HashMap::new();
    let mut own_templates: Templates = HashMap::new();
    for (id, _) in loaded.sources.files() {
        let mut lets = HashMap::new();
        let mut temps = HashMap::new();
        let mut first: HashMap<String, Span> = HashMap::new();
        for item in &loaded.file(id).items {
            let (name, span) = match item {
                Item::Let(l) => (&l.name, l.span),
                Item::Template(t) => (&t.name, t.span),
                _ => continue,
            };
            if let Some(prev) = first.get(&name.name) {
                diags.push(
                    Diagnostic::error(
                        codes::NAME_DUPLICATE,
                        format!("`{}` is defined twice", name.name),
                    )
                    .with_primary(name.span, "defined again here")
                    .with_secondary(*prev, "first defined here")
                    .with_help("rename one of them"),
                );
                continue;
            }
            if builtins().iter().any(|(b, _)| *b == name.name) || name.name == "end_of_start" {
                diags.push(
                    Diagnostic::error(
                        codes::NAME_DUPLICATE,
                        format!("`{}` is a built-in name", name.name),
                    )
                    .with_primary(name.span, "cannot be redefined")
                    .with_help("choose another name"),
                );
                continue;
            }
            first.insert(name.name.clone(), name.span);
            match item {
                Item::Let(l) => {
                    lets.insert(
                        l.name.name.clone(),
                        Binding::Let {
                            file: id,
                            expr: l.value.clone(),
                            span,
                        },
                    );
                }
                Item::Template(t) => {
                    temps.insert(t.name.name.clone(), (id, t.block.clone()));
                }
                _ => {}
            }
        }
        own_lets.insert(id, lets);
        own_templates.insert(id, temps);
    }
    let mut scopes = HashMap::new();
    let mut templates: Templates = HashMap::new();
    for (id, _) in loaded.sources.files() {
        let mut scope = Scope::default();
        for (name, q) in builtins() {
            scope.names.insert(name.to_string(), Binding::Builtin(q));
        }
        let mut temps = own_templates[&id].clone();
        for import in loaded.imports.get(&id).into_iter().flatten() {
            let lets = &own_lets[&import.from];
            let ts = &own_templates[&import.from];
            match &import.name {
                Some((name, span)) => {
                    if let Some(b) = lets.get(name) {
                        scope.names.insert(name.clone(), b.clone());
                    } else if let Some(t) = ts.get(name) {
                        temps.insert(name.clone(), t.clone());
                    } else {
                        let all: Vec<&str> =
                            lets.keys().chain(ts.keys()).map(String::as_str).collect();
                        diags.push(
                            Diagnostic::error(
                                codes::IMPORT_UNKNOWN_NAME,
                                format!(
                                    "`{}` has no `{name}`",
                                    loaded.sources.get(import.from).name
                                ),
                            )
                            .with_primary(*span, "not defined there")
                            .with_help(suggest::help_for(name, &all, "name")),
                        );
                    }
                }
                None => {
                    for (n, b) in lets {
                        scope.names.insert(n.clone(), b.clone());
                    }
                    for (n, t) in ts {
                        temps.insert(n.clone(), t.clone());
                    }
                }
            }
        }
        for (n, b) in &own_lets[&id] {
            scope.names.insert(n.clone(), b.clone());
        }
        scopes.insert(id, scope);
        templates.insert(id, temps);
    }
    (scopes, templates)
}

/// The dotted path other fields use to refer to a block's fields.
fn block_path(spec: &BlockSpec, b: &MBlock) -> String {
    match spec.label {
        schema::LabelRule::Name => b.first_label().unwrap_or_else(|| spec.kind.into()),
        _ => spec.kind.to_string(),
    }
}

fn index_fields(
    spec: &'static BlockSpec,
    b: &MBlock,
    path: &str,
    out: &mut HashMap<String, Binding>,
) {
    for e in &b.entries {
        match e {
            MEntry::Field(file, f)
                if spec.field(&f.name.name).is_some_and(|fs| {
                    !matches!(
                        fs.ty,
                        schema::FieldType::Location
                            | schema::FieldType::Segments
                            | schema::FieldType::Shaft
                            | schema::FieldType::Curve
                            | schema::FieldType::DriveName
                    )
                }) =>
            {
                out.entry(format!("{path}.{}", f.name.name))
                    .or_insert(Binding::Field {
                        file: *file,
                        expr: f.value.clone(),
                        span: f.span,
                    });
            }
            MEntry::Block(child) => {
                let Some(cspec) = spec.children.iter().find(|c| c.kind == child.kind.name) else {
                    continue;
                };
                if cspec.label == schema::LabelRule::Number {
                    continue;
                }
                let seg = match cspec.label {
                    schema::LabelRule::Name => child.first_label().unwrap_or_default(),
                    _ => cspec.kind.to_string(),
                };
                index_fields(cspec, child, &format!("{path}.{seg}"), out);
            }
            _ => {}
        }
    }
}

struct Cx<'a> {
    /// The file's `load_case` blocks as read by [`Cx::scenario`]; `Some(None)`
    /// when one of them had a problem.
    case_inputs: Option<Option<Vec<load_cases::CaseInput>>>,
    ev: Evaluator<'a>,
    diags: Vec<Diagnostic>,
    sources: &'a conv_syntax::SourceMap,
    /// `(follower, master, span)` of each `follows` field, resolved once
    /// every drive is lowered.
    follows_names: Vec<(String, String, Span)>,
}

impl Cx<'_> {
    fn read(&mut self, spec: &'static BlockSpec, b: &MBlock, path: &str) -> Fields {
        fields::read(&mut self.ev, spec, b, path)
    }

    fn children<'b>(
        &mut self,
        spec: &'static BlockSpec,
        b: &'b MBlock,
    ) -> Vec<(&'static BlockSpec, &'b MBlock)> {
        let title = fields::block_title(spec);
        match_blocks(
            &mut self.diags,
            spec.children,
            b.blocks(),
            Some((&title, b.header_span)),
            true,
        )
    }

    fn scenario(
        &mut self,
        matched: &[(&'static BlockSpec, &MBlock)],
        loaded: &Loaded,
        root: FileId,
    ) -> Option<Scenario> {
        fn of<'m, 'b>(
            matched: &'m [(&'static BlockSpec, &'b MBlock)],
            kind: &'static str,
        ) -> impl Iterator<Item = (&'static BlockSpec, &'b MBlock)> + 'm {
            matched.iter().filter(move |(s, _)| s.kind == kind).copied()
        }

        let meta = of(matched, "scenario").next().map(|(spec, b)| {
            let f = self.read(spec, b, "scenario");
            (
                b.first_label().unwrap_or_default(),
                f.text("title"),
                b.header_span,
            )
        });
        let belt = of(matched, "belt")
            .next()
            .and_then(|(spec, b)| self.belt(spec, b));
        let drives: Vec<Option<Drive>> = of(matched, "drive")
            .map(|(spec, b)| self.drive(spec, b, belt.as_ref()))
            .collect();
        self.check_drive_names(&of(matched, "drive").map(|(_, b)| b).collect::<Vec<_>>());
        let drives = self.resolve_follows(drives);
        let take_up = of(matched, "take_up")
            .next()
            .and_then(|(spec, b)| self.take_up(spec, b, belt.as_ref()));
        let start = of(matched, "start")
            .next()
            .and_then(|(spec, b)| self.start(spec, b));
        // The programme's timeline is planned once, here, by the function
        // the model's `Programme` uses too. It needs every drive (the
        // programme drive is chosen among them); when one failed to lower,
        // or the start did, that was reported where it failed and
        // `end_of_start` stays unknown. A programme that cannot be planned
        // is reported now, so that no scenario with it exists.
        let lowered_drives: Option<Vec<Drive>> = drives.iter().cloned().collect();
        self.ev.end_of_start = match (&start, &lowered_drives) {
            (Some(start), Some(lowered)) => {
                match Timeline::plan(start, programme_drive(lowered).map(|(_, d)| d)) {
                    Ok(timeline) => Some(timeline.end_of_start),
                    Err(problems) => {
                        self.diags.extend(problems);
                        None
                    }
                }
            }
            _ => None,
        };
        // The probes and the signals' owners come before the stop, whose
        // condition (`when { front.speed >= 4 m/s }`) names them as an
        // expectation does.
        let probes = self.probes(loaded, root, belt.as_ref());
        // Signals name drives by their block labels, so a drive that failed to
        // lower does not make its expectations look wrong as well.
        let drive_names: Vec<String> = of(matched, "drive")
            .map(|(_, b)| b.first_label().unwrap_or_default())
            .collect();
        let owners = SignalOwners {
            belt: belt.as_ref(),
            drives: drive_names,
            segments: belt
                .as_ref()
                .map(|b| {
                    b.elements
                        .iter()
                        .enumerate()
                        .filter(|(_, e)| matches!(e, BeltElement::Segment(_)))
                        .map(|(i, e)| (e.name().to_string(), i))
                        .collect()
                })
                .unwrap_or_default(),
            take_up_type: of(matched, "take_up")
                .next()
                .and_then(|(spec, _)| spec.type_name),
            has_stop: of(matched, "stop").next().is_some(),
            has_brake: of(matched, "stop").any(|(spec, _)| spec.type_name == Some("brake")),
            has_ramp: of(matched, "stop").any(|(spec, _)| spec.type_name == Some("ramp")),
        };
        // The stop may be written relative to the start's end
        // (`at = end_of_start + 30 s`), so it is read once that is known;
        // the timeline then judges it (`Timeline::with_stop`) with the start.
        let stop = of(matched, "stop").next().map(|(spec, b)| {
            self.ev.in_simulate = true;
            let stop = self.stop(spec, b, probes.as_deref().unwrap_or(&[]), &owners);
            self.ev.in_simulate = false;
            stop
        });
        if let (Some(Some(stop)), Some(start), Some(lowered)) = (&stop, &start, &lowered_drives) {
            if let Ok(timeline) = Timeline::plan(start, programme_drive(lowered).map(|(_, d)| d)) {
                if let Err(problems) = timeline.with_stop(Some(stop)) {
                    self.diags.extend(problems);
                }
            }
        }
        let simulate = of(matched, "simulate").next().and_then(|(spec, b)| {
            self.ev.in_simulate = true;
            let simulate = self.simulate(spec, b);
            self.ev.in_simulate = false;
            simulate
        });
        if let (Some(Some(stop)), Some(simulate)) = (&stop, &simulate) {
            self.diags
                .extend(crate::timeline::stop_beyond_run(stop, &simulate.until));
        }
        // A trip may be written from the start's end too
        // (`at = end_of_start + 20 s`); it is attached to its drive here,
        // once the drives, the stop and the run's end are known.
        let trips: Vec<(Option<String>, Span, Option<Trip>)> = of(matched, "trip")
            .map(|(spec, b)| {
                self.ev.in_simulate = true;
                let trip = self.trip(spec, b, probes.as_deref().unwrap_or(&[]), &owners);
                self.ev.in_simulate = false;
                trip
            })
            .collect();
        let mut lowered_drives = lowered_drives;
        if let Some(drives) = lowered_drives.as_mut() {
            let ok = self.attach_trips(
                drives,
                trips,
                stop.as_ref().and_then(|s| s.as_ref()),
                simulate.as_ref(),
            );
            if !ok {
                lowered_drives = None;
            }
        }
        let limits = match of(matched, "limits").next() {
            Some((spec, b)) => self.limits(spec, b),
            None => self.limits_default(),
        };
        let drives_ok = lowered_drives;
        let expectations = self.expectations(
            of(matched, "expect").map(|(_, b)| b).collect(),
            &probes,
            &owners,
        );
        let cases = self.load_cases(
            of(matched, "load_case").collect(),
            belt.as_ref(),
            &probes,
            &owners,
        );
        self.case_inputs = Some(cases);

        let (name, title, span) = meta?;
        Some(Scenario {
            name,
            title,
            span,
            drives: drives_ok?,
            belt: belt?,
            take_up: take_up?,
            start: start?,
            // No stop block is no stop; one that failed to lower is none of
            // the scenario's (its problem was reported).
            stop: match stop {
                None => None,
                Some(stop) => Some(stop?),
            },
            simulate: simulate?,
            limits: limits?,
            probes: probes?,
            expectations: expectations?,
        })
    }

    fn check_drive_names(&mut self, blocks: &[&MBlock]) {
        let mut seen: HashMap<String, Span> = HashMap::new();
        for b in blocks {
            let Some(label) = b.labels.first() else {
                continue;
            };
            if let Some(first) = seen.get(&label.text()) {
                self.diags.push(
                    Diagnostic::error(
                        codes::NAME_DUPLICATE,
                        format!("two drives are named `{}`", label.text()),
                    )
                    .with_primary(label.span, "named again here")
                    .with_secondary(*first, "first named here")
                    .with_help("give each drive its own name"),
                );
            } else {
                seen.insert(label.text(), label.span);
            }
        }
    }

    /// Sets each follower's master index from the name `follows` gave; an
    /// unknown name is `conv::name::unknown` and the follower fails to lower.
    fn resolve_follows(&mut self, mut drives: Vec<Option<Drive>>) -> Vec<Option<Drive>> {
        let names: Vec<Option<String>> = drives
            .iter()
            .map(|d| d.as_ref().map(|d| d.name.clone()))
            .collect();
        for (follower, master, span) in std::mem::take(&mut self.follows_names) {
            let found = names
                .iter()
                .position(|n| n.as_deref() == Some(master.as_str()));
            for slot in drives.iter_mut() {
                let Some(d) = slot else { continue };
                if d.name != follower {
                    continue;
                }
                match (found, d.follows.as_mut()) {
                    (Some(index), Some(f)) => f.master = index,
                    _ => {
                        let known: Vec<&str> = names.iter().flatten().map(String::as_str).collect();
                        self.diags.push(
                            Diagnostic::error(
                                codes::NAME_UNKNOWN,
                                format!(
                                    "drive `{follower}` follows `{master}`, which is not a drive"
                                ),
                            )
                            .with_primary(span, "no drive of this name")
                            .with_help(format!(
                                "name the master drive; the drives are: {}",
                                known.join(", ")
                            )),
                        );
                        *slot = None;
                    }
                }
            }
        }
        drives
    }

    fn drive(
        &mut self,
        spec: &'static BlockSpec,
        b: &MBlock,
        belt: Option<&Belt>,
    ) -> Option<Drive> {
        let name = b.first_label().unwrap_or_default();
        let f = self.read(spec, b, &name);
        let children = self.children(spec, b);
        let mut motor = None;
        let mut clutch = None;
        let mut gearbox = None;
        let mut reducer = None;
        let mut flywheels = Vec::new();
        let mut holdback = None;
        let mut pulley = None;
        let mut ok = true;
        for (cspec, cb) in &children {
            let path = format!("{name}.{}", cspec.kind);
            let cf = self.read(cspec, cb, &path);
            match (cspec.kind, cspec.type_name) {
                ("motor", Some("induction")) => {
                    motor = (|| {
                        Some(Motor::Induction(InductionMotor {
                            span: cb.header_span,
                            synchronous_speed: cf.num("synchronous_speed")?,
                            rated_speed: cf.num("rated_speed")?,
                            breakdown_torque: cf.num("breakdown_torque")?,
                            critical_slip: cf.num("critical_slip")?,
                            rotor_inertia: cf.num("rotor_inertia")?,
                            rated_power: cf.num("rated_power"),
                        }))
                    })();
                    if let Some(Motor::Induction(m)) = &motor {
                        if m.rated_speed.si >= m.synchronous_speed.si {
                            self.diags.push(
                                Diagnostic::error(codes::RANGE_OUT_OF_RANGE, "an induction motor's rated speed must be below its synchronous speed")
                                    .with_primary(m.rated_speed.span, show(m.rated_speed.si, "rpm"))
                                    .with_secondary(m.synchronous_speed.span, format!("synchronous: {}", show(m.synchronous_speed.si, "rpm")))
                                    .with_help("an induction motor needs slip to make torque; check the two speeds"),
                            );
                            ok = false;
                        }
                    }
                }
                ("motor", _) => {
                    motor = (|| {
                        let max_torque = cf.num("max_torque")?;
                        let rated_speed = cf.num("rated_speed")?;
                        Some(Motor::Vfd(VfdMotor {
                            span: cb.header_span,
                            rated_speed,
                            rotor_inertia: cf.num("rotor_inertia")?,
                            // Full torque at a 10 % speed error: stiff enough to
                            // follow a start curve, soft enough not to chatter.
                            speed_gain: cf.num("speed_gain").unwrap_or(Val::default_at(
                                max_torque.si / (0.1 * rated_speed.si),
                                cb.header_span,
                            )),
                            integral_time: cf.num("integral_time")?,
                            droop: cf.num("droop")?,
                            max_torque,
                        }))
                    })();
                }
                ("clutch", Some("torque_controlled")) => {
                    clutch = cf.num("capacity").map(|capacity| Clutch::TorqueControlled {
                        span: cb.header_span,
                        capacity,
                    });
                }
                ("clutch", _) => {
                    clutch = (|| {
                        Some(Clutch::Dry(DryClutch {
                            span: cb.header_span,
                            facing_friction: cf.num("facing_friction")?,
                            k1: cf.num("k1")?,
                            k2: cf.num("k2")?,
                            k3: cf.num("k3")?,
                            touch_point: cf.num("touch_point")?,
                            max_travel: cf.num("max_travel")?,
                            actuator_time: cf.num("actuator_time")?,
                        }))
                    })();
                    if let Some(Clutch::Dry(c)) = &clutch {
                        if c.touch_point.si >= c.max_travel.si {
                            self.diags.push(
                                Diagnostic::error(
                                    codes::RANGE_OUT_OF_RANGE,
                                    "the touch point must lie before the full travel",
                                )
                                .with_primary(c.touch_point.span, show(c.touch_point.si, "mm"))
                                .with_secondary(c.max_travel.span, show(c.max_travel.si, "mm"))
                                .with_help(
                                    "torque begins at `touch_point` and is largest at `max_travel`",
                                ),
                            );
                            ok = false;
                        }
                    }
                }
                ("gearbox", _) => gearbox = self.gearbox(cspec, cb, &cf, &path),
                ("holdback", _) => {
                    holdback = Some(Holdback {
                        span: cb.header_span,
                        capacity: cf.num("capacity"),
                    })
                }
                ("flywheel", shaft) => match cf.num("inertia") {
                    Some(inertia) => flywheels.push(Flywheel {
                        span: cb.header_span,
                        shaft: if shaft == Some("motor") {
                            FlywheelShaft::Motor
                        } else {
                            FlywheelShaft::ReducerInput
                        },
                        inertia,
                    }),
                    None => ok = false,
                },
                ("reducer", _) => {
                    reducer = (|| {
                        Some(Reducer {
                            span: cb.header_span,
                            ratio: cf.num("ratio")?,
                            inertia: cf.num("inertia")?,
                            efficiency: cf.num("efficiency")?,
                        })
                    })()
                }
                ("pulley", _) => {
                    pulley = (|| {
                        Some(DrivePulley {
                            span: cb.header_span,
                            radius: cf.num("radius")?,
                            wrap: cf.num("wrap")?,
                            friction: cf.num("friction")?,
                            inertia: cf.num("inertia")?,
                            creep_speed: cf.num("creep_speed")?,
                        })
                    })()
                }
                _ => {}
            }
        }
        // The header of the child block of this kind, if there is one.
        let header_of = |k: &str| {
            children
                .iter()
                .find(|(s, _)| s.kind == k)
                .map(|(_, c)| c.header_span)
        };
        // An optional child that is written but failed to lower (its problem
        // is reported) must not leave a drive that looks as if it had none:
        // the programme would be planned against a drive without a gearbox.
        if (header_of("clutch").is_some() && clutch.is_none())
            || (header_of("gearbox").is_some() && gearbox.is_none())
        {
            ok = false;
        }
        if let (Some(span), None) = (header_of("clutch"), header_of("gearbox")) {
            self.diags.push(
                Diagnostic::error(codes::SCHEMA_MISSING_BLOCK, "a clutch needs a gearbox after it")
                    .with_primary(span, "this clutch drives nothing")
                    .with_help("add `gearbox amt { ... }` after the clutch, or remove the clutch for a direct drive"),
            );
            ok = false;
        }
        if let (Some(span), None) = (header_of("gearbox"), header_of("clutch")) {
            self.diags.push(
                Diagnostic::error(codes::SCHEMA_MISSING_BLOCK, "an AMT needs a clutch before it")
                    .with_primary(span, "nothing can interrupt power for the shifts")
                    .with_help("add `clutch torque_controlled { capacity = ... N*m }` (or `clutch dry`) between motor and gearbox"),
            );
            ok = false;
        }
        let at = match f.loc("at") {
            None => Some(DriveLocation::Head),
            // `at = head`: the head pulley is the loop's start, not a belt
            // element, so it has no entry in the loop to look up.
            Some(expr)
                if belt.is_some_and(|belt| belt.find("head").is_none())
                    && expr
                        .dotted()
                        .is_some_and(|p| p.len() == 1 && p[0].name == "head") =>
            {
                Some(DriveLocation::Head)
            }
            Some(expr) => belt.and_then(|belt| {
                let (element, _) = self.location(&expr, belt, true)?;
                Some(DriveLocation::Pulley(element))
            }),
        };
        // `follows = MASTER`: the master is looked up by name once every
        // drive is lowered (`resolve_follows`); the index is set there.
        let follows = match f.loc("follows") {
            None => None,
            Some(expr) => {
                let master = expr
                    .dotted()
                    .filter(|p| p.len() == 1)
                    .map(|p| p[0].name.clone());
                match master {
                    Some(master) => {
                        self.follows_names.push((name.clone(), master, expr.span));
                        Some(Follows {
                            master: usize::MAX,
                            span: expr.span,
                            torque_ratio: f.num("torque_ratio")?,
                        })
                    }
                    None => {
                        self.diags.push(
                            Diagnostic::error(
                                codes::SCHEMA_WRONG_KIND,
                                "`follows` expects the name of a drive",
                            )
                            .with_primary(expr.span, "not a drive name")
                            .with_help("write the master drive's name: `follows = head`"),
                        );
                        ok = false;
                        None
                    }
                }
            }
        };
        let start_delay = f.num("start_delay");
        if !ok {
            return None;
        }
        Some(Drive {
            name,
            span: b.header_span,
            start_delay: start_delay?,
            follows,
            flywheels,
            holdback,
            trip: None,
            at: at?,
            motor: motor?,
            clutch,
            gearbox,
            reducer: reducer?,
            pulley: pulley?,
        })
    }

    fn gearbox(
        &mut self,
        spec: &'static BlockSpec,
        b: &MBlock,
        f: &Fields,
        path: &str,
    ) -> Option<Gearbox> {
        let children = self.children(spec, b);
        let shift_block = children.iter().find(|(s, _)| s.kind == "shift");
        let sf = match shift_block {
            Some((sspec, sb)) => self.read(sspec, sb, &format!("{path}.shift")),
            None => {
                // No `shift` block: every phase takes the paper's default.
                let empty = MBlock {
                    file: b.file,
                    kind: b.kind.clone(),
                    labels: Vec::new(),
                    entries: Vec::new(),
                    span: b.span,
                    header_span: b.header_span,
                };
                self.read(&schema::SHIFT, &empty, &format!("{path}.shift"))
            }
        };
        let shift_span = shift_block
            .map(|(_, sb)| sb.header_span)
            .unwrap_or(b.header_span);
        let shift = (|| {
            Some(ShiftTiming {
                span: shift_span,
                release: sf.num("release")?,
                open: sf.num("open")?,
                neutral: sf.num("neutral")?,
                select: sf.num("select")?,
                engage_gear: sf.num("engage_gear")?,
                close_gap: sf.num("close_gap")?,
                touch: sf.num("touch")?,
            })
        })();
        let (gears, gears_span) = f.list("gears")?;
        if gears.is_empty() {
            self.diags.push(
                Diagnostic::error(codes::RANGE_OUT_OF_RANGE, "the gear table is empty")
                    .with_primary(gears_span, "no gears")
                    .with_help(
                        "list each gear's ratio, gear 1 first: `gears = [14.28, 10.62, ...]`",
                    ),
            );
            return None;
        }
        let mut ordered = true;
        for pair in gears.windows(2) {
            if pair[1].si >= pair[0].si {
                ordered = false;
                self.diags.push(
                    Diagnostic::error(codes::RANGE_GEAR_ORDER, "gear ratios must strictly decrease from gear 1 up")
                        .with_primary(pair[1].span, format!("{} is not below the gear before", conv_units::sig(pair[1].si, 4)))
                        .with_secondary(pair[0].span, "the gear before")
                        .with_help("list gear 1 (the largest ratio, slowest) first; each upshift lowers the ratio"),
                );
            }
        }
        if !ordered {
            return None;
        }
        Some(Gearbox {
            span: b.header_span,
            input_inertia: f.num("input_inertia")?,
            output_inertia: f.num("output_inertia")?,
            input_damping: f.num("input_damping")?,
            output_damping: f.num("output_damping")?,
            efficiency: f.num("efficiency")?,
            gears,
            gears_span,
            shift: shift?,
        })
    }

    fn belt(&mut self, spec: &'static BlockSpec, b: &MBlock) -> Option<Belt> {
        let f = self.read(spec, b, "belt");
        let children = self.children(spec, b);
        let mut elements = Vec::new();
        let mut ok = true;
        let mut class = None;
        // A class that failed to lower was reported where it failed; the
        // stiffness and damping it would have given are not missing too.
        let mut class_failed = false;
        let mut din22101 = None;
        for (cspec, cb) in &children {
            match cspec.kind {
                "class" => match self.belt_class(cspec, cb) {
                    Some(c) => class = Some(c),
                    None => {
                        ok = false;
                        class_failed = true;
                    }
                },
                "din22101" => match self.din22101(cspec, cb) {
                    Some(d) => din22101 = Some(d),
                    None => ok = false,
                },
                _ => {}
            }
        }
        let width = f.num("width");
        match (&class, width) {
            (Some(c), None) => {
                self.missing(
                    "a belt `class` needs the belt's `width`".into(),
                    c.span,
                    "class given here",
                    "add `width = ... mm` to the `belt` block",
                );
                ok = false;
            }
            (None, Some(_)) if class_failed => {}
            (None, Some(w)) => {
                self.missing(
                    "the belt's `width` is used only with a belt `class`".into(),
                    w.span,
                    "width given here",
                    "add `class steel_cord { ... }` (or `fabric`), e.g. `class steel_cord from st2000 { }` with `use std::belts::st2000`, or remove `width`",
                );
                ok = false;
            }
            _ => {}
        }
        let context = BeltContext {
            class_mass_per_metre: class
                .as_ref()
                .zip(width)
                .map(|(c, w)| (c.mass_per_metre(w.si), c.span)),
            speed: f.num("speed"),
            class_failed,
        };
        let mut names: HashMap<String, Span> = HashMap::new();
        for (cspec, cb) in &children {
            if matches!(cspec.kind, "class" | "din22101") {
                continue;
            }
            let name = cb.first_label().unwrap_or_default();
            let name_span = cb.labels.first().map(|l| l.span).unwrap_or(cb.header_span);
            if let Some(first) = names.get(&name) {
                self.diags.push(
                    Diagnostic::error(
                        codes::NAME_DUPLICATE,
                        format!("two belt elements are named `{name}`"),
                    )
                    .with_primary(name_span, "named again here")
                    .with_secondary(*first, "first named here")
                    .with_help("every segment and pulley of the loop needs its own name"),
                );
                ok = false;
                continue;
            }
            names.insert(name.clone(), name_span);
            let cf = self.read(cspec, cb, &format!("belt.{name}"));
            match cspec.kind {
                "segment" => match self.segment(&cf, name, cb, cspec, &context) {
                    Some(s) => elements.push(BeltElement::Segment(s)),
                    None => ok = false,
                },
                _ => match cf.num("mass") {
                    Some(mass) => elements.push(BeltElement::Pulley(LoopPulley {
                        name,
                        span: cb.header_span,
                        mass,
                    })),
                    None => ok = false,
                },
            }
        }
        if ok
            && !elements
                .iter()
                .any(|e| matches!(e, BeltElement::Segment(_)))
        {
            self.diags.push(
                Diagnostic::error(codes::SCHEMA_MISSING_BLOCK, "the belt has no segment")
                    .with_primary(b.header_span, "no `segment` here")
                    .with_help("add the strands in layout order from the head: `segment carry { ... }`, `pulley tail { ... }`, `segment return { ... }`"),
            );
            ok = false;
        }
        if ok {
            ok = self.belt_between_pulleys(&elements);
        }
        let mut stiffness = f.num("stiffness").zip(f.per("stiffness"));
        let mut damping = f.num("damping").zip(f.per("damping"));
        let mut stiffness_per = f.per("stiffness");
        let mut damping_per = f.per("damping");
        match (&class, width) {
            (Some(c), Some(w)) => {
                for name in ["stiffness", "damping"] {
                    if f.has(name) {
                        self.conflict(
                            ("class", c.span),
                            (name, f.span_of(name).unwrap_or(b.header_span)),
                            "the belt's class gives EA (modulus x width) and its damping (EA x relaxation time) per metre; remove the belt's `stiffness` and `damping`, or the class",
                        );
                        ok = false;
                    }
                }
                let axial = c.axial_stiffness(w.si);
                stiffness = Some((Val::new(axial, c.span), Per::Metre));
                // A damping ratio needs the belt's lowest mode: the ring
                // sets the elements' damping from it (`Belt::damping`).
                let damping_per_metre = match c.rheology {
                    Rheology::RelaxationTime(tau) => axial * tau.si,
                    Rheology::DampingRatio(_) => f64::NAN,
                };
                damping = Some((Val::new(damping_per_metre, c.span), Per::Metre));
                stiffness_per = Some(Per::Metre);
                damping_per = Some(Per::Metre);
            }
            _ if class_failed => {}
            _ => {
                for name in ["stiffness", "damping"] {
                    if !f.has(name) {
                        self.missing(
                            format!("the belt has no `{name}`"),
                            b.header_span,
                            &format!("no `{name}` here"),
                            "write it with its meaning (`per loop`, `per unit` or `per metre`), or give the belt a `class` and `width`",
                        );
                        ok = false;
                    }
                }
            }
        }
        for (name, per) in [("stiffness", stiffness_per), ("damping", damping_per)] {
            if per == Some(Per::Metre) {
                for e in &elements {
                    if let BeltElement::Segment(s) = e {
                        if s.length.is_none() {
                            self.diags.push(
                                Diagnostic::error(codes::SCHEMA_MISSING_FIELD, format!("`{name} ... per metre` needs every segment's `length`"))
                                    .with_primary(s.span, format!("`{}` has no length", s.name))
                                    .with_secondary(f.span_of(name).unwrap_or(b.header_span), "per metre")
                                    .with_help("add `length = ... m` to the segment, or give the value per loop or per unit"),
                            );
                            ok = false;
                        }
                    }
                }
            }
        }
        let resistance = f.num("resistance");
        if let Some(total) = resistance {
            self.check_resistance_shares(total, &elements, b);
        }
        if let Some(din) = &din22101 {
            ok &= self.check_din22101(din, resistance, &elements);
        }
        let breakaway = match (f.num("breakaway_factor"), f.num("breakaway_speed")) {
            (Some(factor), Some(speed)) => Some(Breakaway {
                span: factor.span,
                factor,
                speed,
            }),
            _ => None,
        };
        if let (Some(speed), false) = (
            context.speed,
            children.iter().any(|(_, cb)| {
                cb.entries
                    .iter()
                    .any(|e| matches!(e, MEntry::Field(_, field) if field.name.name == "capacity"))
            }),
        ) {
            self.diags.push(
                Diagnostic::error(
                    codes::SCHEMA_IGNORED_FIELD,
                    "the belt's `speed` is used only by a segment's `capacity`",
                )
                .with_primary(speed.span, "no segment gives a `capacity`")
                .with_help("give a segment `capacity = ... t/h`, or remove `speed`"),
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        let (stiffness, stiffness_per) = stiffness?;
        let (damping, damping_per) = damping?;
        Some(Belt {
            span: b.header_span,
            elements,
            stiffness: Spread {
                value: stiffness,
                per: stiffness_per,
            },
            damping: Spread {
                value: damping,
                per: damping_per,
            },
            resistance,
            resistance_smoothing: f.num("resistance_smoothing")?,
            slack_smoothing: f.num("slack_smoothing"),
            width,
            rated_strength: class
                .as_ref()
                .zip(width)
                .map(|(c, w)| Val::new(c.strength_per_width.si * w.si, c.span)),
            class,
            din22101,
            breakaway,
        })
    }

    /// Every loop pulley needs belt on both sides: the model joins
    /// neighbouring nodes by elements as long as the belt between them, and
    /// two pulleys with no segment between (or a pulley listed first or
    /// last, next to the head pulley) would be joined by a rigid element of
    /// no length. Returns false after reporting such a pulley.
    fn belt_between_pulleys(&mut self, elements: &[BeltElement]) -> bool {
        let mut ok = true;
        // Each pair of neighbours round the loop once: element i and the one
        // before it (the head pulley before the first), then the last element
        // and the head pulley after it.
        let pulley = |e: &BeltElement| match e {
            BeltElement::Pulley(p) => Some(p.span),
            BeltElement::Segment(_) => None,
        };
        for (i, e) in elements.iter().enumerate() {
            let Some(span) = pulley(e) else { continue };
            let before = match i.checked_sub(1).map(|j| &elements[j]) {
                None => Some(("the head pulley".to_string(), None)),
                Some(b) => pulley(b).map(|s| (format!("pulley `{}`", b.name()), Some(s))),
            };
            let after = (i + 1 == elements.len()).then(|| ("the head pulley".to_string(), None));
            for (neighbour, neighbour_span) in before.into_iter().chain(after) {
                let mut d = Diagnostic::error(
                    codes::SCHEMA_MISPLACED,
                    format!(
                        "pulley `{}` has no belt between it and {neighbour}",
                        e.name()
                    ),
                )
                .with_primary(span, "no segment on this side");
                if let Some(other) = neighbour_span {
                    d = d.with_secondary(other, "its neighbour in the loop");
                }
                self.diags.push(d.with_help(format!(
                    "every loop pulley sits between two segments; write the belt between `{}` and {neighbour} as a short `segment` with its own mass and `units`",
                    e.name()
                )));
                ok = false;
            }
        }
        ok
    }

    /// The belt's total resistance is shared by the segments that do not
    /// give their own (`ring::discretise`). When every segment gives its
    /// own, or their own add up to more than the total, the total (or part
    /// of it) would be silently ignored; that is an error instead.
    fn check_resistance_shares(&mut self, total: Val, elements: &[BeltElement], b: &MBlock) {
        let segments: Vec<&Segment> = elements
            .iter()
            .filter_map(|e| match e {
                BeltElement::Segment(s) => Some(s),
                BeltElement::Pulley(_) => None,
            })
            .collect();
        let own: Vec<Val> = segments.iter().filter_map(|s| s.resistance).collect();
        if own.is_empty() {
            return;
        }
        let sum: f64 = own.iter().map(|r| r.si).sum();
        let all_own = own.len() == segments.len();
        let agrees = (sum - total.si).abs() <= 1e-9 * total.si.abs().max(sum.abs());
        let message = if all_own && !agrees {
            format!(
                "the belt's `resistance` of {} has no effect: every segment gives its own, {} in all",
                show(total.si, "N"),
                show(sum, "N")
            )
        } else if !all_own && sum > total.si && !agrees {
            format!(
                "the segments' own resistances add up to {}, more than the belt's total of {}",
                show(sum, "N"),
                show(total.si, "N")
            )
        } else {
            return;
        };
        let mut d = Diagnostic::error(codes::SCHEMA_IGNORED_FIELD, message)
            .with_primary(total.span, "the belt's total");
        for r in &own {
            d = d.with_secondary(r.span, "a segment's own");
        }
        self.diags.push(
            d.with_secondary(b.header_span, "in this belt").with_help(
                "the total is shared by moving mass among the segments without their own: remove the total, or make it the sum of every segment's resistance",
            ),
        );
    }

    fn segment(
        &mut self,
        f: &Fields,
        name: String,
        b: &MBlock,
        spec: &'static BlockSpec,
        belt: &BeltContext,
    ) -> Option<Segment> {
        let length = f.num("length");
        let mut idlers = None;
        let mut idlers_ok = true;
        for (cspec, cb) in self.children(spec, b) {
            match self.idlers(cspec, cb, &format!("belt.{name}.idlers")) {
                Some(set) => idlers = Some(set),
                None => idlers_ok = false,
            }
        }
        let mut total = |field: &str| -> Option<Val> {
            let v = f.num(field)?;
            if f.form(field) == 0 {
                return Some(v);
            }
            match length {
                Some(l) => Some(Val {
                    si: v.si * l.si,
                    ..v
                }),
                None => {
                    self.diags.push(
                        Diagnostic::error(
                            codes::SCHEMA_MISSING_FIELD,
                            format!("a `{field}` per metre needs the segment's `length`"),
                        )
                        .with_primary(v.span, "given per metre")
                        .with_secondary(b.header_span, "this segment has no `length`")
                        .with_help("add `length = ... m`, or give the total in kg"),
                    );
                    None
                }
            }
        };
        let mass = f.has("mass").then(|| total("mass"));
        let load = total("load");
        let idler_mass = total("idler_mass");
        let mass = self.segment_belt_mass(f, mass, length, belt, b.header_span);
        let load = self.segment_load(f, load, length, belt, b.header_span);
        let idler_mass =
            self.segment_idler_mass(f, idler_mass, idlers.as_ref(), length, b.header_span);
        let lift = self.segment_lift(f, length);
        let (units, units_span) = f.count("units")?;
        if !idlers_ok {
            return None;
        }
        let load = load?;
        Some(Segment {
            name,
            span: b.header_span,
            mass: mass?,
            load_per_metre: length.filter(|l| l.si > 0.0).map(|l| load.si / l.si),
            load,
            idler_mass: idler_mass?,
            units: units as usize,
            units_span,
            length,
            lift: lift?,
            resistance: f.num("resistance"),
            idlers: idlers.map(Box::new),
            special_resistance: f.num("special_resistance")?,
            concave_radius: f.num("concave_radius").map(|r| r.si),
        })
    }

    /// `return.end`, `carry.start`, or a pulley name. With `pulley_only`, the
    /// place must be a pulley (a drive turns a pulley).
    fn location(&mut self, expr: &Expr, belt: &Belt, pulley_only: bool) -> Option<(usize, End)> {
        let names: Vec<&str> = belt.elements.iter().map(|e| e.name()).collect();
        let bad_form = |cx: &mut Self| {
            cx.diags.push(
                Diagnostic::error(codes::REF_UNKNOWN, "not a place in the belt loop")
                    .with_primary(
                        expr.span,
                        "expected `SEGMENT.start`, `SEGMENT.end` or a pulley name",
                    )
                    .with_help(format!(
                        "the loop has {}",
                        names
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )),
            );
            None
        };
        let Some(path) = expr.dotted() else {
            return bad_form(self);
        };
        let root = path[0];
        let element = self.belt_element(belt, root)?;
        let is_pulley = matches!(belt.elements[element], BeltElement::Pulley(_));
        match (path.len(), is_pulley, pulley_only) {
            (1, true, _) => Some((element, End::End)),
            (1, false, true) | (2, false, true) => {
                self.diags.push(
                    Diagnostic::error(
                        codes::REF_UNKNOWN,
                        format!("`{}` is a segment, not a pulley", root.name),
                    )
                    .with_primary(expr.span, "a drive turns a pulley")
                    .with_help("name a `pulley` of the belt, e.g. `at = tail`"),
                );
                None
            }
            (2, false, false) => match path[1].name.as_str() {
                "start" => Some((element, End::Start)),
                "end" => Some((element, End::End)),
                other => {
                    self.diags.push(
                        Diagnostic::error(
                            codes::REF_UNKNOWN,
                            format!("`{other}` is not an end of a segment"),
                        )
                        .with_primary(path[1].span, "expected `start` or `end`")
                        .with_help(suggest::help_for(
                            other,
                            &["start", "end"],
                            "end",
                        )),
                    );
                    None
                }
            },
            _ => bad_form(self),
        }
    }

    /// The index of the belt element `name` names, or a diagnostic with the
    /// closest name.
    fn belt_element(&mut self, belt: &Belt, name: &conv_syntax::ast::Ident) -> Option<usize> {
        let found = belt.find(&name.name);
        if found.is_none() {
            let names: Vec<&str> = belt.elements.iter().map(|e| e.name()).collect();
            self.diags.push(
                Diagnostic::error(
                    codes::REF_UNKNOWN,
                    format!("the belt has no element `{}`", name.name),
                )
                .with_primary(name.span, "not in the loop")
                .with_help(suggest::help_for(&name.name, &names, "belt element")),
            );
        }
        found
    }

    fn take_up(
        &mut self,
        spec: &'static BlockSpec,
        b: &MBlock,
        belt: Option<&Belt>,
    ) -> Option<TakeUp> {
        let f = self.read(spec, b, "take_up");
        let at = f.loc("at").and_then(|expr| {
            let belt = belt?;
            let (element, end) = self.location(&expr, belt, false)?;
            Some(Location {
                element,
                end,
                span: expr.span,
            })
        });
        match spec.type_name {
            Some("gravity") => Some(TakeUp::Gravity {
                span: b.header_span,
                force: f.num("force")?,
                mass: f.num("mass")?,
                travel: f.num("travel")?,
                at: at?,
            }),
            Some("winch") => Some(TakeUp::Winch {
                span: b.header_span,
                set_tension: f.num("set_tension")?,
                bandwidth: f.num("bandwidth")?,
                travel: f.num("travel")?,
                speed_limit: f.num("speed_limit")?,
                at: at?,
            }),
            _ => Some(TakeUp::Fixed {
                span: b.header_span,
                pretension: f.num("pretension")?,
                at: at?,
            }),
        }
    }

    fn start(&mut self, spec: &'static BlockSpec, b: &MBlock) -> Option<Start> {
        let f = self.read(spec, b, "start");
        let kind_span = b.labels.first().map(|l| l.span).unwrap_or(b.header_span);
        let kind = match spec.type_name {
            Some("segmented") => {
                let children = self.children(spec, b);
                let mut gears = Vec::new();
                let mut ok = true;
                for (gspec, gb) in children {
                    let number = match gb.labels.first().map(|l| &l.kind) {
                        Some(conv_syntax::ast::LabelKind::Int(n)) => *n as usize,
                        _ => 0,
                    };
                    let gf = self.read(gspec, gb, &format!("start.gear{number}"));
                    match (gf.num("ramp"), gf.num("hold")) {
                        (Some(ramp), Some(hold)) => gears.push(GearStep {
                            gear: number,
                            span: gb.header_span,
                            ramp,
                            hold,
                            a_max: gf.num("a_max"),
                        }),
                        _ => ok = false,
                    }
                }
                if ok && gears.is_empty() {
                    self.diags.push(
                        Diagnostic::error(codes::SCHEMA_MISSING_BLOCK, "a segmented start needs at least one gear")
                            .with_primary(b.header_span, "no `gear` here")
                            .with_help("add `gear 1 { ramp = 4 s  hold = 5 s }` and one block per further gear"),
                    );
                    ok = false;
                }
                if !ok {
                    return None;
                }
                return Some(Start::Segmented(Segmented {
                    span: b.header_span,
                    gears,
                    feedback_gain: f.num("feedback_gain")?,
                }));
            }
            Some("sine") => CurveKind::Sine,
            Some("triangular") => CurveKind::Triangular,
            Some("parabolic") => CurveKind::Parabolic,
            _ => CurveKind::Trapezoid {
                n: f.count("n").map(|(n, _)| n as u32)?,
            },
        };
        Some(Start::Curve(CurveStart {
            span: b.header_span,
            kind,
            kind_span,
            target_speed: f.num("target")?,
            time: f.num("time")?,
        }))
    }

    fn stop(
        &mut self,
        spec: &'static BlockSpec,
        b: &MBlock,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<Stop> {
        let f = self.read(spec, b, "stop");
        let when_blocks = self.children(spec, b);
        let trigger = self.trigger(
            &f,
            b,
            &format!("stop {}", spec.type_name.unwrap_or("")),
            when_blocks.first().map(|(_, w)| *w),
            probes,
            owners,
        );
        let kind_span = b.labels.first().map(|l| l.span).unwrap_or(b.header_span);
        let (kind, brake) = match spec.type_name {
            Some("brake") => (
                StopKind::Brake,
                Some(Brake {
                    on: self.shaft(&f, "on", Shaft::Pulley)?,
                    on_span: f.loc("on").map_or(b.header_span, |e| e.span),
                    torque: f.num("torque")?,
                    delay: f.num("delay")?,
                    ramp: f.num("ramp")?,
                }),
            ),
            _ => (StopKind::Coast, None),
        };
        let ramp = match spec.type_name {
            Some("ramp") => Some(self.stop_ramp(&f)?),
            _ => None,
        };
        let kind = if ramp.is_some() { StopKind::Ramp } else { kind };
        Some(Stop {
            span: b.header_span,
            kind,
            kind_span,
            trigger: trigger?,
            brake,
            ramp,
        })
    }

    /// A `stop ramp`'s curve: `curve` by name (an unknown one is a
    /// `conv::schema::wrong_kind` error listing the curves), its `n` (4 when
    /// not written; written for another curve than the trapezoid it would
    /// be ignored, so it is refused) and `time`.
    fn stop_ramp(&mut self, f: &Fields) -> Option<StopRamp> {
        let expr = f.loc("curve")?;
        let written = expr
            .dotted()
            .filter(|p| p.len() == 1)
            .map(|p| p[0].name.clone());
        let n = f.count("n");
        let curve = match written.as_deref() {
            Some("sine") => Some(CurveKind::Sine),
            Some("triangular") => Some(CurveKind::Triangular),
            Some("parabolic") => Some(CurveKind::Parabolic),
            Some("trapezoid") => Some(CurveKind::Trapezoid {
                n: n.map_or(4, |(n, _)| n.min(u64::from(u32::MAX)) as u32),
            }),
            _ => None,
        };
        let Some(curve) = curve else {
            self.diags.push(
                Diagnostic::error(
                    codes::SCHEMA_WRONG_KIND,
                    "`curve` expects a start curve's name",
                )
                .with_primary(expr.span, "not a curve")
                .with_help(format!("write one of {}", CurveKind::NAMES.join(", "))),
            );
            return None;
        };
        if let (Some((_, span)), false) = (n, matches!(curve, CurveKind::Trapezoid { .. })) {
            self.diags.push(
                Diagnostic::error(
                    codes::SCHEMA_WRONG_KIND,
                    format!(
                        "`n` is the trapezoid's N; the ramp's curve is `{}`",
                        curve.name()
                    ),
                )
                .with_primary(span, "only with `curve = trapezoid`")
                .with_secondary(expr.span, format!("curve = {}", curve.name()))
                .with_help("remove `n`, or use `curve = trapezoid`"),
            );
            return None;
        }
        Some(StopRamp {
            curve,
            curve_span: expr.span,
            time: f.num("time")?,
        })
    }

    /// When an event (a stop) happens: its `at`, or its `when` block's
    /// condition - exactly one of them (both: `conv::schema::conflict`;
    /// neither: `conv::schema::missing_field`).
    fn trigger(
        &mut self,
        f: &Fields,
        b: &MBlock,
        what: &str,
        when: Option<&MBlock>,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<Trigger> {
        let at_span = f.span_of("at");
        match (at_span, when) {
            (Some(at_span), Some(when)) => {
                self.diags.push(
                    Diagnostic::error(
                        codes::SCHEMA_CONFLICT,
                        format!("`at` and `when` both say when the {what} happens"),
                    )
                    .with_primary(when.header_span, "`when` here")
                    .with_secondary(at_span, "`at` here")
                    .with_help("keep one: `at = ...` for a time, `when { ... }` for a condition on the run (e.g. `when { front.speed >= 4 m/s }`)"),
                );
                None
            }
            (None, None) => {
                self.diags.push(
                    Diagnostic::error(
                        codes::SCHEMA_MISSING_FIELD,
                        format!("the {what} says neither `at` nor `when`"),
                    )
                    .with_primary(b.header_span, "no time and no condition")
                    .with_help("give its time, `at = 30 s`, or its condition, `when { front.speed >= 4 m/s }`"),
                );
                None
            }
            (Some(_), None) => Some(Trigger::At(f.num("at")?)),
            (None, Some(when)) => self.when_condition(when, probes, owners).map(Trigger::When),
        }
    }

    /// A `when` block's one comparison (`front.speed >= 4 m/s`): its signal
    /// resolved as an expectation's is (`Cx::signal`), its limit checked
    /// against the signal's dimension as an expectation's is
    /// (`Cx::expectation_limit`). Refused (`conv::expect::form`): no
    /// comparison or more than one, an aggregate, `==`, a tolerance;
    /// (`conv::expect::signal`): a signal that is no function of the state
    /// at one place (a strand, the whole belt, an acceleration).
    fn when_condition(
        &mut self,
        when: &MBlock,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<Condition> {
        let form = |cx: &mut Self, span: Span, message: &str, help: &str| {
            cx.diags.push(
                Diagnostic::error(codes::EXPECT_FORM, message.to_string())
                    .with_primary(span, "here")
                    .with_help(help.to_string()),
            );
            None
        };
        let mut comparisons = Vec::new();
        for e in &when.entries {
            match e {
                MEntry::Assert(file, a) => comparisons.push((*file, a)),
                MEntry::Field(_, f) => {
                    return form(
                        self,
                        f.span,
                        "`when` holds one comparison, not fields",
                        "write the condition as a comparison, `when { front.speed >= 4 m/s }`",
                    )
                }
                MEntry::Block(inner) => {
                    return form(
                        self,
                        inner.header_span,
                        "`when` holds one comparison, not blocks",
                        "write the condition as a comparison, `when { front.speed >= 4 m/s }`",
                    )
                }
            }
        }
        let (file, a) = match comparisons.as_slice() {
            [one] => *one,
            [] => {
                return form(
                    self,
                    when.header_span,
                    "`when` holds no comparison",
                    "write the condition, e.g. `when { front.speed >= 4 m/s }`",
                )
            }
            [_, second, ..] => {
                return form(
                    self,
                    second.1.span,
                    "`when` holds one comparison; this is a second",
                    "an event has one condition: keep one comparison",
                )
            }
        };
        let Some(path) = a.lhs.dotted().filter(|p| p.len() == 2) else {
            return form(
                self,
                a.lhs.span,
                "a condition compares a signal's present value, `OWNER.QUANTITY`, without an aggregate",
                "write e.g. `front.speed >= 4 m/s` (a probe's speed, position or tension, or a drive's belt_speed or output_speed)",
            );
        };
        if a.compare == conv_syntax::ast::Compare::Eq {
            return form(
                self,
                a.compare_span,
                "a condition is a crossing in one direction: `>=`, `>`, `<=` or `<`, not `==`",
                "write `>=` for the signal rising to the limit, `<=` for it falling to it",
            );
        }
        if let Some(t) = &a.tolerance {
            return form(
                self,
                t.span,
                "a condition has no tolerance: the event happens where the signal crosses the limit",
                "remove the `+- ...`",
            );
        }
        let (owner, quantity) = (path[0], path[1]);
        let (signal, unit) = self.signal(owner, quantity, a.lhs.span, probes, owners)?;
        let watched = match signal {
            Signal::Probe { probe, quantity: q }
                if schema::CONDITION_PROBE_QUANTITIES.contains(&quantity.name.as_str()) =>
            {
                Some(ConditionSignal::Probe { probe, quantity: q })
            }
            Signal::Drive { drive, quantity: q }
                if schema::CONDITION_DRIVE_QUANTITIES.contains(&quantity.name.as_str()) =>
            {
                Some(ConditionSignal::Drive { drive, quantity: q })
            }
            _ => None,
        };
        let Some(watched) = watched else {
            let mut allowed: Vec<String> = schema::CONDITION_PROBE_QUANTITIES
                .iter()
                .map(|q| format!("PROBE.{q}"))
                .collect();
            allowed.extend(
                schema::CONDITION_DRIVE_QUANTITIES
                    .iter()
                    .map(|q| format!("DRIVE.{q}")),
            );
            self.diags.push(
                Diagnostic::error(
                    codes::EXPECT_SIGNAL,
                    format!(
                        "`{}.{}` cannot trigger an event",
                        owner.name, quantity.name
                    ),
                )
                .with_primary(a.lhs.span, "not a condition's signal")
                .with_help(format!(
                    "a condition watches one place's state, which the solver's root finding locates: {}",
                    allowed.join(", ")
                )),
            );
            return None;
        };
        let name = format!("{}.{}", owner.name, quantity.name);
        let e = self.expectation_limit(file, a, Aggregate::Value, signal, unit, &name)?;
        let condition = Condition {
            span: a.span,
            text: e.text,
            signal: watched,
            compare: a.compare,
            value: e.value,
        };
        // A belt place's speed and position are 0 at the run's start, the
        // belt at rest. A rising condition that holds there (`front.speed
        // >= 0 m/s`) would fire at t = 0, where there is no motion to stop
        // (the timeline refuses a stop at t = 0 for the same reason), or
        // only after the belt ran back below it. A falling one that holds
        // there (`front.speed <= 1.2 m/s`) is a crossing still to come: it
        // fires where the signal falls to the limit after having risen
        // above it (a shift's dip, a trip), as the root function does.
        let at_rest = match watched {
            ConditionSignal::Probe { quantity, .. } => quantity != ProbeQuantity::Tension,
            ConditionSignal::Drive { .. } => true,
        };
        let limit = condition.value.si;
        let holds_at_rest = match condition.compare {
            conv_syntax::ast::Compare::Ge => limit <= 0.0,
            conv_syntax::ast::Compare::Gt => limit < 0.0,
            _ => false,
        };
        if at_rest && holds_at_rest {
            self.diags.push(
                Diagnostic::error(
                    codes::DESIGN_PROGRAMME,
                    format!(
                        "the condition `{}` holds at the run's start, with the belt at rest",
                        condition.text
                    ),
                )
                .with_primary(a.span, format!("`{name}` is 0 at rest"))
                .with_help("a condition fires when the signal crosses the limit in the written direction: during the start a speed rises to a positive limit (`front.speed >= 4 m/s`)"),
            );
            return None;
        }
        Some(condition)
    }

    /// A `trip` block: the drive's name as written (with its span) and the
    /// trip's times; `None` for the trip when a field failed.
    fn trip(
        &mut self,
        spec: &'static BlockSpec,
        b: &MBlock,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> (Option<String>, Span, Option<Trip>) {
        let f = self.read(spec, b, "trip");
        let (name, name_span) = match f.loc("drive") {
            None => (None, b.header_span),
            Some(expr) => {
                let name = expr
                    .dotted()
                    .filter(|p| p.len() == 1)
                    .map(|p| p[0].name.clone());
                if name.is_none() {
                    self.diags.push(
                        Diagnostic::error(
                            codes::SCHEMA_WRONG_KIND,
                            "`drive` expects the name of a drive",
                        )
                        .with_primary(expr.span, "not a drive name")
                        .with_help("write the tripping drive's name: `drive = tail`"),
                    );
                }
                (name, expr.span)
            }
        };
        let when_blocks = self.children(spec, b);
        let trigger = self.trigger(
            &f,
            b,
            "trip",
            when_blocks.first().map(|(_, w)| *w),
            probes,
            owners,
        );
        let trip = (|| {
            Some(Trip {
                span: b.header_span,
                trigger: trigger?,
                time_constant: f.num("time_constant")?,
            })
        })();
        (name, name_span, trip)
    }

    /// Attaches each trip to the drive it names. Refused (false): a name that
    /// is no drive (`conv::name::unknown`), and as programmes the model
    /// cannot run as written (`conv::design::programme`): a trip of the only
    /// drive (that is a stop), a second trip of one drive, a trip not before
    /// the run's end or the stop (the stop turns every motor off, so the trip
    /// would be silently ignored).
    fn attach_trips(
        &mut self,
        drives: &mut [Drive],
        trips: Vec<(Option<String>, Span, Option<Trip>)>,
        stop: Option<&Stop>,
        simulate: Option<&Simulate>,
    ) -> bool {
        let mut ok = true;
        let names: Vec<String> = drives.iter().map(|d| d.name.clone()).collect();
        for (name, name_span, trip) in trips {
            let Some(name) = name else {
                ok = false;
                continue;
            };
            let Some(index) = names.iter().position(|n| *n == name) else {
                self.diags.push(
                    Diagnostic::error(
                        codes::NAME_UNKNOWN,
                        format!("the trip names `{name}`, which is not a drive"),
                    )
                    .with_primary(name_span, "no drive of this name")
                    .with_help(format!(
                        "name the drive that trips; the drives are: {}",
                        names.join(", ")
                    )),
                );
                ok = false;
                continue;
            };
            let Some(trip) = trip else {
                ok = false;
                continue;
            };
            if drives.len() == 1 {
                self.diags.push(
                    Diagnostic::error(
                        codes::DESIGN_PROGRAMME,
                        format!("`{name}` is the only drive: a trip of it is a stop"),
                    )
                    .with_primary(name_span, "the scenario's only drive")
                    .with_help(format!(
                        "write the loss of its torque as a stop, `stop coast {{ {} }}`; a trip is for one drive of several, the others going on",
                        match (trip.at(), trip.trigger.condition()) {
                            (Some(at), _) => format!("at = {}", crate::timeline::secs(at.si)),
                            (None, Some(c)) => format!("when {{ {} }}", c.text),
                            (None, None) => "at = ...".to_string(),
                        }
                    )),
                );
                ok = false;
                continue;
            }
            if let Some(earlier) = &drives[index].trip {
                self.diags.push(
                    Diagnostic::error(
                        codes::DESIGN_PROGRAMME,
                        format!("drive `{name}` trips twice"),
                    )
                    .with_primary(name_span, "a second trip of this drive")
                    .with_secondary(earlier.span, "its first trip")
                    .with_help("a tripped drive stays off; keep one trip per drive"),
                );
                ok = false;
                continue;
            }
            // The trip must come before every later end of the motors'
            // torque: the stop (every motor off) and the run's end.
            let ends = [
                // A stop on a condition has no time yet: whether the trip
                // comes before it is judged by the run (a verdict).
                stop.and_then(Stop::at).map(|at| {
                    (
                        at,
                        "the stop",
                        "the stop turns every motor off here",
                        "trip the drive before the stop, or leave the trip out: at the stop every motor is off anyway",
                    )
                }),
                simulate.map(|simulate| {
                    (
                        &simulate.until,
                        "the run ends",
                        "the run ends here",
                        "end the run well after the trip, so that the belt settles on the remaining drives (e.g. `until = end_of_start + 120 s`)",
                    )
                }),
            ];
            // A trip on a condition has no time yet: the run judges it
            // (it fires before the stop, or fails a verdict).
            let late = trip.at().and_then(|at| {
                ends.into_iter()
                    .flatten()
                    .find(|(end, ..)| at.si >= end.si)
                    .map(|end| (at, end))
            });
            if let Some((at, (end, what, label, help))) = late {
                self.diags.push(
                    Diagnostic::error(
                        codes::DESIGN_PROGRAMME,
                        format!(
                            "the trip of `{name}` at {} is not before {what} at {}",
                            crate::timeline::secs(at.si),
                            crate::timeline::secs(end.si)
                        ),
                    )
                    .with_primary(at.span, "the trip")
                    .with_secondary(end.span, label)
                    .with_help(help),
                );
                ok = false;
                continue;
            }
            drives[index].trip = Some(trip);
        }
        ok
    }

    /// A shaft field (`on = motor`), `default` when not written; an unknown
    /// name is a `conv::schema::wrong_kind` error listing the shafts.
    fn shaft(&mut self, f: &Fields, name: &str, default: Shaft) -> Option<Shaft> {
        let Some(expr) = f.loc(name) else {
            return Some(default);
        };
        let written = expr
            .dotted()
            .filter(|p| p.len() == 1)
            .map(|p| p[0].name.clone());
        if let Some(shaft) = written.as_deref().and_then(Shaft::from_name) {
            return Some(shaft);
        }
        let names: Vec<&str> = Shaft::ALL.iter().map(|s| s.name()).collect();
        self.diags.push(
            Diagnostic::error(
                codes::SCHEMA_WRONG_KIND,
                format!("`{name}` expects a shaft of the drive"),
            )
            .with_primary(expr.span, "not a shaft")
            .with_help(format!("write one of {}", names.join(", "))),
        );
        None
    }

    fn simulate(&mut self, spec: &'static BlockSpec, b: &MBlock) -> Option<Simulate> {
        let f = self.read(spec, b, "simulate");
        Some(Simulate {
            span: b.header_span,
            until: f.num("until")?,
            output_every: f.num("output_every")?,
            rtol: f.num("rtol")?,
            atol: f.num("atol")?,
            max_step: f.num("max_step")?,
        })
    }

    fn limits(&mut self, spec: &'static BlockSpec, b: &MBlock) -> Option<Limits> {
        let f = self.read(spec, b, "limits");
        Some(Limits {
            max_acceleration: f.num("max_acceleration")?,
            min_slip_margin: f.num("min_slip_margin")?,
            min_ramp_periods: f.num("min_ramp_periods")?,
            max_drag_fraction: f.num("max_drag_fraction")?,
            max_carry_slack_time: f.num("max_carry_slack_time")?,
            max_take_up_stop_force: f.num("max_take_up_stop_force")?,
            min_safety_factor: f.num("min_safety_factor"),
            min_safety_factor_start: f.num("min_safety_factor_start"),
            max_sag_ratio: f.num("max_sag_ratio")?,
            max_sag_ratio_start: f.num("max_sag_ratio_start")?,
        })
    }

    fn limits_default(&mut self) -> Option<Limits> {
        let d = |name: &str| match schema::LIMITS.field(name).map(|f| f.default) {
            Some(schema::Default::Value(v, _)) => Val::default_at(v, Span::default()),
            _ => Val::default_at(0.0, Span::default()),
        };
        Some(Limits {
            max_acceleration: d("max_acceleration"),
            min_slip_margin: d("min_slip_margin"),
            min_ramp_periods: d("min_ramp_periods"),
            max_drag_fraction: d("max_drag_fraction"),
            max_carry_slack_time: d("max_carry_slack_time"),
            max_take_up_stop_force: d("max_take_up_stop_force"),
            min_safety_factor: None,
            min_safety_factor_start: None,
            max_sag_ratio: d("max_sag_ratio"),
            max_sag_ratio_start: d("max_sag_ratio_start"),
        })
    }

    fn probes(&mut self, loaded: &Loaded, root: FileId, belt: Option<&Belt>) -> Option<Vec<Probe>> {
        let mut out = Vec::new();
        let mut ok = true;
        let mut seen: HashMap<String, Span> = HashMap::new();
        for item in &loaded.file(root).items {
            let Item::Probe(p) = item else { continue };
            if let Some(first) = seen.get(&p.name.name) {
                self.diags.push(
                    Diagnostic::error(
                        codes::NAME_DUPLICATE,
                        format!("two probes are named `{}`", p.name.name),
                    )
                    .with_primary(p.name.span, "named again here")
                    .with_secondary(*first, "first named here")
                    .with_help("give each probe its own name"),
                );
                ok = false;
                continue;
            }
            seen.insert(p.name.name.clone(), p.name.span);
            let Some(belt) = belt else {
                ok = false;
                continue;
            };
            match self.probe_target(&p.target, belt) {
                Some(target) => out.push(Probe {
                    name: p.name.name.clone(),
                    span: p.span,
                    target,
                }),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn probe_target(&mut self, expr: &Expr, belt: &Belt) -> Option<ProbeTarget> {
        let form_help = "a probe names a belt unit, `SEGMENT.unit[N]` (1 is the unit nearest the head), or a pulley";
        let ExprKind::Path { root, rest } = &expr.peeled().kind else {
            self.diags.push(
                Diagnostic::error(codes::REF_UNKNOWN, "a probe must name a place on the belt")
                    .with_primary(expr.span, "not a belt place")
                    .with_help(form_help),
            );
            return None;
        };
        let element = self.belt_element(belt, root)?;
        match (&belt.elements[element], rest.as_slice()) {
            (BeltElement::Pulley(_), []) => Some(ProbeTarget::Pulley { element }),
            (BeltElement::Segment(seg), [PathSeg::Member(m), PathSeg::Index(i)])
                if m.name == "unit" =>
            {
                let unit = match self.ev.eval(FileId(0), i) {
                    Some(Value::Num(q))
                        if q.dim.is_dimensionless() && q.value.fract() == 0.0 && q.value >= 1.0 =>
                    {
                        q.value as usize
                    }
                    Some(_) => {
                        self.diags.push(
                            Diagnostic::error(
                                codes::REF_INDEX,
                                "a unit index is a whole number from 1",
                            )
                            .with_primary(i.span, "not a unit number")
                            .with_help(format!("`{}` has units 1 to {}", seg.name, seg.units)),
                        );
                        return None;
                    }
                    None => return None,
                };
                if unit > seg.units {
                    self.diags.push(
                        Diagnostic::error(
                            codes::REF_INDEX,
                            format!(
                                "`{}` has {} units; unit[{unit}] does not exist",
                                seg.name, seg.units
                            ),
                        )
                        .with_primary(i.span, format!("at most {}", seg.units))
                        .with_secondary(seg.units_span, "the unit count")
                        .with_help("units are numbered from 1, nearest the head"),
                    );
                    return None;
                }
                Some(ProbeTarget::Unit { element, unit })
            }
            _ => {
                self.diags.push(
                    Diagnostic::error(codes::REF_UNKNOWN, "not a probe place")
                        .with_primary(expr.span, "expected `SEGMENT.unit[N]` or a pulley name")
                        .with_help(form_help),
                );
                None
            }
        }
    }

    fn expectations(
        &mut self,
        blocks: Vec<&MBlock>,
        probes: &Option<Vec<Probe>>,
        owners: &SignalOwners,
    ) -> Option<Vec<Expectation>> {
        let mut out = Vec::new();
        let mut ok = true;
        for b in blocks {
            for e in &b.entries {
                match e {
                    MEntry::Assert(file, a) => {
                        match self.expectation(*file, a, probes.as_deref().unwrap_or(&[]), owners) {
                            Some(x) => out.push(x),
                            None => ok = false,
                        }
                    }
                    MEntry::Field(_, f) => {
                        self.diags.push(
                            Diagnostic::error(
                                codes::EXPECT_FORM,
                                "`expect` holds comparisons, not fields",
                            )
                            .with_primary(f.span, "a field")
                            .with_help(
                                "write a comparison such as `max_abs(front.acceleration) <= 0.3 m/s^2`",
                            ),
                        );
                        ok = false;
                    }
                    MEntry::Block(inner) => {
                        self.diags.push(
                            Diagnostic::error(codes::SCHEMA_UNKNOWN_BLOCK, "`expect` holds comparisons, not blocks")
                                .with_primary(inner.header_span, "a block")
                                .with_help("write a comparison such as `final(front.speed) == 4.32 m/s +- 1 %`"),
                        );
                        ok = false;
                    }
                }
            }
        }
        // Comparisons outside `expect` are reported where they stand.
        (ok && probes.is_some()).then_some(out)
    }

    fn expectation(
        &mut self,
        file: FileId,
        a: &conv_syntax::ast::Assertion,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<Expectation> {
        let form = |cx: &mut Self, span: Span| {
            cx.diags.push(
                Diagnostic::error(codes::EXPECT_FORM, "an expectation starts with `max`, `min`, `max_abs` or `final` of a signal")
                    .with_primary(span, "expected e.g. `max_abs(front.acceleration)`")
                    .with_help("signals are PROBE.speed|acceleration|jerk|tension|position, belt.QUANTITY (over every probe), SEGMENT.QUANTITY (over the whole strand), take_up.position, or DRIVE.slip_margin, DRIVE.tight_tension, ..."),
            );
            None
        };
        if !matches!(a.lhs.peeled().kind, ExprKind::Call { .. }) {
            return self.standard_expectation(file, a, probes, owners);
        }
        let ExprKind::Call { func, args } = &a.lhs.peeled().kind else {
            return form(self, a.lhs.span);
        };
        let aggregate = match func.name.as_str() {
            "max" => Aggregate::Max,
            "min" => Aggregate::Min,
            "max_abs" => Aggregate::MaxAbs,
            "final" => Aggregate::Final,
            other => {
                self.diags.push(
                    Diagnostic::error(codes::EXPECT_FORM, format!("unknown aggregate `{other}`"))
                        .with_primary(func.span, "not an aggregate")
                        .with_help(suggest::help_for(other, schema::AGGREGATES, "aggregate")),
                );
                return None;
            }
        };
        if args.len() != 1 {
            return form(self, a.lhs.span);
        }
        let Some(path) = args[0].dotted() else {
            return form(self, args[0].span);
        };
        if path.len() != 2 {
            return form(self, args[0].span);
        }
        let (owner, quantity) = (path[0], path[1]);
        let (signal, unit) = self.signal(owner, quantity, args[0].span, probes, owners)?;
        let name = format!("{}.{}", owner.name, quantity.name);
        self.expectation_limit(file, a, aggregate, signal, unit, &name)
    }

    /// The recorded signal `OWNER.QUANTITY` (written at `span`) and its SI
    /// unit: the one resolution of a signal's name, which expectations and
    /// events' conditions share. Unknown owners and quantities are
    /// `conv::expect::signal` with suggestions.
    fn signal(
        &mut self,
        owner: &conv_syntax::ast::Ident,
        quantity: &conv_syntax::ast::Ident,
        span: Span,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<(Signal, &'static str)> {
        let drives = &owners.drives;
        let probe_names: Vec<&str> = probes.iter().map(|p| p.name.as_str()).collect();
        let drive_names: Vec<&str> = drives.iter().map(String::as_str).collect();
        let pick = |list: &[(&'static str, &'static str)], q: &str| {
            list.iter().find(|(n, _)| *n == q).copied()
        };
        let resolved = if let Some(i) = probes.iter().position(|p| p.name == owner.name) {
            let Some((_, unit)) = pick(schema::PROBE_QUANTITIES, &quantity.name) else {
                return self.unknown_quantity(quantity, schema::PROBE_QUANTITIES);
            };
            (
                Signal::Probe {
                    probe: i,
                    quantity: probe_quantity(&quantity.name),
                },
                unit,
            )
        } else if owner.name == "belt" {
            let Some((_, unit)) = pick(schema::PROBE_QUANTITIES, &quantity.name) else {
                return self.unknown_quantity(quantity, schema::PROBE_QUANTITIES);
            };
            (Signal::Belt(probe_quantity(&quantity.name)), unit)
        } else if owner.name == "take_up" {
            let Some((_, unit)) = pick(schema::TAKE_UP_QUANTITIES, &quantity.name) else {
                return self.unknown_quantity(quantity, schema::TAKE_UP_QUANTITIES);
            };
            if !matches!(owners.take_up_type, Some("gravity" | "winch")) {
                self.diags.push(
                    Diagnostic::error(
                        codes::EXPECT_SIGNAL,
                        format!("`take_up.{}` is recorded for a gravity or winch take-up only", quantity.name),
                    )
                    .with_primary(span, "not recorded")
                    .with_help("a fixed take-up does not move; judge the belt tension at it with a probe instead"),
                );
                return None;
            }
            let quantity = if quantity.name == "stop_force" {
                TakeUpQuantity::StopForce
            } else {
                TakeUpQuantity::Position
            };
            (Signal::TakeUp(quantity), unit)
        } else if let Some(i) = drives.iter().position(|d| *d == owner.name) {
            let Some((_, unit)) = pick(schema::DRIVE_QUANTITIES, &quantity.name) else {
                return self.unknown_quantity(quantity, schema::DRIVE_QUANTITIES);
            };
            (
                Signal::Drive {
                    drive: i,
                    quantity: drive_quantity(&quantity.name),
                },
                unit,
            )
        } else if let Some((_, element)) = owners.segments.iter().find(|(n, _)| *n == owner.name) {
            let Some((_, unit)) = pick(schema::PROBE_QUANTITIES, &quantity.name) else {
                return self.unknown_quantity(quantity, schema::PROBE_QUANTITIES);
            };
            (
                Signal::Strand {
                    element: *element,
                    quantity: probe_quantity(&quantity.name),
                },
                unit,
            )
        } else {
            let mut all = probe_names.clone();
            all.extend(drive_names.iter().copied());
            all.extend(owners.segments.iter().map(|(n, _)| n.as_str()));
            all.push("belt");
            all.push("take_up");
            self.diags.push(
                Diagnostic::error(
                    codes::EXPECT_SIGNAL,
                    format!("`{}` is not a probe, a drive or a segment", owner.name),
                )
                .with_primary(owner.span, "unknown")
                .with_help(
                    match suggest::closest(&owner.name, all.iter().copied()) {
                        Some(c) => format!("did you mean `{c}`?"),
                        None => "declare a probe first: `probe front = carry.unit[1]`".to_string(),
                    },
                ),
            );
            return None;
        };
        Some(resolved)
    }

    /// A standard verdict's value compared without an aggregate
    /// (`safety_factor.start >= 5.4`, `lower/standard_expect.rs`).
    fn standard_expectation(
        &mut self,
        file: FileId,
        a: &conv_syntax::ast::Assertion,
        probes: &[Probe],
        owners: &SignalOwners,
    ) -> Option<Expectation> {
        let Some(path) = a.lhs.dotted().filter(|p| p.len() == 2) else {
            self.diags.push(
                Diagnostic::error(codes::EXPECT_FORM, "an expectation starts with `max`, `min`, `max_abs` or `final` of a signal, or names a standard verdict's value")
                    .with_primary(a.lhs.span, "expected e.g. `max_abs(front.acceleration)` or `safety_factor.start`")
                    .with_help("the standard verdicts' values are `safety_factor.start`, `safety_factor.steady`, `sag.SEGMENT`, `take_up.travel` and `motor.rms_torque`"),
            );
            return None;
        };
        let (owner, name) = (path[0], path[1]);
        // A recorded series' owner keeps its meaning: `front.speed` without
        // an aggregate is a missing aggregate, not an unknown standard value.
        let series_owner = probes.iter().any(|p| p.name == owner.name)
            || owners.drives.contains(&owner.name)
            || owners.segments.iter().any(|(n, _)| *n == owner.name)
            || owner.name == "belt"
            || (owner.name == "take_up"
                && schema::TAKE_UP_QUANTITIES
                    .iter()
                    .any(|(q, _)| *q == name.name));
        let context = standard_expect::StandardContext {
            belt: owners.belt,
            take_up_type: owners.take_up_type,
            has_stop: owners.has_stop,
            has_brake: owners.has_brake,
            has_ramp: owners.has_ramp,
        };
        let (value, unit) = self.standard_value(owner, name, a.lhs.span, series_owner, &context)?;
        let name = format!("{}.{}", owner.name, name.name);
        self.expectation_limit(
            file,
            a,
            Aggregate::Value,
            Signal::Standard(value),
            unit,
            &name,
        )
    }

    /// The limit and tolerance of an expectation on `signal` (unit `unit`,
    /// written `name`), checked against the signal's dimension.
    fn expectation_limit(
        &mut self,
        file: FileId,
        a: &conv_syntax::ast::Assertion,
        aggregate: Aggregate,
        signal: Signal,
        unit: &'static str,
        name: &str,
    ) -> Option<Expectation> {
        let expected = fields::dim_of(unit);
        let rhs = match self.ev.eval(file, &a.rhs)? {
            Value::Num(q) => q,
            other => {
                self.diags.push(
                    Diagnostic::error(
                        codes::SCHEMA_WRONG_KIND,
                        format!("a limit must be a number, found {}", other.kind_name()),
                    )
                    .with_primary(a.rhs.span, "not a number")
                    .with_help("compare with a quantity, e.g. `0.3 m/s^2`"),
                );
                return None;
            }
        };
        if rhs.dim != expected {
            fields::report_mismatch(&mut self.ev, name, &[unit], rhs.dim, a.rhs.span);
            return None;
        }
        let tolerance = match &a.tolerance {
            None => None,
            Some(t) => match self.ev.eval(file, t)? {
                Value::Num(q) if q.dim.is_dimensionless() => {
                    Some(Val::new((q.value * rhs.value).abs(), t.span))
                }
                Value::Num(q) if q.dim == expected => Some(Val::new(q.value.abs(), t.span)),
                Value::Num(q) => {
                    fields::report_mismatch(&mut self.ev, "tolerance", &[unit, "%"], q.dim, t.span);
                    return None;
                }
                _ => {
                    self.diags.push(
                        Diagnostic::error(codes::EXPECT_FORM, "a tolerance is a number")
                            .with_primary(t.span, "not a number")
                            .with_help(
                                "write the tolerance as a quantity or a percentage: `+- 1 %`",
                            ),
                    );
                    return None;
                }
            },
        };
        Some(Expectation {
            span: a.span,
            text: self
                .sources
                .text(a.span)
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" "),
            aggregate,
            signal,
            compare: a.compare,
            value: Val::new(rhs.value, a.rhs.span),
            tolerance,
        })
    }

    fn unknown_quantity<T>(
        &mut self,
        q: &conv_syntax::ast::Ident,
        list: &[(&str, &str)],
    ) -> Option<T> {
        let names: Vec<&str> = list.iter().map(|(n, _)| *n).collect();
        self.diags.push(
            Diagnostic::error(
                codes::EXPECT_SIGNAL,
                format!("no recorded quantity `{}`", q.name),
            )
            .with_primary(q.span, "not recorded")
            .with_help(suggest::help_for(&q.name, &names, "quantity")),
        );
        None
    }
}

/// What an expectation's signal may be owned by besides probes and `belt`.
struct SignalOwners<'a> {
    /// The lowered belt (for the standard values: rated strength, segments'
    /// lengths and idler pitches), when it lowered.
    belt: Option<&'a Belt>,
    /// Drive names, in order.
    drives: Vec<String>,
    /// Segment names with their index into `Belt::elements`.
    segments: Vec<(String, usize)>,
    /// The take-up's type (`gravity`, `fixed`), when there is one.
    take_up_type: Option<&'static str>,
    /// Whether the programme has a stop (for the `stop.*` values).
    has_stop: bool,
    /// Whether that stop is a `stop brake` (for `stop.brake_heat`).
    has_brake: bool,
    /// Whether that stop is a `stop ramp` (for `stop.ramp_error`).
    has_ramp: bool,
}

fn probe_quantity(name: &str) -> ProbeQuantity {
    match name {
        "speed" => ProbeQuantity::Speed,
        "acceleration" => ProbeQuantity::Acceleration,
        "jerk" => ProbeQuantity::Jerk,
        "tension" => ProbeQuantity::Tension,
        _ => ProbeQuantity::Position,
    }
}

fn drive_quantity(name: &str) -> DriveQuantity {
    match name {
        "slip_margin" => DriveQuantity::SlipMargin,
        "tight_tension" => DriveQuantity::TightTension,
        "loose_tension" => DriveQuantity::LooseTension,
        "motor_speed" => DriveQuantity::MotorSpeed,
        "motor_torque" => DriveQuantity::MotorTorque,
        "clutch_torque" => DriveQuantity::ClutchTorque,
        "clutch_heat" => DriveQuantity::ClutchHeat,
        "output_speed" => DriveQuantity::OutputSpeed,
        "output_acceleration" => DriveQuantity::OutputAcceleration,
        "belt_speed" => DriveQuantity::BeltSpeed,
        "pulley_slip_speed" => DriveQuantity::PulleySlipSpeed,
        "pulley_slip_distance" => DriveQuantity::PulleySlipDistance,
        "pulley_slip_heat" => DriveQuantity::PulleySlipHeat,
        _ => DriveQuantity::OutputJerk,
    }
}

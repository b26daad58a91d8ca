//! One programme, one drive lookup: the lowering's `end_of_start`, the design
//! checks' gear plan and horizon, the model's `Programme` and the simulator
//! all read the same timeline (`conv_sema::timeline`) and the same
//! programme drive, for every example and every fixture that lowers; and a
//! programme that cannot be planned is refused the same way by all of them.

mod common;

use conv_model::design::{self, gear_plan, horizon};
use conv_model::programme::{head_drive_index, Programme};
use conv_model::ring::{self, NodeKind};
use conv_sema::scenario::{CurveKind, CurveStart, GearStep, Scenario, Start};
use conv_sema::timeline::Timeline;
use conv_sim::model::Model;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn conv_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable folder") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            conv_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "conv") {
            out.push(path);
        }
    }
}

/// Every example and fixture that lowers to a scenario.
fn lowered_scenarios() -> Vec<(PathBuf, Scenario)> {
    let mut files = Vec::new();
    conv_files(&workspace().join("examples"), &mut files);
    conv_files(&workspace().join("tests/fixtures"), &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|path| {
            let checked = conv_sema::check_file(&path).ok()?;
            checked.scenario.map(|s| (path, s))
        })
        .collect()
}

#[test]
fn every_scenario_has_one_programme() {
    let scenarios = lowered_scenarios();
    // Six examples and most fixtures lower; far fewer would mean the walk
    // found nothing to compare.
    assert!(scenarios.len() >= 40, "only {} scenarios", scenarios.len());
    let mut simulated = 0;
    for (path, s) in &scenarios {
        let name = path.display();
        let programme = Programme::from_scenario(s)
            .unwrap_or_else(|e| panic!("{name}: a lowered scenario's programme fails: {e}"));
        let timeline = Timeline::of(s).expect("the lowering planned it");
        assert_eq!(timeline.end_of_start, programme.end_of_start, "{name}");
        let phases = timeline.phases_until(s.simulate.until.si);
        assert_eq!(phases.len(), programme.phases.len(), "{name}");
        for (t, p) in phases.iter().zip(&programme.phases) {
            assert_eq!(
                (t.kind, t.start, t.end, t.step),
                (p.kind, p.start, p.end, p.step),
                "{name}"
            );
        }
        // The design checks' horizon and gear plan are the programme's: the
        // horizon has no end to ask for when a stop cuts the start (the run
        // need only reach the stop), and the gear plan holds the steps the
        // run begins.
        assert_eq!(timeline.interrupted_at, programme.interrupted_at, "{name}");
        match horizon::programme_end(s) {
            Some((end, _)) => assert_eq!(end, programme.end_of_start, "{name}"),
            None => assert!(
                programme.interrupted_at.is_some(),
                "{name}: no programme end"
            ),
        }
        assert_eq!(
            timeline.steps_begun().len(),
            programme.steps_begun().len(),
            "{name}"
        );
        if matches!(s.start, Start::Segmented(_)) {
            let plan = gear_plan(s);
            assert_eq!(plan.len(), programme.steps_begun().len(), "{name}");
            for (g, step) in plan.iter().zip(programme.steps_begun()) {
                assert_eq!(g.gear, step.gear_number, "{name}");
                assert_eq!(g.ratio.si, step.ratio, "{name}");
                assert_eq!(g.start, step.ramp_start, "{name}");
                assert_eq!(g.ramp.si, step.ramp, "{name}");
                assert_eq!(g.v_end, step.designed_speed, "{name}");
                assert_eq!(g.step_speed(), step.speed_step, "{name}");
                assert_eq!(g.a_max, step.a_max, "{name}");
            }
        }
        // One drive lookup: the ring's node 0, the programme and the model.
        let (head, _) = s.programme_drive().expect("a lowered scenario has a drive");
        assert_eq!(head, head_drive_index(s), "{name}");
        assert_eq!(
            ring::discretise(s).nodes[0].kind,
            NodeKind::DrivePulley { drive: head },
            "{name}"
        );
        // The simulator runs exactly this programme whenever it runs.
        if conv_model::runnable::check(s).is_empty() {
            let model = Model::new(s).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(model.programme, programme, "{name}");
            assert_eq!(model.drive.name, s.drives[head].name, "{name}");
            simulated += 1;
        }
    }
    assert!(
        simulated >= 6,
        "only {simulated} scenarios the model builds"
    );
}

/// `until = end_of_start` in the text is the programme's own end, to the bit.
#[test]
fn end_of_start_in_the_text_is_the_programmes_end() {
    let mut files = Vec::new();
    conv_files(&workspace().join("examples"), &mut files);
    assert!(files.len() >= 6);
    for path in files {
        let text = std::fs::read_to_string(&path).expect("readable example");
        let at = text
            .find("until = end_of_start")
            .unwrap_or_else(|| panic!("{}: no `until = end_of_start`", path.display()));
        let after = at + "until = end_of_start".len();
        let rest = &text[after..];
        // Cut an added `+ N s`.
        let cut = if let Some(plus) = rest.strip_prefix(" + ") {
            after + 3 + plus.find(" s").expect("an added time in s") + 2
        } else {
            after
        };
        let edited = format!("{}until = end_of_start{}", &text[..at], &text[cut..]);
        // A stop after the start would now be at or after the run's end,
        // which the timeline refuses (`stop_beyond_run`): it goes too, with
        // the expectations on it; so does a trip after the start (refused
        // beyond the run's end: `lower::attach_trips`).
        let mut kept = String::new();
        let mut in_stop = false;
        for line in edited.lines() {
            let l = line.trim_start();
            if l.starts_with("stop ") || l.starts_with("trip ") {
                in_stop = true;
            }
            let skip = in_stop || l.starts_with("stop.");
            if in_stop && l.contains('}') {
                in_stop = false;
            }
            if !skip {
                kept.push_str(line);
                kept.push('\n');
            }
        }
        let edited = kept;
        let checked = conv_sema::check_source(
            conv_syntax::SourceFile::new(path.display().to_string(), Some(path.clone()), edited),
            &conv_sema::RealFs,
        );
        let s = checked
            .scenario
            .unwrap_or_else(|| panic!("{}: {:#?}", path.display(), checked.diagnostics));
        let programme = Programme::from_scenario(&s).expect("a runnable programme");
        assert_eq!(
            s.simulate.until.si,
            programme.end_of_start,
            "{}",
            path.display()
        );
        assert_eq!(
            programme.phases.last().map(|p| p.end),
            Some(programme.end_of_start)
        );
    }
}

fn steps(s: &mut Scenario) -> &mut Vec<GearStep> {
    match &mut s.start {
        Start::Segmented(seg) => &mut seg.gears,
        Start::Curve(_) => unreachable!("the paper's start is segmented"),
    }
}

/// Programmes that cannot be planned, each a scenario the checker would
/// refuse, built by hand so that the model's own guards are what is tested.
fn unplannable() -> Vec<(&'static str, Scenario)> {
    let base = common::li2022_scenario;
    let mut out = Vec::new();
    // Gear 3 exists, but the AMT upshifts one gear at a time. The model's
    // programme used to plan this (skipping gear 2) while the design check
    // refused it.
    let mut s = base();
    steps(&mut s)[1].gear = 3;
    out.push(("gear steps out of order", s));
    // The lowering used to count a negative ramp as 0 s in `end_of_start`,
    // the design checks' gear plan to keep it, the programme to refuse it.
    let mut s = base();
    steps(&mut s)[1].ramp = common::v(-4.0);
    out.push(("negative ramp", s));
    let mut s = base();
    steps(&mut s)[2].hold = common::v(-1.0);
    out.push(("negative hold", s));
    let mut s = base();
    steps(&mut s)[3].ramp = common::v(f64::NAN);
    out.push(("ramp of NaN", s));
    let mut s = base();
    let mut ninth = steps(&mut s)[7].clone();
    ninth.gear = 9;
    steps(&mut s).push(ninth);
    out.push(("more steps than gears", s));
    let mut s = base();
    steps(&mut s).clear();
    out.push(("no gear steps", s));
    let mut s = base();
    s.drives[0].gearbox = None;
    s.drives[0].clutch = None;
    out.push(("segmented start without gearbox", s));
    let curve = |kind: CurveKind, time: f64, target: f64| {
        let mut s = base();
        s.start = Start::Curve(CurveStart {
            span: Default::default(),
            kind,
            kind_span: Default::default(),
            target_speed: common::v(target),
            time: common::v(time),
        });
        s
    };
    // The programme used to run a trapezoid with N = 3, which the design
    // check refused.
    out.push((
        "trapezoid with N = 3",
        curve(CurveKind::Trapezoid { n: 3 }, 40.0, 4.32),
    ));
    out.push(("curve of no time", curve(CurveKind::Sine, 0.0, 4.32)));
    out.push(("curve to no speed", curve(CurveKind::Sine, 40.0, 0.0)));
    out
}

#[test]
fn an_unplannable_programme_is_refused_the_same_way_everywhere() {
    for (what, s) in unplannable() {
        let problems = Timeline::of(&s).expect_err(what);
        assert!(!problems.is_empty(), "{what}");
        assert!(
            problems
                .iter()
                .all(|d| d.is_error() && d.code == conv_sema::codes::DESIGN_PROGRAMME),
            "{what}"
        );
        // The design check reports exactly the timeline's diagnostics.
        let design = design::programme::check(&s);
        assert_eq!(design, problems, "{what}");
        // The model refuses with the first of them, the simulator too.
        let err = Programme::from_scenario(&s).expect_err(what);
        assert_eq!(err.to_string(), problems[0].message, "{what}");
        assert!(Model::new(&s).is_err(), "{what}");
        // Nothing downstream plans a programme of its own.
        assert!(gear_plan(&s).is_empty(), "{what}");
        assert!(horizon::programme_end(&s).is_none(), "{what}");
    }
}

/// The checker refuses the same programmes while lowering: no scenario, one
/// diagnostic per broken rule, and `end_of_start` is not guessed.
#[test]
fn the_checker_refuses_an_unplannable_programme_before_the_design_checks() {
    let path = workspace().join("tests/fixtures/design/programme_negative_ramp.conv");
    let checked = conv_sema::check_file(&path).expect("the fixture is readable");
    assert!(checked.scenario.is_none());
    let programme: Vec<_> = checked
        .diagnostics
        .iter()
        .filter(|d| d.code == conv_sema::codes::DESIGN_PROGRAMME)
        .collect();
    assert_eq!(programme.len(), 1, "{:#?}", checked.diagnostics);
    assert!(
        programme[0].message.contains("ramp is -10.0 s"),
        "{}",
        programme[0].message
    );
    assert!(
        checked
            .diagnostics
            .iter()
            .all(|d| d.code == conv_sema::codes::DESIGN_PROGRAMME),
        "{:#?}",
        checked.diagnostics
    );
}

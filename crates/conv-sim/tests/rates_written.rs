//! `Model::eval_rhs` writes the rate of every state. `Model::observe` relies
//! on it: it keeps its rates buffer from output to output without clearing
//! it (docs/performance.md, "Recording in one pass"), so a state whose rate
//! the right-hand side left unwritten would carry the previous output's rate
//! into the jerks. Every shipped example and every test scenario is
//! evaluated on a buffer filled with NaN, with its take-up carriage free and
//! held at an end stop (the two branches of its rows), and no NaN may be
//! left.

mod common;

use conv_sim::model::{Model, TakeUpModel};

/// The scenario files: the shipped examples that simulate, and the
/// simulator's test scenarios.
fn scenario_files() -> Vec<String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [root.join("../../examples"), root.join("tests/scenarios")] {
        let mut pending = vec![dir];
        while let Some(dir) = pending.pop() {
            for entry in std::fs::read_dir(&dir).expect("scenario directory readable") {
                let path = entry.expect("directory entry").path();
                if path.is_dir() {
                    pending.push(path);
                } else if path.extension().is_some_and(|e| e == "conv") {
                    files.push(path.to_string_lossy().into_owned());
                }
            }
        }
    }
    files.sort();
    files
}

/// The states whose rate `eval_rhs` left as NaN, by name.
fn unwritten(model: &mut Model, y: &[f64]) -> Vec<String> {
    let mut ydot = vec![f64::NAN; model.layout.len];
    model.eval_rhs(0.0, y, &mut ydot);
    let names: Vec<String> = model.ring.nodes.iter().map(|n| n.name.clone()).collect();
    ydot.iter()
        .enumerate()
        .filter(|(_, v)| v.is_nan())
        .map(|(i, _)| model.layout.name(i, &names))
        .collect()
}

#[test]
fn the_right_hand_side_writes_every_rate() {
    let mut checked = 0;
    for file in scenario_files() {
        let checked_file = conv_sema::check_file(std::path::Path::new(&file)).expect("readable");
        // The paper's as-printed file is refused by the checker on purpose.
        let Some(scenario) = checked_file.scenario else {
            continue;
        };
        // Files the model refuses (a design error the checker reports
        // separately) are not runs.
        let Ok(mut model) = Model::new(&scenario) else {
            continue;
        };
        let y = model.initial_state();
        let free = unwritten(&mut model, &y);
        assert!(free.is_empty(), "{file}: rates left unwritten: {free:?}");
        if let TakeUpModel::Gravity { travel, .. } = model.take_up {
            if travel.is_finite() {
                model.take_up_stop = Some(travel);
                let held = unwritten(&mut model, &y);
                assert!(
                    held.is_empty(),
                    "{file}, carriage held: rates left unwritten: {held:?}"
                );
            }
        }
        checked += 1;
    }
    // The examples and test scenarios of the repository: at least the ten
    // shipped examples that simulate and the nineteen test scenarios.
    assert!(checked >= 25, "only {checked} scenarios were evaluated");
}

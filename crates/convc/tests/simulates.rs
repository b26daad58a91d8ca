//! `convc check` ok means `convc simulate` runs: every `tests/fixtures/ok`
//! file, and every example that checks without errors, is simulated through
//! the same calls the CLI makes (`convc::check_path`, then
//! `conv_sim::simulate`), and the simulator must not refuse it or fail.
//! Verdicts may fail (that is a result, not a refusal); the solver may not.

use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

/// Every `.conv` file under `dir`, sorted, helper folders (`lib/`) left out.
fn conv_files(dir: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("folder is readable") {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != "lib") {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "conv") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, &mut out);
    out.sort();
    out
}

/// Simulates `path` if it checks without errors, with the run cut at
/// `until_cap` seconds when that is shorter (a runnable scenario stays
/// runnable over a shorter horizon; the cap only keeps the test fast).
/// Returns why it failed, if it did; `None` also when the file has errors.
fn simulate_if_checked(path: &Path, until_cap: Option<f64>) -> Option<String> {
    let report = convc::check_path(path).expect("readable file");
    let name = path.display();
    if report.errors() > 0 {
        return None;
    }
    let Some(mut scenario) = report.scenario else {
        return Some(format!("{name}: no errors but no scenario"));
    };
    if let Some(cap) = until_cap {
        scenario.simulate.until.si = scenario.simulate.until.si.min(cap);
    }
    match conv_sim::simulate(&scenario, &mut |_| {}) {
        Ok(result) => {
            if result.trace.is_empty() {
                Some(format!("{name}: the run recorded nothing"))
            } else {
                None
            }
        }
        Err(e) => Some(format!("{name}: `check` is ok but `simulate` fails: {e}")),
    }
}

#[test]
fn every_ok_fixture_simulates() {
    let files = conv_files(&workspace().join("tests/fixtures/ok"));
    assert!(files.len() >= 10, "only {} ok fixtures", files.len());
    // 20 s cover gear 1, its hold and the first shift of the segmented
    // fixtures, and most of every curve start; the full runs would take a
    // minute of debug-build time for nothing the cap leaves out.
    let failures: Vec<String> = files
        .iter()
        .filter_map(|f| simulate_if_checked(f, Some(20.0)))
        .collect();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_example_that_checks_simulates() {
    let files = conv_files(&workspace().join("examples"));
    assert!(files.len() >= 4, "only {} examples", files.len());
    // The examples' own runs are the subject of conv-sim's example tests;
    // here 20 s cover the first gear, its hold and a shift of the paper's
    // start, and most of every curve start.
    let failures: Vec<String> = files
        .iter()
        .filter_map(|f| simulate_if_checked(f, Some(20.0)))
        .collect();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// The fixtures of the simulator's own refusals: each is refused by `check`
/// with the code its first line names, and the simulator, handed the same
/// scenario, refuses it too - the one function both ask
/// (`conv_model::runnable::check`) decides.
#[test]
fn the_checker_and_the_simulator_refuse_the_same_scenarios() {
    let dir = workspace().join("tests/fixtures/check_error");
    let mut seen = 0;
    for path in conv_files(&dir) {
        let text = std::fs::read_to_string(&path).expect("readable fixture");
        if !text.starts_with("// expect: conv::model::") {
            continue;
        }
        seen += 1;
        let checked = conv_sema::check_file(&path).expect("readable fixture");
        let scenario = checked
            .scenario
            .unwrap_or_else(|| panic!("{}: the language checks must pass", path.display()));
        let refused = conv_model::runnable::check(&scenario);
        assert!(
            refused.iter().any(|d| d.is_error()),
            "{}: runnable::check finds nothing",
            path.display()
        );
        match conv_sim::simulate(&scenario, &mut |_| {}) {
            Err(conv_sim::SimError::Invalid(message)) => {
                assert!(
                    refused.iter().all(|d| message.contains(&d.message)),
                    "{}: the simulator's reason `{message}` is not the checker's",
                    path.display()
                );
            }
            Err(e) => panic!("{}: refused for another reason: {e}", path.display()),
            Ok(_) => panic!("{}: the simulator ran it", path.display()),
        }
    }
    assert!(seen >= 4, "only {seen} conv::model fixtures");
}

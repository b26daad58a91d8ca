//! `convc simulate` of a file with load cases: every case is simulated as a
//! run of its own into `DIR/<case>/` (an ordinary run directory, which
//! `convc report` reads), and the combined `summary.json`, `report.txt` and
//! `report.html` set the cases side by side in `DIR`. The whole directory is
//! staged and swapped into place at once: a case that cannot be simulated
//! fails the run, and nothing of it is left behind. `--case NAME` runs one
//! case like a file of its own.

use crate::cmd_simulate::{self, Args, RunOutcome, SummaryFormat};
use conv_model::pipeline::CheckReport;
use conv_sema::lower::LoadCase;
use conv_sema::scenario::Scenario;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What `convc simulate` runs of a file.
pub enum Choice<'a> {
    /// The file has no load cases: its scenario, as always.
    File,
    /// `--case NAME`: that case alone.
    One(&'a LoadCase),
    /// Every load case, with the combined report.
    Every,
}

/// Reads `--case` against the file's load cases; an unknown name is a
/// usage error (status 2) naming the cases there are.
pub fn choose<'a>(
    args: &Args,
    report: &'a CheckReport,
    scenario: &Scenario,
) -> Result<Choice<'a>, ExitCode> {
    let names: Vec<&str> = report.load_cases.iter().map(|c| c.name.as_str()).collect();
    match (&args.case, report.load_cases.is_empty()) {
        (None, true) => Ok(Choice::File),
        (None, false) => Ok(Choice::Every),
        (Some(name), true) => {
            eprintln!(
                "error: `--case {name}`: scenario `{}` has no load cases\n  help: add `load_case {name} {{ loaded = [...] }}` to the file, or leave out `--case`",
                scenario.name
            );
            Err(ExitCode::from(2))
        }
        (Some(name), false) => match report.load_cases.iter().find(|c| c.name == *name) {
            Some(case) => Ok(Choice::One(case)),
            None => {
                eprintln!(
                    "error: `--case {name}`: scenario `{}` has no load case `{name}`\n  help: {}",
                    scenario.name,
                    conv_sema::suggest::help_for(name, &names, "load case")
                );
                Err(ExitCode::from(2))
            }
        },
    }
}

/// Runs every load case of `report` into one staged directory and writes
/// the combined summary and reports.
pub fn run_every(
    args: &Args,
    report: &CheckReport,
    scenario: &Scenario,
) -> Result<RunOutcome, ExitCode> {
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scenario.name));
    let formats = cmd_simulate::report_formats(&args.report)?;
    let staged = match conv_sim::run_dir::StagedRun::begin(&dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return Err(ExitCode::from(2));
        }
    };
    cmd_simulate::install_interrupt_cleanup();
    let unwritable = |what: &Path, e: &dyn std::fmt::Display| {
        eprintln!(
            "error[{}]: cannot write `{}`: {e}",
            conv_sim::run_dir::CODE_UNWRITABLE,
            what.display()
        );
        ExitCode::from(2)
    };
    let mut results = Vec::new();
    let mut case_runs = Vec::new();
    let mut report_files: Vec<PathBuf> = Vec::new();
    for case in &report.load_cases {
        let case_dir = staged.path().join(&case.name);
        std::fs::create_dir(&case_dir).map_err(|e| unwritable(&dir.join(&case.name), &e))?;
        let result = simulate_case(args, case)?;
        if !args.quiet {
            for w in &result.summary.warnings {
                eprintln!(
                    "warning[{}]: load case `{}`: {}",
                    w.code, case.name, w.message
                );
            }
        }
        conv_sim::write_data(&result, &case_dir)
            .map_err(|e| unwritable(&dir.join(&case.name), &e))?;
        if !formats.is_empty() {
            match conv_report::render_dir(&case_dir, &formats) {
                Ok(paths) => report_files.extend(paths),
                Err(e) => {
                    eprintln!(
                        "error: cannot write the reports of load case `{}`: {e}",
                        case.name
                    );
                    return Err(ExitCode::from(2));
                }
            }
        }
        conv_sim::run_dir::write_manifest(
            &case_dir,
            &case.scenario.name,
            &conv_sim::scenario_hash(&case.scenario),
        )
        .map_err(|e| unwritable(&dir.join(&case.name), &e))?;
        let run =
            conv_report::load(&case_dir).map_err(|e| unwritable(&dir.join(&case.name), &e))?;
        case_runs.push(conv_report::load_cases::CaseRun {
            name: case.name.clone(),
            loaded: case.loaded.clone(),
            run,
        });
        results.push(result);
    }
    let combined = conv_report::load_cases::summarise(&scenario.name, &case_runs);
    let case_reports = formats.contains(&conv_report::Format::Html);
    let files = [
        (
            "summary.json",
            conv_report::load_cases::render_summary_json(&combined),
        ),
        (
            "report.txt",
            conv_report::load_cases::render_text(&combined),
        ),
        (
            "report.html",
            conv_report::load_cases::render_html(&combined, case_reports),
        ),
    ];
    for (name, text) in &files {
        let path = staged.path().join(name);
        std::fs::write(&path, text).map_err(|e| unwritable(&dir.join(name), &e))?;
        report_files.push(path);
    }
    let staged_path = staged.path().to_path_buf();
    if let Err(e) = staged.commit_load_cases(&scenario.name, &conv_sim::scenario_hash(scenario)) {
        eprintln!(
            "error[{}]: cannot move the finished runs into `{}`: {e}",
            conv_sim::run_dir::CODE_UNWRITABLE,
            dir.display()
        );
        return Err(ExitCode::from(2));
    }
    if !args.quiet {
        for p in &report_files {
            let shown = p
                .strip_prefix(&staged_path)
                .map_or(p.clone(), |rel| dir.join(rel));
            eprintln!("wrote {}", shown.display());
        }
    }
    if args.quiet {
        crate::print_stdout(&format!("{}\n", dir.display()));
    } else {
        match args.format {
            SummaryFormat::Text => {
                let mut text = String::new();
                for (case, result) in report.load_cases.iter().zip(&results) {
                    text.push_str(&format!("load case `{}`:\n", case.name));
                    text.push_str(&cmd_simulate::short_summary(result, &dir.join(&case.name)));
                }
                text.push_str(&conv_report::load_cases::render_text(&combined));
                crate::print_stdout(&text);
            }
            SummaryFormat::Json => {
                let cases: Vec<serde_json::Value> = report
                    .load_cases
                    .iter()
                    .zip(&results)
                    .map(|(case, result)| {
                        serde_json::json!({
                            "load_case": case.name,
                            "run_dir": dir.join(&case.name).display().to_string(),
                            "passed": result.verdicts.iter().all(|v| v.passed),
                            "verdicts": result.verdicts,
                            "warnings": result.summary.warnings,
                            "end_time": result.summary.end_time,
                            "stats": result.stats,
                        })
                    })
                    .collect();
                let doc = serde_json::json!({
                    "scenario": scenario.name,
                    "run_dir": dir.display().to_string(),
                    "passed": combined.passed,
                    "load_cases": cases,
                });
                crate::print_stdout(&format!("{doc}\n"));
            }
        }
    }
    let mut any_failed = false;
    for (case, result) in report.load_cases.iter().zip(&results) {
        for v in result.verdicts.iter().filter(|v| !v.passed) {
            any_failed = true;
            eprintln!(
                "expectation failed: load case `{}`: {} (value {})",
                case.name,
                v.text,
                cmd_simulate::shown(v)
            );
        }
    }
    Ok(RunOutcome {
        dir,
        exit: if any_failed {
            ExitCode::from(1)
        } else {
            ExitCode::SUCCESS
        },
    })
}

/// Simulates one case with a progress bar; a case that cannot be simulated
/// ends the whole run (status 3) before anything is moved into place.
fn simulate_case(args: &Args, case: &LoadCase) -> Result<conv_sim::SimResult, ExitCode> {
    let until = case.scenario.simulate.until.si;
    let bar = indicatif::ProgressBar::new((until * 1000.0).round().max(1.0) as u64);
    if !std::io::stderr().is_terminal() || args.quiet {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ms ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!(
        "simulating {} (load case {})",
        case.scenario.name, case.name
    ));
    let result = conv_sim::simulate(&case.scenario, &mut |t| {
        bar.set_position((t * 1000.0).round() as u64)
    });
    bar.finish_and_clear();
    result.map_err(|e| {
        eprintln!("error[{}]: load case `{}`: {e}", e.code(), case.name);
        if let Some(cause) = e.likely_cause() {
            eprintln!("  help: {cause}");
        }
        if let Some(detail) = e.solver_detail() {
            eprintln!("  note: solver detail: {detail}");
        }
        eprintln!("  = explain: convc explain {}", e.code());
        eprintln!(
            "no run directory was written: every load case must run for the file's run to be kept"
        );
        ExitCode::from(3)
    })
}

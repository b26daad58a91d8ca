//! `convc simulate FILE [-o DIR]`: check, then simulate, then write the run
//! directory. Exit status: 0 all expectations held, 1 an expectation failed or
//! the scenario has errors, 2 usage or I/O problems, 3 the run failed (the
//! solver, clutch chatter, or an internal second-law violation).

use crate::output;
use conv_units::sig;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scenario to simulate; `-` reads it from standard input (as
    /// `convc check -` does; its run directory is then `out/SCENARIO` or `-o`).
    pub file: PathBuf,
    /// Where to write trace.csv and summary.json; default `out/SCENARIO`.
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Print only the run directory (on stdout, once it is written): no
    /// progress, warnings, summary or list of reports. Errors and failed
    /// expectations still go to stderr, and the exit status is unchanged.
    #[arg(long)]
    pub quiet: bool,
    /// The short summary on stdout as text (default) or JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
    /// Also write reports into the run directory: `html` (with SVG and PNG
    /// figures), `md`, `text` or `json`; may be repeated.
    #[arg(long, value_name = "FORMAT")]
    pub report: Vec<String>,
    /// Run only this load case of the file (its `load_case NAME`), as an
    /// ordinary run directory: default `out/SCENARIO/NAME`. Without it a
    /// file with load cases runs every case (docs/language.md, "Load cases").
    #[arg(long, value_name = "NAME")]
    pub case: Option<String>,
    #[command(flatten)]
    pub allow: Allow,
}

/// The limits a user may lift on purpose (docs/reliability.md).
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct Allow {
    /// Let `use` import files outside the scenario's folder tree.
    #[arg(long)]
    pub allow_import_outside: bool,
    /// Let a run record more than 20 million values (samples x series).
    #[arg(long)]
    pub allow_large_output: bool,
}

impl Allow {
    pub fn options(self) -> conv_sema::CheckOptions {
        conv_sema::CheckOptions {
            allow_import_outside: self.allow_import_outside,
            allow_large_output: self.allow_large_output,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SummaryFormat {
    Text,
    Json,
}

/// What a finished run left behind, for the caller to build on.
pub struct RunOutcome {
    pub dir: PathBuf,
    pub exit: ExitCode,
}

pub fn run(args: &Args, colour: bool) -> Result<RunOutcome, ExitCode> {
    let from_stdin = args.file.as_os_str() == "-";
    let report = if from_stdin {
        match crate::read_stdin_source() {
            Ok(file) => crate::check_source_with(file, args.allow.options()),
            Err(e) => {
                eprintln!("error: cannot read standard input: {e}");
                return Err(ExitCode::from(2));
            }
        }
    } else {
        match crate::check_path_with(&args.file, args.allow.options()) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", args.file.display());
                return Err(ExitCode::from(2));
            }
        }
    };
    let shown_name = if from_stdin {
        "<stdin>".to_string()
    } else {
        args.file.display().to_string()
    };
    // With --quiet, warnings are not repeated; errors always are.
    let show_diagnostics = report.errors() > 0 || !args.quiet;
    if !report.diagnostics.is_empty() && show_diagnostics {
        eprint!(
            "{}",
            output::human(&report.diagnostics, &report.sources, colour)
        );
    }
    let scenario = match (&report.scenario, report.errors()) {
        (Some(s), 0) => s,
        _ => {
            eprintln!(
                "{shown_name}: {} error(s); fix them before simulating (`convc check` lists them)",
                report.errors()
            );
            return Err(ExitCode::from(1));
        }
    };
    // A file with load cases runs every case into one directory, unless
    // `--case` picks one, which runs like a file of its own.
    let (scenario, default_dir) = match crate::cmd_load_cases::choose(args, &report, scenario)? {
        crate::cmd_load_cases::Choice::Every => {
            return crate::cmd_load_cases::run_every(args, &report, scenario)
        }
        crate::cmd_load_cases::Choice::One(case) => (
            &case.scenario,
            Path::new("out").join(&scenario.name).join(&case.name),
        ),
        crate::cmd_load_cases::Choice::File => (scenario, Path::new("out").join(&scenario.name)),
    };
    let dir = args.out.clone().unwrap_or(default_dir);
    let formats = report_formats(&args.report)?;
    // The run directory is claimed before simulating: an unwritable `-o` is
    // refused now, not after the whole simulation (docs/reliability.md,
    // "Run directories").
    let staged = match conv_sim::run_dir::StagedRun::begin(&dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return Err(ExitCode::from(2));
        }
    };
    install_interrupt_cleanup();

    let until = scenario.simulate.until.si;
    let bar = indicatif::ProgressBar::new((until * 1000.0).round().max(1.0) as u64);
    let shown_progress = std::io::stderr().is_terminal() && !args.quiet;
    if !shown_progress {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ms ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("simulating {}", scenario.name));
    // A hidden bar is not told the time at all: updating it at every output
    // cost more than writing the summary (docs/performance.md).
    let result = conv_sim::simulate(scenario, &mut |t| {
        if shown_progress {
            bar.set_position((t * 1000.0).round() as u64)
        }
    });
    bar.finish_and_clear();
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error[{}]: {e}", e.code());
            if let Some(cause) = e.likely_cause() {
                eprintln!("  help: {cause}");
            }
            if let Some(detail) = e.solver_detail() {
                eprintln!("  note: solver detail: {detail}");
            }
            eprintln!("  = explain: convc explain {}", e.code());
            return Err(ExitCode::from(3));
        }
    };
    // The run's warnings go with the checker's: on standard error, not
    // repeated with --quiet; they are in summary.json and the reports too.
    if !args.quiet {
        for w in &result.summary.warnings {
            eprintln!("warning[{}]: {}", w.code, w.message);
        }
    }
    // Everything is written into the staged directory, reports included;
    // only the finished directory replaces the old run.
    if let Err(e) = conv_sim::write_data(&result, staged.path()) {
        eprintln!(
            "error[{}]: cannot write the run to `{}`: {e}",
            conv_sim::run_dir::CODE_UNWRITABLE,
            dir.display()
        );
        return Err(ExitCode::from(2));
    }
    let mut report_files = Vec::new();
    if !formats.is_empty() {
        match conv_report::render_dir(staged.path(), &formats) {
            Ok(paths) => report_files = paths,
            Err(e) => {
                eprintln!("error: cannot write the reports: {e}");
                return Err(ExitCode::from(2));
            }
        }
    }
    let staged_path = staged.path().to_path_buf();
    if let Err(e) = staged.commit(&scenario.name, &conv_sim::scenario_hash(scenario)) {
        eprintln!(
            "error[{}]: cannot move the finished run into `{}`: {e}",
            conv_sim::run_dir::CODE_UNWRITABLE,
            dir.display()
        );
        return Err(ExitCode::from(2));
    }
    if !args.quiet {
        for p in report_files {
            let shown = p
                .strip_prefix(&staged_path)
                .map_or(p.clone(), |rel| dir.join(rel));
            eprintln!("wrote {}", shown.display());
        }
    }
    let failed: Vec<_> = result.verdicts.iter().filter(|v| !v.passed).collect();
    if args.quiet {
        crate::print_stdout(&format!("{}\n", dir.display()));
    } else {
        match args.format {
            SummaryFormat::Text => crate::print_stdout(&short_summary(&result, &dir)),
            SummaryFormat::Json => {
                let doc = serde_json::json!({
                    "scenario": scenario.name,
                    "run_dir": dir.display().to_string(),
                    "passed": failed.is_empty(),
                    "verdicts": result.verdicts,
                    "warnings": result.summary.warnings,
                    "end_time": result.summary.end_time,
                    "stats": result.stats,
                });
                crate::print_stdout(&format!("{doc}\n"));
            }
        }
    }
    for v in &failed {
        eprintln!("expectation failed: {} (value {})", v.text, shown(v));
    }
    Ok(RunOutcome {
        dir,
        exit: if failed.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        },
    })
}

/// The report formats of `--report`, checked before anything is simulated;
/// `html` brings its SVG and PNG figures.
pub(crate) fn report_formats(names: &[String]) -> Result<Vec<conv_report::Format>, ExitCode> {
    let mut formats = Vec::new();
    for name in names {
        match conv_report::Format::parse(name) {
            Some(f) => {
                formats.push(f);
                if f == conv_report::Format::Html {
                    formats.extend([conv_report::Format::Svg, conv_report::Format::Png]);
                }
            }
            None => {
                eprintln!("error: unknown report format `{name}` (html, md, text, json, svg, png)");
                return Err(ExitCode::from(2));
            }
        }
    }
    Ok(formats)
}

/// On Ctrl-C or SIGTERM, removes the run directory being written before the
/// process ends (status 130, as a shell reports SIGINT). Installed once per
/// process; a second installation attempt (tests running `run` twice in one
/// process) keeps the first handler, which does the same.
pub(crate) fn install_interrupt_cleanup() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let installed = ctrlc::set_handler(|| {
            conv_sim::run_dir::remove_staged_runs();
            eprintln!("interrupted; the run directory was left as it was");
            std::process::exit(130);
        });
        if let Err(e) = installed {
            eprintln!("warning: cannot clean up on Ctrl-C: {e}");
        }
    });
}

/// A few lines for the terminal; the full report is `convc report`.
pub(crate) fn short_summary(result: &conv_sim::SimResult, dir: &Path) -> String {
    let s = &result.summary;
    let mut out = format!(
        "{}: simulated {} s ({} steps, {} s wall time)\n",
        s.scenario,
        sig(s.end_time, 4),
        result.stats.steps,
        sig(result.stats.wall_time_s, 2)
    );
    for name in ["speed", "output_speed", "tight_tension", "loose_tension"] {
        for sig_sum in s
            .signals
            .iter()
            .filter(|x| x.name.ends_with(&format!(".{name}")))
        {
            let (value, unit) = if sig_sum.unit == "rad/s" {
                (sig_sum.final_value * 30.0 / std::f64::consts::PI, "rpm")
            } else {
                (sig_sum.final_value, sig_sum.unit)
            };
            out.push_str(&format!(
                "  final {:<22} {} {unit}\n",
                sig_sum.name,
                sig(value, 5)
            ));
        }
    }
    for w in &s.warnings {
        out.push_str(&format!(
            "  warning[{}]: {} at {} s: {} {}\n",
            w.code,
            w.place,
            sig(w.time, 4),
            sig(w.value, 4),
            w.unit
        ));
    }
    if !result.verdicts.is_empty() {
        out.push_str("  expectations:\n");
        for v in &result.verdicts {
            if let Some(reason) = &v.not_applicable {
                out.push_str(&format!("    N/A  {}  ({reason})\n", v.text));
                continue;
            }
            out.push_str(&format!(
                "    {} {}  (value {})\n",
                if v.passed { "PASS" } else { "FAIL" },
                v.text,
                shown(v)
            ));
        }
    }
    out.push_str(&format!(
        "  wrote {}/trace.csv and summary.json\n",
        dir.display()
    ));
    out
}

/// A verdict's deciding value in the unit its signal is written in
/// (`output_speed` in rpm, not rad/s).
pub(crate) fn shown(v: &conv_sim::Verdict) -> String {
    // A standard verdict's value is in its own unit (a safety factor, a
    // torque ratio); the others are shown in their signal's display unit.
    if v.standard && !v.unit.is_empty() {
        return conv_sema::fields::show(v.value, v.unit);
    }
    // A strand's series names its place after " at " (`carry.tension at
    // carry.unit[1]-carry.unit[2]`); the quantity is the part before it.
    let signal = v.series.split(" at ").next().unwrap_or("");
    // An expectation on a standard value (`safety_factor.start`) carries
    // that value's own unit too.
    let owner = signal.split('.').next().unwrap_or("");
    let standard = conv_sema::schema::STANDARD_VALUES
        .iter()
        .any(|(o, n, ..)| *o == owner && (signal.ends_with(&format!(".{n}")) || *o == "sag"));
    if standard && !v.unit.is_empty() {
        return conv_sema::fields::show(v.value, v.unit);
    }
    let quantity = signal.rsplit('.').next().unwrap_or("");
    let unit = conv_sema::schema::PROBE_QUANTITIES
        .iter()
        .chain(conv_sema::schema::DRIVE_QUANTITIES)
        .find(|(name, _)| *name == quantity)
        .map_or("1", |(_, unit)| *unit);
    conv_sema::fields::show(v.value, unit)
}

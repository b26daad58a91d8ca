//! `convc report RUN_DIR`: the reports of a run directory written by
//! `convc simulate` (trace.csv + summary.json, checked against the
//! directory's manifest.json first). The same code path as
//! `convc simulate --report FORMAT`, which calls
//! [`conv_report::render_dir`] on the run directory it has just written.

use std::path::PathBuf;
use std::process::ExitCode;

use conv_report::{Format, Options};

/// Arguments of `convc report`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// The run directory (holds trace.csv and summary.json).
    pub run_dir: PathBuf,
    /// Formats to write, comma-separated: text, md, json, html, svg, png.
    #[arg(long, value_delimiter = ',', default_value = "text,md,json,html,svg,png", value_parser = parse_format)]
    pub format: Vec<Format>,
    /// Directory to write the reports into (default: the run directory).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// The scenario file of the run, named in the report header.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Print nothing but errors (the text report goes to stdout otherwise).
    #[arg(short, long)]
    pub quiet: bool,
}

fn parse_format(s: &str) -> Result<Format, String> {
    Format::parse(s)
        .ok_or_else(|| format!("unknown report format `{s}`; use text, md, json, html, svg or png"))
}

/// Exit status: 0 when the reports were written and every expectation
/// passed, 1 when an expectation failed, 2 when the run directory could not
/// be read, is incomplete or mixed (`conv::run::incomplete`,
/// `conv::run::mixed`), or a report could not be written.
pub fn run(args: &Args) -> ExitCode {
    // A directory that is not one finished run (interrupted, or with files
    // of different runs) is refused before anything is drawn from it.
    if let Err(e) = conv_sim::run_dir::verify(&args.run_dir) {
        eprintln!("{e}");
        return ExitCode::from(2);
    }
    let options = Options {
        out_dir: args.out.clone(),
        scenario: args.scenario.clone(),
    };
    let written = match conv_report::render_dir_with(&args.run_dir, &args.format, &options) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // The run is read a second time only to print the text report and to
    // decide the exit status; it is small next to drawing the figures.
    let report = match conv_report::load(&args.run_dir) {
        Ok(run) => conv_report::build(&run, args.scenario.as_deref()),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if !args.quiet {
        crate::print_stdout(&conv_report::text::render_text(&report));
        let files: Vec<String> = written
            .iter()
            .filter(|p| p.parent().and_then(|d| d.file_name()) != Some("figures".as_ref()))
            .map(|p| p.display().to_string())
            .collect();
        let figures = written.len() - files.len();
        eprintln!(
            "wrote {}{}",
            files.join(", "),
            if figures > 0 {
                format!(" and {figures} figure files")
            } else {
                String::new()
            }
        );
    }
    if report.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

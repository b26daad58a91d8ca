//! conv-report: the reports a reviewer reads, made from a run directory.
//!
//! A run directory holds what `conv_sim::write_outputs` wrote: `trace.csv`
//! (one row per output sample) and `summary.json` (final values, extremes,
//! one row per gear, the tension envelope, slip, energy and the verdicts of
//! the scenario's expectations). This crate reads both back with its own
//! parsers, so that it never depends on the solver and can report on a run
//! directory copied from anywhere, and renders:
//!
//! - a text report, the same as Markdown, and a JSON report with a
//!   documented schema ([`report::SCHEMA_VERSION`], `docs/reports.md`);
//! - the figures of the paper (Li & Li 2022, figures 9-14) plus the tension
//!   envelope and the clutch, as SVG (plotters) and PNG (the SVG rasterised
//!   by resvg, so both show the same thing);
//! - one self-contained HTML file (inline CSS and SVG, no script, no network);
//! - the comparison of the classical start curves (eq. 1-4, figure 1).
//!
//! Every number in the text, Markdown and HTML reports is printed at a fixed
//! number of significant digits with [`conv_units::sig`], and the JSON report
//! rounds its numbers the same way, so that reports are identical on every
//! machine and can be kept as snapshots.

pub mod curves;
pub mod html;
pub mod load_cases;
pub mod plot;
pub mod report;
pub mod run;
pub mod slack;
pub mod standard_plot;
pub mod stop;
pub mod table;
pub mod text;
pub mod trip;

use std::fmt;
use std::path::{Path, PathBuf};

pub use report::{build, Report, SCHEMA_VERSION};
pub use run::{load, Run};

/// What a report can be rendered as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `report.txt`.
    Text,
    /// `report.md`.
    Markdown,
    /// `report.json`.
    Json,
    /// `report.html`, self-contained.
    Html,
    /// `figures/<id>.svg`.
    Svg,
    /// `figures/<id>.png`.
    Png,
}

impl Format {
    /// Every format, in the order [`render_dir`] writes them.
    pub const ALL: [Format; 6] = [
        Format::Text,
        Format::Markdown,
        Format::Json,
        Format::Html,
        Format::Svg,
        Format::Png,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::Markdown => "md",
            Format::Json => "json",
            Format::Html => "html",
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }

    /// Reads a command-line name; `markdown` and `txt` are accepted too.
    pub fn parse(name: &str) -> Option<Format> {
        match name.to_ascii_lowercase().as_str() {
            "text" | "txt" => Some(Format::Text),
            "md" | "markdown" => Some(Format::Markdown),
            "json" => Some(Format::Json),
            "html" => Some(Format::Html),
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot read `{path}`: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write `{path}`: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("`{path}` line {line}: {message}")]
    Trace {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("`{path}` is not a run summary: {source}")]
    Summary {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error("cannot draw figure `{figure}`: {message}")]
    Plot { figure: String, message: String },
    #[error("cannot render a PNG: {0}")]
    Png(String),
}

/// Where [`render_dir_with`] writes and what it adds to the report.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Directory for the reports and `figures/`; the run directory when `None`.
    pub out_dir: Option<PathBuf>,
    /// The scenario file the run came from, named in the report header.
    pub scenario: Option<PathBuf>,
}

/// Reads the run directory `dir` and writes the reports in `formats` into
/// it; returns the files written. This is the one code path of
/// `convc report RUN_DIR` and `convc simulate --report FORMAT`.
pub fn render_dir(dir: &Path, formats: &[Format]) -> Result<Vec<PathBuf>, ReportError> {
    render_dir_with(dir, formats, &Options::default())
}

/// [`render_dir`] with an output directory and a scenario path.
pub fn render_dir_with(
    dir: &Path,
    formats: &[Format],
    options: &Options,
) -> Result<Vec<PathBuf>, ReportError> {
    let run = load(dir)?;
    let report = build(&run, options.scenario.as_deref());
    let out = options.out_dir.clone().unwrap_or_else(|| dir.to_path_buf());
    std::fs::create_dir_all(&out).map_err(|source| ReportError::Write {
        path: out.clone(),
        source,
    })?;
    let wants = |f: Format| formats.contains(&f);
    // Figures are drawn only when a format needs them: they are the slow part.
    let figures = if wants(Format::Html) || wants(Format::Svg) || wants(Format::Png) {
        plot::figures(&run)?
    } else {
        Vec::new()
    };
    let mut written = Vec::new();
    let mut write = |path: PathBuf, bytes: &[u8]| -> Result<(), ReportError> {
        std::fs::write(&path, bytes).map_err(|source| ReportError::Write {
            path: path.clone(),
            source,
        })?;
        written.push(path);
        Ok(())
    };
    if wants(Format::Text) {
        write(
            out.join("report.txt"),
            text::render_text(&report).as_bytes(),
        )?;
    }
    if wants(Format::Markdown) {
        write(
            out.join("report.md"),
            text::render_markdown(&report).as_bytes(),
        )?;
    }
    if wants(Format::Json) {
        write(
            out.join("report.json"),
            report::render_json(&report).as_bytes(),
        )?;
    }
    if wants(Format::Html) {
        write(
            out.join("report.html"),
            html::render_html(&report, &figures).as_bytes(),
        )?;
    }
    if wants(Format::Svg) || wants(Format::Png) {
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir).map_err(|source| ReportError::Write {
            path: dir.clone(),
            source,
        })?;
        for f in &figures {
            if wants(Format::Svg) {
                write(dir.join(format!("{}.svg", f.id)), f.svg.as_bytes())?;
            }
            if wants(Format::Png) {
                write(
                    dir.join(format!("{}.png", f.id)),
                    &plot::svg_to_png(&f.svg)?,
                )?;
            }
        }
    }
    Ok(written)
}

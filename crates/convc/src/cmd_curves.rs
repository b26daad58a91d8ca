//! `convc curves --target 4.32 m/s --time 40 s [--trapezoid-n 4]
//! [--scenario FILE] [-o fig1.svg]`: the classical start curves (eq. 1-4)
//! side by side, and the programme of a scenario when one is given - peak
//! acceleration, peak jerk and when they occur, as a table and as the
//! paper's figure 1.

use std::path::PathBuf;
use std::process::ExitCode;

use conv_model::programme::Programme;
use conv_units::Dimension;

/// Arguments of `convc curves`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Target belt speed, e.g. `4.32 m/s` or `4.32m/s` (default: the
    /// scenario's final designed speed).
    #[arg(long, num_args = 1..=2, value_names = ["VALUE", "UNIT"])]
    pub target: Vec<String>,
    /// Start time, e.g. `40 s` (default: the scenario's start duration).
    #[arg(long, num_args = 1..=2, value_names = ["VALUE", "UNIT"])]
    pub time: Vec<String>,
    /// N of the trapezoidal curve (eq. 3); the paper requires N >= 4.
    #[arg(long, default_value_t = 4)]
    pub trapezoid_n: u32,
    /// A scenario whose start programme is compared too.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Write figure 1 here (`.svg`, or `.png` for a raster image).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// How to print the table.
    #[arg(long, value_enum, default_value_t = TableFormat::Text)]
    pub format: TableFormat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    Text,
    Md,
    Json,
}

/// Reads `4.32 m/s`, `4.32m/s` or the two words `4.32` `m/s` as a quantity
/// of dimension `want` and returns it in SI units.
pub fn parse_quantity(words: &[String], want: &str) -> Result<f64, String> {
    let text = words.join(" ");
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && text[i + 1..]
                        .starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '+')))
        })
        .map_or(text.len(), |(i, _)| i);
    let (number, unit) = text.split_at(split);
    let number: f64 = number
        .parse()
        .map_err(|_| format!("`{text}` does not start with a number"))?;
    let unit = unit.trim();
    if unit.is_empty() {
        return Err(format!("`{text}` needs a unit, e.g. `{number} {want}`"));
    }
    let parsed = conv_units::parse_unit(unit).map_err(|e| format!("`{unit}`: {e}"))?;
    let wanted: Dimension = conv_units::parse_unit(want)
        .map_err(|e| format!("`{want}`: {e}"))?
        .dim;
    if parsed.dim != wanted {
        return Err(format!(
            "`{text}` is a {}, expected a {} (e.g. `{want}`)",
            conv_units::describe(parsed.dim),
            conv_units::describe(wanted)
        ));
    }
    Ok(number * parsed.factor)
}

fn load_programme(path: &std::path::Path) -> Result<(String, Programme), String> {
    let report =
        crate::check_path(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let scenario = report.scenario.ok_or_else(|| {
        format!(
            "`{}` has errors; `convc check {}` shows them",
            path.display(),
            path.display()
        )
    })?;
    let programme =
        Programme::from_scenario(&scenario).map_err(|e| format!("`{}`: {e}", path.display()))?;
    Ok((scenario.name.clone(), programme))
}

/// Exit status: 0 done, 2 bad arguments, unreadable scenario or unwritable output.
pub fn run(args: &Args) -> ExitCode {
    match run_inner(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run_inner(args: &Args) -> Result<(), String> {
    let programme = args.scenario.as_deref().map(load_programme).transpose()?;
    let target = if args.target.is_empty() {
        programme
            .as_ref()
            .map(|(_, p)| p.speed(p.end_of_start))
            .ok_or("give --target (e.g. `--target 4.32 m/s`) or --scenario")?
    } else {
        parse_quantity(&args.target, "m/s")?
    };
    let time = if args.time.is_empty() {
        programme
            .as_ref()
            .map(|(_, p)| p.end_of_start)
            .ok_or("give --time (e.g. `--time 40 s`) or --scenario")?
    } else {
        parse_quantity(&args.time, "s")?
    };
    if !(target > 0.0 && time > 0.0) {
        return Err("the target speed and the start time must be positive".into());
    }
    if args.trapezoid_n < 2 {
        return Err("--trapezoid-n must be at least 2 (the paper uses N >= 4)".into());
    }
    let mut cmp = conv_report::curves::compare(target, time, args.trapezoid_n);
    if let Some((name, p)) = programme {
        cmp = cmp.with_programme(&name, p);
    }
    match args.format {
        TableFormat::Text => crate::print_stdout(&cmp.render_text()),
        TableFormat::Md => crate::print_stdout(&cmp.table().to_markdown()),
        TableFormat::Json => crate::print_stdout(&cmp.render_json()),
    }
    if let Some(out) = &args.output {
        let svg = cmp.render_svg().map_err(|e| e.to_string())?;
        let is_png = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        let bytes = if is_png {
            conv_report::plot::svg_to_png(&svg).map_err(|e| e.to_string())?
        } else {
            svg.into_bytes()
        };
        std::fs::write(out, bytes).map_err(|e| format!("cannot write `{}`: {e}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_with_and_without_a_space() {
        let w = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(parse_quantity(&w(&["4.32", "m/s"]), "m/s").unwrap(), 4.32);
        assert_eq!(parse_quantity(&w(&["4.32m/s"]), "m/s").unwrap(), 4.32);
        assert!((parse_quantity(&w(&["1", "min"]), "s").unwrap() - 60.0).abs() < 1e-12);
        assert!(parse_quantity(&w(&["40"]), "s")
            .unwrap_err()
            .contains("needs a unit"));
        assert!(parse_quantity(&w(&["40", "m"]), "s").is_err());
        assert_eq!(parse_quantity(&w(&["1e1", "s"]), "s").unwrap(), 10.0);
    }
}

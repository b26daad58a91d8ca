//! The front end's limits on inputs too big to commit as fixtures: each input
//! is generated here, goes through the same pipeline as `convc check`, and
//! must end in the limit's diagnostic - never a panic, a stack overflow or
//! unbounded memory. The tests run on the test harness's threads (2 MiB
//! stacks, a quarter of a main thread's), so they also show the checker does
//! not lean on a large native stack. docs/reliability.md lists the limits.

use conv_syntax::SourceFile;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

/// The smallest complete scenario, without its comment lines.
fn minimal() -> String {
    let text = std::fs::read_to_string(workspace().join("tests/fixtures/ok/minimal.conv"))
        .expect("the minimal fixture");
    text.lines()
        .skip_while(|l| l.starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn check_text(text: String) -> convc::CheckReport {
    convc::check_source(SourceFile::new("generated.conv", None, text))
}

fn codes(report: &convc::CheckReport) -> BTreeSet<&'static str> {
    report.diagnostics.iter().map(|d| d.code).collect()
}

fn human(report: &convc::CheckReport) -> String {
    convc::output::human(&report.diagnostics, &report.sources, false)
}

#[test]
fn a_sum_of_ten_thousand_terms_is_too_deep() {
    let sum = vec!["1"; 10_000].join(" + ");
    let report = check_text(format!("let total = {sum}\n{}", minimal()));
    assert!(
        codes(&report).contains("conv::syntax::too_deep"),
        "{:?}",
        codes(&report)
    );
}

#[test]
fn ten_thousand_levels_of_any_nesting_are_too_deep() {
    let n = 10_000;
    let cases = [
        format!("let a = {}1{}", "(".repeat(n), ")".repeat(n)),
        format!("let a = {}1{}", "[".repeat(n), "]".repeat(n)),
        format!("let a = {}1", "-".repeat(n)),
        format!("let a = {}", vec!["2"; n].join("^")),
        format!("let a = {}1{}", "abs(".repeat(n), ")".repeat(n)),
        format!("/*{}{}", "/*".repeat(n), "*/".repeat(n + 1)),
        format!("scenario \"x\" {}{}", "{ a ".repeat(n), "}".repeat(n)),
    ];
    for case in cases {
        let report = check_text(format!("{case}\n{}", minimal()));
        assert!(
            codes(&report).contains("conv::syntax::too_deep"),
            "{}: {:?}",
            &case[..40],
            codes(&report)
        );
        // The rest of the file still parses and is checked.
        let _ = human(&report);
    }
}

#[test]
fn a_let_cycle_of_three_thousand_names_is_a_cycle() {
    let n = 3_000;
    let mut text = String::new();
    for i in 0..n {
        text.push_str(&format!("let c{i} = c{} + 1\n", (i + 1) % n));
    }
    let report = check_text(text + &minimal());
    let cycle = report
        .diagnostics
        .iter()
        .find(|d| d.code == "conv::expr::cycle")
        .expect("the cycle is reported");
    // The note shows the ends of the cycle and how many names lie between.
    assert!(cycle.notes[0].contains("more"), "{:?}", cycle.notes);
}

#[test]
fn a_chain_of_three_thousand_constants_written_backwards_evaluates() {
    // Each constant refers to the next one down the file: evaluating the
    // first needs all 2,999 others, which once nested 3,000 deep.
    let n = 3_000;
    let mut text = String::new();
    for i in 0..n - 1 {
        text.push_str(&format!("let c{i} = c{} + 1 m\n", i + 1));
    }
    text.push_str(&format!("let c{} = 0 m\n", n - 1));
    let report = check_text(text + &minimal().replace("radius = 0.5 m", "radius = c0 / 6000"));
    assert!(report.diagnostics.is_empty(), "{:?}", codes(&report));
    let radius = report.scenario.as_ref().expect("checked").drives[0]
        .pulley
        .radius
        .si;
    // c0 = 2,999 m; divided by 6000: 0.49983 m.
    assert!((radius - 2999.0 / 6000.0).abs() < 1e-12, "{radius}");
}

#[test]
fn a_file_over_the_size_limit_is_refused_unparsed() {
    let limit = conv_syntax::limits::MAX_FILE_BYTES;
    let line = "let a_constant_with_a_long_name = 1.5 m\n";
    let text = line.repeat(limit / line.len() + 1);
    let report = check_text(text);
    assert_eq!(
        codes(&report).into_iter().collect::<Vec<_>>(),
        ["conv::syntax::file_too_large"]
    );
}

#[test]
fn a_large_file_of_constants_checks_in_linear_time() {
    // 1.9 MB of `let` lines (just under the size limit): once 10 MB took
    // 12 s and 590 MB. Half the file must take about half the time; the
    // generous factor keeps a busy machine from failing the test.
    let line = |i: usize| format!("let name_{i} = {i}.5 m * 2 + 1 m\n");
    let build = |n: usize| (0..n).map(line).collect::<String>();
    let time = |text: String| {
        let started = std::time::Instant::now();
        let report = check_text(text);
        (started.elapsed().as_secs_f64(), report)
    };
    let (half, _) = time(build(25_000));
    let (full, report) = time(build(50_000));
    assert!(
        codes(&report)
            .iter()
            .all(|c| !c.starts_with("conv::syntax")),
        "{:?}",
        codes(&report)
    );
    assert!(
        full < 4.0 * half + 0.5,
        "25k lines {half:.2} s, 50k lines {full:.2} s"
    );
}

#[test]
fn many_syntax_errors_stop_after_the_limit() {
    let text: String = (0..40_000).map(|i| format!("let x{i} = = 1\n")).collect();
    let report = check_text(text);
    let syntax = report
        .diagnostics
        .iter()
        .filter(|d| d.code.starts_with("conv::syntax"))
        .count();
    assert_eq!(syntax, conv_syntax::limits::MAX_SYNTAX_ERRORS + 1);
    assert!(codes(&report).contains("conv::syntax::too_many_errors"));
}

#[test]
fn a_diagnostic_far_along_a_line_renders_a_cut_line() {
    // A column beyond 65,535 once made miette's formatter panic.
    let padding = " ".repeat(70_000);
    let text = minimal().replace("title = ", &format!("{padding}colour = 1 title = "));
    let report = check_text(text);
    let out = human(&report);
    assert!(out.contains("colour"), "{out}");
    assert!(out.contains(":70005]") || out.contains(":70006]"), "{out}");
    assert!(out.len() < 4_000, "{} bytes", out.len());
}

#[test]
fn duplicate_fields_on_one_line_print_a_bounded_report() {
    // 3,000 duplicates on one line once printed 217 MB: every diagnostic
    // repeated the whole line.
    let fields = "title = \"t\" ".repeat(3_000);
    let text = minimal().replace("title = \"Minimal complete scenario\"", &fields);
    let report = check_text(text);
    let out = human(&report);
    assert!(report.diagnostics.len() >= 2_999);
    let limit = convc::output::MAX_HUMAN_DIAGNOSTICS_PER_FILE;
    assert!(
        out.contains("more diagnostic(s) not shown"),
        "{}",
        &out[out.len() - 300..]
    );
    assert!(out.len() < limit * 2_500, "{} bytes", out.len());
}

#[test]
fn twenty_thousand_duplicate_fields_check_in_linear_time() {
    let time = |n: usize| {
        let fields: String = (0..n).map(|_| "    title = \"t\"\n").collect();
        let text = minimal().replace("    title = \"Minimal complete scenario\"", &fields);
        let started = std::time::Instant::now();
        let report = check_text(text);
        let _ = human(&report);
        started.elapsed().as_secs_f64()
    };
    let half = time(10_000);
    let full = time(20_000);
    assert!(full < 4.0 * half + 0.5, "10k {half:.2} s, 20k {full:.2} s");
}

#[test]
fn escape_sequences_in_the_source_never_reach_the_terminal() {
    let text = minimal().replace(
        "title = \"Minimal complete scenario\"",
        "title = \"\x1b[2J\x1b]0;owned\x07\" colour\x1b[31m = 1",
    );
    let report = check_text(text);
    let out = human(&report);
    assert!(!report.diagnostics.is_empty());
    assert!(!out.contains('\x1b') && !out.contains('\x07'), "{out:?}");
    let github = convc::output::github(&report.diagnostics, &report.sources);
    assert!(!github.contains('\x1b'), "{github:?}");
}

/// A scratch folder under the target directory, empty.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

#[test]
fn an_import_chain_deeper_than_the_limit_is_refused() {
    // Once a chain of ~4,700 files ended in a false syntax error.
    let dir = scratch("import_chain");
    let n = conv_sema::loader::MAX_IMPORT_DEPTH + 8;
    for i in 0..n {
        let body = if i + 1 < n {
            format!("use \"f{}.conv\"\nlet k{i} = 1\n", i + 1)
        } else {
            format!("let k{i} = 1\n")
        };
        std::fs::write(dir.join(format!("f{i}.conv")), body).expect("write");
    }
    let root = dir.join("root.conv");
    std::fs::write(&root, format!("use \"f0.conv\"\n{}", minimal())).expect("write");
    let report = convc::check_path(&root).expect("readable");
    assert!(
        codes(&report).contains("conv::import::too_deep"),
        "{:?}",
        codes(&report)
    );
    assert!(!codes(&report).iter().any(|c| c.starts_with("conv::syntax")));
}

#[test]
fn more_imported_files_than_the_limit_are_refused() {
    let dir = scratch("import_count");
    let n = conv_sema::loader::MAX_IMPORTED_FILES + 4;
    let mut root = String::new();
    for i in 0..n {
        std::fs::write(dir.join(format!("f{i}.conv")), format!("let k{i} = 1\n")).expect("write");
        root.push_str(&format!("use \"f{i}.conv\"\n"));
    }
    let path = dir.join("root.conv");
    std::fs::write(&path, root + &minimal()).expect("write");
    let report = convc::check_path(&path).expect("readable");
    assert!(
        codes(&report).contains("conv::import::too_many"),
        "{:?}",
        codes(&report)
    );
}

#[cfg(unix)]
#[test]
fn fifos_devices_and_system_files_are_never_opened() {
    let dir = scratch("special_files");
    // A FIFO would block a reader forever; it is refused by its type.
    let fifo = dir.join("pipe.conv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    std::os::unix::fs::symlink("/proc/self/environ", dir.join("environ.conv")).expect("symlink");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.conv")).expect("symlink");
    let root = dir.join("root.conv");
    std::fs::write(
        &root,
        format!(
            "use \"pipe.conv\"\nuse \"environ.conv\"\nuse \"zero.conv\"\n{}",
            minimal()
        ),
    )
    .expect("write");
    let count = |report: &convc::CheckReport, code: &str| {
        report.diagnostics.iter().filter(|d| d.code == code).count()
    };
    // The symlinks lead outside the folder: refused before anything is read.
    let report = convc::check_path(&root).expect("readable");
    assert_eq!(
        count(&report, "conv::import::not_found"),
        1,
        "{:?}",
        codes(&report)
    );
    assert_eq!(
        count(&report, "conv::import::refused"),
        2,
        "{:?}",
        codes(&report)
    );
    // Allowed outside, they are still not opened: not regular files, or system files.
    let options = conv_sema::CheckOptions {
        allow_import_outside: true,
        ..Default::default()
    };
    let report = convc::check_path_with(&root, options).expect("readable");
    // The FIFO is not a regular file; the symlinks resolve to files that are not `.conv`.
    assert_eq!(
        count(&report, "conv::import::not_found"),
        1,
        "{:?}",
        codes(&report)
    );
    assert_eq!(
        count(&report, "conv::import::refused"),
        2,
        "{:?}",
        codes(&report)
    );
    // The reader itself refuses devices, system files and FIFOs, without blocking.
    for special in ["/dev/zero", "/proc/self/environ", "/dev/stdin"] {
        assert!(
            conv_sema::loader::read_source_file(Path::new(special)).is_err(),
            "{special}"
        );
    }
    assert!(conv_sema::loader::read_source_file(&fifo).is_err());
    // Nothing of those files is shown: no excerpt of the environment.
    let out = human(&report);
    assert!(!out.contains("PATH="), "{out}");
    // The same holds for the file given on the command line.
    assert!(convc::check_path(&fifo).is_err());
    assert!(convc::check_path(&dir.join("environ.conv")).is_err());
}

#[test]
fn a_file_that_is_not_utf8_is_refused_with_its_byte_offset() {
    let dir = scratch("not_utf8");
    let path = dir.join("latin1.conv");
    // "caf\xe9" in Latin-1 on the second line: byte 20 is not UTF-8.
    std::fs::write(&path, b"let a = 1\nlet caf\xe9 = 2\n").expect("write");
    let err = convc::check_path(&path).expect_err("not UTF-8");
    let text = err.to_string();
    assert!(
        text.contains("byte 17") && text.contains("line 2, column 8"),
        "{text}"
    );
}

#[test]
fn the_output_size_estimate_counts_the_series_the_simulator_records() {
    // The estimate mirrors conv-sim's recorder; a real (short) run says
    // whether the mirror is right: one CSV column per series besides time,
    // phase and gear, which the trace holds as their own vectors.
    let path = workspace().join("examples/vfd-sine/vfd-sine.conv");
    let text = std::fs::read_to_string(&path)
        .expect("example")
        .replace("until = end_of_start + 10 s", "until = 2 s");
    assert!(text.contains("until = 2 s"));
    let report = convc::check_source(SourceFile::new("vfd-sine.conv", Some(path), text));
    let scenario = report.scenario.as_ref().expect("checked");
    let run = conv_sim::simulate(scenario, &mut |_| {}).expect("the run succeeds");
    // Columns: commanded acceleration and speed, the probes', the drives'
    // and the take-up's; time, phase and gear are stored besides them.
    let columns = run.trace.columns().len();
    // The estimate counts the take-up's position and stop force for every
    // gravity or winch take-up; the recorder keeps them only when the
    // carriage is a state of the model, so the estimate may be two above,
    // never below. vfd-sine has a carriage: the estimate is exact.
    let estimate = conv_sema::resources::recorded_series(scenario);
    assert_eq!(
        estimate,
        3 + columns,
        "estimate {estimate}, recorded {}",
        3 + columns
    );
    assert!(
        (3 + columns..=3 + columns + 2).contains(&estimate),
        "estimate {estimate}, recorded {}",
        3 + columns
    );
    let samples = conv_sema::resources::output_samples(scenario);
    assert_eq!(samples as usize, run.trace.len());
}

#[test]
fn the_deepest_accepted_expression_checks_on_a_test_thread() {
    // 31 brackets around a sum of 90 terms: 122 levels, just inside the
    // limit of 128, through the parser, the evaluator and the lowering.
    let sum = vec!["0.005 m"; 90].join(" + ");
    let deep = format!("{}{sum}{}", "(".repeat(31), ")".repeat(31));
    let text = minimal().replace("radius = 0.5 m", "radius = r").replace(
        "scenario \"minimal\"",
        &format!("let r = {deep} + 0.05 m\n\nscenario \"minimal\""),
    );
    let report = check_text(text);
    assert_eq!(report.errors(), 0, "{:?}", codes(&report));
    let radius = report.scenario.as_ref().expect("checked").drives[0]
        .pulley
        .radius
        .si;
    // 90 x 5 mm + 50 mm.
    assert!((radius - 0.5).abs() < 1e-12, "{radius}");
}

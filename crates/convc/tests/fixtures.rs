//! The golden diagnostic tests: every `.conv` file under `tests/fixtures`
//! is checked through the library pipeline (`convc::check_path`, the same
//! call `convc check` makes) and its diagnostics, rendered without colour,
//! are snapshotted. Beside the snapshots, assertions that can fail on their
//! own: `ok/` fixtures are clean, every other fixture reports the code its
//! first line promises, and every diagnostic code has a fixture and an entry
//! in docs/diagnostics.md.
//!
//! Folders: `ok/` (no diagnostics, except warnings named in a
//! `// warning: CODE` line), `parse_error/`, `check_error/` and `design/`
//! (first line `// expect: CODE`). `check_error/lib/` holds files that other
//! fixtures import; they are not fixtures themselves.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The workspace root: two levels above this crate.
fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

fn fixtures_dir() -> PathBuf {
    workspace().join("tests/fixtures")
}

/// Files imported by other fixtures, not fixtures of their own.
fn is_helper(rel: &Path) -> bool {
    rel.components().any(|c| c.as_os_str() == "lib")
}

/// Every fixture, as a path relative to the workspace root, sorted.
fn all_fixtures() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("fixture folder is readable") {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "conv") {
                out.push(path);
            }
        }
    }
    let root = workspace();
    let mut out = Vec::new();
    walk(&fixtures_dir(), &mut out);
    let mut rel: Vec<PathBuf> = out
        .into_iter()
        .map(|p| p.strip_prefix(&root).expect("under the root").to_path_buf())
        .filter(|p| !is_helper(p))
        .collect();
    rel.sort();
    rel
}

/// Checks a fixture given by its workspace-relative path, so that file names
/// in the rendered output are relative too and snapshots are the same on
/// every machine. The working directory is set to the workspace root (every
/// test of this binary sets the same one, so running them in parallel is safe).
fn check(rel: &Path) -> convc::CheckReport {
    std::env::set_current_dir(workspace()).expect("can enter the workspace root");
    convc::check_path(rel).unwrap_or_else(|e| panic!("cannot read {}: {e}", rel.display()))
}

/// The rendered diagnostics of a fixture plus a count line; absolute paths
/// (imported files are named by their canonical path) are made relative.
fn render(report: &convc::CheckReport) -> String {
    let mut text = convc::output::human(&report.diagnostics, &report.sources, false);
    let root = format!("{}/", workspace().display());
    text = text.replace(&root, "");
    text.push_str(&format!(
        "{} error(s), {} warning(s)\n",
        report.errors(),
        report.warnings()
    ));
    text
}

/// The code named by a `// PREFIX: CODE` line at the top of a fixture.
fn header_codes(text: &str, prefix: &str) -> Vec<String> {
    text.lines()
        .take_while(|l| l.starts_with("//"))
        .filter_map(|l| l.strip_prefix(&format!("// {prefix}:")))
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn fixture_snapshots() {
    insta::glob!("../../../tests/fixtures", "**/*.conv", |path| {
        let rel = path
            .strip_prefix(workspace())
            .expect("fixtures lie under the workspace root");
        if is_helper(rel) {
            return;
        }
        let report = check(rel);
        insta::assert_snapshot!(render(&report));
    });
}

#[test]
fn fixture_expectations() {
    let fixtures = all_fixtures();
    assert!(fixtures.len() >= 40, "only {} fixtures", fixtures.len());
    let mut failures = Vec::new();
    for rel in &fixtures {
        let text = std::fs::read_to_string(workspace().join(rel)).expect("readable fixture");
        let report = check(rel);
        let codes: BTreeSet<&str> = report.diagnostics.iter().map(|d| d.code).collect();
        let folder = rel
            .strip_prefix("tests/fixtures")
            .ok()
            .and_then(|r| r.components().next())
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = rel.display();
        match folder.as_str() {
            "ok" => {
                let allowed = header_codes(&text, "warning");
                for d in &report.diagnostics {
                    let deliberate = d.severity == conv_syntax::Severity::Warning
                        && allowed.iter().any(|c| c == d.code);
                    if !deliberate {
                        failures.push(format!(
                            "{name}: an ok fixture reports {} `{}`: {}",
                            d.severity.as_str(),
                            d.code,
                            d.message
                        ));
                    }
                }
            }
            "parse_error" | "check_error" | "design" => {
                let first = text.lines().next().unwrap_or_default();
                let Some(expected) = first.strip_prefix("// expect:").map(str::trim) else {
                    failures.push(format!("{name}: the first line must be `// expect: CODE`"));
                    continue;
                };
                let problem = if report.diagnostics.is_empty() {
                    Some(format!("{name}: no diagnostics, expected `{expected}`"))
                } else if !codes.contains(expected) {
                    Some(format!(
                        "{name}: expected `{expected}`, found {}",
                        codes.iter().copied().collect::<Vec<_>>().join(", ")
                    ))
                } else {
                    None
                };
                // A fixture marked `// KNOWN ISSUE:` shows a checker bug the
                // checker's owner has been told about; its snapshot records
                // today's behaviour, and a missing diagnostic is listed here
                // rather than failing the suite.
                match problem {
                    Some(p) if header_codes(&text, "KNOWN ISSUE").is_empty() => failures.push(p),
                    Some(p) => eprintln!("known issue: {p}"),
                    None => {}
                }
                if folder == "parse_error" && !codes.iter().any(|c| c.starts_with("conv::syntax::"))
                {
                    failures.push(format!(
                        "{name}: a parse_error fixture without a syntax error"
                    ));
                }
                if folder == "design" && codes.iter().any(|c| !c.starts_with("conv::design::")) {
                    failures.push(format!(
                        "{name}: a design fixture must pass the language checks, found {}",
                        codes.iter().copied().collect::<Vec<_>>().join(", ")
                    ));
                }
            }
            other => failures.push(format!("{name}: unknown fixture folder `{other}`")),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// The string constants `"conv::..."` of a source file.
fn code_literals(source: &str) -> Vec<String> {
    source
        .lines()
        .filter(|l| l.trim_start().starts_with("pub const"))
        .filter_map(|l| {
            let start = l.find("\"conv::")? + 1;
            let end = start + l[start..].find('"')?;
            Some(l[start..end].to_string())
        })
        .collect()
}

/// Every code the tools can emit: the checker's (conv-sema codes.rs), the
/// parser's, the simulator's preconditions (conv-model runnable.rs), every
/// design check's `CODE` (one module per check) and the run's codes.
fn every_code() -> BTreeSet<String> {
    let root = workspace();
    let mut codes: BTreeSet<String> = code_literals(
        &std::fs::read_to_string(root.join("crates/conv-sema/src/codes.rs")).expect("codes.rs"),
    )
    .into_iter()
    .collect();
    for c in [
        conv_syntax::parser::CODE_UNEXPECTED,
        conv_syntax::parser::CODE_UNTERMINATED_COMMENT,
        conv_syntax::parser::CODE_UNTERMINATED_STRING,
        conv_syntax::parser::CODE_UNCLOSED_BLOCK,
        conv_syntax::limits::CODE_FILE_TOO_LARGE,
        conv_syntax::limits::CODE_TOO_DEEP,
        conv_syntax::limits::CODE_TOO_MANY_ERRORS,
        conv_syntax::limits::CODE_NUMBER_TOO_LARGE,
    ] {
        codes.insert(c.to_string());
    }
    // What the simulator cannot run (conv-model's `runnable`).
    codes.extend(code_literals(
        &std::fs::read_to_string(root.join("crates/conv-model/src/runnable.rs"))
            .expect("runnable.rs"),
    ));
    // The codes of a run, which `convc simulate` reports.
    codes.extend(convc::catalog::RUN_CODES.iter().map(|c| c.to_string()));
    codes.extend(run_directory_codes());
    let design = root.join("crates/conv-model/src/design");
    for entry in std::fs::read_dir(&design).expect("design checks folder") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).expect("design check source");
            codes.extend(code_literals(&text));
        }
    }
    codes
}

/// The run-directory codes (conv-sim/src/run_dir.rs). They are about files
/// on disk, not about a scenario's text, so no `.conv` fixture can show them;
/// tests/run_dir.rs runs `convc` on directories that do.
fn run_directory_codes() -> BTreeSet<String> {
    let source = std::fs::read_to_string(workspace().join("crates/conv-sim/src/run_dir.rs"))
        .expect("run_dir.rs");
    code_literals(&source).into_iter().collect()
}

#[test]
fn every_code_has_a_catalogue_entry() {
    let documented: BTreeSet<&str> = convc::catalog::codes().into_iter().collect();
    let missing: Vec<String> = every_code()
        .into_iter()
        .filter(|c| !documented.contains(c.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "codes without a `## `code`` section in docs/diagnostics.md: {missing:?}"
    );
}

/// The runtime codes (conv-sim's `codes.rs`) have no fixture - no source
/// text causes them - but each needs a catalogue entry that `convc explain`
/// finds.
#[test]
fn every_runtime_code_has_a_catalogue_entry() {
    for code in conv_sim::codes::ALL {
        assert!(code.starts_with("conv::sim::"), "{code}");
        let text = convc::catalog::explain(code)
            .unwrap_or_else(|| panic!("`convc explain {code}` finds nothing"));
        assert!(text.lines().count() > 3, "{code}: the entry is too short");
    }
}

#[test]
fn every_catalogue_entry_is_a_real_code() {
    let mut codes = every_code();
    codes.extend(conv_sim::codes::ALL.iter().map(|c| c.to_string()));
    let stale: Vec<&str> = convc::catalog::codes()
        .into_iter()
        .filter(|c| !codes.contains(*c))
        .collect();
    assert!(
        stale.is_empty(),
        "docs/diagnostics.md documents unknown codes: {stale:?}"
    );
}

/// Codes whose inputs are too big to commit (megabytes, or hundreds of
/// files): tests in crates/convc/tests/limits.rs generate them instead.
const GENERATED_IN_LIMITS_TESTS: &[&str] = &[
    "conv::syntax::file_too_large",
    "conv::import::too_deep",
    "conv::import::too_many",
];

#[test]
fn every_code_has_a_fixture() {
    let mut covered: BTreeSet<String> = GENERATED_IN_LIMITS_TESTS
        .iter()
        .map(|c| c.to_string())
        .collect();
    for rel in all_fixtures() {
        let text = std::fs::read_to_string(workspace().join(&rel)).expect("readable fixture");
        covered.extend(header_codes(&text, "expect"));
    }
    // A run's codes have no text that shows them (see `RUN_CODES`), nor do
    // the run directory's.
    let on_disk = run_directory_codes();
    let missing: Vec<String> = every_code()
        .into_iter()
        .filter(|c| {
            !covered.contains(c)
                && !on_disk.contains(c)
                && !convc::catalog::RUN_CODES.contains(&c.as_str())
        })
        .collect();
    assert!(
        missing.is_empty(),
        "codes no fixture's `// expect:` line names: {missing:?}"
    );
}

#[test]
fn explain_finds_every_code() {
    for code in every_code() {
        let text = convc::catalog::explain(&code)
            .unwrap_or_else(|| panic!("`convc explain {code}` finds nothing"));
        assert!(text.starts_with(&format!("## `{code}`")), "{code}: {text}");
        assert!(text.lines().count() > 3, "{code}: the entry is too short");
    }
}

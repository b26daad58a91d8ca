//! Every input the fuzz targets found a crash with (`fuzz/found/TARGET/`),
//! run through what that target runs: the parser for `parse`, the whole
//! `convc check` pipeline and the human rendering for `check` and
//! `scenario` (whose inputs are saved as the scenario text they rendered).
//! Each must finish without a panic. docs/reliability.md, "Fuzzing".

use std::path::{Path, PathBuf};

struct NoFiles;

impl conv_sema::FileSystem for NoFiles {
    fn read(&self, _path: &Path) -> std::io::Result<String> {
        Err(std::io::ErrorKind::NotFound.into())
    }
}

fn found(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/found")
        .join(target);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries.map(|e| e.expect("entry").path()).collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    files
}

#[test]
fn parse_inputs_found_by_fuzzing_parse() {
    let inputs = found("parse");
    assert!(
        !inputs.is_empty(),
        "fuzz/found/parse holds the parser's finds"
    );
    for path in inputs {
        let bytes = std::fs::read(&path).expect("readable");
        let text = String::from_utf8_lossy(&bytes);
        let parsed = conv_syntax::parse(conv_syntax::FileId(0), &text);
        std::hint::black_box(parsed);
    }
}

#[test]
fn check_inputs_found_by_fuzzing_check() {
    let inputs = found("check");
    assert!(
        !inputs.is_empty(),
        "fuzz/found/check holds the checker's finds"
    );
    for path in inputs.into_iter().chain(found("scenario")) {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let file = conv_syntax::SourceFile::new("fuzz.conv", None, text);
        let report = convc::check_source_with_fs(file, &NoFiles);
        let shown = convc::output::human(&report.diagnostics, &report.sources, false);
        std::hint::black_box(shown);
    }
}

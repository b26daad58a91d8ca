//! conv-sema: from parsed files to the checked scenario. Name resolution and
//! imports, the schema (every field's dimension, default and range), constant
//! folding with units, and the lowering into [`scenario::Scenario`] in SI
//! units. Every problem is a [`conv_syntax::Diagnostic`] with a stable code;
//! all of a file's problems are reported in one run.

pub mod children;
pub mod codes;
pub mod eval;
pub mod fields;
pub mod loader;
pub mod lower;
pub mod merge;
pub mod scenario;
pub mod schema;
pub mod suggest;

use conv_syntax::{Diagnostic, FileId, SourceFile, SourceMap};
use std::path::Path;

pub use loader::{FileSystem, RealFs};

/// The result of checking one root file.
#[derive(Debug)]
pub struct Checked {
    pub sources: SourceMap,
    pub root: FileId,
    /// Present only when there were no errors.
    pub scenario: Option<scenario::Scenario>,
    /// Syntax and semantic diagnostics, in file order.
    pub diagnostics: Vec<Diagnostic>,
}

/// Checks source text (from disk, stdin or an editor buffer).
pub fn check_source(root: SourceFile, fs: &dyn FileSystem) -> Checked {
    let (loaded, root_id) = loader::load(root, fs);
    let lowered = lower::lower(&loaded, root_id);
    let mut diagnostics = loaded.diagnostics.clone();
    diagnostics.extend(lowered.diagnostics);
    sort_diagnostics(&mut diagnostics);
    Checked {
        sources: loaded.sources,
        root: root_id,
        scenario: lowered.scenario,
        diagnostics,
    }
}

/// Reads and checks a file on disk.
pub fn check_file(path: &Path) -> std::io::Result<Checked> {
    let text = std::fs::read_to_string(path)?;
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    Ok(check_source(
        SourceFile::new(path.display().to_string(), Some(canonical), text),
        &RealFs,
    ))
}

/// Orders diagnostics by file and position; diagnostics without a span last.
pub fn sort_diagnostics(diags: &mut [Diagnostic]) {
    diags.sort_by_key(|d| {
        d.primary_span()
            .map_or((u32::MAX, u32::MAX), |s| (s.file.0, s.start))
    });
}

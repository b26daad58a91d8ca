//! Any text through the whole `convc check` pipeline - parse, check, the
//! static design checks - and the human rendering of its diagnostics, as
//! `convc check` runs it. Imports see a file system without files, so an
//! input cannot make the target read the machine's files.

#![no_main]

use libfuzzer_sys::fuzz_target;

struct NoFiles;

impl conv_sema::FileSystem for NoFiles {
    fn read(&self, _path: &std::path::Path) -> std::io::Result<String> {
        Err(std::io::ErrorKind::NotFound.into())
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = conv_syntax::SourceFile::new("fuzz.conv", None, text.to_string());
    let report = convc::check_source_with_fs(file, &NoFiles);
    let shown = convc::output::human(&report.diagnostics, &report.sources, false);
    std::hint::black_box(shown);
});

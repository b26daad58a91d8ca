//! Any bytes through the parser: it must return a tree and diagnostics,
//! never panic, overflow its stack or hang. Bytes that are not UTF-8 are
//! read as `convc check` would report them: lossily, after its own error.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let parsed = conv_syntax::parse(conv_syntax::FileId(0), &text);
    std::hint::black_box(parsed);
});

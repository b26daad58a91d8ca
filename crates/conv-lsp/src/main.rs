//! `convc-lsp`: the language server on stdin/stdout.

fn main() {
    let status = conv_lsp::serve(std::io::stdin(), std::io::stdout());
    // The reader thread may still be blocked reading stdin; exiting the
    // process ends it.
    std::process::exit(status);
}

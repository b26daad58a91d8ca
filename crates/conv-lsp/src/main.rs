//! `convc-lsp`: the language server on stdin/stdout.

fn main() -> std::process::ExitCode {
    let (connection, io_threads) = lsp_server::Connection::stdio();
    let result = conv_lsp::serve(&connection);
    drop(connection);
    let joined = io_threads.join();
    match (result, joined) {
        (Ok(()), Ok(())) => std::process::ExitCode::SUCCESS,
        (Err(e), _) => {
            eprintln!("convc-lsp: {e}");
            std::process::ExitCode::FAILURE
        }
        (_, Err(e)) => {
            eprintln!("convc-lsp: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

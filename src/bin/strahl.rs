//! The `strahl` command; everything it does is in [`strahl::cli`], where the
//! tests and the command-line fuzz target reach it too.

fn main() -> std::process::ExitCode {
    strahl::cli::main(std::env::args_os())
}

//! The `wangfab` command line: parses arguments, calls the library, reports.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

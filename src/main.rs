//! The `wangfab` command line: parses arguments, calls the library, reports.

mod cli;

/// See Cargo.toml: the tilers' many small buffers allocate faster than under the system's malloc.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    cli::main()
}

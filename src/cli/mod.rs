//! Subcommands. Each `run` returns the exit code; an `Err` is printed as one line and exits 2.

mod brick;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "wangfab", version, about = "Fabricable Wang-tile halftones and brick Wang tilings")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Complete a brick Wang tiling of a board, or prove that none exists.
    Brick(brick::BrickArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Brick(args)) => brick::run(args),
        None => Ok(ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("wangfab: {err:#}");
            ExitCode::from(2)
        }
    }
}

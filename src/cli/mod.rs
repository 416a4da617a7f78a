//! Subcommands. Each `run` returns the exit code; an `Err` is printed as one line and exits 2.

mod bench;
mod brick;
mod choices;
mod device;
mod export;
mod grid;
mod memory;
mod multiscale;
mod outputs;
mod process;
mod render;
mod stages;
mod sweep;
mod tile;
mod tileset;
#[cfg(feature = "viewer")]
mod view;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "wangfab", version, about = "Fabricable Wang-tile halftones and brick Wang tilings")]
#[command(after_help = "With no subcommand, tiles the shipped sample image into out/.")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Tile an image or density field with multi-scale Wang tiles and write the plan and renders.
    Tile(tile::TileArgs),
    /// Build the representative elementary tile set, print it and write it as JSON.
    Tileset(tileset::TilesetArgs),
    /// Re-render a saved plan.
    Render(render::RenderArgs),
    /// Tile over a range of psi and write the error / pieces / types trade-off (CSV and plot).
    Sweep(sweep::SweepArgs),
    /// Complete a brick Wang tiling of a board, or prove that none exists.
    Brick(brick::BrickArgs),
    /// Write a plan's fabrication files: cut files (SVG, DXF, STL), cutting sheets, assembly guide, BOM.
    Export(export::ExportArgs),
    /// Time the standard workloads on the CPU and the GPU, each checked, beside the machine's limits.
    Bench(bench::BenchArgs),
    /// Open the interactive viewer: live tiling, views, zoom, statistics, brick boards, export.
    #[cfg(feature = "viewer")]
    View(view::ViewArgs),
}

pub fn main() -> ExitCode {
    process::ensure_runtime_dir();
    process::remove_outputs_on_signals();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            // One line: clap's first line names the argument and the problem.
            let msg = e.to_string();
            eprintln!("wangfab: {}", msg.lines().next().unwrap_or("bad arguments").trim_start_matches("error: "));
            return ExitCode::from(2);
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Some(Command::Tile(args)) => tile::run(args),
        Some(Command::Tileset(args)) => tileset::run(args),
        Some(Command::Render(args)) => render::run(args),
        Some(Command::Sweep(args)) => sweep::run(args),
        Some(Command::Brick(args)) => brick::run(args),
        Some(Command::Export(args)) => export::run(args),
        Some(Command::Bench(args)) => bench::run(args),
        #[cfg(feature = "viewer")]
        Some(Command::View(args)) => view::run(args),
        None => tile::run_sample(),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("wangfab: {}", flags(&wangfab::one_line(&format!("{err:#}"))));
            ExitCode::from(2)
        }
    }
}

/// The library names its parameters by their fields (`kerf_mm`); the command line by its flags.
const PARAMETER_FLAGS: [(&str, &str); 10] = [
    ("min_feature_mm", "--min-feature-mm"),
    ("clearance_mm", "--clearance-mm"),
    ("thickness_mm", "--thickness-mm"),
    ("spacing_mm", "--spacing-mm"),
    ("joint_mm", "--joint-mm"),
    ("sheet_mm", "--sheet-mm"),
    ("tile_mm", "--tile-mm"),
    ("kerf_mm", "--kerf-mm"),
    ("max_types", "--max-types"),
    ("max_memory", "--max-memory"),
];

/// `message` with the library's parameter names replaced by the flags that set them.
fn flags(message: &str) -> String {
    PARAMETER_FLAGS.iter().fold(message.to_string(), |m, (name, flag)| m.replace(name, flag))
}

#[cfg(test)]
mod tests {
    #[test]
    fn parameter_names_become_flags() {
        assert_eq!(
            super::flags("kerf_mm 0.3 is wider than min_feature_mm 0.2"),
            "--kerf-mm 0.3 is wider than --min-feature-mm 0.2"
        );
    }
}

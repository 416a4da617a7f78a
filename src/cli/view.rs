//! `wangfab view [IMAGE|PLAN]`: the interactive viewer (cargo feature `viewer`).

use std::path::PathBuf;
use std::process::ExitCode;

use wangfab::viewer::{ViewerOptions, params::Params, recent::Recent};

#[derive(clap::Args)]
pub struct ViewArgs {
    /// Image, density field, plan, tile set or brick board to open.
    pub input: Option<PathBuf>,
    /// Columns of the first tiling.
    #[arg(long, default_value_t = 60)]
    pub cols: usize,
    /// psi of the first tiling.
    #[arg(long, default_value_t = 0.08)]
    pub psi: f64,
    /// Print one line per frame, and the time from a parameter change to its halftone on screen.
    #[arg(long)]
    pub log_timing: bool,
}

pub fn run(args: ViewArgs) -> anyhow::Result<ExitCode> {
    if !(4..=wangfab::viewer::params::MAX_COLS).contains(&args.cols) {
        anyhow::bail!("--cols {} must be in 4..={}", args.cols, wangfab::viewer::params::MAX_COLS);
    }
    if !(args.psi.is_finite() && (0.0..=wangfab::tiling::PSI_MAX).contains(&args.psi)) {
        anyhow::bail!("--psi {} must be a number in [0, {}]", args.psi, wangfab::tiling::PSI_MAX);
    }
    let options = ViewerOptions {
        path: args.input,
        log_timing: args.log_timing,
        params: Params { cols: args.cols, psi: args.psi, ..Params::default() },
        recent: Recent::default_file(),
        ..Default::default()
    };
    wangfab::viewer::run(options).map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

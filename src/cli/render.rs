//! `wangfab render PLAN`: re-render a saved plan.

use std::path::PathBuf;
use std::process::ExitCode;

use super::choices::DeviceArg;
use super::outputs::{check_px, pixels_per_cell, print_summary, write_outputs};
use super::stages::stage;
use wangfab::export::Staged;
use wangfab::plan::Plan;

#[derive(clap::Args)]
pub struct RenderArgs {
    /// A plan.json written by `wangfab tile`.
    pub plan: PathBuf,
    /// Output folder [default: the plan's folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Halftone pixels per cell [default: 32, fewer for walls over 16384 pixels a side].
    #[arg(long)]
    pub px: Option<usize>,
    /// Where the halftone is rendered.
    #[arg(long, value_enum, default_value_t = DeviceArg::Auto)]
    pub device: DeviceArg,
}

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    check_px(args.px)?;
    let mut times = Vec::new();
    let path = &args.plan;
    let plan: Plan = stage(&mut times, "load", || -> anyhow::Result<Plan> { Ok(Plan::open(path)?) })?;
    let out = args.out.clone().unwrap_or_else(|| match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    });
    let px = pixels_per_cell(args.px, &plan);
    let mut staged = Staged::new();
    let written = write_outputs(&plan, &out, px, false, args.device, &mut times, &mut staged)?;
    staged.commit()?;
    println!("wangfab: rendered {}", path.display());
    print_summary(&plan, &times, &written);
    Ok(ExitCode::SUCCESS)
}

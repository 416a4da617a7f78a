//! Writing a plan's outputs (plan.json, halftone.png, placement.png, error.png) all or nothing,
//! and the summary table.

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::choices::DeviceArg;
use super::stages::{format_times, stage};
use wangfab::export::{Staged, default_px, render_cells, write_error_map, write_placement_map};
use wangfab::gpu::write_halftone_on;
use wangfab::plan::Plan;

pub const MAX_PX: usize = 1024;

/// Checks `--px` before any work is done.
pub fn check_px(px: Option<usize>) -> anyhow::Result<()> {
    match px {
        Some(p) if !(1..=MAX_PX).contains(&p) => anyhow::bail!("--px {p} must be between 1 and {MAX_PX}"),
        _ => Ok(()),
    }
}

/// `--px` (checked by [`check_px`]), or the default lowered so that large walls stay a
/// manageable picture.
pub fn pixels_per_cell(px: Option<usize>, plan: &Plan) -> usize {
    px.unwrap_or_else(|| default_px(plan.grid.cols, plan.grid.rows))
}

/// Stages every output of `plan` in `out` (created on commit if needed).
pub fn write_outputs(
    plan: &Plan,
    out: &Path,
    px: usize,
    write_plan: bool,
    device: DeviceArg,
    times: &mut Vec<(&'static str, Duration)>,
    staged: &mut Staged,
) -> anyhow::Result<Vec<PathBuf>> {
    let tiles = render_cells(plan).map_err(|e| anyhow::anyhow!("cannot render the plan: {e}"))?;
    let mut written = Vec::new();
    if write_plan {
        let p = out.join("plan.json");
        staged.write(&p, plan.to_json().as_bytes())?;
        written.push(p);
    }
    let halftone = out.join("halftone.png");
    let place = super::device::place(device)?;
    stage(times, "render", || write_halftone_on(&place, &tiles, px, &halftone, staged))?;
    println!("wangfab: {}", super::device::line("halftone", "CPU", &place));
    let placement = out.join("placement.png");
    let error = out.join("error.png");
    write_placement_map(plan, &placement, staged)?;
    write_error_map(plan, &error, staged)?;
    written.extend([halftone, placement, error]);
    Ok(written)
}

/// The Table 1 row of the paper plus max error and stage times.
pub fn print_summary(plan: &Plan, times: &[(&'static str, Duration)], written: &[PathBuf]) {
    let s = &plan.stats;
    let per_size = |m: &wangfab::plan::SizeCounts| {
        let sizes: Vec<String> =
            m.iter().filter(|(k, _)| *k != "total").rev().map(|(k, v)| format!("{k}x{k}: {v}")).collect();
        format!("{} ({})", m.get("total").copied().unwrap_or(0), sizes.join(", "))
    };
    println!("  cells      {} x {} = {}", plan.grid.cols, plan.grid.rows, plan.grid.cols * plan.grid.rows);
    println!("  types      {}", per_size(&s.types));
    println!("  pieces     {}", per_size(&s.pieces));
    println!("  reduction  {:.1}%", 100.0 * s.reduction);
    println!("  mean error {:.2}%", 100.0 * s.mean_error);
    println!("  max error  {:.2}%", 100.0 * s.max_error);
    if let Some(p) = s.perceived_error {
        println!("  perceived  {:.2}% (Gaussian sigma {} cells)", 100.0 * p, s.sigma);
    }
    println!("  time       {}", format_times(times));
    for p in written {
        println!("  wrote      {}", p.display());
    }
}

//! `wangfab export PLAN`: the fabrication files of a saved plan (cut files per type, cutting
//! sheets, assembly guide, bill of materials, manufacturability check).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;

use wangfab::export::Staged;
use wangfab::export::fab::{ExportOptions, ExportReport, Page, export_staged};
use wangfab::plan::{Plan, validate};

const D: ExportOptions = ExportOptions::DEFAULT;
/// Violations printed; the rest are in check.csv.
const SHOWN: usize = 20;

/// The sizes of an export (shared by `export` and `tile --export`).
#[derive(clap::Args, Clone, Debug)]
pub struct ExportOpts {
    /// Side of one elementary cell, mm.
    #[arg(long, default_value_t = D.tile_mm, allow_negative_numbers = true)]
    pub tile_mm: f64,
    /// Width of the laser's cut, mm: cut paths run half of it outside the parts.
    #[arg(long, default_value_t = D.kerf_mm, allow_negative_numbers = true)]
    pub kerf_mm: f64,
    /// Joint size, mm: a tab's head diameter (hooks on thin edges reach 0.8 of it).
    #[arg(long, default_value_t = D.joint_mm, allow_negative_numbers = true)]
    pub joint_mm: f64,
    /// Play between mating joints, mm.
    #[arg(long, default_value_t = D.clearance_mm, allow_negative_numbers = true)]
    pub clearance_mm: f64,
    /// Narrowest black part the process makes, mm.
    #[arg(long, default_value_t = D.min_feature_mm, allow_negative_numbers = true)]
    pub min_feature_mm: f64,
    /// Plate thickness of the STL pieces, mm.
    #[arg(long, default_value_t = D.thickness_mm, allow_negative_numbers = true)]
    pub thickness_mm: f64,
    /// Also write an STL per tile type (3D printing).
    #[arg(long)]
    pub stl: bool,
    /// Sheet size WxH, mm.
    #[arg(long, default_value = "600x400", value_parser = parse_sheet, allow_negative_numbers = true)]
    pub sheet_mm: Sheet,
    /// Space between pieces on a sheet and around its edge, mm.
    #[arg(long, default_value_t = D.spacing_mm, allow_negative_numbers = true)]
    pub spacing_mm: f64,
    /// Paper of the assembly guide.
    #[arg(long, value_enum, default_value_t = D.page)]
    pub page: Page,
    /// Exit with code 1 when the manufacturability check finds problems (the files are written).
    #[arg(long)]
    pub strict: bool,
}

/// `--sheet-mm`: width and height.
#[derive(Clone, Copy, Debug)]
pub struct Sheet(pub [f64; 2]);

fn parse_sheet(s: &str) -> Result<Sheet, String> {
    let bad = || format!("{s:?} is not WxH in mm (e.g. 600x400)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok(Sheet([w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?]))
}

impl Default for ExportOpts {
    fn default() -> Self {
        ExportOpts {
            tile_mm: D.tile_mm,
            kerf_mm: D.kerf_mm,
            joint_mm: D.joint_mm,
            clearance_mm: D.clearance_mm,
            min_feature_mm: D.min_feature_mm,
            thickness_mm: D.thickness_mm,
            stl: D.stl,
            sheet_mm: Sheet(D.sheet_mm),
            spacing_mm: D.spacing_mm,
            page: D.page,
            strict: false,
        }
    }
}

impl ExportOpts {
    /// The options, checked on their own (before any plan is read or tiled).
    pub fn options(&self) -> anyhow::Result<ExportOptions> {
        let o = ExportOptions {
            tile_mm: self.tile_mm,
            kerf_mm: self.kerf_mm,
            joint_mm: self.joint_mm,
            clearance_mm: self.clearance_mm,
            min_feature_mm: self.min_feature_mm,
            thickness_mm: self.thickness_mm,
            stl: self.stl,
            sheet_mm: self.sheet_mm.0,
            spacing_mm: self.spacing_mm,
            page: self.page,
        };
        o.validate()?;
        Ok(o)
    }
}

#[derive(clap::Args)]
pub struct ExportArgs {
    /// A plan.json written by `wangfab tile`.
    pub plan: PathBuf,
    /// Output folder [default: export/ beside the plan].
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: ExportOpts,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    args.opts.options()?;
    let path = &args.plan;
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let plan: Plan = serde_json::from_str(&text).with_context(|| format!("{}: not a plan", path.display()))?;
    validate(&plan).map_err(|e| anyhow::anyhow!("{}: invalid plan: {e}", path.display()))?;
    let out = args.out.clone().unwrap_or_else(|| match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join("export"),
        _ => PathBuf::from("export"),
    });
    let start = Instant::now();
    let mut staged = Staged::new();
    let report = stage_export(&plan, &out, &args.opts, &mut staged)?;
    staged.commit()?;
    print_report(&report, &out, &args.opts, start)
}

/// Stages the fabrication files of `plan` in `out`.
pub fn stage_export(plan: &Plan, out: &Path, opts: &ExportOpts, staged: &mut Staged) -> anyhow::Result<ExportReport> {
    Ok(export_staged(plan, out, &opts.options()?, staged)?)
}

/// Prints what an export wrote into `out`; exit code 1 under `--strict` when the check found
/// problems.
pub fn print_report(report: &ExportReport, out: &Path, opts: &ExportOpts, start: Instant) -> anyhow::Result<ExitCode> {
    let options = opts.options()?;
    let pieces: usize = report.types.iter().map(|t| t.count).sum();
    let formats = if options.stl { "svg, dxf, stl" } else { "svg, dxf" };
    println!("wangfab: fabrication files in {}", out.display());
    println!("  types      {} ({formats}, {} mm cells)", report.types.len(), options.tile_mm);
    println!("  pieces     {pieces}");
    println!("  sheets     {} of {} x {} mm", report.sheets.len(), options.sheet_mm[0], options.sheet_mm[1]);
    println!("  guide      overview + {} pages ({:?})", report.pages, options.page);
    let problems = report.violations();
    if problems == 0 {
        println!("  check      ok");
    } else {
        let types = report.types.iter().filter(|t| !t.violations.is_empty()).count();
        println!("  check      {problems} problems in {types} types (all in check.csv)");
        let all = report.types.iter().flat_map(|t| t.violations.iter().map(move |v| (t, v)));
        for (t, v) in all.take(SHOWN) {
            println!("    type {}: {} {:.3} mm at ({:.2}, {:.2}) mm", t.id, v.problem.name(), v.width, v.at.x, v.at.y);
        }
    }
    println!("  time       {:.2}s", start.elapsed().as_secs_f64());
    Ok(if opts.strict && problems > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

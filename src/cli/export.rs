//! `wangfab export PLAN`: the fabrication files of a saved plan (cut files per type, cutting
//! sheets, assembly guide, bill of materials, manufacturability check).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use super::choices::PageArg;
use wangfab::export::Staged;
use wangfab::export::fab::{ExportOptions, ExportReport, FabProfile, export, export_staged};
use wangfab::plan::Plan;

const D: ExportOptions = ExportOptions::DEFAULT;
/// Violations printed; the rest are in check.csv.
const SHOWN: usize = 20;

/// The fabrication profile and its sizes (shared by `tileset`, `tile` and `export`): with
/// `--profile`, the named profile with the sizes given here overriding its own, which the tile set
/// is built for; without, the sizes of the export only (the default tile set is the paper's).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ProfileOpts {
    /// Fabrication profile the tile set is built for and the export checked against:
    /// laser-3mm (3 mm sheet on a laser) or print-pla (FDM printing). `export` takes the plan's
    /// own profile when this is not given.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(FabProfile::NAMES))]
    pub profile: Option<String>,
    /// Side of one elementary cell, mm [default: 30].
    #[arg(long, allow_negative_numbers = true)]
    pub tile_mm: Option<f64>,
    /// Width of the laser's cut, mm: cut paths run half of it outside the parts [default: 0.1].
    #[arg(long, allow_negative_numbers = true)]
    pub kerf_mm: Option<f64>,
    /// Joint size, mm: a tab's head diameter (hooks on thin edges reach 0.8 of it) [default: 2.5].
    #[arg(long, allow_negative_numbers = true)]
    pub joint_mm: Option<f64>,
    /// Play between neighbouring pieces, mm [default: 0.05].
    #[arg(long, allow_negative_numbers = true)]
    pub clearance_mm: Option<f64>,
    /// Narrowest black part the process makes, mm [default: 0.1].
    #[arg(long, allow_negative_numbers = true)]
    pub min_feature_mm: Option<f64>,
    /// Plate thickness of the STL pieces, mm [default: 3].
    #[arg(long, allow_negative_numbers = true)]
    pub thickness_mm: Option<f64>,
}

impl ProfileOpts {
    /// `p` with the sizes given here.
    fn apply(&self, mut p: FabProfile) -> FabProfile {
        let set = |v: &mut f64, o: Option<f64>| {
            if let Some(o) = o {
                *v = o;
            }
        };
        set(&mut p.tile_mm, self.tile_mm);
        set(&mut p.kerf_mm, self.kerf_mm);
        set(&mut p.joint_mm, self.joint_mm);
        set(&mut p.clearance_mm, self.clearance_mm);
        set(&mut p.min_feature_mm, self.min_feature_mm);
        set(&mut p.thickness_mm, self.thickness_mm);
        p
    }

    /// The profile asked for (`--profile` and the sizes given), checked.
    pub fn profile(&self) -> anyhow::Result<Option<FabProfile>> {
        let Some(name) = &self.profile else { return Ok(None) };
        let p = FabProfile::named(name).ok_or_else(|| anyhow::anyhow!("no profile {name:?}"))?;
        let p = self.apply(p);
        p.validate().map_err(|e| anyhow::anyhow!(e))?;
        Ok(Some(p))
    }

    /// The sizes of an export: the profile asked for, else the plan's (`recorded`), each with the
    /// sizes given here; without either, the defaults with the sizes given here.
    pub fn export_options(&self, recorded: Option<&FabProfile>, rest: &ExportOpts) -> anyhow::Result<ExportOptions> {
        let profile = match self.profile()? {
            Some(p) => Some(p),
            None => recorded.map(|p| self.apply(p.clone())),
        };
        let mut o = match &profile {
            Some(p) => ExportOptions::from_profile(p),
            None => {
                let d = FabProfile {
                    name: String::new(),
                    tile_mm: D.tile_mm,
                    kerf_mm: D.kerf_mm,
                    min_feature_mm: D.min_feature_mm,
                    clearance_mm: D.clearance_mm,
                    joint_mm: D.joint_mm,
                    thickness_mm: D.thickness_mm,
                };
                ExportOptions { profile: None, ..ExportOptions::from_profile(&self.apply(d)) }
            }
        };
        o.stl = rest.stl;
        o.sheet_mm = rest.sheet_mm.0;
        o.spacing_mm = rest.spacing_mm;
        o.page = rest.page.into();
        o.validate()?;
        Ok(o)
    }
}

/// The rest of an export's options (shared by `export` and `tile --export`).
#[derive(clap::Args, Clone, Debug)]
pub struct ExportOpts {
    /// Also write an STL per tile type (3D printing).
    #[arg(long)]
    pub stl: bool,
    /// Sheet size WxH, mm.
    #[arg(long, default_value = "600x400", value_parser = parse_sheet)]
    pub sheet_mm: Sheet,
    /// Space between pieces on a sheet and around its edge, mm.
    #[arg(long, default_value_t = D.spacing_mm, allow_negative_numbers = true)]
    pub spacing_mm: f64,
    /// Paper of the assembly guide.
    #[arg(long, value_enum, default_value_t = PageArg::from(D.page))]
    pub page: PageArg,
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
            stl: D.stl,
            sheet_mm: Sheet(D.sheet_mm),
            spacing_mm: D.spacing_mm,
            page: D.page.into(),
            strict: false,
        }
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
    pub fab: ProfileOpts,
    #[command(flatten)]
    pub opts: ExportOpts,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    args.fab.export_options(None, &args.opts)?;
    let path = &args.plan;
    let plan = Plan::open(path)?;
    let out = args.out.clone().unwrap_or_else(|| match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join("export"),
        _ => PathBuf::from("export"),
    });
    write(&plan, &out, &args.opts, &args.fab)
}

/// Exports `plan` into `out` with the sizes of `fab` (see [`ProfileOpts::export_options`]) and
/// prints what was written; exit code 1 under `--strict` when the check found problems. A plan
/// exported under a profile that cannot be cut with it is refused (an error, exit code 2).
pub fn write(plan: &Plan, out: &Path, opts: &ExportOpts, fab: &ProfileOpts) -> anyhow::Result<ExitCode> {
    let options = fab.export_options(plan.fab.as_ref(), opts)?;
    let start = Instant::now();
    let report = export(plan, out, &options)?;
    print_report(&report, out, &options, opts.strict, start)
}

/// Stages the fabrication files of `plan` in `out` (to be committed with the caller's files), with
/// the sizes of `fab`; returns the report and the sizes used.
pub fn stage_export(
    plan: &Plan,
    out: &Path,
    opts: &ExportOpts,
    fab: &ProfileOpts,
    staged: &mut Staged,
) -> anyhow::Result<(ExportReport, ExportOptions)> {
    let options = fab.export_options(plan.fab.as_ref(), opts)?;
    Ok((export_staged(plan, out, &options, staged)?, options))
}

/// Prints what an export wrote into `out`; exit code 1 under `strict` when the check found
/// problems.
pub fn print_report(
    report: &ExportReport,
    out: &Path,
    options: &ExportOptions,
    strict: bool,
    start: Instant,
) -> anyhow::Result<ExitCode> {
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
    Ok(if strict && problems > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

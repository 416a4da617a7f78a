//! `wangfab tile IMAGE`: density map, tile set, single-scale tiling, plan and renders.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;

use super::choices::{DeviceArg, RangeArg};
use super::export::{ExportOpts, print_report, stage_export};
use super::grid::GridArgs;
use super::multiscale::{Engine, MultiScaleArgs};
use super::outputs::{check_px, pixels_per_cell, print_summary, write_outputs};
use super::stages::stage;
use super::tileset::TileSetOpts;
use wangfab::density::{Mapping, density_map};
use wangfab::export::{Staged, check_writable};
use wangfab::limits::{check_rd_grid, number};
use wangfab::plan::validate;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::rd::{Aim, LAMBDA_MAX, tile_rd};
use wangfab::tiling::{PsiTarget, Tiled, allocate, objective_error, search_psi, tile_at};

/// The sample tiled by a bare `wangfab` (Greek coins, Brooklyn Museum, no known copyright).
const SAMPLE: &[u8] = include_bytes!("../../examples/sample.png");

#[derive(clap::Args)]
pub struct TileArgs {
    #[command(flatten)]
    pub grid: GridArgs,
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Halftone pixels per cell [default: 32, fewer for walls over 16384 pixels a side].
    #[arg(long)]
    pub px: Option<usize>,
    /// How densities are fitted into the tile set's range.
    #[arg(long, value_enum, default_value_t = RangeArg::Linear)]
    pub range: RangeArg,
    /// Matching threshold psi of the psi pipeline: the largest Eq. 1 error a 2x2 or 4x4 tile may
    /// have [default: 0.08]; selects the psi pipeline unless --strategy is given.
    #[arg(long, allow_negative_numbers = true)]
    pub psi: Option<f64>,
    /// The rate-distortion tiler's price of one piece, in units of cell error [default: 0.07].
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// At most N pieces, with the least error found (lambda, or psi, searched); below the fewest
    /// possible (every aligned superpixel at its largest size) a one-line error names it.
    #[arg(long, conflicts_with = "target_error")]
    pub target_pieces: Option<usize>,
    /// The fewest pieces found with error at most E (the mean cell error, or the perceived error
    /// under --objective perceived).
    #[arg(long, allow_negative_numbers = true)]
    pub target_error: Option<f64>,
    /// Where the matching kernel and the halftone renderer run.
    #[arg(long, value_enum, default_value_t = DeviceArg::Auto)]
    pub device: DeviceArg,
    #[command(flatten)]
    pub multiscale: MultiScaleArgs,
    #[command(flatten)]
    pub tileset: TileSetOpts,
    /// Also write the fabrication files (cut files, sheets, assembly guide, BOM) into <out>/export,
    /// with the sizes below.
    #[arg(long)]
    pub export: bool,
    #[command(flatten)]
    pub fab: ExportOpts,
}

/// The rate-distortion tiler's default price of a piece.
pub const DEFAULT_LAMBDA: f64 = 0.07;
/// The psi pipeline's default threshold.
pub const DEFAULT_PSI: f64 = 0.08;

/// Variants per class for a type budget of `types` with the rate-distortion tiler (measured on
/// the shipped images at 90 types: two variants beat one and three at 1000 and 2000 pieces).
pub fn variants_for(types: usize) -> usize {
    (types / 45).clamp(1, 3)
}

/// The psi pipeline's search returns its closest tiling when no psi meets the aim: an error then,
/// never a plan that looks like an answer.
pub fn missed_by_psi(
    tiled: &Tiled,
    target: Option<PsiTarget>,
    objective: wangfab::tiling::Objective,
) -> anyhow::Result<()> {
    let s = &tiled.plan.stats;
    match target {
        Some(PsiTarget::Pieces(n)) if s.pieces["total"] > n => anyhow::bail!(
            "the psi pipeline reaches no fewer than {} pieces (psi {:.2}), not {n}; --strategy rd meets any budget from the all-largest tiling up",
            s.pieces["total"],
            tiled.psi
        ),
        Some(PsiTarget::Error(e)) if objective_error(&tiled.plan, objective) > e => anyhow::bail!(
            "the psi pipeline reaches no error below {:.4} (psi {:.2}), not {e}",
            objective_error(&tiled.plan, objective),
            tiled.psi
        ),
        _ => Ok(()),
    }
}

/// Where the tiles come from: a tile set, or the type allocation search (`--max-types` with
/// `--target-pieces`, no `--variants` or `--tileset`), which builds its own.
enum Source {
    Set(TileSet),
    Allocate {
        types: usize,
        pieces: usize,
        params: TileSetParams,
    },
    /// The rate-distortion tiler under a type budget: 1 to [`variants_for`] variants per class
    /// tried, the least error kept.
    Variants {
        types: usize,
        params: TileSetParams,
    },
}

pub fn run(args: TileArgs) -> anyhow::Result<ExitCode> {
    check_px(args.px)?;
    if args.export {
        args.tileset.fab.export_options(None, &args.fab)?;
    }
    let mut times = Vec::new();
    let (field, rows) = stage(&mut times, "load", || args.grid.load())?;
    let engine = args.multiscale.engine(args.psi);
    if engine == Engine::Rd {
        check_rd_grid(args.grid.cols, rows, args.grid.memory.max_memory)?;
    }
    if engine != Engine::Rd && args.lambda.is_some() {
        anyhow::bail!("--lambda prices pieces for --strategy rd, not {engine:?}");
    }
    let opts = args.multiscale.options(&args.tileset, args.psi.unwrap_or(DEFAULT_PSI), args.grid.cols, rows)?;
    let target = match (args.target_pieces, args.target_error) {
        (Some(n), _) => Some(PsiTarget::Pieces(n)),
        (None, Some(e)) if e.is_finite() && e >= 0.0 => Some(PsiTarget::Error(e)),
        (None, Some(e)) => anyhow::bail!("--target-error {} must be a non-negative number", number(e)),
        (None, None) => None,
    };
    let lambda = args.lambda.unwrap_or(DEFAULT_LAMBDA);
    if !(lambda.is_finite() && (0.0..=LAMBDA_MAX).contains(&lambda)) {
        anyhow::bail!("--lambda {} must be a number in [0, {LAMBDA_MAX}]", number(lambda));
    }
    // A type budget with a piece budget and no tile set given: the psi pipeline's allocation
    // search builds them; the rate-distortion tiler takes variants by the budget.
    let free_set = args.tileset.tileset.is_none() && args.tileset.variants.is_none();
    let source = match (opts.max_types, args.target_pieces) {
        (Some(types), Some(pieces)) if free_set && engine != Engine::Rd => {
            Source::Allocate { types, pieces, params: args.tileset.params()? }
        }
        (Some(types), _) if free_set && engine == Engine::Rd => {
            Source::Variants { types, params: args.tileset.params()? }
        }
        _ => Source::Set(stage(&mut times, "tile set", || args.tileset.load_or_build())?),
    };
    let range = match &source {
        Source::Allocate { params, .. } | Source::Variants { params, .. } => params.density_range,
        Source::Set(set) => set.params.density_range,
    };
    let mapping = Mapping { mode: args.range.into(), range };
    let map = density_map(&field, args.grid.cols, rows, mapping);
    // Fail on an unusable output folder before any work (nothing is created until the end).
    check_writable(&args.out)?;
    let (scorer, device_line) = super::device::scorer(args.device)?;
    println!("wangfab: {device_line}");
    let scorer = scorer.as_ref();
    let tiled = match source {
        Source::Set(_) | Source::Variants { .. } if engine == Engine::Rd => {
            let aim = match target {
                Some(PsiTarget::Pieces(n)) => Aim::Pieces(n),
                Some(PsiTarget::Error(e)) => Aim::Error(e),
                None => Aim::Lambda(lambda),
            };
            let candidates: Vec<Option<TileSet>> = match source {
                Source::Set(set) => vec![Some(set)],
                Source::Variants { types, .. } => (1..=variants_for(types)).map(|_| None).collect(),
                Source::Allocate { .. } => unreachable!("the psi pipeline's allocation"),
            };
            let mut best: Option<(usize, wangfab::tiling::rd::RdTiled)> = None;
            let mut last_err = None;
            for (i, set) in candidates.into_iter().enumerate() {
                let set = match set {
                    Some(set) => set,
                    None => {
                        let params = TileSetParams { variants: i + 1, ..args.tileset.params()? };
                        stage(&mut times, "tile set", || args.tileset.build_with(params))?
                    }
                };
                match stage(&mut times, "tiling", || tile_rd(&set, &map, mapping, &opts, scorer, aim)) {
                    Ok(r) => {
                        let key = |r: &wangfab::tiling::rd::RdTiled| {
                            (objective_error(&r.plan, opts.objective), r.plan.stats.pieces["total"])
                        };
                        if best.as_ref().is_none_or(|(_, b)| key(&r).0 < key(b).0) {
                            best = Some((set.variants(), r));
                        }
                    }
                    Err(e) => last_err = Some(e),
                }
            }
            let Some((variants, r)) = best else {
                return Err(last_err.expect("a candidate ran").into());
            };
            let mu =
                r.mu.map_or(String::new(), |m| format!(", mu {m:.4} (types within {})", opts.max_types.unwrap_or(0)));
            println!(
                "wangfab: rate-distortion tiling, {variants} variant(s) per class, lambda {:.5}{mu}, {} dynamic types generated",
                r.lambda, r.dynamic_types
            );
            Tiled { psi: f64::NAN, plan: r.plan, levels: Vec::new() }
        }
        Source::Set(set) => {
            let tiled = stage(&mut times, "tiling", || match target {
                Some(t) => search_psi(&set, &map, mapping, &opts, scorer, t),
                None => tile_at(&set, &map, mapping, &opts, scorer, opts.psi),
            });
            missed_by_psi(&tiled, target, opts.objective)?;
            tiled
        }
        Source::Variants { .. } => unreachable!("chosen for the rate-distortion tiler only"),
        Source::Allocate { types, pieces, params } => {
            let generator = (args.tileset.generator.into(), args.tileset.seed);
            let a = stage(&mut times, "allocation", || {
                allocate(&params, &map, mapping, &opts, scorer, (types, pieces), generator)
            })?;
            let t = &a.tiled.plan.stats.types;
            let of = |k: &str| t.get(k).copied().unwrap_or(0);
            println!(
                "wangfab: allocation for {types} types and {pieces} pieces ({} tried): {} variant(s) per class, \
                 cap {} -> types 1x1 {}, 2x2 {}, 4x4 {}",
                a.tried.len(),
                a.variants,
                a.cap,
                of("1"),
                of("2"),
                of("4")
            );
            a.tiled
        }
    };
    let plan = tiled.plan;
    validate(&plan).map_err(|e| anyhow::anyhow!("internal error: the plan does not validate: {e}"))?;
    let px = pixels_per_cell(args.px, &plan);
    // The plan, its renders and (with --export) the cut files are committed together.
    let mut staged = Staged::new();
    let written = write_outputs(&plan, &args.out, px, true, args.device, &mut times, &mut staged)?;
    let export_dir = args.out.join("export");
    let export = match args.export {
        true => Some((Instant::now(), stage_export(&plan, &export_dir, &args.fab, &args.tileset.fab, &mut staged)?)),
        false => None,
    };
    staged.commit()?;
    if engine != Engine::Rd {
        println!(
            "wangfab: {} -> {:?} tiling, sizes {:?}, psi {:.4}",
            args.grid.image.display(),
            engine,
            opts.sizes,
            tiled.psi
        );
    }
    for l in tiled.levels.iter().filter(|l| l.k > 1) {
        println!(
            "  level {}x{}   {} pieces, dynamic: +{} types, +{} pieces",
            l.k,
            l.k,
            l.placed + l.dynamic_placed,
            l.dynamic_types,
            l.dynamic_placed
        );
    }
    print_summary(&plan, &times, &written);
    if let Some((start, (report, options))) = export {
        return print_report(&report, &export_dir, &options, args.fab.strict, start);
    }
    Ok(ExitCode::SUCCESS)
}

/// `wangfab` with no arguments: the shipped sample at 100 columns into `out/`.
pub fn run_sample() -> anyhow::Result<ExitCode> {
    let dir = std::env::temp_dir().join(format!("wangfab-sample-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let path = dir.join("sample.png");
    std::fs::write(&path, SAMPLE).with_context(|| format!("{}: cannot write", path.display()))?;
    let args = TileArgs {
        grid: GridArgs::of(path),
        psi: None,
        lambda: None,
        target_pieces: None,
        target_error: None,
        device: DeviceArg::Auto,
        multiscale: MultiScaleArgs::default(),
        out: Path::new("out").to_path_buf(),
        px: None,
        range: RangeArg::Linear,
        tileset: TileSetOpts::default(),
        export: false,
        fab: ExportOpts::default(),
    };
    let result = run(args);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

//! `wangfab tile IMAGE`: density map, tile set, single-scale tiling, plan and renders.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;

use super::export::{ExportOpts, write as write_export};
use super::multiscale::MultiScaleArgs;
use super::outputs::{check_px, pixels_per_cell, print_summary, write_outputs};
use super::stages::stage;
use super::tileset::TileSetOpts;
use wangfab::density::{Field, InputValues, LoadOptions, MAX_CELLS, Mapping, RangeMode, density_map, load_field};
use wangfab::gpu::{DeviceChoice, select_scorer};
use wangfab::plan::validate;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{PsiTarget, allocate, search_psi, tile_at};

/// The sample tiled by a bare `wangfab` (Greek coins, Brooklyn Museum, no known copyright).
const SAMPLE: &[u8] = include_bytes!("../../examples/sample.png");

#[derive(clap::Args)]
pub struct TileArgs {
    /// Image (PNG, JPEG, TIFF) or density field (16-bit PNG, .npy).
    pub image: PathBuf,
    /// Columns of elementary cells (rows follow the aspect ratio unless --rows is given).
    #[arg(long, default_value_t = 100)]
    pub cols: usize,
    #[arg(long)]
    pub rows: Option<usize>,
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Halftone pixels per cell [default: 32, fewer for walls over 16384 pixels a side].
    #[arg(long)]
    pub px: Option<usize>,
    /// How densities are fitted into the tile set's range.
    #[arg(long, value_enum, default_value_t = RangeMode::Linear)]
    pub range: RangeMode,
    /// What the input's values are.
    #[arg(long, value_enum, default_value_t = InputValues::Auto)]
    pub values: InputValues,
    /// Matching threshold psi: the largest Eq. 1 error a 2x2 or 4x4 tile may have.
    #[arg(long, default_value_t = 0.08)]
    pub psi: f64,
    /// Pick psi by binary search: the smallest error with at most N pieces.
    #[arg(long, conflicts_with = "target_error")]
    pub target_pieces: Option<usize>,
    /// Pick psi by binary search: the fewest pieces with error at most E (the mean cell error, or
    /// the perceived error under --objective perceived).
    #[arg(long)]
    pub target_error: Option<f64>,
    /// Where the matching kernel and the halftone renderer run.
    #[arg(long, value_enum, default_value_t = DeviceChoice::Auto)]
    pub device: DeviceChoice,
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

/// Rows for `cols` columns that keep the input's aspect ratio.
fn rows_for(cols: usize, width: usize, height: usize) -> usize {
    ((cols as f64 * height as f64 / width as f64).round() as usize).max(1)
}

/// Loads the input and sizes the grid: `--cols`, and `--rows` or the input's aspect ratio, within
/// the cells this build tiles. Shared by `tile` and `sweep`.
pub fn load_grid(
    image: &Path,
    values: InputValues,
    cols: usize,
    rows: Option<usize>,
) -> anyhow::Result<(Field, usize)> {
    if cols == 0 || rows == Some(0) {
        anyhow::bail!("--cols and --rows must be at least 1");
    }
    let field = load_field(image, LoadOptions { values })?;
    let rows = rows.unwrap_or_else(|| rows_for(cols, field.width, field.height));
    if cols.saturating_mul(rows) > MAX_CELLS {
        anyhow::bail!("{cols} x {rows} cells is more than the {MAX_CELLS} this build tiles");
    }
    Ok((field, rows))
}

/// Where the tiles come from: a tile set, or the type allocation search (`--max-types` with
/// `--target-pieces`, no `--variants` or `--tileset`), which builds its own.
enum Source {
    Set(TileSet),
    Allocate { types: usize, pieces: usize, params: TileSetParams },
}

pub fn run(args: TileArgs) -> anyhow::Result<ExitCode> {
    check_px(args.px)?;
    if args.export {
        args.tileset.fab.export_options(None, &args.fab)?;
    }
    let mut times = Vec::new();
    let (field, rows) = stage(&mut times, "load", || load_grid(&args.image, args.values, args.cols, args.rows))?;
    let opts = args.multiscale.options(&args.tileset, args.psi, args.cols, rows)?;
    // A type budget with a piece budget and no tile set given: the allocation search builds them.
    let source = match (opts.max_types, args.target_pieces) {
        (Some(types), Some(pieces)) if args.tileset.tileset.is_none() && args.tileset.variants.is_none() => {
            Source::Allocate { types, pieces, params: args.tileset.params()? }
        }
        _ => Source::Set(stage(&mut times, "tile set", || args.tileset.load_or_build())?),
    };
    let range = match &source {
        Source::Allocate { params, .. } => params.density_range,
        Source::Set(set) => set.params.density_range,
    };
    let mapping = Mapping { mode: args.range, range };
    let map = density_map(&field, args.cols, rows, mapping);
    // Fail on an unusable output folder before any work (it stays empty until the end).
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the output folder", args.out.display()))?;
    let (scorer, device_line) = select_scorer(args.device)?;
    println!("wangfab: {device_line}");
    let scorer = scorer.as_ref();
    let target = match (args.target_pieces, args.target_error) {
        (Some(n), _) => Some(PsiTarget::Pieces(n)),
        (None, Some(e)) if e.is_finite() && e >= 0.0 => Some(PsiTarget::Error(e)),
        (None, Some(e)) => anyhow::bail!("--target-error {e} must be a non-negative number"),
        (None, None) => None,
    };
    let tiled = match source {
        Source::Set(set) => stage(&mut times, "tiling", || match target {
            Some(t) => search_psi(&set, &map, mapping, &opts, scorer, t),
            None => tile_at(&set, &map, mapping, &opts, scorer, opts.psi),
        }),
        Source::Allocate { types, pieces, params } => {
            let generator = (args.tileset.generator, args.tileset.seed);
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
    let written = write_outputs(&plan, &args.out, px, true, args.device, &mut times)?;
    println!(
        "wangfab: {} -> {:?} tiling, sizes {:?}, psi {:.4}",
        args.image.display(),
        opts.strategy,
        opts.sizes,
        tiled.psi
    );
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
    if args.export {
        return write_export(&plan, &args.out.join("export"), &args.fab, &args.tileset.fab);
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
        image: path,
        cols: 100,
        rows: None,
        psi: 0.08,
        target_pieces: None,
        target_error: None,
        device: DeviceChoice::Auto,
        multiscale: MultiScaleArgs::default(),
        out: Path::new("out").to_path_buf(),
        px: None,
        range: RangeMode::Linear,
        values: InputValues::Auto,
        tileset: TileSetOpts::default(),
        export: false,
        fab: ExportOpts::default(),
    };
    let result = run(args);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

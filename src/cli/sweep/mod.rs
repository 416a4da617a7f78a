//! `wangfab sweep IMAGE --psi A:B:N`: tilings over a range of psi, as a CSV and a trade-off plot;
//! with `--types` and `--pieces`, the Pareto fronts of a grid of budgets ([`pareto`]).

mod pareto;

use std::path::PathBuf;
use std::process::ExitCode;

use super::choices::DeviceArg;
use super::grid::GridArgs;
use super::multiscale::MultiScaleArgs;
use super::tileset::TileSetOpts;
use wangfab::density::{Mapping, RangeMode, density_map};
use wangfab::export::{Staged, SweepPoint, write_sweep_plot};
use wangfab::tiling::tile_at;

#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub grid: GridArgs,
    /// psi range FROM:TO:STEPS (inclusive, STEPS >= 2).
    #[arg(long, default_value = "0.02:0.3:15")]
    pub psi: String,
    /// Type budgets for --pieces: one front per budget (pareto.csv, pareto.png).
    #[arg(long, value_delimiter = ',', requires = "pieces")]
    pub types: Option<Vec<usize>>,
    /// Piece budgets FROM:TO:STEPS (inclusive, evenly spaced): sweep budgets instead of psi and
    /// write the trade-off front of error against pieces (pareto.csv, pareto.png).
    #[arg(long)]
    pub pieces: Option<String>,
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Where the matching kernel runs.
    #[arg(long, value_enum, default_value_t = DeviceArg::Auto)]
    pub device: DeviceArg,
    #[command(flatten)]
    pub multiscale: MultiScaleArgs,
    #[command(flatten)]
    pub tileset: TileSetOpts,
}

/// The fields of a FROM:TO:STEPS range given to `flag`, or one line naming the flag and `rule`.
fn parse_steps<T: std::str::FromStr>(flag: &str, s: &str, rule: &str) -> anyhow::Result<(T, T, usize)> {
    let bad = || anyhow::anyhow!("{flag} {s:?} must be FROM:TO:STEPS with {rule}");
    let parts: Vec<&str> = s.split(':').collect();
    let [a, b, n] = parts[..] else { return Err(bad()) };
    let field = |x: &str| x.parse::<T>().map_err(|_| bad());
    Ok((field(a)?, field(b)?, n.parse().map_err(|_| bad())?))
}

/// `--psi FROM:TO:STEPS`: STEPS values evenly spaced from FROM to TO.
fn parse_range(s: &str) -> anyhow::Result<Vec<f64>> {
    const RULE: &str = "0 <= FROM <= TO <= 1 and STEPS in 2..=1000";
    let (a, b, n): (f64, f64, usize) = parse_steps("--psi", s, RULE)?;
    if !(a.is_finite() && b.is_finite() && 0.0 <= a && a <= b && b <= 1.0 && (2..=1000).contains(&n)) {
        anyhow::bail!("--psi {s:?} must be FROM:TO:STEPS with {RULE}");
    }
    Ok((0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect())
}

/// `--pieces FROM:TO:STEPS`: STEPS budgets evenly spaced from FROM to TO.
fn parse_pieces(s: &str) -> anyhow::Result<Vec<usize>> {
    const RULE: &str = "1 <= FROM <= TO and STEPS in 2..=100";
    let (a, b, n): (usize, usize, usize) = parse_steps("--pieces", s, RULE)?;
    if !(1 <= a && a <= b && (2..=100).contains(&n)) {
        anyhow::bail!("--pieces {s:?} must be FROM:TO:STEPS with {RULE}");
    }
    Ok((0..n).map(|i| a + (b - a) * i / (n - 1)).collect())
}

pub fn run(args: SweepArgs) -> anyhow::Result<ExitCode> {
    if let Some(pieces) = &args.pieces {
        return pareto::run(&args, args.types.as_deref(), &parse_pieces(pieces)?);
    }
    let psis = parse_range(&args.psi)?;
    let (field, rows) = args.grid.load()?;
    let opts = args.multiscale.options(&args.tileset, psis[0], args.grid.cols, rows)?;
    let set = args.tileset.load_or_build()?;
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    let map = density_map(&field, args.grid.cols, rows, mapping);
    wangfab::export::check_writable(&args.out)?;
    let (scorer, device_line) = crate::cli::device::scorer(args.device)?;
    println!("wangfab: {device_line}");
    let mut csv = String::from(
        "psi,pieces,pieces_4,pieces_2,pieces_1,types,types_4,types_2,types_1,reduction,mean_error,max_error\n",
    );
    let mut points = Vec::new();
    println!("{:>7} {:>8} {:>6} {:>10}", "psi", "pieces", "types", "mean err");
    for &psi in &psis {
        let s = tile_at(&set, &map, mapping, &opts, scorer.as_ref(), psi).plan.stats;
        let of = |m: &wangfab::plan::SizeCounts, k: &str| m.get(k).copied().unwrap_or(0);
        csv.push_str(&format!(
            "{psi:.6},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6}\n",
            of(&s.pieces, "total"),
            of(&s.pieces, "4"),
            of(&s.pieces, "2"),
            of(&s.pieces, "1"),
            of(&s.types, "total"),
            of(&s.types, "4"),
            of(&s.types, "2"),
            of(&s.types, "1"),
            s.reduction,
            s.mean_error,
            s.max_error
        ));
        println!(
            "{psi:>7.4} {:>8} {:>6} {:>9.2}%",
            of(&s.pieces, "total"),
            of(&s.types, "total"),
            100.0 * s.mean_error
        );
        points.push(SweepPoint {
            psi,
            pieces: of(&s.pieces, "total"),
            types: of(&s.types, "total"),
            mean_error: s.mean_error,
        });
    }
    let mut staged = Staged::new();
    let (csv_path, png_path) = (args.out.join("sweep.csv"), args.out.join("sweep.png"));
    staged.write(&csv_path, csv.as_bytes())?;
    write_sweep_plot(&points, &png_path, &mut staged)?;
    staged.commit()?;
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    Ok(ExitCode::SUCCESS)
}

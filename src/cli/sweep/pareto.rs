//! `wangfab sweep IMAGE --pieces A:B:N [--types T1,T2]`: the trade-off front of error against
//! pieces, per type budget. Each budget is tiled by the engine (the rate-distortion tiler by
//! default; the psi pipeline's allocation search for `--strategy optimize|paper`), and the front
//! is made monotone by construction: a tiling within a smaller budget also meets every larger
//! one, so a budget's tiling is the best of its own and those of the budgets below it.

use std::process::ExitCode;

use super::SweepArgs;
use crate::cli::multiscale::Engine;
use crate::cli::tile::{missed_by_psi, variants_for};
use wangfab::density::{Mapping, RangeMode, density_map};
use wangfab::export::{ParetoCurve, Staged, write_pareto_plot};
use wangfab::limits::check_rd_grid;
use wangfab::plan::Plan;
use wangfab::tileset::TileSetParams;
use wangfab::tiling::rd::{Aim, least_pieces, tile_rd};
use wangfab::tiling::{Objective, PsiTarget, allocate, objective_error, search_psi};

/// One budget's tiling: the plan, what chose it, and whether it was carried from a smaller budget.
struct Point {
    /// The piece budget.
    budget: usize,
    plan: Plan,
    variants: usize,
    /// lambda (rate-distortion) or psi.
    price: f64,
    carried: bool,
}

pub fn run(args: &SweepArgs, types: Option<&[usize]>, pieces: &[usize]) -> anyhow::Result<ExitCode> {
    if types.is_some_and(|t| t.is_empty() || t.contains(&0)) {
        anyhow::bail!("--types {:?} must list budgets of at least 1 type", types.unwrap_or_default());
    }
    let (field, rows) = args.grid.load()?;
    check_rd_grid(args.grid.cols, rows, args.grid.memory.max_memory)?;
    let engine = args.multiscale.engine(None);
    let opts = args.multiscale.options(&args.tileset, 0.0, args.grid.cols, rows)?;
    let p_min = least_pieces(args.grid.cols, rows, &opts.sizes, opts.keep_fine.as_deref());
    if engine == Engine::Rd && pieces[0] < p_min {
        anyhow::bail!("--pieces from {}: the fewest pieces of {} x {rows} cells is {p_min}", pieces[0], args.grid.cols);
    }
    wangfab::export::check_writable(&args.out)?;
    let (scorer, device_line) = crate::cli::device::scorer(args.device)?;
    println!("wangfab: {device_line}");
    let generator = (args.tileset.generator.into(), args.tileset.seed);
    let mut budgets: Vec<Option<usize>> = match types {
        Some(t) => t.iter().map(|&t| Some(t)).collect(),
        None => vec![None],
    };
    budgets.sort();
    budgets.dedup();
    let mut pieces = pieces.to_vec();
    pieces.sort();
    pieces.dedup();
    let mut csv = String::from(
        "types_budget,pieces_budget,variants,price,pieces,types,types_4,types_2,types_1,mean_error,perceived_error,carried,pareto\n",
    );
    println!(
        "{:>6} {:>7} {:>4} {:>8} {:>6} {:>9} {:>9}",
        "types", "budget", "V", "pieces", "used", "mean err", "perceived"
    );
    let error = |p: &Plan| objective_error(p, opts.objective);
    let mut curves = Vec::new();
    let mut below: Vec<Point> = Vec::new();
    for &t in &budgets {
        let free_set = args.tileset.tileset.is_none() && args.tileset.variants.is_none();
        let set = match (engine, t) {
            (Engine::Rd, Some(t)) if free_set => {
                Some(args.tileset.build_with(TileSetParams { variants: variants_for(t), ..args.tileset.params()? })?)
            }
            (Engine::Rd, _) | (_, None) => Some(args.tileset.load_or_build()?),
            _ => None,
        };
        let params = args.tileset.params()?;
        let mapping = Mapping { mode: RangeMode::Linear, range: params.density_range };
        let map = density_map(&field, args.grid.cols, rows, mapping);
        let mut row: Vec<Point> = Vec::new();
        for &p in &pieces {
            let own = match (engine, &set) {
                (Engine::Rd, Some(set)) => {
                    let o = wangfab::tiling::MultiScaleOptions { max_types: t, ..opts.clone() };
                    let r = tile_rd(set, &map, mapping, &o, scorer.as_ref(), Aim::Pieces(p))?;
                    Point { budget: p, plan: r.plan, variants: set.variants(), price: r.lambda, carried: false }
                }
                (_, Some(set)) => {
                    let r = search_psi(set, &map, mapping, &opts, scorer.as_ref(), PsiTarget::Pieces(p));
                    if missed_by_psi(&r, Some(PsiTarget::Pieces(p)), opts.objective).is_err() {
                        println!(
                            "{p:>14}: the psi pipeline reaches no fewer than {} pieces; budget left out",
                            r.plan.stats.pieces["total"]
                        );
                        continue;
                    }
                    Point { budget: p, plan: r.plan, variants: set.variants(), price: r.psi, carried: false }
                }
                (_, None) => {
                    let budget = (t.unwrap_or(usize::MAX), p);
                    let a = allocate(&params, &map, mapping, &opts, scorer.as_ref(), budget, generator)?;
                    Point { budget: p, plan: a.tiled.plan, variants: a.variants, price: a.tiled.psi, carried: false }
                }
            };
            // The best of this budget's own tiling, the one of the next smaller piece budget and
            // the one of the next smaller type budget: each meets this budget too.
            let mut best = own;
            for other in [row.last(), below.iter().find(|b| b.budget == p)].into_iter().flatten() {
                let meets =
                    other.plan.stats.pieces["total"] <= p && t.is_none_or(|t| other.plan.stats.types["total"] <= t);
                if meets && error(&other.plan) < error(&best.plan) {
                    best = Point { budget: p, plan: other.plan.clone(), carried: true, ..*other };
                }
            }
            let s = &best.plan.stats;
            println!(
                "{:>6} {p:>7} {:>4} {:>8} {:>6} {:>8.2}% {:>8.2}%{}",
                t.map_or("-".into(), |t| t.to_string()),
                best.variants,
                s.pieces["total"],
                s.types["total"],
                100.0 * s.mean_error,
                100.0 * s.perceived_error.unwrap_or(f64::NAN),
                if best.carried { " (carried)" } else { "" }
            );
            row.push(best);
        }
        // The front: tilings that no other of this budget beats on both pieces and error.
        let front: Vec<bool> = row
            .iter()
            .map(|r| {
                let (rp, re) = (r.plan.stats.pieces["total"], error(&r.plan));
                !row.iter().any(|o| {
                    let (op, oe) = (o.plan.stats.pieces["total"], error(&o.plan));
                    (op <= rp && oe < re) || (op < rp && oe <= re)
                })
            })
            .collect();
        let mut points = Vec::new();
        for (r, &on_front) in row.iter().zip(&front) {
            let p = r.budget;
            let s = &r.plan.stats;
            let of = |k: &str| s.types.get(k).copied().unwrap_or(0);
            csv.push_str(&format!(
                "{},{p},{},{:.6},{},{},{},{},{},{:.6},{:.6},{},{on_front}\n",
                t.map_or(String::new(), |t| t.to_string()),
                r.variants,
                r.price,
                s.pieces["total"],
                of("total"),
                of("4"),
                of("2"),
                of("1"),
                s.mean_error,
                s.perceived_error.unwrap_or(f64::NAN),
                r.carried
            ));
            if on_front {
                points.push((s.pieces["total"], error(&r.plan)));
            }
        }
        points.sort_by_key(|p| p.0);
        points.dedup_by_key(|p| p.0);
        curves.push(ParetoCurve { types: t, points });
        below = row;
    }
    let label = match opts.objective {
        Objective::Cell => "mean error",
        Objective::Perceived => "perceived error",
    };
    let mut staged = Staged::new();
    let (csv_path, png_path) = (args.out.join("pareto.csv"), args.out.join("pareto.png"));
    staged.write(&csv_path, csv.as_bytes())?;
    write_pareto_plot(&curves, label, &png_path, &mut staged)?;
    staged.commit()?;
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    Ok(ExitCode::SUCCESS)
}

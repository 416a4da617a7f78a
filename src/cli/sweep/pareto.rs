//! `wangfab sweep IMAGE --types T1,T2 --pieces A:B:N`: the grid of (types, pieces) budgets, each
//! tiled by the type allocation search, and the Pareto front of error against pieces per budget.

use std::process::ExitCode;

use super::SweepArgs;
use crate::cli::tile::load_grid;
use wangfab::density::{Mapping, RangeMode, density_map};
use wangfab::export::{ParetoCurve, Staged, write_pareto_plot};
use wangfab::gpu::select_scorer;
use wangfab::tiling::{Objective, allocate, objective_error};

pub fn run(args: &SweepArgs, types: &[usize], pieces: &[usize]) -> anyhow::Result<ExitCode> {
    if types.is_empty() || types.contains(&0) {
        anyhow::bail!("--types {types:?} must list budgets of at least 1 type");
    }
    let (field, rows) = load_grid(&args.image, args.values, args.cols, args.rows, args.memory.max_memory)?;
    let opts = args.multiscale.options(&args.tileset, 0.0, args.cols, rows)?;
    let params = args.tileset.params()?;
    let mapping = Mapping { mode: RangeMode::Linear, range: params.density_range };
    let map = density_map(&field, args.cols, rows, mapping);
    wangfab::export::check_writable(&args.out)?;
    let (scorer, device_line) = select_scorer(args.device)?;
    println!("wangfab: {device_line}");
    let generator = (args.tileset.generator, args.tileset.seed);
    let mut csv = String::from(
        "types_budget,pieces_budget,variants,cap,psi,pieces,types,types_4,types_2,types_1,mean_error,perceived_error,pareto\n",
    );
    let mut curves = Vec::new();
    println!(
        "{:>6} {:>7} {:>4} {:>8} {:>6} {:>9} {:>9}",
        "types", "budget", "V", "pieces", "used", "mean err", "perceived"
    );
    for &t in types {
        let mut rows = Vec::new();
        for &p in pieces {
            let a = allocate(&params, &map, mapping, &opts, scorer.as_ref(), (t, p), generator)?;
            let s = a.tiled.plan.stats.clone();
            let of = |k: &str| s.types.get(k).copied().unwrap_or(0);
            println!(
                "{t:>6} {p:>7} {:>4} {:>8} {:>6} {:>8.2}% {:>8.2}%",
                a.variants,
                s.pieces["total"],
                of("total"),
                100.0 * s.mean_error,
                100.0 * s.perceived_error.unwrap_or(f64::NAN)
            );
            rows.push((p, a, s));
        }
        // The front: tilings that no other of this budget beats on both pieces and error.
        let error = |r: &(usize, wangfab::tiling::Allocated, wangfab::plan::Stats)| {
            objective_error(&r.1.tiled.plan, opts.objective)
        };
        let front: Vec<bool> = rows
            .iter()
            .map(|r| {
                !rows.iter().any(|o| {
                    let (op, rp) = (o.2.pieces["total"], r.2.pieces["total"]);
                    (op <= rp && error(o) < error(r)) || (op < rp && error(o) <= error(r))
                })
            })
            .collect();
        let mut points = Vec::new();
        for (r, &on_front) in rows.iter().zip(&front) {
            let (p, a, s) = r;
            let of = |k: &str| s.types.get(k).copied().unwrap_or(0);
            csv.push_str(&format!(
                "{t},{p},{},{},{:.6},{},{},{},{},{},{:.6},{:.6},{on_front}\n",
                a.variants,
                a.cap,
                a.tiled.psi,
                s.pieces["total"],
                of("total"),
                of("4"),
                of("2"),
                of("1"),
                s.mean_error,
                s.perceived_error.unwrap_or(f64::NAN)
            ));
            if on_front {
                points.push((s.pieces["total"], error(r)));
            }
        }
        points.sort_by_key(|p| p.0);
        curves.push(ParetoCurve { types: t, points });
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

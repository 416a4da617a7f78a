//! The statistics of a plan, recomputed from its placements (the paper's Table 1 row plus max error).

use super::{Plan, SizeCounts, Stats, perceived_error};

/// The density each cell gets from the tile covering it, row-major (`NaN` where nothing covers it).
pub fn cell_densities(plan: &Plan) -> Vec<f64> {
    let cols = plan.grid.cols;
    let mut d = vec![f64::NAN; cols * plan.grid.rows];
    let index = plan.type_index();
    for p in &plan.placements {
        let Some(&t) = index.get(p.type_id.as_str()) else { continue };
        let t = &plan.tile_types[t];
        let rotated = t.rotated_density(p.rotation);
        for i in 0..t.size {
            for j in 0..t.size {
                if let Some(cell) = d.get_mut((p.row + i) * cols + p.col + j).filter(|_| p.col + j < cols) {
                    *cell = rotated[i * t.size + j];
                }
            }
        }
    }
    d
}

/// Pieces and types per size, reduction 1 - pieces / cells, mean and max |target - density|, and
/// the perceived error at the plan's `stats.sigma`.
pub fn compute_stats(plan: &Plan) -> Stats {
    let mut pieces = SizeCounts::new();
    let mut types = SizeCounts::new();
    let index = plan.type_index();
    let mut used = vec![false; plan.tile_types.len()];
    for p in &plan.placements {
        if let Some(&t) = index.get(p.type_id.as_str()) {
            *pieces.entry(plan.tile_types[t].size.to_string()).or_default() += 1;
            used[t] = true;
        }
    }
    for (t, _) in used.iter().enumerate().filter(|(_, u)| **u) {
        *types.entry(plan.tile_types[t].size.to_string()).or_default() += 1;
    }
    let total_pieces = pieces.values().sum();
    let total_types = types.values().sum();
    pieces.insert("total".into(), total_pieces);
    types.insert("total".into(), total_types);
    let cells = plan.target.density.len();
    let density = cell_densities(plan);
    let errors = density.iter().zip(&plan.target.density).map(|(d, t)| (d - t).abs());
    let (sum, max) = errors.fold((0.0, 0.0f64), |(s, m), e| (s + e, m.max(e)));
    let sigma = plan.stats.sigma;
    Stats {
        pieces,
        types,
        reduction: 1.0 - total_pieces as f64 / cells.max(1) as f64,
        mean_error: sum / cells.max(1) as f64,
        max_error: max,
        perceived_error: Some(perceived_error(&plan.target.density, &density, plan.grid.cols, plan.grid.rows, sigma)),
        sigma,
    }
}

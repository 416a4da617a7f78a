//! Type allocation across sizes (issue 8): given a budget of T distinct types and P pieces,
//! how many elementary variants, 2x2, 4x4 and dynamic types to create.
//!
//! The candidates are the variants per class V = 1..=3 (24 V elementary types with 3 colours)
//! crossed with type caps C: T itself and every multiple of the class count (24 with 3 colours)
//! below it, with C at least the elementary count. Each is tiled by the psi search for P pieces under cap C (the
//! combined types covering the fewest cells dropped first, [`super::budget`]); the one with the
//! least error of the objective wins (then fewer pieces, fewer types, fewer variants). The
//! candidates of a budget on the ladder of caps include those of every smaller one, so along it
//! a larger budget never gives a higher error for the same pieces and seed.

use super::{MultiScaleOptions, PsiTarget, Tiled, objective_error, search_psi};
use crate::Error;
use crate::density::{DensityMap, Mapping};
use crate::matching::Scorer;
use crate::plan::Plan;
use crate::tileset::{TileSet, TileSetParams, class_count, generate::Generator};

/// The variants per class tried.
pub const MAX_ALLOCATED_VARIANTS: usize = 3;

/// The winning allocation and its tiling.
pub struct Allocated {
    pub variants: usize,
    /// The type cap its tiling was trimmed to (at most the budget).
    pub cap: usize,
    pub tiled: Tiled,
    pub set: TileSet,
    /// Every candidate: (variants, cap, objective error, pieces, types).
    pub tried: Vec<(usize, usize, f64, usize, usize)>,
}

/// Searches the allocations for `budget` types and `pieces` pieces (see the module docs). The
/// tile sets are built from `params` (its `variants` ignored) with combined tiles of `opts.sizes`.
pub fn allocate(
    params: &TileSetParams,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
    (budget, pieces): (usize, usize),
    (generator, seed): (Generator, u64),
) -> Result<Allocated, Error> {
    let mut best: Option<Allocated> = None;
    let mut tried = Vec::new();
    for variants in 1..=MAX_ALLOCATED_VARIANTS {
        let mut set = TileSet::build(TileSetParams { variants, ..params.clone() })?;
        let elementary = set.elementary.len();
        // Caps below the budget step by one variant of every class.
        let step = class_count(params.colors);
        let caps: Vec<usize> =
            (1..).map(|i| i * step).take_while(|&c| c < budget).chain([budget]).filter(|&c| c >= elementary).collect();
        if caps.is_empty() {
            continue;
        }
        set.add_rcs(&opts.sizes, generator, seed);
        for cap in caps {
            let o = MultiScaleOptions { max_types: Some(cap), ..opts.clone() };
            let tiled = search_psi(&set, map, mapping, &o, scorer, PsiTarget::Pieces(pieces));
            let key = rank(&tiled.plan, opts.objective, budget, pieces);
            let s = &tiled.plan.stats;
            tried.push((variants, cap, key.1, s.pieces["total"], s.types["total"]));
            let better = best.as_ref().is_none_or(|b| {
                let other = rank(&b.tiled.plan, opts.objective, budget, pieces);
                key.0.cmp(&other.0).then(key.1.total_cmp(&other.1)).then(key.2.cmp(&other.2)).is_lt()
            });
            if better {
                best = Some(Allocated { variants, cap, tiled, set: set.clone(), tried: Vec::new() });
            }
        }
    }
    let mut best = best.ok_or_else(|| {
        let classes = class_count(params.colors);
        Error::Param(format!("max_types {budget} is below the {classes} elementary types of the tile set"))
    })?;
    best.tried = tried;
    Ok(best)
}

/// The order of candidates: meeting both budgets first, then the objective's error, then fewer
/// pieces and fewer types (the candidates come in order of fewer variants, kept on ties).
fn rank(plan: &Plan, objective: super::Objective, budget: usize, pieces: usize) -> (bool, f64, (usize, usize)) {
    let s = &plan.stats;
    let (p, t) = (s.pieces["total"], s.types["total"]);
    (p > pieces || t > budget, objective_error(plan, objective), (p, t))
}

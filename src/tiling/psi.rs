//! Choosing psi for a budget (section 6, "Parameters"): binary search over psi for the smallest
//! error within a piece budget, or the fewest pieces within an error bound.

use super::{LevelReport, MultiScaleOptions, Objective, tile_multiscale};
use crate::density::{DensityMap, Mapping};
use crate::matching::Scorer;
use crate::plan::Plan;
use crate::tileset::TileSet;

/// The largest psi searched; beyond it every superpixel takes its best large tile.
pub const PSI_MAX: f64 = 0.6;
const STEPS: usize = 14;

/// What the search aims for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PsiTarget {
    /// At most this many pieces, with the smallest psi (hence error) that reaches it.
    Pieces(usize),
    /// Error (of the objective, see [`objective_error`]) at most this, with the largest psi (hence
    /// fewest pieces) that keeps it.
    Error(f64),
}

/// The outcome of a tiling at a given psi.
pub struct Tiled {
    pub psi: f64,
    pub plan: Plan,
    pub levels: Vec<LevelReport>,
}

/// The error an objective minimises: the mean cell error or the perceived error.
pub fn objective_error(plan: &Plan, objective: Objective) -> f64 {
    match objective {
        Objective::Cell => plan.stats.mean_error,
        Objective::Perceived => plan.stats.perceived_error.unwrap_or(f64::NAN),
    }
}

/// Tiles at `psi`.
pub fn tile_at(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
    psi: f64,
) -> Tiled {
    let opts = MultiScaleOptions { psi, ..opts.clone() };
    let (plan, levels) = tile_multiscale(set, map, mapping, &opts, scorer);
    Tiled { psi, plan, levels }
}

/// Bisection on psi in [0, PSI_MAX] for `target`; returns the tiling that meets it (or, when none
/// does, the one closest to it: psi = PSI_MAX for a piece budget, psi = 0 for an error bound).
pub fn search_psi(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
    target: PsiTarget,
) -> Tiled {
    search_psi_steps(set, map, mapping, opts, scorer, target, STEPS)
}

/// [`search_psi`] with `steps` bisection steps.
pub(crate) fn search_psi_steps(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
    target: PsiTarget,
    steps: usize,
) -> Tiled {
    let meets = |t: &Tiled| match target {
        PsiTarget::Pieces(n) => t.plan.stats.pieces["total"] <= n,
        PsiTarget::Error(e) => objective_error(&t.plan, opts.objective) <= e,
    };
    let at = |psi: f64| tile_at(set, map, mapping, opts, scorer, psi);
    // Pieces fall and the error grows as psi grows: a piece budget is easiest to meet at PSI_MAX
    // (search down for the smallest psi that meets it), an error bound at 0 (search up).
    let (mut good, mut bad) = match target {
        PsiTarget::Pieces(_) => (PSI_MAX, 0.0),
        PsiTarget::Error(_) => (0.0, PSI_MAX),
    };
    let mut best = at(good);
    if !meets(&best) {
        return best;
    }
    // Asked to stop: the best so far (its caller tells a stopped search from a finished one).
    for _ in (0..steps).take_while(|_| !opts.stop.requested()) {
        let mid = 0.5 * (good + bad);
        let t = at(mid);
        if meets(&t) {
            good = mid;
            best = t;
        } else {
            bad = mid;
        }
    }
    best
}

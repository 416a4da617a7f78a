//! Choosing psi for a budget (section 6, "Parameters"): binary search over psi for the smallest
//! error within a piece budget, or the fewest pieces within an error bound.

use super::{LevelReport, MultiScaleOptions, tile_multiscale};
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
    /// Mean error at most this, with the largest psi (hence fewest pieces) that keeps it.
    Error(f64),
}

/// The outcome of a tiling at a given psi.
pub struct Tiled {
    pub psi: f64,
    pub plan: Plan,
    pub levels: Vec<LevelReport>,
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
    let meets = |t: &Tiled| match target {
        PsiTarget::Pieces(n) => t.plan.stats.pieces["total"] <= n,
        PsiTarget::Error(e) => t.plan.stats.mean_error <= e,
    };
    let at = |psi: f64| tile_at(set, map, mapping, opts, scorer, psi);
    match target {
        // Pieces fall as psi grows: find the smallest psi that meets the budget.
        PsiTarget::Pieces(_) => {
            let mut best = at(PSI_MAX);
            if !meets(&best) {
                return best;
            }
            let (mut lo, mut hi) = (0.0, PSI_MAX);
            for _ in 0..STEPS {
                let mid = 0.5 * (lo + hi);
                let t = at(mid);
                if meets(&t) {
                    hi = mid;
                    best = t;
                } else {
                    lo = mid;
                }
            }
            best
        }
        // Error grows with psi: find the largest psi that keeps it.
        PsiTarget::Error(_) => {
            let mut best = at(0.0);
            if !meets(&best) {
                return best;
            }
            let (mut lo, mut hi) = (0.0, PSI_MAX);
            for _ in 0..STEPS {
                let mid = 0.5 * (lo + hi);
                let t = at(mid);
                if meets(&t) {
                    lo = mid;
                    best = t;
                } else {
                    hi = mid;
                }
            }
            best
        }
    }
}

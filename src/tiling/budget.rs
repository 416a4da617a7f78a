//! A budget on distinct tile types (issue 8): `--max-types T` counts every type a plan uses,
//! elementary variants, 2x2, 4x4 and dynamic tiles alike.
//!
//! A tiling that uses more types is trimmed: the combined types that cover the fewest cells are
//! dropped (they buy the least: each covers few cells that elementary tiles then take), the
//! allowance being the budget less the elementary types used, and the map is tiled again with
//! the kept ones only (dynamic tiles among them); a few rounds settle the elementary count, which
//! shifts as combined tiles go.

use std::collections::HashMap;

use super::hierarchical::{LevelReport, Levels};
use crate::plan::Plan;
use crate::tileset::TileSet;

/// Rounds of dropping at most (each tiles the map once more).
const ROUNDS: usize = 4;

/// Brings a tiling within `budget` types: `retile` tiles with a tile set restricted to the kept
/// combined tiles. Returns the last tiling (over the budget only when the elementary types alone
/// exceed it).
pub(super) fn within_budget(
    first: Levels,
    budget: usize,
    retile: impl Fn(&TileSet) -> Levels,
    set: &TileSet,
) -> (Plan, Vec<LevelReport>) {
    let mut now = first;
    for _ in 0..ROUNDS {
        let types = &now.plan.stats.types;
        let total = types.get("total").copied().unwrap_or(0);
        if total <= budget {
            break;
        }
        let elementary = types.get("1").copied().unwrap_or(0);
        let allowance = budget.saturating_sub(elementary);
        let mut cells: HashMap<&str, usize> = HashMap::new();
        let sizes: HashMap<&str, usize> = now.used.iter().map(|t| (t.id.as_str(), t.k * t.k)).collect();
        for p in &now.plan.placements {
            if let Some(&area) = sizes.get(p.type_id.as_str()) {
                *cells.entry(p.type_id.as_str()).or_default() += area;
            }
        }
        let mut ranked: Vec<_> = now.used.iter().collect();
        let area = |id: &str| cells.get(id).copied().unwrap_or(0);
        ranked.sort_by(|a, b| area(&b.id).cmp(&area(&a.id)).then(a.id.cmp(&b.id)));
        let mut restricted = set.clone();
        restricted.combined = ranked.into_iter().take(allowance).cloned().collect();
        now = retile(&restricted);
    }
    (now.plan, now.levels)
}

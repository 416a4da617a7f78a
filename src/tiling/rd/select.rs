//! Meeting a budget on distinct tile types (`--max-types T`): which combined tiles and interior
//! variants a tiling may use.
//!
//! Every boundary class keeps its RES tile (variant 0): the elementary level then completes any
//! edge colouring, so a tiling always exists, and T_min is the number of classes. Each other type
//! in use is worth what the tiling loses without it: for a combined tile, the sum over the blocks
//! it lies in of how much the block's optimum rises when it is taken away (the block step solved
//! again without it); for a variant, the error its cells gain from the next allowed variant.
//! The types worth least go first, until the types allowed fit the budget: a Lagrangian price
//! per type (mu) that the summary reports as the worth of the last type dropped.

use std::collections::BTreeMap;

use rayon::prelude::*;

use super::engine::{Allowed, Engine};
use super::state::{State, tuple_index};

/// The types a state uses: combined tiles by index, elementary tiles by index.
pub fn used(engine: &Engine, s: &State) -> (Vec<usize>, Vec<usize>) {
    let pad = engine.pad;
    let mut combined: Vec<usize> = s.pieces.iter().flatten().map(|p| p.tile).collect();
    combined.sort_unstable();
    combined.dedup();
    let n = engine.set.colors();
    let classes = engine.set.classes.len();
    let mut elementary = Vec::new();
    for r in 0..pad.real_rows {
        for c in (0..pad.real_cols).filter(|&c| !s.large[r * pad.cols + c]) {
            let tuple = tuple_index(n, s.edges.tuple(c, r));
            let class = engine.set.classes.classify_index(tuple).0;
            let v = engine.cells.variant(pad.target[r * pad.cols + c], tuple) as usize;
            elementary.push(v * classes + class);
        }
    }
    elementary.sort_unstable();
    elementary.dedup();
    (combined, elementary)
}

/// The worth of each used type that may be dropped (combined tiles and variants above 0), keyed
/// by (is elementary, index).
fn worth(engine: &Engine, s: &State, lambda: f32) -> BTreeMap<(bool, usize), f64> {
    let t = engine.tables();
    let (combined, _) = used(engine, s);
    let mut out = BTreeMap::new();
    // Each block's optimum with every tile, solved once for all the tiles it holds.
    let optimum: Vec<f32> = (0..s.pieces.len())
        .into_par_iter()
        .map(|b| if s.pieces[b].is_empty() { 0.0 } else { s.block_optimum(&t, lambda, b, None) })
        .collect();
    let per_tile: Vec<(usize, f64)> = combined
        .par_iter()
        .map(|&tile| {
            let blocks: Vec<usize> =
                (0..s.pieces.len()).filter(|&b| s.pieces[b].iter().any(|p| p.tile == tile)).collect();
            let loss =
                blocks.iter().map(|&b| (s.block_optimum(&t, lambda, b, Some(tile)) - optimum[b]) as f64).sum::<f64>();
            (tile, loss.max(0.0))
        })
        .collect();
    for (tile, w) in per_tile {
        out.insert((false, tile), w);
    }
    let pad = engine.pad;
    let n = engine.set.colors();
    let classes = engine.set.classes.len();
    for r in 0..pad.real_rows {
        for c in (0..pad.real_cols).filter(|&c| !s.large[r * pad.cols + c]) {
            let target = pad.target[r * pad.cols + c];
            let tuple = tuple_index(n, s.edges.tuple(c, r));
            let v = engine.cells.variant(target, tuple) as usize;
            if v == 0 {
                continue;
            }
            let class = engine.set.classes.classify_index(tuple).0;
            let gain = engine.cells.cost_without(target, tuple, v) - engine.cells.cost(target, tuple);
            *out.entry((true, v * classes + class)).or_default() += gain as f64;
        }
    }
    out
}

/// The types allowed within `budget` (at least the classes' RES tiles), from the types `s` uses
/// and their worth; `strict` counts every RES tile against the budget, used or not (so that no
/// later tiling can exceed it); the combined tiles `keep` stay first. Returns the allowed set and
/// the worth of the last type dropped.
pub fn within(engine: &Engine, s: &State, lambda: f32, budget: usize, strict: bool, keep: &[usize]) -> (Allowed, f64) {
    let classes = engine.set.classes.len();
    let (_, elementary) = used(engine, s);
    let mandatory = if strict { classes } else { elementary.iter().filter(|&&i| i < classes).count() };
    let slots = budget.saturating_sub(mandatory);
    let mut ranked: Vec<((bool, usize), f64)> = worth(engine, s, lambda).into_iter().collect();
    // Kept tiles first, whatever they are worth here.
    for &k in keep {
        match ranked.iter_mut().find(|r| r.0 == (false, k)) {
            Some(r) => r.1 = f64::INFINITY,
            None => ranked.push(((false, k), f64::INFINITY)),
        }
    }
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut allowed = Allowed {
        elementary: (0..engine.set.elementary.len()).map(|i| i < classes).collect(),
        combined: vec![false; engine.set.combined.len()],
    };
    for &((elementary, i), _) in ranked.iter().take(slots) {
        if elementary { allowed.elementary[i] = true } else { allowed.combined[i] = true }
    }
    let mu = ranked.get(slots).map_or(0.0, |r| r.1);
    (allowed, mu)
}

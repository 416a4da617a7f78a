//! The paper's greedy single-scale tiling: raster order, each cell choosing its free edges.

use super::EdgeGrid;
use super::optimize::{CellCost, Constraints, FREE};

/// Visits the active cells in raster order; each picks the colours of its edges that are neither
/// fixed nor chosen by an earlier cell (east and south, plus north / west on the first row / column
/// or next to inactive cells) minimising its own error. Ties go to the lowest colours.
pub fn scanline_edges<C: CellCost>(
    cost: &C,
    colors: usize,
    cols: usize,
    rows: usize,
    constraints: Option<&Constraints>,
) -> EdgeGrid {
    let mut g = match constraints {
        Some(k) => k.fixed.clone(),
        None => {
            let mut g = EdgeGrid::new(cols, rows);
            g.h.fill(FREE);
            g.v.fill(FREE);
            g
        }
    };
    let n = colors as u8;
    for r in 0..rows {
        for c in 0..cols {
            if constraints.is_some_and(|k| !k.active[r * cols + c]) {
                continue;
            }
            let slots = [r * cols + c, r * (cols + 1) + c + 1, (r + 1) * cols + c, r * (cols + 1) + c];
            let current = g.tuple(c, r);
            let options = |x: u8| if x == FREE { 0..n } else { x..x + 1 };
            let mut best = (f32::INFINITY, current);
            for no in options(current[0]) {
                for e in options(current[1]) {
                    for so in options(current[2]) {
                        for w in options(current[3]) {
                            let t = [no, e, so, w];
                            let i = t.iter().fold(0, |acc, &x| acc * colors + x as usize);
                            let err = cost.cost(c, r, i);
                            if err < best.0 {
                                best = (err, t);
                            }
                        }
                    }
                }
            }
            let [no, e, so, w] = best.1;
            (g.h[slots[0]], g.v[slots[1]], g.h[slots[2]], g.v[slots[3]]) = (no, e, so, w);
        }
    }
    // Edges that touch no active cell (inside larger tiles) keep no meaning; give them colour 0.
    g.h.iter_mut().chain(g.v.iter_mut()).filter(|x| **x == FREE).for_each(|x| *x = 0);
    g
}

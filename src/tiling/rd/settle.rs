//! Which blocks a change of the piece tables can move, so that the descent after new dynamic tiles
//! or refitted ones steps only those.
//!
//! A block is *settled* when its last step gave what it holds and nothing that step read has
//! changed since (a descent ends with most blocks settled). Once the tables change, its step can
//! give something else only if some tiling of the block got cheaper than what it holds, and every
//! tiling that got cheaper uses a changed entry: a fallen entry of a piece inside the block, or
//! the entry of a combined piece beyond its border that prices a colour of the border edges the
//! step frees (see [`State::block_phase`]). A relaxation of the block step bounds each such
//! tiling from below: the edges between the quadrants are freed, so that each quadrant (or the
//! whole block, as one piece) is tiled alone with the unary costs of its own border edges. A
//! block all of whose bounds exceed what it holds stays settled: its step would give what it
//! holds. Exact, with a margin far above the rounding of the steps' sums.

use rayon::prelude::*;

use super::block::MAX_COLORS;
use super::pieces::{PieceTable, TableChanges};
use super::state::{OwnedProblem, State, Tables, block_origin, piece_sides, tuple_index};

/// The margin, relative to a block's cost, by which every bound must exceed what the block holds
/// for it to stay settled.
const MARGIN: f64 = 1e-4;

impl State {
    /// Marks in `dirty` (blocks row-major) the settled blocks, those not marked, whose step could
    /// now give other than what they hold, the piece tables of `t` having changed by `changes`
    /// (see the module docs); the others stay settled.
    pub fn unsettled(&self, t: &Tables, changes: &TableChanges, lambda: f32, dirty: &mut [bool]) {
        let moved: Vec<bool> =
            (0..dirty.len()).into_par_iter().map(|b| !dirty[b] && could_change(self, t, changes, lambda, b)).collect();
        for (d, m) in dirty.iter_mut().zip(moved) {
            *d |= m;
        }
    }
}

/// Whether the step of settled block `b` could now give other than what it holds.
fn could_change(s: &State, t: &Tables, changes: &TableChanges, lambda: f32, b: usize) -> bool {
    let pad = t.pad;
    let (bs, n) = (pad.block, t.colors);
    let nt = n.pow(4);
    let (x0, y0) = block_origin(pad, b);
    let superpixel = |k: usize, x: usize, y: usize| (y / k) * (pad.cols / k) + x / k;
    let changed = |k: usize, x: usize, y: usize, tuple: usize| {
        changes.of(k).is_some_and(|c| c.changed(superpixel(k, x, y), tuple))
    };
    let lambda = lambda as f64;
    // What the block holds, at the step's costs. A piece whose entry changed, or whose entry
    // another tile now gives first, changes what the block holds itself.
    let mut held = 0.0;
    for p in &s.pieces[b] {
        let tuple = tuple_index(n, piece_sides(&s.edges, p));
        if changed(p.k, p.x, p.y, tuple) {
            return true;
        }
        let table = if p.k == 4 { t.four } else { t.two }.expect("a piece comes from a table");
        let c = table.candidate(pad, p.x / p.k, p.y / p.k, tuple);
        if (c.tile, c.rotation) != (p.tile, p.rotation) {
            return true;
        }
        held += table.best(p.x / p.k, p.y / p.k)[tuple] as f64 + lambda;
    }
    let (problem, freed) = s.problem(t, b, true);
    for y in 0..bs {
        for x in (0..bs).filter(|&x| !s.large[(y0 + y) * pad.cols + x0 + x]) {
            let c = y * bs + x;
            held += problem.cell[c * nt + tuple_index(n, s.edges.tuple(x0 + x, y0 + y))] as f64
                + if problem.counted[c] { lambda } else { 0.0 };
        }
    }
    for side in 0..4 {
        for pos in 0..bs {
            let (cx, cy) = border_cell(bs, side, pos);
            let colour = s.edges.tuple(x0 + cx, y0 + cy)[side] as usize;
            held += problem.unary[(side * bs + pos) * MAX_COLORS + colour] as f64;
        }
    }

    let r = Relaxation::new(&problem, t, lambda, (x0, y0));
    let quads = r.quad.len();
    let rest = |q: usize| -> f64 { (0..quads).filter(|&o| o != q).map(|o| r.alone[o]).sum() };
    // Tilings with a fallen entry of a piece inside the block.
    let fallen = |part: &Option<Part>, k: usize, (ox, oy): (usize, usize)| match (part, changes.of(k)) {
        (Some(part), Some(c)) => part.least_of(n, c.row(superpixel(k, x0 + ox, y0 + oy))),
        _ => f64::INFINITY,
    };
    let mut bound = fallen(&r.whole, 4, (0, 0));
    for q in 0..quads {
        bound = bound.min(fallen(&r.quad[q], 2, r.corners[q]) + rest(q));
    }
    // Tilings that give the border edges of a freed piece a colour whose entry changed (every
    // colour when the entry of the sides it has changed, since each colour is priced against it).
    let forced = |part: &Option<Part>, d: usize, x: usize| part.as_ref().map_or(f64::INFINITY, |p| p.forced(n, d, x));
    for f in &freed {
        let p = s.pieces[f.block][f.index];
        let mut sides = piece_sides(&s.edges, &p);
        let their = (f.side + 2) % 4;
        let current = sides[their];
        let now = changed(p.k, p.x, p.y, tuple_index(n, sides));
        for c in (0..n as u8).filter(|&c| c != current) {
            sides[their] = c;
            if !now && !changed(p.k, p.x, p.y, tuple_index(n, sides)) {
                continue;
            }
            let c = c as usize;
            let whole = forced(&r.whole, f.side, c);
            for pos in f.pos..f.pos + f.len {
                let (cx, cy) = border_cell(bs, f.side, pos);
                let q = (cy / 2) * (bs / 2) + cx / 2;
                let cell = &r.cell[cy * bs + cx];
                let cells = r.cells[q] - cell.all + cell.forced(n, f.side, c);
                let quadrant = cells.min(forced(&r.quad[q], f.side, c)) + rest(q);
                bound = bound.min(quadrant.min(whole));
            }
        }
    }
    bound <= held + MARGIN * (1.0 + held.abs())
}

/// The local cell inside border edge `pos` of side `side` of a block of side `bs`.
fn border_cell(bs: usize, side: usize, pos: usize) -> (usize, usize) {
    match side {
        0 => (pos, 0),
        1 => (bs - 1, pos),
        2 => (pos, bs - 1),
        _ => (0, pos),
    }
}

/// The least of `cost(t) + unary[0][t_N] + .. + unary[3][t_W]` over the tuples t of `n`
/// colours, or over those with colour x on side d when `fixed` is (d, x).
fn least(n: usize, unary: &[[f64; MAX_COLORS]; 4], fixed: Option<(usize, usize)>, cost: impl Fn(usize) -> f64) -> f64 {
    let colours = |d: usize| match fixed {
        Some((f, x)) if f == d => x..x + 1,
        _ => 0..n,
    };
    let mut best = f64::INFINITY;
    for north in colours(0) {
        for east in colours(1) {
            let ne = unary[0][north] + unary[1][east];
            for south in colours(2) {
                let nes = ne + unary[2][south];
                let first = ((north * n + east) * n + south) * n;
                for west in colours(3) {
                    // As `f64::min`, without its NaN handling (no cost is NaN).
                    let c = cost(first + west) + nes + unary[3][west];
                    if c < best {
                        best = c;
                    }
                }
            }
        }
    }
    best
}

/// One part of a block tiled alone: a cell or a piece, its cost per tuple (`row` plus `add`:
/// lambda, when it counts) and the unary costs of its border edges summed per side and colour
/// (0 on sides inside the block).
struct Part<'a> {
    row: &'a [f32],
    add: f64,
    unary: [[f64; MAX_COLORS]; 4],
    /// The least cost over its tuples.
    all: f64,
}

impl<'a> Part<'a> {
    fn new(n: usize, row: &'a [f32], add: f64, unary: [[f64; MAX_COLORS]; 4]) -> Self {
        // Inside the block (every unary cost 0, which adds nothing exactly) the least is that of
        // the row, whose conversion and sum keep its order.
        let inside = unary.iter().all(|u| u[..n].iter().all(|&x| x == 0.0));
        let all = if inside {
            row.iter().fold(f32::INFINITY, |m, &x| if x < m { x } else { m }) as f64 + add
        } else {
            least(n, &unary, None, |t| row[t] as f64 + add)
        };
        Part { row, add, unary, all }
    }

    /// The least cost over the tuples that give side d colour x.
    fn forced(&self, n: usize, d: usize, x: usize) -> f64 {
        least(n, &self.unary, Some((d, x)), |t| self.row[t] as f64 + self.add)
    }

    /// The least cost over the tuples whose bit is set in `bits` (see [`super::pieces::Changes`]).
    fn least_of(&self, n: usize, bits: &[u64]) -> f64 {
        let cost =
            |t: usize| if bits[t / 64] >> (t % 64) & 1 == 1 { self.row[t] as f64 + self.add } else { f64::INFINITY };
        least(n, &self.unary, None, cost)
    }
}

/// The block step relaxed (see the module docs).
struct Relaxation<'a> {
    /// Each local cell alone (its error, lambda when it counts, the unary costs of its border
    /// edges).
    cell: Vec<Part<'a>>,
    /// Each quadrant's top-left local cell.
    corners: Vec<(usize, usize)>,
    /// Each quadrant's four cells, each alone.
    cells: Vec<f64>,
    /// Each quadrant's 2x2 piece (`None` where there are no 2x2 tiles).
    quad: Vec<Option<Part<'a>>>,
    /// Each quadrant alone: the less of its cells and its piece.
    alone: Vec<f64>,
    /// The block as one piece (blocks of side 4 with 4x4 tiles).
    whole: Option<Part<'a>>,
}

impl<'a> Relaxation<'a> {
    /// The relaxation of the step of the block at (x0, y0) with subproblem `problem`.
    fn new(problem: &'a OwnedProblem, t: &Tables<'a>, lambda: f64, (x0, y0): (usize, usize)) -> Self {
        let (bs, n) = (t.pad.block, t.colors);
        let nt = n.pow(4);
        // The unary costs of the edges a k x k part at (ox, oy) has on the block's border.
        let border = |ox: usize, oy: usize, k: usize| {
            let on = [oy == 0, ox + k == bs, oy + k == bs, ox == 0];
            let mut unary = [[0.0; MAX_COLORS]; 4];
            for d in (0..4).filter(|&d| on[d]) {
                let along = if d % 2 == 0 { ox..ox + k } else { oy..oy + k };
                for pos in along {
                    let costs = &problem.unary[(d * bs + pos) * MAX_COLORS..][..n];
                    for (sum, &u) in unary[d].iter_mut().zip(costs) {
                        *sum += u as f64;
                    }
                }
            }
            unary
        };
        let cell: Vec<Part> = (0..bs * bs)
            .map(|c| {
                let price = if problem.counted[c] { lambda } else { 0.0 };
                Part::new(n, &problem.cell[c * nt..][..nt], price, border(c % bs, c / bs, 1))
            })
            .collect();
        let corners: Vec<(usize, usize)> =
            (0..(bs / 2) * (bs / 2)).map(|q| ((q % (bs / 2)) * 2, (q / (bs / 2)) * 2)).collect();
        let piece = |table: Option<&'a PieceTable>, (ox, oy): (usize, usize), k: usize| {
            table.map(|tb| Part::new(n, tb.best((x0 + ox) / k, (y0 + oy) / k), lambda, border(ox, oy, k)))
        };
        let cells: Vec<f64> = corners
            .iter()
            .map(|&(ox, oy)| {
                [(0, 0), (1, 0), (0, 1), (1, 1)].iter().map(|&(dx, dy)| cell[(oy + dy) * bs + ox + dx].all).sum()
            })
            .collect();
        let quad: Vec<Option<Part>> = corners.iter().map(|&corner| piece(t.two, corner, 2)).collect();
        let alone = cells.iter().zip(&quad).map(|(&c, p)| p.as_ref().map_or(c, |p| c.min(p.all))).collect();
        let whole = if bs == 4 { piece(t.four, (0, 0), 4) } else { None };
        Relaxation { cell, corners, cells, quad, alone, whole }
    }
}

#[cfg(test)]
mod tests {
    use super::super::cells::Padded;
    use super::super::engine::{Allowed, Engine, Strips};
    use crate::tiling::Stop;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Every block left settled after the tables change steps to what it holds, whether the
    /// entries fall (tiles allowed), rise (tiles taken away) or stay while other tiles give them
    /// (tiles swapped for copies), on random maps at several prices and both block sizes; some
    /// blocks are left settled and some are not; and a descent that steps first only the
    /// unsettled blocks ends where one that steps them all does.
    #[test]
    fn blocks_left_settled_step_to_what_they_hold() {
        let mut set = super::super::rcs_set();
        // Copies of every fifth combined tile, after the originals.
        let originals = set.combined.len();
        let copies: Vec<_> = set.combined.iter().step_by(5).cloned().collect();
        set.combined.extend(copies.into_iter().map(|mut t| {
            t.id = format!("{}-copy", t.id);
            t
        }));
        let allowed = |combined: &dyn Fn(usize) -> bool| Allowed {
            elementary: vec![true; set.elementary.len()],
            combined: (0..set.combined.len()).map(combined).collect(),
        };
        let all = allowed(&|i| i < originals);
        let some = allowed(&|i| i < originals && i % 3 != 0);
        let swapped = allowed(&|i| if i < originals { i % 5 != 0 } else { true });
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut settled, mut moved) = (0, 0);
        for case in 0..4 {
            let sizes: &[usize] = if case < 3 { &[1, 2, 4] } else { &[1, 2] };
            let map = super::super::smooth_map(&mut rng, 17 + 2 * case, 13 + case, (0.45, 0.35));
            let pad = Padded::new(&map, sizes.iter().copied().max().unwrap(), None);
            for lambda in [0.1, 0.02, 0.005] {
                for (from, to) in [(&some, &all), (&all, &some), (&all, &swapped)] {
                    let before = Engine::new(set.clone(), &pad, from.clone(), sizes);
                    let mut s = before.best_uniform().unwrap();
                    let mut dirty =
                        before.descend_from(&mut s, lambda, &Stop::default(), before.all_unsettled(), Strips::On);
                    let after = Engine::new(set.clone(), &pad, to.clone(), sizes);
                    s.unsettled(&after.tables(), &after.changes_from(&before), lambda, &mut dirty);
                    let t = after.tables();
                    for b in (0..dirty.len()).filter(|&b| !dirty[b]) {
                        let mut stepped = s.clone();
                        let changed = stepped.block_phase(&t, lambda, &[b]);
                        assert!(!changed.contains(&b), "case {case}, lambda {lambda}: block {b} moved");
                        assert_eq!(stepped.pieces[b], s.pieces[b], "case {case}, lambda {lambda}, block {b}");
                    }
                    settled += dirty.iter().filter(|&&d| !d).count();
                    moved += dirty.iter().filter(|&&d| d).count();
                    let (mut partial, mut full) = (s.clone(), s.clone());
                    after.descend_from(&mut partial, lambda, &Stop::default(), dirty, Strips::On);
                    after.descend(&mut full, lambda, &Stop::default());
                    assert_eq!(partial.edges, full.edges, "case {case}, lambda {lambda}");
                    assert_eq!(partial.pieces, full.pieces, "case {case}, lambda {lambda}");
                }
            }
        }
        assert!(settled > 0 && moved > 0, "{settled} settled, {moved} moved");
    }
}

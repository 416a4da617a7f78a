//! What the block steps computed, kept for steps that repeat it.
//!
//! A step whose whole problem (the unary costs of its border, the price, the versions of the
//! pieces' tables) and edges are those of the block's last step gives that step's solution again:
//! a block is stepped again whenever a neighbour changed, mostly where the change does not reach
//! its border. Else a quadrant's cell table in a block step (see [`CellTables`]) depends only on
//! its cells' costs and the unary costs of its border edges, not on the price of a piece, the
//! pieces' tables or the rest of the block. After new dynamic tiles, a refit or a new price, a
//! descent's first sweep solves every block again, mostly with the same borders as the last time,
//! and a block solved again because a neighbour changed has quadrants that do not touch the
//! change; those quadrants take their tables from here. The memo changes no result: a solution is
//! used only for the problem and edges it was computed for, a table only for the quadrant and
//! border costs it was computed for, and both only with the cell table they were computed with.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};

use super::block::{BlockProblem, BlockSolution, CellTables, MAX_COLORS, quadrant_border, solve_with};
use super::cells::CellTable;

/// The memory the memo may take at most: the blocks beyond the slots it holds (in raster order)
/// compute their tables every time.
const MEMO_BYTES: usize = 64 << 20;

/// One block's quadrant tables, each with the border costs it was computed for (as bits), and
/// its last step.
#[derive(Default)]
struct Slot {
    quadrants: [Option<(Vec<u32>, Vec<f32>)>; 4],
    last: Option<(StepKey, BlockSolution)>,
}

/// Everything a block step depends on beyond its cells' costs (which the memo is prepared for):
/// the versions of the pieces' tables, the price and the unary costs (as bits), and the edges.
#[derive(PartialEq)]
struct StepKey {
    tables: Versions,
    lambda: u32,
    unary: Vec<u32>,
    h: Vec<u8>,
    v: Vec<u8>,
}

/// The versions of the piece tables of sides 2 and 4 a block problem's entries come from (0:
/// none), telling tables apart without comparing their entries (see [`next_version`]).
pub type Versions = [u64; 2];

/// A new version for a piece table made or changed: never given before.
pub fn next_version() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// The memo of one grid (see the module docs): a slot per block, for as many blocks as
/// [`MEMO_BYTES`] holds.
pub struct Memo {
    blocks: usize,
    /// Block side.
    b: usize,
    /// The elementary cells' table the slots were computed with.
    cells: Mutex<Option<CellTable>>,
    /// Made by the first [`Self::prepare`], which knows the colours.
    slots: OnceLock<Vec<Mutex<Slot>>>,
    /// Quadrants that took their tables from a slot.
    #[cfg(test)]
    hits: std::sync::atomic::AtomicUsize,
    /// Steps that took the last step's solution.
    #[cfg(test)]
    steps: std::sync::atomic::AtomicUsize,
}

impl Memo {
    /// A memo for `blocks` blocks of side `b`.
    pub fn new(blocks: usize, b: usize) -> Self {
        Memo {
            blocks,
            b,
            cells: Mutex::new(None),
            slots: OnceLock::new(),
            #[cfg(test)]
            hits: Default::default(),
            #[cfg(test)]
            steps: Default::default(),
        }
    }

    /// Empties the memo unless its slots were computed with `cells` (call before a phase of
    /// steps).
    pub fn prepare(&self, cells: &CellTable) {
        let slots = self.slots.get_or_init(|| {
            let (quadrants, combos) = if self.b == 4 { (4, cells.tuples()) } else { (1, 1) };
            // A last step's key and solution: the unary costs' bits (at most), the edges of both.
            let step = 4 * (4 * self.b * MAX_COLORS) + 2 * 2 * self.b * (self.b + 1);
            let slot = std::mem::size_of::<Slot>() + 4 * quadrants * (2 * 2 * MAX_COLORS + combos) + step;
            (0..self.blocks.min(MEMO_BYTES / slot).max(1)).map(|_| Mutex::default()).collect()
        });
        let mut held = self.cells.lock().expect("the memo's lock");
        if held.as_ref() != Some(cells) {
            slots.iter().for_each(|s| *s.lock().expect("a slot's lock") = Slot::default());
            *held = Some(cells.clone());
        }
    }

    /// [`super::block::solve`] of block `block`'s problem `p`: the solution of the block's last
    /// step when `tables` (the versions of the tables `p`'s pieces come from, `None` when they
    /// come from elsewhere) and everything else but the cells' costs are the same; else each
    /// quadrant with the table of its slot when that was computed for the same border costs
    /// (and keeping those it computes). [`Self::prepare`] must have been called with the
    /// problem's cell table.
    pub fn solve(&self, block: usize, p: &BlockProblem, h: &[u8], v: &[u8], tables: Option<Versions>) -> BlockSolution {
        let slots = self.slots.get().expect("a prepared memo");
        let Some(slot) = slots.get(block) else { return solve_with(p, h, v, [None; 4]).0 };
        let mut slot = slot.lock().expect("a slot's lock");
        let step = tables.map(|tables| StepKey {
            tables,
            lambda: p.lambda.to_bits(),
            unary: p.unary.chunks_exact(MAX_COLORS).flat_map(|u| &u[..p.n]).map(|u| u.to_bits()).collect(),
            h: h.to_vec(),
            v: v.to_vec(),
        });
        if let (Some(key), Some((last, solution))) = (&step, &slot.last)
            && key == last
        {
            #[cfg(test)]
            self.steps.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            return solution.clone();
        }
        let quadrants = (p.b / 2) * (p.b / 2);
        let mut keys: Vec<Vec<u32>> = (0..quadrants)
            .map(|i| {
                let border = quadrant_border(p.b, i).into_iter();
                border
                    .flat_map(|(side, pos)| &p.unary[(side * p.b + pos) * MAX_COLORS..][..p.n])
                    .map(|u| u.to_bits())
                    .collect()
            })
            .collect();
        let given: [Option<&[f32]>; 4] = std::array::from_fn(|i| {
            let held = slot.quadrants[i].as_ref().filter(|(key, _)| i < quadrants && *key == keys[i]);
            held.map(|(_, table)| table.as_slice())
        });
        #[cfg(test)]
        self.hits.fetch_add(given.iter().flatten().count(), std::sync::atomic::Ordering::Relaxed);
        let (solution, computed): (BlockSolution, CellTables) = solve_with(p, h, v, given);
        for (i, table) in computed.into_iter().enumerate().filter_map(|(i, t)| Some((i, t?))) {
            slot.quadrants[i] = Some((std::mem::take(&mut keys[i]), table));
        }
        if let Some(key) = step {
            slot.last = Some((key, solution.clone()));
        }
        solution
    }
}

#[cfg(test)]
mod tests {
    use super::super::cells::Padded;
    use super::super::engine::{Allowed, Engine};
    use crate::tiling::Stop;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Descents on a grid whose memo holds the steps of descents at other prices (with the same
    /// tables) and with other tiles allowed end in the same tiling as descents on a fresh grid;
    /// and they take quadrants' tables and whole steps from the memo.
    #[test]
    fn the_memo_changes_no_result() {
        let set = super::super::rcs_set();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let map = super::super::smooth_map(&mut rng, 22, 18, (0.4, 0.3));
        let sizes = [1, 2, 4];
        let used = Padded::new(&map, 4, None);
        // Every other combined tile, and all of them.
        let mut some = Allowed::all(&set);
        some.combined.iter_mut().step_by(2).for_each(|a| *a = false);
        let all = Allowed::all(&set);
        // One engine per set of tiles, so that its tables' versions are the same at every price.
        let engines = [&some, &all].map(|allowed| Engine::new(set.clone(), &used, allowed.clone(), &sizes));
        let mut s = engines[1].best_uniform().unwrap();
        for (lambda, e) in [(0.5, 0), (0.05, 0), (0.05, 1), (0.01, 0)] {
            let start = s.clone();
            engines[e].descend(&mut s, lambda, &Stop::default());
            let fresh = Padded::new(&map, 4, None);
            let mut again = start;
            Engine::new(set.clone(), &fresh, engines[e].allowed.clone(), &sizes).descend(
                &mut again,
                lambda,
                &Stop::default(),
            );
            assert_eq!(s.edges, again.edges, "lambda {lambda}");
            assert_eq!(s.pieces, again.pieces, "lambda {lambda}");
        }
        let hits = used.memo.hits.load(std::sync::atomic::Ordering::Relaxed);
        assert!(hits > 20, "{hits} steps took tables from the memo");
        let steps = used.memo.steps.load(std::sync::atomic::Ordering::Relaxed);
        assert!(steps > 20, "{steps} steps took the last step's solution");
    }
}

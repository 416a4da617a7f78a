//! What the block steps computed, kept for steps that repeat it: the four-cells tables of a
//! block step ([`CellTables`]) depend only on the block's cell costs and the unary costs of its
//! border, not on the price of a piece nor on the pieces' tables. After new dynamic tiles, a refit
//! or a new price, a descent's first sweep solves every block again, mostly with the same border
//! as the last time; those steps take the tables from here. The memo changes no result: a slot is
//! used only for the block and border costs it was computed for, and only with the cell table
//! it was computed with.

use std::sync::{Mutex, OnceLock};

use super::block::{BlockProblem, BlockSolution, CellTables, solve_with};
use super::cells::CellTable;

/// The memory the memo may take at most; beyond it blocks share slots (a block whose slot another
/// block took computes its tables again).
const MEMO_BYTES: usize = 64 << 20;

/// One block step's cell tables and the border costs they were computed for.
struct Slot {
    block: usize,
    unary: Vec<u32>,
    tables: CellTables,
}

/// The memo of one grid (see the module docs): a slot per block, up to [`MEMO_BYTES`].
pub struct Memo {
    blocks: usize,
    /// Block side.
    b: usize,
    /// The elementary cells' table the slots were computed with.
    cells: Mutex<Option<CellTable>>,
    /// Made by the first [`Self::prepare`], which knows the colours.
    slots: OnceLock<Vec<Mutex<Option<Slot>>>>,
    /// Steps that took their tables from a slot.
    #[cfg(test)]
    hits: std::sync::atomic::AtomicUsize,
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
        }
    }

    /// Empties the memo unless its slots were computed with `cells` (call before a phase of
    /// steps).
    pub fn prepare(&self, cells: &CellTable) {
        let slots = self.slots.get_or_init(|| {
            let (quadrants, combos) = if self.b == 4 { (4, cells.tuples()) } else { (1, 1) };
            let unary = 4 * self.b * super::block::MAX_COLORS;
            let slot = std::mem::size_of::<Slot>() + 4 * (unary + quadrants * combos);
            (0..self.blocks.min(MEMO_BYTES / slot).max(1)).map(|_| Mutex::new(None)).collect()
        });
        let mut held = self.cells.lock().expect("the memo's lock");
        if held.as_ref() != Some(cells) {
            slots.iter().for_each(|s| *s.lock().expect("a slot's lock") = None);
            *held = Some(cells.clone());
        }
    }

    /// [`super::block::solve`] of block `block`'s problem `p`, with the cell tables of its slot
    /// when they were computed for the same border costs (and keeping those it computes).
    /// [`Self::prepare`] must have been called with the problem's cell table.
    pub fn solve(&self, block: usize, p: &BlockProblem, h: &[u8], v: &[u8]) -> BlockSolution {
        let slots = self.slots.get().expect("a prepared memo");
        let mut slot = slots[block % slots.len()].lock().expect("a slot's lock");
        let unary: Vec<u32> = p.unary.iter().map(|u| u.to_bits()).collect();
        let given = slot.as_ref().filter(|s| s.block == block && s.unary == unary).map(|s| &s.tables);
        #[cfg(test)]
        self.hits.fetch_add(given.is_some() as usize, std::sync::atomic::Ordering::Relaxed);
        let (solution, computed) = solve_with(p, h, v, given);
        if let Some(tables) = computed {
            *slot = Some(Slot { block, unary, tables });
        }
        solution
    }
}

#[cfg(test)]
mod tests {
    use super::super::cells::Padded;
    use super::super::engine::{Allowed, Engine};
    use crate::density::DensityMap;
    use crate::tileset::generate::Generator;
    use crate::tileset::{TileSet, TileSetParams};
    use crate::tiling::Stop;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Descents on a grid whose memo holds the steps of descents at other prices, with other
    /// tiles allowed, end in the same tiling as descents on a fresh grid; and they take tables
    /// from the memo.
    #[test]
    fn the_memo_changes_no_result() {
        let mut set = TileSet::build(TileSetParams::default()).unwrap();
        set.add_rcs(&[4, 2], Generator::Exact, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (cols, rows) = (22, 18);
        let density: Vec<f32> = (0..cols * rows)
            .map(|i| {
                let smooth = 0.5 + 0.4 * ((i % cols) as f32 * 0.4).sin() * ((i / cols) as f32 * 0.3).cos();
                (0.8 * smooth + 0.2 * rng.random::<f32>()).clamp(0.0, 1.0)
            })
            .collect();
        let map = DensityMap::new(cols, rows, density);
        let sizes = [1, 2, 4];
        let used = Padded::new(&map, 4, None);
        // Every other combined tile, and all of them.
        let mut some = Allowed::all(&set);
        some.combined.iter_mut().step_by(2).for_each(|a| *a = false);
        let mut s = Engine::new(set.clone(), &used, Allowed::all(&set), &sizes).best_uniform().unwrap();
        for (lambda, allowed) in [(0.5, &some), (0.05, &some), (0.05, &Allowed::all(&set)), (0.01, &some)] {
            let start = s.clone();
            Engine::new(set.clone(), &used, allowed.clone(), &sizes).descend(&mut s, lambda, &Stop::default());
            let fresh = Padded::new(&map, 4, None);
            let mut again = start;
            Engine::new(set.clone(), &fresh, allowed.clone(), &sizes).descend(&mut again, lambda, &Stop::default());
            assert_eq!(s.edges, again.edges, "lambda {lambda}");
            assert_eq!(s.pieces, again.pieces, "lambda {lambda}");
        }
        let hits = used.memo.hits.load(std::sync::atomic::Ordering::Relaxed);
        assert!(hits > 20, "{hits} steps took tables from the memo");
    }
}

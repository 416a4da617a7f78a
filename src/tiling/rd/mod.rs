//! Rate-distortion multi-scale tiling (issue 12): what the maker pays for, minimised jointly.
//!
//! The objective is the total cell error (sum of |target - density| over the cells, the plan's
//! mean error times the cells) plus lambda per piece. The grid is cut into aligned blocks of the
//! largest tile size (4, or 2); within a block the tiling is a quadtree (one 4x4 piece, or four
//! 2x2 quadrants each one 2x2 piece or four cells) with a tile per piece and a colour per unit
//! edge. The block step (`block`) finds the exact optimum of one block given the rest, its
//! border edges included (the cell beyond each border edge enters as a unary cost, and so does
//! the combined piece beyond, retiled for the side it is given: `state`); blocks two apart are
//! independent and solved in parallel, four phases a sweep, alternating with the edge
//! optimiser's strip moves over the elementary cells (`engine`). Every move is exact for its
//! subproblem, so the objective never rises. Most of a step's work, its quadrants' cell tables,
//! depends on neither the price nor the pieces' tables; a block keeps its last ones for the
//! steps that repeat them (`memo`).
//!
//! Dynamic tiles (section 5.2) are generated for the blocks and quadrants the tiling leaves to
//! smaller pieces, clustered as in the psi pipeline; the combined tiles in use are then refitted
//! to the pieces laid with them (`refit`: Lloyd steps, exact per tile), alternating with the
//! descent; a type budget is met by keeping the types
//! worth most (`select`); piece budgets and error bounds are met by searching lambda
//! (`search`). The paper's psi pipeline stays available for comparison
//! ([`crate::tiling::tile_multiscale`]).

mod block;
mod cells;
mod engine;
mod memo;
mod pieces;
mod refit;
mod search;
mod select;
mod settle;
mod state;

pub use block::{BlockProblem, BlockSolution, MAX_COLORS, solve as solve_block};
pub use search::{Aim, LAMBDA_MAX, LAMBDA_MIN, RdTiled, tile_rd};

/// The pieces of the all-largest tiling, the fewest any tiling of a `cols x rows` grid with
/// these sizes has: every aligned block of the largest size (at most 4) that lies in the grid
/// and holds no cell kept fine is one piece, then every such 2x2 quadrant, then the cells.
pub fn least_pieces(cols: usize, rows: usize, sizes: &[usize], keep_fine: Option<&[bool]>) -> usize {
    let fine = |c: usize, r: usize| keep_fine.is_some_and(|m| m[r * cols + c]);
    let fits = |x: usize, y: usize, k: usize| {
        x + k <= cols && y + k <= rows && (y..y + k).all(|r| (x..x + k).all(|c| !fine(c, r)))
    };
    let block = sizes.iter().copied().filter(|&k| k <= 4).max().unwrap_or(1);
    let mut pieces = 0;
    for y0 in (0..rows).step_by(block) {
        for x0 in (0..cols).step_by(block) {
            if block == 4 && fits(x0, y0, 4) {
                pieces += 1;
                continue;
            }
            for y in (y0..(y0 + block).min(rows)).step_by(2.min(block)) {
                for x in (x0..(x0 + block).min(cols)).step_by(2.min(block)) {
                    if block >= 2 && sizes.contains(&2) && fits(x, y, 2) {
                        pieces += 1;
                    } else {
                        let k = 2.min(block);
                        pieces += (y..(y + k).min(rows)).map(|_| (x..(x + k).min(cols)).count()).sum::<usize>();
                    }
                }
            }
        }
    }
    pieces
}

/// The first id `dyn{k}-NN` not in `taken`, which then holds it: the name of a new dynamic tile
/// of side `k` (a round's, or an RCS tile refitted), after those the set has.
fn free_dynamic_id(k: usize, taken: &mut std::collections::HashSet<String>) -> String {
    let id = (0..).map(|i| format!("dyn{k}-{i:02}")).find(|id| !taken.contains(id)).expect("a free id");
    taken.insert(id.clone());
    id
}

/// The default tile set with its 2 x 2 and 4 x 4 RCS, for the tests.
#[cfg(test)]
fn rcs_set() -> crate::tileset::TileSet {
    let mut set = crate::tileset::TileSet::build(crate::tileset::TileSetParams::default()).unwrap();
    set.add_rcs(&[4, 2], crate::tileset::generate::Generator::Exact, 0);
    set
}

/// A random density map for the tests: 0.5 + 0.4 sin(fx col) cos(fy row), mixed 4:1 with noise.
#[cfg(test)]
fn smooth_map(
    rng: &mut rand_chacha::ChaCha8Rng,
    cols: usize,
    rows: usize,
    (fx, fy): (f32, f32),
) -> crate::density::DensityMap {
    use rand::RngExt;
    let density = (0..cols * rows)
        .map(|i| {
            let smooth = 0.5 + 0.4 * ((i % cols) as f32 * fx).sin() * ((i / cols) as f32 * fy).cos();
            (0.8 * smooth + 0.2 * rng.random::<f32>()).clamp(0.0, 1.0)
        })
        .collect();
    crate::density::DensityMap::new(cols, rows, density)
}

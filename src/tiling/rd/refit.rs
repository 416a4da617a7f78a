//! Lloyd steps on the combined types: with the pieces held, every combined tile in use gets the
//! interior (internal edge colours and cell variants) that minimises the cell error summed over
//! all the superpixels it is laid on, its sides kept, so every piece still fits its neighbours.
//!
//! A type is a k-medians centre of the patches it covers, restricted to what RES cells can
//! realise: per cell and edge tuple the best variant is the one nearest the median of the targets
//! (computed exactly from sorted targets), and the colouring is the exact least-sum colouring of
//! the tile ([`least_cost_colouring`]). The dynamic tiles of section 5.2 are generated for one
//! cluster's mean patch under Eq. 1 before the tiling assigns pieces to them; refitting them to
//! what they were assigned lowers the error at no cost in pieces or types, and the next descent
//! reassigns the pieces to the refitted tiles (the two steps of Lloyd's algorithm).

use rayon::prelude::*;

use super::engine::Engine;
use super::state::State;
use crate::tile::rotate_square;
use crate::tileset::generate::{Generated, least_cost_colouring};
use crate::tileset::{CombinedTile, Origin, TileSet};

/// Fixed-point scale of the summed costs handed to the colouring (at most this many levels per
/// unit of error, fewer for tiles laid very often so that a cell's cost fits in 32 bits).
const SCALE: f64 = 1e6;

/// The tiles of `engine.set.combined` that a refit improves, by index: each fitted to the pieces
/// of `s` laid with it. Tiles of the RCS become dynamic (image-specific) tiles with a new id.
/// Only tiles whose summed error falls are returned; the rest stay as they are.
pub fn refit(engine: &Engine, s: &State) -> Vec<(usize, CombinedTile)> {
    let set = &engine.set;
    let pad = engine.pad;
    // The targets under each canonical cell of each tile, over every piece laid with it.
    let mut members: Vec<Vec<Vec<f32>>> = set.combined.iter().map(|t| vec![Vec::new(); t.k * t.k]).collect();
    for p in s.pieces.iter().flatten() {
        let k = p.k;
        let canonical = rotate_square(&(0..k * k).collect::<Vec<usize>>(), k, p.rotation);
        for (laid, &c) in canonical.iter().enumerate() {
            let (i, j) = (laid / k, laid % k);
            members[p.tile][c].push(pad.target[(p.y + i) * pad.cols + p.x + j]);
        }
    }
    // Each tile fitted on its own, in parallel; the new ids are then taken in tile order.
    let fits: Vec<Option<(Generated, Vec<f64>)>> =
        set.combined.par_iter().zip(&members).map(|(tile, cells)| fit(set, tile, cells)).collect();
    let mut taken: std::collections::HashSet<String> = set.combined.iter().map(|t| t.id.clone()).collect();
    let mut out = Vec::new();
    for (index, (tile, fitted)) in set.combined.iter().zip(fits).enumerate() {
        let Some((generated, patch)) = fitted else { continue };
        let id = match tile.origin {
            Origin::Dynamic => tile.id.clone(),
            Origin::Rcs => super::free_dynamic_id(tile.k, &mut taken),
        };
        out.push((index, CombinedTile::new(set, id, Origin::Dynamic, tile.sides, patch, generated)));
    }
    out
}

/// The refit of `tile` to the targets `cells` under each of its canonical cells (see [`refit`]):
/// the new interior and the mean patch, `None` when the tile is not laid or its summed error
/// does not fall.
fn fit(set: &TileSet, tile: &CombinedTile, cells: &[Vec<f32>]) -> Option<(Generated, Vec<f64>)> {
    let n = set.colors();
    let tuples = n.pow(4);
    let laid = cells[0].len();
    if laid == 0 {
        return None;
    }
    let summed: Vec<Summed> = cells.iter().map(|targets| Summed::new(targets)).collect();
    // cost[cell][tuple] = (summed error, best variant).
    let cost: Vec<Vec<(f64, u8)>> = summed
        .iter()
        .map(|summed| {
            (0..tuples)
                .map(|t| {
                    let densities = set.tuple_densities(t);
                    (0..densities.len())
                        .map(|v| (summed.at(densities[v]), v as u8))
                        .fold((f64::INFINITY, 0), |b, c| if c.0 < b.0 { c } else { b })
                })
                .collect()
        })
        .collect();
    let index_of = |t: [u8; 4]| set.classes.index(t);
    let old: f64 = tile
        .cells
        .iter()
        .zip(&tile.variants)
        .enumerate()
        .map(|(c, (&t, &v))| summed[c].at(set.tuple_densities(index_of(t))[v as usize]))
        .sum();
    let scale = SCALE.min(u32::MAX as f64 / 2.0 / laid as f64);
    let quantised: Vec<Vec<u32>> =
        cost.iter().map(|row| row.iter().map(|&(e, _)| (e * scale).round() as u32).collect()).collect();
    let colouring = least_cost_colouring(tile.k, n, tile.sides, &quantised);
    let variants: Vec<u8> = colouring.iter().enumerate().map(|(c, &t)| cost[c][index_of(t)].1).collect();
    let new: f64 = colouring.iter().enumerate().map(|(c, &t)| cost[c][index_of(t)].0).sum();
    let unchanged = colouring == tile.cells && variants == tile.variants;
    if unchanged || new >= old - 1e-9 * old.max(1.0) {
        return None;
    }
    let patch: Vec<f64> =
        cells.iter().map(|t| (t.iter().map(|&d| d as f64).sum::<f64>() / laid as f64).clamp(0.0, 1.0)).collect();
    let error = new / (laid * tile.k * tile.k) as f64;
    Some((Generated { cells: colouring, variants, error }, patch))
}

/// Sum of |target - d| over a cell's targets for any d, from the sorted targets' prefix sums.
struct Summed {
    sorted: Vec<f64>,
    prefix: Vec<f64>,
}

impl Summed {
    fn new(targets: &[f32]) -> Self {
        let mut sorted: Vec<f64> = targets.iter().map(|&t| t as f64).collect();
        sorted.sort_by(f64::total_cmp);
        let prefix = std::iter::once(0.0)
            .chain(sorted.iter().scan(0.0, |acc, &t| {
                *acc += t;
                Some(*acc)
            }))
            .collect();
        Summed { sorted, prefix }
    }

    fn at(&self, d: f64) -> f64 {
        let below = self.sorted.partition_point(|&t| t < d);
        let total = self.prefix[self.sorted.len()];
        let low = self.prefix[below];
        (d * below as f64 - low) + (total - low - d * (self.sorted.len() - below) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::DensityMap;
    use crate::tileset::generate::Generator;
    use crate::tileset::{TileSet, TileSetParams};
    use crate::tiling::rd::cells::Padded;
    use crate::tiling::rd::engine::Allowed;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every consistent interior of a 2 x 2 tile with sides `sides` (4 internal edges) and every
    /// variant of each cell: the least summed |target - density| over `targets[cell]`.
    fn brute_force(set: &TileSet, sides: [u8; 4], targets: &[Vec<f32>]) -> f64 {
        let n = set.colors() as u8;
        let v = set.variants();
        let mut best = f64::INFINITY;
        for code in 0..(n as usize).pow(4) {
            let e: Vec<u8> = (0..4).map(|d| ((code / (n as usize).pow(d)) % n as usize) as u8).collect();
            // Internal edges: e0 between cells 0|1, e1 between 2|3, e2 between 0/2, e3 between 1/3.
            let cells = [
                [sides[0], e[0], e[2], sides[3]],
                [sides[0], sides[1], e[3], e[0]],
                [e[2], e[1], sides[2], sides[3]],
                [e[3], sides[1], sides[2], e[1]],
            ];
            let total: f64 = cells
                .iter()
                .enumerate()
                .map(|(c, &t)| {
                    let d = set.tuple_densities(set.classes.index(t));
                    (0..v)
                        .map(|v| targets[c].iter().map(|&x| (x as f64 - d[v]).abs()).sum::<f64>())
                        .fold(f64::INFINITY, f64::min)
                })
                .sum();
            best = best.min(total);
        }
        best
    }

    /// On random 8 x 8 maps tiled in 2 x 2 pieces, each refitted tile reaches the brute-force
    /// least summed error over the pieces laid with it, below its error before; tiles left out
    /// were already optimal.
    #[test]
    fn refit_is_the_exact_optimum_for_the_pieces_held() {
        let mut set = TileSet::build(TileSetParams { variants: 2, ..Default::default() }).unwrap();
        set.add_rcs(&[2], Generator::Exact, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut refitted = 0;
        for _ in 0..6 {
            let density: Vec<f32> = (0..64).map(|_| rng.random::<f32>()).collect();
            let map = DensityMap::new(8, 8, density);
            let pad = Padded::new(&map, 2, None);
            let engine = Engine::new(set.clone(), &pad, Allowed::all(&set), &[1, 2]);
            let mut s = engine.best_uniform().expect("a uniform tiling");
            engine.descend(&mut s, 0.05, &crate::tiling::Stop::default());
            let fitted = refit(&engine, &s);
            for i in 0..set.combined.len() {
                let laid: Vec<_> = s.pieces.iter().flatten().filter(|p| p.tile == i).collect();
                if laid.is_empty() {
                    continue;
                }
                let mut targets = vec![Vec::new(); 4];
                for p in &laid {
                    let canonical = rotate_square(&[0, 1, 2, 3], 2, p.rotation);
                    for (l, &c) in canonical.iter().enumerate() {
                        targets[c].push(pad.target[(p.y + l / 2) * pad.cols + p.x + l % 2]);
                    }
                }
                let summed = |t: &CombinedTile| -> f64 {
                    (0..4).map(|c| targets[c].iter().map(|&x| (x as f64 - t.density[c]).abs()).sum::<f64>()).sum()
                };
                let best = brute_force(&set, set.combined[i].sides, &targets);
                match fitted.iter().find(|(j, _)| *j == i) {
                    Some((_, tile)) => {
                        refitted += 1;
                        tile.check(&set).unwrap();
                        assert_eq!(tile.sides, set.combined[i].sides);
                        assert!((summed(tile) - best).abs() < 1e-4, "tile {i}: {} vs {best}", summed(tile));
                        assert!(summed(tile) < summed(&set.combined[i]));
                    }
                    None => assert!(summed(&set.combined[i]) <= best + 1e-4, "tile {i} left out but not optimal"),
                }
            }
        }
        assert!(refitted > 0, "some tile was refitted");
    }
}

//! What a combined tile of side k costs on each aligned k x k superpixel: for every side tuple
//! (north, east, south, west), the least cell error (sum of |target - density| over its cells)
//! among the allowed tiles and rotations that carry those sides. The block step reads the best
//! value per tuple; the tile itself is looked up again only for the pieces it places.

use rayon::prelude::*;

use super::cells::Padded;
use crate::tile::rotate_square;
use crate::tileset::{TileSet, rotate};

/// One candidate: an allowed combined tile in one rotation.
pub struct Candidate {
    /// Index into `set.combined`.
    pub tile: usize,
    pub rotation: u8,
    /// Index of its side tuple (as [`crate::tileset::BoundaryClasses::index`]).
    pub tuple: usize,
    /// Cell densities as laid, row-major.
    pub density: Vec<f32>,
}

/// Best cell error per side tuple of every superpixel of one size (see the module docs).
pub struct PieceTable {
    pub k: usize,
    /// Superpixels per row of the padded grid.
    pub across: usize,
    /// Side tuples: colours^4.
    pub tuples: usize,
    pub candidates: Vec<Candidate>,
    /// The candidates of each side tuple, in their order in `candidates`.
    by_tuple: Vec<Vec<usize>>,
    /// `best[(j * across + i) * tuples + t]`; infinite where no candidate has those sides or the
    /// superpixel may not take a piece.
    best: Vec<f32>,
}

impl PieceTable {
    /// The table of the allowed (`allowed[i]` for `set.combined[i]`) tiles of side `k`; `None`
    /// when there are none.
    pub fn new(set: &TileSet, pad: &Padded, k: usize, allowed: &[bool]) -> Option<Self> {
        let candidates = Self::candidates(set, k, allowed, 0);
        if candidates.is_empty() {
            return None;
        }
        let tuples = set.colors().pow(4);
        let (across, down) = (pad.cols / k, pad.rows / k);
        let best = vec![f32::INFINITY; across * down * tuples];
        let mut table =
            PieceTable { k, across, tuples, candidates: Vec::new(), by_tuple: vec![Vec::new(); tuples], best };
        table.add(candidates);
        table.lower(pad, 0);
        Some(table)
    }

    /// `table` with the allowed tiles of `set.combined[from..]` added (the tiles before them
    /// unchanged since it was made): the same table as [`Self::new`] makes, computing only
    /// the new candidates' errors.
    pub fn extended(
        table: Option<Self>,
        set: &TileSet,
        pad: &Padded,
        k: usize,
        allowed: &[bool],
        from: usize,
    ) -> Option<Self> {
        let Some(mut table) = table else { return Self::new(set, pad, k, allowed) };
        let first = table.candidates.len();
        table.add(Self::candidates(set, k, allowed, from));
        table.lower(pad, first);
        Some(table)
    }

    /// The allowed tiles of side `k` from `set.combined[from..]`, each in its four rotations.
    fn candidates(set: &TileSet, k: usize, allowed: &[bool], from: usize) -> Vec<Candidate> {
        set.combined
            .iter()
            .enumerate()
            .skip(from)
            .filter(|(i, t)| t.k == k && allowed[*i])
            .flat_map(|(i, t)| {
                (0..4u8).map(move |r| Candidate {
                    tile: i,
                    rotation: r,
                    tuple: set.classes.index(rotate(t.sides, r)),
                    density: rotate_square(&t.density, k, r).iter().map(|&d| d as f32).collect(),
                })
            })
            .collect()
    }

    /// Appends `candidates`, indexed by their side tuples.
    fn add(&mut self, candidates: Vec<Candidate>) {
        for c in candidates {
            self.by_tuple[c.tuple].push(self.candidates.len());
            self.candidates.push(c);
        }
    }

    /// Lowers every superpixel's best errors to those of the candidates from `first` on.
    fn lower(&mut self, pad: &Padded, first: usize) {
        let mut best = std::mem::take(&mut self.best);
        best.par_chunks_mut(self.tuples).enumerate().for_each(|(sp, row)| {
            let (i, j) = (sp % self.across, sp / self.across);
            if let Some(patch) = self.patch(pad, i, j) {
                for c in &self.candidates[first..] {
                    let e = error(&patch, &c.density);
                    if e < row[c.tuple] {
                        row[c.tuple] = e;
                    }
                }
            }
        });
        self.best = best;
    }

    /// The targets of superpixel (i, j), or `None` when a piece may not cover it.
    fn patch(&self, pad: &Padded, i: usize, j: usize) -> Option<Vec<f32>> {
        let k = self.k;
        let mut patch = Vec::with_capacity(k * k);
        for y in j * k..(j + 1) * k {
            for x in i * k..(i + 1) * k {
                if pad.no_piece[y * pad.cols + x] {
                    return None;
                }
                patch.push(pad.target[y * pad.cols + x]);
            }
        }
        Some(patch)
    }

    /// Best error per side tuple of superpixel (i, j).
    #[inline]
    pub fn best(&self, i: usize, j: usize) -> &[f32] {
        &self.best[(j * self.across + i) * self.tuples..][..self.tuples]
    }

    /// The candidate that gives `best(i, j)[tuple]` (the first on ties).
    pub fn candidate(&self, pad: &Padded, i: usize, j: usize, tuple: usize) -> &Candidate {
        let patch = self.patch(pad, i, j).expect("a piece is placed only where one may go");
        let mut pick: Option<(&Candidate, f32)> = None;
        for c in self.by_tuple[tuple].iter().map(|&i| &self.candidates[i]) {
            let e = error(&patch, &c.density);
            if pick.is_none_or(|(_, b)| e < b) {
                pick = Some((c, e));
            }
        }
        pick.expect("a piece is placed only with sides some candidate has").0
    }
}

/// Sum of |target - density| over a piece's cells, in a fixed order (deterministic).
#[inline]
fn error(patch: &[f32], density: &[f32]) -> f32 {
    patch.iter().zip(density).map(|(t, d)| (t - d).abs()).sum()
}

impl PieceTable {
    /// Best error per side tuple of superpixel (i, j) without tile `tile` (for the type budget's
    /// benefit of a tile).
    pub fn best_without(&self, pad: &Padded, i: usize, j: usize, tile: usize) -> Vec<f32> {
        let mut row = vec![f32::INFINITY; self.tuples];
        if let Some(patch) = self.patch(pad, i, j) {
            for c in self.candidates.iter().filter(|c| c.tile != tile) {
                let e = error(&patch, &c.density);
                if e < row[c.tuple] {
                    row[c.tuple] = e;
                }
            }
        }
        row
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::DensityMap;

    /// A table extended by tiles is the table of all the tiles: the same candidates in the same
    /// order and the same best errors, with some tiles not allowed, for both sizes.
    #[test]
    fn an_extended_table_is_the_table_of_all_tiles() {
        let set = super::super::rcs_set();
        let (cols, rows) = (13, 10);
        let density = (0..cols * rows).map(|i| ((i * 37 % 101) as f32 / 100.0).clamp(0.0, 1.0)).collect();
        let pad = Padded::new(&DensityMap::new(cols, rows, density), 4, None);
        let allowed: Vec<bool> = (0..set.combined.len()).map(|i| i % 3 != 1).collect();
        for k in [2, 4] {
            let all = PieceTable::new(&set, &pad, k, &allowed).unwrap();
            for from in [0, set.combined.len() / 3, set.combined.len() - 5] {
                let mut first = set.clone();
                first.combined.truncate(from);
                let start = PieceTable::new(&first, &pad, k, &allowed[..from]);
                let extended = PieceTable::extended(start, &set, &pad, k, &allowed, from).unwrap();
                let key =
                    |t: &PieceTable| t.candidates.iter().map(|c| (c.tile, c.rotation, c.tuple)).collect::<Vec<_>>();
                assert_eq!(key(&extended), key(&all), "k {k}, from {from}");
                assert_eq!(extended.best, all.best, "k {k}, from {from}");
            }
        }
    }
}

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
    /// `best[(j * across + i) * tuples + t]`; infinite where no candidate has those sides or the
    /// superpixel may not take a piece.
    best: Vec<f32>,
}

impl PieceTable {
    /// The table of the allowed (`allowed[i]` for `set.combined[i]`) tiles of side `k`; `None`
    /// when there are none.
    pub fn new(set: &TileSet, pad: &Padded, k: usize, allowed: &[bool]) -> Option<Self> {
        let candidates: Vec<Candidate> = set
            .combined
            .iter()
            .enumerate()
            .filter(|(i, t)| t.k == k && allowed[*i])
            .flat_map(|(i, t)| {
                (0..4u8).map(move |r| Candidate {
                    tile: i,
                    rotation: r,
                    tuple: set.classes.index(rotate(t.sides, r)),
                    density: rotate_square(&t.density, k, r).iter().map(|&d| d as f32).collect(),
                })
            })
            .collect();
        if candidates.is_empty() {
            return None;
        }
        let tuples = set.colors().pow(4);
        let (across, down) = (pad.cols / k, pad.rows / k);
        let mut table = PieceTable { k, across, tuples, candidates, best: Vec::new() };
        let mut best = vec![f32::INFINITY; across * down * tuples];
        best.par_chunks_mut(tuples).enumerate().for_each(|(sp, row)| {
            let (i, j) = (sp % across, sp / across);
            if let Some(patch) = table.patch(pad, i, j) {
                for c in &table.candidates {
                    let e = error(&patch, &c.density);
                    if e < row[c.tuple] {
                        row[c.tuple] = e;
                    }
                }
            }
        });
        table.best = best;
        Some(table)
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
        for c in self.candidates.iter().filter(|c| c.tuple == tuple) {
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

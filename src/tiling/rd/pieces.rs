//! What a combined tile of side k costs on each aligned k x k superpixel: for every side tuple
//! (north, east, south, west), the least cell error (sum of |target - density| over its cells)
//! among the allowed tiles and rotations that carry those sides. The block step reads the best
//! value per tuple; the tile itself is looked up again only for the pieces it places.

use rayon::prelude::*;

use super::cells::Padded;
use super::memo::next_version;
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
    /// This table's version: a new one whenever `best` changes (see [`super::memo`]).
    pub version: u64,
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
        let mut table = PieceTable {
            k,
            across,
            tuples,
            candidates: Vec::new(),
            by_tuple: vec![Vec::new(); tuples],
            best,
            version: 0,
        };
        table.add(candidates);
        table.lower(pad, 0);
        Some(table)
    }

    /// `table` with the allowed tiles of `set.combined[from..]` added (the tiles before them
    /// unchanged since it was made): the same table as [`Self::new`] makes, computing only
    /// the new candidates' errors; and which of its entries changed (they only fall).
    pub fn extended(
        table: Option<Self>,
        set: &TileSet,
        pad: &Padded,
        k: usize,
        allowed: &[bool],
        from: usize,
    ) -> Option<(Self, Changes)> {
        let Some(mut table) = table else {
            return Self::new(set, pad, k, allowed).map(|t| {
                let changes = Changes::between(None, Some(&t)).expect("a table");
                (t, changes)
            });
        };
        let first = table.candidates.len();
        table.add(Self::candidates(set, k, allowed, from));
        let changes = table.lower(pad, first);
        Some((table, changes))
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

    /// Lowers every superpixel's best errors to those of the candidates from `first` on; returns
    /// the entries that fell. The candidates' errors are computed [`LANES`] at a time (see
    /// [`Lanes`]), each summed over its cells in the order [`error`] sums them, and taken in
    /// candidate order: the same entries as one candidate at a time.
    fn lower(&mut self, pad: &Padded, first: usize) -> Changes {
        let mut best = std::mem::take(&mut self.best);
        let mut changes = Changes::none(best.len() / self.tuples, self.tuples);
        let words = changes.words;
        let lanes = Lanes::new(&self.candidates[first..], self.k * self.k);
        best.par_chunks_mut(self.tuples).zip(changes.changed.par_chunks_mut(words)).enumerate().for_each(
            |(sp, (row, bits))| {
                let (i, j) = (sp % self.across, sp / self.across);
                if let Some(patch) = self.patch(pad, i, j) {
                    for (group, candidates) in self.candidates[first..].chunks(LANES).enumerate() {
                        let errors = lanes.errors(group, &patch);
                        for (c, &e) in candidates.iter().zip(&errors) {
                            if e < row[c.tuple] {
                                row[c.tuple] = e;
                                bits[c.tuple / 64] |= 1 << (c.tuple % 64);
                            }
                        }
                    }
                }
            },
        );
        self.best = best;
        self.version = next_version();
        changes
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

/// Which entries of a piece table changed from one version of it to the next, per superpixel
/// (row-major, as the table's): a bit per side tuple. The block steps such a change can alter are
/// those [`super::state::State::unsettled`] marks.
#[derive(Debug, PartialEq)]
pub struct Changes {
    /// `u64` words per superpixel.
    words: usize,
    /// Bit `t % 64` of word `sp * words + t / 64`: whether tuple t's entry of superpixel sp
    /// changed.
    changed: Vec<u64>,
}

impl Changes {
    fn none(superpixels: usize, tuples: usize) -> Self {
        let words = tuples.div_ceil(64);
        Changes { words, changed: vec![0; superpixels * words] }
    }

    /// The changes from `old` to `new`, tables of one size on one grid (`None`: a table with
    /// every entry infinite); `None` when both are.
    pub fn between(old: Option<&PieceTable>, new: Option<&PieceTable>) -> Option<Self> {
        let shape = new.or(old)?;
        let tuples = shape.tuples;
        let entry = |t: Option<&PieceTable>, i: usize| t.map_or(f32::INFINITY, |t| t.best[i]);
        let mut changes = Changes::none(shape.best.len() / tuples, tuples);
        let words = changes.words;
        changes.changed.par_chunks_mut(words).enumerate().for_each(|(sp, bits)| {
            for t in
                (0..tuples).filter(|&t| entry(old, sp * tuples + t).to_bits() != entry(new, sp * tuples + t).to_bits())
            {
                bits[t / 64] |= 1 << (t % 64);
            }
        });
        Some(changes)
    }

    /// Whether the entry of tuple `tuple` of superpixel `sp` changed.
    #[inline]
    pub fn changed(&self, sp: usize, tuple: usize) -> bool {
        self.changed[sp * self.words + tuple / 64] >> (tuple % 64) & 1 == 1
    }

    /// The bits of superpixel `sp`: bit `t % 64` of word `t / 64` for tuple t.
    #[inline]
    pub fn row(&self, sp: usize) -> &[u64] {
        &self.changed[sp * self.words..][..self.words]
    }
}

/// The changes of an engine's piece tables of sides 2 and 4 (see [`Changes`]).
pub struct TableChanges {
    pub two: Option<Changes>,
    pub four: Option<Changes>,
}

impl TableChanges {
    pub fn of(&self, k: usize) -> Option<&Changes> {
        if k == 4 { self.four.as_ref() } else { self.two.as_ref() }
    }
}

/// Candidates whose errors [`Lanes`] computes together: the width of the widest vector unit a
/// build for x86-64 or AArch64 may assume (two SSE or NEON registers).
const LANES: usize = 8;

/// Candidates' cell densities transposed, [`LANES`] candidates a group: the density of cell `c`
/// of the group's candidate `l` at `(group * cells + c) * LANES + l` (0 past the last candidate).
/// Summing the groups' errors cell by cell runs the lanes side by side in vector registers, while
/// each lane adds its cells in the order of [`error`], so each error is the same to the bit.
struct Lanes {
    cells: usize,
    density: Vec<f32>,
}

impl Lanes {
    fn new(candidates: &[Candidate], cells: usize) -> Self {
        let groups = candidates.len().div_ceil(LANES);
        let mut density = vec![0.0; groups * cells * LANES];
        for (i, c) in candidates.iter().enumerate() {
            let (group, lane) = (i / LANES, i % LANES);
            for (cell, &d) in c.density.iter().enumerate() {
                density[(group * cells + cell) * LANES + lane] = d;
            }
        }
        Lanes { cells, density }
    }

    /// The errors on `patch` of group `group`'s candidates (as [`error`] computes each).
    #[inline]
    fn errors(&self, group: usize, patch: &[f32]) -> [f32; LANES] {
        let mut sum = [0f32; LANES];
        let rows = self.density[group * self.cells * LANES..][..self.cells * LANES].chunks_exact(LANES);
        for (&t, row) in patch.iter().zip(rows) {
            for (s, &d) in sum.iter_mut().zip(row) {
                *s += (t - d).abs();
            }
        }
        sum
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
    /// order and the same best errors, with some tiles not allowed, for both sizes; the entries
    /// it says changed are those that differ between the tables before and after.
    #[test]
    fn an_extended_table_is_the_table_of_all_tiles() {
        let set = super::super::rcs_set();
        let (cols, rows) = (13, 10);
        let density = (0..cols * rows).map(|i| ((i * 37 % 101) as f32 / 100.0).clamp(0.0, 1.0)).collect();
        let pad = Padded::new(&DensityMap::new(cols, rows, density), 4, None);
        let allowed: Vec<bool> = (0..set.combined.len()).map(|i| i % 3 != 1).collect();
        // Whether some entry fell, and whether some did not (not a trivial case).
        let mut seen = [false; 2];
        for k in [2, 4] {
            let all = PieceTable::new(&set, &pad, k, &allowed).unwrap();
            for from in [0, set.combined.len() / 3, set.combined.len() - 5] {
                let mut first = set.clone();
                first.combined.truncate(from);
                let start = PieceTable::new(&first, &pad, k, &allowed[..from]);
                let before = PieceTable::new(&first, &pad, k, &allowed[..from]);
                let (extended, changes) = PieceTable::extended(start, &set, &pad, k, &allowed, from).unwrap();
                let key =
                    |t: &PieceTable| t.candidates.iter().map(|c| (c.tile, c.rotation, c.tuple)).collect::<Vec<_>>();
                assert_eq!(key(&extended), key(&all), "k {k}, from {from}");
                assert_eq!(extended.best, all.best, "k {k}, from {from}");
                // The entries that fell as the tiles were added: those a plain comparison of the
                // tables finds (no entry rises when tiles are added).
                let diff = Changes::between(before.as_ref(), Some(&all));
                assert_eq!(Some(&changes), diff.as_ref(), "k {k}, from {from}");
                let (sps, tuples) = (all.best.len() / all.tuples, all.tuples);
                let flags: Vec<bool> = (0..sps * tuples).map(|i| changes.changed(i / tuples, i % tuples)).collect();
                seen[0] |= flags.iter().any(|&f| f);
                seen[1] |= flags.iter().any(|&f| !f);
                for sp in 0..sps {
                    let was = |t: usize| before.as_ref().map_or(f32::INFINITY, |b| b.best[sp * tuples + t]);
                    let now = |t: usize| all.best[sp * tuples + t];
                    for t in 0..tuples {
                        assert_eq!(changes.changed(sp, t), now(t) != was(t), "k {k}, from {from}, {sp} {t}");
                    }
                }
            }
        }
        assert_eq!(seen, [true, true]);
    }

    /// Every entry is the least error of the candidates with its sides, each error summed cell by
    /// cell in raster order: to the bit, so the lanes change no result; with candidate counts
    /// that do not fill the last group of lanes, and superpixels where no piece may go.
    #[test]
    fn entries_are_the_least_error_of_their_candidates() {
        let set = super::super::rcs_set();
        let (cols, rows) = (14, 11);
        let density = (0..cols * rows).map(|i| ((i * 53 % 97) as f32 / 96.0).clamp(0.0, 1.0)).collect();
        let pad = Padded::new(&DensityMap::new(cols, rows, density), 4, None);
        let mut partial = false;
        for k in [2, 4] {
            for skip in [2, 3, 7] {
                let allowed: Vec<bool> = (0..set.combined.len()).map(|i| i % skip != 1).collect();
                let table = PieceTable::new(&set, &pad, k, &allowed).unwrap();
                partial |= !table.candidates.len().is_multiple_of(LANES);
                for sp in 0..table.best.len() / table.tuples {
                    let (i, j) = (sp % table.across, sp / table.across);
                    let patch: Option<Vec<f32>> = (0..k * k)
                        .map(|c| {
                            let (x, y) = (i * k + c % k, j * k + c / k);
                            (x < cols && y < rows).then(|| pad.target[y * pad.cols + x])
                        })
                        .collect();
                    for t in 0..table.tuples {
                        let mut least = f32::INFINITY;
                        for c in table.candidates.iter().filter(|c| c.tuple == t) {
                            let mut e = 0f32;
                            for (x, d) in patch.iter().flatten().zip(&c.density) {
                                e += (x - d).abs();
                            }
                            if patch.is_some() && e < least {
                                least = e;
                            }
                        }
                        let entry = table.best(i, j)[t];
                        assert_eq!(entry.to_bits(), least.to_bits(), "k {k}, skip {skip}, superpixel {sp}, tuple {t}");
                    }
                }
            }
        }
        assert!(partial, "every table filled its last group of lanes");
    }
}

//! The grid the rate-distortion tiler works on and the error of its elementary cells.
//!
//! The grid is padded to whole blocks with *phantom* cells: they cost nothing, count no piece,
//! can never be covered by a combined tile, and leave their edges free, so the map's own border
//! edges are free as well (a plan has no neighbour beyond its border).

use super::super::CellCost;
use super::memo::Memo;
use crate::density::DensityMap;
use crate::tileset::TileSet;

/// The padded grid (see the module docs).
pub struct Padded {
    /// Padded size, whole blocks.
    pub cols: usize,
    pub rows: usize,
    /// The map's size.
    pub real_cols: usize,
    pub real_rows: usize,
    /// Block side (the largest tile size).
    pub block: usize,
    /// Target density per padded cell (0 on phantoms).
    pub target: Vec<f32>,
    /// Cells a combined tile may not cover: phantoms and cells kept fine (`--keep-fine`).
    pub no_piece: Vec<bool>,
    /// The block steps' cell tables, kept for steps that repeat them.
    pub memo: Memo,
}

impl Padded {
    pub fn new(map: &DensityMap, block: usize, keep_fine: Option<&[bool]>) -> Self {
        let (cols, rows) = (map.cols.div_ceil(block) * block, map.rows.div_ceil(block) * block);
        let mut target = vec![0.0; cols * rows];
        let mut no_piece = vec![true; cols * rows];
        for r in 0..map.rows {
            for c in 0..map.cols {
                target[r * cols + c] = map.at(c, r);
                no_piece[r * cols + c] = keep_fine.is_some_and(|m| m[r * map.cols + c]);
            }
        }
        let memo = Memo::new((cols / block) * (rows / block), block);
        Padded { cols, rows, real_cols: map.cols, real_rows: map.rows, block, target, no_piece, memo }
    }

    #[inline]
    pub fn is_real(&self, c: usize, r: usize) -> bool {
        c < self.real_cols && r < self.real_rows
    }
}

/// Each elementary cell's error under every edge tuple: |target - density| of the nearest
/// allowed variant of the tuple's class (tiles of one class are interchangeable, issue 8).
#[derive(Clone, Debug, PartialEq)]
pub struct CellTable {
    variants: usize,
    /// Density of variant v of tuple t at `t * variants + v`; infinite where not allowed.
    dens: Vec<f32>,
}

impl CellTable {
    /// `allowed[i]` says whether `set.elementary[i]` may be used.
    pub fn new(set: &TileSet, allowed: &[bool]) -> Self {
        let (v, classes) = (set.variants(), set.classes.len());
        let dens =
            (0..set.colors().pow(4))
                .flat_map(|t| {
                    let class = set.classes.classify_index(t).0;
                    (0..v).map(move |var| (class, var))
                })
                .map(|(class, var)| {
                    if allowed[var * classes + class] { set.variant(class, var).density as f32 } else { f32::INFINITY }
                })
                .collect();
        CellTable { variants: v, dens }
    }

    /// The error of a cell with target `t` under tuple index `tuple`.
    #[inline]
    pub fn cost(&self, t: f32, tuple: usize) -> f32 {
        let v = self.variants;
        self.dens[tuple * v..][..v].iter().fold(f32::INFINITY, |best, &d| best.min((t - d).abs()))
    }

    /// Edge tuples: colours^4.
    pub fn tuples(&self) -> usize {
        self.dens.len() / self.variants
    }

    /// [`Self::cost`] of every tuple into `out` (colours^4 long).
    pub fn costs(&self, t: f32, out: &mut [f32]) {
        match self.variants {
            // One variant a class (the default set): a loop the compiler vectorises.
            1 => out.iter_mut().zip(&self.dens).for_each(|(o, &d)| *o = (t - d).abs()),
            v => {
                for (o, d) in out.iter_mut().zip(self.dens.chunks_exact(v)) {
                    *o = d.iter().fold(f32::INFINITY, |best, &d| best.min((t - d).abs()));
                }
            }
        }
    }

    /// [`Self::costs`] appended to `out`.
    pub fn extend_costs(&self, t: f32, out: &mut Vec<f32>) {
        let at = out.len();
        out.resize(at + self.tuples(), 0.0);
        self.costs(t, &mut out[at..]);
    }

    /// The allowed variant nearest `t` (lowest on ties).
    pub fn variant(&self, t: f32, tuple: usize) -> u8 {
        let v = self.variants;
        let d = &self.dens[tuple * v..][..v];
        (0..v).fold(0, |best, i| if (t - d[i]).abs() < (t - d[best]).abs() { i } else { best }) as u8
    }
}

/// The cell error on the padded grid, for the edge optimiser's strip moves (phantoms cost 0).
pub struct PaddedCost<'a> {
    pub pad: &'a Padded,
    pub table: &'a CellTable,
}

impl CellCost for PaddedCost<'_> {
    #[inline]
    fn cost(&self, c: usize, r: usize, tuple: usize) -> f32 {
        if self.pad.is_real(c, r) { self.table.cost(self.pad.target[r * self.pad.cols + c], tuple) } else { 0.0 }
    }

    fn costs(&self, c: usize, r: usize, out: &mut [f32]) {
        if self.pad.is_real(c, r) {
            self.table.costs(self.pad.target[r * self.pad.cols + c], out)
        } else {
            out.fill(0.0)
        }
    }
}

impl CellTable {
    /// [`Self::cost`] without variant `skip` (infinite when it was the only one allowed).
    pub fn cost_without(&self, t: f32, tuple: usize, skip: usize) -> f32 {
        let v = self.variants;
        self.dens[tuple * v..][..v]
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != skip)
            .fold(f32::INFINITY, |best, (_, &d)| best.min((t - d).abs()))
    }
}

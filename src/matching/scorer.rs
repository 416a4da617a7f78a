//! Ranking every candidate tile (type x rotation) against every aligned k x k superpixel of a
//! density map: the heavy, regular step of hierarchical tiling (section 5.1). [`CpuScorer`] is the
//! reference; the GPU kernel implements the same [`Scorer`] and must give identical rankings.

use rayon::prelude::*;

use super::error::{GRADIENT, MAX_K, UNIFORM, gradients, is_uniform, patch_error, quantise};
use crate::density::DensityMap;

/// A density map quantised for scoring (see [`super::error`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct QuantisedMap {
    pub cols: usize,
    pub rows: usize,
    pub q: Vec<u16>,
}

impl QuantisedMap {
    pub fn new(map: &DensityMap) -> Self {
        QuantisedMap { cols: map.cols, rows: map.rows, q: map.density.iter().map(|&d| quantise(d)).collect() }
    }

    /// The k x k patch whose top-left cell is (col, row), row-major.
    pub fn patch(&self, col: usize, row: usize, k: usize, out: &mut Vec<u16>) {
        out.clear();
        for i in 0..k {
            out.extend_from_slice(&self.q[(row + i) * self.cols + col..][..k]);
        }
    }
}

/// Candidate tiles of one size, each already rotated: `density[c * k * k..][..k * k]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Candidates {
    pub k: usize,
    pub density: Vec<u16>,
}

impl Candidates {
    pub fn len(&self) -> usize {
        self.density.len() / (self.k * self.k)
    }

    pub fn is_empty(&self) -> bool {
        self.density.is_empty()
    }

    pub fn tile(&self, c: usize) -> &[u16] {
        &self.density[c * self.k * self.k..][..self.k * self.k]
    }
}

/// Scoring parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScoreParams {
    /// A superpixel whose mean gradient magnitude is at most this is uniform and scored with the
    /// uniform weight set (0.2, 0.6, 0.2); otherwise with (0.4, 0.2, 0.4) (section 5.1.1).
    pub gradient_threshold: f64,
    /// Candidates kept per superpixel, best first.
    pub keep: usize,
}

impl Default for ScoreParams {
    fn default() -> Self {
        ScoreParams { gradient_threshold: 0.04, keep: 16 }
    }
}

/// Marks an unused slot of a ranking.
pub const NONE: u32 = u32::MAX;

/// The `keep` best candidates of every superpixel, as (scaled error, candidate) sorted by error
/// then candidate index; superpixel (i, j) covers cells (i k .. i k + k, j k .. j k + k).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ranking {
    pub k: usize,
    pub keep: usize,
    /// Superpixels per row and per column: cols / k, rows / k.
    pub across: usize,
    pub down: usize,
    pub entries: Vec<(u32, u32)>,
}

impl Ranking {
    /// The ranked candidates of superpixel (i, j), best first, without the unused slots.
    pub fn of(&self, i: usize, j: usize) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.entries[(j * self.across + i) * self.keep..][..self.keep].iter().copied().take_while(|e| e.1 != NONE)
    }
}

/// Computes rankings. Implementations must agree exactly with [`CpuScorer`].
pub trait Scorer: Sync {
    /// One line naming the device, e.g. "CPU (rayon, 2 threads)".
    fn name(&self) -> String;
    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking;
}

/// The reference implementation, parallel over superpixel rows.
pub struct CpuScorer;

/// Keeps the `keep` smallest (error, candidate) pairs in `top`, sorted.
pub fn insert_ranked(top: &mut [(u32, u32)], e: (u32, u32)) {
    let last = top.len() - 1;
    if e >= top[last] {
        return;
    }
    let mut i = last;
    while i > 0 && top[i - 1] > e {
        top[i] = top[i - 1];
        i -= 1;
    }
    top[i] = e;
}

impl Scorer for CpuScorer {
    fn name(&self) -> String {
        format!("CPU (rayon, {} threads)", rayon::current_num_threads())
    }

    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking {
        let k = cands.k;
        assert!((1..=MAX_K).contains(&k), "tile side {k} outside 1..={MAX_K}");
        let (across, down) = (map.cols / k, map.rows / k);
        let keep = params.keep.max(1);
        let tile_grads: Vec<Vec<u32>> = (0..cands.len()).map(|c| gradients(cands.tile(c), k)).collect();
        let mut entries = vec![(NONE, NONE); across * down * keep];
        if across > 0 {
            entries.par_chunks_mut(across * keep).enumerate().for_each(|(j, row)| {
                let mut patch = Vec::with_capacity(k * k);
                for (i, top) in row.chunks_mut(keep).enumerate() {
                    map.patch(i * k, j * k, k, &mut patch);
                    let g = gradients(&patch, k);
                    let w = if k == 1 || is_uniform(&g, k, params.gradient_threshold) { UNIFORM } else { GRADIENT };
                    for c in 0..cands.len() {
                        let e = patch_error(&patch, &g, cands.tile(c), &tile_grads[c], k, w);
                        insert_ranked(top, (e, c as u32));
                    }
                }
            });
        }
        Ranking { k, keep, across, down, entries }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranking_matches_a_full_sort() {
        let map = QuantisedMap { cols: 9, rows: 6, q: (0..54).map(|i| ((i * 977) % 4096) as u16).collect() };
        let cands = Candidates { k: 3, density: (0..9 * 40).map(|i| ((i * 131) % 4096) as u16).collect() };
        let params = ScoreParams { keep: 5, ..ScoreParams::default() };
        let r = CpuScorer.rank(&map, &cands, &params);
        assert_eq!((r.across, r.down), (3, 2));
        let mut patch = Vec::new();
        map.patch(3, 3, 3, &mut patch);
        let g = gradients(&patch, 3);
        let w = if is_uniform(&g, 3, params.gradient_threshold) { UNIFORM } else { GRADIENT };
        let mut all: Vec<(u32, u32)> = (0..40)
            .map(|c| (patch_error(&patch, &g, cands.tile(c), &gradients(cands.tile(c), 3), 3, w), c as u32))
            .collect();
        all.sort();
        assert_eq!(r.of(1, 1).collect::<Vec<_>>(), all[..5].to_vec());
    }
}

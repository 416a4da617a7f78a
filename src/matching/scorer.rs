//! Ranking every candidate tile (type x rotation) against every aligned k x k superpixel of a
//! density map: the heavy, regular step of hierarchical tiling (section 5.1). [`CpuScorer`] is the
//! reference; the GPU kernel implements the same [`Scorer`] and must give identical rankings.

use rayon::prelude::*;

use super::error::{GRADIENT, LEVELS, MAX_K, UNIFORM, Weights, gradients, gradients_into, is_uniform, quantise};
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

    /// The ranking at the superpixels `at` (column, row) only; the others may be left without
    /// candidates. A level's dynamic tiles are tried only where its own tiles failed (section
    /// 5.2), a small part of the map. The default ranks every superpixel.
    fn rank_at(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams, at: &[(usize, usize)]) -> Ranking {
        let _ = at;
        self.rank(map, cands, params)
    }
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

/// The candidates of a ranking, transposed for candidate-major evaluation of Eq. 1
/// ([`patch_error`](super::error::patch_error) rearranged): per superpixel, the sums, maxima and
/// gradient sums of all candidates accumulate in loops over candidates that the compiler
/// vectorises (16-bit lanes when the sums fit, up to 4 x 4 tiles).
struct Transposed {
    k: usize,
    n: usize,
    /// Candidate cell densities, `[cell * n + candidate]`, 32-bit and (when `narrow`) 16-bit.
    cand: Vec<i32>,
    cand16: Vec<u16>,
    narrow: bool,
    /// Candidate gradients (see [`gradients`]), `[inner point * n + candidate]`.
    grad: Vec<i32>,
    /// Whether the CPU has AVX2 (checked once; the results are the same integers either way).
    avx2: bool,
}

/// Per-thread accumulators of [`Transposed::errors`].
struct Scratch {
    sum: Vec<u32>,
    max: Vec<u32>,
    grad: Vec<u32>,
    sum16: Vec<u16>,
    max16: Vec<u16>,
    err: Vec<u32>,
}

impl Transposed {
    fn new(cands: &Candidates) -> Self {
        let (k, n) = (cands.k, cands.len());
        let (cells, inner) = (k * k, (k - 1) * (k - 1));
        let mut cand = vec![0i32; cells * n];
        let mut grad = vec![0i32; inner * n];
        for c in 0..n {
            for (cell, &d) in cands.tile(c).iter().enumerate() {
                cand[cell * n + c] = d as i32;
            }
            for (g, &v) in gradients(cands.tile(c), k).iter().enumerate() {
                grad[g * n + c] = v as i32;
            }
        }
        let narrow = cells * LEVELS as usize <= u16::MAX as usize;
        let cand16 = if narrow { cand.iter().map(|&d| d as u16).collect() } else { Vec::new() };
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        Transposed { k, n, cand, cand16, narrow, grad, avx2 }
    }

    fn scratch(&self) -> Scratch {
        let n = self.n;
        Scratch {
            sum: vec![0; n],
            max: vec![0; n],
            grad: vec![0; n],
            sum16: vec![0; n],
            max16: vec![0; n],
            err: vec![0; n],
        }
    }

    /// The integer Eq. 1 error of every candidate against `patch` (gradients `g`) into `s.err`.
    fn errors(&self, s: &mut Scratch, patch: &[u16], g: &[u32], w: Weights) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU supports AVX2 (checked in `new`).
            return unsafe { self.errors_avx2(s, patch, g, w) };
        }
        self.errors_any(s, patch, g, w)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn errors_avx2(&self, s: &mut Scratch, patch: &[u16], g: &[u32], w: Weights) {
        self.errors_any(s, patch, g, w)
    }

    #[inline(always)]
    fn errors_any(&self, s: &mut Scratch, patch: &[u16], g: &[u32], w: Weights) {
        let (k, n) = (self.k, self.n);
        s.grad.fill(0);
        if self.narrow {
            s.sum16.fill(0);
            s.max16.fill(0);
            for (cell, &t) in patch.iter().enumerate() {
                for ((a, m), &d) in s.sum16.iter_mut().zip(s.max16.iter_mut()).zip(&self.cand16[cell * n..][..n]) {
                    let e = t.abs_diff(d);
                    *a += e;
                    *m = (*m).max(e);
                }
            }
        } else {
            s.sum.fill(0);
            s.max.fill(0);
            for (cell, &t) in patch.iter().enumerate() {
                let t = t as i32;
                for ((a, m), &d) in s.sum.iter_mut().zip(s.max.iter_mut()).zip(&self.cand[cell * n..][..n]) {
                    let e = (t - d).unsigned_abs();
                    *a += e;
                    *m = (*m).max(e);
                }
            }
        }
        for (gi, &tg) in g.iter().enumerate() {
            for (acc, &d) in s.grad.iter_mut().zip(&self.grad[gi * n..][..n]) {
                *acc += (tg as i32 - d).unsigned_abs();
            }
        }
        // For k = 1 the error is the sum alone (Eq. 1 reduces to |D - T|).
        let (cells, inner) = ((k * k) as u32, ((k - 1) * (k - 1)) as u32);
        let (a, b, c) =
            if k == 1 { (1, 0, 0) } else { (w.alpha * 2 * inner, w.beta * 2 * cells * inner, w.gamma * cells) };
        if self.narrow {
            for (((e, &sum), &max), &grad) in s.err.iter_mut().zip(&s.sum16).zip(&s.max16).zip(&s.grad) {
                *e = a * sum as u32 + b * max as u32 + c * grad;
            }
        } else {
            for (((e, &sum), &max), &grad) in s.err.iter_mut().zip(&s.sum).zip(&s.max).zip(&s.grad) {
                *e = a * sum + b * max + c * grad;
            }
        }
    }
}

impl Scorer for CpuScorer {
    fn name(&self) -> String {
        format!("CPU (rayon, {} threads)", rayon::current_num_threads())
    }

    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking {
        rank_where(map, cands, params, None)
    }

    fn rank_at(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams, at: &[(usize, usize)]) -> Ranking {
        rank_where(map, cands, params, Some(at))
    }
}

/// [`CpuScorer`]'s ranking of every superpixel, or of the superpixels `at` (column, row) alone.
fn rank_where(map: &QuantisedMap, cands: &Candidates, params: &ScoreParams, at: Option<&[(usize, usize)]>) -> Ranking {
    let k = cands.k;
    assert!((1..=MAX_K).contains(&k), "tile side {k} outside 1..={MAX_K}");
    let (across, down) = (map.cols / k, map.rows / k);
    // Which superpixels to rank, at `j * across + i`.
    let wanted: Option<Vec<bool>> = at.map(|at| {
        let mut wanted = vec![false; across * down];
        at.iter().for_each(|&(i, j)| wanted[j * across + i] = true);
        wanted
    });
    let keep = params.keep.max(1);
    let t = Transposed::new(cands);
    let mut entries = vec![(NONE, NONE); across * down * keep];
    if across > 0 {
        entries.par_chunks_mut(across * keep).enumerate().for_each(|(j, row)| {
            let wanted = wanted.as_ref().map(|w| &w[j * across..][..across]);
            if wanted.is_some_and(|w| !w.contains(&true)) {
                return;
            }
            let mut patch = Vec::with_capacity(k * k);
            let mut g = Vec::with_capacity(k * k);
            let mut s = t.scratch();
            for (i, top) in row.chunks_mut(keep).enumerate() {
                if wanted.is_some_and(|w| !w[i]) {
                    continue;
                }
                map.patch(i * k, j * k, k, &mut patch);
                gradients_into(&patch, k, &mut g);
                let w = if k == 1 || is_uniform(&g, k, params.gradient_threshold) { UNIFORM } else { GRADIENT };
                t.errors(&mut s, &patch, &g, w);
                // Most candidates lose to the current last entry: skip whole chunks whose
                // least error cannot enter (a vectorised minimum) before looking closer.
                for (chunk, errs) in s.err.chunks(16).enumerate() {
                    if errs.iter().copied().min().unwrap_or(NONE) > top[keep - 1].0 {
                        continue;
                    }
                    for (c, &e) in errs.iter().enumerate() {
                        if e <= top[keep - 1].0 {
                            insert_ranked(top, (e, (chunk * 16 + c) as u32));
                        }
                    }
                }
            }
        });
    }
    Ranking { k, keep, across, down, entries }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::error::patch_error;

    /// The candidate-major ranking equals a full sort of [`patch_error`] for every superpixel.
    #[test]
    fn ranking_matches_a_full_sort() {
        for k in [1, 2, 3, 4] {
            let (cols, rows) = (3 * k + k / 2, 2 * k + k / 2);
            let map = QuantisedMap { cols, rows, q: (0..cols * rows).map(|i| ((i * 977 + k) % 4096) as u16).collect() };
            let cands = Candidates { k, density: (0..k * k * 40).map(|i| ((i * 131) % 4096) as u16).collect() };
            let params = ScoreParams { keep: 5, ..ScoreParams::default() };
            let r = CpuScorer.rank(&map, &cands, &params);
            assert_eq!((r.across, r.down), (3, 2));
            let mut patch = Vec::new();
            for (i, j) in [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)] {
                map.patch(i * k, j * k, k, &mut patch);
                let g = gradients(&patch, k);
                let w = if k == 1 || is_uniform(&g, k, params.gradient_threshold) { UNIFORM } else { GRADIENT };
                let mut all: Vec<(u32, u32)> = (0..40)
                    .map(|c| (patch_error(&patch, &g, cands.tile(c), &gradients(cands.tile(c), k), k, w), c as u32))
                    .collect();
                all.sort();
                assert_eq!(r.of(i, j).collect::<Vec<_>>(), all[..5].to_vec(), "k = {k}, superpixel ({i}, {j})");
            }
        }
    }

    proptest::proptest! {
        /// Ranking some superpixels gives each of them its full ranking, and leaves every other
        /// superpixel without candidates.
        #[test]
        fn ranking_some_superpixels_ranks_them_as_all(
            k in 1usize..=4,
            q in proptest::collection::vec(0u16..4096, 12 * 9),
            picks in proptest::collection::vec(proptest::bool::weighted(0.3), 12 * 9),
        ) {
            let (cols, rows) = (12, 9);
            let map = QuantisedMap { cols, rows, q };
            let cands = Candidates { k, density: (0..k * k * 40).map(|i| ((i * 131) % 4096) as u16).collect() };
            let params = ScoreParams { keep: 5, ..ScoreParams::default() };
            let (across, down) = (cols / k, rows / k);
            let at: Vec<(usize, usize)> =
                (0..across * down).filter(|&s| picks[s]).map(|s| (s % across, s / across)).collect();
            let all = CpuScorer.rank(&map, &cands, &params);
            let some = CpuScorer.rank_at(&map, &cands, &params, &at);
            for (i, j) in (0..down).flat_map(|j| (0..across).map(move |i| (i, j))) {
                let want: Vec<(u32, u32)> =
                    if at.contains(&(i, j)) { all.of(i, j).collect() } else { Vec::new() };
                proptest::prop_assert_eq!(some.of(i, j).collect::<Vec<_>>(), want, "superpixel ({}, {})", i, j);
            }
        }
    }
}

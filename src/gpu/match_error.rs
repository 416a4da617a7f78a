//! Dispatch of `shaders/match_error.wgsl`: the matching error (Eq. 1-4) of every candidate tile
//! against every aligned k x k superpixel and the `keep` best candidates per superpixel
//! (section 5.1), the GPU twin of [`CpuScorer`].
//!
//! The map is cut into rectangles of superpixels whose cells and results each fit one storage
//! binding (and the dispatch grid), so that no size is assumed to fit; only the ranking itself,
//! never the superpixel x candidate table, reaches host memory (a table per rectangle is read
//! back only for rankings longer than the kernel keeps, and ranked there).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};

use super::context::{GpuContext, words};
use super::kernels::Kernel;
#[cfg(test)]
use super::kernels::layout;
use crate::Error;
use crate::matching::error::{LEVELS, MAX_K, gradients};
use crate::matching::{Candidates, CpuScorer, NONE, QuantisedMap, Ranking, ScoreParams, Scorer};

/// `shaders/match_error.wgsl`.
pub(super) const KERNEL: Kernel = Kernel {
    file: "match_error.wgsl",
    source: include_str!("../../shaders/match_error.wgsl"),
    #[cfg(test)]
    params: layout!("Params", MatchParams { cols, across, down, n_cands, keep, uniform_limit, pad0, pad1 }),
    #[cfg(test)]
    constants: &[("WG", WG as u32), ("MAX_KEEP", MAX_KEEP as u32), ("NONE", NONE)],
};

/// Superpixels per workgroup (`WG` in the shader).
const WG: usize = 64;
/// Longest ranking the `rank` kernel keeps (`MAX_KEEP` in the shader).
pub const MAX_KEEP: usize = 32;
/// Default cap on one chunk's buffers: lavapipe's binding limit.
pub const CHUNK_BYTES: u64 = 128 << 20;

/// The shader's `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MatchParams {
    cols: u32,
    across: u32,
    down: u32,
    n_cands: u32,
    keep: u32,
    uniform_limit: i32,
    pad0: u32,
    pad1: u32,
}

/// `is_uniform` as an integer bound on the sum of the doubled gradient magnitudes: the sum is an
/// integer, so `sum <= x` exactly when `sum <= floor(x)`, with x computed as the CPU does.
pub fn uniform_limit(k: usize, threshold: f64) -> i32 {
    let x = threshold * (2 * (k.max(1) - 1) * (k.max(1) - 1)) as f64 * LEVELS as f64;
    if x.is_nan() { -1 } else { x.floor().clamp(-1.0, i32::MAX as f64) as i32 }
}

/// The candidates as the shader reads them: per candidate its k x k densities, then its
/// (k-1)^2 doubled gradient magnitudes.
pub fn candidate_words(cands: &Candidates) -> Vec<u32> {
    let k = cands.k;
    (0..cands.len())
        .flat_map(|c| {
            let t = cands.tile(c);
            t.iter().map(|&d| d as u32).chain(gradients(t, k)).collect::<Vec<_>>()
        })
        .collect()
}

/// Ranks on the GPU; equal (`==`) to [`CpuScorer`] on the same input.
pub struct GpuScorer {
    gpu: Arc<GpuContext>,
    chunk_bytes: u64,
}

/// A rectangle of superpixels: columns i0..i0 + across, rows j0..j0 + down.
struct Rect {
    i0: usize,
    j0: usize,
    across: usize,
    down: usize,
}

impl GpuScorer {
    /// The scorer on `gpu`.
    pub fn new(gpu: Arc<GpuContext>) -> Self {
        GpuScorer { gpu, chunk_bytes: CHUNK_BYTES }
    }

    /// Caps each chunk's buffers at `bytes` (besides the adapter's limits): small values force
    /// many chunks, for tests.
    pub fn with_chunk_bytes(mut self, bytes: u64) -> Self {
        self.chunk_bytes = bytes.max(64);
        self
    }

    /// The rectangles the map is cut into: as wide as a binding allows, then as many rows.
    fn plan(&self, across: usize, down: usize, k: usize, per_superpixel: u64) -> Result<Vec<Rect>, Error> {
        let limit = self.gpu.max_binding(self.chunk_bytes);
        // Bytes per superpixel: its cells (two per word) or its results, whichever is larger.
        let unit = per_superpixel.max((k * k).div_ceil(2) as u64 * 4 + 4);
        let wide = ((limit / unit) as usize).min(across).min(WG * self.gpu.max_groups() as usize);
        if wide == 0 {
            return Err(self.gpu.too_large(format!("one superpixel's results ({per_superpixel} bytes)")).into());
        }
        let tall = ((limit / (unit * wide as u64)) as usize).clamp(1, self.gpu.max_groups() as usize);
        let mut rects = Vec::new();
        for j0 in (0..down).step_by(tall) {
            for i0 in (0..across).step_by(wide) {
                rects.push(Rect { i0, j0, across: wide.min(across - i0), down: tall.min(down - j0) });
            }
        }
        Ok(rects)
    }

    /// [`Scorer::rank`] with the device's errors reported instead of falling back.
    pub fn try_rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Result<Ranking, Error> {
        let k = cands.k;
        if !(1..=MAX_K).contains(&k) {
            return Err(Error::Param(format!("tile side {k} outside 1..={MAX_K}")));
        }
        let (across, down) = (map.cols / k, map.rows / k);
        let keep = params.keep.max(1);
        let mut ranking = Ranking { k, keep, across, down, entries: vec![(NONE, NONE); across * down * keep] };
        if across == 0 || down == 0 || cands.is_empty() {
            return Ok(ranking);
        }
        let n = cands.len();
        let table = keep > MAX_KEEP;
        let per_superpixel = if table { n as u64 * 4 } else { keep as u64 * 8 };
        let rects = self.plan(across, down, k, per_superpixel)?;
        let cand_bytes = bytemuck::cast_slice::<u32, u8>(&candidate_words(cands)).to_vec();
        if cand_bytes.len() as u64 > self.gpu.max_binding(u64::MAX) {
            return Err(self.gpu.too_large(format!("{n} candidates in one storage binding")).into());
        }
        let limit = uniform_limit(k, params.gradient_threshold);
        self.gpu.job(|gpu| {
            let entry = if table { "errors" } else { "rank" };
            let pipeline = KERNEL.pipeline(gpu, entry, &[("K", k as u32)])?;
            let biggest = rects.iter().map(|r| r.across * r.down).max().unwrap_or(0) as u64;
            let cells_buf = gpu.buffer(
                "cells",
                (biggest * (k * k) as u64).div_ceil(2) * 4,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            );
            let cands_buf = gpu.storage("candidates", &cand_bytes);
            let out_bytes = biggest * per_superpixel;
            let out_buf = gpu.buffer("ranking", out_bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
            let readback =
                gpu.buffer("readback", out_bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
            let uniform = gpu.uniform("params", &MatchParams::zeroed());
            let bind = gpu.bind(&pipeline, &[&uniform, &cells_buf, &cands_buf, &out_buf]);
            let mut packed = Vec::new();
            for r in &rects {
                pack_cells(map, k, r, &mut packed);
                gpu.queue.write_buffer(&cells_buf, 0, bytemuck::cast_slice(&packed));
                let p = MatchParams {
                    cols: (r.across * k) as u32,
                    across: r.across as u32,
                    down: r.down as u32,
                    n_cands: n as u32,
                    keep: keep as u32,
                    uniform_limit: limit,
                    pad0: 0,
                    pad1: 0,
                };
                gpu.queue.write_buffer(&uniform, 0, bytemuck::bytes_of(&p));
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                let groups_x = r.across.div_ceil(WG).min(gpu.max_groups() as usize) as u32;
                gpu.dispatch(&mut encoder, &pipeline, &bind, (groups_x, r.down as u32));
                let bytes = (r.across * r.down) as u64 * per_superpixel;
                gpu.finish_and_read(encoder, &out_buf, &readback, bytes, |b| {
                    if table { rank_table(&mut ranking, r, n, b) } else { copy_ranks(&mut ranking, r, b) }
                })?;
            }
            Ok(())
        })?;
        Ok(ranking)
    }
}

/// The cells of rectangle `r`, row-major, two u16 per word.
fn pack_cells(map: &QuantisedMap, k: usize, r: &Rect, out: &mut Vec<u32>) {
    out.clear();
    let mut half: Option<u32> = None;
    for row in r.j0 * k..(r.j0 + r.down) * k {
        for &q in &map.q[row * map.cols + r.i0 * k..][..r.across * k] {
            half = match half {
                None => Some(q as u32),
                Some(lo) => {
                    out.push(lo | (q as u32) << 16);
                    None
                }
            };
        }
    }
    out.extend(half);
}

/// Copies the kernel's (error, candidate) pairs of rectangle `r` into the ranking.
fn copy_ranks(ranking: &mut Ranking, r: &Rect, bytes: &[u8]) {
    let keep = ranking.keep;
    let mut w = words(bytes);
    for j in r.j0..r.j0 + r.down {
        let at = (j * ranking.across + r.i0) * keep;
        for e in &mut ranking.entries[at..at + r.across * keep] {
            *e = (w.next().unwrap_or(NONE), w.next().unwrap_or(NONE));
        }
    }
}

/// Ranks rectangle `r` from its full error table (`n` errors per superpixel), by error then
/// candidate index.
fn rank_table(ranking: &mut Ranking, r: &Rect, n: usize, bytes: &[u8]) {
    let keep = ranking.keep;
    let errors: Vec<u32> = words(bytes).collect();
    let mut all = Vec::with_capacity(n);
    for (s, table) in errors.chunks_exact(n).enumerate() {
        let (i, j) = (r.i0 + s % r.across, r.j0 + s / r.across);
        all.clear();
        all.extend(table.iter().enumerate().map(|(c, &e)| (e, c as u32)));
        all.sort_unstable();
        let at = (j * ranking.across + i) * keep;
        for (slot, &e) in ranking.entries[at..at + keep].iter_mut().zip(&all) {
            *slot = e;
        }
    }
}

impl Scorer for GpuScorer {
    fn name(&self) -> String {
        self.gpu.describe()
    }

    /// The GPU ranking; should the device fail, says so on stderr and ranks on the CPU instead,
    /// so the result is the same either way.
    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking {
        self.try_rank(map, cands, params).unwrap_or_else(|e| {
            eprintln!("wangfab: GPU scoring failed ({e}); scoring on the CPU");
            CpuScorer.rank(map, cands, params)
        })
    }
}

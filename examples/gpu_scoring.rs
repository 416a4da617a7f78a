//! Runs the matching kernel (Eq. 1-4, section 5.1) on buffers of your own: a density map and a set
//! of k x k candidate tiles, ranked on the GPU (lavapipe counts) and on the CPU, with the time of
//! each and a check that both rankings are equal.
//!
//! `cargo run --release --example gpu_scoring -- [cells per side] [k] [candidates]`

use std::sync::Arc;
use std::time::Instant;

use wangfab::gpu::{GpuContext, GpuScorer};
use wangfab::matching::error::{error_scale, quantise};
use wangfab::matching::{Candidates, CpuScorer, QuantisedMap, ScoreParams, Scorer};

fn main() {
    let arg = |i: usize, default: usize| std::env::args().nth(i).and_then(|a| a.parse().ok()).unwrap_or(default);
    let (side, k, n) = (arg(1, 1024), arg(2, 4), arg(3, 192));
    // A smooth density field: a radial gradient with ripples.
    let density = (0..side * side).map(|i| {
        let (x, y) = ((i % side) as f32 / side as f32 - 0.5, (i / side) as f32 / side as f32 - 0.5);
        let r = (x * x + y * y).sqrt();
        quantise(0.5 + 0.4 * (r * 40.0).sin() * (1.0 - r))
    });
    let map = QuantisedMap { cols: side, rows: side, q: density.collect() };
    // Candidates: tiles whose density ramps from one corner, at n levels.
    let cands = Candidates {
        k,
        density: (0..n)
            .flat_map(|c| (0..k * k).map(move |t| quantise((c as f32 + (t % k + t / k) as f32 / k as f32) / n as f32)))
            .collect(),
    };
    let params = ScoreParams::default();
    let pairs = (side / k).pow(2) * n;

    let t = Instant::now();
    let cpu = CpuScorer.rank(&map, &cands, &params);
    let cpu_s = t.elapsed().as_secs_f64();
    println!("{}: {:.3} s, {:.3e} evaluations/s", CpuScorer.name(), cpu_s, pairs as f64 / cpu_s);

    match GpuContext::request() {
        Ok(context) => {
            let gpu = GpuScorer::new(Arc::new(context));
            let t = Instant::now();
            let ranking = gpu.try_rank(&map, &cands, &params).expect("GPU ranking");
            let gpu_s = t.elapsed().as_secs_f64();
            println!("{}: {:.3} s, {:.3e} evaluations/s", gpu.name(), gpu_s, pairs as f64 / gpu_s);
            println!("rankings equal: {}", ranking == cpu);
        }
        Err(e) => println!("no GPU: {e}"),
    }
    let (e, c) = cpu.of(0, 0).next().expect("a candidate");
    println!("best candidate of superpixel (0, 0): {c}, error {:.4}", e as f64 / error_scale(k));
}

//! The GPU kernels against their CPU twins (issue 3): matching-error evaluations (candidate x
//! superpixel pairs) per second, candidate tiles rasterised per second at 256 x 256 samples, and
//! halftone megapixels per second with the peak host memory of a 12800 x 15360 render.
//! Run with `cargo bench --bench gpu`; the device is named on the first line. Without an adapter
//! only the CPU paths run.

use std::hint::black_box;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::export::{CellTiles, CpuHalftone, Staged, StripSource, line_bytes};
use wangfab::gpu::{CpuReason, GpuContext, GpuHalftone, GpuRasterizer, GpuScorer, Place, write_halftone_on};
use wangfab::matching::{Candidates, CpuScorer, QuantisedMap, ScoreParams, Scorer};
use wangfab::tile::{Coverage, CpuCoverage, Outline, Shape, TileGeometry};

/// A seeded stream of uniform draws in [0, 1).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    move || rng.random::<f64>()
}

fn geometries(n: usize) -> Vec<TileGeometry> {
    let mut u = uniform(1);
    (0..n)
        .map(|t| {
            let w = [u(), u(), u(), u()].map(|v| 0.05 + 0.55 * v);
            let p = 1.5 + 4.0 * u();
            TileGeometry::new(w, if t % 2 == 1 { Shape::ring(p, 0.02 + 0.1 * u()) } else { Shape::cross(p) })
        })
        .collect()
}

fn device() -> Option<Arc<GpuContext>> {
    static GPU: OnceLock<Option<Arc<GpuContext>>> = OnceLock::new();
    GPU.get_or_init(|| match GpuContext::request() {
        Ok(gpu) => {
            println!("GPU: {}", gpu.describe());
            Some(Arc::new(gpu))
        }
        Err(e) => {
            println!("no GPU, CPU paths only: {e}");
            None
        }
    })
    .clone()
}

/// Candidates per configuration: 192 (48 types x 4 rotations), fewer where the map has so many
/// superpixels that an iteration would pass 2^25 evaluations (at least 8).
fn matching(c: &mut Criterion) {
    let gpu = device().map(GpuScorer::new);
    let mut g = c.benchmark_group("matching");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    let params = ScoreParams { keep: 8, ..ScoreParams::default() };
    let mut u = uniform(2);
    for side in [512usize, 2048, 4096] {
        let map = QuantisedMap { cols: side, rows: side, q: (0..side * side).map(|_| (u() * 4096.0) as u16).collect() };
        for k in [1usize, 2, 4] {
            let superpixels = (side / k) * (side / k);
            // The CPU ranks the 192 candidates (48 types x 4 rotations) at every size;
            // lavapipe, 10-20x slower, gets fewer on large maps to keep a run short.
            let cpu_cands = Candidates { k, density: (0..192 * k * k).map(|_| (u() * 4096.0) as u16).collect() };
            g.throughput(Throughput::Elements((superpixels * 192) as u64));
            g.bench_with_input(BenchmarkId::new("cpu", format!("{side}^2 k={k} n=192")), &(), |b, _| {
                b.iter(|| CpuScorer.rank(&map, &cpu_cands, &params))
            });
            let n = ((1usize << 25) / superpixels).clamp(8, 192);
            let cands = Candidates { k, density: (0..n * k * k).map(|_| (u() * 4096.0) as u16).collect() };
            g.throughput(Throughput::Elements((superpixels * n) as u64));
            let id = format!("{side}^2 k={k} n={n}");
            if let Some(s) = &gpu {
                g.bench_with_input(BenchmarkId::new("gpu", &id), &(), |b, _| {
                    b.iter(|| s.try_rank(&map, &cands, &params).unwrap())
                });
            }
        }
    }
    g.finish();
}

fn rasterisation(c: &mut Criterion) {
    let outlines: Vec<Outline> = geometries(512).iter().map(|g| g.outline()).collect();
    let mut g = c.benchmark_group("rasterisation 256x256");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    g.throughput(Throughput::Elements(outlines.len() as u64));
    g.bench_function("cpu", |b| b.iter(|| CpuCoverage.coverage(&outlines, 256, 4).unwrap()));
    if let Some(r) = device().map(GpuRasterizer::new) {
        g.bench_function("gpu", |b| b.iter(|| r.coverage(&outlines, 256, 4).unwrap()));
    }
    g.finish();
}

/// The peak resident memory so far, in MiB, and a reset of it (Linux; `None` elsewhere).
fn peak_rss_mib(reset: bool) -> Option<f64> {
    let kib = std::fs::read_to_string("/proc/self/status")
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches(" kB")
        .parse::<f64>()
        .ok()?;
    if reset {
        std::fs::write("/proc/self/clear_refs", "5").ok()?;
    }
    Some(kib / 1024.0)
}

fn render(c: &mut Criterion) {
    let (cols, rows, px) = (100, 120, 128);
    let mut u = uniform(3);
    let geometries = geometries(48);
    let cells = (0..cols * rows).map(|_| ((u() * 48.0) as u32 % 48, (u() * 4.0) as u8 % 4)).collect();
    let tiles = CellTiles { cols, rows, geometries, cells };
    // Peak host memory of whole PNG writes, each measured from a reset high-water mark.
    let dir = std::env::temp_dir();
    let places = [Some(Place::Cpu(CpuReason::Chosen)), device().map(Place::Gpu)];
    for place in places.iter().flatten() {
        peak_rss_mib(true);
        let before = peak_rss_mib(false);
        let dest = dir.join(format!("wangfab-bench-{}.png", std::process::id()));
        let t = std::time::Instant::now();
        let mut staged = Staged::new();
        match write_halftone_on(place, &tiles, px, &dest, &mut staged) {
            Ok(()) => println!(
                "halftone on {}: 12800 x 15360 PNG in {:.2} s, peak RSS {:.0} MiB (from {:.0} MiB before)",
                place.name(),
                t.elapsed().as_secs_f64(),
                peak_rss_mib(false).unwrap_or(f64::NAN),
                before.unwrap_or(f64::NAN)
            ),
            Err(e) => println!("{} render: {e}", place.name()),
        }
        drop(staged);
    }
    let mut g = c.benchmark_group("render 12800x15360");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    g.throughput(Throughput::Elements((cols * rows * px * px) as u64));
    let mut out = vec![0u8; px * line_bytes(&tiles, px)];
    let cpu = CpuHalftone::new(&tiles, px);
    g.bench_function("cpu strips", |b| {
        b.iter(|| {
            for r in 0..rows {
                cpu.strip(&tiles, r, &mut out);
            }
            black_box(&out);
        })
    });
    if let Some(gpu) = device() {
        // A fresh renderer per iteration: one keeps its last batch of strips.
        g.bench_function("gpu strips", |b| {
            b.iter(|| {
                let mut gpu = GpuHalftone::new(gpu.clone(), &tiles, px).unwrap();
                for r in 0..rows {
                    gpu.strip(r, &mut out).unwrap();
                }
                black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, render, rasterisation, matching);
criterion_main!(benches);

//! The rate-distortion tiler (issue 12) on the CPU path: one block step, a fixed-lambda tiling at
//! 100^2 cells, a budgeted tiling (`--target-pieces --max-types 90`, tile set with two variants
//! prebuilt) at 100^2 and 1000^2 cells, beside the paper's psi pipeline at the same piece budget.
//! Run with `cargo bench --bench rate_distortion` (the 1000^2 group takes several minutes).
//! The tiler runs under the CLI's allocator (src/main.rs), as `wangfab tile` runs it; the README
//! gives the figures under the system's malloc too (this file without its `#[global_allocator]`).

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use wangfab::density::{DensityMap, LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::matching::CpuScorer;
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::rd::{Aim, BlockProblem, MAX_COLORS, solve_block, tile_rd};
use wangfab::tiling::{MultiScaleOptions, PsiTarget, Strategy, search_psi};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn set(variants: usize) -> TileSet {
    let mut set = TileSet::build(TileSetParams { variants, ..Default::default() }).unwrap();
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    set
}

fn map(set: &TileSet, cols: usize) -> (DensityMap, Mapping) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/coins.png");
    let field = load_field(&path, LoadOptions::default()).unwrap();
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    (density_map(&field, cols, cols, mapping), mapping)
}

/// One 4x4 block with 3 colours, every border edge free and a 2x2 and a 4x4 piece possible
/// everywhere (fixed pseudo-random costs): the step every descent repeats, 62500 times a sweep at
/// 1000^2.
fn block(c: &mut Criterion) {
    let (n, b, tuples) = (3, 4, 81);
    let cost = |i: usize, scale: f32| ((i * 7919 + 13) % 1009) as f32 / 1009.0 * scale;
    let cell: Vec<f32> = (0..b * b * tuples).map(|i| cost(i, 1.0)).collect();
    let unary: Vec<f32> = (0..4 * b * MAX_COLORS).map(|i| cost(i + 5, 0.5)).collect();
    let pieces: Vec<Vec<f32>> = (0..5).map(|q| (0..tuples).map(|t| cost(q * tuples + t + 17, 2.0)).collect()).collect();
    let problem = BlockProblem {
        n,
        b,
        lambda: 0.05,
        cell: &cell,
        counted: &[true; 16],
        unary: &unary,
        quad: [Some(&pieces[0]), Some(&pieces[1]), Some(&pieces[2]), Some(&pieces[3])],
        whole: Some(&pieces[4]),
    };
    let (h, v) = (vec![0u8; (b + 1) * b], vec![0u8; b * (b + 1)]);
    c.bench_function("rate-distortion block step 4x4, 3 colours", |bench| bench.iter(|| solve_block(&problem, &h, &v)));
}

fn small(c: &mut Criterion) {
    let mut g = c.benchmark_group("rate-distortion 100x100");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    let one = set(1);
    let (m, mapping) = map(&one, 100);
    let opts = MultiScaleOptions::default();
    g.bench_function("fixed lambda 0.02", |b| {
        b.iter(|| tile_rd(&one, &m, mapping, &opts, &CpuScorer, Aim::Lambda(0.02)).unwrap())
    });
    let two = set(2);
    let budget = MultiScaleOptions { max_types: Some(90), ..Default::default() };
    g.bench_function("2500 pieces, 90 types", |b| {
        b.iter(|| tile_rd(&two, &m, mapping, &budget, &CpuScorer, Aim::Pieces(2500)).unwrap())
    });
    let paper = MultiScaleOptions { strategy: Strategy::Paper, ..Default::default() };
    g.bench_function("paper psi pipeline, 2500 pieces", |b| {
        b.iter(|| search_psi(&one, &m, mapping, &paper, &CpuScorer, PsiTarget::Pieces(2500)))
    });
    g.finish();
}

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("rate-distortion 1000x1000");
    g.sample_size(10).measurement_time(Duration::from_secs(600));
    let two = set(2);
    let (m, mapping) = map(&two, 1000);
    let budget = MultiScaleOptions { max_types: Some(90), ..Default::default() };
    g.bench_function("250000 pieces, 90 types", |b| {
        b.iter(|| tile_rd(&two, &m, mapping, &budget, &CpuScorer, Aim::Pieces(250_000)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, block, small, large);
criterion_main!(benches);

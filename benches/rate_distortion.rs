//! The rate-distortion tiler (issue 12) on the CPU path: a fixed-lambda tiling at 100^2 cells,
//! a budgeted tiling (`--target-pieces --max-types 90`, tile set with two variants prebuilt) at
//! 100^2 and 1000^2 cells, beside the paper's psi pipeline at the same piece budget.
//! Run with `cargo bench --bench rate_distortion` (the 1000^2 group takes several minutes).

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use wangfab::density::{DensityMap, LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::matching::CpuScorer;
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::rd::{Aim, tile_rd};
use wangfab::tiling::{MultiScaleOptions, PsiTarget, Strategy, search_psi};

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

criterion_group!(benches, small, large);
criterion_main!(benches);

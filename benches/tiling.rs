//! Tile-set build and single-scale tiling throughput (issue: core). Run with
//! `cargo bench --bench tiling`; the figures go in the issue note with the machine.

use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use wangfab::density::{DensityMap, LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{Strategy, tile_single_scale};

fn map(set: &TileSet, cells: usize) -> DensityMap {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/coins.png");
    let field = load_field(&path, LoadOptions::default()).unwrap();
    density_map(&field, cells, cells, Mapping { mode: RangeMode::Linear, range: set.params.density_range })
}

fn tileset(c: &mut Criterion) {
    let mut g = c.benchmark_group("tileset");
    g.sample_size(10);
    g.bench_function("build RES", |b| b.iter(|| TileSet::build(TileSetParams::default()).unwrap()));
    g.finish();
}

fn single_scale(c: &mut Criterion) {
    let set = TileSet::build(TileSetParams::default()).unwrap();
    let mut g = c.benchmark_group("single-scale");
    g.sample_size(10).warm_up_time(Duration::from_secs(1));
    for cells in [100, 512, 2048] {
        let m = map(&set, cells);
        g.throughput(Throughput::Elements((cells * cells) as u64));
        for (name, s) in [("optimize", Strategy::Optimize), ("scanline", Strategy::Paper)] {
            g.bench_with_input(BenchmarkId::new(name, format!("{cells}x{cells}")), &m, |b, m| {
                b.iter(|| tile_single_scale(&set, m, s))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, tileset, single_scale);
criterion_main!(benches);

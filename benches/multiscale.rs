//! Multi-scale throughput (issue: multi-scale tiles): building RES + 2-RCS + 4-RCS, and
//! hierarchical tiling with dynamic generation at 100^2, 1000^2 and 4096^2 cells on the CPU path.
//! Run with `cargo bench --bench multiscale`.

use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use wangfab::density::{LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::matching::CpuScorer;
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{MultiScaleOptions, tile_at};

fn library() -> TileSet {
    let mut set = TileSet::build(TileSetParams::default()).unwrap();
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    set
}

fn build(c: &mut Criterion) {
    let mut g = c.benchmark_group("tileset");
    g.sample_size(10);
    g.bench_function("RES + 2-RCS + 4-RCS (exact)", |b| b.iter(library));
    g.bench_function("RES + 2-RCS + 4-RCS (paper)", |b| {
        b.iter(|| {
            let mut set = TileSet::build(TileSetParams::default()).unwrap();
            set.add_rcs(&[4, 2], Generator::Paper, 0);
            set
        })
    });
    g.finish();
}

fn tiling(c: &mut Criterion) {
    let set = library();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/moon.png");
    let field = load_field(&path, LoadOptions::default()).unwrap();
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    let opts = MultiScaleOptions::default();
    let mut g = c.benchmark_group("multi-scale");
    g.sample_size(10).warm_up_time(Duration::from_secs(1));
    for cells in [100, 1000, 4096] {
        let map = density_map(&field, cells, cells, mapping);
        g.throughput(Throughput::Elements((cells * cells) as u64));
        if cells > 1000 {
            g.measurement_time(Duration::from_secs(60));
        }
        g.bench_with_input(BenchmarkId::new("optimize+dynamic", format!("{cells}x{cells}")), &map, |b, map| {
            b.iter(|| tile_at(&set, map, mapping, &opts, &CpuScorer, opts.psi))
        });
    }
    g.finish();
}

criterion_group!(benches, build, tiling);
criterion_main!(benches);

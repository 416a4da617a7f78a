//! Fabrication export (issue: fabrication output): every file of a 100 x 120 plan (the paper's
//! "Girl" wall) with about 80-90 tile types: cut files per type (SVG, DXF, STL), cutting sheets,
//! assembly guide, BOM and check; target under 2 s. Run with `cargo bench --bench export`.

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use wangfab::density::{LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::export::fab::{ExportOptions, export};
use wangfab::matching::CpuScorer;
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{MultiScaleOptions, tile_at};

fn fabrication(c: &mut Criterion) {
    let mut set = TileSet::build(TileSetParams::default()).unwrap();
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/coins.png");
    let field = load_field(&path, LoadOptions::default()).unwrap();
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    let map = density_map(&field, 100, 120, mapping);
    let opts = MultiScaleOptions::default();
    let plan = tile_at(&set, &map, mapping, &opts, &CpuScorer, opts.psi).plan;
    eprintln!("plan: 100 x 120 cells, {} types, {} pieces", plan.tile_types.len(), plan.placements.len());
    let dir = tempfile::tempdir().unwrap();
    let fab = ExportOptions { stl: true, ..ExportOptions::default() };
    let mut g = c.benchmark_group("export");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(20));
    g.bench_function("100x120 plan, all files", |b| b.iter(|| export(&plan, dir.path(), &fab).unwrap()));
    g.finish();
}

criterion_group!(benches, fabrication);
criterion_main!(benches);

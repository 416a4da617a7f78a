//! The viewer's hot paths (issue: the egui viewer), on the CPU path as the viewer runs here:
//! - psi change -> new halftone image for 200 x 200 cells: the tiling with warm ranking caches,
//!   the scene, and the visible halftone rendered at 4 pixels per cell (the whole wall in 800 x 800);
//!   between two psi values (0.1 and 0.08, so the dynamic tiles of each repeat), and to a psi not
//!   asked for before (0.070 to 0.130 in steps of 0.001, as the slider moves);
//! - a pan frame on a 1000 x 1000 plan at 8 pixels per cell in a 1280 x 800 canvas: the camera moves
//!   8 pixels a frame and the view texture is re-rendered whenever the visible cells leave it
//!   (mean over frames), and the cost of one such re-render.
//!
//! Run with `cargo bench --bench viewer`. The texture upload to the GPU is not included.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use egui::{Rect, pos2, vec2};
use wangfab::density::{LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::tile::CpuCoverage;
use wangfab::viewer::canvas::{Camera, plan_region};
use wangfab::viewer::params::Params;
use wangfab::viewer::pipeline::{Input, Scene, Tiler};
use wangfab::viewer::raster::{Rasters, Region, Scale, render};
use wangfab::viewer::views::View;

fn square_input(cells: usize) -> Input {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/coins.png");
    let field = load_field(&path, LoadOptions::default()).unwrap();
    let mapping = Mapping { mode: RangeMode::Linear, range: (0.1, 0.9) };
    Input::Map(density_map(&field, cells, cells, mapping), mapping)
}

fn psi_change(c: &mut Criterion) {
    let input = square_input(200);
    let mut tiler = Tiler::default();
    let mut params = Params { cols: 200, ..Params::default() };
    // The first tiling fills the caches, as the viewer's first tiling of an input does.
    tiler.tile(&input, &params, 200).unwrap();
    // Stage times, warm (this tiler's caches) and cold (a new tiler: tile set and rankings anew).
    for (dynamic, psi) in [(true, 0.1), (false, 0.1)] {
        let p = Params { dynamic, psi, ..params.clone() };
        for (name, t) in [("warm", &mut tiler), ("cold", &mut Tiler::default())] {
            let (_, times) = t.tile(&input, &p, 200).unwrap();
            let line: Vec<String> = times.iter().map(|(n, d)| format!("{n} {:.1} ms", d.as_secs_f64() * 1e3)).collect();
            println!("psi {psi}, dynamic {dynamic}, {name}: {}", line.join(" | "));
        }
    }
    let mut g = c.benchmark_group("viewer");
    g.sample_size(20).warm_up_time(Duration::from_secs(1));
    let mut flip = false;
    // Kept across changes, as the viewer keeps them: only new geometries are supersampled.
    let mut rasters = Rasters::new(4);
    g.bench_function("psi change -> halftone 200x200", |b| {
        b.iter(|| {
            flip = !flip;
            params.psi = if flip { 0.1 } else { 0.08 };
            let (scene, _) = tiler.tile(&input, &params, 200).unwrap();
            let region = Region { col: 0, row: 0, cols: 200, rows: 200 };
            render(&scene, View::Halftone, region, Scale { px: 4, bin: 1 }, &mut rasters, &CpuCoverage).unwrap()
        })
    });
    // The slider's psi values, 0.001 apart, each visited once per 61 iterations in a scattered
    // order: their dynamic tiles are new to the ranking cache unless they repeat an earlier set.
    let mut step = 0;
    g.bench_function("psi change to a new psi -> halftone 200x200", |b| {
        b.iter(|| {
            step += 1;
            params.psi = 0.070 + 0.001 * ((step * 37) % 61) as f64;
            let (scene, _) = tiler.tile(&input, &params, 200).unwrap();
            let region = Region { col: 0, row: 0, cols: 200, rows: 200 };
            render(&scene, View::Halftone, region, Scale { px: 4, bin: 1 }, &mut rasters, &CpuCoverage).unwrap()
        })
    });
    g.finish();
}

fn pan(c: &mut Criterion) {
    let input = square_input(1000);
    let mut tiler = Tiler::default();
    let params = Params { cols: 1000, ..Params::default() };
    let scene: Arc<Scene> = Arc::new(tiler.tile(&input, &params, 1000).unwrap().0);
    let rect = Rect::from_min_size(pos2(0.0, 0.0), vec2(1280.0, 800.0));
    let mut camera = Camera { center: pos2(200.0, 500.0), zoom: 8.0 };
    let mut rasters = Rasters::new(8);
    let mut shown: Option<Region> = None;
    let mut g = c.benchmark_group("viewer");
    g.sample_size(20).warm_up_time(Duration::from_secs(1));
    g.bench_function("pan frame 1000x1000 (8 px/cell, 1280x800)", |b| {
        b.iter(|| {
            // 8 pixels a frame to the right, back to the left edge at the far side.
            camera.center.x += 1.0;
            if camera.center.x > 900.0 {
                camera.center.x = 100.0;
            }
            let visible = camera.visible(rect, 1000, 1000).unwrap();
            if shown.is_none_or(|s| !s.contains(&visible)) {
                let (region, scale) = plan_region(visible, 1000, 1000, camera.zoom, 1.0);
                assert_eq!(scale, Scale { px: 8, bin: 1 });
                let image = render(&scene, View::Halftone, region, scale, &mut rasters, &CpuCoverage).unwrap();
                shown = Some(region);
                return image.size[0];
            }
            0
        })
    });
    let visible = camera.visible(rect, 1000, 1000).unwrap();
    let (region, scale) = plan_region(visible, 1000, 1000, camera.zoom, 1.0);
    g.bench_function("re-render 1000x1000 view region (8 px/cell, 1280x800 + margin)", |b| {
        b.iter(|| render(&scene, View::Halftone, region, scale, &mut rasters, &CpuCoverage).unwrap())
    });
    g.finish();
}

criterion_group!(benches, psi_change, pan);
criterion_main!(benches);

//! The rasterisation kernel (`shaders/rasterize.wgsl`) against its CPU twin (`tile::rasterize`) and
//! the exact area of the flattened outline (section 4.1): random tile geometries, and a batch large
//! enough to need more than 65535 workgroups and more than one 128 MiB segment buffer.

mod gpu_common;

use std::process::ExitCode;
use std::sync::Arc;

use gpu_common::{Mix, gpu};
use proptest::prelude::*;
use wangfab::gpu::{GpuContext, GpuRasterizer};
use wangfab::tile::{Coverage, CpuCoverage, Outline, Shape, TileGeometry};

fn main() -> ExitCode {
    gpu_common::run(vec![
        ("gpu_coverage_matches_the_cpu_raster_and_the_area", |_| gpu_coverage_matches_the_cpu_raster_and_the_area()),
        ("seventy_thousand_tiles_in_chunks", seventy_thousand_tiles_in_chunks),
    ])
}

/// A fabricable geometry from four uniform draws and a rule.
fn geometry(w: [f64; 4], exponent: f64, ring: bool, hole: f64) -> TileGeometry {
    let widths = w.map(|v| 0.05 + 0.55 * v);
    let shape = if ring {
        let max = TileGeometry::max_hole_radius(widths, exponent, 0.03);
        Shape::ring(exponent, 0.015 + (max - 0.015).max(0.0) * hole)
    } else {
        Shape::cross(exponent)
    };
    TileGeometry::new(widths, shape)
}

fn geometries() -> impl Strategy<Value = Vec<TileGeometry>> {
    proptest::collection::vec(
        ([0.0f64..1.0, 0.0..1.0, 0.0..1.0, 0.0..1.0], 1.3f64..6.0, any::<bool>(), 0.0f64..1.0)
            .prop_map(|(w, p, ring, hole)| geometry(w, p, ring, hole)),
        1..12,
    )
}

/// Compares the GPU counts with the CPU twin's (`slack` samples per tile at most) and, when
/// `area` is set, the total with the exact area. Point sampling moves each span end by at most
/// half a pixel and each row by at most half a row, so the count is within half a pixel times the
/// outline's L1 perimeter of the area; on random tiles the error reaches a quarter of that bound
/// (4000 geometries at 256 samples), and a relative bound such as 0.5% fails on thin rings.
fn check(gpu: &GpuRasterizer, geoms: &[TileGeometry], samples: usize, k: usize, slack: u32, area: bool) {
    let outlines: Vec<Outline> = geoms.iter().map(|g| g.outline()).collect();
    let on_gpu = gpu.coverage(&outlines, samples, k).expect("GPU coverage");
    let on_cpu = CpuCoverage.coverage(&outlines, samples, k).unwrap();
    assert_eq!(on_gpu.len(), outlines.len() * k * k);
    for (t, g) in geoms.iter().enumerate() {
        let (a, b) = (&on_gpu[t * k * k..][..k * k], &on_cpu[t * k * k..][..k * k]);
        let apart: u32 = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).sum();
        assert!(apart <= slack, "tile {t}: {apart} samples apart from the CPU raster ({g:?})");
        let exact = g.density();
        let fraction = a.iter().sum::<u32>() as f64 / (samples * samples) as f64;
        let outline = &outlines[t];
        let l1: f64 = outline
            .rings()
            .map(|r| (0..r.len()).map(|i| (r[(i + 1) % r.len()] - r[i]).abs().element_sum()).sum::<f64>())
            .sum();
        let bound = l1 / (2.0 * samples as f64);
        if area {
            assert!(
                (fraction - exact).abs() <= bound,
                "tile {t}: coverage {fraction} vs area {exact}, bound {bound} ({g:?})"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    fn gpu_coverage_matches_the_cpu_raster_and_the_area(geoms in geometries(), k in prop_oneof![Just(1usize), Just(2), Just(4), Just(8)]) {
        let gpu = gpu().expect("the tests' device");
        check(&GpuRasterizer::new(gpu.clone()), &geoms, 256, k, 16, true);
    }
}

fn seventy_thousand_tiles_in_chunks(gpu: &Arc<GpuContext>) {
    // 70000 workgroups, and about 200 MiB of segments: two bindings on lavapipe.
    let mut mix = Mix::new(5);
    let mut u = || (mix.draw() >> 11) as f64 / (1u64 << 53) as f64;
    let geoms: Vec<TileGeometry> =
        (0..70_000).map(|_| geometry([u(), u(), u(), u()], 1.5 + 4.0 * u(), u() < 0.5, u())).collect();
    // At 32 samples a tile's count may be off the exact area by more than 0.5%: compare with the
    // CPU raster only.
    check(&GpuRasterizer::new(gpu.clone()), &geoms, 32, 2, 4, false);
}

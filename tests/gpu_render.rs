//! The render kernel (`shaders/render.wgsl`) against `CpuHalftone::strip`: identical bytes for
//! random plans, cell sizes and dispatch limits, batches of more than 65535 workgroups, and a
//! whole PNG written both ways.

mod gpu_common;

use std::process::ExitCode;
use std::sync::Arc;

use gpu_common::{Mix, gpu};
use proptest::prelude::*;
use wangfab::export::{CellTiles, CpuHalftone, Staged, StripSource, line_bytes};
use wangfab::gpu::{CpuReason, GpuContext, GpuHalftone, Place, copy_bandwidth, copy_on_gpu, write_halftone_on};
use wangfab::tile::{Shape, TileGeometry};

fn main() -> ExitCode {
    gpu_common::run(vec![
        ("gpu_strips_equal_cpu_strips", |_| gpu_strips_equal_cpu_strips()),
        ("strips_split_into_dispatches", strips_split_into_dispatches),
        ("batches_of_more_than_65535_workgroups", batches_of_more_than_65535_workgroups),
        ("the_png_is_the_same_on_both_devices", the_png_is_the_same_on_both_devices),
        ("the_copy_kernel_copies_every_byte", the_copy_kernel_copies_every_byte),
    ])
}

fn tiles(cols: usize, rows: usize, types: usize, seed: u64) -> CellTiles {
    let mut mix = Mix::new(seed);
    let mut u = || (mix.draw() >> 11) as f64 / (1u64 << 53) as f64;
    let geometries = (0..types)
        .map(|t| {
            let w = [u(), u(), u(), u()].map(|v| 0.05 + 0.55 * v);
            let p = 1.5 + 4.0 * u();
            let shape = if t % 2 == 1 { Shape::ring(p, 0.02 + 0.1 * u()) } else { Shape::cross(p) };
            TileGeometry::new(w, shape)
        })
        .collect();
    let cells = (0..cols * rows)
        .map(|_| (((u() * types as f64) as u32).min(types as u32 - 1), (u() * 4.0) as u8 % 4))
        .collect();
    CellTiles { cols, rows, geometries, cells }
}

/// Every strip of `gpu` equals the CPU renderer's.
fn assert_same_strips(tiles: &CellTiles, px: usize, gpu: &mut GpuHalftone) {
    let cpu = CpuHalftone::new(tiles, px);
    let n = px * line_bytes(tiles, px);
    let (mut a, mut b) = (vec![0u8; n], vec![0u8; n]);
    for r in 0..tiles.rows {
        cpu.strip(tiles, r, &mut a);
        gpu.strip(r, &mut b).expect("GPU strip");
        assert!(a == b, "strip {r} differs ({} x {} cells at {px} px)", tiles.cols, tiles.rows);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    fn gpu_strips_equal_cpu_strips(
        cols in 1usize..12,
        rows in 1usize..6,
        types in 1usize..6,
        px in 1usize..70,
        limit in prop_oneof![Just(u64::MAX), 64u64..4096],
        seed in any::<u64>(),
    ) {
        let gpu = gpu().expect("the tests' device");
        let t = tiles(cols, rows, types, seed);
        // A limit below a line or the runs table is refused; otherwise it only splits strips
        // into dispatches.
        match GpuHalftone::with_limit(gpu.clone(), &t, px, limit) {
            Ok(mut g) => assert_same_strips(&t, px, &mut g),
            Err(e) => prop_assert!(limit != u64::MAX && e.to_string().contains("exceed"), "{e}"),
        }
    }
}

fn strips_split_into_dispatches(gpu: &Arc<GpuContext>) {
    // 320-byte lines, 4 KiB buffers: 12 lines per dispatch, 6 dispatches per strip.
    let t = tiles(40, 3, 1, 4);
    assert_same_strips(&t, 64, &mut GpuHalftone::with_limit(gpu.clone(), &t, 64, 4096).unwrap());
}

fn batches_of_more_than_65535_workgroups(gpu: &Arc<GpuContext>) {
    // 200 x 50 cells at 128 px: one batch of 20 MB, 80000 workgroups of 256 bytes.
    let t = tiles(200, 50, 8, 3);
    assert_same_strips(&t, 128, &mut GpuHalftone::new(gpu.clone(), &t, 128).unwrap());
}

fn the_png_is_the_same_on_both_devices(gpu: &Arc<GpuContext>) {
    let dir = tempfile::tempdir().unwrap();
    let t = tiles(13, 7, 5, 9);
    let (on_gpu, on_cpu) = (dir.path().join("gpu.png"), dir.path().join("cpu.png"));
    let mut staged = Staged::new();
    write_halftone_on(&Place::Gpu(gpu.clone()), &t, 37, &on_gpu, &mut staged).unwrap();
    write_halftone_on(&Place::Cpu(CpuReason::Chosen), &t, 37, &on_cpu, &mut staged).unwrap();
    staged.commit().unwrap();
    assert!(std::fs::read(&on_gpu).unwrap() == std::fs::read(&on_cpu).unwrap());
}

/// `copy.wgsl` (the bound of `wangfab bench`) against its CPU twin, a memcpy: every byte, for
/// sizes that leave the last workgroup partly idle.
fn the_copy_kernel_copies_every_byte(gpu: &Arc<GpuContext>) {
    let mut mix = Mix::new(9);
    for words in [0usize, 1, 255, 256, 257, 70_000, 1 << 20] {
        let data: Vec<u8> = (0..words * 16).map(|_| mix.draw() as u8).collect();
        let copied = copy_on_gpu(gpu, &data).unwrap();
        assert!(copied == data, "{words} words");
    }
    assert!(copy_bandwidth(gpu, 1 << 20).unwrap() > 0.0);
}

//! Brick Wang tiling throughput (section 4 is linear in the cells): square boards with holes and
//! random boundary colours (the input of `wangfab bench`'s brick workloads), from 256^2 to 4096^2
//! cells, reported in cells per second. The time per cell should stay flat across sizes.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use wangfab::brick::solve;
use wangfab::workloads::brick_board as board_with_holes;

fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("brick/solve");
    group.sample_size(10);
    for side in [256, 512, 1024, 2048, 4096] {
        let board = board_with_holes(side, 1);
        group.throughput(Throughput::Elements((side * side) as u64));
        group.bench_with_input(BenchmarkId::from_parameter(format!("{side}x{side}")), &board, |b, board| {
            b.iter(|| solve(black_box(board), 7).expect("walls with holes are always solvable"))
        });
    }
    group.finish();
    if let Some(peak) = peak_rss_bytes() {
        eprintln!("peak resident memory {:.1} bytes per cell of the 4096^2 board", peak as f64 / (4096.0 * 4096.0));
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

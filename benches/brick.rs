//! Brick Wang tiling throughput (section 4 is linear in the cells): square boards with holes and
//! random boundary colours, from 256^2 to 4096^2 cells, reported in cells per second. The time
//! per cell should stay flat across sizes.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::brick::{Board, BoundaryLeg, Cell, Side, solve};

/// A `side` x `side` wall with windows (rectangular holes, one in most 16 x 16 blocks, about a
/// sixth of the area) and random colours on every leg that leads off the board.
fn board_with_holes(side: usize, seed: u64) -> Board {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cells = vec![Cell::Free; side * side];
    for by in (0..side).step_by(16) {
        for bx in (0..side).step_by(16) {
            if rng.random_bool(0.2) {
                continue;
            }
            let (w, h) = (rng.random_range(3..12), rng.random_range(3..12));
            let (x0, y0) = (bx + rng.random_range(1..15 - w), by + rng.random_range(1..15 - h));
            for y in y0..y0 + h {
                cells[y * side + x0..y * side + x0 + w].fill(Cell::Off);
            }
        }
    }
    let mut boundary = Vec::new();
    for y in 0..side {
        for x in 0..side {
            if cells[y * side + x] == Cell::Off {
                continue;
            }
            for s in Side::ALL {
                let (dx, dy) = s.offset();
                let (nx, ny) = (x as isize + dx, y as isize + dy);
                let inside = nx >= 0 && ny >= 0 && (nx as usize) < side && (ny as usize) < side;
                if !inside || cells[ny as usize * side + nx as usize] == Cell::Off {
                    boundary.push(BoundaryLeg { col: x, row: y, side: s, color: rng.random_range(0..3) });
                }
            }
        }
    }
    Board::new(side, side, 3, false, &cells, boundary).expect("a valid board")
}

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

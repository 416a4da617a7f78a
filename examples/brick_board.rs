//! Library use of the brick Wang tiling: a wall with a window, random colours along its border,
//! solved, checked per component, written as a board file and a PNG.
//!
//! `cargo run --example brick_board -- OUT_DIR`

use std::fs::File;
use std::io::BufWriter;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::brick::io::write_board;
use wangfab::brick::render::write_png;
use wangfab::brick::{Board, BoundaryLeg, Cell, Side, check, solve};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let (cols, rows) = (12, 8);
    // A wall with a 4 x 3 window: the window is off the board.
    let window = |x: usize, y: usize| (4..8).contains(&x) && (2..5).contains(&y);
    let cells: Vec<Cell> =
        (0..cols * rows).map(|k| if window(k % cols, k / cols) { Cell::Off } else { Cell::Free }).collect();
    // Random colours on every leg that leads off the board: the outer edge and round the window.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut boundary = Vec::new();
    for (k, cell) in cells.iter().enumerate() {
        let (x, y) = (k % cols, k / cols);
        for side in Side::ALL.into_iter().filter(|_| *cell == Cell::Free) {
            let (dx, dy) = side.offset();
            let (nx, ny) = (x as isize + dx, y as isize + dy);
            let inside = nx >= 0 && ny >= 0 && (nx as usize) < cols && (ny as usize) < rows;
            if !inside || window(nx as usize, ny as usize) {
                boundary.push(BoundaryLeg { col: x, row: y, side, color: rng.random_range(0..3) });
            }
        }
    }
    let board = Board::new(cols, rows, 3, false, &cells, boundary)?;
    for report in check(&board) {
        println!("{report}");
    }
    let solved = solve(&board, 7)?;
    write_board(&solved, BufWriter::new(File::create(out.join("wall.bricks.json"))?))?;
    write_png(&solved, 16, BufWriter::new(File::create(out.join("wall.bricks.png"))?))?;
    println!("wrote {}", out.join("wall.bricks.{json,png}").display());
    Ok(())
}

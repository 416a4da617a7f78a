//! Renderings: in the PNG every brick is one connected area between mortar lines, one colour; the
//! SVG has one rectangle per whole brick.

#[path = "brick_common.rs"]
mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wangfab::brick::render::{write_png, write_svg};
use wangfab::brick::{Board, Cell, solve};

const MORTAR: [u8; 3] = [70, 64, 60];
const BACKGROUND: [u8; 3] = [255, 255, 255];

/// Connected areas (4-neighbour) of brick pixels; panics if one holds two colours.
fn brick_areas(img: &image::RgbImage) -> usize {
    let (w, h) = img.dimensions();
    let mut seen = vec![false; (w * h) as usize];
    let mut areas = 0;
    for start in 0..w * h {
        let p = img.get_pixel(start % w, start / w).0;
        if seen[start as usize] || p == MORTAR || p == BACKGROUND {
            continue;
        }
        areas += 1;
        seen[start as usize] = true;
        let mut stack = vec![start];
        while let Some(k) = stack.pop() {
            let (x, y) = (k % w, k / w);
            assert_eq!(img.get_pixel(x, y).0, p, "an area with two colours at ({x}, {y})");
            let next = [(x + 1, y), (x.wrapping_sub(1), y), (x, y + 1), (x, y.wrapping_sub(1))];
            for (nx, ny) in next {
                if nx < w && ny < h && !seen[(ny * w + nx) as usize] {
                    let q = img.get_pixel(nx, ny).0;
                    if q != MORTAR && q != BACKGROUND {
                        seen[(ny * w + nx) as usize] = true;
                        stack.push(ny * w + nx);
                    }
                }
            }
        }
    }
    areas
}

/// The bricks of a board: one per grid vertex, split where the tiles round it are not joined up.
fn expected_bricks(board: &Board) -> usize {
    let on = |x: isize, y: isize| {
        x >= 0
            && y >= 0
            && (x as usize) < board.cols()
            && (y as usize) < board.rows()
            && board.cell(x as usize, y as usize) != Cell::Off
    };
    let mut bricks = 0;
    for vy in 0..=board.rows() as isize {
        for vx in 0..=board.cols() as isize {
            // Round the vertex: NW, NE, SE, SW tiles; neighbours in this cycle share a side.
            let ring = [on(vx - 1, vy - 1), on(vx, vy - 1), on(vx, vy), on(vx - 1, vy)];
            let present = ring.iter().filter(|&&t| t).count();
            let joins = (0..4).filter(|&k| ring[k] && ring[(k + 1) % 4]).count();
            bricks += if present == 4 { 1 } else { present - joins };
        }
    }
    bricks
}

fn solved(cols: usize, rows: usize, colors: usize, holes: &[(usize, usize)], seed: u64) -> Board {
    let mut cells = vec![Cell::Free; cols * rows];
    for &(x, y) in holes {
        cells[y * cols + x] = Cell::Off;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let boundary = common::random_boundary(&cells, cols, rows, false, colors, 0.0, &mut rng);
    solve(&Board::new(cols, rows, colors, false, &cells, boundary).unwrap(), seed).unwrap()
}

#[test]
fn every_brick_is_one_area_of_one_colour() {
    let holes = [(3, 3), (4, 3), (3, 4), (4, 4), (8, 1), (1, 7)];
    for (colors, scale) in [(3, 8), (3, 16), (5, 12), (5, 40)] {
        let board = solved(12, 9, colors, &holes, colors as u64 * 31 + scale as u64);
        let mut png = Vec::new();
        write_png(&board, scale, &mut png).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (12 * scale, 9 * scale));
        assert_eq!(brick_areas(&img), expected_bricks(&board), "colors {colors} scale {scale}");
    }
}

#[test]
fn the_svg_has_a_rectangle_per_whole_brick() {
    let board = solved(7, 5, 3, &[], 4);
    let mut svg = Vec::new();
    write_svg(&board, &mut svg).unwrap();
    let svg = String::from_utf8(svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // The background; a rectangle per inner vertex (6 x 4); on the edge, a part per tile: one at
    // each of the 4 corners, two at each of the 2 (6 + 4) other edge vertices.
    assert_eq!(svg.matches("<rect").count(), 1 + 6 * 4 + 4 + 2 * 2 * (6 + 4));
    assert_eq!(svg.matches("<path").count(), 1);
}

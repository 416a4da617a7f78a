//! Renderings of a tiled wall as PNG and SVG: the mortar lines of every tile, and the bricks
//! between them coloured so that each brick reads as one area.
//!
//! A leg of colour c crosses its side of the tile at (c + 1) / (#C + 1) of the way along. Every
//! side is crossed, so the mortar lines cut a tile into four corner regions, and the regions round
//! a grid vertex join into one brick (a rectangle where all four tiles are on the board): a brick
//! is identified by its vertex and coloured after it.

use std::io::{self, Write};

use super::board::{Board, Cell, Tile};

const BACKGROUND: [u8; 3] = [255, 255, 255];
const MORTAR: [u8; 3] = [70, 64, 60];
const BRICKS: [[u8; 3]; 6] =
    [[178, 74, 52], [196, 98, 64], [160, 62, 48], [205, 120, 82], [142, 70, 56], [186, 86, 58]];

/// Smallest scale at which every region of a tile is at least a pixel wide.
pub fn min_scale(colors: usize) -> u32 {
    2 * (colors as u32 + 1)
}

/// Brick colour of the vertex at the top-left corner of cell (x, y).
fn brick_color(board: &Board, x: usize, y: usize) -> [u8; 3] {
    let (x, y) = if board.periodic() { (x % board.cols(), y % board.rows()) } else { (x, y) };
    let h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    BRICKS[((h ^ (h >> 29)) % BRICKS.len() as u64) as usize]
}

/// Geometry of a tile in units of `unit`: where its lines cross, and whether it runs east-west.
struct Lines {
    across_ew: bool,
    /// East-west tile: height of the through line, x of the north and south stubs.
    /// North-south tile: x of the through line, height of the west and east stubs.
    through: u32,
    first: u32,
    second: u32,
}

impl Lines {
    fn new(Tile([e, n, w, s]): Tile, colors: usize, unit: u32) -> Lines {
        let at = |c: u8| ((c as f64 + 1.0) * unit as f64 / (colors as f64 + 1.0)).round() as u32;
        if e == w {
            Lines { across_ew: true, through: at(e), first: at(n), second: at(s) }
        } else {
            Lines { across_ew: false, through: at(n), first: at(w), second: at(e) }
        }
    }

    /// Corner region (0 NW, 1 NE, 2 SW, 3 SE) of the point (u, v) of the tile.
    fn region(&self, u: u32, v: u32) -> usize {
        if self.across_ew {
            let south = v >= self.through;
            let east = u >= if south { self.second } else { self.first };
            2 * south as usize + east as usize
        } else {
            let east = u >= self.through;
            let south = v >= if east { self.second } else { self.first };
            2 * south as usize + east as usize
        }
    }

    /// Corner region `region` (0 NW, 1 NE, 2 SW, 3 SE) as `[u0, v0, u1, v1]` in a tile of side `unit`.
    fn rect(&self, region: usize, unit: u32) -> [u32; 4] {
        let (t, a, b, u) = (self.through, self.first, self.second, unit);
        match (self.across_ew, region) {
            (true, 0) => [0, 0, a, t],
            (true, 1) => [a, 0, u, t],
            (true, 2) => [0, t, b, u],
            (true, _) => [b, t, u, u],
            (false, 0) => [0, 0, t, a],
            (false, 1) => [t, 0, u, b],
            (false, 2) => [0, a, t, u],
            (false, _) => [t, b, u, u],
        }
    }

    /// Whether (u, v) lies on a mortar line of width `width`.
    fn on_mortar(&self, u: u32, v: u32, width: u32) -> bool {
        let near = |p: u32, line: u32| p + width / 2 >= line && p < line + width.div_ceil(2);
        if self.across_ew {
            near(v, self.through)
                || (v < self.through && near(u, self.first))
                || (v >= self.through && near(u, self.second))
        } else {
            near(u, self.through)
                || (u < self.through && near(v, self.first))
                || (u >= self.through && near(v, self.second))
        }
    }
}

/// The pixels of tile row `y` at `scale` pixels per tile, RGB, `scale` rows of `cols * scale`.
fn render_row(board: &Board, y: usize, scale: u32) -> Vec<u8> {
    let width = board.cols() * scale as usize;
    let mortar = (scale / 12).max(1);
    let mut pixels = vec![0u8; width * scale as usize * 3];
    for x in 0..board.cols() {
        let Cell::Placed(tile) = board.cell(x, y) else {
            for v in 0..scale as usize {
                let start = (v * width + x * scale as usize) * 3;
                for px in pixels[start..start + 3 * scale as usize].chunks_exact_mut(3) {
                    px.copy_from_slice(&BACKGROUND);
                }
            }
            continue;
        };
        let lines = Lines::new(tile, board.colors(), scale);
        let corners = [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)].map(|(cx, cy)| brick_color(board, cx, cy));
        for v in 0..scale {
            for u in 0..scale {
                let color = if lines.on_mortar(u, v, mortar) { MORTAR } else { corners[lines.region(u, v)] };
                let at = ((v as usize * width) + x * scale as usize + u as usize) * 3;
                pixels[at..at + 3].copy_from_slice(&color);
            }
        }
    }
    pixels
}

/// Writes the wall as an RGB PNG, `scale` pixels per tile, one tile row at a time.
pub fn write_png<W: Write>(board: &Board, scale: u32, w: W) -> io::Result<()> {
    let (width, height) = (board.cols() as u32 * scale, board.rows() as u32 * scale);
    let mut encoder = png::Encoder::new(w, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    let mut stream = writer.stream_writer().map_err(io::Error::other)?;
    for y in 0..board.rows() {
        stream.write_all(&render_row(board, y, scale))?;
    }
    stream.finish().map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)
}

/// Writes the wall as SVG, one unit per tile: a rectangle per brick (per corner region where a
/// brick is cut by the edge of the board or a hole), then the mortar lines as one path. On a torus
/// the bricks across the wrap show as halves on both edges, in the same colour.
pub fn write_svg<W: Write>(board: &Board, mut w: W) -> io::Result<()> {
    const UNIT: u32 = 1 << 10;
    let (cols, rows) = (board.cols(), board.rows());
    let lines = |x: usize, y: usize| match board.cell(x, y) {
        Cell::Placed(t) => Some(Lines::new(t, board.colors(), UNIT)),
        _ => None,
    };
    let f = |p: u32| p as f64 / UNIT as f64;
    let [r, g, b] = BACKGROUND;
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {cols} {rows}" width="{}" height="{}" shape-rendering="crispEdges">"#,
        cols * 16,
        rows * 16
    )?;
    writeln!(w, r#"<rect width="{cols}" height="{rows}" fill="rgb({r},{g},{b})"/>"#)?;
    for vy in 0..=rows {
        for vx in 0..=cols {
            // The regions touching vertex (vx, vy): SE of the tile to its north-west, SW of the one
            // to its north-east, NE of the one to its south-west, NW of the one to its south-east.
            let mut parts = Vec::with_capacity(4);
            for (dx, dy, region) in [(1, 1, 3), (0, 1, 2), (1, 0, 1), (0, 0, 0)] {
                let (Some(x), Some(y)) = (vx.checked_sub(dx), vy.checked_sub(dy)) else { continue };
                if x >= cols || y >= rows {
                    continue;
                }
                if let Some(l) = lines(x, y) {
                    let [u0, v0, u1, v1] = l.rect(region, UNIT);
                    parts.push([x as f64 + f(u0), y as f64 + f(v0), x as f64 + f(u1), y as f64 + f(v1)]);
                }
            }
            if parts.len() == 4 {
                let hull = parts.iter().fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |a, p| {
                    [a[0].min(p[0]), a[1].min(p[1]), a[2].max(p[2]), a[3].max(p[3])]
                });
                parts = vec![hull];
            }
            let [r, g, b] = brick_color(board, vx, vy);
            for [x0, y0, x1, y1] in parts {
                writeln!(
                    w,
                    r#"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="rgb({r},{g},{b})"/>"#,
                    x1 - x0,
                    y1 - y0
                )?;
            }
        }
    }
    let [r, g, b] = MORTAR;
    write!(w, r#"<path fill="none" stroke="rgb({r},{g},{b})" stroke-width="0.06" d=""#)?;
    for y in 0..rows {
        for x in 0..cols {
            let Some(l) = lines(x, y) else { continue };
            let (x, y) = (x as f64, y as f64);
            let (t, a, b) = (f(l.through), f(l.first), f(l.second));
            if l.across_ew {
                write!(w, "M{x} {}h1M{} {y}V{}M{} {}V{}", y + t, x + a, y + t, x + b, y + t, y + 1.0)?;
            } else {
                write!(w, "M{} {y}v1M{x} {}H{}M{} {}H{}", x + t, y + a, x + t, x + t, y + b, x + 1.0)?;
            }
        }
    }
    writeln!(w, "\"/>\n</svg>")
}

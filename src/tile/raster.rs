//! Point-sampled rasterisation of an outline: a pixel is black when its centre is inside.

use super::Outline;

/// A square coverage mask, row-major, `true` = black.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Raster {
    pub size: usize,
    pub black: Vec<bool>,
}

impl Raster {
    pub fn black_fraction(&self) -> f64 {
        self.black.iter().filter(|&&b| b).count() as f64 / self.black.len() as f64
    }

    /// The mask turned by `r` clockwise quarter turns: `new[y][x] = old[size-1-x][y]` per turn,
    /// the pixel form of the plan's `d'[i][j] = d[k-1-j][i]`.
    pub fn rotated(&self, r: u8) -> Raster {
        Raster { size: self.size, black: super::rotate_square(&self.black, self.size, r) }
    }
}

/// Rasterises `outline` (unit square) onto `size x size` pixels by even-odd scanline filling.
pub fn rasterize(outline: &Outline, size: usize) -> Raster {
    let mut black = vec![false; size * size];
    for (y, xs) in crossings(outline, size).iter().enumerate() {
        for (from, to) in spans(xs, size) {
            black[y * size + from..y * size + to].iter_mut().for_each(|p| *p = true);
        }
    }
    Raster { size, black }
}

/// Per pixel row of a `size x size` raster, the x where the outline's rings cross the row's
/// centre line, sorted. Each segment is intersected only with the rows whose centre line its y
/// range may cross (one row of margin either side, each then tested exactly), not with every row.
pub(super) fn crossings(outline: &Outline, size: usize) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = vec![Vec::new(); size];
    let scale = size as f64;
    for ring in outline.rings() {
        for (i, &a) in ring.iter().enumerate() {
            let b = ring[if i + 1 == ring.len() { 0 } else { i + 1 }];
            let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
            let first = ((lo * scale - 0.5).floor() - 1.0).clamp(0.0, scale) as usize;
            let last = ((hi * scale - 0.5).ceil() + 1.0).clamp(0.0, scale) as usize;
            for (y, xs) in rows.iter_mut().enumerate().take(last).skip(first) {
                let sy = (y as f64 + 0.5) / scale;
                if (a.y <= sy) != (b.y <= sy) {
                    xs.push(a.x + (sy - a.y) / (b.y - a.y) * (b.x - a.x));
                }
            }
        }
    }
    for xs in &mut rows {
        xs.sort_by(f64::total_cmp);
    }
    rows
}

/// The black pixels `[from, to)` of a row from its sorted crossings: those whose centre
/// (x + 0.5) / size lies between a pair. The spans are disjoint and in order.
pub(super) fn spans(xs: &[f64], size: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
    let scale = size as f64;
    xs.chunks_exact(2).map(move |span| {
        let from = (span[0] * scale - 0.5).ceil().max(0.0) as usize;
        let to = ((span[1] * scale - 0.5).ceil().max(0.0) as usize).min(size);
        (from.min(to), to)
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::tile::{Shape, TileGeometry};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The scanline fill as first written: every segment against every row.
    fn rasterize_every_row(outline: &Outline, size: usize) -> Raster {
        let mut black = vec![false; size * size];
        let mut xs = Vec::new();
        for y in 0..size {
            let sy = (y as f64 + 0.5) / size as f64;
            xs.clear();
            for ring in outline.rings() {
                for i in 0..ring.len() {
                    let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                    if (a.y <= sy) != (b.y <= sy) {
                        xs.push(a.x + (sy - a.y) / (b.y - a.y) * (b.x - a.x));
                    }
                }
            }
            xs.sort_by(f64::total_cmp);
            for span in xs.chunks_exact(2) {
                let from = (span[0] * size as f64 - 0.5).ceil().max(0.0) as usize;
                let to = ((span[1] * size as f64 - 0.5).ceil().max(0.0) as usize).min(size);
                black[y * size + from.min(to)..y * size + to].iter_mut().for_each(|p| *p = true);
            }
        }
        Raster { size, black }
    }

    /// A random cross, or ring (its hole within the largest a 0.02 feature allows), of random
    /// edge widths and exponent.
    pub(in crate::tile) fn random_outline(rng: &mut ChaCha8Rng, ring: bool) -> Outline {
        let widths = [0; 4].map(|_| rng.random_range(0.1..0.6));
        let exponent = rng.random_range(1.3..9.3);
        let shape = if ring {
            let r_max = TileGeometry::max_hole_radius(widths, exponent, 0.02);
            Shape::ring(exponent, 0.01 + (r_max - 0.01).max(0.0) * rng.random_range(0.0..1.0))
        } else {
            Shape::cross(exponent)
        };
        TileGeometry::new(widths, shape).outline()
    }

    /// Taking each segment only to the rows near its y range fills exactly the pixels the fill
    /// over every row does: random crosses and rings at many sizes, vertices on sample lines
    /// included (sizes that divide the outline's coordinates).
    #[test]
    fn the_row_ranges_fill_what_every_row_fills() {
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        for case in 0..200 {
            let outline = random_outline(&mut rng, case % 2 == 1);
            for size in [1, 2, 7, 8, 20, 60, 64, 100] {
                assert_eq!(rasterize(&outline, size), rasterize_every_row(&outline, size), "case {case}, size {size}");
            }
        }
    }

    #[test]
    fn rotation_moves_the_top_left_pixel_to_the_top_right() {
        let mut black = vec![false; 9];
        black[0] = true;
        let r = Raster { size: 3, black };
        assert!(r.rotated(1).black[2]);
        assert!(r.rotated(2).black[8]);
        assert!(r.rotated(3).black[6]);
        assert_eq!(r.rotated(4), r);
    }

    #[test]
    fn raster_fraction_converges_to_the_area() {
        let g = TileGeometry::new([0.1, 0.5, 0.3, 0.2], Shape::ring(3.0, 0.1));
        let d = g.density();
        let f = rasterize(&g.outline(), 1024).black_fraction();
        assert!((f - d).abs() < 0.005 * d, "{f} vs {d}");
    }
}

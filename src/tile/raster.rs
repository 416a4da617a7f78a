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
            // Pixels whose centre (x + 0.5) / size lies in [span[0], span[1]).
            let from = (span[0] * size as f64 - 0.5).ceil().max(0.0) as usize;
            let to = ((span[1] * size as f64 - 0.5).ceil().max(0.0) as usize).min(size);
            black[y * size + from.min(to)..y * size + to].iter_mut().for_each(|p| *p = true);
        }
    }
    Raster { size, black }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tile::{Shape, TileGeometry};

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

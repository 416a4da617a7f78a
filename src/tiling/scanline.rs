//! The paper's greedy single-scale tiling: raster order, each cell choosing its free edges.

use super::EdgeGrid;
use crate::density::DensityMap;
use crate::tileset::TileSet;

/// Visits cells in raster order; each picks its east and south colours (and its north / west ones
/// on the first row / column) minimising its own error given the already fixed north and west
/// colours. Ties go to the lowest colours.
pub fn scanline(set: &TileSet, map: &DensityMap) -> EdgeGrid {
    let n = set.colors();
    let mut g = EdgeGrid::new(map.cols, map.rows);
    let (cols, rows) = (map.cols, map.rows);
    for r in 0..rows {
        for c in 0..cols {
            let target = map.at(c, r) as f64;
            let north: Vec<u8> = if r == 0 { (0..n as u8).collect() } else { vec![g.h[r * cols + c]] };
            let west: Vec<u8> = if c == 0 { (0..n as u8).collect() } else { vec![g.v[r * (cols + 1) + c]] };
            let mut best = (f64::INFINITY, [0u8; 4]);
            for &no in &north {
                for e in 0..n as u8 {
                    for s in 0..n as u8 {
                        for &w in &west {
                            let t = [no, e, s, w];
                            let i = t.iter().fold(0, |acc, &x| acc * n + x as usize);
                            let err = (target - set.tuple_density(i)).abs();
                            if err < best.0 {
                                best = (err, t);
                            }
                        }
                    }
                }
            }
            let [no, e, s, w] = best.1;
            g.h[r * cols + c] = no;
            g.v[r * (cols + 1) + c + 1] = e;
            g.h[(r + 1) * cols + c] = s;
            g.v[r * (cols + 1) + c] = w;
        }
    }
    g
}

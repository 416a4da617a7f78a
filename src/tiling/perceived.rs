//! The perceived objective (issue 8): minimise the mean of |G_sigma * (T - D)| instead of the mean
//! cell error, as halftoning does, so that a cell may miss its target when its neighbours make up
//! for it (the trade error diffusion makes).
//!
//! The objective couples every cell with its neighbours within 3 sigma, so the exact strip moves
//! of [`super::optimize`] no longer apply. Starting from the cell objective's optimum, a direct
//! search in the manner of direct binary search halftoning visits every free unit edge in raster
//! order and tries each colour together with every interior variant of the one or two cells the
//! edge touches, then every cell's variant alone; a move is taken when it lowers the perceived
//! error, evaluated exactly on the cells whose filtered error it changes. Sweeps repeat until one
//! gains less than 0.1%, so the perceived error never rises above the cell optimum's.

use serde::{Deserialize, Serialize};

use super::EdgeGrid;
use crate::density::DensityMap;
use crate::edgefield::{Constraints, FREE};
use crate::plan::{blur, gaussian_taps, tap_norms};
use crate::tileset::TileSet;

/// What the tiler minimises at the elementary level.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The mean |target - density| over cells (the paper's).
    Cell,
    /// The mean |G_sigma * (target - density)|: the error seen from a distance.
    Perceived,
}

const MAX_SWEEPS: usize = 10;
const MIN_GAIN: f64 = 1e-3;

/// The search's state: densities, filtered errors and the filter.
struct Field<'a> {
    map: &'a DensityMap,
    sigma: f64,
    taps: Vec<f64>,
    norm_x: Vec<f64>,
    norm_y: Vec<f64>,
    density: Vec<f64>,
    /// G_sigma * (target - density).
    filtered: Vec<f64>,
}

impl Field<'_> {
    fn radius(&self) -> usize {
        self.taps.len() / 2
    }

    /// The weight of cell q's error in the filtered error of cell p.
    #[inline]
    fn weight(&self, (px, py): (usize, usize), (qx, qy): (usize, usize)) -> f64 {
        let r = self.radius();
        if px > qx + r || py > qy + r {
            return 0.0;
        }
        let (dx, dy) = (qx + r - px, qy + r - py);
        if dx >= self.taps.len() || dy >= self.taps.len() {
            return 0.0;
        }
        self.taps[dx] * self.taps[dy] / (self.norm_x[px] * self.norm_y[py])
    }

    /// The cells whose filtered error a change of the cells `qs` touches.
    fn window(&self, qs: &[(usize, usize)]) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let r = self.radius();
        let x0 = qs.iter().map(|q| q.0.saturating_sub(r)).min().unwrap_or(0);
        let x1 = qs.iter().map(|q| (q.0 + r + 1).min(self.map.cols)).max().unwrap_or(0);
        let y0 = qs.iter().map(|q| q.1.saturating_sub(r)).min().unwrap_or(0);
        let y1 = qs.iter().map(|q| (q.1 + r + 1).min(self.map.rows)).max().unwrap_or(0);
        (x0..x1, y0..y1)
    }

    /// The change of the summed |filtered error| when the cells `qs` change density by `deltas`.
    fn gain(&self, qs: &[(usize, usize)], deltas: &[f64]) -> f64 {
        let (xs, ys) = self.window(qs);
        let mut change = 0.0;
        for py in ys {
            for px in xs.clone() {
                let b = self.filtered[py * self.map.cols + px];
                let shift: f64 = qs.iter().zip(deltas).map(|(&q, &d)| self.weight((px, py), q) * d).sum();
                change += (b - shift).abs() - b.abs();
            }
        }
        change
    }

    /// Applies a change (the error falls by each delta of density).
    fn apply(&mut self, qs: &[(usize, usize)], deltas: &[f64]) {
        let (xs, ys) = self.window(qs);
        for py in ys {
            for px in xs.clone() {
                let shift: f64 = qs.iter().zip(deltas).map(|(&q, &d)| self.weight((px, py), q) * d).sum();
                self.filtered[py * self.map.cols + px] -= shift;
            }
        }
        for (&(x, y), &d) in qs.iter().zip(deltas) {
            self.density[y * self.map.cols + x] += d;
        }
    }

    /// Recomputes the filtered error from the densities (sums of many small updates drift).
    fn refilter(&mut self) -> f64 {
        let diff: Vec<f64> = self.map.density.iter().zip(&self.density).map(|(&t, d)| t as f64 - d).collect();
        self.filtered = blur(&diff, self.map.cols, self.map.rows, self.sigma);
        self.filtered.iter().map(|e| e.abs()).sum()
    }
}

/// Lowers the perceived error at `sigma` of a level-1 tiling by direct search over its free unit
/// edges and the variants of its active cells (see the module docs). `covered` holds the density
/// of the cells that larger tiles cover (inactive under `constraints`); `edges` and `variants`
/// (per cell, row-major) are updated in place.
pub fn refine_perceived(
    set: &TileSet,
    map: &DensityMap,
    sigma: f64,
    constraints: Option<&Constraints>,
    covered: &[f64],
    edges: &mut EdgeGrid,
    variants: &mut [u8],
) {
    let (cols, rows) = (map.cols, map.rows);
    let active = |x: usize, y: usize| constraints.is_none_or(|k| k.active[y * cols + x]);
    let taps = gaussian_taps(sigma);
    let (norm_x, norm_y) = (tap_norms(&taps, cols), tap_norms(&taps, rows));
    let density = (0..cols * rows)
        .map(|c| {
            let (x, y) = (c % cols, c / cols);
            if active(x, y) {
                set.tuple_densities(set.classes.index(edges.tuple(x, y)))[variants[c] as usize]
            } else {
                covered[c]
            }
        })
        .collect();
    let mut field = Field { map, sigma, taps, norm_x, norm_y, density, filtered: Vec::new() };
    let mut error = field.refilter();
    let (n, v) = (set.colors() as u8, set.variants() as u8);
    let free = |horizontal: bool, i: usize| {
        constraints.is_none_or(|k| if horizontal { k.fixed.h[i] } else { k.fixed.v[i] } == FREE)
    };
    for _ in 0..MAX_SWEEPS {
        // Unit edges: horizontal ones (between rows y - 1 and y), then vertical ones.
        for horizontal in [true, false] {
            let (ex, ey) = if horizontal { (cols, rows + 1) } else { (cols + 1, rows) };
            for y in 0..ey {
                for x in 0..ex {
                    let slot = if horizontal { y * cols + x } else { y * (cols + 1) + x };
                    let sides: Vec<(usize, usize)> = if horizontal {
                        [(y > 0).then(|| (x, y - 1)), (y < rows).then_some((x, y))]
                    } else {
                        [(x > 0).then(|| (x - 1, y)), (x < cols).then_some((x, y))]
                    }
                    .into_iter()
                    .flatten()
                    .filter(|&(cx, cy)| active(cx, cy))
                    .collect();
                    if sides.is_empty() || !free(horizontal, slot) {
                        continue;
                    }
                    let old = if horizontal { edges.h[slot] } else { edges.v[slot] };
                    let mut best: Option<(f64, u8, [u8; 2], [f64; 2])> = None;
                    for colour in 0..n {
                        if horizontal {
                            edges.h[slot] = colour
                        } else {
                            edges.v[slot] = colour
                        }
                        let tuples: Vec<usize> =
                            sides.iter().map(|&(cx, cy)| set.classes.index(edges.tuple(cx, cy))).collect();
                        for combo in 0..(v as usize).pow(sides.len() as u32) {
                            let vs = [(combo % v as usize) as u8, (combo / v as usize) as u8];
                            let mut deltas = [0.0; 2];
                            for (s, &(cx, cy)) in sides.iter().enumerate() {
                                let d = set.tuple_densities(tuples[s])[vs[s] as usize];
                                deltas[s] = d - field.density[cy * cols + cx];
                            }
                            let unchanged = colour == old
                                && sides.iter().enumerate().all(|(s, &(cx, cy))| vs[s] == variants[cy * cols + cx]);
                            if unchanged {
                                continue;
                            }
                            let g = field.gain(&sides, &deltas[..sides.len()]);
                            if g < -1e-12 && best.is_none_or(|b| g < b.0) {
                                best = Some((g, colour, vs, deltas));
                            }
                        }
                    }
                    match best {
                        Some((_, colour, vs, deltas)) => {
                            if horizontal {
                                edges.h[slot] = colour
                            } else {
                                edges.v[slot] = colour
                            }
                            for (s, &(cx, cy)) in sides.iter().enumerate() {
                                variants[cy * cols + cx] = vs[s];
                            }
                            field.apply(&sides, &deltas[..sides.len()]);
                        }
                        None => {
                            if horizontal {
                                edges.h[slot] = old
                            } else {
                                edges.v[slot] = old
                            }
                        }
                    }
                }
            }
        }
        // Variants alone (cells whose four edges are all fixed get no edge move).
        for y in 0..rows {
            for x in (0..cols).filter(|&x| active(x, y)) {
                let c = y * cols + x;
                let ds = set.tuple_densities(set.classes.index(edges.tuple(x, y)));
                let best = (0..v)
                    .filter(|&var| var != variants[c])
                    .map(|var| (field.gain(&[(x, y)], &[ds[var as usize] - field.density[c]]), var))
                    .filter(|&(g, _)| g < -1e-12)
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((_, var)) = best {
                    let delta = ds[var as usize] - field.density[c];
                    variants[c] = var;
                    field.apply(&[(x, y)], &[delta]);
                }
            }
        }
        let next = field.refilter();
        let gain = error - next;
        error = next;
        if gain <= MIN_GAIN * next {
            break;
        }
    }
}

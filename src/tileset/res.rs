//! The representative elementary set (section 4.2): one tile per boundary class, its interior
//! chosen so that the 24 (in general, one per class) densities cover the range evenly, matched to
//! the classes with the Hungarian algorithm.

use rayon::prelude::*;

use super::{BoundaryClasses, ElementaryTile, TileSetParams};
use crate::matching::assign;
use crate::tile::{Shape, TileGeometry};

/// Bite exponents searched: from bands that swell (towards 1) to nearly square bites.
pub const EXPONENT_MIN: f64 = 1.25;
pub const EXPONENT_MAX: f64 = 16.0;
/// Exponents tried for the `ring` rule, whose hole radius is then solved by bisection.
const RING_EXPONENTS: [f64; 6] = [1.25, 1.6, 2.0, 3.0, 5.0, 9.0];
const BISECTION_STEPS: usize = 36;
/// Weight of the tie-breaker that prefers giving a class a target near its natural density (the
/// default shape's), so that neighbouring cells of similar tone can share edge colours.
const NATURAL_WEIGHT: f64 = 0.1;

/// Bisection on a parameter in [lo, hi] of a decreasing density function, towards `target`.
fn solve_decreasing(lo: f64, hi: f64, target: f64, density: impl Fn(f64) -> f64) -> (f64, f64) {
    let (d_lo, d_hi) = (density(lo), density(hi));
    if target >= d_lo {
        return (lo, d_lo);
    }
    if target <= d_hi {
        return (hi, d_hi);
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..BISECTION_STEPS {
        let m = 0.5 * (a + b);
        if density(m) > target { a = m } else { b = m }
    }
    let m = 0.5 * (a + b);
    (m, density(m))
}

/// The geometry of a class (edge widths) whose density is closest to `target`: a cross when one
/// reaches it, else the best ring (section 4.1's connection rules, inner parameters by bisection).
pub fn closest_shape(widths: [f64; 4], target: f64, min_feature: f64) -> (Shape, f64) {
    closest_shape_within(widths, target, min_feature, 0.0)
}

/// [`closest_shape`] with holes that keep `hole_margin` (tile sides) from the tile's edges, so
/// that the joint slots of a fabrication profile stay clear of them.
pub fn closest_shape_within(widths: [f64; 4], target: f64, min_feature: f64, hole_margin: f64) -> (Shape, f64) {
    let cross = |ln_p: f64| TileGeometry::new(widths, Shape::cross(ln_p.exp())).density();
    let (ln_p, d) = solve_decreasing(EXPONENT_MIN.ln(), EXPONENT_MAX.ln(), target, cross);
    let mut best = (Shape::cross(ln_p.exp()), d);
    if (d - target).abs() < 1e-7 || target > d {
        return best;
    }
    for &p in &RING_EXPONENTS {
        let r_min = min_feature / 2.0;
        let r_max = TileGeometry::max_hole_radius(widths, p, min_feature).min(0.5 - hole_margin);
        if r_max < r_min {
            continue;
        }
        let ring = |r: f64| TileGeometry::new(widths, Shape::ring(p, r)).density();
        let (r, d) = solve_decreasing(r_min, r_max, target, ring);
        if (d - target).abs() < (best.1 - target).abs() - 1e-12 {
            best = (Shape::ring(p, r), d);
        }
    }
    best
}

/// Builds the RES: targets evenly spaced over the density range, one per class.
pub fn build_res(params: &TileSetParams, classes: &BoundaryClasses, edge_widths: &[f64]) -> Vec<ElementaryTile> {
    let n = classes.len();
    let (lo, hi) = params.density_range;
    let targets: Vec<f64> =
        (0..n).map(|i| if n == 1 { 0.5 * (lo + hi) } else { lo + (hi - lo) * i as f64 / (n - 1) as f64 }).collect();
    let widths_of = |class: usize| classes.rep(class).map(|c| edge_widths[c as usize]);
    // Per (class, target): the closest geometry and its density error (the paper's weight).
    let candidates: Vec<Vec<(Shape, f64)>> = (0..n)
        .into_par_iter()
        .map(|class| {
            targets
                .iter()
                .map(|&t| closest_shape_within(widths_of(class), t, params.min_feature, params.hole_margin()))
                .collect()
        })
        .collect();
    let costs: Vec<Vec<f64>> = (0..n)
        .map(|class| {
            let natural = TileGeometry::new(widths_of(class), Shape::cross(params.default_exponent)).density();
            targets
                .iter()
                .zip(&candidates[class])
                .map(|(&t, &(_, d))| (d - t).abs() + NATURAL_WEIGHT * (t - natural).abs())
                .collect()
        })
        .collect();
    let assignment = assign(&costs);
    (0..n)
        .map(|class| {
            let target = targets[assignment[class]];
            let (shape, density) = candidates[class][assignment[class]];
            ElementaryTile {
                id: format!("res-{class:02}"),
                class,
                variant: 0,
                edges: classes.rep(class),
                geometry: TileGeometry::new(widths_of(class), shape),
                density,
                target,
            }
        })
        .collect()
}

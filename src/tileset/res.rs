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
/// Evaluations of the shape's density a solve may make after its two ends; it ends once the
/// density is within [`DENSITY_TOL`] of the target, or the bracket within [`PARAM_TOL`] of its
/// width (what 36 bisection steps gave).
const MAX_STEPS: usize = 40;
const DENSITY_TOL: f64 = 1e-13;
const PARAM_TOL: f64 = 1.5e-11;
/// Weight of the tie-breaker that prefers giving a class a target near its natural density (the
/// default shape's), so that neighbouring cells of similar tone can share edge colours.
const NATURAL_WEIGHT: f64 = 0.1;

/// The parameter in [lo, hi] of a decreasing density function closest to `target`, and its
/// density: an end when the target lies beyond it, else by the Illinois variant of regula falsi
/// (the densities are smooth in the parameters, so it needs about 8 evaluations where bisection
/// needed 36; each is a flattened outline's area, the cost of building a tile set).
fn solve_decreasing(lo: f64, hi: f64, target: f64, density: impl Fn(f64) -> f64) -> (f64, f64) {
    let (d_lo, d_hi) = (density(lo), density(hi));
    if target >= d_lo {
        return (lo, d_lo);
    }
    if target <= d_hi {
        return (hi, d_hi);
    }
    // The ends' gaps to the target: positive at a, negative at b; `fa`/`fb` are the (weighted)
    // gaps regula falsi interpolates.
    let (mut a, mut b) = ((lo, d_lo), (hi, d_hi));
    let (mut fa, mut fb) = (d_lo - target, d_hi - target);
    let mut kept: Option<bool> = None;
    for _ in 0..MAX_STEPS {
        if b.0 - a.0 <= PARAM_TOL * (hi - lo) {
            break;
        }
        let t = fa / (fa - fb);
        let x = a.0 + (b.0 - a.0) * if t > 0.0 && t < 1.0 { t } else { 0.5 };
        let d = density(x);
        let g = d - target;
        if g.abs() <= DENSITY_TOL {
            return (x, d);
        }
        // Illinois: the end kept twice in a row has its gap halved, so the next point moves it.
        let above = g > 0.0;
        if above {
            a = (x, d);
            fa = g;
            if kept == Some(true) {
                fb /= 2.0;
            }
        } else {
            b = (x, d);
            fb = g;
            if kept == Some(false) {
                fa /= 2.0;
            }
        }
        kept = Some(above);
    }
    if a.1 - target <= target - b.1 { a } else { b }
}

/// The geometry of a class (edge widths) whose density is closest to `target`: a cross when one
/// reaches it, else the best ring (of those that reach it alike, the one with the smallest hole;
/// section 4.1's connection rules, inner parameters solved for the target).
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
        // The hole leaves the outer boundary as it is: only its area is new for each radius.
        let outer = TileGeometry::new(widths, Shape::cross(p)).density();
        let ring = |r: f64| outer - TileGeometry::new(widths, Shape::ring(p, r)).hole_area();
        let (r, d) = solve_decreasing(r_min, r_max, target, ring);
        // Rings that reach the target alike (within 1e-12) differ in their hole: the smallest
        // leaves the most material around it, the sturdiest piece to cut.
        let (gap, best_gap) = ((d - target).abs(), (best.1 - target).abs());
        if gap < best_gap - 1e-12 || (gap <= best_gap + 1e-12 && r < best.0.hole_radius) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tile::Rule;

    /// The solve lands within the tolerance of every reachable target, in few evaluations, on
    /// the real cross and ring densities of every edge-width combination, and returns the end
    /// beyond an unreachable one.
    #[test]
    fn the_solve_reaches_each_target_in_few_evaluations() {
        let widths = [0.12, 0.2, 0.31];
        let mut most = 0;
        for code in 0..81 {
            let w = [code / 27, (code / 9) % 3, (code / 3) % 3, code % 3].map(|i| widths[i]);
            let count = std::cell::Cell::new(0);
            let cross = |ln_p: f64| {
                count.set(count.get() + 1);
                TileGeometry::new(w, Shape::cross(ln_p.exp())).density()
            };
            let (lo, hi) = (EXPONENT_MIN.ln(), EXPONENT_MAX.ln());
            let (d_lo, d_hi) = (cross(lo), cross(hi));
            for i in 1..20 {
                let target = d_hi + (d_lo - d_hi) * i as f64 / 20.0;
                count.set(0);
                let (x, d) = solve_decreasing(lo, hi, target, cross);
                assert!((d - target).abs() < 1e-10, "widths {w:?}, target {target}: {d} at {x}");
                assert_eq!(d, cross(x));
                most = most.max(count.get() - 1);
            }
            assert_eq!(solve_decreasing(lo, hi, d_lo + 0.1, cross), (lo, d_lo));
            assert_eq!(solve_decreasing(lo, hi, d_hi - 0.1, cross), (hi, d_hi));
            let r_max = TileGeometry::max_hole_radius(w, 3.0, 0.05);
            let ring = |r: f64| TileGeometry::new(w, Shape::ring(3.0, r)).density();
            let outer = TileGeometry::new(w, Shape::cross(3.0)).density();
            for r in [0.025, 0.06, r_max] {
                let hole = TileGeometry::new(w, Shape::ring(3.0, r)).hole_area();
                assert_eq!(outer - hole, ring(r), "a ring's density is its cross's less its hole's area");
            }
            let (r_lo, r_hi) = (ring(0.025), ring(r_max));
            let target = (r_lo + r_hi) / 2.0;
            let (_, d) = solve_decreasing(0.025, r_max, target, ring);
            assert!((d - target).abs() < 1e-10, "ring, widths {w:?}: {d} for {target}");
        }
        // Two ends and at most 16 more evaluations (bisection took 36 more).
        assert!(most <= 16, "{most} evaluations");
    }

    /// Below the crosses' reach, the shape is the ring with the smallest hole of those that reach
    /// the target: every other exponent's ring, its radius found by plain bisection, has a larger
    /// hole or misses the target.
    #[test]
    fn of_the_rings_that_reach_a_target_the_smallest_hole_is_kept() {
        let (min_feature, widths) = (0.05, [0.12, 0.2, 0.31]);
        let mut rings = 0;
        for code in 0..81 {
            let w = [code / 27, (code / 9) % 3, (code / 3) % 3, code % 3].map(|i| widths[i]);
            let thinnest = TileGeometry::new(w, Shape::cross(EXPONENT_MAX)).density();
            for target in [thinnest - 0.02, thinnest - 0.06] {
                let (shape, d) = closest_shape(w, target, min_feature);
                if shape.rule != Rule::Ring || (d - target).abs() > 1e-10 {
                    continue;
                }
                rings += 1;
                for p in RING_EXPONENTS {
                    let r_max = TileGeometry::max_hole_radius(w, p, min_feature);
                    let density = |r: f64| TileGeometry::new(w, Shape::ring(p, r)).density();
                    let (mut a, mut b) = (min_feature / 2.0, r_max);
                    if !(a < b && density(a) >= target && density(b) <= target) {
                        continue;
                    }
                    for _ in 0..60 {
                        let m = (a + b) / 2.0;
                        if density(m) > target { a = m } else { b = m }
                    }
                    assert!(
                        a >= shape.hole_radius - 1e-9,
                        "widths {w:?}, target {target}: exponent {p} reaches it with hole {a}, smaller than {shape:?}'s"
                    );
                }
            }
        }
        assert!(rings >= 20, "{rings} ring targets");
    }
}

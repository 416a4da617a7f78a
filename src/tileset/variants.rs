//! Interior variants of the elementary tiles: V tiles per boundary class with the same edges and
//! different interiors (issue 8; the paper has V = 1).
//!
//! Tiles of one class are interchangeable for matching, so a cell whose edges select a class
//! takes the variant nearest its target. With three colours a cell effectively chooses among the
//! 9 colourings of its two free edges; variants multiply the densities each choice reaches. Which
//! densities? Variant 0 stays the class's RES tile, so every set holds the paper's. The other
//! V - 1 minimise the *tiling* error, not the per-tile error: they are chosen by alternating
//! minimisation (Lloyd's algorithm) of the single-scale tiling error over a fixed training map
//! (every level of a grey ramp, and seeded multi-scale noise with flat regions at both ends of
//! the range, as images mapped onto it have):
//! 1. tile the training map with the current variants (the global optimiser, warm-started);
//! 2. for each class, the cells it covers have targets t_1..t_m; the V - 1 densities that, with
//!    the RES tile's, minimise sum_i min_v |t_i - d_v| within the range the class's geometry
//!    reaches are an optimal 1-D medians clustering, solved exactly by dynamic programming over
//!    the sorted targets;
//! 3. realise each density with the closest fabricable interior ([`closest_shape`](super::closest_shape)).
//!
//! Step 2 is optimal for the tiling of step 1 and step 1 never increases the error from its warm
//! start, so up to the realisation error the objective only falls; the best round is kept. The
//! free variants start evenly spread over each class's reachable range.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::DensityCost;
use super::res::closest_shape_within;
use super::{BoundaryClasses, ElementaryTile, TileSet, TileSetParams};
use crate::Invalid;
use crate::density::DensityMap;
use crate::edgefield::{OptimizeOptions, optimize_edges, scanline_edges};
use crate::tile::TileGeometry;

/// How the variants are trained, part of the tile set's parameters ([`TileSetParams::training`])
/// so that a set is rebuilt as it was whatever the tiler's own defaults become.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Training {
    /// Sweeps of each training tiling's edge optimiser at most, and the fraction of the error a
    /// sweep must gain to go on (as [`OptimizeOptions`]).
    pub max_sweeps: usize,
    pub min_gain: f64,
    /// Lloyd rounds at most; they stop earlier once a round gains less than `round_gain`.
    pub rounds: usize,
    pub round_gain: f64,
    /// The training map's seed.
    pub seed: u64,
}

impl Default for Training {
    fn default() -> Self {
        Training { max_sweeps: 30, min_gain: 1e-3, rounds: 12, round_gain: 1e-3, seed: 0x7761_6e67 }
    }
}

/// The most sweeps and rounds a training may ask for (bounded time).
pub const MAX_TRAINING_STEPS: usize = 1000;

impl Training {
    /// Checks the ranges: steps 1 to [`MAX_TRAINING_STEPS`], gains in [0, 1).
    pub fn check(&self) -> Result<(), Invalid> {
        let steps = 1..=MAX_TRAINING_STEPS;
        if !steps.contains(&self.max_sweeps) || !steps.contains(&self.rounds) {
            return Err(format!("training sweeps and rounds must be 1 to {MAX_TRAINING_STEPS}").into());
        }
        if ![self.min_gain, self.round_gain].iter().all(|g| (0.0..1.0).contains(g)) {
            return Err("training gains must be in [0, 1)".into());
        }
        Ok(())
    }
}

/// How far the training noise is stretched past each end of the range before clamping.
const SATURATED: f64 = 0.25;

/// `params.variants` tiles per class, variant v of class c at `v * classes + c`: variant 0 is the
/// class's RES tile (so every set holds the paper's), the others are chosen by Lloyd's algorithm.
pub fn build_variants(
    params: &TileSetParams,
    classes: &BoundaryClasses,
    edge_widths: &[f64],
    res: Vec<ElementaryTile>,
) -> Vec<ElementaryTile> {
    let (n, v) = (classes.len(), params.variants);
    let widths_of = |class: usize| classes.rep(class).map(|c| edge_widths[c as usize]);
    let range: Vec<(f64, f64)> = (0..n)
        .map(|c| {
            let m = params.hole_margin();
            let lo = closest_shape_within(widths_of(c), 0.0, params.min_feature, m).1;
            let hi = closest_shape_within(widths_of(c), 1.0, params.min_feature, m).1;
            (lo, hi)
        })
        .collect();
    // The free variants' targets per class, ascending; they start evenly spread over the range.
    let mut targets: Vec<Vec<f64>> = range
        .iter()
        .map(|&(lo, hi)| (1..v).map(|i| lo + (hi - lo) * (i as f64 - 0.5) / (v - 1) as f64).collect())
        .collect();
    let realise = |targets: &[Vec<f64>]| -> Vec<ElementaryTile> {
        let free: Vec<ElementaryTile> = (1..v)
            .flat_map(|var| (0..n).map(move |class| (var, class)))
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|(var, class)| {
                let target = targets[class][var - 1];
                let (shape, density) =
                    closest_shape_within(widths_of(class), target, params.min_feature, params.hole_margin());
                ElementaryTile {
                    id: format!("res-{class:02}-{var}"),
                    class,
                    variant: var,
                    edges: classes.rep(class),
                    geometry: TileGeometry::new(widths_of(class), shape),
                    density,
                    target,
                }
            })
            .collect();
        res.iter().cloned().chain(free).collect()
    };
    let training = &params.training;
    let optimiser = OptimizeOptions { max_sweeps: training.max_sweeps, min_gain: training.min_gain };
    let map = training_map(params.density_range, training.seed);
    let set_of =
        |tiles: Vec<ElementaryTile>| TileSet::assemble(params.clone(), edge_widths.to_vec(), classes.clone(), tiles);
    let mut set = set_of(realise(&targets));
    let colors = params.colors;
    let mut edges = scanline_edges(&DensityCost::new(&set, &map), colors, map.cols, map.rows, None);
    let mut best: Option<(f64, Vec<ElementaryTile>)> = None;
    for _ in 0..training.rounds {
        edges = optimize_edges(&DensityCost::new(&set, &map), colors, None, edges, &optimiser);
        let mut covered: Vec<Vec<f64>> = vec![Vec::new(); n];
        let mut total = 0.0;
        for r in 0..map.rows {
            for c in 0..map.cols {
                let tuple = edges.tuple(c, r);
                let t = map.density[r * map.cols + c] as f64;
                let ds = set.tuple_densities(classes.index(tuple));
                total += ds.iter().map(|d| (d - t).abs()).fold(f64::MAX, f64::min);
                covered[classes.classify(tuple).0].push(t);
            }
        }
        let previous = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        if total < previous {
            best = Some((total, set.elementary.clone()));
        }
        if total > previous * (1.0 - training.round_gain) {
            break;
        }
        for class in 0..n {
            if !covered[class].is_empty() {
                targets[class] = medians(&mut covered[class], v - 1, range[class], res[class].density);
            }
        }
        set = set_of(realise(&targets));
    }
    best.map_or(set.elementary, |b| b.1)
}

/// The `v` densities in `[lo, hi]` that, with the fixed density `fixed`, minimise
/// sum_i min_d |t_i - d| (1-D medians with one centre given, exact): each centre serves a run of
/// the sorted targets, a free one at the run's median clamped to the range (the L1 cost is
/// convex), so a DP over run ends, with a flag for whether the fixed centre's run is placed,
/// finds them. Ascending.
fn medians(t: &mut [f64], v: usize, (lo, hi): (f64, f64), fixed: f64) -> Vec<f64> {
    t.sort_by(f64::total_cmp);
    let m = t.len();
    let prefix: Vec<f64> = std::iter::once(0.0)
        .chain(t.iter().scan(0.0, |sum, &x| {
            *sum += x;
            Some(*sum)
        }))
        .collect();
    // sum |t_i - d| over the run t[a..b].
    let cost_at = |a: usize, b: usize, d: f64| {
        let split = a + t[a..b].partition_point(|&x| x < d);
        d * (split - a) as f64 - (prefix[split] - prefix[a]) + (prefix[b] - prefix[split]) - d * (b - split) as f64
    };
    // The free centre of the run t[a..b] (b > a).
    let centre = |a: usize, b: usize| t[(a + b - 1) / 2].clamp(lo, hi);
    let clusters = v.min(m);
    // best[j][f][b]: least cost of t[..b] in j free runs and f fixed ones; from: (last run start,
    // whether it was the fixed one).
    let mut best = vec![[vec![f64::INFINITY; m + 1], vec![f64::INFINITY; m + 1]]; clusters + 1];
    let mut from = vec![[vec![(0usize, false); m + 1], vec![(0usize, false); m + 1]]; clusters + 1];
    best[0][0][0] = 0.0;
    for j in 0..=clusters {
        for f in 0..2 {
            for b in 1..=m {
                for a in 0..b {
                    let free = if j > 0 { best[j - 1][f][a] + cost_at(a, b, centre(a, b)) } else { f64::INFINITY };
                    let pinned = if f == 1 { best[j][0][a] + cost_at(a, b, fixed) } else { f64::INFINITY };
                    for (cost, is_fixed) in [(free, false), (pinned, true)] {
                        if cost < best[j][f][b] {
                            best[j][f][b] = cost;
                            from[j][f][b] = (a, is_fixed);
                        }
                    }
                }
            }
        }
    }
    // The best number of runs (fewer when there are fewer targets), with or without the fixed one.
    let (mut j, mut f) = (clusters, 1);
    for jj in 0..=clusters {
        for ff in 0..2 {
            if best[jj][ff][m] < best[j][f][m] {
                (j, f) = (jj, ff);
            }
        }
    }
    let mut centres = Vec::with_capacity(v);
    let mut b = m;
    while b > 0 {
        let (a, is_fixed) = from[j][f][b];
        if is_fixed {
            f = 0;
        } else {
            centres.push(centre(a, b));
            j -= 1;
        }
        b = a;
    }
    // Spare variants (fewer runs than variants) spread over the range.
    let spare = v - centres.len();
    centres.extend((0..spare).map(|i| lo + (hi - lo) * (i as f64 + 0.5) / spare as f64));
    centres.sort_by(f64::total_cmp);
    centres
}

/// The training map: every level of a grey ramp (96 x 24 cells) above multi-scale value noise
/// (96 x 64 cells, three octaves, from `seed`) with saturated regions at both ends, over the tile
/// set's range.
fn training_map((lo, hi): (f64, f64), seed: u64) -> DensityMap {
    let cols = 96;
    let (ramp_rows, noise_rows) = (24, 64);
    let mut density = Vec::with_capacity(cols * (ramp_rows + noise_rows));
    for _ in 0..ramp_rows {
        density.extend((0..cols).map(|c| (lo + (hi - lo) * c as f64 / (cols - 1) as f64) as f32));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let octaves: Vec<(usize, Vec<f64>)> =
        [4usize, 12, 32].iter().map(|&g| (g, (0..(g + 1) * (g + 1)).map(|_| rng.random::<f64>()).collect())).collect();
    let noise: Vec<f64> = (0..noise_rows * cols)
        .map(|i| {
            let (x, y) = ((i % cols) as f64 / cols as f64, (i / cols) as f64 / noise_rows as f64);
            octaves
                .iter()
                .enumerate()
                .map(|(o, (g, values))| {
                    let (gx, gy) = (x * *g as f64, y * *g as f64);
                    let (x0, y0) = (gx.floor() as usize, gy.floor() as usize);
                    let (fx, fy) = (gx - x0 as f64, gy - y0 as f64);
                    let at = |xx: usize, yy: usize| values[yy * (g + 1) + xx];
                    let top = at(x0, y0) * (1.0 - fx) + at(x0 + 1, y0) * fx;
                    let bottom = at(x0, y0 + 1) * (1.0 - fx) + at(x0 + 1, y0 + 1) * fx;
                    (top * (1.0 - fy) + bottom * fy) * 0.5f64.powi(o as i32)
                })
                .sum()
        })
        .collect();
    // Stretched past the range and clamped: images mapped linearly onto the range have flat
    // regions at both ends (paper white, full black), which a tile set must hit exactly.
    let (min, max) = noise.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let stretch = |x: f64| (-SATURATED + (1.0 + 2.0 * SATURATED) * (x - min) / (max - min)).clamp(0.0, 1.0);
    density.extend(noise.iter().map(|&x| (lo + (hi - lo) * stretch(x)) as f32));
    DensityMap { cols, rows: ramp_rows + noise_rows, density }
}

#[cfg(test)]
mod tests {
    use super::{Training, medians};
    use crate::tileset::{TileSet, TileSetParams};

    /// The training recorded in the parameters is the one run: the same record rebuilds the same
    /// set, another seed gives other variants, and out-of-range settings are refused.
    #[test]
    fn variants_follow_the_recorded_training() {
        let params = |training| TileSetParams { variants: 2, training, ..TileSetParams::default() };
        let quick = Training { rounds: 2, ..Training::default() };
        let a = TileSet::build(params(quick.clone())).unwrap();
        assert_eq!(a.elementary, TileSet::build(params(quick.clone())).unwrap().elementary);
        let other = TileSet::build(params(Training { seed: 1, ..quick })).unwrap();
        assert_ne!(a.elementary, other.elementary);
        for bad in [Training { rounds: 0, ..Training::default() }, Training { min_gain: 1.0, ..Training::default() }] {
            assert!(TileSet::build(params(bad)).is_err());
        }
    }

    /// Brute force over every choice of V free centres among the targets and the range ends.
    #[test]
    fn medians_match_brute_force() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12345);
        let mut next = || rng.random::<f64>();
        for case in 0..200 {
            let m = 1 + case % 9;
            let v = 1 + case % 3;
            let range = (0.2, 0.8);
            let mut t: Vec<f64> = (0..m).map(|_| next()).collect();
            let cost = |c: &[f64], t: &[f64]| {
                t.iter().map(|x| c.iter().map(|d| (x - d).abs()).fold(f64::MAX, f64::min)).sum::<f64>()
            };
            let fixed = next();
            let mut got = medians(&mut t, v, range, fixed);
            assert_eq!(got.len(), v);
            assert!(got.iter().all(|&d| (0.2..=0.8).contains(&d)));
            got.push(fixed);
            let mut points: Vec<f64> = t.iter().map(|x| x.clamp(0.2, 0.8)).collect();
            points.extend([0.2, 0.8]);
            let mut best = f64::MAX;
            let k = points.len();
            for mask in 0..k.pow(v as u32) {
                let mut c: Vec<f64> = (0..v).map(|i| points[(mask / k.pow(i as u32)) % k]).collect();
                c.push(fixed);
                best = best.min(cost(&c, &t));
            }
            assert!((cost(&got, &t) - best).abs() < 1e-9, "case {case}: {} vs {best}", cost(&got, &t));
        }
    }
}

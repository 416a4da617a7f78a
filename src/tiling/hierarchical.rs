//! Hierarchical multi-scale tiling (section 5.1) with dynamic tile generation (section 5.2).
//!
//! From the largest size down, every aligned k x k superpixel still free takes the candidate
//! (k x k tile x rotation) with the least matching error (Eq. 1) that fits the edges of the tiles
//! already placed around it, if that error is at most psi; otherwise it is left to smaller tiles.
//! After a level's pass, the superpixels it left are clustered and new k x k tiles generated for
//! the clusters' mean patches (section 5.2), and the level is tiled again. Level 1 always
//! completes: the RES holds every boundary class, so the free unit edges can take any colours;
//! the `optimize` strategy chooses them with the global optimiser, `paper` with the scanline greedy.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::budget::within_budget;
use super::dynamic::{DynamicParams, generate_dynamic};
use super::perceived::{Objective, refine_perceived};
use super::{EdgeGrid, combined_type, elementary_placements, elementary_type, finish_plan, nearest_variants};
use crate::density::{DensityMap, Mapping};
use crate::edgefield::{Constraints, FREE, OptimizeOptions, optimize_edges, scanline_edges};
use crate::matching::error::{LEVELS, error_scale, gradients, quantise};
use crate::matching::{Candidates, QuantisedMap, Ranking, ScoreParams, Scorer};
use crate::plan::{DEFAULT_SIGMA, Placement, Plan};
use crate::tile::rotate_square;
use crate::tileset::DensityCost;
use crate::tileset::generate::Generator;
use crate::tileset::{ClassMatch, CombinedTile, TileSet, rotate};

/// The tiling pipeline (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// Large tiles best-error-first (or `--order`), free unit edges by the global optimiser.
    Optimize,
    /// The paper's pipeline: large tiles in raster order, elementary tiles by the scanline greedy.
    Paper,
}

/// The order in which a level visits its superpixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Order {
    /// Superpixels with the smallest best error first (ties in raster order).
    BestFirst,
    /// Rows top to bottom, left to right.
    Raster,
}

#[derive(Clone, Debug)]
pub struct MultiScaleOptions {
    /// Tile sides, largest first, ending with 1.
    pub sizes: Vec<usize>,
    /// The matching threshold psi: the largest Eq. 1 error a k x k tile may have (k > 1).
    pub psi: f64,
    pub strategy: Strategy,
    /// The visiting order for `optimize` (`paper` always visits in raster order).
    pub order: Order,
    /// Dynamic generation: clusters per level (0 = off).
    pub dynamic: usize,
    /// Budget on distinct tile types in the plan, all sizes together (see `tiling::budget`).
    pub max_types: Option<usize>,
    /// Cells that only elementary tiles may cover (a saliency mask), row-major.
    pub keep_fine: Option<Vec<bool>>,
    /// Lower psi on salient (high-gradient) superpixels: psi / (1 + 10 * mean gradient).
    pub adaptive_psi: bool,
    pub score: ScoreParams,
    pub generator: Generator,
    /// How dynamic tiles' proxies are matched to the boundary classes (the paper's: every pair
    /// generated). The rate-distortion tiler screens, in its warm start and its own rounds.
    pub class_match: ClassMatch,
    pub seed: u64,
    /// What the elementary level minimises.
    pub objective: Objective,
    /// The perceived error's Gaussian, in cells (reported in the stats under either objective).
    pub sigma: f64,
    /// Asked between the steps of the searches (see [`super::Stop`]).
    pub stop: super::Stop,
}

impl Default for MultiScaleOptions {
    fn default() -> Self {
        MultiScaleOptions {
            sizes: vec![4, 2, 1],
            psi: 0.08,
            strategy: Strategy::Optimize,
            order: Order::BestFirst,
            dynamic: 8,
            max_types: None,
            keep_fine: None,
            adaptive_psi: false,
            score: ScoreParams::default(),
            generator: Generator::Exact,
            class_match: ClassMatch::Generated,
            seed: 0,
            objective: Objective::Cell,
            sigma: DEFAULT_SIGMA,
            stop: super::Stop::default(),
        }
    }
}

/// What happened at one level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelReport {
    pub k: usize,
    /// Pieces placed before dynamic generation.
    pub placed: usize,
    /// Dynamic tile types generated at this level.
    pub dynamic_types: usize,
    /// Further pieces placed thanks to them.
    pub dynamic_placed: usize,
}

/// The state of a partial tiling.
struct Partial {
    cols: usize,
    rows: usize,
    /// Cell covered by a placed tile.
    covered: Vec<bool>,
    /// Unit edges fixed by placed tiles ([`FREE`] elsewhere).
    fixed: EdgeGrid,
    /// Density of each covered cell.
    density: Vec<f64>,
    placements: Vec<Placement>,
}

impl Partial {
    fn new(cols: usize, rows: usize) -> Self {
        let mut fixed = EdgeGrid::new(cols, rows);
        fixed.h.fill(FREE);
        fixed.v.fill(FREE);
        let cells = cols * rows;
        Partial { cols, rows, covered: vec![false; cells], fixed, density: vec![0.0; cells], placements: Vec::new() }
    }

    /// Unit edge `j` (0..k) along side `d` (north, east, south, west) of the k x k square at
    /// (x, y): whether it is horizontal, and its index.
    fn side_slot(&self, x: usize, y: usize, k: usize, d: usize, j: usize) -> (bool, usize) {
        let (cols, vc) = (self.cols, self.cols + 1);
        match d {
            0 => (true, y * cols + x + j),
            1 => (false, (y + j) * vc + x + k),
            2 => (true, (y + k) * cols + x + j),
            _ => (false, (y + j) * vc + x),
        }
    }

    fn edge(&mut self, (horizontal, i): (bool, usize)) -> &mut u8 {
        if horizontal { &mut self.fixed.h[i] } else { &mut self.fixed.v[i] }
    }

    /// Whether side colours `sides` fit the fixed edges around the square at (x, y).
    fn fits(&self, x: usize, y: usize, k: usize, sides: [u8; 4]) -> bool {
        (0..4).all(|d| {
            (0..k).all(|j| {
                let (horizontal, i) = self.side_slot(x, y, k, d, j);
                let e = if horizontal { self.fixed.h[i] } else { self.fixed.v[i] };
                e == FREE || e == sides[d]
            })
        })
    }

    /// Places a tile with these sides and (rotated) cell densities.
    fn place(&mut self, x: usize, y: usize, k: usize, sides: [u8; 4], density: &[f64], p: Placement) {
        for (d, &side) in sides.iter().enumerate() {
            for j in 0..k {
                *self.edge(self.side_slot(x, y, k, d, j)) = side;
            }
        }
        for i in 0..k {
            self.covered[(y + i) * self.cols + x..][..k].iter_mut().for_each(|c| *c = true);
            self.density[(y + i) * self.cols + x..][..k].copy_from_slice(&density[i * k..][..k]);
        }
        self.placements.push(p);
    }
}

/// One candidate: a tile of the level and a rotation.
struct Candidate {
    tile: usize,
    rotation: u8,
    sides: [u8; 4],
}

fn candidates(tiles: &[CombinedTile], k: usize) -> (Vec<Candidate>, Candidates) {
    let mut meta = Vec::new();
    let mut density = Vec::new();
    for (t, tile) in tiles.iter().enumerate() {
        for r in 0..4u8 {
            meta.push(Candidate { tile: t, rotation: r, sides: rotate(tile.sides, r) });
            let rotated = rotate_square(&tile.density, k, r);
            density.extend(rotated.iter().map(|&d| quantise(d as f32)));
        }
    }
    (meta, Candidates { k, density })
}

/// One level's pass over the superpixels in `visit`; returns those it could not tile.
#[allow(clippy::too_many_arguments)]
fn place_level(
    partial: &mut Partial,
    tiles: &[CombinedTile],
    meta: &[Candidate],
    ranking: &Ranking,
    used: &mut HashMap<String, CombinedTile>,
    k: usize,
    psi_of: &dyn Fn(usize, usize) -> u32,
    visit: &[(usize, usize)],
) -> Vec<(usize, usize)> {
    let mut left = Vec::new();
    for &(i, j) in visit {
        let (x, y) = (i * k, j * k);
        let psi = psi_of(i, j);
        let fit = ranking
            .of(i, j)
            .take_while(|&(err, _)| err <= psi)
            .find(|&(_, c)| partial.fits(x, y, k, meta[c as usize].sides));
        let Some((_, c)) = fit else {
            left.push((i, j));
            continue;
        };
        let m = &meta[c as usize];
        let tile = &tiles[m.tile];
        if !used.contains_key(&tile.id) {
            used.insert(tile.id.clone(), tile.clone());
        }
        let p = Placement { type_id: tile.id.clone(), col: x, row: y, rotation: m.rotation };
        partial.place(x, y, k, m.sides, &rotate_square(&tile.density, k, m.rotation), p);
    }
    left
}

/// Superpixels of side k whose cells are all free and not reserved for fine tiles, in the
/// visiting order.
fn free_superpixels(
    partial: &Partial,
    k: usize,
    keep_fine: Option<&[bool]>,
    order: Order,
    best: &dyn Fn(usize, usize) -> u32,
) -> Vec<(usize, usize)> {
    let cols = partial.cols;
    let free = |x: usize, y: usize| {
        (0..k).all(|i| {
            (0..k).all(|j| {
                let c = (y + i) * cols + x + j;
                !partial.covered[c] && !keep_fine.is_some_and(|m| m[c])
            })
        })
    };
    let mut out: Vec<(usize, usize)> = (0..partial.rows / k)
        .flat_map(|j| (0..cols / k).map(move |i| (i, j)))
        .filter(|&(i, j)| free(i * k, j * k))
        .collect();
    if order == Order::BestFirst {
        out.sort_by_key(|&(i, j)| (best(i, j), j, i));
    }
    out
}

/// Tiles `map` with the elementary and combined tiles of `set` (plus dynamic ones), ranking
/// candidates with `scorer`, within `opts.max_types` types when it is set (see `tiling::budget`).
pub fn tile_multiscale(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
) -> (Plan, Vec<LevelReport>) {
    let first = tile_levels(set, map, mapping, opts, scorer);
    match opts.max_types {
        Some(budget) => within_budget(
            first,
            budget,
            |restricted| {
                let opts = MultiScaleOptions { dynamic: 0, max_types: None, ..opts.clone() };
                tile_levels(restricted, map, mapping, &opts, scorer)
            },
            set,
        ),
        None => (first.plan, first.levels),
    }
}

/// One pass of the levels: the plan, what each level did, and the combined tiles it used.
pub(super) struct Levels {
    pub plan: Plan,
    pub levels: Vec<LevelReport>,
    pub used: Vec<CombinedTile>,
}

fn tile_levels(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
) -> Levels {
    let qmap = QuantisedMap::new(map);
    let mut partial = Partial::new(map.cols, map.rows);
    // The combined tiles placed so far, by id.
    let mut used: HashMap<String, CombinedTile> = HashMap::new();
    let mut reports = Vec::new();
    let order = if opts.strategy == Strategy::Paper { Order::Raster } else { opts.order };
    for &k in opts.sizes.iter().filter(|&&k| k > 1) {
        let tiles: Vec<CombinedTile> = set.combined_of(k).cloned().collect();
        if tiles.is_empty() {
            continue;
        }
        let scale = error_scale(k);
        let psi_of = |i: usize, j: usize| -> u32 {
            let psi = if opts.adaptive_psi {
                let mut p = Vec::new();
                qmap.patch(i * k, j * k, k, &mut p);
                let g: u32 = gradients(&p, k).iter().sum();
                let mean = g as f64 / (2 * (k - 1) * (k - 1)) as f64 / LEVELS as f64;
                opts.psi / (1.0 + 10.0 * mean)
            } else {
                opts.psi
            };
            (psi * scale).floor().min(u32::MAX as f64) as u32
        };
        let (meta, cands) = candidates(&tiles, k);
        let ranking = scorer.rank(&qmap, &cands, &opts.score);
        let best = |i: usize, j: usize| ranking.of(i, j).next().map_or(u32::MAX, |e| e.0);
        let visit = free_superpixels(&partial, k, opts.keep_fine.as_deref(), order, &best);
        let before = partial.placements.len();
        let left = place_level(&mut partial, &tiles, &meta, &ranking, &mut used, k, &psi_of, &visit);
        let placed = partial.placements.len() - before;
        let mut report = LevelReport { k, placed, dynamic_types: 0, dynamic_placed: 0 };
        let groups = opts.dynamic;
        if groups > 0 && !left.is_empty() {
            let params = DynamicParams {
                groups,
                generator: opts.generator,
                class_match: opts.class_match,
                seed: opts.seed,
                gradient_threshold: opts.score.gradient_threshold,
            };
            let new = generate_dynamic(set, map, k, &left, &params);
            report.dynamic_types = new.len();
            // The superpixels left failed every old candidate in their ranking, and placing more
            // tiles only adds constraints: only the new candidates need ranking, and only there.
            let (meta, cands) = candidates(&new, k);
            let ranking = scorer.rank_at(&qmap, &cands, &opts.score, &left);
            let before = partial.placements.len();
            place_level(&mut partial, &new, &meta, &ranking, &mut used, k, &psi_of, &left);
            report.dynamic_placed = partial.placements.len() - before;
        }
        reports.push(report);
    }
    // Level 1: every free cell, its free edges chosen by the strategy.
    let constraints =
        Constraints { active: partial.covered.iter().map(|c| !c).collect(), fixed: partial.fixed.clone() };
    let cost = DensityCost::new(set, map);
    let mut edges = scanline_edges(&cost, set.colors(), map.cols, map.rows, Some(&constraints));
    if opts.strategy == Strategy::Optimize {
        edges = optimize_edges(&cost, set.colors(), Some(&constraints), edges, &OptimizeOptions::default());
    }
    let mut variants = nearest_variants(set, map, &edges);
    if opts.objective == Objective::Perceived {
        refine_perceived(set, map, opts.sigma, Some(&constraints), &partial.density, &mut edges, &mut variants);
    }
    let elementary = elementary_placements(set, &edges, &variants, Some(&constraints.active));
    reports.push(LevelReport { k: 1, placed: elementary.len(), dynamic_types: 0, dynamic_placed: 0 });
    let mut types: Vec<_> = used.values().map(|t| combined_type(set, t)).collect();
    types.sort_by(|a, b| b.size.cmp(&a.size).then(a.id.cmp(&b.id)));
    types.extend(set.elementary.iter().map(elementary_type));
    let placements = partial.placements.into_iter().chain(elementary).collect();
    let mut used: Vec<CombinedTile> = used.into_values().collect();
    used.sort_by(|a, b| a.id.cmp(&b.id));
    Levels { plan: finish_plan(set, map, mapping, types, placements, opts.sigma), levels: reports, used }
}

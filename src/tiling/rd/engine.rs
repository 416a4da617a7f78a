//! The descent of the rate-distortion tiler: block steps in four phases (blocks two apart are
//! independent and run in parallel), alternating with the edge optimiser's strip moves on the
//! elementary cells, until a sweep stops paying; and the plan of a finished state.

use super::cells::{CellTable, Padded, PaddedCost};
use super::pieces::{Changes, PieceTable, TableChanges};
use super::state::{Piece, State, Tables, tuple_index};
use crate::density::{DensityMap, Mapping};
use crate::plan::{Placement, Plan};
use crate::tile::rotate_square;
use crate::tileset::{CombinedTile, TileSet};
use crate::tiling::perceived::{Objective, refine_perceived};
use crate::tiling::{
    Constraints, EdgeGrid, FREE, OptimizeOptions, Stop, StripMemo, combined_type, elementary_type, finish_plan,
    optimize_edges_with,
};

/// Sweeps of block and strip moves at most.
const MAX_SWEEPS: usize = 12;
/// Stop once a sweep lowers the objective by less than this fraction of it.
const MIN_GAIN: f64 = 1e-4;
/// A pass of strip moves that lowers the objective by less than this fraction of it is undone,
/// and the descent's later sweeps go without them (see [`Engine::descend`]).
const STRIP_GAIN: f64 = 1e-7;
/// A pass of strip moves kept that lowers the objective by less than this fraction of it is the
/// descent's last: each costs about a sweep of block steps, and ending there moved the objective
/// by under 0.1% on the shipped images at three prices.
const STRIP_PAYS: f64 = 1e-4;

/// Whether a descent starts with the edge optimiser's strip moves (see [`Engine::descend_from`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Strips {
    On,
    /// Block steps alone: after new or refitted tiles, whose pieces the strip moves cannot
    /// change, a descent's strip passes gained nothing on the shipped images but a few parts in
    /// 10^4 on one of them, at a fifth of a descent's time.
    Off,
}

/// Which types a tiling may use: `set.elementary[i]` and `set.combined[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Allowed {
    pub elementary: Vec<bool>,
    pub combined: Vec<bool>,
}

impl Allowed {
    pub fn all(set: &TileSet) -> Self {
        Allowed { elementary: vec![true; set.elementary.len()], combined: vec![true; set.combined.len()] }
    }

    pub fn count(&self) -> usize {
        self.elementary.iter().chain(&self.combined).filter(|&&a| a).count()
    }
}

/// A tile set, the types allowed and the tables built from them, on one padded grid.
pub struct Engine<'a> {
    pub set: TileSet,
    pub pad: &'a Padded,
    pub allowed: Allowed,
    pub cells: CellTable,
    pub two: Option<PieceTable>,
    pub four: Option<PieceTable>,
    /// Each combined tile's cell densities in each rotation, as laid (see [`Self::densities`]).
    laid: Vec<[Vec<f32>; 4]>,
}

impl<'a> Engine<'a> {
    /// The engine for `set` restricted to `allowed`, with combined tiles of the sizes in `sizes`.
    pub fn new(set: TileSet, pad: &'a Padded, allowed: Allowed, sizes: &[usize]) -> Self {
        let cells = CellTable::new(&set, &allowed.elementary);
        let table = |k: usize| lays(sizes, pad, k).then(|| PieceTable::new(&set, pad, k, &allowed.combined)).flatten();
        let (two, four) = (table(2), table(4));
        let laid = set.combined.iter().map(laid).collect();
        Engine { set, pad, allowed, cells, two, four, laid }
    }

    /// This engine with `tiles` added to its set, allowed: the tables of the tiles it has are
    /// kept, and only the new tiles' errors computed (the same tables as [`Self::new`] makes);
    /// and which entries of them fell.
    pub fn with_tiles(self, tiles: Vec<CombinedTile>, sizes: &[usize]) -> (Self, TableChanges) {
        let Engine { mut set, pad, mut allowed, cells, two, four, mut laid } = self;
        laid.extend(tiles.iter().map(self::laid));
        let from = set.combined.len();
        allowed.combined.extend(tiles.iter().map(|_| true));
        set.combined.extend(tiles);
        let table = |old: Option<PieceTable>, k: usize| {
            if !lays(sizes, pad, k) {
                return (old, None);
            }
            match PieceTable::extended(old, &set, pad, k, &allowed.combined, from) {
                Some((table, changes)) => (Some(table), Some(changes)),
                None => (None, None),
            }
        };
        let ((two, two_changes), (four, four_changes)) = (table(two, 2), table(four, 4));
        (Engine { set, pad, allowed, cells, two, four, laid }, TableChanges { two: two_changes, four: four_changes })
    }

    /// Which entries of this engine's piece tables differ from those of `old` (an engine on the
    /// same grid with the same cell table).
    pub fn changes_from(&self, old: &Engine) -> TableChanges {
        TableChanges {
            two: Changes::between(old.two.as_ref(), self.two.as_ref()),
            four: Changes::between(old.four.as_ref(), self.four.as_ref()),
        }
    }

    pub fn tables(&self) -> Tables<'_> {
        Tables {
            pad: self.pad,
            cells: &self.cells,
            two: self.two.as_ref(),
            four: self.four.as_ref(),
            colors: self.set.colors(),
        }
    }

    /// The cell densities of a piece as laid.
    pub fn densities(&self, p: &Piece) -> &[f32] {
        &self.laid[p.tile][p.rotation as usize]
    }

    /// Total cell error of `s` with this engine's tiles (see [`State::error`]).
    pub fn error(&self, s: &State) -> f64 {
        s.error(&self.tables(), &|p| self.densities(p))
    }

    /// Cell error + lambda x pieces.
    pub fn objective(&self, s: &State, lambda: f32) -> f64 {
        self.error(s) + lambda as f64 * s.pieces_count(self.pad) as f64
    }

    /// Minimises the objective from `s` by block steps and strip moves (see the module docs);
    /// ends after the sweep in progress once `stop` asks. A pass of strip moves that does not
    /// lower the objective is undone and the later sweeps go without them: after the block steps
    /// it mostly only trades ties (edges of equal cost), which would send the block steps round
    /// again for nothing.
    pub fn descend(&self, s: &mut State, lambda: f32, stop: &Stop) {
        self.descend_from(s, lambda, stop, self.all_unsettled(), Strips::On);
    }

    /// Every block unsettled: the start of a descent that knows nothing of the state.
    pub fn all_unsettled(&self) -> Vec<bool> {
        vec![true; (self.pad.cols / self.pad.block) * (self.pad.rows / self.pad.block)]
    }

    /// [`Self::descend`] with only the blocks `dirty` says (row-major) in its first sweep: the
    /// others must be settled, each holding what its step would give (see [`State::unsettled`]);
    /// with the strip moves or without them. Returns the blocks still unsettled at its end (the
    /// descent stops once a sweep stops paying, and blocks beside the last changes may not have
    /// been stepped again).
    pub fn descend_from(
        &self,
        s: &mut State,
        lambda: f32,
        stop: &Stop,
        mut dirty: Vec<bool>,
        strips: Strips,
    ) -> Vec<bool> {
        let pad = self.pad;
        let (across, down) = (pad.cols / pad.block, pad.rows / pad.block);
        let t = self.tables();
        let mut before = self.objective(s, lambda);
        let mut strips = strips == Strips::On;
        // The strip passes' moves that would change nothing, skipped (the same cost function
        // throughout).
        let mut memo = StripMemo::default();
        for _ in (0..MAX_SWEEPS).take_while(|_| !stop.requested()) {
            for phase in 0..4 {
                let (px, py) = (phase % 2, phase / 2);
                let blocks: Vec<usize> = (0..across * down)
                    .filter(|&b| dirty[b] && (b % across) % 2 == px && (b / across) % 2 == py)
                    .collect();
                blocks.iter().for_each(|&b| dirty[b] = false);
                for b in s.block_phase(&t, lambda, &blocks) {
                    mark_around(&mut dirty, across, down, b % across, b / across);
                }
            }
            let after = if strips {
                let old = s.edges.clone();
                let blocks_done = self.objective(s, lambda);
                s.edges = optimize_edges_with(
                    &PaddedCost { pad, table: &self.cells },
                    self.set.colors(),
                    Some(&self.constraints(s)),
                    std::mem::replace(&mut s.edges, EdgeGrid::new(0, 0)),
                    &OptimizeOptions { max_sweeps: 2, min_gain: 1e-3 },
                    &mut memo,
                );
                let stripped = self.objective(s, lambda);
                if stripped < blocks_done * (1.0 - STRIP_GAIN) {
                    self.mark_edge_changes(&old, &s.edges, &mut dirty);
                    strips = stripped < blocks_done * (1.0 - STRIP_PAYS);
                    stripped
                } else {
                    s.edges = old;
                    strips = false;
                    blocks_done
                }
            } else {
                self.objective(s, lambda)
            };
            let gain = before - after;
            before = after;
            if gain <= MIN_GAIN * after || !dirty.iter().any(|&d| d) {
                break;
            }
        }
        dirty
    }

    /// The strip moves' constraints: elementary real cells are active; every edge of a cell under
    /// a piece is fixed.
    fn constraints(&self, s: &State) -> Constraints {
        let pad = self.pad;
        let active = (0..pad.rows)
            .flat_map(|r| (0..pad.cols).map(move |c| (c, r)))
            .map(|(c, r)| pad.is_real(c, r) && !s.large[r * pad.cols + c])
            .collect();
        let fixed = fixed_around(&s.edges, |cell| s.large[cell]);
        Constraints { active, fixed }
    }

    /// Marks the blocks around every cell whose edges differ between `a` and `b`.
    fn mark_edge_changes(&self, a: &EdgeGrid, b: &EdgeGrid, dirty: &mut [bool]) {
        let pad = self.pad;
        let bs = pad.block;
        let (across, down) = (pad.cols / bs, pad.rows / bs);
        for (i, _) in a.h.iter().zip(&b.h).enumerate().filter(|(_, (x, y))| x != y) {
            let (r, c) = (i / pad.cols, i % pad.cols);
            mark_around(dirty, across, down, c / bs, r.min(pad.rows - 1) / bs);
            mark_around(dirty, across, down, c / bs, r.saturating_sub(1) / bs);
        }
        for (i, _) in a.v.iter().zip(&b.v).enumerate().filter(|(_, (x, y))| x != y) {
            let (r, c) = (i / (pad.cols + 1), i % (pad.cols + 1));
            mark_around(dirty, across, down, c.min(pad.cols - 1) / bs, r / bs);
            mark_around(dirty, across, down, c.saturating_sub(1) / bs, r / bs);
        }
    }

    /// The plan of `s`: its pieces, the real elementary cells at their nearest allowed variant
    /// (refined for the perceived error under that objective).
    pub fn plan(&self, s: &State, map: &DensityMap, mapping: Mapping, objective: Objective, sigma: f64) -> Plan {
        let pad = self.pad;
        let (cols, rows) = (pad.real_cols, pad.real_rows);
        let n = self.set.colors();
        let mut edges = EdgeGrid::new(cols, rows);
        for r in 0..=rows {
            edges.h[r * cols..][..cols].copy_from_slice(&s.edges.h[r * pad.cols..][..cols]);
        }
        for r in 0..rows {
            edges.v[r * (cols + 1)..][..cols + 1].copy_from_slice(&s.edges.v[r * (pad.cols + 1)..][..cols + 1]);
        }
        let active: Vec<bool> =
            (0..rows).flat_map(|r| (0..cols).map(move |c| (c, r))).map(|(c, r)| !s.large[r * pad.cols + c]).collect();
        let mut variants: Vec<u8> = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (c, r)))
            .map(|(c, r)| self.cells.variant(map.at(c, r), tuple_index(n, edges.tuple(c, r))))
            .collect();
        let mut placements = Vec::new();
        let mut covered = vec![0.0; cols * rows];
        for p in s.pieces.iter().flatten() {
            let tile = &self.set.combined[p.tile];
            placements.push(Placement { type_id: tile.id.clone(), col: p.x, row: p.y, rotation: p.rotation });
            let d = rotate_square(&tile.density, p.k, p.rotation);
            for i in 0..p.k {
                covered[(p.y + i) * cols + p.x..][..p.k].copy_from_slice(&d[i * p.k..][..p.k]);
            }
        }
        if objective == Objective::Perceived && self.allowed.elementary.iter().all(|&a| a) {
            let fixed = fixed_around(&edges, |cell| !active[cell]);
            let k = Constraints { active: active.clone(), fixed };
            refine_perceived(&self.set, map, sigma, Some(&k), &covered, &mut edges, &mut variants);
        }
        placements.extend(crate::tiling::elementary_placements(&self.set, &edges, &variants, Some(&active)));
        let mut used: Vec<usize> = s.pieces.iter().flatten().map(|p| p.tile).collect();
        used.sort_unstable();
        used.dedup();
        let mut types: Vec<_> = used.iter().map(|&i| combined_type(&self.set, &self.set.combined[i])).collect();
        types.sort_by(|a, b| b.size.cmp(&a.size).then(a.id.cmp(&b.id)));
        types.extend(self.set.elementary.iter().map(elementary_type));
        finish_plan(&self.set, map, mapping, types, placements, sigma)
    }

    /// What each aligned k x k superpixel pays beyond one perfect piece: its cells' error plus
    /// lambda x (pieces - 1), a piece counted by the share of its cells inside (row-major over the
    /// padded grid's superpixels).
    pub fn pay(&self, s: &State, k: usize, lambda: f32) -> Vec<f32> {
        let pad = self.pad;
        let n = self.set.colors();
        let mut error = vec![0f32; pad.cols * pad.rows];
        let mut share = vec![1f32; pad.cols * pad.rows];
        for r in 0..pad.rows {
            for c in (0..pad.cols).filter(|&c| pad.is_real(c, r) && !s.large[r * pad.cols + c]) {
                error[r * pad.cols + c] =
                    self.cells.cost(pad.target[r * pad.cols + c], tuple_index(n, s.edges.tuple(c, r)));
            }
        }
        for p in s.pieces.iter().flatten() {
            let d = self.densities(p);
            for i in 0..p.k {
                for j in 0..p.k {
                    let cell = (p.y + i) * pad.cols + p.x + j;
                    error[cell] = (pad.target[cell] - d[i * p.k + j]).abs();
                    share[cell] = 1.0 / (p.k * p.k) as f32;
                }
            }
        }
        let across = pad.cols / k;
        (0..across * (pad.rows / k))
            .map(|sp| {
                let (x0, y0) = ((sp % across) * k, (sp / across) * k);
                let (mut e, mut pieces) = (0.0, 0.0);
                for y in y0..y0 + k {
                    for x in x0..x0 + k {
                        e += error[y * pad.cols + x];
                        pieces += share[y * pad.cols + x];
                    }
                }
                e + lambda * (pieces - 1.0)
            })
            .collect()
    }
}

/// A combined tile's cell densities in each rotation (as `f32`, the tables' precision).
fn laid(t: &CombinedTile) -> [Vec<f32>; 4] {
    std::array::from_fn(|r| rotate_square(&t.density, t.k, r as u8).iter().map(|&d| d as f32).collect())
}

/// The edges of `edges` around every cell that `covered` selects (row-major index), [`FREE`]
/// elsewhere: the strip moves' fixed edges beside combined pieces.
fn fixed_around(edges: &EdgeGrid, covered: impl Fn(usize) -> bool) -> EdgeGrid {
    let (cols, rows) = (edges.cols, edges.rows);
    let mut fixed = EdgeGrid::new(cols, rows);
    fixed.h.fill(FREE);
    fixed.v.fill(FREE);
    for r in 0..rows {
        for c in (0..cols).filter(|&c| covered(r * cols + c)) {
            let (h, v) = (r * cols + c, r * (cols + 1) + c);
            fixed.h[h] = edges.h[h];
            fixed.h[h + cols] = edges.h[h + cols];
            fixed.v[v] = edges.v[v];
            fixed.v[v + 1] = edges.v[v + 1];
        }
    }
    fixed
}

/// Marks block (bx, by) and its eight neighbours.
fn mark_around(dirty: &mut [bool], across: usize, down: usize, bx: usize, by: usize) {
    for y in by.saturating_sub(1)..(by + 2).min(down) {
        for x in bx.saturating_sub(1)..(bx + 2).min(across) {
            dirty[y * across + x] = true;
        }
    }
}

impl Engine<'_> {
    /// The state of a plan tiled with this engine's tiles (the psi pipeline's warm start): its
    /// pieces, and every unit edge from the sides of the tile laid on it.
    pub fn state_of(&self, plan: &Plan) -> State {
        let pad = self.pad;
        let index: std::collections::HashMap<&str, usize> =
            self.set.combined.iter().enumerate().map(|(i, t)| (t.id.as_str(), i)).collect();
        let types = plan.type_index();
        let mut edges = EdgeGrid::new(pad.cols, pad.rows);
        let across = pad.cols / pad.block;
        let mut s = State::elementary(EdgeGrid::new(pad.cols, pad.rows), across * (pad.rows / pad.block));
        for p in &plan.placements {
            let t = &plan.tile_types[types[p.type_id.as_str()]];
            let e = t.edges.rotated(p.rotation);
            let (x, y, k) = (p.col, p.row, t.size);
            for j in 0..k {
                edges.h[y * pad.cols + x + j] = e.north[j];
                edges.h[(y + k) * pad.cols + x + j] = e.south[j];
                edges.v[(y + j) * (pad.cols + 1) + x] = e.west[j];
                edges.v[(y + j) * (pad.cols + 1) + x + k] = e.east[j];
            }
            // A piece whose tile is not in the set (none should be) leaves its cells elementary:
            // any edge colouring is a valid elementary tiling.
            if let (true, Some(&tile)) = (k > 1, index.get(p.type_id.as_str())) {
                let piece = Piece { x, y, k, tile, rotation: p.rotation };
                s.pieces[(y / pad.block) * across + x / pad.block].push(piece);
                for r in y..y + k {
                    s.large[r * pad.cols + x..][..k].fill(true);
                }
            }
        }
        s.edges = edges;
        s
    }
}

/// Whether an engine lays pieces of side `k` (a piece table of that size): a size asked for that
/// fits the grid's blocks.
fn lays(sizes: &[usize], pad: &Padded, k: usize) -> bool {
    sizes.contains(&k) && pad.block >= k
}

/// The dynamic tiles of a plan as combined tiles of `set` (each cell's variant recognised by its
/// shape), for warm-starting from the psi pipeline's plans.
pub fn dynamic_tiles(set: &TileSet, plan: &Plan) -> Vec<CombinedTile> {
    use crate::tileset::Origin;
    plan.tile_types
        .iter()
        .filter(|t| t.origin == "dynamic")
        .filter_map(|t| {
            let parts = t.parts.as_ref()?;
            let variants = parts
                .iter()
                .map(|p| {
                    let class = set.classes.classify(p.edges).0;
                    (0..set.variants()).find(|&v| set.variant(class, v).geometry.shape == p.shape).unwrap_or(0) as u8
                })
                .collect();
            let tile = CombinedTile {
                id: t.id.clone(),
                k: t.size,
                sides: [t.edges.north[0], t.edges.east[0], t.edges.south[0], t.edges.west[0]],
                cells: parts.iter().map(|p| p.edges).collect(),
                variants,
                density: parts.iter().map(|p| p.density).collect(),
                origin: Origin::Dynamic,
                patch: t.density.clone(),
                error: 0.0,
            };
            tile.check(set).is_ok().then_some(tile)
        })
        .collect()
}

impl Engine<'_> {
    /// The all-largest tiling in one colour: every unit edge `c`, every block that may take a
    /// piece the best tile with all sides `c`, every other quadrant likewise, the rest cells.
    /// `None` when the tiles allowed have no such piece of the largest size.
    pub fn uniform(&self, c: u8) -> Option<State> {
        let pad = self.pad;
        let n = self.set.colors();
        let tuple = tuple_index(n, [c; 4]);
        let mut edges = EdgeGrid::new(pad.cols, pad.rows);
        edges.h.fill(c);
        edges.v.fill(c);
        let across = pad.cols / pad.block;
        let mut s = State::elementary(edges, across * (pad.rows / pad.block));
        let place = |s: &mut State, table: &super::pieces::PieceTable, x: usize, y: usize| -> bool {
            let k = table.k;
            if !table.best(x / k, y / k)[tuple].is_finite() {
                return false;
            }
            let cand = table.candidate(pad, x / k, y / k, tuple);
            let piece = Piece { x, y, k, tile: cand.tile, rotation: cand.rotation };
            s.pieces[(y / pad.block) * across + x / pad.block].push(piece);
            for r in y..y + k {
                s.large[r * pad.cols + x..][..k].fill(true);
            }
            true
        };
        let largest = if pad.block == 4 { self.four.as_ref() } else { self.two.as_ref() };
        largest?;
        for by in 0..pad.rows / pad.block {
            for bx in 0..across {
                let (x0, y0) = (bx * pad.block, by * pad.block);
                if pad.block == 4 && self.four.as_ref().is_some_and(|f| place(&mut s, f, x0, y0)) {
                    continue;
                }
                if let Some(two) = self.two.as_ref() {
                    for (dx, dy) in [(0, 0), (2, 0), (0, 2), (2, 2)]
                        .into_iter()
                        .filter(|&(dx, dy)| dx < pad.block && dy < pad.block)
                    {
                        place(&mut s, two, x0 + dx, y0 + dy);
                    }
                }
            }
        }
        Some(s)
    }

    /// The [`Self::uniform`] tiling of the colour with the fewest pieces, then the least error:
    /// under a type budget that kept the tiles of one colour's all-largest tiling (see
    /// [`super::select`]), that one, so the fallback of a piece budget always reaches P_min.
    pub fn best_uniform(&self) -> Option<State> {
        (0..self.set.colors() as u8)
            .filter_map(|c| self.uniform(c))
            .map(|s| (s.pieces_count(self.pad), self.error(&s), s))
            .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
            .map(|(_, _, s)| s)
    }
}

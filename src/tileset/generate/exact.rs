//! Exact k x k generation for alpha E_avg + beta E_max, then Eq. 1 refinement.
//!
//! With every cell's error bounded by a threshold m, the least total error is a shortest path
//! over the cells in raster order whose state is the frontier: the k edges between the done and
//! the open cells plus the west edge of the next cell (n^(k+1) states, n^2 choices per cell). The
//! least alpha sum / k^2 + beta max is the best over the thresholds m from the smallest feasible
//! one upwards, stopping as soon as beta m alone, with the unbounded least sum, cannot win. The
//! smallest feasible threshold is itself one path search over the same states, a bottleneck
//! path: the least, over the colourings, of their largest cell error.
//! Tiles with at most 12 internal edges (k <= 3) are solved by enumeration, exact for all of Eq. 1.

use std::collections::HashMap;
use std::sync::{Arc, LazyLock, Mutex};

use super::{Problem, boundary};

/// The bits of a search key below the path cost: the predecessor's place in its group (`w n + h`,
/// under n^2 <= 64), so that the least key is the least cost from the lowest predecessor.
const TIE_BITS: u32 = 8;

/// A path's cost with its predecessor's place in the low [`TIE_BITS`] (see [`search`]): `u32`
/// where every path's cost fits (the generator's cell errors, at most 4095 a cell), else `u64`.
/// From [`Key::LIMIT`] on a path is unreachable: the cells past a threshold cost that, and the
/// costs are clamped to it after each cell, so that two of them add without overflow.
trait Key: Copy + Ord + std::ops::Add<Output = Self> {
    /// The least cost of an unreachable path.
    const LIMIT: u64;
    const MAX: Self;
    /// The key of a cost (at most [`Key::LIMIT`]) and place.
    fn key(cost: u64, place: usize) -> Self;
    fn cost(self) -> u64;
    fn place(self) -> usize;
    /// The key without its place, the cost clamped to [`Key::LIMIT`].
    fn path(self) -> Self;
}

impl Key for u32 {
    const LIMIT: u64 = 1 << 21;
    const MAX: Self = u32::MAX;
    fn key(cost: u64, place: usize) -> Self {
        ((cost as u32) << TIE_BITS) | place as u32
    }
    fn cost(self) -> u64 {
        (self >> TIE_BITS) as u64
    }
    fn place(self) -> usize {
        (self & TIE_MASK as u32) as usize
    }
    #[inline]
    fn path(self) -> Self {
        (self & !(TIE_MASK as u32)).min((Self::LIMIT as u32) << TIE_BITS)
    }
}

impl Key for u64 {
    const LIMIT: u64 = 1 << 48;
    const MAX: Self = u64::MAX;
    fn key(cost: u64, place: usize) -> Self {
        (cost << TIE_BITS) | place as u64
    }
    fn cost(self) -> u64 {
        self >> TIE_BITS
    }
    fn place(self) -> usize {
        (self & TIE_MASK) as usize
    }
    #[inline]
    fn path(self) -> Self {
        (self & !TIE_MASK).min(Self::LIMIT << TIE_BITS)
    }
}

/// The place bits of a key.
const TIE_MASK: u64 = (1 << TIE_BITS) - 1;

/// The frontier states' digit weights (`n^d`, d in 0..=k: digit d < k is the edge below column
/// d of the cells done, digit k the west edge of the next cell) and the path's start (every
/// column's edge the north side) and end (every one the south side) for a tile with `sides`.
fn frontier(k: usize, n: usize, sides: [u8; 4]) -> (Vec<usize>, usize, usize) {
    let pow: Vec<usize> = (0..=k).map(|d| n.pow(d as u32)).collect();
    let [north, _, south, west] = sides.map(|c| c as usize);
    let state = |column: usize| (0..k).map(|d| column * pow[d]).sum::<usize>() + west * pow[k];
    let (start, end) = (state(north), state(south));
    (pow, start, end)
}

/// One cell's moves in the path search (see [`search`]): its choices (east, south), where each
/// member of each group comes from in the layer before (`from[place * groups + g]`, see
/// [`Frontier`]), and the places any path reaches: a cell of the first row has the tile's north
/// side above it, one of the first column its west side beside it, so the other places hold
/// only unreachable states, which no minimum takes.
#[derive(Clone)]
struct CellMoves {
    choices: Vec<(usize, usize)>,
    from: Vec<u32>,
    places: Vec<usize>,
}

/// The moves of the path searches over a k x k tile with `n` colours and sides `sides` (north,
/// east, south, west), whatever the cells cost: built once per side tuple, for the searches of
/// every patch with those sides (see [`Steps::on`]).
///
/// A cell's step reads two digits of the frontier state (the edge above it and the edge to its
/// west) and writes two (its south and east edges); the others pass through. So the states are
/// visited in groups that share the untouched digits (the states whose two read digits are 0 are
/// the groups' bases): each group's `n^2` members (place `w n + h` for north edge h and west
/// edge w) step onto the same `n^2` (or fewer) successors, one per choice. A cell's layer holds
/// its successors at `t * groups + g` (choice t, group g), and the next cell gathers its members
/// from there (`from`; the first cell from the start layer, which is indexed by state). Slot
/// `states` of every layer is unreachable, for the states a cell does not reach (a last column
/// fixes the east edge). `end` is the end state's slot in the last layer.
#[derive(Clone)]
pub(crate) struct Frontier {
    n: usize,
    states: usize,
    groups: usize,
    start: usize,
    end: usize,
    cells: Vec<CellMoves>,
}

impl Frontier {
    pub(crate) fn new(k: usize, n: usize, sides: [u8; 4]) -> Self {
        assert!(n * n <= 1 << TIE_BITS, "a group's places fit the key's tie bits (at most 16 colours)");
        let (pow, start, end) = frontier(k, n, sides);
        let [north, east, south, west] = sides.map(|c| c as usize);
        let states = pow[k] * n;
        let groups = states / (n * n);
        let unreached = u32::try_from(states).expect("the frontier's states fit a u32");
        // Where each state is in the layer before the next cell (the start layer: the state).
        let mut slot: Vec<u32> = (0..unreached).collect();
        let mut cells = Vec::with_capacity(k * k);
        let mut bases = Vec::with_capacity(groups);
        for cell in 0..k * k {
            let (i, j) = (cell / k, cell % k);
            let last_col = j + 1 == k;
            let mut choices = Vec::with_capacity(n * n);
            for e in if last_col { east..east + 1 } else { 0..n } {
                for so in if i + 1 == k { south..south + 1 } else { 0..n } {
                    choices.push((e, so));
                }
            }
            let (below, above) = (pow[j], pow[j + 1]);
            bases.clear();
            for hi in 0..pow[k] / above {
                bases.extend((0..below).map(|lo| hi * above + lo));
            }
            let mut from = Vec::with_capacity(states);
            for w in 0..n {
                for h in 0..n {
                    let member = h * pow[j] + w * pow[k];
                    from.extend(bases.iter().map(|&b| slot[b + member]));
                }
            }
            slot.fill(unreached);
            for (t, &(e, so)) in choices.iter().enumerate() {
                let offset = so * pow[j] + if last_col { west } else { e } * pow[k];
                for (g, &base) in bases.iter().enumerate() {
                    slot[base + offset] = (t * groups + g) as u32;
                }
            }
            let places =
                (0..n * n).filter(|&place| (i > 0 || place % n == north) && (j > 0 || place / n == west)).collect();
            cells.push(CellMoves { choices, from, places });
        }
        Frontier { n, states, groups, start, end: slot[end] as usize, cells }
    }

    /// [`Self::new`], kept for the process when small (at most [`SHARED_SLOTS`] slots: the
    /// screens, generations and refits of a tiling ask for the same few side tuples again and
    /// again, and a frontier depends on nothing else).
    pub(crate) fn shared(k: usize, n: usize, sides: [u8; 4]) -> Arc<Self> {
        static KEPT: LazyLock<Mutex<HashMap<FrontierKey, Arc<Frontier>>>> = LazyLock::new(Default::default);
        if k * k * n.pow(k as u32 + 1) > SHARED_SLOTS {
            return Arc::new(Self::new(k, n, sides));
        }
        let kept = || KEPT.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(f) = kept().get(&(k, n, sides)) {
            return f.clone();
        }
        let f = Arc::new(Self::new(k, n, sides));
        kept().entry((k, n, sides)).or_insert(f).clone()
    }
}

/// A frontier's tile size, colours and sides.
type FrontierKey = (usize, usize, [u8; 4]);

/// The most slots (cells x states) of a frontier [`Frontier::shared`] keeps: a 4 x 4 tile in 3
/// colours has 3888; with every side tuple of every such size kept, a few MB at most.
const SHARED_SLOTS: usize = 4096;

/// The steps of the path searches over a tile (see [`Frontier`]), each cell costing
/// `err[cell][tuple index]`: per cell, the cost of each member and choice at
/// `cost[cell][place * choices + t]`; `narrow`, whether every path's cost fits a `u32` key.
/// Built once, for the several searches (thresholds) of one tile.
pub(crate) struct Steps {
    frontier: Arc<Frontier>,
    cost: Vec<Vec<u32>>,
    narrow: bool,
}

impl Steps {
    pub(crate) fn new(k: usize, n: usize, sides: [u8; 4], err: &[Vec<u32>]) -> Self {
        Self::on(&Frontier::shared(k, n, sides), err)
    }

    /// The steps of the tile of `frontier` with cells costing `err`.
    pub(crate) fn on(frontier: &Arc<Frontier>, err: &[Vec<u32>]) -> Self {
        assert_eq!(frontier.cells.len(), err.len(), "one cell cost table per cell of the frontier's tile");
        let (cost, narrow) = Steps::costs(frontier, err);
        Steps { frontier: frontier.clone(), cost, narrow }
    }

    fn costs(f: &Frontier, err: &[Vec<u32>]) -> (Vec<Vec<u32>>, bool) {
        let n = f.n;
        let cost: Vec<Vec<u32>> = f
            .cells
            .iter()
            .zip(err)
            .map(|(moves, cost_of)| {
                // Places no path reaches cost nothing: no search reads them.
                let mut cost = vec![0; n * n * moves.choices.len()];
                for &place in &moves.places {
                    let (w, h) = (place / n, place % n);
                    let at = &mut cost[place * moves.choices.len()..][..moves.choices.len()];
                    for (c, &(e, so)) in at.iter_mut().zip(&moves.choices) {
                        *c = cost_of[((h * n + e) * n + so) * n + w];
                    }
                }
                cost
            })
            .collect();
        let most = cost.iter().flatten().copied().max().unwrap_or(0) as u64;
        let narrow = most * cost.len() as u64 <= u32::LIMIT / 2;
        (cost, narrow)
    }
}

/// The path search over the frontier states (see the module docs and [`Steps`]) from the start
/// to the end of the tile of `steps`: cells over `m` are unreachable, and a step adds the cell's
/// cost to the path's (a shortest path) or, `BOTTLENECK`, keeps the larger of the two. Returns
/// the end's cost, `None` when no colouring fits.
fn search<const BOTTLENECK: bool>(steps: &Steps, m: u32) -> Option<u64> {
    if steps.narrow {
        search_keyed::<u32, BOTTLENECK>(steps, m, None)
    } else {
        search_keyed::<u64, BOTTLENECK>(steps, m, None)
    }
}

/// [`search`] with keys `K`; with `back`, each cell's layer with its places is kept there, at
/// `cell * states`, for the path back.
///
/// The groups are the lanes of a step: every group's member at one place, gathered, meets each
/// choice's cost at once. A successor keeps the least key, cost and then the predecessor's place
/// in the group ([`TIE_BITS`]): ties resolve to the lowest predecessor, as in a plain scan of the
/// states, and the minimum needs no branch.
fn search_keyed<K: Key, const BOTTLENECK: bool>(steps: &Steps, m: u32, mut back: Option<&mut Vec<K>>) -> Option<u64> {
    let f = &*steps.frontier;
    let (states, groups) = (f.states, f.groups);
    let unreached = K::key(K::LIMIT, 0);
    let mut layer = vec![unreached; states + 1];
    layer[f.start] = K::key(0, 0);
    let mut next = vec![unreached; states + 1];
    let mut gathered = vec![unreached; states];
    let mut step: Vec<K> = Vec::with_capacity(f.n.pow(4));
    for (CellMoves { choices, from, places }, cost) in f.cells.iter().zip(&steps.cost) {
        let t_len = choices.len();
        // The cell's step costs under the threshold.
        step.clear();
        step.extend(cost.iter().map(|&c| if c > m { unreached } else { K::key(c as u64, 0) }));
        for &place in places {
            let at = place * groups..(place + 1) * groups;
            for (member, &f) in gathered[at.clone()].iter_mut().zip(&from[at]) {
                *member = layer[f as usize];
            }
        }
        for (t, lanes) in next.chunks_exact_mut(groups).take(t_len).enumerate() {
            lanes.fill(K::MAX);
            for &place in places {
                let members = &gathered[place * groups..][..groups];
                let (r, tie) = (step[place * t_len + t], K::key(0, place));
                for (b, &d) in lanes.iter_mut().zip(members) {
                    let joined = if BOTTLENECK { d.max(r) } else { d + r };
                    *b = (*b).min(joined + tie);
                }
            }
        }
        if let Some(back) = back.as_deref_mut() {
            back.extend_from_slice(&next[..states]);
        }
        next[..t_len * groups].iter_mut().for_each(|b| *b = b.path());
        std::mem::swap(&mut layer, &mut next);
    }
    Some(layer[f.end].cost()).filter(|&c| c < K::LIMIT)
}

/// Least-sum colouring of the tile of `steps` with every cell cost at most `m`, or `None` when
/// no colouring fits. Exact: a shortest path over the frontier states ([`search`]).
pub(crate) fn bounded_dp(steps: &Steps, m: u32) -> Option<(u64, Vec<[u8; 4]>)> {
    if steps.narrow { least_path::<u32>(steps, m) } else { least_path::<u64>(steps, m) }
}

/// [`bounded_dp`] with keys `K`: the search, then the path back from the end through each
/// cell's layer, where the key in a slot names the place it came from.
fn least_path<K: Key>(steps: &Steps, m: u32) -> Option<(u64, Vec<[u8; 4]>)> {
    let f = &*steps.frontier;
    let (n, states, groups) = (f.n, f.states, f.groups);
    let mut back = Vec::with_capacity(f.cells.len() * states);
    let total = search_keyed::<K, false>(steps, m, Some(&mut back))?;
    let mut cells = vec![[0u8; 4]; f.cells.len()];
    let mut slot = f.end;
    for (cell, step) in f.cells.iter().enumerate().rev() {
        let place = back[cell * states + slot].place();
        let (e, so) = step.choices[slot / groups];
        cells[cell] = [(place % n) as u8, e as u8, so as u8, (place / n) as u8];
        slot = step.from[place * groups + slot % groups] as usize;
    }
    Some((total, cells))
}

/// The least threshold under which [`bounded_dp`] finds a colouring: the least, over every
/// colouring of the tile of `steps`, of its largest cell cost. A bottleneck path over the same
/// frontier states ([`search`], a step keeping the larger of the path's cost and the cell's
/// instead of adding them).
fn least_max(steps: &Steps) -> u32 {
    let cost = search::<true>(steps, u32::MAX).expect("every side tuple has a colouring");
    u32::try_from(cost).expect("the largest cell cost is a cell's cost")
}

/// A lower bound on [`least_max`]: the largest, over the cells, of the cell's least cost over
/// the tuples its fixed sides allow (each cell alone, as if its internal edges were free).
fn least_bound(k: usize, n: usize, sides: [u8; 4], err: &[Vec<u32>]) -> u32 {
    (0..k * k)
        .map(|cell| {
            let fixed = boundary(k, sides, cell / k, cell % k);
            // The colours each side may take: the tile's side colour, or any.
            let colours = |d: usize| fixed[d].map_or(0..n, |c| c as usize..c as usize + 1);
            let mut least = u32::MAX;
            for north in colours(0) {
                for east in colours(1) {
                    for south in colours(2) {
                        for west in colours(3) {
                            least = least.min(err[cell][((north * n + east) * n + south) * n + west]);
                        }
                    }
                }
            }
            least
        })
        .max()
        .unwrap_or(0)
}

/// alpha sum / k^2 + beta max on the integer scale of Eq. 1 (denominator 2 k^2 (k-1)^2).
fn avg_max(p: &Problem, sum: u64, max: u32) -> u64 {
    let (cells, inner) = ((p.k * p.k) as u64, ((p.k - 1) * (p.k - 1)) as u64);
    p.weights.alpha as u64 * sum * 2 * inner + p.weights.beta as u64 * max as u64 * 2 * cells * inner
}

/// Lowers the full Eq. 1 error by recolouring one internal edge at a time while that helps. A
/// trial changes the two cells beside the edge, so only their nearest variants are looked up
/// again ([`Problem::densities`] of the colouring, kept up to date in `tile`).
fn refine(p: &Problem, cells: &mut [[u8; 4]]) {
    let k = p.k;
    let density = |cells: &[[u8; 4]], c: usize| p.nearest(c, p.index(cells[c])).1;
    let mut tile = p.densities(cells);
    let mut best = p.tile_error(&tile);
    loop {
        let mut improved = false;
        for i in 0..k {
            for j in 0..k {
                // The east edge (shared with the cell to the right) and the south edge (below).
                for (dir, other, opposite) in [(1usize, (i, j + 1), 3usize), (2, (i + 1, j), 0)] {
                    if other.0 >= k || other.1 >= k {
                        continue;
                    }
                    let (a, b) = (i * k + j, other.0 * k + other.1);
                    let current = cells[a][dir];
                    let before = (tile[a], tile[b]);
                    for c in (0..p.n as u8).filter(|&c| c != current) {
                        cells[a][dir] = c;
                        cells[b][opposite] = c;
                        (tile[a], tile[b]) = (density(cells, a), density(cells, b));
                        let e = p.tile_error(&tile);
                        if e < best {
                            best = e;
                            improved = true;
                            break;
                        }
                        cells[a][dir] = current;
                        cells[b][opposite] = current;
                        (tile[a], tile[b]) = before;
                    }
                }
            }
        }
        if !improved {
            return;
        }
    }
}

/// Internal edges up to which every colouring is enumerated (k <= 3): exact for the full Eq. 1.
const ENUMERATE_EDGES: usize = 12;

/// The colouring with the least full Eq. 1 error among all of them (ties: the first in
/// enumeration order).
fn enumerate(p: &Problem) -> Vec<[u8; 4]> {
    let k = p.k;
    let edges = 2 * k * (k - 1);
    let mut cells = vec![[0u8; 4]; k * k];
    let mut tile = vec![0u16; k * k];
    let mut best: Option<(u32, usize)> = None;
    for code in 0..p.n.pow(edges as u32) {
        colouring(p, code, &mut cells);
        p.densities_into(&cells, &mut tile);
        let e = p.tile_error(&tile);
        if best.is_none_or(|b| e < b.0) {
            best = Some((e, code));
        }
    }
    colouring(p, best.expect("at least one colouring").1, &mut cells);
    cells
}

/// The cell tuples of colouring `code` of a tile's internal edges (k <= 3), horizontal internal
/// edges (below row i, column j) in the low digits, then vertical ones.
fn colouring(p: &Problem, code: usize, cells: &mut [[u8; 4]]) {
    const MOST: usize = 6;
    let k = p.k;
    assert!((k - 1) * k <= MOST, "enumerated tiles have at most {MOST} internal edges a direction");
    let mut rest = code;
    let (mut south, mut east) = ([0u8; MOST], [0u8; MOST]);
    for e in south[..(k - 1) * k].iter_mut().chain(east[..k * (k - 1)].iter_mut()) {
        *e = (rest % p.n) as u8;
        rest /= p.n;
    }
    for i in 0..k {
        for j in 0..k {
            cells[i * k + j] = [
                if i == 0 { p.sides[0] } else { south[(i - 1) * k + j] },
                if j + 1 == k { p.sides[1] } else { east[i * (k - 1) + j] },
                if i + 1 == k { p.sides[2] } else { south[i * k + j] },
                if j == 0 { p.sides[3] } else { east[i * (k - 1) + j - 1] },
            ];
        }
    }
}

/// Small tiles (k <= 3): every colouring, exact for Eq. 1. Larger: the exact optimum of
/// alpha E_avg + beta E_max for every threshold that can still win, each refined on the full
/// Eq. 1, the best kept.
pub fn generate(p: &Problem) -> Vec<[u8; 4]> {
    if 2 * p.k * (p.k - 1) <= ENUMERATE_EDGES {
        return enumerate(p);
    }
    let mut best: Option<(u32, Vec<[u8; 4]>)> = None;
    for mut cells in avg_max_optima(p) {
        refine(p, &mut cells);
        let e = p.error(&cells);
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, cells));
        }
    }
    best.expect("at least one colouring").1
}

/// The least alpha E_avg + beta E_max colourings per threshold that can still win, the overall
/// optimum first, each once.
fn avg_max_optima(p: &Problem) -> Vec<Vec<[u8; 4]>> {
    let err = p.cell_errors();
    let steps = Steps::new(p.k, p.n, p.sides, &err);
    let (free_sum, free_cells) = bounded_dp(&steps, u32::MAX).expect("every side tuple has a tiling");
    let max_of = |cells: &[[u8; 4]]| (0..cells.len()).map(|c| err[c][p.index(cells[c])]).max().unwrap_or(0);
    let mut best = avg_max(p, free_sum, max_of(&free_cells));
    // No threshold can win when even the bound below the smallest feasible one cannot (the
    // common case: the loop below would stop at its first threshold).
    if avg_max(p, free_sum, least_bound(p.k, p.n, p.sides, &err)) >= best {
        return vec![free_cells];
    }
    // The thresholds are the cell errors from the smallest feasible one (itself a cell error) up;
    // each next one is looked up when needed (the loop rarely takes more than two).
    let mut threshold = Some(least_max(&steps));
    let mut found = vec![(best, free_cells)];
    while let Some(m) = threshold.filter(|&m| avg_max(p, free_sum, m) < best) {
        if let Some((sum, cells)) = bounded_dp(&steps, m) {
            let score = avg_max(p, sum, max_of(&cells));
            best = best.min(score);
            found.push((score, cells));
        }
        threshold = err.iter().flatten().copied().filter(|&x| x > m).min();
    }
    found.sort_by_key(|f| f.0);
    // Thresholds often give the same colouring (two in five on the dynamic tiles of a photo):
    // each is refined once, at its first place (which is where the best would be taken from).
    let mut distinct: Vec<Vec<[u8; 4]>> = Vec::with_capacity(found.len());
    for (_, cells) in found {
        if !distinct.contains(&cells) {
            distinct.push(cells);
        }
    }
    distinct
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::error::{GRADIENT, UNIFORM};
    use crate::tileset::generate::Request;
    use crate::tileset::{TileSet, TileSetParams};

    /// Every colouring of a k x k tile's internal edges, as cell tuples.
    fn all_colourings(k: usize, n: usize, sides: [u8; 4]) -> Vec<Vec<[u8; 4]>> {
        let edges = 2 * k * (k - 1);
        (0..n.pow(edges as u32))
            .map(|code| {
                let digit = |e: usize| ((code / n.pow(e as u32)) % n) as u8;
                let below = |i: usize, j: usize| if i + 1 == k { sides[2] } else { digit(i * k + j) };
                let right =
                    |i: usize, j: usize| if j + 1 == k { sides[1] } else { digit((k - 1) * k + i * (k - 1) + j) };
                (0..k * k)
                    .map(|c| {
                        let (i, j) = (c / k, c % k);
                        [
                            if i == 0 { sides[0] } else { below(i - 1, j) },
                            right(i, j),
                            below(i, j),
                            if j == 0 { sides[3] } else { right(i, j - 1) },
                        ]
                    })
                    .collect()
            })
            .collect()
    }

    proptest::proptest! {
        /// The path search's colouring has the least sum of all colourings whose every cell costs
        /// at most m, and there is none when it finds none; the bottleneck search finds the least
        /// such m (brute force; k = 2 with 3 colours and k = 3 with 2; costs from a small range,
        /// so that ties are common, and scaled past what `u32` keys hold, for `u64` keys).
        #[test]
        fn the_bounded_searches_match_brute_force(
            big in proptest::bool::ANY,
            wide in proptest::bool::ANY,
            sides in proptest::array::uniform4(0u8..3),
            costs in proptest::collection::vec(0u32..6, 9 * 81),
            m in 0u32..7,
        ) {
            let (k, n): (usize, usize) = if big { (3, 2) } else { (2, 3) };
            let scale = if wide { 1 << 22 } else { 1 };
            let m = m * scale;
            let sides = sides.map(|c| c % n as u8);
            let err: Vec<Vec<u32>> =
                costs.chunks(81).take(k * k).map(|c| c[..n.pow(4)].iter().map(|&x| x * scale).collect()).collect();
            let index = |t: [u8; 4]| t.iter().fold(0, |a, &c| a * n + c as usize);
            let brute = all_colourings(k, n, sides)
                .into_iter()
                .filter_map(|cells| {
                    let e: Vec<u32> = cells.iter().enumerate().map(|(c, &t)| err[c][index(t)]).collect();
                    (e.iter().all(|&x| x <= m)).then(|| e.iter().map(|&x| x as u64).sum::<u64>())
                })
                .min();
            let steps = Steps::new(k, n, sides, &err);
            proptest::prop_assert_eq!(steps.narrow, !wide);
            let found = bounded_dp(&steps, m);
            proptest::prop_assert_eq!(found.as_ref().map(|f| f.0), brute);
            // The bottleneck search: the least largest cell cost of any colouring, the threshold
            // from which on the bounded search finds one.
            let least = all_colourings(k, n, sides)
                .iter()
                .map(|cells| cells.iter().enumerate().map(|(c, &t)| err[c][index(t)]).max().unwrap())
                .min()
                .unwrap();
            proptest::prop_assert_eq!(least_max(&steps), least);
            proptest::prop_assert!(least_bound(k, n, sides, &err) <= least);
            proptest::prop_assert_eq!(found.is_some(), m >= least);
            if let Some((sum, cells)) = found {
                proptest::prop_assert!(super::super::is_consistent(&cells, k, sides));
                let e: Vec<u32> = cells.iter().enumerate().map(|(c, &t)| err[c][index(t)]).collect();
                proptest::prop_assert!(e.iter().all(|&x| x <= m));
                proptest::prop_assert_eq!(e.iter().map(|&x| x as u64).sum::<u64>(), sum);
            }
        }
    }

    /// Small tiles are enumerated exactly: the colouring `generate` returns for k = 2 is the first
    /// of all colourings with the least full Eq. 1 error, each cell at its nearest variant, the
    /// error and the nearest variants computed here from the set's densities (every class, two
    /// variants, both weight sets; uniform patches, where symmetric colourings tie, and ramps).
    #[test]
    fn small_tiles_take_the_first_least_eq1_colouring() {
        use crate::matching::error::{gradients, patch_error, quantise};
        let set = TileSet::build(TileSetParams { variants: 2, ..Default::default() }).unwrap();
        let (k, n) = (2, set.colors());
        let index = |t: [u8; 4]| t.iter().fold(0, |a, &c| a * n + c as usize);
        let patches: [fn(usize, usize) -> f64; 3] =
            [|_, _| 0.3, |_, _| 0.6, |i, c| 0.2 + 0.2 * ((i * 5 + c) % 4) as f64];
        for c in 0..set.classes.len() {
            let sides = set.classes.rep(c);
            for (weights, at) in [UNIFORM, GRADIENT].into_iter().flat_map(|w| patches.map(|f| (w, f))) {
                let patch: Vec<f64> = (0..k * k).map(|i| at(i, c)).collect();
                let target: Vec<u16> = patch.iter().map(|&d| quantise(d as f32)).collect();
                let eq1 = |cells: &[[u8; 4]]| {
                    let tile: Vec<u16> = cells
                        .iter()
                        .enumerate()
                        .map(|(cell, &t)| {
                            let qs = set.tuple_densities(index(t)).iter().map(|&d| quantise(d as f32));
                            qs.min_by_key(|&q| (target[cell] as i32 - q as i32).abs()).unwrap()
                        })
                        .collect();
                    patch_error(&target, &gradients(&target, k), &tile, &gradients(&tile, k), k, weights)
                };
                let all = all_colourings(k, n, sides);
                let least = all.iter().map(|cells| eq1(cells)).min().unwrap();
                let first = all.iter().find(|cells| eq1(cells) == least).unwrap();
                let p = Problem::new(&set, &Request { k, sides, patch: &patch, weights });
                assert_eq!(&generate(&p), first, "class {c}, weights {weights:?}");
            }
        }
    }

    /// The colourings refined are each a different one, in the order of their alpha E_avg +
    /// beta E_max scores (4 x 4 tiles of every class, patches whose thresholds give the same
    /// colouring again; some give several colourings).
    #[test]
    fn the_optima_refined_are_distinct_and_in_order() {
        let set = TileSet::build(TileSetParams::default()).unwrap();
        let k = 4;
        let mut several = 0;
        for c in 0..set.classes.len() {
            for (i, w) in [UNIFORM, GRADIENT].into_iter().enumerate() {
                let patch: Vec<f64> =
                    (0..k * k).map(|j| 0.2 + 0.6 * ((j * 29 + 5 * c + 3 * i) % 13) as f64 / 12.0).collect();
                let p = Problem::new(&set, &Request { k, sides: set.classes.rep(c), patch: &patch, weights: w });
                let score = |cells: &[[u8; 4]]| {
                    let e: Vec<u32> = cells.iter().enumerate().map(|(c, &t)| p.cell_error(c, p.index(t))).collect();
                    avg_max(&p, e.iter().map(|&x| x as u64).sum(), *e.iter().max().unwrap())
                };
                let optima = avg_max_optima(&p);
                for (j, cells) in optima.iter().enumerate() {
                    assert!(!optima[..j].contains(cells), "class {c}, weights {w:?}: colouring {j} again");
                }
                assert!(optima.windows(2).all(|o| score(&o[0]) <= score(&o[1])), "class {c}, weights {w:?}");
                several += (optima.len() > 1) as usize;
            }
        }
        assert!(several > 0);
    }

    /// A screen is the Eq. 1 error of a colouring with the least sum of cell errors (brute force
    /// over every colouring, k = 2 and 3), and no less than what the exact generator reaches
    /// (k = 2 to 4): every class, both weight sets, uneven patches.
    #[test]
    fn a_screen_is_a_least_sum_colouring_and_bounds_the_generated_tile() {
        use crate::tileset::generate::{Frontier, Generator, Screen, generate as generate_tile};
        let set = TileSet::build(TileSetParams::default()).unwrap();
        let n = set.colors();
        let mut looser = 0;
        for k in [2, 3, 4] {
            for c in (0..set.classes.len()).step_by(if k == 3 { 6 } else { 1 }) {
                for (i, w) in [UNIFORM, GRADIENT].into_iter().enumerate() {
                    let sides = set.classes.rep(c);
                    let patch: Vec<f64> =
                        (0..k * k).map(|j| 0.15 + 0.7 * ((j * 29 + 5 * c + 3 * i) % 13) as f64 / 12.0).collect();
                    let screen = Screen::new(&set, k, &patch, w).error(&Frontier::new(&set, k, sides));
                    let p = Problem::new(&set, &Request { k, sides, patch: &patch, weights: w });
                    let scale = crate::matching::error::error_scale(k);
                    if k < 4 {
                        let sum = |cells: &[[u8; 4]]| -> u32 {
                            cells.iter().enumerate().map(|(c, &t)| p.cell_error(c, p.index(t))).sum()
                        };
                        let all = all_colourings(k, n, sides);
                        let least = all.iter().map(|cells| sum(cells)).min().unwrap();
                        let eq1: Vec<f64> = all
                            .iter()
                            .filter(|cells| sum(cells) == least)
                            .map(|cells| p.error(cells) as f64 / scale)
                            .collect();
                        assert!(eq1.contains(&screen), "k {k}, class {c}: {screen} not among {eq1:?}");
                    }
                    let generated =
                        generate_tile(&set, &Request { k, sides, patch: &patch, weights: w }, Generator::Exact, 0);
                    assert!(
                        generated.error <= screen,
                        "k {k}, class {c}: {} over the screen {screen}",
                        generated.error
                    );
                    looser += (generated.error < screen) as usize;
                }
            }
        }
        assert!(looser > 0, "the refinement lowers some screens");
    }

    /// The dynamic programme's alpha E_avg + beta E_max optimum equals brute force (k = 2, 3).
    #[test]
    fn avg_max_optimum_matches_brute_force() {
        let set = TileSet::build(TileSetParams::default()).unwrap();
        for k in [2, 3] {
            for (c, w) in [(0, UNIFORM), (7, GRADIENT), (17, UNIFORM), (23, GRADIENT)] {
                let patch: Vec<f64> = (0..k * k).map(|i| 0.15 + 0.7 * ((i * 37 + c) % 11) as f64 / 10.0).collect();
                let p = Problem::new(&set, &Request { k, sides: set.classes.rep(c), patch: &patch, weights: w });
                let score = |cells: &[[u8; 4]]| {
                    let e: Vec<u32> = cells.iter().enumerate().map(|(c, &t)| p.cell_error(c, p.index(t))).collect();
                    avg_max(&p, e.iter().map(|&x| x as u64).sum(), *e.iter().max().unwrap())
                };
                let dp = score(&avg_max_optima(&p)[0]);
                // Brute force over all colourings, scoring avg + max.
                let brute = all_colourings(k, p.n, p.sides).iter().map(|cells| score(cells)).min().unwrap();
                assert_eq!(dp, brute, "k = {k}, class {c}");
            }
        }
    }
}

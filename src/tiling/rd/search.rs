//! Budgets: lambda searched for a piece budget or an error bound, dynamic tiles generated for the
//! blocks that pay most, and the type budget met (see [`super::select`]).

use super::cells::Padded;
use super::engine::{Allowed, Engine, dynamic_tiles};
use super::least_pieces;
use super::refit::refit;
use super::select;
use super::state::State;
use crate::Error;
use crate::density::{DensityMap, Mapping};
use crate::matching::Scorer;
use crate::plan::Plan;
use crate::tileset::TileSet;
use crate::tiling::dynamic::{DynamicParams, generate_dynamic};
use crate::tiling::{MultiScaleOptions, Objective, PsiTarget, Strategy, objective_error, search_psi_steps, tile_at};

/// The smallest price of a piece searched: large tiles only where they are nearly exact.
pub const LAMBDA_MIN: f64 = 1e-4;
/// The largest: a piece costs more than any block's error, so every block takes its fewest pieces.
pub const LAMBDA_MAX: f64 = 10.0;
/// Bisection steps on log lambda over the whole range (a factor of 1.01).
const STEPS: usize = 10;
/// Steps of the first search, over the whole range: lambda within a factor of 2, which the second
/// search (within a factor of 4 of it) refines.
const FIRST_STEPS: usize = 5;
/// Steps of the second search, after dynamic tiles and the type budget changed the tiles, within
/// a factor of 4 of the first search's lambda (a factor of 1.04).
const REFINE_STEPS: usize = 6;
/// Rounds of dynamic generation.
const DYNAMIC_ROUNDS: usize = 3;
/// Lower prices tried from the found tiling to spend what is left of a piece budget.
const POLISH: [f64; 3] = [0.98, 0.96, 0.93];
/// Rounds of refitting the combined tiles to their pieces at most (see [`super::refit`]).
const REFIT_ROUNDS: usize = 4;
/// Stop refitting once a round lowers the objective by less than this fraction of it.
const REFIT_GAIN: f64 = 1e-3;
/// Steps of the psi search for the warm start (psi within 0.005).
const WARM_STEPS: usize = 7;

/// What the tiling aims for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aim {
    /// A fixed price per piece.
    Lambda(f64),
    /// At most this many pieces, with the least error found.
    Pieces(usize),
    /// Error of the objective at most this, with the fewest pieces found.
    Error(f64),
}

/// A finished tiling and the prices that produced it.
pub struct RdTiled {
    pub plan: Plan,
    pub lambda: f64,
    /// The worth of the last type dropped to meet a type budget.
    pub mu: Option<f64>,
    /// Dynamic tile types generated (section 5.2); the plan lists those it uses.
    pub dynamic_types: usize,
}

/// Tiles `map` with the tiles of `set` (combined tiles of sizes up to 4) for `aim`, within
/// `opts.max_types` types when set. Budgets that cannot be met are errors naming the least that
/// can: P_min pieces (see [`least_pieces`]) and T_min = the boundary classes.
pub fn tile_rd(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    opts: &MultiScaleOptions,
    scorer: &dyn Scorer,
    aim: Aim,
) -> Result<RdTiled, Error> {
    if opts.sizes.iter().any(|&k| k > 4) {
        return Err(Error::Param(format!(
            "the rate-distortion tiler takes tile sizes 1, 2 and 4, not {:?}",
            opts.sizes
        )));
    }
    let classes = set.classes.len();
    if let Some(t) = opts.max_types.filter(|&t| t < classes) {
        return Err(Error::Budget(format!(
            "{t} tile types cannot tile: every tiling needs the {classes} RES tiles of the boundary classes"
        )));
    }
    let keep_fine = opts.keep_fine.as_deref();
    let p_min = least_pieces(map.cols, map.rows, &opts.sizes, keep_fine);
    if let Aim::Pieces(p) = aim
        && p < p_min
    {
        return Err(Error::Budget(format!(
            "{p} pieces cannot tile {} x {} cells with sizes {:?}: the fewest is {p_min} (every aligned superpixel at its largest size)",
            map.cols, map.rows, opts.sizes
        )));
    }
    let block = opts.sizes.iter().copied().max().unwrap_or(1).min(4);
    let pad = Padded::new(map, block.max(2), keep_fine);
    let search = Search { map, opts, pad: &pad };
    // The warm start: the psi pipeline's tiling for the same aim, with its dynamic tiles.
    let psi_opts = MultiScaleOptions { strategy: Strategy::Optimize, max_types: None, ..opts.clone() };
    let warm = match aim {
        Aim::Lambda(_) => tile_at(set, map, mapping, &psi_opts, scorer, opts.psi),
        Aim::Pieces(p) => search_psi_steps(set, map, mapping, &psi_opts, scorer, PsiTarget::Pieces(p), WARM_STEPS),
        Aim::Error(e) => search_psi_steps(set, map, mapping, &psi_opts, scorer, PsiTarget::Error(e), WARM_STEPS),
    };
    search.go_on()?;
    let mut with_warm = set.clone();
    with_warm.combined.extend(dynamic_tiles(set, &warm.plan));
    let base = Engine::new(with_warm.clone(), &pad, Allowed::all(&with_warm), &opts.sizes);
    let start = base.from_plan(&warm.plan);
    let (engine, state, lambda, mu, dynamic) = match aim {
        Aim::Lambda(l) => {
            let l = l as f32;
            let mut s = start.clone();
            base.descend(&mut s, l, &opts.stop);
            let (engine, s, dynamic) = search.with_dynamic(base, s, l);
            let (engine, s, mu) = search.within_types(engine, s, l);
            let (engine, s) = search.refitted(engine, s, l, &|_: &Engine, _: &State| true);
            (engine, s, l, mu, dynamic)
        }
        Aim::Pieces(p) => {
            let fits = |e: &Engine, s: &State| s.pieces_count(e.pad) <= p;
            let (engine, s, l, mu, dynamic) =
                search.budgeted(base, &start, &fits, Direction::Down).ok_or_else(|| search.missed_pieces(p, p_min))?;
            let (l, s) = search.polish(&engine, (l, s), &fits);
            let (engine, s) = search.refitted(engine, s, l, &fits);
            (engine, s, l, mu, dynamic)
        }
        Aim::Error(bound) => {
            let fits = |e: &Engine, s: &State| search.error_of(e, s) <= bound;
            let (engine, s, l, mu, dynamic) = search.budgeted(base, &start, &fits, Direction::Up).ok_or_else(|| {
                Error::Budget(format!("no tiling found reaches error {bound}: the elementary tiles alone miss it"))
            })?;
            let (engine, s) = search.refitted(engine, s, l, &fits);
            (engine, s, l, mu, dynamic)
        }
    };
    search.go_on()?;
    let plan = engine.plan(&state, map, mapping, opts.objective, opts.sigma);
    let stats = &plan.stats;
    if let Aim::Pieces(p) = aim
        && stats.pieces["total"] > p
    {
        return Err(search.missed_pieces(p, p_min));
    }
    if let Some(t) = opts.max_types
        && stats.types["total"] > t
    {
        return Err(Error::Budget(format!(
            "no tiling found within {t} types (the fewest found: {})",
            stats.types["total"]
        )));
    }
    Ok(RdTiled { plan, lambda: lambda as f64, mu, dynamic_types: dynamic })
}

/// Whether a budget is met at high lambda (pieces: search down for the least error) or at low
/// lambda (an error bound: search up for the fewest pieces).
#[derive(Clone, Copy, PartialEq)]
enum Direction {
    Down,
    Up,
}

struct Search<'a> {
    map: &'a DensityMap,
    opts: &'a MultiScaleOptions,
    pad: &'a Padded,
}

impl Search<'_> {
    /// Bisection on log lambda within `bracket` for the aim `fits`: returns the state that fits
    /// with the least error (`Down`) or the fewest pieces (`Up`); the easy end descends from
    /// `start`, each step from the last state that fit; `None` when even the easy end does not
    /// fit.
    fn bisect(
        &self,
        engine: &Engine,
        start: &State,
        fits: &dyn Fn(&Engine, &State) -> bool,
        direction: Direction,
        (lo, hi): (f64, f64),
        steps: usize,
    ) -> Option<(f32, State)> {
        let (mut good, mut bad) = match direction {
            Direction::Down => (hi, lo),
            Direction::Up => (lo, hi),
        };
        // From the warm start, else (a piece budget) from the all-largest tiling in one colour,
        // which meets any budget of at least P_min at the highest price.
        let mut s = start.clone();
        engine.descend(&mut s, good as f32, &self.opts.stop);
        if !fits(engine, &s) && direction == Direction::Down {
            s = engine.best_uniform()?;
            engine.descend(&mut s, good as f32, &self.opts.stop);
        }
        if !fits(engine, &s) {
            return None;
        }
        let score = |s: &State| match direction {
            Direction::Down => s.error(&engine.tables(), &|p| engine.densities(p)),
            Direction::Up => s.pieces_count(engine.pad) as f64,
        };
        // Each step descends from the last state that fit (the nearest price tried that fits):
        // fewer sweeps than from the start, and the tiling carries what the descents found.
        let mut last = s.clone();
        let mut best = (good as f32, score(&s), s);
        for _ in (0..steps).take_while(|_| !self.opts.stop.requested()) {
            let mid = (good * bad).sqrt();
            let mut s = last.clone();
            engine.descend(&mut s, mid as f32, &self.opts.stop);
            if fits(engine, &s) {
                last = s.clone();
                good = mid;
                let v = score(&s);
                if v <= best.1 {
                    best = (mid as f32, v, s);
                }
            } else {
                bad = mid;
            }
        }
        Some((best.0, best.2))
    }

    /// The search for the aim `fits`: lambda bisected over the whole range with the warm start's
    /// tiles; dynamic tiles generated and the type budget met at the lambda found; then lambda
    /// bisected again with those tiles within a factor of 4 of it (else beyond, on the easy side),
    /// from the same warm start. Returns (engine, state, lambda, mu, dynamic types).
    fn budgeted<'p>(
        &self,
        base: Engine<'p>,
        start: &State,
        fits: &dyn Fn(&Engine, &State) -> bool,
        direction: Direction,
    ) -> Option<(Engine<'p>, State, f32, Option<f64>, usize)> {
        let (l1, s1) = self.bisect(&base, start, fits, direction, (LAMBDA_MIN, LAMBDA_MAX), FIRST_STEPS)?;
        let (engine, s, dynamic) = self.with_dynamic(base, s1, l1);
        let (engine, s, mu) = self.within_types(engine, s, l1);
        let (engine, _) = self.refitted(engine, s, l1, fits);
        let l1 = l1 as f64;
        let near = ((l1 / 4.0).max(LAMBDA_MIN), (l1 * 4.0).min(LAMBDA_MAX));
        let far = match direction {
            Direction::Down => (l1 * 4.0, LAMBDA_MAX),
            Direction::Up => (LAMBDA_MIN, l1 / 4.0),
        };
        let (l, s) = self
            .bisect(&engine, start, fits, direction, near, REFINE_STEPS)
            .or_else(|| self.bisect(&engine, start, fits, direction, far, STEPS))?;
        Some((engine, s, l, mu, dynamic))
    }

    /// Spends what a piece budget leaves: descents at slightly lower prices from the tiling found,
    /// each kept when it still fits with less error.
    fn polish(
        &self,
        engine: &Engine,
        (lambda, s): (f32, State),
        fits: &dyn Fn(&Engine, &State) -> bool,
    ) -> (f32, State) {
        let error = |s: &State| s.error(&engine.tables(), &|p| engine.densities(p));
        let mut best = (lambda, error(&s), s);
        for f in POLISH.into_iter().take_while(|_| !self.opts.stop.requested()) {
            let l = (lambda as f64 * f) as f32;
            let mut next = best.2.clone();
            engine.descend(&mut next, l, &self.opts.stop);
            let e = error(&next);
            if fits(engine, &next) && e < best.1 {
                best = (l, e, next);
            }
        }
        (best.0, best.2)
    }

    /// Lloyd rounds ([`super::refit`]): the combined tiles in use refitted to their pieces, then a
    /// descent that reassigns the pieces, kept when it still meets the aim `fits` (else the
    /// refitted tiles alone, which lower the error with the same pieces); until a round stops
    /// paying.
    fn refitted<'p>(
        &self,
        mut engine: Engine<'p>,
        mut s: State,
        lambda: f32,
        fits: &dyn Fn(&Engine, &State) -> bool,
    ) -> (Engine<'p>, State) {
        for _ in (0..REFIT_ROUNDS).take_while(|_| !self.opts.stop.requested()) {
            let fitted = refit(&engine, &s);
            if fitted.is_empty() {
                break;
            }
            let before = engine.objective(&s, lambda);
            let (pad, allowed) = (engine.pad, engine.allowed.clone());
            let mut set = engine.set;
            for (i, tile) in fitted {
                set.combined[i] = tile;
            }
            engine = Engine::new(set, pad, allowed, &self.opts.sizes);
            let mut next = s.clone();
            engine.descend(&mut next, lambda, &self.opts.stop);
            if fits(&engine, &next) {
                s = next;
            }
            if before - engine.objective(&s, lambda) <= REFIT_GAIN * before {
                break;
            }
        }
        (engine, s)
    }

    /// The objective's error of a state (the perceived error needs its plan).
    fn error_of(&self, engine: &Engine, s: &State) -> f64 {
        match self.opts.objective {
            Objective::Cell => {
                s.error(&engine.tables(), &|p| engine.densities(p)) / (self.map.cols * self.map.rows) as f64
            }
            Objective::Perceived => {
                let mapping = Mapping { mode: crate::density::RangeMode::Linear, range: (0.0, 1.0) };
                let plan = engine.plan(s, self.map, mapping, self.opts.objective, self.opts.sigma);
                objective_error(&plan, self.opts.objective)
            }
        }
    }

    /// `Err(Error::Stopped)` once the caller asked the tiling to stop (see [`crate::tiling::Stop`]):
    /// the loops of the search end at their next step, and this turns what they leave into the
    /// error instead of a plan.
    fn go_on(&self) -> Result<(), Error> {
        if self.opts.stop.requested() { Err(Error::Stopped) } else { Ok(()) }
    }

    fn missed_pieces(&self, p: usize, p_min: usize) -> Error {
        Error::Budget(format!("no tiling found with at most {p} pieces (the fewest possible is {p_min})"))
    }

    /// Dynamic tiles (section 5.2) for the superpixels of each size that pay most, clustered into
    /// `opts.dynamic` groups per size, in [`DYNAMIC_ROUNDS`] rounds (each aims at what the tiles
    /// of the rounds before still leave); the state descends again after each.
    fn with_dynamic<'p>(&self, mut engine: Engine<'p>, mut s: State, lambda: f32) -> (Engine<'p>, State, usize) {
        let mut added = 0;
        for _ in (0..DYNAMIC_ROUNDS).take_while(|_| !self.opts.stop.requested()) {
            let (e, next, n) = self.dynamic_round(engine, s, lambda);
            (engine, s, added) = (e, next, added + n);
            if n == 0 {
                break;
            }
        }
        (engine, s, added)
    }

    /// One round of [`Self::with_dynamic`].
    fn dynamic_round<'p>(&self, engine: Engine<'p>, mut s: State, lambda: f32) -> (Engine<'p>, State, usize) {
        let opts = self.opts;
        if opts.dynamic == 0 {
            return (engine, s, 0);
        }
        let pad = self.pad;
        let may =
            |x: usize, y: usize, k: usize| (y..y + k).all(|r| (x..x + k).all(|c| !pad.no_piece[r * pad.cols + c]));
        let params = DynamicParams {
            groups: opts.dynamic,
            generator: opts.generator,
            seed: opts.seed,
            gradient_threshold: opts.score.gradient_threshold,
        };
        let mut new = Vec::new();
        for k in [4, 2].into_iter().filter(|&k| opts.sizes.contains(&k) && pad.block >= k) {
            // The superpixels that pay most: the upper half by error + lambda x (pieces - 1).
            let pay = engine.pay(&s, k, lambda);
            let mut left: Vec<(usize, usize)> = (0..pad.rows / k)
                .flat_map(|j| (0..pad.cols / k).map(move |i| (i, j)))
                .filter(|&(i, j)| may(i * k, j * k, k) && pay[j * (pad.cols / k) + i] > 0.0)
                .collect();
            left.sort_by(|a, b| {
                let (pa, pb) = (pay[a.1 * (pad.cols / k) + a.0], pay[b.1 * (pad.cols / k) + b.0]);
                pb.total_cmp(&pa).then(a.cmp(b))
            });
            left.truncate(left.len().div_ceil(2));
            if !left.is_empty() {
                new.extend(generate_dynamic(&engine.set, self.map, k, &left, &params));
            }
        }
        if new.is_empty() {
            return (engine, s, 0);
        }
        // Ids after those of the warm start's dynamic tiles.
        let mut taken: std::collections::HashSet<String> = engine.set.combined.iter().map(|t| t.id.clone()).collect();
        for t in &mut new {
            t.id = (0..).map(|i| format!("dyn{}-{i:02}", t.k)).find(|id| !taken.contains(id)).expect("a free id");
            taken.insert(t.id.clone());
        }
        let added = new.len();
        let engine_pad = engine.pad;
        let mut set = engine.set;
        set.combined.extend(new);
        let engine = Engine::new(set.clone(), engine_pad, Allowed::all(&set), &opts.sizes);
        engine.descend(&mut s, lambda, &self.opts.stop);
        (engine, s, added)
    }

    /// Meets `opts.max_types` (see [`super::select`]): up to two rounds that count only the RES
    /// tiles in use, then, unless the types allowed already fit, one that counts them all, so that
    /// no later tiling with these tiles can exceed the budget.
    fn within_types<'p>(&self, mut engine: Engine<'p>, mut s: State, lambda: f32) -> (Engine<'p>, State, Option<f64>) {
        let Some(budget) = self.opts.max_types else { return (engine, s, None) };
        let mut mu = None;
        for strict in [false, false, true] {
            let (c, e) = select::used(&engine, &s);
            if c.len() + e.len() <= budget && (!strict || engine.allowed.count() <= budget) {
                continue;
            }
            // The all-largest tiling's pieces stay, so that P_min can always be met.
            let keep: Vec<usize> = engine.best_uniform().map_or(Vec::new(), |u| select::used(&engine, &u).0);
            let (allowed, worth) = select::within(&engine, &s, lambda, budget, strict, &keep);
            mu = Some(worth as f64);
            let pad = engine.pad;
            engine = Engine::new(engine.set, pad, allowed, &self.opts.sizes);
            engine.descend(&mut s, lambda, &self.opts.stop);
        }
        (engine, s, mu)
    }
}

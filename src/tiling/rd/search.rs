//! Budgets: lambda searched for a piece budget or an error bound, dynamic tiles generated for the
//! blocks that pay most, and the type budget met (see [`super::select`]).

use super::cells::Padded;
use super::engine::{Allowed, Engine, Strips, dynamic_tiles};
use super::least_pieces;
use super::refit::refit;
use super::select;
use super::state::State;
use crate::Error;
use crate::density::{DensityMap, Mapping};
use crate::matching::Scorer;
use crate::plan::Plan;
use crate::tileset::{ClassMatch, CombinedTile, TileSet};
use crate::tiling::dynamic::{DynamicParams, generate_dynamic};
use crate::tiling::{MultiScaleOptions, Objective, PsiTarget, Strategy, objective_error, search_psi_steps, tile_at};

/// The smallest price of a piece searched: large tiles only where they are nearly exact.
pub const LAMBDA_MIN: f64 = 1e-4;
/// The largest: a piece costs more than any block's error, so every block takes its fewest pieces.
pub const LAMBDA_MAX: f64 = 10.0;
/// Steps of the first search, over the whole range, at most; the second search, after dynamic
/// tiles and the type budget changed the tiles, refines its lambda within a factor of 4.
const FIRST_STEPS: usize = 5;
/// The first search ends once the aim is met within 5% below its bound.
const FIRST_TOL: f64 = 0.05;
/// Steps of the second search at most.
const REFINE_STEPS: usize = 6;
/// Steps of the search beyond the second search's range, when nothing within it meets the aim.
const STEPS: usize = 10;
/// A search ends once lambda is known within this factor.
const WIDTH: f64 = 1.005;
/// The widest bracket (a factor on lambda) in which a search interpolates rather than bisects.
const INTERPOLATE_WITHIN: f64 = 32.0;
/// The slope of the gap against ln lambda a search assumes until it has measured one: on photos
/// the pieces go about as lambda^-1/2 (the coins at 100^2 to 1000^2 cells: 0.45 to 0.85).
const PRIOR_SLOPE: f64 = 0.5;
/// Lower prices tried from the found tiling to spend what is left of a piece budget, when the
/// search ends further than [`TOL`] below it (small grids, where the pieces move in steps).
const POLISH: [f64; 3] = [0.98, 0.96, 0.93];
/// How close to its bound a budgeted tiling ends: the pieces (or the error) within 0.3% below it.
const TOL: f64 = 0.003;
/// Rounds of dynamic generation.
const DYNAMIC_ROUNDS: usize = 3;
/// Rounds of refitting the combined tiles to their pieces at most (see [`super::refit`]) after
/// the final search.
const REFIT_ROUNDS: usize = 4;
/// Rounds of refitting before the second search (the final rounds follow it).
const REFIT_ROUNDS_BEFORE: usize = 2;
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
    // The warm start: the psi pipeline's tiling for the same aim, with its dynamic tiles (matched
    // to the classes by screening, as the rounds' below are).
    let psi_opts = MultiScaleOptions {
        strategy: Strategy::Optimize,
        max_types: None,
        class_match: ClassMatch::Screened,
        ..opts.clone()
    };
    let warm = match aim {
        Aim::Lambda(_) => tile_at(set, map, mapping, &psi_opts, scorer, opts.psi),
        Aim::Pieces(p) => search_psi_steps(set, map, mapping, &psi_opts, scorer, PsiTarget::Pieces(p), WARM_STEPS),
        Aim::Error(e) => search_psi_steps(set, map, mapping, &psi_opts, scorer, PsiTarget::Error(e), WARM_STEPS),
    };
    search.go_on()?;
    let mut with_warm = set.clone();
    with_warm.combined.extend(dynamic_tiles(set, &warm.plan));
    let base = Engine::new(with_warm.clone(), &pad, Allowed::all(&with_warm), &opts.sizes);
    let start = base.state_of(&warm.plan);
    let (engine, state, lambda, mu, dynamic) = match aim {
        Aim::Lambda(l) => {
            let l = l as f32;
            let mut s = start.clone();
            let unsettled = base.descend_from(&mut s, l, &opts.stop, base.all_unsettled(), Strips::On);
            let (engine, s, dynamic, unsettled) = search.with_dynamic(base, s, l, unsettled);
            let (engine, s, mu, unsettled) = search.within_types(engine, s, l, unsettled);
            let keep = |_: &Engine, _: &State, _: &State| true;
            let (engine, s) = search.refitted(engine, s, l, &keep, REFIT_ROUNDS, unsettled);
            (engine, s, l, mu, dynamic)
        }
        Aim::Pieces(p) => {
            let gap = |e: &Engine, s: &State| (s.pieces_count(e.pad) as f64 / p as f64).ln();
            let (engine, s, l, mu, dynamic) =
                search.budgeted(base, &start, &gap, Direction::Down).ok_or_else(|| search.missed_pieces(p, p_min))?;
            let (l, s) = search.polish(&engine, (l, s), &gap);
            let less_error = |e: &Engine, next: &State, s: &State| gap(e, next) <= 0.0 && e.error(next) <= e.error(s);
            let unsettled = engine.all_unsettled();
            let (engine, s) = search.refitted(engine, s, l, &less_error, REFIT_ROUNDS, unsettled);
            (engine, s, l, mu, dynamic)
        }
        Aim::Error(bound) => {
            let gap = |e: &Engine, s: &State| (search.error_of(e, s).max(1e-12) / bound).ln();
            let (engine, s, l, mu, dynamic) = search.budgeted(base, &start, &gap, Direction::Up).ok_or_else(|| {
                Error::Budget(format!("no tiling found reaches error {bound}: the elementary tiles alone miss it"))
            })?;
            let fewer_pieces = |e: &Engine, next: &State, s: &State| {
                gap(e, next) <= 0.0 && next.pieces_count(e.pad) <= s.pieces_count(e.pad)
            };
            let unsettled = engine.all_unsettled();
            let (engine, s) = search.refitted(engine, s, l, &fewer_pieces, REFIT_ROUNDS, unsettled);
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

/// How far a tiling is from an aim: ln(value / bound) for the pieces or the error, so the aim is
/// met exactly when it is at most 0, and a relative miss reads the same at every size.
type Gap<'g> = &'g dyn Fn(&Engine, &State) -> f64;

/// Whether a refit round's descended tiling (second) replaces the one before it (third), both
/// under the refitted tiles (see [`Search::refitted`]).
type Keep<'k> = &'k dyn Fn(&Engine, &State, &State) -> bool;

/// Whether a budget is met at high lambda (pieces: search down for the least error) or at low
/// lambda (an error bound: search up for the fewest pieces).
#[derive(Clone, Copy, PartialEq)]
enum Direction {
    Down,
    Up,
}

impl Direction {
    /// The sign of the gap's slope against ln lambda: the pieces fall as lambda rises, the error
    /// rises.
    fn slope_sign(self) -> f64 {
        match self {
            Direction::Down => -1.0,
            Direction::Up => 1.0,
        }
    }
}

/// Where a lambda search starts: the warm start (the descents start from it when it meets the aim,
/// else from it descended at the range's easy end, the end that meets the aim), or a state
/// already descended at a lambda within the range.
enum Seed<'s> {
    From(&'s State),
    At(f32, State),
}

/// The best tiling a lambda search found that meets the aim, its price, and the slope of the gap
/// against ln lambda measured last (for the next search's first step).
struct Found {
    lambda: f32,
    state: State,
    slope: f64,
}

/// One end of a search's bracket on ln lambda, and the gap measured there (`None`: not tried).
#[derive(Clone, Copy)]
struct End {
    x: f64,
    gap: Option<f64>,
}

/// The next ln lambda a search tries between `good` (meets the aim) and `bad`: where the gap,
/// linear in ln lambda between the two, is `aim` (regula falsi), unless the bracket is wider than
/// a factor of [`INTERPOLATE_WITHIN`] (the pieces saturate towards its ends, far from linear);
/// from the one measured end along `slope`; else the midpoint. Kept within the middle 90% of the
/// bracket, so the bracket always shrinks.
fn next_probe(good: End, bad: End, slope: f64, aim: f64) -> f64 {
    let wide = (good.x - bad.x).abs() > INTERPOLATE_WITHIN.ln();
    let t = match (good.gap, bad.gap) {
        (Some(g), Some(b)) if b > g && !wide => (aim - g) / (b - g),
        (Some(g), None) => (aim - g) / slope / (bad.x - good.x),
        (None, Some(b)) => 1.0 - (aim - b) / slope / (good.x - bad.x),
        _ => 0.5,
    };
    good.x + (bad.x - good.x) * t.clamp(0.05, 0.95)
}

/// A lambda search in progress (see [`Search::search`]).
struct Bracket {
    good: End,
    bad: End,
    /// Which end the last step moved (`true`: the good one).
    kept: Option<bool>,
    /// The last ln lambda tried and its gap.
    tried: Option<(f64, f64)>,
    /// The gap's slope against ln lambda: the last measured, else the one the search was given.
    slope: f64,
    direction: Direction,
    /// The gap the probes aim at (see [`next_probe`]).
    aim: f64,
    best: Option<Best>,
    /// The last tiling that met the aim (the seed until one does): the next descent's start.
    last: State,
}

/// The best tiling a search has found that meets the aim, with its score (error or pieces).
struct Best {
    lambda: f32,
    score: f64,
    gap: f64,
    state: State,
}

impl Bracket {
    /// Records the tiling `s` descended at ln lambda `x`, with its gap and score.
    fn measure(&mut self, x: f64, gap: f64, s: State, score: f64) {
        if let Some((x0, g0)) = self.tried.filter(|&(x0, _)| x0 != x) {
            let k = (gap - g0) / (x - x0);
            if k.is_finite() && k * self.direction.slope_sign() > 0.0 {
                self.slope = k;
            }
        }
        self.tried = Some((x, gap));
        let fits = gap <= 0.0;
        // Illinois: the other end of one moved twice in a row has its gap halved, so the next
        // probe moves it too.
        if self.kept == Some(fits) {
            let (other, aim) = (if fits { &mut self.bad } else { &mut self.good }, self.aim);
            other.gap = other.gap.map(|g| aim + (g - aim) / 2.0);
        }
        self.kept = Some(fits);
        if fits {
            self.good = End { x, gap: Some(gap) };
            self.keep(x.exp() as f32, gap, s, score);
        } else {
            self.bad = End { x, gap: Some(gap) };
        }
    }

    /// Keeps a tiling that meets the aim: the best so far when it scores no worse, and the next
    /// descent's start.
    fn keep(&mut self, lambda: f32, gap: f64, s: State, score: f64) {
        if self.best.as_ref().is_none_or(|b| score <= b.score) {
            self.best = Some(Best { lambda, score, gap, state: s.clone() });
        }
        self.last = s;
    }
}

struct Search<'a> {
    map: &'a DensityMap,
    opts: &'a MultiScaleOptions,
    pad: &'a Padded,
}

impl Search<'_> {
    /// A search for lambda within `(lo, hi)` that meets the aim `gap` within `tol` below its bound:
    /// regula falsi on ln lambda (see [`next_probe`], Illinois-weighted when one end is kept twice),
    /// `steps` descents at most, ending early once the best tiling is within `tol` or the bracket
    /// within a factor of [`WIDTH`]; `slope` is the gap's slope assumed until one is measured. Each
    /// descent starts from the last tiling that met the aim (the nearest price tried that meets
    /// it), else from the seed. Returns the tiling that meets the aim with the least error
    /// (`Down`) or the fewest pieces (`Up`); `None` when none does.
    fn search(
        &self,
        engine: &Engine,
        seed: Seed,
        gap: Gap,
        direction: Direction,
        (lo, hi): (f64, f64),
        (steps, tol, slope): (usize, f64, f64),
    ) -> Option<Found> {
        let (easy, hard) = match direction {
            Direction::Down => (hi, lo),
            Direction::Up => (lo, hi),
        };
        let score = |s: &State| match direction {
            Direction::Down => engine.error(s),
            Direction::Up => s.pieces_count(engine.pad) as f64,
        };
        // The easy end, from the warm start, else (a piece budget) from the all-largest tiling in
        // one colour, which meets any budget of at least P_min at the highest price.
        let easy_end = |start: &State| -> Option<State> {
            let mut s = start.clone();
            engine.descend(&mut s, easy as f32, &self.opts.stop);
            if gap(engine, &s) > 0.0 && direction == Direction::Down {
                s = engine.best_uniform()?;
                engine.descend(&mut s, easy as f32, &self.opts.stop);
            }
            Some(s)
        };
        // A warm start that already meets the aim is where the descents start, and the easy end is
        // descended only when none of them meets it. The easy end, where the pieces (or the error)
        // saturate, says nothing of where the aim lies: it is kept as a start and a result, but
        // the probes are placed as if it were untried.
        let (at, first, fallback) = match seed {
            Seed::At(l, s) => (Some((l as f64).ln()), s, None),
            Seed::From(start) if gap(engine, start) <= 0.0 => (None, start.clone(), Some(start)),
            Seed::From(start) => (None, easy_end(start)?, None),
        };
        let mut b = Bracket {
            good: End { x: easy.ln(), gap: None },
            bad: End { x: hard.ln(), gap: None },
            kept: None,
            tried: None,
            slope,
            direction,
            aim: -tol / 2.0,
            best: None,
            last: first.clone(),
        };
        let (g, v) = (gap(engine, &first), score(&first));
        match at {
            Some(x) => b.measure(x, g, first, v),
            None if fallback.is_some() => {}
            None if g <= 0.0 => b.keep(easy as f32, g, first, v),
            None => return None,
        }
        for _ in (0..steps).take_while(|_| !self.opts.stop.requested()) {
            let close = b.best.as_ref().is_some_and(|best| best.gap >= -tol);
            if close || (b.good.x - b.bad.x).abs() <= WIDTH.ln() {
                break;
            }
            let x = next_probe(b.good, b.bad, b.slope, b.aim);
            let mut s = b.last.clone();
            engine.descend(&mut s, x.exp() as f32, &self.opts.stop);
            let (g, v) = (gap(engine, &s), score(&s));
            b.measure(x, g, s, v);
        }
        if let (None, Some(start)) = (&b.best, fallback) {
            let s = easy_end(start)?;
            let (g, v) = (gap(engine, &s), score(&s));
            if g <= 0.0 {
                b.keep(easy as f32, g, s, v);
            }
        }
        b.best.map(|best| Found { lambda: best.lambda, state: best.state, slope: b.slope })
    }

    /// The search for the aim `gap`: lambda over the whole range with the warm start's tiles;
    /// dynamic tiles generated, the type budget met and the combined tiles refitted at the lambda
    /// found; then lambda again with those tiles within a factor of 4 of it, from that tiling
    /// (else beyond, on the easy side, from the warm start). Returns (engine, state, lambda, mu,
    /// dynamic types).
    fn budgeted<'p>(
        &self,
        base: Engine<'p>,
        start: &State,
        gap: Gap,
        direction: Direction,
    ) -> Option<(Engine<'p>, State, f32, Option<f64>, usize)> {
        let whole = (LAMBDA_MIN, LAMBDA_MAX);
        let prior = PRIOR_SLOPE * direction.slope_sign();
        let first = self.search(&base, Seed::From(start), gap, direction, whole, (FIRST_STEPS, FIRST_TOL, prior))?;
        let l1 = first.lambda;
        let unsettled = base.all_unsettled();
        let (engine, s, dynamic, unsettled) = self.with_dynamic(base, first.state, l1, unsettled);
        let (engine, s, mu, unsettled) = self.within_types(engine, s, l1, unsettled);
        let keep = |e: &Engine, next: &State, _: &State| gap(e, next) <= 0.0;
        let (engine, s) = self.refitted(engine, s, l1, &keep, REFIT_ROUNDS_BEFORE, unsettled);
        let l = l1 as f64;
        let near = ((l / 4.0).max(LAMBDA_MIN), (l * 4.0).min(LAMBDA_MAX));
        let far = match direction {
            Direction::Down => (l * 4.0, LAMBDA_MAX),
            Direction::Up => (LAMBDA_MIN, l / 4.0),
        };
        let found = self
            .search(&engine, Seed::At(l1, s), gap, direction, near, (REFINE_STEPS, TOL, first.slope))
            .or_else(|| self.search(&engine, Seed::From(start), gap, direction, far, (STEPS, TOL, prior)))?;
        Some((engine, found.state, found.lambda, mu, dynamic))
    }

    /// Spends what a piece budget leaves when the search ended further than [`TOL`] below it:
    /// descents at slightly lower prices from the tiling found, each kept when it still fits with
    /// less error.
    fn polish(&self, engine: &Engine, (lambda, s): (f32, State), gap: Gap) -> (f32, State) {
        if gap(engine, &s) >= -TOL {
            return (lambda, s);
        }
        let mut best = (lambda, engine.error(&s), s);
        for f in POLISH.into_iter().take_while(|_| !self.opts.stop.requested()) {
            let l = (lambda as f64 * f) as f32;
            let mut next = best.2.clone();
            engine.descend(&mut next, l, &self.opts.stop);
            let e = engine.error(&next);
            if gap(engine, &next) <= 0.0 && e < best.1 {
                best = (l, e, next);
            }
        }
        (best.0, best.2)
    }

    /// Lloyd rounds ([`super::refit`]): the combined tiles in use refitted to their pieces, then a
    /// descent that reassigns the pieces, kept when `keep(engine, descended, before)` says so
    /// under the refitted tiles (else the refitted tiles alone, which lower the error with the
    /// same pieces): a budget's last rounds keep a tiling that still meets it and is better for
    /// it (less error within a piece budget, fewer pieces within an error bound), since a lower
    /// objective at the same price can trade error for pieces; until a round stops paying,
    /// `rounds` at most. `unsettled` marks the blocks of `s` that may not be settled under
    /// `engine` at `lambda` (see [`State::unsettled`]); a round's descent steps first only those
    /// and the blocks the refitted tiles could change.
    fn refitted<'p>(
        &self,
        mut engine: Engine<'p>,
        mut s: State,
        lambda: f32,
        keep: Keep,
        rounds: usize,
        mut unsettled: Vec<bool>,
    ) -> (Engine<'p>, State) {
        for _ in (0..rounds).take_while(|_| !self.opts.stop.requested()) {
            let fitted = refit(&engine, &s);
            if fitted.is_empty() {
                break;
            }
            let before = engine.objective(&s, lambda);
            let mut set = engine.set.clone();
            for (i, tile) in fitted {
                set.combined[i] = tile;
            }
            let refitted = Engine::new(set, engine.pad, engine.allowed.clone(), &self.opts.sizes);
            s.unsettled(&refitted.tables(), &refitted.changes_from(&engine), lambda, &mut unsettled);
            engine = refitted;
            let mut next = s.clone();
            let left = engine.descend_from(&mut next, lambda, &self.opts.stop, unsettled.clone(), Strips::Off);
            // A tiling not kept is the one before the descent, with the blocks marked before it.
            if keep(&engine, &next, &s) {
                (s, unsettled) = (next, left);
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
            Objective::Cell => engine.error(s) / (self.map.cols * self.map.rows) as f64,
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
    /// `opts.dynamic` groups per size, in [`DYNAMIC_ROUNDS`] rounds at most (each aims at what the
    /// tiles of the rounds before still leave); the state descends again after each, stepping first
    /// the blocks `unsettled` marks (see [`Self::refitted`]) and those the new tiles could
    /// change. Returns the tiles added and the blocks unsettled at the end.
    fn with_dynamic<'p>(
        &self,
        mut engine: Engine<'p>,
        mut s: State,
        lambda: f32,
        mut unsettled: Vec<bool>,
    ) -> (Engine<'p>, State, usize, Vec<bool>) {
        let mut added = 0;
        for _ in (0..DYNAMIC_ROUNDS).take_while(|_| !self.opts.stop.requested()) {
            let (e, next, n, left) = self.dynamic_round(engine, s.clone(), lambda, unsettled);
            // A round that leaves the tiling as it was ends them: the next would find the same
            // superpixels paying most, cluster them into the same proxies and generate the same
            // tiles again.
            let same = next.edges == s.edges && next.pieces == s.pieces;
            (engine, s, added, unsettled) = (e, next, added + n, left);
            if n == 0 || same {
                break;
            }
        }
        (engine, s, added, unsettled)
    }

    /// One round of [`Self::with_dynamic`].
    fn dynamic_round<'p>(
        &self,
        engine: Engine<'p>,
        mut s: State,
        lambda: f32,
        mut unsettled: Vec<bool>,
    ) -> (Engine<'p>, State, usize, Vec<bool>) {
        let mut new = self.round_tiles(&engine, &s, lambda);
        if new.is_empty() {
            return (engine, s, 0, unsettled);
        }
        // Ids after those of the warm start's dynamic tiles.
        let mut taken: std::collections::HashSet<String> = engine.set.combined.iter().map(|t| t.id.clone()).collect();
        for t in &mut new {
            t.id = super::free_dynamic_id(t.k, &mut taken);
        }
        let added = new.len();
        let (engine, changes) = engine.with_tiles(new, &self.opts.sizes);
        s.unsettled(&engine.tables(), &changes, lambda, &mut unsettled);
        let unsettled = engine.descend_from(&mut s, lambda, &self.opts.stop, unsettled, Strips::Off);
        (engine, s, added, unsettled)
    }

    /// The tiles a round of [`Self::with_dynamic`] generates for `s`: for each size, the upper
    /// half of the superpixels by what they pay, clustered, their proxies matched to the classes
    /// by screening ([`ClassMatch::Screened`]). They depend on the tiling and the elementary
    /// tiles alone, not on the combined tiles the engine has.
    fn round_tiles(&self, engine: &Engine, s: &State, lambda: f32) -> Vec<CombinedTile> {
        let (opts, pad) = (self.opts, self.pad);
        if opts.dynamic == 0 {
            return Vec::new();
        }
        let may =
            |x: usize, y: usize, k: usize| (y..y + k).all(|r| (x..x + k).all(|c| !pad.no_piece[r * pad.cols + c]));
        let params = DynamicParams {
            groups: opts.dynamic,
            generator: opts.generator,
            class_match: ClassMatch::Screened,
            seed: opts.seed,
            gradient_threshold: opts.score.gradient_threshold,
        };
        let mut new = Vec::new();
        for k in [4, 2].into_iter().filter(|&k| opts.sizes.contains(&k) && pad.block >= k) {
            // The superpixels that pay most: the upper half by error + lambda x (pieces - 1).
            let pay = engine.pay(s, k, lambda);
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
        new
    }

    /// Meets `opts.max_types` (see [`super::select`]): up to two rounds that count only the RES
    /// tiles in use, then, unless the types allowed already fit, one that counts them all, so that
    /// no later tiling with these tiles can exceed the budget.
    fn within_types<'p>(
        &self,
        mut engine: Engine<'p>,
        mut s: State,
        lambda: f32,
        mut unsettled: Vec<bool>,
    ) -> (Engine<'p>, State, Option<f64>, Vec<bool>) {
        let Some(budget) = self.opts.max_types else { return (engine, s, None, unsettled) };
        let mut mu = None;
        for strict in [false, false, true] {
            let (c, e) = select::used(&engine, &s);
            if c.len() + e.len() <= budget && (!strict || engine.allowed.count() <= budget) {
                continue;
            }
            // The all-largest tiling's pieces stay, so that P_min can always be met.
            let keep: Vec<usize> = engine.best_uniform().map_or(Vec::new(), |u| select::used(&engine, &u).0);
            let (allowed, worth) = select::within(&engine, &s, lambda, budget, strict, &keep);
            mu = Some(worth);
            let pad = engine.pad;
            engine = Engine::new(engine.set, pad, allowed, &self.opts.sizes);
            unsettled = engine.descend_from(&mut s, lambda, &self.opts.stop, engine.all_unsettled(), Strips::On);
        }
        (engine, s, mu, unsettled)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A round's tiles depend on the tiling alone: from the same tiling, an engine that has the
    /// round's tiles already generates them again. So a round that leaves the tiling as it was
    /// ends the rounds (see [`Search::with_dynamic`]).
    #[test]
    fn a_round_from_the_same_tiling_generates_the_same_tiles() {
        let set = super::super::rcs_set();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let map = super::super::smooth_map(&mut rng, 26, 22, (0.4, 0.3));
        let opts = MultiScaleOptions::default();
        let pad = Padded::new(&map, 4, None);
        let search = Search { map: &map, opts: &opts, pad: &pad };
        let engine = Engine::new(set.clone(), &pad, Allowed::all(&set), &opts.sizes);
        let mut s = engine.best_uniform().unwrap();
        engine.descend(&mut s, 0.02, &opts.stop);
        let tiles = search.round_tiles(&engine, &s, 0.02);
        assert!(tiles.iter().any(|t| t.k == 4) && tiles.iter().any(|t| t.k == 2), "{} tiles", tiles.len());
        let (more, _) = engine.with_tiles(tiles.clone(), &opts.sizes);
        assert_eq!(search.round_tiles(&more, &s, 0.02), tiles);
    }

    /// On a gap linear in ln lambda, every rule lands on the aim: regula falsi between two
    /// measured ends, and the step along the slope from either end alone; a bracket wider than
    /// [`INTERPOLATE_WITHIN`] is halved, and a probe never leaves the bracket's middle 90%.
    #[test]
    fn probes_interpolate_extrapolate_and_bisect() {
        let (aim, slope) = (-0.0015, -0.5);
        let gap = |x: f64| slope * (x - 1.0);
        let end = |x: f64, measured: bool| End { x, gap: measured.then(|| gap(x)) };
        for (good, bad) in
            [(end(2.0, true), end(-1.0, true)), (end(2.0, true), end(-1.0, false)), (end(2.0, false), end(-1.0, true))]
        {
            let x = next_probe(good, bad, slope, aim);
            assert!((gap(x) - aim).abs() < 1e-12, "{x}: gap {}", gap(x));
        }
        let (good, bad) = (End { x: 10f64.ln(), gap: Some(-0.47) }, End { x: 1e-4f64.ln(), gap: Some(1.44) });
        let mid = (good.x + bad.x) / 2.0;
        assert!((next_probe(good, bad, slope, aim) - mid).abs() < 1e-12);
        assert!((next_probe(End { gap: None, ..good }, End { gap: None, ..bad }, slope, aim) - mid).abs() < 1e-12);
        // The aim just inside the good end: the probe stops 5% of the bracket away from it.
        let (good, bad) = (End { x: 0.0, gap: Some(-0.001) }, End { x: -1.0, gap: Some(5.0) });
        assert!((next_probe(good, bad, slope, -0.0005) + 0.05).abs() < 1e-12);
    }
}

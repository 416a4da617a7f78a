//! One tiling as the viewer runs it: density map, tile set (built once per sizes and seed),
//! hierarchical tiling with a ranking cache, and the per-cell scene the views draw from.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use super::cache::CachingScorer;
use super::params::{Aim, Params};
use crate::Error;
use crate::density::{DensityMap, Field, Mapping, RangeMode, density_map};
use crate::export::{CellTiles, render_cells};
use crate::gpu::{CpuReason, DeviceChoice, GpuContext, Place};
use crate::plan::{Plan, cell_densities};
use crate::tileset::TileSet;
use crate::tileset::generate::Generator;
use crate::tiling::rd::{Aim as RdAim, tile_rd};
use crate::tiling::{LevelReport, MultiScaleOptions, PsiTarget, Stop, Tiled, search_psi, tile_at};

/// Stage name and time.
pub type Times = Vec<(&'static str, Duration)>;

/// What is tiled: an image's field (resampled at the panel's columns) or a fixed density map.
pub enum Input {
    Field(Field),
    Map(DensityMap, Mapping),
}

impl Input {
    /// Rows for `cols` columns (the field's aspect ratio, or the map's own grid).
    pub fn grid(&self, cols: usize) -> (usize, usize) {
        match self {
            Input::Field(f) => (cols, f.rows_for(cols)),
            Input::Map(m, _) => (m.cols, m.rows),
        }
    }
}

/// A plan and what the views and the hover read from it, per cell.
pub struct Scene {
    pub plan: Plan,
    pub tiles: CellTiles,
    /// Density of the tile covering each cell, row-major.
    pub densities: Vec<f64>,
    /// Index into `plan.placements` of the piece covering each cell.
    pub owner: Vec<u32>,
    /// Side of the piece covering each cell.
    pub size: Vec<u8>,
    /// The psi the plan was tiled at (None for a plan opened from a file).
    pub psi: Option<f64>,
    pub levels: Vec<LevelReport>,
}

impl Scene {
    /// The scene of a validated plan.
    pub fn new(plan: Plan, psi: Option<f64>, levels: Vec<LevelReport>) -> Result<Scene, Error> {
        let tiles = render_cells(&plan)?;
        let densities = cell_densities(&plan);
        let cols = plan.grid.cols;
        let mut owner = vec![u32::MAX; cols * plan.grid.rows];
        let mut size = vec![0u8; owner.len()];
        let index = plan.type_index();
        for (n, p) in plan.placements.iter().enumerate() {
            let k = plan.tile_types[index[p.type_id.as_str()]].size;
            for i in 0..k {
                for j in 0..k {
                    owner[(p.row + i) * cols + p.col + j] = n as u32;
                    size[(p.row + i) * cols + p.col + j] = k as u8;
                }
            }
        }
        Ok(Scene { plan, tiles, densities, owner, size, psi, levels })
    }

    pub fn cols(&self) -> usize {
        self.plan.grid.cols
    }

    pub fn rows(&self) -> usize {
        self.plan.grid.rows
    }
}

/// What a tile set is built for: the combined sizes and the seed.
type SetKey = (Vec<usize>, u64);

/// The default tile set with the RCS of the default sizes and seed, built once per process by
/// [`prebuild`]; `None` until that is called (or when the build failed: the tiling then builds
/// the set itself and reports why).
static PREBUILT: OnceLock<Option<(SetKey, TileSet)>> = OnceLock::new();
static PREBUILDING: AtomicBool = AtomicBool::new(false);

/// Starts building the tile set the first tiling with default parameters needs, on a thread of
/// its own, so that it overlaps the window's start (about 80-150 ms of the first preview).
pub fn prebuild() {
    PREBUILDING.store(true, Ordering::SeqCst);
    std::thread::spawn(|| {
        PREBUILT.get_or_init(build_default);
    });
}

fn build_default() -> Option<(SetKey, TileSet)> {
    let params = Params::default();
    let set = build_set(None, &params.sizes(), params.seed).ok()?;
    Some(((params.sizes(), params.seed), set))
}

/// `base` (else the default tile set) with the RCS of `sizes` for `seed`.
fn build_set(base: Option<&TileSet>, sizes: &[usize], seed: u64) -> Result<TileSet, Error> {
    let mut set = match base {
        Some(b) => b.clone(),
        None => TileSet::build(Default::default())?,
    };
    set.add_rcs(sizes, Generator::Exact, seed);
    Ok(set)
}

/// The prebuilt set, waiting for it when its build is under way; `None` when [`prebuild`] was
/// not called.
fn prebuilt() -> Option<&'static (SetKey, TileSet)> {
    if !PREBUILDING.load(Ordering::SeqCst) {
        return None;
    }
    PREBUILT.get_or_init(build_default).as_ref()
}

/// Tilings with everything that survives between them: tile sets and per-device scorers whose
/// ranking caches make a psi change cheap. Lives on one thread (scorers need not be `Send`).
#[derive(Default)]
pub struct Tiler {
    /// A tile set opened from a file, used instead of building the default one.
    pub base: Option<TileSet>,
    sets: HashMap<SetKey, Arc<TileSet>>,
    scorers: Vec<(DeviceChoice, CachingScorer, String)>,
    /// The window's device, for the GPU choice.
    gpu: Option<Arc<GpuContext>>,
}

impl Tiler {
    /// A tiler whose GPU choice runs on `gpu` (None: a device of its own, opened when chosen).
    pub fn new(gpu: Option<Arc<GpuContext>>) -> Tiler {
        Tiler { gpu, ..Tiler::default() }
    }

    /// Replaces the base tile set (the cached sets were built from the previous one).
    pub fn set_base(&mut self, set: Option<TileSet>) {
        self.base = set;
        self.sets.clear();
    }

    fn set(&mut self, sizes: &[usize], seed: u64) -> Result<Arc<TileSet>, Error> {
        let key = (sizes.to_vec(), seed);
        if let Some(s) = self.sets.get(&key) {
            return Ok(s.clone());
        }
        let set = match self.base.is_none().then(prebuilt).flatten() {
            Some((built, set)) if *built == key => set.clone(),
            _ => build_set(self.base.as_ref(), sizes, seed)?,
        };
        let set = Arc::new(set);
        self.sets.insert(key, set.clone());
        Ok(set)
    }

    /// The caching scorer for `device` and the line naming where matching runs.
    fn scorer(&mut self, device: DeviceChoice) -> Result<usize, Error> {
        if let Some(i) = self.scorers.iter().position(|(d, _, _)| *d == device) {
            return Ok(i);
        }
        let place = Place::choose(device, || match &self.gpu {
            Some(gpu) => Ok(gpu.clone()),
            None => GpuContext::request().map(Arc::new),
        })?;
        let inner = place.scorer();
        let line = match &place {
            Place::Gpu(gpu) => format!("matching on {}", gpu.describe()),
            Place::Cpu(CpuReason::Chosen) => format!("matching on {}", inner.name()),
            Place::Cpu(why) => format!("matching on {}: {why}", inner.name()),
        };
        self.scorers.push((device, CachingScorer::new(inner), line));
        Ok(self.scorers.len() - 1)
    }

    /// One line naming where matching ran for `device` (after a tiling on it).
    pub fn device_line(&self, device: DeviceChoice) -> Option<&str> {
        self.scorers.iter().find(|(d, _, _)| *d == device).map(|(_, _, l)| l.as_str())
    }

    /// Tiles `input` with `params`, at `cols` columns (the panel's, or fewer for a preview).
    pub fn tile(&mut self, input: &Input, params: &Params, cols: usize) -> Result<(Scene, Times), Error> {
        self.tile_until(input, params, cols, &Stop::default())
    }

    /// [`Self::tile`] that ends early with [`Error::Stopped`] once `stop` asks (the searches of the
    /// piece and error aims check it between their steps; see [`Stop`]).
    pub fn tile_until(
        &mut self,
        input: &Input,
        params: &Params,
        cols: usize,
        stop: &Stop,
    ) -> Result<(Scene, Times), Error> {
        let mut times = Times::new();
        let mut clock = Instant::now();
        let mut lap = |times: &mut Times, name| {
            times.push((name, clock.elapsed()));
            clock = Instant::now();
        };
        let opts = MultiScaleOptions { stop: stop.clone(), ..params.options() };
        let set = self.set(&opts.sizes, params.seed)?;
        lap(&mut times, "tile set");
        let (map, mapping) = match input {
            Input::Field(f) => {
                let (cols, rows) = input.grid(cols);
                let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
                (density_map(f, cols, rows, mapping), mapping)
            }
            Input::Map(m, mapping) => (m.clone(), *mapping),
        };
        lap(&mut times, "density map");
        let i = self.scorer(params.device)?;
        let scorer = &self.scorers[i].1;
        let tiled = match params.aim {
            Aim::Psi => tile_at(&set, &map, mapping, &opts, scorer, params.psi),
            // A piece budget: the rate-distortion tiler (issue 12), as `wangfab tile --target-pieces`.
            Aim::Pieces(n) => {
                let r = tile_rd(&set, &map, mapping, &opts, scorer, RdAim::Pieces(n))?;
                Tiled { psi: f64::NAN, plan: r.plan, levels: Vec::new() }
            }
            Aim::Error(e) => search_psi(&set, &map, mapping, &opts, scorer, PsiTarget::Error(e)),
        };
        if stop.requested() {
            return Err(Error::Stopped);
        }
        lap(&mut times, "tiling");
        let scene = Scene::new(tiled.plan, Some(tiled.psi).filter(|p| p.is_finite()), tiled.levels)?;
        lap(&mut times, "scene");
        Ok((scene, times))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The set built ahead is, to the last digit, the one a tiling with default parameters would
    /// build itself.
    #[test]
    fn the_prebuilt_tile_set_is_the_one_the_first_tiling_builds() {
        prebuild();
        let (key, set) = prebuilt().expect("the default set builds");
        let params = Params::default();
        assert_eq!(*key, (params.sizes(), params.seed));
        let mut fresh = TileSet::build(Default::default()).unwrap();
        fresh.add_rcs(&params.sizes(), Generator::Exact, params.seed);
        assert_eq!(format!("{set:?}"), format!("{fresh:?}"));
    }
}

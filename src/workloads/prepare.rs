//! A workload made ready to run on a place: its input built (untimed), a run that keeps its last
//! result, and a check of that result by definitions other than the code that made it: the
//! matching ranking against a full sort of Eq. 1 on sampled superpixels, the halftone's black
//! pixels against the tiles' areas, plans by [`validate`], a brick tiling rebuilt as a board of
//! hand-placed tiles (which checks every tile and edge), an export's files on disk.

use std::cell::RefCell;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::OnceLock;

use super::{SEED, Task, inputs};
use crate::brick::{Board, Cell, solve};
use crate::density::{Mapping, RangeMode};
use crate::export::fab::{ExportOptions, export};
use crate::export::line_bytes;
use crate::gpu::{GpuScorer, Place};
use crate::matching::error::{GRADIENT, UNIFORM, gradients, is_uniform, patch_error};
use crate::matching::{CpuScorer, Ranking, ScoreParams, Scorer};
use crate::plan::{Plan, validate};
use crate::tileset::TileSet;
use crate::tileset::generate::Generator;
use crate::tiling::{MultiScaleOptions, Strategy, single_scale_plan, tile_at, tile_single_scale};
use crate::{Error, Invalid};

/// A workload ready to run.
pub struct Prepared {
    run: Box<dyn FnMut() -> Result<(), Error>>,
    verify: Box<dyn Fn() -> Result<u64, Invalid>>,
    work: f64,
    /// A folder the workload writes into, removed with it.
    _scratch: Option<Scratch>,
}

impl Prepared {
    /// One run; its result replaces the last one.
    pub fn run(&mut self) -> Result<(), Error> {
        (self.run)()
    }

    /// Checks the last run's result; its digest (equal digests: byte-identical results).
    pub fn verify(&self) -> Result<u64, Invalid> {
        (self.verify)()
    }

    /// Units of work of one run (the task's unit).
    pub fn work(&self) -> f64 {
        self.work
    }
}

/// A temporary folder, removed on drop.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A run that keeps its last result (dropped before the next run, so that memory holds one) and
/// a check of it.
fn keeping<T: 'static>(
    mut run: impl FnMut() -> Result<T, Error> + 'static,
    verify: impl Fn(&T) -> Result<u64, Invalid> + 'static,
    work: f64,
) -> Prepared {
    let last: Rc<RefCell<Option<T>>> = Rc::default();
    let slot = last.clone();
    Prepared {
        run: Box::new(move || {
            slot.borrow_mut().take();
            let out = run()?;
            *slot.borrow_mut() = Some(out);
            Ok(())
        }),
        verify: Box::new(move || match &*last.borrow() {
            Some(out) => verify(out),
            None => Err(Invalid::from("the workload has not run")),
        }),
        work,
        _scratch: None,
    }
}

fn digest(value: &impl Hash) -> u64 {
    let mut h = DefaultHasher::new();
    value.hash(&mut h);
    h.finish()
}

/// The default tile set with its 2x2 and 4x4 representative combined sets, built once.
fn rcs_set() -> Result<&'static TileSet, Error> {
    static SET: OnceLock<TileSet> = OnceLock::new();
    if let Some(set) = SET.get() {
        return Ok(set);
    }
    let mut set = TileSet::build(Default::default())?;
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    Ok(SET.get_or_init(|| set))
}

fn linear(set: &TileSet) -> Mapping {
    Mapping { mode: RangeMode::Linear, range: set.params.density_range }
}

/// A plan that validates, digested.
fn checked_plan(plan: &Plan) -> Result<u64, Invalid> {
    validate(plan).map_err(|e| Invalid(format!("invalid plan: {e}")))?;
    Ok(digest(&plan.to_json()))
}

/// `task` ready to run at `place`; `scratch` is where an export writes (a fresh folder in it).
pub fn prepare(task: &Task, place: &Place, scratch: &Path) -> Result<Prepared, Error> {
    let work = task.work();
    Ok(match *task {
        Task::Matching { side, k, candidates } => {
            // Shared by the run and the check, not copied: a 16384^2 map is 512 MiB.
            let map = Rc::new(inputs::quantised_map(side * k, SEED));
            let cands = Rc::new(inputs::candidates(k, candidates, SEED + 1));
            let params = ScoreParams::default();
            let gpu = match place {
                Place::Gpu(gpu) => Some(GpuScorer::new(gpu.clone())),
                Place::Cpu(_) => None,
            };
            let (m, c) = (map.clone(), cands.clone());
            keeping(
                move || match &gpu {
                    Some(gpu) => gpu.try_rank(&m, &c, &params),
                    None => Ok(CpuScorer.rank(&m, &c, &params)),
                },
                move |ranking| check_ranking(ranking, &map, &cands, &params),
                work,
            )
        }
        Task::Halftone { cols, rows, px } => {
            let tiles = inputs::cell_tiles(cols, rows, SEED);
            let place = place.clone();
            let area = tiles.cells.iter().map(|&(g, _)| tiles.geometries[g as usize].density()).sum::<f64>()
                / tiles.cells.len() as f64;
            let stride = px * line_bytes(&tiles, px);
            let t = Rc::new(tiles);
            let mine = t.clone();
            keeping(
                move || {
                    let mut source = place.halftone(&mine, px)?;
                    let mut image = vec![0u8; stride * rows];
                    for (r, strip) in image.chunks_mut(stride).enumerate() {
                        source.strip(r, strip)?;
                    }
                    Ok(image)
                },
                move |image| check_halftone(image, &t, px, area),
                work,
            )
        }
        Task::MultiScale { side, dynamic } => {
            let set = rcs_set()?;
            let map = inputs::density_map(side, side, set.params.density_range, SEED);
            let defaults = MultiScaleOptions::default();
            let opts = MultiScaleOptions { dynamic: if dynamic { defaults.dynamic } else { 0 }, ..defaults };
            let scorer = place.scorer();
            keeping(
                move || Ok(tile_at(set, &map, linear(set), &opts, scorer.as_ref(), opts.psi).plan),
                checked_plan,
                work,
            )
        }
        Task::SingleScale { side } => {
            let set = Rc::new(TileSet::build(Default::default())?);
            let map = Rc::new(inputs::density_map(side, side, set.params.density_range, SEED));
            let (s, m) = (set.clone(), map.clone());
            keeping(
                move || Ok(tile_single_scale(&s, &m, Strategy::Optimize)),
                move |edges| checked_plan(&single_scale_plan(&set, &map, linear(&set), edges)),
                work,
            )
        }
        Task::Brick { side } => {
            let board = Rc::new(inputs::brick_board(side, SEED));
            let b = board.clone();
            keeping(
                move || solve(&b, 7).map_err(|e| Error::Param(format!("brick workload: {e}"))),
                move |tiled| check_brick(&board, tiled),
                work,
            )
        }
        Task::Export { cols, rows } => {
            let set = rcs_set()?;
            let map = inputs::density_map(cols, rows, set.params.density_range, SEED);
            let opts = MultiScaleOptions::default();
            let plan = tile_at(set, &map, linear(set), &opts, &CpuScorer, opts.psi).plan;
            let pieces = plan.placements.len() as f64;
            let dir = scratch.join(format!("wangfab-bench-export-{}", std::process::id()));
            let out = dir.clone();
            let fab = ExportOptions { stl: true, ..ExportOptions::DEFAULT };
            let mut p = keeping(move || export(&plan, &out, &fab), |report| check_files(&report.files), pieces);
            p._scratch = Some(Scratch(dir));
            p
        }
    })
}

/// Superpixels sampled for the ranking check.
const SAMPLED: usize = 64;

/// The ranking has its shape, and on sampled superpixels its kept entries are a full sort of
/// Eq. 1 ([`patch_error`]) over every candidate.
fn check_ranking(
    r: &Ranking,
    map: &crate::matching::QuantisedMap,
    cands: &crate::matching::Candidates,
    params: &ScoreParams,
) -> Result<u64, Invalid> {
    let k = cands.k;
    if (r.across, r.down, r.keep) != (map.cols / k, map.rows / k, params.keep) {
        return Err(format!("ranking of {} x {} superpixels keeping {}", r.across, r.down, r.keep).into());
    }
    let n = r.across * r.down;
    let mut patch = Vec::new();
    for s in (0..SAMPLED).map(|i| (i * 7919 + 13) * n / (SAMPLED * 7919 + 13)) {
        let (i, j) = (s % r.across, s / r.across);
        map.patch(i * k, j * k, k, &mut patch);
        let g = gradients(&patch, k);
        let w = if k == 1 || is_uniform(&g, k, params.gradient_threshold) { UNIFORM } else { GRADIENT };
        let mut all: Vec<(u32, u32)> = (0..cands.len())
            .map(|c| (patch_error(&patch, &g, cands.tile(c), &gradients(cands.tile(c), k), k, w), c as u32))
            .collect();
        all.sort();
        let kept: Vec<(u32, u32)> = r.of(i, j).collect();
        if kept[..] != all[..kept.len().min(all.len())] || kept.len() != r.keep.min(all.len()) {
            return Err(format!("superpixel ({i}, {j}): the ranking is not Eq. 1's order").into());
        }
    }
    Ok(digest(&r.entries))
}

/// The image has its size, and its black pixels are the tiles' black area within point
/// sampling's bound (a tenth of a pixel per cell side).
fn check_halftone(image: &[u8], tiles: &crate::export::CellTiles, px: usize, area: f64) -> Result<u64, Invalid> {
    let stride = line_bytes(tiles, px);
    if image.len() != stride * px * tiles.rows {
        return Err(format!("{} bytes for {} lines of {stride}", image.len(), px * tiles.rows).into());
    }
    let width = tiles.cols * px;
    let black: usize = image
        .chunks_exact(stride)
        .map(|line| (0..width).filter(|&x| line[x / 8] & (0x80 >> (x % 8)) == 0).count())
        .sum();
    let fraction = black as f64 / (width * px * tiles.rows) as f64;
    if (fraction - area).abs() > 0.02 + 2.0 / px as f64 {
        return Err(format!("{:.4} of the pixels black for tiles of {area:.4} black area", fraction).into());
    }
    Ok(digest(&image))
}

/// The tiled board keeps the input's holes and hand-placed tiles, leaves no cell free, and is a
/// valid board when every tile is given as hand-placed ([`Board::new`] checks that each is a
/// brick tile, that neighbours match and that the boundary colours hold).
fn check_brick(input: &Board, tiled: &Board) -> Result<u64, Invalid> {
    let (cols, rows) = (input.cols(), input.rows());
    let mut cells = Vec::with_capacity(cols * rows);
    for row in 0..rows {
        for col in 0..cols {
            let (before, after) = (input.cell(col, row), tiled.cell(col, row));
            match (before, after) {
                (Cell::Off, Cell::Off) | (Cell::Free, Cell::Placed(_)) => {}
                (Cell::Placed(a), Cell::Placed(b)) if a == b => {}
                _ => return Err(format!("cell ({col}, {row}) was {before:?} and is {after:?}").into()),
            }
            cells.push(after);
        }
    }
    Board::new(cols, rows, input.colors(), input.periodic(), &cells, input.boundary().to_vec())
        .map_err(|e| Invalid(format!("the tiling breaks a rule: {e}")))?;
    Ok(digest(&format!("{cells:?}")))
}

/// Every file exists and is not empty; digested by name and content.
fn check_files(files: &[PathBuf]) -> Result<u64, Invalid> {
    if files.is_empty() {
        return Err("no files written".into());
    }
    let mut h = DefaultHasher::new();
    for f in files {
        let bytes = std::fs::read(f).map_err(|e| Invalid(format!("{}: {e}", f.display())))?;
        if bytes.is_empty() {
            return Err(format!("{} is empty", f.display()).into());
        }
        (f.file_name(), bytes).hash(&mut h);
    }
    Ok(h.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::CpuReason;
    use crate::workloads::{Scope, workloads};

    /// Each check passes the workload's own result and refuses it changed in one place.
    #[test]
    fn the_checks_pass_right_results_and_refuse_wrong_ones() {
        let (map, cands, params) = (inputs::quantised_map(64, 1), inputs::candidates(2, 30, 2), ScoreParams::default());
        let mut ranking = CpuScorer.rank(&map, &cands, &params);
        assert!(check_ranking(&ranking, &map, &cands, &params).is_ok());
        let s = ranking.keep * (ranking.across * ranking.down / 2);
        ranking.entries.swap(s, s + 1);
        assert!(check_ranking(&ranking, &map, &cands, &params).is_err());

        let tiles = inputs::cell_tiles(6, 5, 3);
        let px = 32;
        let mut image = vec![0xffu8; px * line_bytes(&tiles, px) * tiles.rows];
        let mut source = crate::export::CpuStrips::new(&tiles, px);
        use crate::export::StripSource;
        for (r, strip) in image.chunks_mut(px * line_bytes(&tiles, px)).enumerate() {
            source.strip(r, strip).unwrap();
        }
        let area = tiles.cells.iter().map(|&(g, _)| tiles.geometries[g as usize].density()).sum::<f64>() / 30.0;
        assert!(check_halftone(&image, &tiles, px, area).is_ok());
        let third = image.len() / 3;
        image[..third].fill(0);
        assert!(check_halftone(&image, &tiles, px, area).is_err());

        let board = inputs::brick_board(32, 4);
        let tiled = solve(&board, 7).unwrap();
        assert!(check_brick(&board, &tiled).is_ok());
        let (cols, rows) = (board.cols(), board.rows());
        let mut cells: Vec<Cell> =
            (0..rows).flat_map(|r| (0..cols).map(move |c| (c, r))).map(|(c, r)| tiled.cell(c, r)).collect();
        let free = cells.iter().position(|c| matches!(c, Cell::Placed(_))).unwrap();
        cells[free] = Cell::Free;
        let broken = Board::new(cols, rows, 3, false, &cells, board.boundary().to_vec()).unwrap();
        assert!(check_brick(&board, &broken).is_err());
    }

    /// Every tiny workload prepares, runs and checks on the CPU.
    #[test]
    fn every_tiny_workload_runs_and_checks() {
        let dir = tempfile::tempdir().unwrap();
        for task in workloads(Scope::Tiny) {
            let mut p = prepare(&task, &Place::Cpu(CpuReason::Chosen), dir.path()).unwrap();
            assert!(p.verify().is_err(), "{}: nothing to check before a run", task.name());
            p.run().unwrap();
            let first = p.verify().unwrap_or_else(|e| panic!("{}: {e}", task.name()));
            p.run().unwrap();
            assert_eq!(p.verify(), Ok(first), "{}: the same result twice", task.name());
        }
    }
}

//! The multi-scale tiler (section 5.1) gives byte-identical plans whether `GpuScorer` or
//! `CpuScorer` ranks the candidates, for every development image at 100 columns; the GPU path
//! runs on a device the test opened itself (a host application's), as is the rate-distortion
//! tiler.

mod common;
mod gpu_common;

use common::{IMAGES, image_map, linear};
use std::process::ExitCode;
use std::sync::Arc;

use wangfab::gpu::{GpuContext, GpuScorer};
use wangfab::matching::{Candidates, CpuScorer, QuantisedMap, Ranking, ScoreParams, Scorer};
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::rd::{Aim, tile_rd};
use wangfab::tiling::{MultiScaleOptions, tile_at};

/// The GPU scorer without its fall-back to the CPU, so that a device failure fails the test.
struct Strict(GpuScorer);

impl Scorer for Strict {
    fn name(&self) -> String {
        self.0.name()
    }

    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking {
        self.0.try_rank(map, cands, params).expect("GPU ranking")
    }
}

fn main() -> ExitCode {
    gpu_common::run(vec![
        ("plans_are_identical_on_both_devices", plans_are_identical_on_both_devices),
        ("rate_distortion_plans_are_identical_on_both_devices", rate_distortion_plans_are_identical_on_both_devices),
    ])
}

fn tile_set() -> TileSet {
    common::rcs_set(TileSetParams::default(), &[4, 2])
}

fn plans_are_identical_on_both_devices(gpu: &Arc<GpuContext>) {
    let set = tile_set();
    let scorer = Strict(GpuScorer::new(gpu.clone()));
    let opts = MultiScaleOptions::default();
    for name in IMAGES {
        let map = image_map(&set, name, 100);
        let on_cpu = tile_at(&set, &map, linear(&set), &opts, &CpuScorer, opts.psi).plan.to_json();
        let on_gpu = tile_at(&set, &map, linear(&set), &opts, &scorer, opts.psi).plan.to_json();
        assert!(on_cpu == on_gpu, "{name}: the plans differ");
    }
}

/// The default engine with a piece budget, on two images at 60 columns: same plan on both.
fn rate_distortion_plans_are_identical_on_both_devices(gpu: &Arc<GpuContext>) {
    let set = tile_set();
    let scorer = Strict(GpuScorer::new(gpu.clone()));
    let opts = MultiScaleOptions::default();
    for name in &IMAGES[..2] {
        let map = image_map(&set, name, 60);
        let aim = Aim::Pieces(900);
        let on_cpu = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, aim).unwrap().plan;
        let on_gpu = tile_rd(&set, &map, linear(&set), &opts, &scorer, aim).unwrap().plan;
        let pieces = on_cpu.stats.pieces["total"];
        assert!(pieces <= 900, "{name}: {pieces} pieces");
        assert!(on_cpu.to_json() == on_gpu.to_json(), "{name}: the plans differ");
    }
}

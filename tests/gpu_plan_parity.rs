//! The multi-scale tiler (section 5.1) gives byte-identical plans whether `GpuScorer` or
//! `CpuScorer` ranks the candidates, for every development image at 100 columns.

mod common;
mod gpu_common;

use common::{IMAGES, image_map, linear};
use gpu_common::gpu;
use wangfab::gpu::GpuScorer;
use wangfab::matching::{Candidates, CpuScorer, QuantisedMap, Ranking, ScoreParams, Scorer};
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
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

#[test]
fn plans_are_identical_on_both_devices() {
    let Some(_) = gpu() else { return };
    let mut set = TileSet::build(TileSetParams::default()).unwrap();
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    let scorer = Strict(GpuScorer::new().unwrap());
    let opts = MultiScaleOptions::default();
    for name in IMAGES {
        let map = image_map(&set, name, 100);
        let on_cpu = tile_at(&set, &map, linear(&set), &opts, &CpuScorer, opts.psi).plan.to_json();
        let on_gpu = tile_at(&set, &map, linear(&set), &opts, &scorer, opts.psi).plan.to_json();
        assert!(on_cpu == on_gpu, "{name}: the plans differ");
    }
}

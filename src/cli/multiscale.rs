//! Options of the hierarchical tiling shared by `tile` and `sweep`.

use std::path::{Path, PathBuf};

use super::choices::{ObjectiveArg, OrderArg};
use super::tileset::TileSetOpts;
use wangfab::density::{DensityMap, LoadOptions, density_map, load_field};
use wangfab::limits::number;
use wangfab::matching::ScoreParams;
use wangfab::plan::{DEFAULT_SIGMA, MAX_SIGMA};
use wangfab::tileset::ClassMatch;
use wangfab::tiling::{MultiScaleOptions, Strategy};

/// The tiling engine: the rate-distortion tiler, or the psi pipeline with the global optimiser or
/// as in the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// Minimise cell error + lambda x pieces (issue 12); budgets by searching lambda.
    Rd,
    /// The psi pipeline, large tiles best-error-first, free unit edges by the global optimiser.
    Optimize,
    /// The paper's psi pipeline: large tiles in raster order, elementary tiles by scanline.
    #[value(alias = "scanline")]
    Paper,
}

#[derive(clap::Args)]
pub struct MultiScaleArgs {
    /// Tiling engine [default: rd, or optimize when --psi is given].
    #[arg(long, value_enum)]
    pub strategy: Option<Engine>,
    /// Visiting order of the large-tile levels (`--strategy paper` always uses raster).
    #[arg(long, value_enum, default_value_t = OrderArg::BestFirst)]
    pub order: OrderArg,
    /// Dynamic tile generation: clusters (new types) per level; 0 turns it off.
    #[arg(long, default_value_t = 8)]
    pub dynamic: usize,
    /// Budget on distinct tile types in the plan, all sizes together (elementary variants, 2x2,
    /// 4x4, dynamic); with --target-pieces, also chooses the variants per class.
    #[arg(long)]
    pub max_types: Option<usize>,
    /// Saliency mask (any image, same framing as the input): dark cells get 1x1 tiles only.
    #[arg(long)]
    pub keep_fine: Option<PathBuf>,
    /// Smaller psi on high-gradient (salient) superpixels.
    #[arg(long)]
    pub adaptive_psi: bool,
    /// Mean gradient magnitude below which a superpixel is uniform (weight set 0.2/0.6/0.2).
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    pub gradient_threshold: f64,
    /// What the elementary level minimises: the cell error or the perceived (Gaussian-filtered)
    /// error.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Cell)]
    pub objective: ObjectiveArg,
    /// The perceived error's Gaussian, in cells (reported in the stats under either objective).
    #[arg(long, default_value_t = DEFAULT_SIGMA, allow_negative_numbers = true)]
    pub sigma: f64,
}

impl Default for MultiScaleArgs {
    /// The library's defaults (for the bare `wangfab` run).
    fn default() -> Self {
        let o = MultiScaleOptions::default();
        MultiScaleArgs {
            strategy: None,
            order: o.order.into(),
            dynamic: o.dynamic,
            max_types: o.max_types,
            keep_fine: None,
            adaptive_psi: o.adaptive_psi,
            gradient_threshold: o.score.gradient_threshold,
            objective: o.objective.into(),
            sigma: o.sigma,
        }
    }
}

impl MultiScaleArgs {
    /// The engine asked for: `--strategy`, else the psi pipeline when a psi is given, else rd.
    pub fn engine(&self, psi: Option<f64>) -> Engine {
        self.strategy.unwrap_or(if psi.is_some() { Engine::Optimize } else { Engine::Rd })
    }

    /// Library options for a `cols x rows` grid at threshold `psi`.
    pub fn options(
        &self,
        tileset: &TileSetOpts,
        psi: f64,
        cols: usize,
        rows: usize,
    ) -> anyhow::Result<MultiScaleOptions> {
        let unit = |name: &str, v: f64| {
            if v.is_finite() && (0.0..=1.0).contains(&v) {
                Ok(v)
            } else {
                Err(anyhow::anyhow!("--{name} {} must be a number in [0, 1]", number(v)))
            }
        };
        if !(self.sigma.is_finite() && (0.0..=MAX_SIGMA).contains(&self.sigma)) {
            anyhow::bail!("--sigma {} must be a number of cells in [0, {MAX_SIGMA}]", number(self.sigma));
        }
        let keep_fine = match &self.keep_fine {
            Some(path) => Some(fine_mask(path, cols, rows)?),
            None => None,
        };
        Ok(MultiScaleOptions {
            sizes: tileset.sizes()?,
            psi: unit("psi", psi)?,
            strategy: match self.strategy {
                Some(Engine::Paper) => Strategy::Paper,
                _ => Strategy::Optimize,
            },
            order: self.order.into(),
            dynamic: self.dynamic,
            max_types: self.max_types,
            keep_fine,
            adaptive_psi: self.adaptive_psi,
            score: ScoreParams {
                gradient_threshold: unit("gradient-threshold", self.gradient_threshold)?,
                ..ScoreParams::default()
            },
            generator: tileset.generator.into(),
            class_match: ClassMatch::Generated,
            seed: tileset.seed,
            objective: self.objective.into(),
            sigma: self.sigma,
            stop: Default::default(),
        })
    }
}

/// Cells whose area-averaged darkness in the mask exceeds one half.
fn fine_mask(path: &Path, cols: usize, rows: usize) -> anyhow::Result<Vec<bool>> {
    let field = load_field(path, LoadOptions::default())?;
    let mapping = wangfab::density::Mapping { mode: wangfab::density::RangeMode::Clamp, range: (0.0, 1.0) };
    let map: DensityMap = density_map(&field, cols, rows, mapping);
    Ok(map.density.iter().map(|&d| d > 0.5).collect())
}

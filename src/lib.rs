//! wangfab: fabricable multi-scale Wang-tile halftones and brick Wang tilings.
//!
//! The crate follows the two papers it implements:
//! - Liu, Li, Lu, Deussen, Tu, *Fabricable Multi-Scale Wang Tiles*: the parametric elementary tile
//!   ([`tile`], section 4.1), the representative elementary set ([`tileset`], section 4.2), the
//!   Hungarian matching ([`matching`]), density maps ([`density`]), tilings ([`tiling`]), the plan
//!   ([`plan`]) and its renderings ([`export`]).
//! - Derouet-Jourdan, Kaji, Mizoguchi, *A linear algorithm for Brick Wang tiling* ([`brick`]).
//!
//! The edge-field solvers that both tiling and tile-set training use are in [`edgefield`]; the GPU
//! kernels, on a device the caller hands over or one of their own, in [`gpu`]. The command line
//! (`src/cli`, the `cli` feature) and the viewer (the `viewer` feature) are built on this API;
//! `examples/halftone.rs` runs the whole flow: image, plan, halftone, cut files.
//!
//! A plan of elementary tiles for a ramp of densities:
//!
//! ```
//! use wangfab::density::{DensityMap, Mapping, RangeMode};
//! use wangfab::matching::CpuScorer;
//! use wangfab::plan::validate;
//! use wangfab::tileset::{TileSet, TileSetParams};
//! use wangfab::tiling::{MultiScaleOptions, tile_at};
//!
//! let set = TileSet::build(TileSetParams::default())?;
//! // 16 x 8 cells, dark on the right.
//! let ramp = (0..128).map(|i| 0.2 + 0.6 * (i % 16) as f32 / 15.0).collect();
//! let map = DensityMap::new(16, 8, ramp);
//! let mapping = Mapping { mode: RangeMode::Clamp, range: set.params.density_range };
//! let opts = MultiScaleOptions { sizes: vec![1], ..MultiScaleOptions::default() };
//! let plan = tile_at(&set, &map, mapping, &opts, &CpuScorer, opts.psi).plan;
//! validate(&plan)?;
//! assert_eq!(plan.stats.pieces["total"], 128);
//! assert!(plan.stats.mean_error < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod brick;
pub mod density;
pub mod edgefield;
pub mod export;
pub mod gpu;
pub mod input;
pub mod limits;
pub mod matching;
pub mod plan;
pub mod tile;
pub mod tileset;
pub mod tiling;
#[cfg(feature = "viewer")]
pub mod viewer;
pub mod workloads;

use std::path::PathBuf;

/// Folds a message of several lines (a parser's, a decoder's) into one, as every [`Error`] is.
pub fn one_line(message: &str) -> String {
    message.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ")
}

/// A value that breaks a rule of the model (a plan, a tile geometry, a tile set's or a profile's
/// parameters, a memory size): one line saying which rule.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Invalid(pub String);

impl From<String> for Invalid {
    fn from(why: String) -> Invalid {
        Invalid(why)
    }
}

impl From<&str> for Invalid {
    fn from(why: &str) -> Invalid {
        Invalid(why.to_string())
    }
}

/// Errors the library reports; each displays as one line naming the input and the problem.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that cannot be used as input.
    #[error("{}: {why}", path.display())]
    Input { path: PathBuf, why: String },
    /// A file or folder that cannot be written.
    #[error("{}: cannot write: {why}", path.display())]
    Output { path: PathBuf, why: String },
    /// A parameter outside its range.
    #[error("{0}")]
    Param(String),
    /// A budget (pieces, types, error) that no tiling found meets; says the least that can be met.
    #[error("{0}")]
    Budget(String),
    /// A value that breaks a rule of the model.
    #[error(transparent)]
    Invalid(#[from] Invalid),
    /// The GPU path failed (no adapter, a device error, a request beyond its limits).
    #[error(transparent)]
    Gpu(#[from] gpu::GpuError),
    /// The caller asked the tiling to stop (see [`tiling::Stop`]).
    #[error("stopped before it finished")]
    Stopped,
}

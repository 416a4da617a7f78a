//! The GPU compute path: WGSL kernels on wgpu for the heavy, regular work of wangfab, each with a
//! CPU twin that gives the same result (the vello pattern: one shader in `shaders/`, one
//! dispatch file here, one parity test in `tests/gpu_*.rs`). The trait and the CPU twin live in
//! the domain module, the GPU implementation here; `kernels.rs` lists every kernel with the Rust
//! mirror of its uniform struct, which a naga test checks:
//!
//! | kernel | shader | trait | dispatch | CPU twin |
//! | --- | --- | --- | --- | --- |
//! | matching error, Eq. 1-4, top-`keep` per superpixel (section 5.1) | `match_error.wgsl` | [`Scorer`] | [`GpuScorer`] | [`CpuScorer`] |
//! | halftone strips of a plan | `render.wgsl` | [`StripSource`] | [`GpuHalftone`] | [`CpuStrips`] |
//! | black coverage per k x k sub-cell (section 4.1) | `rasterize.wgsl` | [`Coverage`] | [`GpuRasterizer`] | [`CpuCoverage`] |
//! | a buffer copy, the bound of `wangfab bench` | `copy.wgsl` | - | [`copy_bandwidth`], [`copy_on_gpu`] | `memcpy` ([`host_copy_bandwidth`](crate::workloads::host_copy_bandwidth)) |
//!
//! Every kernel runs on a [`GpuContext`] that the caller builds from its own `wgpu::Device` and
//! `Queue` ([`GpuContext::new`], as the viewer does with its window's device) or opens on the
//! machine's best adapter ([`GpuContext::request`]). [`Place::choose`] turns a [`DeviceChoice`]
//! into where the kernels run, and builds each one there.

mod bandwidth;
mod context;
mod error;
mod kernels;
mod match_error;
mod rasterize;
mod render;

use std::sync::Arc;

pub use bandwidth::{copy_bandwidth, copy_on_gpu};
pub use context::GpuContext;
pub use error::GpuError;
pub use match_error::{CHUNK_BYTES, GpuScorer, MAX_KEEP, candidate_words, uniform_limit};
pub use rasterize::GpuRasterizer;
pub use render::{BATCH_BYTES, GpuHalftone, MAX_PX, write_halftone_on};

use crate::Error;
use crate::export::{CellTiles, CpuStrips, StripSource};
use crate::matching::{CpuScorer, Scorer};
use crate::tile::{Coverage, CpuCoverage};

/// Where the kernels should run.
///
/// `Auto` takes a hardware GPU when there is one. On a machine without one it takes the CPU path
/// for every kernel, because on a 2-core machine `benches/gpu.rs` measured the CPU path faster
/// than lavapipe (llvmpipe, LLVM 15, 256-bit) for each of them: matching 8-30x (e.g. 512^2 cells,
/// k = 4: 3.0e8 against 1.3e7 evaluations/s), rasterisation 1.4x (4100 against 2900 tiles/s at
/// 256 x 256 samples), halftone strips 17x (940 against 56 megapixels/s).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DeviceChoice {
    /// A hardware GPU when there is one, the CPU path otherwise.
    #[default]
    Auto,
    /// The GPU adapter, a software one (lavapipe) included; an error when there is none.
    Gpu,
    /// The CPU path (rayon).
    Cpu,
}

/// Why the kernels run on the CPU.
#[derive(Clone, Debug)]
pub enum CpuReason {
    /// The caller asked for the CPU.
    Chosen,
    /// There is no usable adapter.
    NoAdapter(GpuError),
    /// The only adapter is a software one, slower here than the CPU path.
    Software { adapter: String },
}

impl std::fmt::Display for CpuReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CpuReason::Chosen => write!(f, "chosen"),
            CpuReason::NoAdapter(e) => write!(f, "{e}"),
            CpuReason::Software { adapter } => {
                write!(f, "faster here than the software adapter {adapter} (benches/gpu.rs)")
            }
        }
    }
}

/// Where the kernels run: a GPU context, or the CPU path and why.
#[derive(Clone)]
pub enum Place {
    Gpu(Arc<GpuContext>),
    Cpu(CpuReason),
}

impl Place {
    /// Where `choice` runs the kernels; `gpu` opens (or hands over) the context and is called
    /// unless `choice` is the CPU. `Gpu` without a context is an error.
    pub fn choose(
        choice: DeviceChoice,
        gpu: impl FnOnce() -> Result<Arc<GpuContext>, GpuError>,
    ) -> Result<Place, GpuError> {
        Ok(match choice {
            DeviceChoice::Cpu => Place::Cpu(CpuReason::Chosen),
            DeviceChoice::Gpu => Place::Gpu(gpu()?),
            DeviceChoice::Auto => match gpu() {
                Err(e) => Place::Cpu(CpuReason::NoAdapter(e)),
                Ok(gpu) if gpu.is_software() => Place::Cpu(CpuReason::Software { adapter: gpu.info.name.clone() }),
                Ok(gpu) => Place::Gpu(gpu),
            },
        })
    }

    /// The adapter's description, or "CPU".
    pub fn name(&self) -> String {
        match self {
            Place::Gpu(gpu) => gpu.describe(),
            Place::Cpu(_) => "CPU".into(),
        }
    }

    /// The matching kernel (section 5.1) here.
    pub fn scorer(&self) -> Box<dyn Scorer> {
        match self {
            Place::Gpu(gpu) => Box::new(GpuScorer::new(gpu.clone())),
            Place::Cpu(_) => Box::new(CpuScorer),
        }
    }

    /// The tile rasteriser (section 4.1) here.
    pub fn rasterizer(&self) -> Box<dyn Coverage> {
        match self {
            Place::Gpu(gpu) => Box::new(GpuRasterizer::new(gpu.clone())),
            Place::Cpu(_) => Box::new(CpuCoverage),
        }
    }

    /// The halftone renderer of `tiles` at `px` pixels per cell here.
    pub fn halftone<'a>(&self, tiles: &'a CellTiles, px: usize) -> Result<Box<dyn StripSource + 'a>, Error> {
        Ok(match self {
            Place::Gpu(gpu) => Box::new(GpuHalftone::new(gpu.clone(), tiles, px)?),
            Place::Cpu(_) => Box::new(CpuStrips::new(tiles, px)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_choice_never_opens_a_device() {
        let place = Place::choose(DeviceChoice::Cpu, || panic!("opened a device")).unwrap();
        assert!(matches!(place, Place::Cpu(CpuReason::Chosen)));
        assert_eq!(place.scorer().name(), CpuScorer.name());
    }

    #[test]
    fn auto_without_an_adapter_takes_the_cpu_and_says_why_and_gpu_fails() {
        let place = Place::choose(DeviceChoice::Auto, || Err(GpuError::NoAdapter)).unwrap();
        assert!(matches!(place, Place::Cpu(CpuReason::NoAdapter(GpuError::NoAdapter))), "{}", place.name());
        assert!(matches!(Place::choose(DeviceChoice::Gpu, || Err(GpuError::NoAdapter)), Err(GpuError::NoAdapter)));
    }
}

//! The GPU compute path: WGSL kernels on wgpu for the heavy, regular work of wangfab, each with a
//! CPU twin that gives the same result (the vello pattern: one shader in `shaders/`, one
//! dispatch file here, one parity test in `tests/gpu_*.rs`):
//!
//! | kernel | shader | dispatch | CPU reference |
//! | --- | --- | --- | --- |
//! | matching error, Eq. 1-4, top-`keep` per superpixel (section 5.1) | `match_error.wgsl` | [`GpuScorer`] | [`CpuScorer`] |
//! | halftone strips of a plan | `render.wgsl` | [`GpuHalftone`] | [`CpuHalftone`](crate::export::CpuHalftone) |
//! | black coverage per k x k sub-cell of candidate tiles (section 4.1) | `rasterize.wgsl` | [`GpuRasterizer`] | [`CpuCoverage`] |
//!
//! Everything runs on one shared [`GpuContext`]. [`DeviceChoice`] is the `--device` option; the
//! `select_*` functions turn it into an implementation and one line saying which one and why.

mod context;
mod match_error;
mod rasterize;
mod render;
#[cfg(test)]
mod shaders;

pub use context::GpuContext;
pub use match_error::{CHUNK_BYTES, GpuScorer, MAX_KEEP, candidate_words, uniform_limit};
pub use rasterize::{Coverage, CpuCoverage, GpuRasterizer, MAX_SAMPLES, MAX_SUBCELLS, cell_counts};
pub use render::{BATCH_BYTES, CpuStrips, GpuHalftone, MAX_PX, StripSource, select_halftone, write_halftone_on};

use crate::Error;
use crate::matching::{CpuScorer, Scorer};

/// Where the kernels run (`--device`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DeviceChoice {
    /// A hardware GPU when there is one; otherwise, per kernel, whichever of lavapipe and the CPU
    /// path measured faster on a 2-core machine (see [`Kernel::lavapipe_wins`]).
    #[default]
    Auto,
    /// The GPU adapter (lavapipe counts); an error when there is none.
    Gpu,
    /// The CPU path (rayon).
    Cpu,
}

/// The kernels, for [`DeviceChoice::Auto`]'s decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Matching,
    Rasterize,
    Render,
}

impl Kernel {
    fn label(self) -> &'static str {
        match self {
            Kernel::Matching => "matching",
            Kernel::Rasterize => "rasterisation",
            Kernel::Render => "halftone",
        }
    }

    /// Whether lavapipe beats the CPU path for this kernel on a machine without a GPU
    /// (`benches/gpu.rs`, 2 cores).
    pub fn lavapipe_wins(self) -> bool {
        match self {
            Kernel::Matching => false,
            Kernel::Rasterize => true,
            Kernel::Render => true,
        }
    }
}

/// Where a kernel runs.
enum Place {
    Gpu(&'static GpuContext),
    /// The CPU path, and why.
    Cpu(String),
}

/// Where `kernel` runs for `choice`; `Gpu` without an adapter is an error.
fn decide(choice: DeviceChoice, kernel: Kernel) -> Result<Place, Error> {
    Ok(match choice {
        DeviceChoice::Cpu => Place::Cpu("--device cpu".into()),
        DeviceChoice::Gpu => Place::Gpu(GpuContext::get()?),
        DeviceChoice::Auto => match GpuContext::get() {
            Err(e) => Place::Cpu(e.to_string()),
            Ok(gpu) if gpu.is_software() && !kernel.lavapipe_wins() => {
                Place::Cpu(format!("faster here than the software adapter {}", gpu.info.name))
            }
            Ok(gpu) => Place::Gpu(gpu),
        },
    })
}

/// One line naming where `kernel` runs.
fn line(kernel: Kernel, on: &str, why: Option<&str>) -> String {
    match why {
        Some(why) => format!("{} on {on}: {why}", kernel.label()),
        None => format!("{} on {on}", kernel.label()),
    }
}

/// The scorer for `choice` and one line naming the adapter or the CPU path (and why).
pub fn select_scorer(choice: DeviceChoice) -> Result<(Box<dyn Scorer>, String), Error> {
    Ok(match decide(choice, Kernel::Matching)? {
        Place::Gpu(gpu) => (Box::new(GpuScorer::new()?), line(Kernel::Matching, &gpu.describe(), None)),
        Place::Cpu(why) => (Box::new(CpuScorer), line(Kernel::Matching, &CpuScorer.name(), Some(&why))),
    })
}

/// The tile rasteriser for `choice` and one line naming the adapter or the CPU path (and why).
pub fn select_rasterizer(choice: DeviceChoice) -> Result<(Box<dyn Coverage>, String), Error> {
    Ok(match decide(choice, Kernel::Rasterize)? {
        Place::Gpu(gpu) => (Box::new(GpuRasterizer::new()?), line(Kernel::Rasterize, &gpu.describe(), None)),
        Place::Cpu(why) => (Box::new(CpuCoverage), line(Kernel::Rasterize, &CpuCoverage.name(), Some(&why))),
    })
}

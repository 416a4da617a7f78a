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
///
/// `Auto` takes a hardware GPU when there is one. On a machine without one it takes the CPU path
/// for every kernel, because on a 2-core machine `benches/gpu.rs` measured the CPU path faster
/// than lavapipe (llvmpipe, LLVM 15, 256-bit) for each of them: matching 8-30x (e.g. 512^2 cells,
/// k = 4: 3.0e8 against 1.3e7 evaluations/s), rasterisation 1.4x (4100 against 2900 tiles/s at
/// 256 x 256 samples), halftone strips 17x (940 against 56 megapixels/s).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DeviceChoice {
    /// A hardware GPU when there is one, the CPU path otherwise.
    #[default]
    Auto,
    /// The GPU adapter, a software one (lavapipe) included; an error when there is none.
    Gpu,
    /// The CPU path (rayon).
    Cpu,
}

/// Where a kernel runs.
enum Place {
    Gpu(&'static GpuContext),
    /// The CPU path, and why.
    Cpu(String),
}

/// Where a kernel runs for `choice`; `Gpu` without an adapter is an error.
fn decide(choice: DeviceChoice) -> Result<Place, Error> {
    Ok(match choice {
        DeviceChoice::Cpu => Place::Cpu("--device cpu".into()),
        DeviceChoice::Gpu => Place::Gpu(GpuContext::get()?),
        DeviceChoice::Auto => match GpuContext::get() {
            Err(e) => Place::Cpu(e.to_string()),
            Ok(gpu) if gpu.is_software() => Place::Cpu(format!(
                "faster here than the software adapter {} (benches/gpu.rs); --device gpu to use it",
                gpu.info.name
            )),
            Ok(gpu) => Place::Gpu(gpu),
        },
    })
}

/// One line naming where `kernel` runs, and why when it is the CPU.
fn line(kernel: &str, on: &str, why: Option<&str>) -> String {
    match why {
        Some(why) => format!("{kernel} on {on}: {why}"),
        None => format!("{kernel} on {on}"),
    }
}

/// The scorer for `choice` and one line naming the adapter or the CPU path (and why).
pub fn select_scorer(choice: DeviceChoice) -> Result<(Box<dyn Scorer>, String), Error> {
    Ok(match decide(choice)? {
        Place::Gpu(gpu) => (Box::new(GpuScorer::new()?), line("matching", &gpu.describe(), None)),
        Place::Cpu(why) => (Box::new(CpuScorer), line("matching", &CpuScorer.name(), Some(&why))),
    })
}

/// The tile rasteriser for `choice` and one line naming the adapter or the CPU path (and why).
pub fn select_rasterizer(choice: DeviceChoice) -> Result<(Box<dyn Coverage>, String), Error> {
    Ok(match decide(choice)? {
        Place::Gpu(gpu) => (Box::new(GpuRasterizer::new()?), line("rasterisation", &gpu.describe(), None)),
        Place::Cpu(why) => (Box::new(CpuCoverage), line("rasterisation", &CpuCoverage.name(), Some(&why))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_choice_names_the_cpu_path_and_why() {
        let (scorer, line) = select_scorer(DeviceChoice::Cpu).unwrap();
        assert_eq!(line, format!("matching on {}: --device cpu", scorer.name()));
        let (_, line) = select_rasterizer(DeviceChoice::Cpu).unwrap();
        assert!(line.starts_with("rasterisation on CPU") && line.ends_with("--device cpu"), "{line}");
    }
}

//! `--device`: the CLI's argument type, the process's one GPU context (opened on first use and
//! shared by every kernel of a run), and the line naming where each kernel runs.

use std::sync::{Arc, OnceLock};

use super::choices::DeviceArg;
use wangfab::gpu::{CpuReason, GpuContext, GpuError, Place};
use wangfab::matching::{CpuScorer, Scorer};

static SHARED: OnceLock<Result<Arc<GpuContext>, GpuError>> = OnceLock::new();

/// The process's GPU context, opened on the first call.
fn shared() -> Result<Arc<GpuContext>, GpuError> {
    SHARED.get_or_init(|| GpuContext::request().map(Arc::new)).clone()
}

/// Where `arg` runs the kernels.
pub fn place(arg: DeviceArg) -> Result<Place, GpuError> {
    Place::choose(arg.into(), shared)
}

/// One line naming where `kernel` runs (`cpu` names the CPU path), and why when it is the CPU.
pub fn line(kernel: &str, cpu: &str, place: &Place) -> String {
    match place {
        Place::Gpu(gpu) => format!("{kernel} on {}", gpu.describe()),
        Place::Cpu(CpuReason::Chosen) => format!("{kernel} on {cpu}: --device cpu"),
        Place::Cpu(why @ CpuReason::Software { .. }) => format!("{kernel} on {cpu}: {why}; --device gpu to use it"),
        Place::Cpu(why) => format!("{kernel} on {cpu}: {why}"),
    }
}

/// The matching kernel for `arg` and the line naming where it runs.
pub fn scorer(arg: DeviceArg) -> Result<(Box<dyn Scorer>, String), GpuError> {
    let place = place(arg)?;
    Ok((place.scorer(), line("matching", &CpuScorer.name(), &place)))
}

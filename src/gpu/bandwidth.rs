//! Dispatch of `shaders/copy.wgsl`: a buffer copied by a compute kernel, the memory bandwidth the
//! kernels themselves see, which the limit column of `wangfab bench` divides by on the GPU. Its
//! CPU twin is a `memcpy` ([`crate::workloads::host_copy_bandwidth`]).

use std::time::Instant;

use bytemuck::{Pod, Zeroable};

use super::GpuError;
use super::context::GpuContext;
use super::kernels::Kernel;
#[cfg(test)]
use super::kernels::layout;
use crate::Error;

/// `shaders/copy.wgsl`.
pub(super) const KERNEL: Kernel = Kernel {
    file: "copy.wgsl",
    source: include_str!("../../shaders/copy.wgsl"),
    #[cfg(test)]
    params: layout!("Params", CopyParams { words, groups_x, pad0, pad1 }),
    #[cfg(test)]
    constants: &[("WG", WG as u32)],
};

/// Invocations per workgroup (`WG` in the shader).
const WG: usize = 256;

/// The shader's `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CopyParams {
    words: u32,
    groups_x: u32,
    pad0: u32,
    pad1: u32,
}

/// The copy kernel bound to a source and a new destination buffer of `bytes` each (a multiple of
/// 16).
struct Copier {
    dst: wgpu::Buffer,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    groups: (u32, u32),
}

impl Copier {
    fn new(gpu: &GpuContext, src: wgpu::Buffer, bytes: u64) -> Result<Copier, Error> {
        let words = (bytes / 16) as usize;
        let groups = words.div_ceil(WG);
        let groups_x = groups.min(gpu.max_groups() as usize);
        let groups_y = groups.div_ceil(groups_x.max(1));
        if groups_y > gpu.max_groups() as usize {
            return Err(gpu.too_large(format!("a copy of {bytes} bytes")).into());
        }
        let params = CopyParams { words: words as u32, groups_x: groups_x as u32, pad0: 0, pad1: 0 };
        let uniform = gpu.uniform("copy params", &params);
        let dst = gpu.buffer("copy destination", bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let pipeline = KERNEL.pipeline(gpu, "copy", &[])?;
        let bind = gpu.bind(&pipeline, &[&uniform, &src, &dst]);
        Ok(Copier { dst, pipeline, bind, groups: (groups_x as u32, groups_y as u32) })
    }

    /// Submits `times` copies and waits for them.
    fn run(&self, gpu: &GpuContext, times: usize) -> Result<(), GpuError> {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        for _ in 0..times {
            gpu.dispatch(&mut encoder, &self.pipeline, &self.bind, self.groups);
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.wait()
    }
}

/// `data` (a multiple of 16 bytes) copied on the GPU by the kernel and read back: what the
/// parity test compares with the input.
pub fn copy_on_gpu(gpu: &GpuContext, data: &[u8]) -> Result<Vec<u8>, Error> {
    if !data.len().is_multiple_of(16) || data.len() as u64 > gpu.max_binding(u64::MAX) {
        return Err(Error::Param(format!("a copy of {} bytes: need a multiple of 16 within one binding", data.len())));
    }
    if data.is_empty() {
        return Ok(Vec::new());
    }
    gpu.job(|gpu| {
        let copier = Copier::new(gpu, gpu.storage("copy source", data), data.len() as u64)?;
        let bytes = data.len() as u64;
        let readback = gpu.buffer("readback", bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        gpu.dispatch(&mut encoder, &copier.pipeline, &copier.bind, copier.groups);
        Ok(gpu.finish_and_read(encoder, &copier.dst, &readback, bytes, |b| b.to_vec())?)
    })
}

/// Bytes per second that the copy kernel moves (read plus write) on buffers of `bytes` (capped
/// by one binding): the best of five submissions of eight copies each, after one untimed.
pub fn copy_bandwidth(gpu: &GpuContext, bytes: u64) -> Result<f64, Error> {
    let bytes = bytes.min(gpu.max_binding(u64::MAX)) / 16 * 16;
    gpu.job(|gpu| {
        let src = gpu.buffer("copy source", bytes, wgpu::BufferUsages::STORAGE);
        let copier = Copier::new(gpu, src, bytes)?;
        copier.run(gpu, 1)?;
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let start = Instant::now();
            copier.run(gpu, 8)?;
            best = best.min(start.elapsed().as_secs_f64());
        }
        Ok(2.0 * 8.0 * bytes as f64 / best.max(1e-9))
    })
}

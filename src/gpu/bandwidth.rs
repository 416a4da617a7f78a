//! The device's copy bandwidth (a buffer-to-buffer copy on its queue), the bound that the limit
//! column of `wangfab bench` divides by for the GPU kernels.

use std::time::Instant;

use super::{GpuContext, GpuError};

/// Bytes per second that a copy of `bytes` (capped by the device's buffer limit) between two
/// device buffers moves (read plus write): the best of five submissions of eight copies each.
pub fn copy_bandwidth(gpu: &GpuContext, bytes: u64) -> Result<f64, GpuError> {
    let bytes = bytes.min(gpu.limits.max_buffer_size).max(4) / 4 * 4;
    let usage = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    let src = gpu.buffer("copy source", bytes, usage);
    let dst = gpu.buffer("copy destination", bytes, usage);
    let wait = || {
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Readback { adapter: gpu.info.name.clone(), why: e.to_string() })
    };
    let submit = |copies: usize| {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        for _ in 0..copies {
            encoder.copy_buffer_to_buffer(&src, 0, &dst, 0, bytes);
        }
        gpu.queue.submit([encoder.finish()]);
        wait()
    };
    submit(1)?;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        submit(8)?;
        best = best.min(start.elapsed().as_secs_f64());
    }
    Ok(2.0 * 8.0 * bytes as f64 / best.max(1e-9))
}

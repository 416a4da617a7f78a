//! The wgpu device the kernels run on: a caller's device and queue (as vello's
//! `Renderer::new(&Device, ..)` and the wgpu examples' `execute_gpu_inner(device, queue)` take
//! them), or one opened on the machine's most suitable adapter; shader modules and compute
//! pipelines built once per device and cached; buffer helpers that respect the device's limits.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard, mpsc};

use wgpu::util::DeviceExt;

use super::GpuError;
use crate::Error;

/// A pipeline's key: shader, entry point and its override constants.
type PipelineKey = (&'static str, &'static str, Vec<u32>);

/// A device and its queue, shared by every kernel built on it (wrap it in an `Arc`).
pub struct GpuContext {
    pub info: wgpu::AdapterInfo,
    /// The limits the device was created with (`Device::limits`): every kernel sizes its buffers
    /// and dispatches by them.
    pub limits: wgpu::Limits,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    modules: Mutex<HashMap<&'static str, wgpu::ShaderModule>>,
    pipelines: Mutex<HashMap<PipelineKey, wgpu::ComputePipeline>>,
    /// Serialises jobs: wgpu's error scopes are per thread, and one job at a time keeps each
    /// scope's errors its own.
    job: Mutex<()>,
}

/// How suitable an adapter is: hardware first, lavapipe-like software last.
fn preference(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

impl GpuContext {
    /// The kernels on a caller's device (a window's, a host application's): its limits are read
    /// from the device, and its uncaptured-error handler is left as the caller set it.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> GpuContext {
        GpuContext {
            info,
            limits: device.limits(),
            device,
            queue,
            modules: Mutex::default(),
            pipelines: Mutex::default(),
            job: Mutex::new(()),
        }
    }

    /// Opens a device of its own on the machine's most suitable adapter (hardware first,
    /// software rasterisers last), with the adapter's full limits; blocks until it is open.
    pub fn request() -> Result<GpuContext, GpuError> {
        pollster::block_on(Self::request_async())
    }

    async fn request_async() -> Result<GpuContext, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
        // Stable: among equally suitable adapters the first enumerated wins.
        adapters.sort_by_key(|a| preference(a.get_info().device_type));
        let adapter = adapters.into_iter().next().ok_or(GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("wangfab"),
                required_features: wgpu::Features::empty(),
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| GpuError::Device { adapter: info.name.clone(), why: e.to_string() })?;
        // Errors are captured by the scopes of `job`; anything else is reported, never a panic.
        device.on_uncaptured_error(Arc::new(|e| eprintln!("wangfab: GPU error outside a job: {e}")));
        Ok(GpuContext::new(device, queue, info))
    }

    /// Whether the adapter is a software rasteriser (lavapipe, WARP, SwiftShader).
    pub fn is_software(&self) -> bool {
        matches!(self.info.device_type, wgpu::DeviceType::Cpu | wgpu::DeviceType::Other)
    }

    /// One line naming the adapter, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, software)".
    pub fn describe(&self) -> String {
        let kind = if self.is_software() { ", software" } else { "" };
        format!("{} ({:?}{kind})", self.info.name, self.info.backend)
    }

    /// Largest buffer a kernel binds as storage, at most `cap` bytes, a multiple of 16.
    pub fn max_binding(&self, cap: u64) -> u64 {
        self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size).min(cap) & !15
    }

    /// Largest workgroup count of one dispatch dimension.
    pub fn max_groups(&self) -> u32 {
        self.limits.max_compute_workgroups_per_dimension
    }

    /// Runs one GPU job: alone among this context's jobs, with validation and out-of-memory
    /// errors turned into [`GpuError`]s.
    pub fn job<T>(&self, f: impl FnOnce(&Self) -> Result<T, Error>) -> Result<T, Error> {
        let _alone = lock(&self.job);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f(self);
        let invalid = pollster::block_on(validation.pop());
        let exhausted = pollster::block_on(oom.pop());
        match (invalid, exhausted) {
            (Some(e), _) => Err(GpuError::Validation { adapter: self.info.name.clone(), why: e.to_string() }.into()),
            (None, Some(e)) => {
                Err(GpuError::OutOfMemory { adapter: self.info.name.clone(), why: e.to_string() }.into())
            }
            (None, None) => out,
        }
    }

    /// The compute pipeline of `entry` in `shader`, with its pipeline-overridable constants set to
    /// `constants`; built on first use, and cached once it is valid.
    pub fn pipeline(
        &self,
        shader: &'static str,
        source: &'static str,
        entry: &'static str,
        constants: &[(&'static str, u32)],
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let mut pipelines = lock(&self.pipelines);
        let key = (shader, entry, constants.iter().map(|c| c.1).collect::<Vec<_>>());
        if let Some(p) = pipelines.get(&key) {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = lock(&self.modules)
            .entry(shader)
            .or_insert_with(|| {
                self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(shader),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                })
            })
            .clone();
        let constants: Vec<(&str, f64)> = constants.iter().map(|&(name, v)| (name, v as f64)).collect();
        let p = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: None,
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                zero_initialize_workgroup_memory: true,
            },
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { adapter: self.info.name.clone(), why: e.to_string() });
        }
        pipelines.insert(key, p.clone());
        Ok(p)
    }

    /// A storage buffer holding `data` (at least 4 bytes: empty bindings are not allowed).
    pub fn storage(&self, label: &str, data: &[u8]) -> wgpu::Buffer {
        let pad = [0u8; 4];
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: if data.is_empty() { &pad } else { data },
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        })
    }

    /// An uninitialised buffer of `size` bytes (rounded up to 16).
    pub fn buffer(&self, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(16).next_multiple_of(16),
            usage,
            mapped_at_creation: false,
        })
    }

    /// A uniform buffer holding one parameter struct.
    pub fn uniform<P: bytemuck::Pod>(&self, label: &str, params: &P) -> wgpu::Buffer {
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        })
    }

    /// Bind group 0 of `pipeline`: binding `i` is `buffers[i]`, whole.
    pub fn bind(&self, pipeline: &wgpu::ComputePipeline, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        })
    }

    /// Records one dispatch of `groups` workgroups (each at most [`Self::max_groups`]).
    pub fn dispatch(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        bind: &wgpu::BindGroup,
        groups: (u32, u32),
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups.0, groups.1, 1);
    }

    /// Submits `encoder` after copying the first `bytes` of `src` into `readback` (a MAP_READ
    /// buffer), waits, and hands the bytes to `read`.
    pub fn finish_and_read<T>(
        &self,
        mut encoder: wgpu::CommandEncoder,
        src: &wgpu::Buffer,
        readback: &wgpu::Buffer,
        bytes: u64,
        read: impl FnOnce(&[u8]) -> T,
    ) -> Result<T, GpuError> {
        let bytes = bytes.next_multiple_of(4);
        if bytes == 0 {
            self.queue.submit([encoder.finish()]);
            return Ok(read(&[]));
        }
        encoder.copy_buffer_to_buffer(src, 0, readback, 0, bytes);
        self.queue.submit([encoder.finish()]);
        let (tx, rx) = mpsc::channel();
        readback.map_async(wgpu::MapMode::Read, ..bytes, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv().map_err(|e| self.fail(e))?.map_err(|e| self.fail(e))?;
        let out = {
            let view = readback.get_mapped_range(..bytes).map_err(|e| self.fail(e))?;
            read(&view)
        };
        readback.unmap();
        Ok(out)
    }

    /// Waits until the device has finished all work submitted.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely()).map(|_| ()).map_err(|e| self.fail(e))
    }

    fn fail(&self, e: impl std::fmt::Display) -> GpuError {
        GpuError::Readback { adapter: self.info.name.clone(), why: e.to_string() }
    }

    /// A request that does not fit this device's limits.
    pub fn too_large(&self, what: String) -> GpuError {
        GpuError::Limit { adapter: self.info.name.clone(), what }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// The `u32` words of a read-back buffer (little-endian, as every wgpu backend stores them).
pub fn words(bytes: &[u8]) -> impl Iterator<Item = u32> + '_ {
    bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
}

//! Shared by the GPU tests: a wgpu device of the tests' own, opened with plain wgpu calls and the
//! default limits as a host application opens one (not through the library), handed to
//! [`GpuContext::new`]; and the harness (libtest-mimic) that runs them, which reports each test
//! ignored when there is no adapter, and failed under CI=true, where lavapipe must be installed.
#![allow(dead_code)]

use std::process::ExitCode;
use std::sync::{Arc, OnceLock};

use libtest_mimic::{Arguments, Trial};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::gpu::GpuContext;

/// A GPU test: its name and its body, run on the tests' device.
pub type GpuTest = (&'static str, fn(&Arc<GpuContext>));

fn open() -> Result<GpuContext, String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .map_err(|e| e.to_string())?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
        .map_err(|e| format!("{}: {e}", adapter.get_info().name))?;
    Ok(GpuContext::new(device, queue, adapter.get_info()))
}

/// The tests' device, opened once per test binary, or why there is none.
pub fn gpu() -> Result<Arc<GpuContext>, String> {
    static GPU: OnceLock<Result<Arc<GpuContext>, String>> = OnceLock::new();
    GPU.get_or_init(|| open().map(Arc::new)).clone()
}

/// Runs `tests` on the tests' device, under libtest's flags (filters, `--list`, `--ignored`).
pub fn run(tests: Vec<GpuTest>) -> ExitCode {
    let args = Arguments::from_args();
    let gpu = gpu();
    let ci = std::env::var("CI").as_deref() == Ok("true");
    if let Err(e) = &gpu {
        println!("no GPU adapter ({e}); for lavapipe: apt-get install -y mesa-vulkan-drivers libvulkan1");
    }
    let trials = tests
        .into_iter()
        .map(|(name, body)| {
            let ignored = gpu.is_err() && !ci;
            let gpu = gpu.clone();
            // Each test on a thread of its own, as libtest runs them (libtest-mimic reuses
            // threads, and egui_kittest keeps its snapshot results per thread).
            let trial = Trial::test(name, move || match gpu {
                Ok(gpu) => std::thread::spawn(move || body(&gpu)).join().map_err(|panic| {
                    let why = panic.downcast_ref::<String>().cloned();
                    why.or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default().into()
                }),
                Err(e) => Err(format!("no GPU adapter: {e}").into()),
            });
            trial.with_ignored_flag(ignored)
        })
        .collect();
    libtest_mimic::run(&args, trials).exit_code()
}

/// A seeded generator for large inputs, where proptest would be slow.
pub struct Mix(ChaCha8Rng);

impl Mix {
    pub fn new(seed: u64) -> Mix {
        Mix(ChaCha8Rng::seed_from_u64(seed))
    }

    pub fn draw(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// A quantised density; one in four draws is one of three levels, so that errors tie.
    pub fn density(&mut self) -> u16 {
        let r = self.draw();
        if r.is_multiple_of(4) { [0, 2048, 4095][(r >> 8) as usize % 3] } else { ((r >> 16) % 4096) as u16 }
    }
}

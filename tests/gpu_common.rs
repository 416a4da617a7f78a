//! Shared by the GPU tests: the adapter, or a skip (a failure in CI, where lavapipe must be
//! installed).
#![allow(dead_code)]

use wangfab::gpu::GpuContext;

/// The shared device; `None` (after one printed line) when there is none outside CI.
pub fn gpu() -> Option<&'static GpuContext> {
    match GpuContext::get() {
        Ok(gpu) => Some(gpu),
        Err(e) if std::env::var("CI").as_deref() == Ok("true") => {
            panic!(
                "no GPU adapter in CI ({e}): install lavapipe with apt-get install -y mesa-vulkan-drivers libvulkan1"
            )
        }
        Err(e) => {
            println!("skipping the GPU test: {e}");
            None
        }
    }
}

/// A deterministic generator (SplitMix64) for large inputs, where proptest would be slow.
pub struct Mix(pub u64);

impl Mix {
    pub fn draw(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A quantised density; one in four draws is one of three levels, so that errors tie.
    pub fn density(&mut self) -> u16 {
        let r = self.draw();
        if r.is_multiple_of(4) { [0, 2048, 4095][(r >> 8) as usize % 3] } else { ((r >> 16) % 4096) as u16 }
    }
}

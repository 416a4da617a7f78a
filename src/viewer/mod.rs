//! `wangfab view`: an egui window over the library (behind the `viewer` cargo feature).
//!
//! The window ([`app`]) posts tilings to a job thread ([`worker`]) that keeps tile sets and a
//! ranking cache ([`cache`]) between runs, so that a psi change re-ranks nothing and shows the new
//! halftone at once. The canvas ([`canvas`]) renders only the visible cells at screen resolution
//! ([`raster`]), crisp at every zoom; [`brick`] edits and solves brick boards live.

pub mod app;
pub mod brick;
pub mod browse;
pub mod cache;
pub mod canvas;
pub mod export;
pub mod hover;
pub mod params;
pub mod pipeline;
pub mod plot;
pub mod raster;
pub mod recent;
pub mod source;
pub mod stats;
pub mod views;
pub mod worker;

use std::sync::Arc;

pub use app::{Mode, Viewer, ViewerOptions};

use crate::gpu::GpuContext;

/// Opens the window and runs until it is closed.
pub fn run(options: ViewerOptions) -> Result<(), eframe::Error> {
    // The first tiling's tile set builds while the window opens.
    pipeline::prebuild();
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_title("wangfab").with_inner_size([1280.0, 800.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "wangfab",
        native,
        Box::new(|cc| {
            // The compute kernels run on the window's own device.
            let gpu = cc
                .wgpu_render_state
                .as_ref()
                .map(|rs| Arc::new(GpuContext::new(rs.device.clone(), rs.queue.clone(), rs.adapter.get_info())));
            // The window is cleared to the panel colour (see `Viewer`'s `clear_color`).
            Ok(Box::new(Viewer::new(ViewerOptions { gpu, cleared: true, ..options })))
        }),
    )
}

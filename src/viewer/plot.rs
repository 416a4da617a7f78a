//! The trade-off plot: mean error against pieces (and against types) over a psi sweep computed
//! in the background; clicking a point loads that tiling.

use std::sync::Arc;

use egui::Ui;
use egui_plot::{Legend, Plot, Points};

use super::pipeline::Scene;

/// The psi values of a sweep.
pub fn sweep_psis() -> Vec<f64> {
    (0..12).map(|i| 0.02 + 0.28 * i as f64 / 11.0).collect()
}

/// The points of the current sweep, lowest psi first.
#[derive(Default)]
pub struct Sweep {
    pub generation: u64,
    pub points: Vec<Arc<Scene>>,
    /// Every point was tiled (or the sweep stopped on an error).
    pub done: bool,
}

fn total(m: &crate::plan::SizeCounts) -> f64 {
    m.get("total").copied().unwrap_or(0) as f64
}

/// Shows the plot; returns the tiling whose point was clicked.
pub fn ui(ui: &mut Ui, sweep: &Sweep, expected: usize) -> Option<Arc<Scene>> {
    ui.label(format!("psi sweep: {} of {expected} tilings", sweep.points.len()));
    let pieces: Vec<[f64; 2]> =
        sweep.points.iter().map(|s| [total(&s.plan.stats.pieces), 100.0 * s.plan.stats.mean_error]).collect();
    let types: Vec<[f64; 2]> =
        sweep.points.iter().map(|s| [total(&s.plan.stats.types), 100.0 * s.plan.stats.mean_error]).collect();
    let response = Plot::new("tradeoff")
        .height(180.0)
        .legend(Legend::default())
        .x_axis_label("pieces / types")
        .y_axis_label("mean error %")
        .allow_drag(false)
        .allow_scroll(false)
        .show(ui, |p| {
            p.points(Points::new("error vs pieces", pieces.clone()).radius(4.0));
            p.points(Points::new("error vs types", types.clone()).radius(3.0));
            p.response().clicked().then(|| p.pointer_coordinate()).flatten()
        });
    let at = response.inner?;
    let bounds = response.transform.bounds();
    let (w, h) = (bounds.width().max(1e-9), bounds.height().max(1e-9));
    // The nearest point of either series, in plot-relative distance.
    let mut best: Option<(f64, usize)> = None;
    for series in [&pieces, &types] {
        for (i, q) in series.iter().enumerate() {
            let d = ((q[0] - at.x) / w).powi(2) + ((q[1] - at.y) / h).powi(2);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, i));
            }
        }
    }
    best.filter(|(d, _)| *d < 0.05 * 0.05).map(|(_, i)| sweep.points[i].clone())
}

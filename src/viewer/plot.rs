//! The trade-off plots: mean error against pieces, and mean error against types, each on its own
//! axes, over a psi sweep computed in the background. Hovering a point names its psi, pieces,
//! types and error; the tiling shown is marked; clicking a point loads that tiling.

use std::sync::Arc;

use egui::{Color32, Ui};
use egui_plot::{HoverPosition, MarkerShape, Plot, Points};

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

/// Height of each plot.
const HEIGHT: f32 = 130.0;

/// One line describing a tiling of the sweep.
pub fn describe(s: &Scene) -> String {
    let st = &s.plan.stats;
    let psi = s.psi.map_or("-".to_string(), |p| format!("{p:.3}"));
    format!(
        "psi {psi}: {} pieces, {} types, {:.2}% mean error",
        total(&st.pieces),
        total(&st.types),
        100.0 * st.mean_error
    )
}

/// Shows both plots (`current` marked); returns the tiling whose point was clicked.
pub fn ui(ui: &mut Ui, sweep: &Sweep, expected: usize, current: Option<&Scene>) -> Option<Arc<Scene>> {
    ui.label(format!("psi sweep: {} of {expected} tilings", sweep.points.len()));
    let error = |s: &Scene| 100.0 * s.plan.stats.mean_error;
    let mut picked = None;
    // Side by side, so that both fit beside the other controls in an 800-point window.
    let width = (ui.available_width() - ui.spacing().item_spacing.x) / 2.0;
    ui.horizontal(|ui| {
        for (name, axis, x) in [
            ("tradeoff-pieces", "pieces", (|s: &Scene| total(&s.plan.stats.pieces)) as fn(&Scene) -> f64),
            ("tradeoff-types", "types", |s: &Scene| total(&s.plan.stats.types)),
        ] {
            let series: Vec<[f64; 2]> = sweep.points.iter().map(|s| [x(s), error(s)]).collect();
            let scenes = sweep.points.clone();
            let response = Plot::new(name)
                .height(HEIGHT)
                .width(width)
                .x_axis_label(axis)
                .y_axis_label("mean error %")
                .allow_drag(false)
                .allow_scroll(false)
                .allow_zoom(false)
                .label_formatter(move |pos| match pos {
                    // The sweep's series (not the mark of the tiling shown) is named "error against ..".
                    HoverPosition::NearDataPoint { plot_name, index, .. } if plot_name.starts_with("error") => {
                        scenes.get(*index).map(|s| describe(s))
                    }
                    _ => None,
                })
                .show(ui, |p| {
                    p.points(Points::new(format!("error against {axis}"), series.clone()).radius(3.5));
                    if let Some(c) = current {
                        let at = vec![[x(c), error(c)]];
                        let mark = Points::new("shown", at).shape(MarkerShape::Circle).filled(false).radius(7.0);
                        p.points(mark.color(Color32::from_rgb(240, 80, 60)));
                    }
                    p.response().clicked().then(|| p.pointer_coordinate()).flatten()
                });
            if let Some(at) = response.inner {
                let bounds = response.transform.bounds();
                let (w, h) = (bounds.width().max(1e-9), bounds.height().max(1e-9));
                let d = |q: &[f64; 2]| ((q[0] - at.x) / w).powi(2) + ((q[1] - at.y) / h).powi(2);
                let best = series.iter().enumerate().min_by(|a, b| d(a.1).total_cmp(&d(b.1)));
                picked = best.filter(|(_, q)| d(q) < 0.05 * 0.05).map(|(i, _)| sweep.points[i].clone());
            }
        }
    });
    picked
}

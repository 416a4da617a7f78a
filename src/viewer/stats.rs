//! The statistics panel: the paper's Table 1 row of the current plan and the time of each stage
//! of the last run.

use egui::Ui;

use super::pipeline::{Scene, Times};
use crate::plan::SizeCounts;

fn of(m: &SizeCounts, k: &str) -> usize {
    m.get(k).copied().unwrap_or(0)
}

/// One line of the Table 1 row, e.g. for tests and the status line.
pub fn summary(scene: &Scene) -> String {
    let s = &scene.plan.stats;
    format!(
        "{} pieces, {} types, reduction {:.1}%, mean error {:.2}%, max error {:.2}%",
        of(&s.pieces, "total"),
        of(&s.types, "total"),
        100.0 * s.reduction,
        100.0 * s.mean_error,
        100.0 * s.max_error
    )
}

pub fn ui(ui: &mut Ui, scene: &Scene, times: &Times, device: &str) {
    let s = &scene.plan.stats;
    ui.label(format!("{} x {} cells", scene.cols(), scene.rows()));
    if let Some(psi) = scene.psi {
        ui.label(format!("psi {psi:.4}"));
    }
    egui::Grid::new("table1").num_columns(5).striped(true).show(ui, |ui| {
        for h in ["", "4x4", "2x2", "1x1", "total"] {
            ui.strong(h);
        }
        ui.end_row();
        for (name, m) in [("#types", &s.types), ("#pieces", &s.pieces)] {
            ui.label(name);
            for k in ["4", "2", "1", "total"] {
                ui.label(of(m, k).to_string());
            }
            ui.end_row();
        }
    });
    ui.label(format!("reduction {:.1}%", 100.0 * s.reduction));
    ui.label(format!("mean error {:.2}%", 100.0 * s.mean_error));
    ui.label(format!("max error {:.2}%", 100.0 * s.max_error));
    for l in scene.levels.iter().filter(|l| l.k > 1 && l.dynamic_types > 0) {
        ui.label(format!("level {0}x{0}: +{1} dynamic types", l.k, l.dynamic_types));
    }
    if !times.is_empty() {
        let total: f64 = times.iter().map(|(_, d)| d.as_secs_f64()).sum();
        egui::CollapsingHeader::new(format!("stages: {:.1} ms", total * 1e3)).id_salt("stage times").show(ui, |ui| {
            for (name, d) in times {
                ui.label(format!("{name}: {:.1} ms", d.as_secs_f64() * 1e3));
            }
        });
    }
    if !device.is_empty() {
        ui.small(device);
    }
}

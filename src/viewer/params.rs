//! The parameters panel: what `wangfab tile` takes on its command line, as widgets. Every number
//! can be dragged or typed (a slider's value field and drag values accept typed input).

use egui::Ui;

use crate::gpu::DeviceChoice;
use crate::matching::ScoreParams;
use crate::tiling::{MultiScaleOptions, PSI_MAX, Strategy};

/// How psi is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aim {
    /// The psi of the slider.
    Psi,
    /// The smallest psi with at most this many pieces (bisection).
    Pieces(usize),
    /// The largest psi with mean error at most this (bisection).
    Error(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub cols: usize,
    pub psi: f64,
    /// Sizes 2 and 4 on or off (1 is always used: level 1 completes a tiling).
    pub size2: bool,
    pub size4: bool,
    pub strategy: Strategy,
    pub dynamic: bool,
    pub dynamic_n: usize,
    pub aim: Aim,
    /// Gradient threshold that picks the weight set of a superpixel: at or below it the uniform
    /// set (0.2, 0.6, 0.2), above it the gradient set (0.4, 0.2, 0.4) (section 5.1.1).
    pub gradient_threshold: f64,
    pub seed: u64,
    pub device: DeviceChoice,
}

impl Default for Params {
    fn default() -> Self {
        let o = MultiScaleOptions::default();
        Params {
            cols: 60,
            psi: o.psi,
            size2: true,
            size4: true,
            strategy: o.strategy,
            dynamic: o.dynamic > 0,
            dynamic_n: o.dynamic.max(1),
            aim: Aim::Psi,
            gradient_threshold: o.score.gradient_threshold,
            seed: o.seed,
            device: DeviceChoice::Auto,
        }
    }
}

/// The most columns the viewer tiles (its plans stay interactive).
pub const MAX_COLS: usize = 2000;

impl Params {
    /// Tile sides, largest first, ending with 1.
    pub fn sizes(&self) -> Vec<usize> {
        let mut s = Vec::new();
        if self.size4 {
            s.push(4);
        }
        if self.size2 {
            s.push(2);
        }
        s.push(1);
        s
    }

    /// The library's options for these parameters (fields the viewer does not set keep their
    /// defaults).
    pub fn options(&self) -> MultiScaleOptions {
        MultiScaleOptions {
            sizes: self.sizes(),
            psi: self.psi,
            strategy: self.strategy,
            dynamic: if self.dynamic { self.dynamic_n } else { 0 },
            score: ScoreParams { gradient_threshold: self.gradient_threshold, ..ScoreParams::default() },
            seed: self.seed,
            ..Default::default()
        }
    }

    /// The panel; returns whether a parameter changed. `cols_fixed` greys out the columns (a plan's
    /// target has its own grid).
    pub fn ui(&mut self, ui: &mut Ui, cols_fixed: bool) -> bool {
        let before = self.clone();
        egui::Grid::new("params").num_columns(2).spacing([8.0, 4.0]).show(ui, |ui| {
            let label = ui.label("columns");
            ui.add_enabled(!cols_fixed, egui::DragValue::new(&mut self.cols).range(4..=MAX_COLS).speed(1.0))
                .labelled_by(label.id);
            ui.end_row();

            ui.label("matching");
            ui.add_enabled(
                self.aim == Aim::Psi,
                egui::Slider::new(&mut self.psi, 0.0..=PSI_MAX).step_by(0.001).max_decimals(3).text("psi"),
            );
            ui.end_row();

            ui.label("sizes");
            ui.horizontal(|ui| {
                ui.add_enabled(false, egui::Checkbox::new(&mut true, "1"));
                ui.checkbox(&mut self.size2, "2");
                ui.checkbox(&mut self.size4, "4");
            });
            ui.end_row();

            ui.label("strategy");
            ui.horizontal(|ui| {
                ui.radio_value(&mut self.strategy, Strategy::Optimize, "optimize");
                ui.radio_value(&mut self.strategy, Strategy::Paper, "paper");
            });
            ui.end_row();

            let label = ui.label("dynamic");
            ui.horizontal(|ui| {
                ui.checkbox(&mut self.dynamic, "on");
                ui.add_enabled(self.dynamic, egui::DragValue::new(&mut self.dynamic_n).range(1..=64).prefix("N "))
                    .labelled_by(label.id);
            });
            ui.end_row();

            let label = ui.label("aim");
            ui.vertical(|ui| self.aim_ui(ui, label.id));
            ui.end_row();

            ui.label("weight sets");
            ui.add(
                egui::Slider::new(&mut self.gradient_threshold, 0.0..=0.5).step_by(0.005).text("gradient threshold"),
            )
            .on_hover_text("superpixels at or below it use weights (0.2, 0.6, 0.2), above it (0.4, 0.2, 0.4)");
            ui.end_row();

            let label = ui.label("seed");
            ui.add(egui::DragValue::new(&mut self.seed)).labelled_by(label.id);
            ui.end_row();

            ui.label("device");
            ui.horizontal(|ui| {
                ui.radio_value(&mut self.device, DeviceChoice::Auto, "auto");
                ui.radio_value(&mut self.device, DeviceChoice::Cpu, "cpu");
                ui.radio_value(&mut self.device, DeviceChoice::Gpu, "gpu");
            });
            ui.end_row();
        });
        *self != before
    }

    fn aim_ui(&mut self, ui: &mut Ui, label: egui::Id) {
        let mut kind = match self.aim {
            Aim::Psi => 0,
            Aim::Pieces(_) => 1,
            Aim::Error(_) => 2,
        };
        ui.horizontal(|ui| {
            ui.radio_value(&mut kind, 0, "psi");
            ui.radio_value(&mut kind, 1, "pieces");
            ui.radio_value(&mut kind, 2, "error");
        });
        self.aim = match (kind, self.aim) {
            (1, Aim::Pieces(n)) => Aim::Pieces(n),
            (1, _) => Aim::Pieces(self.cols * self.cols / 4),
            (2, Aim::Error(e)) => Aim::Error(e),
            (2, _) => Aim::Error(0.05),
            _ => Aim::Psi,
        };
        match &mut self.aim {
            Aim::Pieces(n) => {
                ui.add(egui::DragValue::new(n).range(1..=usize::MAX).prefix("target pieces ")).labelled_by(label);
            }
            Aim::Error(e) => {
                ui.add(egui::DragValue::new(e).range(0.0..=1.0).speed(0.001).max_decimals(4).prefix("target error "))
                    .labelled_by(label);
            }
            Aim::Psi => {}
        }
    }
}

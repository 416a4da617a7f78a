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

/// What each parameter means (the tooltips), with the paper's section.
pub const COLUMNS: &str = "elementary cells across the wall; the rows follow the input's aspect";
pub const PSI: &str = "matching threshold psi (section 5.2): the largest Eq. 1 error a 2x2 or 4x4 tile may have \
where it is placed; higher gives fewer, larger pieces and more error";
pub const SIZES: &str = "the combined tiles used (section 4.3); 1x1 tiles always complete the tiling";
pub const STRATEGY: &str = "how the unit edges are coloured: optimize, the global optimiser of the edge field; \
paper, the paper's greedy scanline (section 5)";
pub const DYNAMIC: &str = "image-specific tiles generated per level for the superpixels that match worst (section 5.3), \
at most this many";
pub const AIM: &str = "psi: tile at the psi above; pieces: the least error within a piece budget (the rate-distortion \
tiler); error: the fewest pieces within a mean error";
pub const GRADIENT: &str = "picks each superpixel's weights of Eq. 1 (section 5.1.1): at or below it the uniform set \
(0.2, 0.6, 0.2), above it the gradient set (0.4, 0.2, 0.4)";
pub const SEED: &str = "the random choices of the combined sets and the dynamic tiles: the same seed, the same plan";
pub const DEVICE: &str = "where matching and the halftone view's supersampling run: auto takes a hardware GPU, \
the CPU otherwise";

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
            let label = ui.label("columns").on_hover_text(COLUMNS);
            ui.add_enabled(!cols_fixed, egui::DragValue::new(&mut self.cols).range(4..=MAX_COLS).speed(1.0))
                .labelled_by(label.id)
                .on_hover_text(COLUMNS);
            ui.end_row();

            let label = ui.label("psi").on_hover_text(PSI);
            let slider = egui::Slider::new(&mut self.psi, 0.0..=PSI_MAX).step_by(0.001).max_decimals(3);
            ui.add_enabled(self.aim == Aim::Psi, slider).labelled_by(label.id).on_hover_text(PSI);
            ui.end_row();

            ui.label("tile sizes").on_hover_text(SIZES);
            ui.horizontal(|ui| {
                ui.add_enabled(false, egui::Checkbox::new(&mut true, "1x1")).on_hover_text(SIZES);
                ui.checkbox(&mut self.size2, "2x2").on_hover_text(SIZES);
                ui.checkbox(&mut self.size4, "4x4").on_hover_text(SIZES);
            });
            ui.end_row();

            ui.label("edge colours").on_hover_text(STRATEGY);
            ui.horizontal(|ui| {
                ui.radio_value(&mut self.strategy, Strategy::Optimize, "optimize").on_hover_text(STRATEGY);
                ui.radio_value(&mut self.strategy, Strategy::Paper, "paper").on_hover_text(STRATEGY);
            });
            ui.end_row();

            let label = ui.label("dynamic tiles").on_hover_text(DYNAMIC);
            ui.horizontal(|ui| {
                ui.checkbox(&mut self.dynamic, "on").on_hover_text(DYNAMIC);
                let n = egui::DragValue::new(&mut self.dynamic_n).range(1..=64).prefix("up to ").suffix(" a level");
                ui.add_enabled(self.dynamic, n).labelled_by(label.id).on_hover_text(DYNAMIC);
            });
            ui.end_row();

            let label = ui.label("aim").on_hover_text(AIM);
            ui.vertical(|ui| self.aim_ui(ui, label.id));
            ui.end_row();

            let label = ui.label("gradient threshold").on_hover_text(GRADIENT);
            ui.add(egui::Slider::new(&mut self.gradient_threshold, 0.0..=0.5).step_by(0.005))
                .labelled_by(label.id)
                .on_hover_text(GRADIENT);
            ui.end_row();

            let label = ui.label("seed").on_hover_text(SEED);
            ui.add(egui::DragValue::new(&mut self.seed)).labelled_by(label.id).on_hover_text(SEED);
            ui.end_row();

            ui.label("device").on_hover_text(DEVICE);
            ui.horizontal(|ui| {
                ui.radio_value(&mut self.device, DeviceChoice::Auto, "auto").on_hover_text(DEVICE);
                ui.radio_value(&mut self.device, DeviceChoice::Cpu, "cpu").on_hover_text(DEVICE);
                ui.radio_value(&mut self.device, DeviceChoice::Gpu, "gpu").on_hover_text(DEVICE);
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

//! The views of a plan, how two of them are compared, and the key of each.

use egui::{Color32, Sense, Ui};

/// What a canvas shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// The black structures of the tiles: what the wall looks like.
    Halftone,
    /// The target density (grey: white 0 to black 1).
    Target,
    /// One colour per piece size (orange 4x4, green 2x2, blue 1x1) with piece outlines.
    Placement,
    /// Per-cell |target - tile density| (black 0 to yellow-white >= 0.25).
    Error,
}

impl View {
    pub const ALL: [View; 4] = [View::Halftone, View::Target, View::Placement, View::Error];

    pub fn name(self) -> &'static str {
        match self {
            View::Halftone => "Halftone",
            View::Target => "Target",
            View::Placement => "Placement",
            View::Error => "Error",
        }
    }
}

/// One view, or the target and the halftone together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Layout {
    Single,
    /// Target on the left, halftone on the right, one camera.
    SideBySide,
    /// The halftone left of the split, the target right of it; the split is a fraction of the width.
    Split(f32),
}

/// A small square of `colour` and its `text`, one entry of a key.
pub fn swatch(ui: &mut Ui, colour: Color32, text: &str) {
    let (r, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), Sense::hover());
    ui.painter().rect_filled(r, 2.0, colour);
    ui.label(text);
}

/// The key of `view`, a row below the view buttons: what black, grey and each colour mean.
pub fn legend(ui: &mut Ui, view: View) {
    let grey = |d: f32| super::raster::white(d);
    ui.horizontal(|ui| match view {
        View::Halftone => {
            swatch(ui, Color32::BLACK, "structure");
            swatch(ui, Color32::WHITE, "open");
            ui.label("(zoomed out, a pixel's grey is the black fraction under it)");
        }
        View::Target => {
            for d in [0.0, 0.25, 0.5, 0.75, 1.0] {
                swatch(ui, grey(d), &format!("{d}"));
            }
            ui.label("target density, as a halftone of it looks from afar");
        }
        View::Placement => {
            for k in [4usize, 2, 1] {
                let [r, g, b] = crate::export::size_colour(k);
                swatch(ui, Color32::from_rgb(r, g, b), &format!("{k}x{k} piece"));
            }
        }
        View::Error => {
            for e in [0.0, 0.08, 0.16, 0.25] {
                let [r, g, b] = crate::export::heat(e);
                swatch(ui, Color32::from_rgb(r, g, b), &format!("{:.0}%", 100.0 * e));
            }
            ui.label(format!("|target - density|, {:.0}% and more hottest", 100.0 * crate::export::ERROR_SCALE));
        }
    });
}

//! The views of a plan and how two of them are compared.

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

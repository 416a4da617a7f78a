//! Density maps: the target a tiling reproduces, one density per elementary cell.

mod load;
mod resample;

use serde::{Deserialize, Serialize};

pub use load::{InputValues, LoadOptions, MAX_CELLS, load_field};
pub use resample::resample;

/// A raw field of darkness values in [0, 1] at the input's own resolution (1 - luminance for
/// images, the values themselves for density fields).
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f32>,
}

impl Field {
    /// Rows of a `cols`-column grid that keep the field's aspect ratio (at least one).
    pub fn rows_for(&self, cols: usize) -> usize {
        ((cols as f64 * self.height as f64 / self.width as f64).round() as usize).max(1)
    }
}

/// Target densities on a `cols x rows` grid of elementary cells, row-major, rows downwards.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityMap {
    pub cols: usize,
    pub rows: usize,
    pub density: Vec<f32>,
}

impl DensityMap {
    pub fn new(cols: usize, rows: usize, density: Vec<f32>) -> Self {
        assert_eq!(density.len(), cols * rows, "density map size");
        DensityMap { cols, rows, density }
    }

    #[inline]
    pub fn at(&self, col: usize, row: usize) -> f32 {
        self.density[row * self.cols + col]
    }
}

/// How field values become target densities (section 3 of the issue: onto the tile set's range).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RangeMode {
    /// Map [0, 1] linearly onto the tile set's density range.
    Linear,
    /// Keep values, clamped into the tile set's density range.
    Clamp,
}

/// The mapping recorded in the plan.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mapping {
    pub mode: RangeMode,
    /// The tile set's density range.
    pub range: (f64, f64),
}

impl Mapping {
    pub fn apply(&self, v: f32) -> f32 {
        let (lo, hi) = (self.range.0 as f32, self.range.1 as f32);
        match self.mode {
            RangeMode::Linear => lo + (hi - lo) * v.clamp(0.0, 1.0),
            RangeMode::Clamp => v.clamp(lo, hi),
        }
    }
}

/// Resamples `field` to `cols x rows` cells and maps it onto the density range.
pub fn density_map(field: &Field, cols: usize, rows: usize, mapping: Mapping) -> DensityMap {
    let mut cells = resample(field, cols, rows);
    cells.iter_mut().for_each(|v| *v = mapping.apply(*v));
    DensityMap::new(cols, rows, cells)
}

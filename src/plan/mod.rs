//! The plan (`plan.json`, format `wangfab-plan/1`): which tile type goes where, in which rotation.
//!
//! An independent checker reads it, so the names here are fixed. Conventions:
//! - `(col, row)` of a placement is the top-left unit cell it covers; rows grow downwards.
//! - Edge lists are in canonical orientation: north and south left to right, east and west top to
//!   bottom. `rotation` is clockwise quarter turns; one turn maps edges to north' = reverse(west),
//!   east' = north, south' = reverse(east), west' = south, and densities to `d'[i][j] = d[k-1-j][i]`.
//! - Matching: the east colour of a cell equals the west colour of its right neighbour, the south
//!   colour the north colour of the cell below.

mod fab_profile;
mod perceived;
mod read;
mod stats;
mod validate;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use fab_profile::FabProfile;
pub use perceived::{blur, gaussian_taps, perceived_error, tap_norms};
pub use stats::{cell_densities, compute_stats};
pub use validate::{MAX_EXPONENT, validate};

use crate::density::Mapping;
use crate::tile::{Shape, rotate_square};

pub const FORMAT: &str = "wangfab-plan/1";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    pub grid: Grid,
    pub colors: usize,
    pub edge_widths: Vec<f64>,
    pub target: Target,
    pub tile_types: Vec<TileType>,
    pub placements: Vec<Placement>,
    pub stats: Stats,
    /// The fabrication profile the plan's tile set was built for, if any (`wangfab export` checks
    /// the plan against the profile it exports with).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fab: Option<FabProfile>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Grid {
    pub cols: usize,
    pub rows: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub cols: usize,
    pub rows: usize,
    /// `cols * rows` densities, row-major.
    pub density: Vec<f64>,
    /// How the input's values were mapped onto the tile set's range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mapping: Option<Mapping>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Edges {
    pub north: Vec<u8>,
    pub east: Vec<u8>,
    pub south: Vec<u8>,
    pub west: Vec<u8>,
}

impl Edges {
    /// The edges after `r` clockwise quarter turns.
    pub fn rotated(&self, r: u8) -> Edges {
        let mut e = self.clone();
        for _ in 0..r % 4 {
            let rev = |v: &Vec<u8>| v.iter().rev().copied().collect::<Vec<u8>>();
            e = Edges { north: rev(&e.west), east: e.north.clone(), south: rev(&e.east), west: e.south.clone() };
        }
        e
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileType {
    pub id: String,
    /// Side in unit cells (1 for elementary tiles).
    pub size: usize,
    pub edges: Edges,
    /// `size * size` cell densities, row-major, canonical orientation.
    pub density: Vec<f64>,
    /// `res` for the representative elementary set.
    pub origin: String,
    /// The interior of an elementary tile; with `edges` and the plan's `edge_widths` it fixes the
    /// geometry, so a plan can be rendered and cut without its tile set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Shape>,
    /// The elementary tiles a combined tile is made of, `size * size`, row-major, canonical
    /// orientation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parts: Option<Vec<Part>>,
}

/// One cell of a combined tile: its edge colours as laid (north, east, south, west), the shape of
/// its elementary tile and that tile's density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    pub edges: [u8; 4],
    pub shape: Shape,
    pub density: f64,
}

impl TileType {
    /// Cell densities after `r` clockwise quarter turns.
    pub fn rotated_density(&self, r: u8) -> Vec<f64> {
        rotate_square(&self.density, self.size, r)
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Placement {
    #[serde(rename = "type")]
    pub type_id: String,
    pub col: usize,
    pub row: usize,
    pub rotation: u8,
}

/// Counts per tile size (keys "1", "2", "4", ...) and "total".
pub type SizeCounts = BTreeMap<String, usize>;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub pieces: SizeCounts,
    pub types: SizeCounts,
    pub reduction: f64,
    pub mean_error: f64,
    pub max_error: f64,
    /// Mean over cells of |G_sigma * (target - density)| ([`perceived_error`]); absent in plans
    /// written before it was measured.
    #[serde(default)]
    pub perceived_error: Option<f64>,
    /// The sigma (in cells) of `perceived_error`.
    #[serde(default = "default_sigma")]
    pub sigma: f64,
}

/// The perceived error's default sigma: one cell.
pub const DEFAULT_SIGMA: f64 = 1.0;
/// The largest sigma accepted (in cells; a wall seen from further away is a smaller plan).
pub const MAX_SIGMA: f64 = 32.0;

fn default_sigma() -> f64 {
    DEFAULT_SIGMA
}

impl Plan {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plans serialise")
    }

    /// Index of each tile type by id.
    pub fn type_index(&self) -> std::collections::HashMap<&str, usize> {
        self.tile_types.iter().enumerate().map(|(i, t)| (t.id.as_str(), i)).collect()
    }
}

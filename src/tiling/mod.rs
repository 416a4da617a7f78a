//! Tilings of a density map.
//!
//! Single scale (every cell an elementary tile): because the RES holds every boundary class, any
//! colouring of the grid's unit edges is a valid Wang tiling; each cell takes the RES tile of its
//! edge tuple's class, rotated to fit. The tilers therefore choose edge colours:
//! - [`scanline`]: the paper's greedy in raster order;
//! - [`optimize`]: a global optimiser of the same objective (the sum of cell errors is a Markov
//!   random field on the edges), exact dynamic programming along rows and columns in turn.

mod edges;
mod optimize;
mod scanline;

use serde::{Deserialize, Serialize};

pub use edges::EdgeGrid;
pub use optimize::{OptimizeOptions, optimize};
pub use scanline::scanline;

use crate::density::{DensityMap, Mapping};
use crate::plan::{self, Edges, Grid, Placement, Plan, Stats, Target, TileType};
use crate::tileset::TileSet;

/// How edge colours are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// Global optimisation of all edge colours (default).
    Optimize,
    /// The paper's greedy in raster order.
    Scanline,
}

/// Tiles `map` with elementary tiles only.
pub fn tile_single_scale(set: &TileSet, map: &DensityMap, strategy: Strategy) -> EdgeGrid {
    let greedy = scanline(set, map);
    match strategy {
        Strategy::Scanline => greedy,
        Strategy::Optimize => optimize(set, map, greedy, &OptimizeOptions::default()),
    }
}

/// Rounds a target density for the plan file (1e-6 is far below any tile's resolution).
fn round6(v: f32) -> f64 {
    (v as f64 * 1e6).round() / 1e6
}

/// The plan of a single-scale tiling: one RES tile per cell.
pub fn single_scale_plan(set: &TileSet, map: &DensityMap, mapping: Mapping, edges: &EdgeGrid) -> Plan {
    let mut used = vec![false; set.elementary.len()];
    let mut placements = Vec::with_capacity(map.cols * map.rows);
    for row in 0..map.rows {
        for col in 0..map.cols {
            let (class, rotation) = set.classes.classify(edges.tuple(col, row));
            used[class] = true;
            placements.push(Placement { type_id: set.elementary[class].id.clone(), col, row, rotation });
        }
    }
    let tile_types = set
        .elementary
        .iter()
        .filter(|t| used[t.class])
        .map(|t| TileType {
            id: t.id.clone(),
            size: 1,
            edges: Edges {
                north: vec![t.edges[0]],
                east: vec![t.edges[1]],
                south: vec![t.edges[2]],
                west: vec![t.edges[3]],
            },
            density: vec![t.density],
            origin: "res".into(),
            shape: Some(t.geometry.shape),
        })
        .collect();
    let mut plan = Plan {
        format: plan::FORMAT.into(),
        grid: Grid { cols: map.cols, rows: map.rows },
        colors: set.colors(),
        edge_widths: set.edge_widths.clone(),
        target: Target {
            cols: map.cols,
            rows: map.rows,
            density: map.density.iter().map(|&v| round6(v)).collect(),
            mapping: Some(mapping),
        },
        tile_types,
        placements,
        stats: Stats {
            pieces: Default::default(),
            types: Default::default(),
            reduction: 0.0,
            mean_error: 0.0,
            max_error: 0.0,
        },
    };
    plan.stats = plan::compute_stats(&plan);
    plan
}

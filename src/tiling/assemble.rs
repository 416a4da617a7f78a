//! Turning tilings into plans: tile types in the plan's terms, and the plan with its stats.

use super::EdgeGrid;
use crate::density::{DensityMap, Mapping};
use crate::plan::{self, Edges, Grid, Part, Placement, Plan, Stats, Target, TileType};
use crate::tileset::{CombinedTile, ElementaryTile, Origin, TileSet};

/// An elementary tile as a plan tile type.
pub fn elementary_type(t: &ElementaryTile) -> TileType {
    let e = t.edges;
    TileType {
        id: t.id.clone(),
        size: 1,
        edges: Edges { north: vec![e[0]], east: vec![e[1]], south: vec![e[2]], west: vec![e[3]] },
        density: vec![t.density],
        origin: "res".into(),
        shape: Some(t.geometry.shape),
        parts: None,
    }
}

/// A combined tile as a plan tile type, with its elementary parts.
pub fn combined_type(set: &TileSet, t: &CombinedTile) -> TileType {
    let side = |c: u8| vec![c; t.k];
    let parts = t
        .cells
        .iter()
        .zip(&t.variants)
        .zip(&t.density)
        .map(|((&edges, &v), &density)| {
            let shape = set.variant(set.classes.classify(edges).0, v as usize).geometry.shape;
            Part { edges, shape, density }
        })
        .collect();
    TileType {
        id: t.id.clone(),
        size: t.k,
        edges: Edges {
            north: side(t.sides[0]),
            east: side(t.sides[1]),
            south: side(t.sides[2]),
            west: side(t.sides[3]),
        },
        density: t.density.clone(),
        origin: match t.origin {
            Origin::Rcs => "rcs".into(),
            Origin::Dynamic => "dynamic".into(),
        },
        shape: None,
        parts: Some(parts),
    }
}

/// Elementary placements for the cells `active` selects (all when `None`), from their edges and
/// each cell's interior variant (row-major).
pub fn elementary_placements(
    set: &TileSet,
    edges: &EdgeGrid,
    variants: &[u8],
    active: Option<&[bool]>,
) -> Vec<Placement> {
    let mut out = Vec::new();
    for row in 0..edges.rows {
        for col in 0..edges.cols {
            let cell = row * edges.cols + col;
            if active.is_some_and(|a| !a[cell]) {
                continue;
            }
            let (class, rotation) = set.classes.classify(edges.tuple(col, row));
            let id = set.variant(class, variants[cell] as usize).id.clone();
            out.push(Placement { type_id: id, col, row, rotation });
        }
    }
    out
}

/// Each cell's variant nearest its target (the cell objective's choice), row-major.
pub fn nearest_variants(set: &TileSet, map: &DensityMap, edges: &EdgeGrid) -> Vec<u8> {
    (0..edges.rows)
        .flat_map(|row| (0..edges.cols).map(move |col| (col, row)))
        .map(|(col, row)| {
            let class = set.classes.classify(edges.tuple(col, row)).0;
            set.closest_variant(class, map.density[row * map.cols + col] as f64) as u8
        })
        .collect()
}

/// Rounds a target density for the plan file (1e-6 is far below any tile's resolution).
fn round6(v: f32) -> f64 {
    (v as f64 * 1e6).round() / 1e6
}

/// The plan: placements sorted by (row, col), only placed types listed (in the given order), and
/// stats recomputed from the placements (the perceived error at `sigma`).
pub fn finish_plan(
    set: &TileSet,
    map: &DensityMap,
    mapping: Mapping,
    types: Vec<TileType>,
    mut placements: Vec<Placement>,
    sigma: f64,
) -> Plan {
    placements.sort_by_key(|p| (p.row, p.col));
    let used: std::collections::HashSet<&str> = placements.iter().map(|p| p.type_id.as_str()).collect();
    let tile_types = types.into_iter().filter(|t| used.contains(t.id.as_str())).collect();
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
            perceived_error: None,
            sigma,
        },
        // Issue 13 (fabrication profiles): the plan records its tile set's profile.
        fab: set.params.fab.clone(),
    };
    plan.stats = plan::compute_stats(&plan);
    plan
}

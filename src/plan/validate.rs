//! Independent validity check of a plan: every cell covered exactly once, every unit edge matching
//! across tiles, well-formed tile types, and stats equal to their recomputation.

use std::collections::HashSet;

use super::{FORMAT, MAX_SIGMA, Plan, TileType, compute_stats};
use crate::Invalid;
use crate::limits::number;
use crate::matching::error::MAX_K;
use crate::tile::{Shape, TileGeometry};

/// Marks a unit edge that lies inside a combined tile (its colour is not on the tile's boundary).
const INTERIOR: u8 = u8::MAX;

/// The largest bite exponent a plan may carry (tile sets stay far below it).
pub const MAX_EXPONENT: f64 = 64.0;
/// The most edge colours (as tile sets).
const MAX_COLORS: usize = 6;

/// The density of an elementary tile from its edges and shape, recomputed from the geometry, once
/// the shape is checked to make sense: the exponent finite and within bounds, a hole only for
/// rings and within the tile.
fn geometry_density(plan: &Plan, edges: [u8; 4], shape: Shape) -> Result<f64, Invalid> {
    let geometry = TileGeometry::new(edges.map(|c| plan.edge_widths[c as usize]), shape);
    if shape.exponent > MAX_EXPONENT {
        return Err(format!("bite exponent {} is over {MAX_EXPONENT}", number(shape.exponent)).into());
    }
    geometry.check(0.0)?;
    Ok(geometry.density())
}

/// An elementary type's density is its geometry's; a combined type is made of `size * size`
/// elementary parts whose internal edges match, whose outer edges are the type's, and whose
/// densities are the type's cell densities and their geometries'.
fn check_geometry(plan: &Plan, ty: &TileType) -> Result<(), Invalid> {
    let k = ty.size;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9;
    if let Some(shape) = ty.shape {
        let e = &ty.edges;
        if k != 1 {
            return Err(format!("tile type {}: only elementary types have a shape", ty.id).into());
        }
        let density = geometry_density(plan, [e.north[0], e.east[0], e.south[0], e.west[0]], shape)
            .map_err(|why| format!("tile type {}: shape: {why}", ty.id))?;
        if !close(ty.density[0], density) {
            return Err(format!("tile type {}: density is not its geometry's", ty.id).into());
        }
    }
    let Some(parts) = &ty.parts else {
        return match ty.shape {
            Some(_) => Ok(()),
            None => Err(format!("tile type {}: has neither a shape nor parts", ty.id).into()),
        };
    };
    if parts.len() != k * k {
        return Err(format!("tile type {}: {} parts for size {k}", ty.id, parts.len()).into());
    }
    let e = &ty.edges;
    for i in 0..k {
        for j in 0..k {
            let p = &parts[i * k + j];
            let want = [
                if i == 0 { Some(e.north[j]) } else { Some(parts[(i - 1) * k + j].edges[2]) },
                if j + 1 == k { Some(e.east[i]) } else { None },
                if i + 1 == k { Some(e.south[j]) } else { None },
                if j == 0 { Some(e.west[i]) } else { Some(parts[i * k + j - 1].edges[1]) },
            ];
            if (0..4).any(|d| want[d].is_some_and(|w| w != p.edges[d]))
                || p.edges.iter().any(|&c| c as usize >= plan.colors)
            {
                return Err(format!("tile type {}: part ({j}, {i}) does not match its neighbours", ty.id).into());
            }
            let density = geometry_density(plan, p.edges, p.shape)
                .map_err(|why| format!("tile type {}: part ({j}, {i}) shape: {why}", ty.id))?;
            if !close(p.density, ty.density[i * k + j]) || !close(p.density, density) {
                return Err(format!("tile type {}: part ({j}, {i}) density is not its geometry's", ty.id).into());
            }
        }
    }
    Ok(())
}

/// Checks `plan`; the error says what is wrong and where.
pub fn validate(plan: &Plan) -> Result<(), Invalid> {
    if plan.format != FORMAT {
        return Err(format!("format is {:?}, expected {FORMAT:?}", plan.format).into());
    }
    let (cols, rows) = (plan.grid.cols, plan.grid.rows);
    if cols == 0 || rows == 0 {
        return Err(format!("grid {cols} x {rows} is empty").into());
    }
    let t = &plan.target;
    if t.cols != cols || t.rows != rows || Some(t.density.len()) != cols.checked_mul(rows) {
        return Err(format!(
            "target is {} x {} with {} values, grid is {cols} x {rows}",
            t.cols,
            t.rows,
            t.density.len()
        )
        .into());
    }
    if let Some((i, d)) = t.density.iter().enumerate().find(|(_, d)| !(0.0..=1.0).contains(*d)) {
        return Err(format!("target.density[{i}] = {} is not a density in [0, 1]", number(*d)).into());
    }
    if let Some(m) = &t.mapping {
        let (lo, hi) = m.range;
        if !(0.0 <= lo && lo < hi && hi <= 1.0) {
            return Err(format!(
                "target.mapping.range [{}, {}] must satisfy 0 <= lo < hi <= 1",
                number(lo),
                number(hi)
            )
            .into());
        }
    }
    if !(2..=MAX_COLORS).contains(&plan.colors) || plan.edge_widths.len() != plan.colors {
        return Err(
            format!("{} edge widths for {} colours (2 to {MAX_COLORS})", plan.edge_widths.len(), plan.colors).into()
        );
    }
    if let Some(w) = plan.edge_widths.iter().find(|w| !(**w > 0.0 && **w < 1.0)) {
        return Err(format!("edge width {} is not within (0, 1) tile sides", number(*w)).into());
    }
    let mut ids = HashSet::new();
    for ty in &plan.tile_types {
        if !ids.insert(ty.id.as_str()) {
            return Err(format!("tile type {} is listed twice", ty.id).into());
        }
        let k = ty.size;
        let e = &ty.edges;
        if !(1..=MAX_K).contains(&k) {
            return Err(format!("tile type {}: size {k} is not 1 to {MAX_K}", ty.id).into());
        }
        if [&e.north, &e.east, &e.south, &e.west].iter().any(|v| v.len() != k) {
            return Err(format!("tile type {}: edges must list {k} colours each", ty.id).into());
        }
        if [&e.north, &e.east, &e.south, &e.west].iter().any(|v| v.iter().any(|&c| c as usize >= plan.colors)) {
            return Err(format!("tile type {}: edge colour out of range", ty.id).into());
        }
        if ty.density.len() != k * k || ty.density.iter().any(|d| !(0.0..=1.0).contains(d)) {
            return Err(format!("tile type {}: density must be {} values in [0, 1]", ty.id, k * k).into());
        }
        check_geometry(plan, ty)?;
    }
    let index = plan.type_index();
    // Per cell: covering placement and its four unit-edge colours (INTERIOR inside combined tiles).
    let mut owner = vec![usize::MAX; cols * rows];
    let mut edges = vec![[INTERIOR; 4]; cols * rows];
    for (pi, p) in plan.placements.iter().enumerate() {
        let ty = index
            .get(p.type_id.as_str())
            .map(|&i| &plan.tile_types[i])
            .ok_or_else(|| format!("placement {pi} at ({}, {}) uses unknown type {}", p.col, p.row, p.type_id))?;
        let k = ty.size;
        if p.rotation > 3 {
            return Err(format!("placement {pi}: rotation {} is not 0..3", p.rotation).into());
        }
        if p.col.checked_add(k).is_none_or(|c| c > cols) || p.row.checked_add(k).is_none_or(|r| r > rows) {
            return Err(format!("placement {pi} of {} at ({}, {}) leaves the grid", ty.id, p.col, p.row).into());
        }
        let e = ty.edges.rotated(p.rotation);
        for i in 0..k {
            for j in 0..k {
                let cell = (p.row + i) * cols + p.col + j;
                if owner[cell] != usize::MAX {
                    return Err(format!("cell ({}, {}) is covered twice", p.col + j, p.row + i).into());
                }
                owner[cell] = pi;
            }
            edges[p.row * cols + p.col + i][0] = e.north[i];
            edges[(p.row + k - 1) * cols + p.col + i][2] = e.south[i];
            edges[(p.row + i) * cols + p.col][3] = e.west[i];
            edges[(p.row + i) * cols + p.col + k - 1][1] = e.east[i];
        }
    }
    if let Some(cell) = owner.iter().position(|&o| o == usize::MAX) {
        return Err(format!("cell ({}, {}) is not covered", cell % cols, cell / cols).into());
    }
    for r in 0..rows {
        for c in 0..cols {
            let cell = r * cols + c;
            if c + 1 < cols && owner[cell] != owner[cell + 1] && edges[cell][1] != edges[cell + 1][3] {
                return Err(format!("edge between ({c}, {r}) and ({}, {r}) does not match", c + 1).into());
            }
            if r + 1 < rows && owner[cell] != owner[cell + cols] && edges[cell][2] != edges[cell + cols][0] {
                return Err(format!("edge between ({c}, {r}) and ({c}, {}) does not match", r + 1).into());
            }
        }
    }
    let types_listed = plan.tile_types.len();
    let used: HashSet<&str> = plan.placements.iter().map(|p| p.type_id.as_str()).collect();
    if used.len() != types_listed {
        return Err(format!("{} tile types listed but {} placed", types_listed, used.len()).into());
    }
    let sigma = plan.stats.sigma;
    if !(sigma.is_finite() && (0.0..=MAX_SIGMA).contains(&sigma)) {
        return Err(format!("stats.sigma {sigma} must be in [0, {MAX_SIGMA}]").into());
    }
    let s = compute_stats(plan);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
    if s.pieces != plan.stats.pieces
        || s.types != plan.stats.types
        || !close(s.reduction, plan.stats.reduction)
        || !close(s.mean_error, plan.stats.mean_error)
        || !close(s.max_error, plan.stats.max_error)
        || plan.stats.perceived_error.is_some_and(|p| !close(p, s.perceived_error.unwrap_or(f64::NAN)))
    {
        return Err(format!("stats differ from their recomputation {s:?}").into());
    }
    Ok(())
}

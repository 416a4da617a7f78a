//! Independent validity check of a plan: every cell covered exactly once, every unit edge matching
//! across tiles, well-formed tile types, and stats equal to their recomputation. The recomputation
//! is this file's own (cell densities from the placements, counts, errors and the perceived
//! error's blur, columns first), not [`compute_stats`](super::compute_stats), which wrote them.

use std::collections::{BTreeMap, HashSet};

use super::{FORMAT, MAX_SIGMA, Plan, SizeCounts, TileType};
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
    let mut density = vec![0.0; cols * rows];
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
                let (si, sj) = unturned(i, j, k, p.rotation);
                density[cell] = ty.density[si * k + sj];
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
    check_stats(plan, &density)
}

/// The cell of the unturned tile that cell (i, j) of a k x k tile turned `r` times clockwise
/// shows: r steps of (i, j) <- (k-1-j, i), the plan format's `d'[i][j] = d[k-1-j][i]` per turn.
fn unturned(i: usize, j: usize, k: usize, r: u8) -> (usize, usize) {
    let (mut si, mut sj) = (i, j);
    for _ in 0..r {
        (si, sj) = (k - 1 - sj, si);
    }
    (si, sj)
}

/// Compares the plan's stats with a recount from `density`, the validator's own cell densities.
fn check_stats(plan: &Plan, density: &[f64]) -> Result<(), Invalid> {
    let sizes: BTreeMap<&str, usize> = plan.tile_types.iter().map(|t| (t.id.as_str(), t.size)).collect();
    let mut pieces = SizeCounts::new();
    let mut types = SizeCounts::new();
    let mut seen = HashSet::new();
    for p in &plan.placements {
        let size = sizes[p.type_id.as_str()].to_string();
        *pieces.entry(size.clone()).or_default() += 1;
        if seen.insert(p.type_id.as_str()) {
            *types.entry(size).or_default() += 1;
        }
    }
    pieces.insert("total".into(), plan.placements.len());
    types.insert("total".into(), seen.len());
    let (cols, rows) = (plan.grid.cols, plan.grid.rows);
    let cells = density.len() as f64;
    let diff: Vec<f64> = plan.target.density.iter().zip(density).map(|(t, d)| t - d).collect();
    let mean_error = diff.iter().map(|d| d.abs()).sum::<f64>() / cells;
    let max_error = diff.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let reduction = 1.0 - plan.placements.len() as f64 / cells;
    let perceived = perceived_error(&diff, cols, rows, plan.stats.sigma);
    let s = &plan.stats;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
    let differ =
        |what: &str, recount: String| Err(Invalid(format!("stats.{what} differ from their recount {recount}")));
    if s.pieces != pieces {
        return differ("pieces", format!("{pieces:?}"));
    }
    if s.types != types {
        return differ("types", format!("{types:?}"));
    }
    for (what, stated, recount) in [
        ("reduction", s.reduction, reduction),
        ("mean_error", s.mean_error, mean_error),
        ("max_error", s.max_error, max_error),
    ] {
        if !close(stated, recount) {
            return differ(what, number(recount));
        }
    }
    if s.perceived_error.is_some_and(|p| !close(p, perceived)) {
        return differ("perceived_error", number(perceived));
    }
    Ok(())
}

/// Mean over cells of |G_sigma * diff|: the Gaussian of `sigma` cells truncated at 3 sigma and
/// renormalised over the cells inside the wall, applied down the columns, then along the rows.
fn perceived_error(diff: &[f64], cols: usize, rows: usize, sigma: f64) -> f64 {
    let radius = (3.0 * sigma).ceil() as isize;
    let weight = |d: isize| if sigma > 0.0 { (-((d * d) as f64) / (2.0 * sigma * sigma)).exp() } else { 1.0 };
    // The weighted mean of `at(q)` over q in p-radius..=p+radius within 0..len.
    let smooth = |p: usize, len: usize, at: &dyn Fn(usize) -> f64| {
        let (mut sum, mut norm) = (0.0, 0.0);
        for d in -radius..=radius {
            let q = p as isize + d;
            if q >= 0 && (q as usize) < len {
                sum += weight(d) * at(q as usize);
                norm += weight(d);
            }
        }
        sum / norm
    };
    let mut down = vec![0.0; diff.len()];
    for r in 0..rows {
        for c in 0..cols {
            down[r * cols + c] = smooth(r, rows, &|q| diff[q * cols + c]);
        }
    }
    let mut total = 0.0;
    for r in 0..rows {
        for c in 0..cols {
            total += smooth(c, cols, &|q| down[r * cols + q]).abs();
        }
    }
    total / diff.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The validator's blur (columns first, renormalised per cell) and the library's
        /// (separable, rows first) are two ways to the same filter.
        #[test]
        fn the_recount_of_the_perceived_error_agrees_with_the_library(
            cols in 1usize..12, rows in 1usize..12, sigma in 0.0f64..4.0, seed in any::<u64>()
        ) {
            let diff: Vec<f64> =
                (0..cols * rows).map(|i| ((seed ^ (i as u64 * 0x9E37_79B9)) % 2001) as f64 / 1000.0 - 1.0).collect();
            let target = vec![0.0; diff.len()];
            let density: Vec<f64> = diff.iter().map(|d| -d).collect();
            let library = super::super::perceived_error(&target, &density, cols, rows, sigma);
            let recount = perceived_error(&diff, cols, rows, sigma);
            prop_assert!((library - recount).abs() <= 1e-12 * (1.0 + library), "{library} vs {recount}");
        }
    }

    #[test]
    fn the_recount_turns_cells_as_the_library_does() {
        for k in 1..=4 {
            let d: Vec<f64> = (0..k * k).map(|v| v as f64).collect();
            for r in 0..4 {
                let turned = crate::tile::rotate_square(&d, k, r);
                let recount: Vec<f64> = (0..k * k)
                    .map(|c| {
                        let (si, sj) = unturned(c / k, c % k, k, r);
                        d[si * k + sj]
                    })
                    .collect();
                assert_eq!(recount, turned, "k = {k}, r = {r}");
            }
        }
    }
}

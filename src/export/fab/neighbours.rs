//! The clearance between neighbouring pieces of a plan: every pair of pieces that share a unit
//! edge on the wall, placed as the plan lays them (type, rotation, position), must keep at least
//! the clearance between their outlines along that edge (joints included), and never overlap.
//!
//! Each distinct situation (the two types, rotations and where the edge lies on each) is measured
//! once: the boundary pieces of both outlines within a window round the shared edge, the least
//! distance between them.

use std::collections::HashMap;

use glam::DVec2;
use rayon::prelude::*;

use super::check::{Problem, Violation};
use super::outline::{PieceOutline, point_segment};
use crate::plan::Plan;

/// Tolerance (mm) of the snap-rounded offsets.
const TOL: f64 = 1e-3;

/// One shared unit edge, as the two pieces see it.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct Key {
    a: (usize, u8),
    b: (usize, u8),
    /// The cell of each piece beside the edge, relative to the piece's top-left cell.
    cell_a: (usize, usize),
    cell_b: (usize, usize),
    /// The edge is a's east (true) or south (false) side.
    east: bool,
}

fn segments_in(o: &PieceOutline, at: DVec2, lo: DVec2, hi: DVec2) -> Vec<(DVec2, DVec2)> {
    o.segments()
        .map(|(p, q)| (p + at, q + at))
        .filter(|(p, q)| p.max(*q).cmpge(lo).all() && p.min(*q).cmple(hi).all())
        .collect()
}

fn crosses(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (r, s) = (b - a, d - c);
    let den = r.perp_dot(s);
    if den == 0.0 {
        return false;
    }
    let t = (c - a).perp_dot(s) / den;
    let u = (c - a).perp_dot(r) / den;
    (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)
}

/// The least distance between the two sets of boundary pieces, and where, among the pairs
/// closer than `limit` (pairs whose boxes are `limit` apart are skipped); infinity if none is.
fn closest(a: &[(DVec2, DVec2)], b: &[(DVec2, DVec2)], limit: f64) -> (f64, DVec2) {
    let mut best = (f64::INFINITY, DVec2::ZERO);
    let boxes = |v: &[(DVec2, DVec2)]| v.iter().map(|&(p, q)| (p.min(q), p.max(q))).collect::<Vec<_>>();
    let (ba, bb) = (boxes(a), boxes(b));
    for (&(p, q), &(alo, ahi)) in a.iter().zip(&ba) {
        for (&(r, s), &(blo, bhi)) in b.iter().zip(&bb) {
            let gap = (blo - ahi).max(alo - bhi);
            if gap.x >= limit || gap.y >= limit {
                continue;
            }
            if crosses(p, q, r, s) {
                return (0.0, (p + q + r + s) / 4.0);
            }
            for (x, (u, v)) in [(p, (r, s)), (q, (r, s)), (r, (p, q)), (s, (p, q))] {
                let d = point_segment(x, u, v);
                if d < best.0 {
                    best = (d, x);
                }
            }
        }
    }
    best
}

/// Per tile type of `plan` (`outlines`: each type's part, the plan's order), the places where a
/// neighbour comes closer than `clearance` mm, in the type's own frame; `reach`: how far joints
/// reach across an edge.
pub fn neighbour_gaps(
    plan: &Plan,
    outlines: &[PieceOutline],
    tile_mm: f64,
    clearance: f64,
    reach: f64,
) -> Vec<Vec<Violation>> {
    let (cols, rows) = (plan.grid.cols, plan.grid.rows);
    let index = plan.type_index();
    let mut owner = vec![usize::MAX; cols * rows];
    let tys: Vec<usize> = plan.placements.iter().map(|p| index[p.type_id.as_str()]).collect();
    for (n, p) in plan.placements.iter().enumerate() {
        let k = plan.tile_types[tys[n]].size;
        for i in 0..k {
            for j in 0..k {
                if p.row + i < rows && p.col + j < cols {
                    owner[(p.row + i) * cols + p.col + j] = n;
                }
            }
        }
    }
    let mut keys: HashMap<Key, (usize, usize, usize, usize, bool)> = HashMap::new();
    for r in 0..rows {
        for c in 0..cols {
            let a = owner[r * cols + c];
            for (dr, dc) in [(0, 1), (1, 0)] {
                let (r2, c2) = (r + dr, c + dc);
                if r2 >= rows || c2 >= cols {
                    continue;
                }
                let b = owner[r2 * cols + c2];
                if a == b || a == usize::MAX || b == usize::MAX {
                    continue;
                }
                let (pa, pb) = (&plan.placements[a], &plan.placements[b]);
                let key = Key {
                    a: (tys[a], pa.rotation % 4),
                    b: (tys[b], pb.rotation % 4),
                    cell_a: (r - pa.row, c - pa.col),
                    cell_b: (r2 - pb.row, c2 - pb.col),
                    east: dc == 1,
                };
                keys.entry(key).or_insert((a, b, r, c, dc == 1));
            }
        }
    }
    let mut rotated: HashMap<(usize, u8), PieceOutline> = HashMap::new();
    for k in keys.keys() {
        for (ty, rot) in [k.a, k.b] {
            rotated.entry((ty, rot)).or_insert_with(|| outlines[ty].rotated(rot));
        }
    }
    let mut found: Vec<(usize, Violation)> = keys
        .par_iter()
        .filter_map(|(k, &(a, b, r, c, east))| {
            let (pa, pb) = (&plan.placements[a], &plan.placements[b]);
            let at_a = DVec2::new(pa.col as f64, pa.row as f64) * tile_mm;
            let at_b = DVec2::new(pb.col as f64, pb.row as f64) * tile_mm;
            let mid = if east {
                DVec2::new((c + 1) as f64, r as f64 + 0.5) * tile_mm
            } else {
                DVec2::new(c as f64 + 0.5, (r + 1) as f64) * tile_mm
            };
            let across = reach + clearance + 1.0;
            let half = if east { DVec2::new(across, tile_mm / 2.0) } else { DVec2::new(tile_mm / 2.0, across) };
            let (lo, hi) = (mid - half, mid + half);
            let sa = segments_in(&rotated[&k.a], at_a, lo, hi);
            let sb = segments_in(&rotated[&k.b], at_b, lo, hi);
            let (d, at) = closest(&sa, &sb, clearance);
            (d < clearance - TOL).then(|| {
                // Back into a's canonical frame: undo its rotation about the piece's centre.
                let side = outlines[k.a.0].side;
                let local = (0..(4 - k.a.1) % 4).fold(at - at_a, |q, _| DVec2::new(side - q.y, q.x));
                (k.a.0, Violation { problem: Problem::NeighbourGap, at: local, width: d })
            })
        })
        .collect();
    found.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.at.x.total_cmp(&y.1.at.x)).then(x.1.at.y.total_cmp(&y.1.at.y)));
    let mut per_type = vec![Vec::new(); outlines.len()];
    for (ty, v) in found {
        if !per_type[ty].iter().any(|k: &Violation| k.at.distance(v.at) < 1.0) {
            per_type[ty].push(v);
        }
    }
    per_type
}

//! The joints of section 6 mate: for every edge colour and every rotation of two neighbouring
//! pieces, their cut outlines placed side by side neither overlap nor leave more than the clearance
//! between them along the joint; and so do the neighbours of a real plan.

mod common;
mod export_support;

use export_support::PLAN;
use glam::DVec2;
use wangfab::export::fab::{ExportOptions, PieceOutline, piece_outline, piece_outlines, plan_outline_params};
use wangfab::plan::Edges;
use wangfab::tile::{Shape, TileGeometry};

/// Tolerance (mm) of the flattened curves and miters.
const TOL: f64 = 0.01;

fn shifted(o: &PieceOutline, by: DVec2) -> PieceOutline {
    let mut o = o.clone();
    for c in &mut o.contours {
        c.pts.iter_mut().for_each(|p| *p += by);
    }
    o
}

/// Checks the joint of `a` and `b` on the edge segment centred at `mid` along `dir` (unit), `w` mm
/// wide, reaching `reach` mm across: no point is black in both, every point in neither lies in the
/// clearance strip (its distances to the two add up to the clearance), and every boundary point of
/// either along the joint is the clearance away from the other. Each side pulls back by half the
/// clearance with mitred corners, so at a corner the strip widens: a point there is up to
/// (1 + sqrt 2) / 2 clearances from the two, a corner of one up to sqrt 2 from the other.
/// Grid points are `step` mm apart.
#[allow(clippy::too_many_arguments)]
fn assert_mates(
    a: &PieceOutline,
    b: &PieceOutline,
    mid: DVec2,
    dir: DVec2,
    w: f64,
    reach: f64,
    c: f64,
    step: f64,
    what: &str,
) {
    let n = dir.perp();
    let inside = |p: DVec2| {
        let (t, h) = ((p - mid).dot(dir), (p - mid).dot(n));
        t.abs() < w / 2.0 - c && h.abs() <= reach + c
    };
    let (nt, nh) = ((w / step) as i32, ((reach + 0.5) / step) as i32);
    for i in -nt / 2..=nt / 2 {
        for j in -nh..=nh {
            let p = mid + (i as f64 * step + 0.013) * dir + (j as f64 * step + 0.007) * n;
            if !inside(p) {
                continue;
            }
            let (ia, ib) = (a.contains(p), b.contains(p));
            assert!(!(ia && ib), "{what}: both pieces at {p}");
            if !ia && !ib {
                let gap = a.clearance(p) + b.clearance(p);
                assert!(gap <= c * (1.0 + 2f64.sqrt()) / 2.0 + TOL, "{what}: a gap of {gap} mm at {p}");
            }
        }
    }
    for (x, y) in [(a, b), (b, a)] {
        for p in x.contours.iter().flat_map(|k| k.pts.iter().copied()).filter(|&p| inside(p)) {
            let d = y.clearance(p);
            assert!(
                !y.contains(p) && d >= c - TOL && d <= c * 2f64.sqrt() + TOL,
                "{what}: boundary point {p} is {d} mm from its neighbour"
            );
        }
    }
}

#[test]
fn every_colour_mates_in_every_rotation() {
    let opts = ExportOptions::default();
    let (t, c) = (opts.tile_mm, opts.clearance_mm);
    let widths = &PLAN.edge_widths;
    let k = widths.len();
    // The joints the export chooses for the plan's colours (some thin ones may be butt edges).
    let params = plan_outline_params(&PLAN, &opts).unwrap();
    for colour in 0..k {
        let w = widths[colour] * t;
        let reach = params.joint(w).reach();
        for ra in 0..4u8 {
            for rb in 0..4u8 {
                // a left of b (the shared edge is a's east and b's west), then a above b.
                for (side_a, side_b, by) in [(1usize, 3usize, DVec2::new(t, 0.0)), (2, 0, DVec2::new(0.0, t))] {
                    // The canonical edge that lands on `side` after r clockwise turns is side - r.
                    let widths_for = |side: usize, r: u8| {
                        let mut e = [0.0; 4];
                        for (d, v) in e.iter_mut().enumerate() {
                            *v = widths[(colour + 1 + d) % k];
                        }
                        e[(side + 4 - r as usize) % 4] = widths[colour];
                        e
                    };
                    let ga = TileGeometry::new(widths_for(side_a, ra), Shape::cross(2.5));
                    let gb = TileGeometry::new(widths_for(side_b, rb), Shape::cross(3.5));
                    let a = piece_outline(&[ga], 1, &params).rotated(ra);
                    let b = shifted(&piece_outline(&[gb], 1, &params).rotated(rb), by);
                    let (mid, dir) = if side_a == 1 {
                        (DVec2::new(t, t / 2.0), DVec2::Y)
                    } else {
                        (DVec2::new(t / 2.0, t), DVec2::X)
                    };
                    let what = format!("colour {colour}, rotations {ra} {rb}, sides {side_a} {side_b}");
                    assert_mates(&a, &b, mid, dir, w, reach, c, 0.1, &what);
                }
            }
        }
    }
}

#[test]
fn neighbouring_pieces_of_a_plan_mate_along_every_shared_edge() {
    let opts = ExportOptions::default();
    let (t, c) = (opts.tile_mm, opts.clearance_mm);
    let outlines = piece_outlines(&PLAN, &opts).unwrap();
    let params = plan_outline_params(&PLAN, &opts).unwrap();
    let index = PLAN.type_index();
    let (cols, rows) = (PLAN.grid.cols, PLAN.grid.rows);
    // Which placement covers each cell, and each placement's outline on the wall.
    let mut owner = vec![usize::MAX; cols * rows];
    let mut placed = Vec::new();
    for (n, p) in PLAN.placements.iter().enumerate() {
        let ty = index[p.type_id.as_str()];
        let k = PLAN.tile_types[ty].size;
        for i in 0..k {
            for j in 0..k {
                owner[(p.row + i) * cols + p.col + j] = n;
            }
        }
        placed.push((
            shifted(&outlines[ty].rotated(p.rotation), DVec2::new(p.col as f64, p.row as f64) * t),
            ty,
            p.rotation,
        ));
    }
    let mut checked = 0;
    for r in 0..rows {
        for col in 0..cols {
            let a = owner[r * cols + col];
            for (dr, dc) in [(0, 1), (1, 0)] {
                let (r2, c2) = (r + dr, col + dc);
                if r2 >= rows || c2 >= cols || owner[r2 * cols + c2] == a {
                    continue;
                }
                let b = owner[r2 * cols + c2];
                // The colour of the shared unit edge, from a's edges as laid.
                let (pa, ty_a, rot_a) = (&PLAN.placements[a], placed[a].1, placed[a].2);
                let e: Edges = PLAN.tile_types[ty_a].edges.rotated(rot_a);
                let colour = if dc == 1 { e.east[r - pa.row] } else { e.south[col - pa.col] };
                let w = PLAN.edge_widths[colour as usize] * t;
                let reach = params.joint(w).reach();
                let (mid, dir) = if dc == 1 {
                    (DVec2::new((col + 1) as f64 * t, (r as f64 + 0.5) * t), DVec2::Y)
                } else {
                    (DVec2::new((col as f64 + 0.5) * t, (r + 1) as f64 * t), DVec2::X)
                };
                let what = format!("cells ({col}, {r}) and ({c2}, {r2})");
                assert_mates(&placed[a].0, &placed[b].0, mid, dir, w, reach, c, 0.3, &what);
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked} shared edges");
}

//! Robust polygon operations on piece outlines, by `i_overlay` (snap rounding on an integer grid,
//! so unions, offsets and the removal of self-intersections never fold or lose a region): the
//! clearance pulled off a piece's border, the kerf offset of the cut path, and the regions a cut
//! leaves (more than one: the piece falls apart).
//!
//! Outlines here are y-down with outer boundaries of positive shoelace area and holes negative;
//! `i_overlay` calls that counter-clockwise / clockwise in its own terms, the same sign.

use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

use super::outline::{Contour, signed_area};

/// Angle (radians) between the points of a round join.
const ROUND_STEP: f64 = std::f64::consts::PI / 24.0;
/// A point of an offset outline is smooth (inside a curve) where the outline turns by less than
/// this (radians) and its two pieces are of similar length.
const SMOOTH_TURN: f64 = 0.35;

type Path = Vec<[f64; 2]>;

fn to_paths(contours: &[Contour]) -> Vec<Path> {
    contours.iter().map(|c| c.pts.iter().map(|p| [p.x, p.y]).collect()).collect()
}

/// Shapes (an outer boundary, then its holes) back to contours, outer boundaries first in shape
/// order, then every hole; with smooth flags from the turning angle.
fn from_shapes(shapes: Vec<Vec<Path>>) -> (Vec<Contour>, usize) {
    let regions = shapes.len();
    let mut outer = Vec::new();
    let mut holes = Vec::new();
    for shape in shapes {
        for (i, path) in shape.into_iter().enumerate() {
            let pts = distinct_points(path.into_iter().map(|[x, y]| DVec2::new(x, y)));
            if pts.len() < 3 {
                continue;
            }
            let c = Contour { smooth: smooth_flags(&pts), pts };
            if i == 0 { outer.push(c) } else { holes.push(c) }
        }
    }
    // Largest region first, so that contour 0 is the piece's outer boundary.
    outer.sort_by(|a, b| signed_area(&b.pts).total_cmp(&signed_area(&a.pts)));
    outer.extend(holes);
    (outer, regions)
}

/// Points closer than this (mm) are one point: the files store single-precision coordinates (the
/// STL) or micrometres, where closer points would become one and leave a degenerate edge.
const SAME_POINT: f64 = 1e-3;

/// The points without those within [`SAME_POINT`] of the last one kept (and of the first).
fn distinct_points(pts: impl Iterator<Item = DVec2>) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::new();
    for p in pts {
        if out.last().is_none_or(|q| q.distance(p) >= SAME_POINT) {
            out.push(p);
        }
    }
    while out.len() > 1 && out[0].distance(*out.last().expect("points")) < SAME_POINT {
        out.pop();
    }
    out
}

fn smooth_flags(pts: &[DVec2]) -> Vec<bool> {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b, c) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            let (u, v) = (b - a, c - b);
            let (lu, lv) = (u.length(), v.length());
            if lu == 0.0 || lv == 0.0 {
                return false;
            }
            let turn = u.angle_to(v).abs();
            turn < SMOOTH_TURN && lu < 2.0 * lv && lv < 2.0 * lu
        })
        .collect()
}

/// The region the contours enclose (non-zero rule), without self-intersections: its contours and
/// how many separate regions it has.
pub fn simplify(contours: &[Contour]) -> (Vec<Contour>, usize) {
    from_shapes(to_paths(contours).simplify_shape(FillRule::NonZero))
}

/// The region moved outwards by `outer` along its outer boundaries and by `inner` along its holes
/// (negative: inwards), with round joins. Returns the contours and the number of regions.
pub fn offset(contours: &[Contour], outer: f64, inner: f64) -> (Vec<Contour>, usize) {
    if outer == 0.0 && inner == 0.0 {
        return simplify(contours);
    }
    // The region first made valid (offsets need simple, correctly oriented contours).
    let clean = to_paths(contours).simplify_shape(FillRule::NonZero);
    let mut shapes = Vec::new();
    for shape in clean {
        let style =
            OutlineStyle::new(outer).outer_offset(outer).inner_offset(inner).line_join(LineJoin::Round(ROUND_STEP));
        shapes.extend(shape.outline(&style));
    }
    // Offsets of separate regions may overlap again.
    let paths: Vec<Path> = shapes.into_iter().flatten().collect();
    from_shapes(paths.simplify_shape(FillRule::NonZero))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(lo: f64, hi: f64, hole: bool) -> Contour {
        let mut pts = vec![DVec2::new(lo, lo), DVec2::new(hi, lo), DVec2::new(hi, hi), DVec2::new(lo, hi)];
        // y down: (lo, lo) -> (hi, lo) -> (hi, hi) is clockwise on screen, positive shoelace area.
        if hole {
            pts.reverse();
        }
        Contour { smooth: vec![false; 4], pts }
    }

    #[test]
    fn offsets_grow_and_shrink_outer_and_holes_separately() {
        let ring = [square(0.0, 10.0, false), square(4.0, 6.0, true)];
        let area = |c: &[Contour]| c.iter().map(|c| signed_area(&c.pts)).sum::<f64>();
        assert!((area(&ring) - 96.0).abs() < 1e-9);
        let (grown, n) = offset(&ring, 1.0, 1.0);
        assert_eq!(n, 1);
        // Outer 10 -> 12 with round corners (~144 - (4 - pi)), hole 2 -> 0 (closed up).
        assert!(grown.len() == 1 && (area(&grown) - (144.0 - 4.0 + std::f64::consts::PI)).abs() < 0.05);
        let (shrunk, n) = offset(&ring, -0.5, 0.0);
        assert_eq!((n, shrunk.len()), (1, 2));
        assert!((area(&shrunk) - (81.0 - 4.0)).abs() < 1e-6, "{}", area(&shrunk));
        // Two squares joined by a thin bridge fall apart when it is offset away.
        let bridge = Contour {
            pts: vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(4.0, 0.0),
                DVec2::new(4.0, 1.8),
                DVec2::new(6.0, 1.8),
                DVec2::new(6.0, 0.0),
                DVec2::new(10.0, 0.0),
                DVec2::new(10.0, 4.0),
                DVec2::new(6.0, 4.0),
                DVec2::new(6.0, 2.2),
                DVec2::new(4.0, 2.2),
                DVec2::new(4.0, 4.0),
                DVec2::new(0.0, 4.0),
            ],
            smooth: vec![false; 12],
        };
        assert_eq!(offset(std::slice::from_ref(&bridge), -0.25, -0.25).1, 2);
        assert_eq!(offset(std::slice::from_ref(&bridge), -0.1, -0.1).1, 1);
        assert_eq!(simplify(std::slice::from_ref(&bridge)).1, 1);
    }
}

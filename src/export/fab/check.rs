//! The manufacturability check of a piece (section 6: "a minimum density value is required to keep
//! the result fabricable"; the paper cuts with a 0.1 mm minimum feature): every black part at least
//! the minimum feature wide, every white gap inside a piece at least the kerf (the beam cannot cut a
//! narrower slot), and no boundary crossing another (a joint that cuts through its band would leave
//! part of the tile loose, or a tab that runs into a hole).
//!
//! Widths are measured across the outline: from points every half width along each boundary to the
//! nearest boundary piece that is not just the same boundary around a corner (more than two widths
//! away along it); the midpoint of the two says whether the narrow place is black or white.

use glam::DVec2;

use super::outline::{Contour, PieceOutline, point_segment};

/// Bucket side of the spatial grid (mm), at least.
const MIN_BUCKET: f64 = 0.5;

/// What is wrong at a place of a piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Problem {
    /// A black part narrower than the minimum feature.
    ThinBlack,
    /// A white gap narrower than the kerf.
    NarrowWhite,
    /// Two boundaries cross: the outline is not one part.
    Crossing,
    /// The piece, or its cut path after the kerf offset, is more than one region: it falls apart.
    Fragment,
    /// Two neighbouring pieces of the plan come closer than the clearance (or overlap).
    NeighbourGap,
}

impl Problem {
    pub fn name(self) -> &'static str {
        match self {
            Problem::ThinBlack => "thin-black",
            Problem::NarrowWhite => "narrow-white",
            Problem::Crossing => "crossing",
            Problem::Fragment => "fragment",
            Problem::NeighbourGap => "neighbour-gap",
        }
    }
}

/// One place of a piece that cannot be made: where (mm, the piece's canonical frame) and how wide
/// it is there (0 for crossings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violation {
    pub problem: Problem,
    pub at: DVec2,
    pub width: f64,
}

struct Seg {
    a: DVec2,
    b: DVec2,
    contour: usize,
    /// Index along its contour and arc length at `a`.
    index: usize,
    arc: f64,
}

/// A uniform grid of buckets holding the segments that overlap them.
struct Grid {
    lo: DVec2,
    cell: f64,
    dims: (usize, usize),
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(segs: &[Seg], lo: DVec2, hi: DVec2, cell: f64) -> Grid {
        let dims = (((hi.x - lo.x) / cell) as usize + 1, ((hi.y - lo.y) / cell) as usize + 1);
        let mut grid = Grid { lo, cell, dims, start: Vec::new(), items: Vec::new() };
        let ranges: Vec<_> = segs.iter().map(|s| grid.cell_range(s.a.min(s.b), s.a.max(s.b))).collect();
        let cells = |&(x0, x1, y0, y1): &(usize, usize, usize, usize)| {
            (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| y * dims.0 + x))
        };
        // Counts per cell at c + 1, then prefix sums: the start of cell c's items at c.
        let mut start = vec![0u32; dims.0 * dims.1 + 1];
        for r in &ranges {
            cells(r).for_each(|c| start[c + 1] += 1);
        }
        for c in 1..start.len() {
            start[c] += start[c - 1];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[start.len() - 1] as usize];
        for (i, r) in ranges.iter().enumerate() {
            for c in cells(r) {
                items[fill[c] as usize] = i as u32;
                fill[c] += 1;
            }
        }
        grid.start = start;
        grid.items = items;
        grid
    }

    fn cell_range(&self, lo: DVec2, hi: DVec2) -> (usize, usize, usize, usize) {
        let f = |v: f64, o: f64, n: usize| (((v - o) / self.cell).floor().max(0.0) as usize).min(n - 1);
        (
            f(lo.x, self.lo.x, self.dims.0),
            f(hi.x, self.lo.x, self.dims.0),
            f(lo.y, self.lo.y, self.dims.1),
            f(hi.y, self.lo.y, self.dims.1),
        )
    }

    fn for_cells(&self, lo: DVec2, hi: DVec2, mut f: impl FnMut(usize)) {
        let (x0, x1, y0, y1) = self.cell_range(lo, hi);
        for y in y0..=y1 {
            for x in x0..=x1 {
                f(y * self.dims.0 + x);
            }
        }
    }

    fn items_in(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

/// Every place of `piece` (its nominal outline, before kerf compensation) that breaks the rules:
/// black narrower than `min_feature`, white narrower than `kerf`, crossing boundaries. Nearby
/// findings of one kind are reported once, at the narrowest place.
pub fn check(piece: &PieceOutline, min_feature: f64, kerf: f64) -> Vec<Violation> {
    check_in(piece, min_feature, kerf, None)
}

/// The problems of a cut path (the part offset by half the kerf): crossings and more than one
/// region.
pub fn check_cut(cut: &PieceOutline) -> Vec<Violation> {
    let mut found: Vec<Violation> =
        cut.crossings.iter().map(|&at| Violation { problem: Problem::Crossing, at, width: 0.0 }).collect();
    if cut.regions != 1 {
        found.push(Violation { problem: Problem::Fragment, at: fragment_at(cut), width: cut.regions as f64 });
    }
    found
}

/// Where to point at a piece of several regions: the first point of its second outer boundary.
fn fragment_at(piece: &PieceOutline) -> DVec2 {
    piece.contours.get(1).or(piece.contours.first()).and_then(|c| c.pts.first().copied()).unwrap_or(DVec2::ZERO)
}

/// [`check`] restricted to the boundary pieces that meet `window` (min, max), when given.
pub fn check_in(piece: &PieceOutline, min_feature: f64, kerf: f64, window: Option<(DVec2, DVec2)>) -> Vec<Violation> {
    let reach = min_feature.max(kerf);
    let mut segs = Vec::new();
    let mut perimeter = Vec::new();
    for (ci, c) in piece.contours.iter().enumerate() {
        let n = c.pts.len();
        let mut arc = 0.0;
        for i in 0..n {
            let (a, b) = (c.pts[i], c.pts[(i + 1) % n]);
            segs.push(Seg { a, b, contour: ci, index: i, arc });
            arc += a.distance(b);
        }
        perimeter.push(arc);
    }
    let (lo, hi) = piece.bounds();
    let grid = Grid::new(&segs, lo - DVec2::splat(reach), hi + DVec2::splat(reach), reach.max(MIN_BUCKET));
    let mut found: Vec<Violation> = Vec::new();
    let mut seen = vec![usize::MAX; segs.len()];
    let mut stamp = 0;
    for s in &segs {
        if let Some((lo, hi)) = window
            && (s.a.max(s.b).cmplt(lo).any() || s.a.min(s.b).cmpgt(hi).any())
        {
            continue;
        }
        let len = s.a.distance(s.b);
        let samples = ((2.0 * len / reach).ceil() as usize).max(1);
        for k in 0..samples {
            let u = k as f64 / samples as f64;
            let p = s.a.lerp(s.b, u);
            let arc_p = s.arc + u * len;
            stamp += 1;
            grid.for_cells(p - DVec2::splat(reach), p + DVec2::splat(reach), |c| {
                for &q in grid.items_in(c) {
                    let q = q as usize;
                    if seen[q] == stamp {
                        continue;
                    }
                    seen[q] = stamp;
                    let t = &segs[q];
                    let d = point_segment(p, t.a, t.b);
                    if d >= reach {
                        continue;
                    }
                    let tl = t.a.distance(t.b);
                    let foot = if tl > 0.0 {
                        t.a.lerp(t.b, ((p - t.a).dot(t.b - t.a) / (tl * tl)).clamp(0.0, 1.0))
                    } else {
                        t.a
                    };
                    if t.contour == s.contour {
                        let along = (t.arc + t.a.distance(foot) - arc_p).abs();
                        if along.min(perimeter[s.contour] - along) <= 2.0 * reach {
                            continue;
                        }
                    }
                    let mid = (p + foot) / 2.0;
                    let black = piece.contains(mid);
                    if black && d < min_feature {
                        found.push(Violation { problem: Problem::ThinBlack, at: mid, width: d });
                    } else if !black && d < kerf {
                        found.push(Violation { problem: Problem::NarrowWhite, at: mid, width: d });
                    }
                }
            });
        }
    }
    for &at in &piece.crossings {
        found.push(Violation { problem: Problem::Crossing, at, width: 0.0 });
    }
    found.extend(crossings(&piece.contours).into_iter().map(|at| Violation {
        problem: Problem::Crossing,
        at,
        width: 0.0,
    }));
    if piece.regions != 1 {
        found.push(Violation { problem: Problem::Fragment, at: fragment_at(piece), width: piece.regions as f64 });
    }
    merge(found, 2.0 * reach)
}

/// Every point where two boundary pieces of `contours` cross that are not neighbours along their
/// contour (a loop, or two boundaries through each other).
pub fn crossings(contours: &[Contour]) -> Vec<DVec2> {
    let mut segs = Vec::new();
    for (ci, c) in contours.iter().enumerate() {
        let n = c.pts.len();
        for i in 0..n {
            segs.push(Seg { a: c.pts[i], b: c.pts[(i + 1) % n], contour: ci, index: i, arc: 0.0 });
        }
    }
    if segs.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = segs.iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(l, h), s| {
        (l.min(s.a.min(s.b)), h.max(s.a.max(s.b)))
    });
    let grid = Grid::new(&segs, lo, hi, ((hi - lo).max_element() / 64.0).max(MIN_BUCKET));
    let mut seen = vec![usize::MAX; segs.len()];
    let mut found = Vec::new();
    for (i, s) in segs.iter().enumerate() {
        grid.for_cells(s.a.min(s.b), s.a.max(s.b), |c| {
            for &q in grid.items_in(c) {
                let q = q as usize;
                if q <= i || seen[q] == i {
                    continue;
                }
                seen[q] = i;
                let t = &segs[q];
                let n = contours[s.contour].pts.len();
                let neighbours = t.contour == s.contour
                    && ((t.index + 1) % n == s.index || (s.index + 1) % n == t.index || t.index == s.index);
                if !neighbours && let Some(x) = crossing(s.a, s.b, t.a, t.b) {
                    found.push(x);
                }
            }
        });
    }
    found
}

/// The point where segments `a b` and `c d` properly cross.
fn crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<DVec2> {
    let (r, s) = (b - a, d - c);
    let den = r.perp_dot(s);
    if den == 0.0 {
        return None;
    }
    let t = (c - a).perp_dot(s) / den;
    let u = (c - a).perp_dot(r) / den;
    (t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0).then(|| a + t * r)
}

/// One finding per kind and neighbourhood of side `radius`: the narrowest.
fn merge(mut found: Vec<Violation>, radius: f64) -> Vec<Violation> {
    found.sort_by(|a, b| a.problem.cmp(&b.problem).then(a.width.total_cmp(&b.width)));
    let mut kept: Vec<Violation> = Vec::new();
    for v in found {
        if !kept.iter().any(|k| k.problem == v.problem && k.at.distance(v.at) < radius) {
            kept.push(v);
        }
    }
    kept.sort_by(|a, b| a.problem.cmp(&b.problem).then(a.at.y.total_cmp(&b.at.y)).then(a.at.x.total_cmp(&b.at.x)));
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fab::outline::{OutlineParams, piece_outline};
    use crate::tile::{Shape, TileGeometry};

    fn piece(widths: [f64; 4], shape: Shape, joint_mm: f64) -> PieceOutline {
        let p = OutlineParams { tile_mm: 30.0, joint_mm, clearance_mm: 0.05, joints: Vec::new() };
        piece_outline(&[TileGeometry::new(widths, shape)], 1, &p)
    }

    #[test]
    fn a_sound_tile_passes() {
        let o = piece([0.034, 0.28, 0.678, 0.28], Shape::cross(2.0), 2.5);
        assert_eq!(check(&o, 0.1, 0.1), vec![]);
    }

    #[test]
    fn thin_parts_narrow_gaps_and_crossings_are_found_where_they_are() {
        let o = piece([0.034, 0.28, 0.678, 0.28], Shape::cross(2.0), 2.5);
        // The hook's finger on the 1 mm north edge is about 0.28 mm wide.
        let thin = check(&o, 0.4, 0.1);
        assert!(!thin.is_empty() && thin.iter().all(|v| v.problem == Problem::ThinBlack));
        assert!(thin.iter().all(|v| v.at.y < 3.0 && (v.at.x - 15.0).abs() < 1.0), "{thin:?}");
        // A kerf wider than the slots of the joints.
        assert!(check(&o, 0.1, 0.8).iter().any(|v| v.problem == Problem::NarrowWhite));
        // A joint as deep as the thin band is long runs its slot through the bite.
        let deep = piece([0.034, 0.28, 0.678, 0.28], Shape::ring(2.0, 0.3), 9.0);
        assert!(check(&deep, 0.1, 0.1).iter().any(|v| v.problem == Problem::Crossing));
    }
}

//! The cut outline of a piece (sections 4.1, 4.3 and 6): the black structure of its `k x k` cells
//! at physical size, as closed boundaries, with a joint on the black segment of every edge of its
//! border.
//!
//! The union of the cells is traced directly rather than computed: inside a combined tile two cells
//! share the black segment of their common edge, so the white around a grid vertex inside the tile
//! is the four corner bites that meet there (a hole), and the white at a vertex on the border the
//! two bites beside it (part of the outer boundary). Every point is one the density was computed
//! from (the flattened bites and holes of [`TileGeometry::outline`]), scaled to millimetres; the
//! joints add as much area across an edge as their slots take away.

use glam::DVec2;

use super::joint::{self, Joint};
use super::poly;
use crate::tile::TileGeometry;

/// Points closer than this (mm) are one point.
const SAME_POINT: f64 = 1e-9;

/// One closed boundary of a piece, in millimetres, y downwards.
#[derive(Clone, Debug, PartialEq)]
pub struct Contour {
    pub pts: Vec<DVec2>,
    /// Per point: whether it lies inside a smooth curve (false at corners), so that writers can
    /// turn the runs between corners back into curves.
    pub smooth: Vec<bool>,
}

/// The outline of one tile type, in its canonical orientation, the piece's square at
/// `[0, side] x [0, side]`.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceOutline {
    /// Side in unit cells.
    pub size: usize,
    /// Side in millimetres.
    pub side: f64,
    /// The outer boundary first, with positive signed area (clockwise on screen), then the holes,
    /// with negative signed area, so that the non-zero rule fills the part. A piece that would fall
    /// apart has several outer boundaries, largest first, then all holes.
    pub contours: Vec<Contour>,
    /// Separate black regions (1 for a piece that holds together).
    pub regions: usize,
    /// Where the traced outline crossed itself before it was resolved into regions (a joint cut
    /// through a thin band or into a hole).
    pub crossings: Vec<DVec2>,
}

/// Sizes (mm) that fix the outline of a piece.
#[derive(Clone, Debug, PartialEq)]
pub struct OutlineParams {
    pub tile_mm: f64,
    pub joint_mm: f64,
    pub clearance_mm: f64,
    /// The joint of each edge segment width (mm) that has been chosen for (see
    /// [`super::joint::choose`]); other widths get [`Joint::preferred`].
    pub joints: Vec<(f64, Joint)>,
}

impl OutlineParams {
    /// The sizes, with no joint chosen yet (each plan chooses its own).
    pub fn new(tile_mm: f64, joint_mm: f64, clearance_mm: f64) -> OutlineParams {
        OutlineParams { tile_mm, joint_mm, clearance_mm, joints: Vec::new() }
    }

    /// The joint of an edge segment `width` mm wide.
    pub fn joint(&self, width: f64) -> Joint {
        self.joints
            .iter()
            .find(|(w, _)| (w - width).abs() < 1e-9)
            .map_or_else(|| Joint::preferred(width, self.joint_mm), |&(_, j)| j)
    }
}

/// Signed shoelace area of a closed polygon.
pub fn signed_area(pts: &[DVec2]) -> f64 {
    let n = pts.len();
    (0..n).map(|i| pts[i].perp_dot(pts[(i + 1) % n])).sum::<f64>() / 2.0
}

/// A contour being traced; consecutive equal points are merged.
#[derive(Default)]
struct Trace {
    pts: Vec<DVec2>,
    smooth: Vec<bool>,
}

impl Trace {
    /// Appends `pts`; when the first coincides with the last point so far, the two are one point,
    /// smooth if `join_smooth`.
    fn extend(&mut self, pts: impl IntoIterator<Item = (DVec2, bool)>, join_smooth: bool) {
        for (i, (p, s)) in pts.into_iter().enumerate() {
            match self.pts.last() {
                Some(&last) if i == 0 && last.distance(p) < SAME_POINT => {
                    *self.smooth.last_mut().expect("a last point") = join_smooth;
                }
                _ => {
                    self.pts.push(p);
                    self.smooth.push(s);
                }
            }
        }
    }

    fn close(mut self, join_smooth: bool) -> Contour {
        if self.pts.len() > 1 && self.pts[0].distance(*self.pts.last().expect("points")) < SAME_POINT {
            self.pts.pop();
            self.smooth.pop();
            self.smooth[0] = join_smooth;
        }
        Contour { pts: self.pts, smooth: self.smooth }
    }
}

/// Where edge `side` of the cell at `(row, col)` has its segment's midpoint, the direction the
/// outline runs along it (clockwise on screen) and its outward normal, in cell units.
fn edge_frame(row: usize, col: usize, side: usize) -> (DVec2, DVec2, DVec2) {
    let (x, y) = (col as f64, row as f64);
    match side {
        0 => (DVec2::new(x + 0.5, y), DVec2::X, DVec2::NEG_Y),
        1 => (DVec2::new(x + 1.0, y + 0.5), DVec2::Y, DVec2::X),
        2 => (DVec2::new(x + 0.5, y + 1.0), DVec2::NEG_X, DVec2::Y),
        _ => (DVec2::new(x, y + 0.5), DVec2::NEG_Y, DVec2::NEG_X),
    }
}

/// The outline of a `k x k` piece made of `cells` (row-major, canonical orientation).
pub fn piece_outline(cells: &[TileGeometry], k: usize, p: &OutlineParams) -> PieceOutline {
    piece_outline_with(cells, k, p, &|w, _, _| p.joint(w))
}

/// [`piece_outline`] with the joint of each border edge given by `joint(width, cell, side)`.
pub fn piece_outline_with(
    cells: &[TileGeometry],
    k: usize,
    p: &OutlineParams,
    joint_of: &dyn Fn(f64, usize, usize) -> Joint,
) -> PieceOutline {
    let t = p.tile_mm;
    let outlines: Vec<_> = cells.iter().map(|g| g.outline()).collect();
    let to_mm = |row: usize, col: usize, q: DVec2| DVec2::new((col as f64 + q.x) * t, (row as f64 + q.y) * t);
    // Corner bite c of a cell (between its edges c and c + 1), ends at corners, smooth inside.
    let bite = |row: usize, col: usize, c: usize| {
        let outer = &outlines[row * k + col].outer;
        let n = outer.len() / 4;
        let b = &outer[c * n..(c + 1) * n];
        b.iter().enumerate().map(move |(i, &q)| (to_mm(row, col, q), i != 0 && i + 1 != n))
    };
    let edge = |row: usize, col: usize, side: usize| {
        let w = cells[row * k + col].widths[side] * t;
        let (curve, smooth) = joint::curve(w, joint_of(w, row * k + col, side));
        let (m, d, n) = edge_frame(row, col, side);
        let m = m * t;
        curve.into_iter().zip(smooth).map(move |(q, s)| (m + q.x * d + q.y * n, s))
    };
    // The border, clockwise on screen: along each side its cells' segments, with the two bites
    // between neighbouring cells and one bite at each corner of the piece.
    let mut outer = Trace::default();
    for side in 0..4 {
        let along: Vec<(usize, usize)> = match side {
            0 => (0..k).map(|j| (0, j)).collect(),
            1 => (0..k).map(|i| (i, k - 1)).collect(),
            2 => (0..k).rev().map(|j| (k - 1, j)).collect(),
            _ => (0..k).rev().map(|i| (i, 0)).collect(),
        };
        for (n, &(row, col)) in along.iter().enumerate() {
            outer.extend(edge(row, col, side), false);
            outer.extend(bite(row, col, side), false);
            if let Some(&(r2, c2)) = along.get(n + 1) {
                outer.extend(bite(r2, c2, (side + 3) % 4), true);
            }
        }
    }
    let mut contours = vec![outer.close(false)];
    // The white around each grid vertex inside the piece: four bites, one smooth closed curve.
    for vi in 1..k {
        for vj in 1..k {
            let mut hole = Trace::default();
            hole.extend(bite(vi - 1, vj - 1, 1), true);
            hole.extend(bite(vi, vj - 1, 0), true);
            hole.extend(bite(vi, vj, 3), true);
            hole.extend(bite(vi - 1, vj, 2), true);
            contours.push(hole.close(true));
        }
    }
    // The central holes of `ring` cells, turned to run against the outer boundary.
    for (idx, o) in outlines.iter().enumerate() {
        if let Some(h) = &o.hole {
            let (row, col) = (idx / k, idx % k);
            let pts: Vec<DVec2> = h.iter().rev().map(|&q| to_mm(row, col, q)).collect();
            contours.push(Contour { smooth: vec![true; pts.len()], pts });
        }
    }
    // The traced outline is exact where neighbours meet (their joints are one curve); each piece
    // then gives up half the clearance all along its border (holes keep their size), so that
    // neighbours have the clearance between them everywhere, not only at the joints.
    let crossings = super::check::crossings(&contours);
    if p.clearance_mm == 0.0 && crossings.is_empty() {
        // A simple outline already: one region (the holes lie inside it), exact smooth flags.
        return PieceOutline { size: k, side: k as f64 * t, contours, regions: 1, crossings };
    }
    let (contours, regions) = poly::offset(&contours, -p.clearance_mm / 2.0, 0.0);
    PieceOutline { size: k, side: k as f64 * t, contours, regions, crossings }
}

impl PieceOutline {
    /// Black area in mm^2.
    pub fn area(&self) -> f64 {
        self.contours.iter().map(|c| signed_area(&c.pts)).sum()
    }

    /// The path a cutter follows: every boundary moved half a kerf away from the material (round
    /// joins, self-intersections resolved), and how many regions it encloses.
    pub fn kerfed(&self, kerf_mm: f64) -> PieceOutline {
        let (contours, regions) = poly::offset(&self.contours, kerf_mm / 2.0, kerf_mm / 2.0);
        let crossings = super::check::crossings(&contours);
        PieceOutline { contours, regions, crossings, ..self.clone() }
    }

    /// The outline after `r` clockwise quarter turns about the piece's centre (the plan's rotation
    /// convention: the square stays at `[0, side]^2`).
    pub fn rotated(&self, r: u8) -> PieceOutline {
        let s = self.side;
        let turn = |p: DVec2| (0..r % 4).fold(p, |q, _| DVec2::new(s - q.y, q.x));
        let contours = self
            .contours
            .iter()
            .map(|c| Contour { pts: c.pts.iter().map(|&p| turn(p)).collect(), ..c.clone() })
            .collect();
        PieceOutline { contours, ..self.clone() }
    }

    /// Bounding box (min, max) of every point.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let pts = self.contours.iter().flat_map(|c| c.pts.iter());
        pts.fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }

    /// Whether `q` is black (even-odd over every boundary).
    pub fn contains(&self, q: DVec2) -> bool {
        let mut inside = false;
        for c in &self.contours {
            let n = c.pts.len();
            for i in 0..n {
                let (a, b) = (c.pts[i], c.pts[(i + 1) % n]);
                if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from `q` to the nearest boundary.
    pub fn clearance(&self, q: DVec2) -> f64 {
        self.segments().map(|(a, b)| point_segment(q, a, b)).fold(f64::INFINITY, f64::min)
    }

    /// Every boundary piece `(from, to)`.
    pub fn segments(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        self.contours.iter().flat_map(|c| {
            let n = c.pts.len();
            (0..n).map(move |i| (c.pts[i], c.pts[(i + 1) % n]))
        })
    }
}

impl PieceOutline {
    /// Where a label of `chars` characters fits on the part: the first height of `heights` (mm,
    /// largest first) for which a box of 0.6 heights per character by one height, with a margin
    /// of `margin` mm round it, lies inside the black at one of a grid of sixteen points per cell
    /// side (eight for combined pieces), upright or else turned a quarter (for a vertical band); the point, the height and
    /// whether it is turned.
    pub fn label_fit(&self, chars: usize, heights: &[f64], margin: f64) -> Option<(DVec2, f64, bool)> {
        let steps = if self.size == 1 { 16 } else { 8 * self.size };
        let step = self.side / steps as f64;
        // Each black grid point with its distance to the boundary, farthest first.
        // Points on the grid lines, so that the centre lines of the cells (where their bands run)
        // are among them.
        let mut spots: Vec<(f64, DVec2)> = (0..steps * steps)
            .map(|i| DVec2::new((i % steps) as f64, (i / steps) as f64) * step)
            .filter(|&q| self.contains(q))
            .map(|q| (self.clearance(q), q))
            .collect();
        spots.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.y.total_cmp(&b.1.y)).then(a.1.x.total_cmp(&b.1.x)));
        let segs: Vec<(DVec2, DVec2)> = self.segments().collect();
        for &h in heights {
            for vertical in [false, true] {
                let mut half = DVec2::new(0.3 * h * chars as f64, 0.5 * h) + DVec2::splat(margin);
                if vertical {
                    half = DVec2::new(half.y, half.x);
                }
                // A box fits where the boundary stays out of it (its centre being black).
                let fits = |q: DVec2| {
                    let (lo, hi) = (q - half, q + half);
                    segs.iter().all(|&(a, b)| !segment_meets_box(a, b, lo, hi))
                };
                let found = spots.iter().take_while(|(d, _)| *d >= half.min_element()).find(|(_, q)| fits(*q));
                if let Some(&(_, q)) = found {
                    return Some((q, h, vertical));
                }
            }
        }
        None
    }
}

/// Whether segment `a b` meets the box `lo..hi` (Liang-Barsky clipping).
fn segment_meets_box(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-d.x, a.x - lo.x), (d.x, hi.x - a.x), (-d.y, a.y - lo.y), (d.y, hi.y - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Distance from `q` to the segment `a b`.
pub fn point_segment(q: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((q - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + t * ab).distance(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tile::Shape;

    const P: OutlineParams = OutlineParams { tile_mm: 30.0, joint_mm: 2.5, clearance_mm: 0.0, joints: Vec::new() };

    #[test]
    fn one_cell_keeps_its_density_with_joints() {
        for shape in [Shape::cross(2.0), Shape::ring(3.0, 0.12)] {
            let g = TileGeometry::new([0.034, 0.28, 0.678, 0.28], shape);
            let o = piece_outline(&[g], 1, &P);
            assert_eq!(o.contours.len(), 1 + (shape.hole_radius > 0.0) as usize);
            assert!(signed_area(&o.contours[0].pts) > 0.0);
            assert!(o.contours[1..].iter().all(|c| signed_area(&c.pts) < 0.0));
            // Tabs and slots are the same shape, so the area is the cell's.
            assert!((o.area() / 900.0 - g.density()).abs() < 1e-9, "{} vs {}", o.area() / 900.0, g.density());
        }
    }

    #[test]
    fn a_combined_piece_is_its_cells_with_one_hole_per_inner_vertex() {
        let w = [0.28, 0.678, 0.28, 0.678];
        let cells = vec![TileGeometry::new(w, Shape::cross(2.5)); 4];
        let o = piece_outline(&cells, 2, &P);
        assert_eq!(o.contours.len(), 2);
        assert!(o.contours[1].smooth.iter().all(|&s| s));
        let sum: f64 = cells.iter().map(|g| g.density() * 900.0).sum();
        assert!((o.area() - sum).abs() < 1e-6 * sum);
    }

    #[test]
    fn kerf_grows_the_part_by_half_a_kerf_all_round() {
        let g = TileGeometry::new([0.28; 4], Shape::ring(2.0, 0.1));
        let o = piece_outline(&[g], 1, &P);
        let k = o.kerfed(0.2);
        let perimeter: f64 = o.segments().map(|(a, b)| a.distance(b)).sum();
        let grown = k.area() - o.area();
        assert!((grown - 0.1 * perimeter).abs() < 0.02 * 0.1 * perimeter, "{grown} vs {}", 0.1 * perimeter);
        // Half a kerf from the part along curves; up to a miter's length at the corners.
        for c in &k.contours {
            for (&p, &smooth) in c.pts.iter().zip(&c.smooth) {
                let d = o.clearance(p);
                assert!(d > 0.099 && d < if smooth { 0.101 } else { 0.1 * 2f64.sqrt() + 1e-6 }, "{p}: {d}");
                assert!(!o.contains(p), "{p} is outside the part");
            }
        }
    }
}

//! Offsetting outlines: the joint clearance (each side of a joint pulled back by half of it) and the
//! kerf compensation (the cut path runs half a kerf outside the part, so that the part keeps its
//! drawn size once the beam has burnt its width away).
//!
//! A miter offset of the polyline: straight pieces move exactly, flattened curves within
//! `d (1 - cos(step / 2))` of the true offset, far below a micrometre for offsets of a tenth of a
//! millimetre. Offsets are small next to every feature the manufacturability check lets through, so
//! the offset outline does not fold over itself.

use glam::DVec2;

/// A miter is at most this many offsets long (only reached at corners sharper than ~30 degrees).
const MITER_LIMIT: f64 = 4.0;

/// Moves every point of `pts` by `d` along the normal `(e.y, -e.x)` of the pieces `e` beside it:
/// outwards for a loop of positive signed (shoelace) area, inwards for a negative one, whichever
/// way the y axis points. `closed` joins the last point to the first; an open polyline's ends move
/// along their one piece.
pub fn offset(pts: &[DVec2], d: f64, closed: bool) -> Vec<DVec2> {
    let n = pts.len();
    if n < 2 || d == 0.0 {
        return pts.to_vec();
    }
    let normal = |a: DVec2, b: DVec2| {
        let e = (b - a).normalize_or_zero();
        DVec2::new(e.y, -e.x)
    };
    (0..n)
        .map(|i| {
            let prev = if i > 0 {
                Some(pts[i - 1])
            } else if closed {
                Some(pts[n - 1])
            } else {
                None
            };
            let next = if i + 1 < n {
                Some(pts[i + 1])
            } else if closed {
                Some(pts[0])
            } else {
                None
            };
            let n1 = prev.map(|p| normal(p, pts[i])).filter(|v| *v != DVec2::ZERO);
            let n2 = next.map(|q| normal(pts[i], q)).filter(|v| *v != DVec2::ZERO);
            let shift = match (n1, n2) {
                (Some(a), Some(b)) => {
                    let m = (a + b).normalize_or_zero();
                    let cos = m.dot(a);
                    if m == DVec2::ZERO { a } else { m / cos.max(1.0 / MITER_LIMIT) }
                }
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => DVec2::ZERO,
            };
            pts[i] + d * shift
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fab::outline::signed_area;

    #[test]
    fn a_square_grows_by_the_offset_on_every_side() {
        let sq = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0)];
        assert!(signed_area(&sq) > 0.0);
        let out = offset(&sq, 0.1, true);
        assert!((signed_area(&out) - 1.44).abs() < 1e-12);
        assert!((out[0] - DVec2::new(-0.1, -0.1)).length() < 1e-12);
        let rev: Vec<DVec2> = sq.iter().rev().copied().collect();
        assert!((signed_area(&offset(&rev, 0.1, true)) + 0.64).abs() < 1e-12, "a hole shrinks");
        let open = offset(&sq[..2], 0.1, false);
        assert!((open[0] - DVec2::new(0.0, -0.1)).length() < 1e-12);
    }
}

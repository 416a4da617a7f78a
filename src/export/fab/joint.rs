//! The interlocking joints of section 6 ("Fabrication"): "two kinds of joints for shape interlocking
//! during assembly like for jigsaw puzzles. The 'hook' style joint is for thin edges, and rounded
//! tabs are designed for edges with enough space."
//!
//! A joint replaces the straight black segment of an edge by a curve from one end of the segment to
//! the other. The curve is point-symmetric about the segment's midpoint (a tab or hook on the first
//! half, the matching slot on the second), so the neighbour, which runs along the same edge in the
//! opposite direction, traces exactly the same curve: any two edges of the same colour mate, in any
//! rotation of either tile. Each side then pulls its outline back by half the clearance.

use glam::DVec2;

/// A half segment at least this many joint sizes long carries a rounded tab; shorter ones a hook.
pub const TAB_ROOM: f64 = 1.5;
/// How far a tab reaches across the edge, in joint sizes (neck plus head).
pub const TAB_REACH: f64 = 1.25;
/// How far a hook reaches across the edge, in joint sizes.
pub const HOOK_REACH: f64 = 0.8;
/// Straight pieces of a tab's round head.
const HEAD_SEGMENTS: usize = 24;

/// The two interlocks of section 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A finger with a barb, for edges too thin for a tab.
    Hook,
    /// A round head on a narrower neck.
    Tab,
}

/// The joint an edge segment `width` mm wide carries with joints of size `joint` mm.
pub fn kind(width: f64, joint: f64) -> JointKind {
    if width / 2.0 >= TAB_ROOM * joint { JointKind::Tab } else { JointKind::Hook }
}

/// How far the joint of a segment reaches into the neighbour (and its slot into the tile), in mm.
pub fn reach(width: f64, joint: f64) -> f64 {
    match kind(width, joint) {
        JointKind::Tab => TAB_REACH * joint,
        JointKind::Hook => HOOK_REACH * joint,
    }
}

/// The shared joint curve of a segment `width` mm wide, in edge coordinates `(t, h)`: `t` along
/// the edge in the direction the tile's outline runs (from `-width / 2` to `width / 2`), `h`
/// outwards, the tile's own material at `h < 0`. Returns the points and, per point, whether it lies
/// inside a smooth curve (false at corners).
pub fn curve(width: f64, joint: f64) -> (Vec<DVec2>, Vec<bool>) {
    let w = width;
    let mut half: Vec<(DVec2, bool)> = vec![(DVec2::new(-w / 2.0, 0.0), false)];
    match kind(w, joint) {
        JointKind::Tab => {
            // Head of radius r centred over the first half, on a neck of half-width a: the head is
            // wider than the neck, so the tab cannot be pulled out across the edge.
            let (r, a, e) = (0.5 * joint, 0.3 * joint, 0.35 * joint);
            let tc = -w / 4.0;
            let centre = DVec2::new(tc, e + (r * r - a * a).sqrt());
            half.push((DVec2::new(tc - a, 0.0), false));
            let start = (e - centre.y).atan2(-a) + std::f64::consts::TAU;
            let end = (e - centre.y).atan2(a);
            for i in 0..=HEAD_SEGMENTS {
                let phi = start + (end - start) * i as f64 / HEAD_SEGMENTS as f64;
                let smooth = i != 0 && i != HEAD_SEGMENTS;
                half.push((centre + r * DVec2::new(phi.cos(), phi.sin()), smooth));
            }
            half.push((DVec2::new(tc + a, 0.0), false));
        }
        JointKind::Hook => {
            // A finger over the first half, inset from the segment's end so that the neighbour
            // keeps a wall, with a barb that reaches past the midpoint over the neighbour's finger.
            let (inset, barb) = (w / 6.0, w / 6.0);
            let (len, head) = (HOOK_REACH * joint, HOOK_REACH * joint / 3.0);
            for p in
                [(inset - w / 2.0, 0.0), (inset - w / 2.0, len), (barb, len), (barb, len - head), (0.0, len - head)]
            {
                half.push((DVec2::new(p.0, p.1), false));
            }
        }
    }
    // The second half is the first turned half a turn about the midpoint, run backwards.
    let mirrored: Vec<(DVec2, bool)> = half.iter().rev().map(|&(p, s)| (-p, s)).collect();
    half.extend(mirrored);
    half.into_iter().unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_are_point_symmetric_and_span_the_segment() {
        for w in [1.0, 8.4, 20.3] {
            let (pts, smooth) = curve(w, 2.5);
            assert_eq!(pts.len(), smooth.len());
            assert_eq!(pts[0], DVec2::new(-w / 2.0, 0.0));
            assert_eq!(*pts.last().unwrap(), DVec2::new(w / 2.0, 0.0));
            let n = pts.len();
            for i in 0..n {
                assert!((pts[i] + pts[n - 1 - i]).length() < 1e-12, "w {w}: point {i}");
            }
            let reach = pts.iter().map(|p| p.y).fold(0.0, f64::max);
            assert!((reach - super::reach(w, 2.5)).abs() < 1e-9, "w {w}: reach {reach}");
        }
        assert_eq!(kind(1.0, 2.5), JointKind::Hook);
        assert_eq!(kind(8.4, 2.5), JointKind::Tab);
    }
}

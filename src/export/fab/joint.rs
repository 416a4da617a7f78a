//! The interlocking joints of section 6 ("Fabrication"): "two kinds of joints for shape interlocking
//! during assembly like for jigsaw puzzles. The 'hook' style joint is for thin edges, and rounded
//! tabs are designed for edges with enough space."
//!
//! A joint replaces the straight black segment of an edge by a curve from one end of the segment to
//! the other. The curve is point-symmetric about the segment's midpoint (a tab or hook on the first
//! half, the matching slot on the second), so the neighbour, which runs along the same edge in the
//! opposite direction, traces exactly the same curve: any two edges of the same colour mate, in any
//! rotation of either tile. Each side then pulls its outline back by half the clearance.

use std::collections::HashMap;

use glam::DVec2;
use rayon::prelude::*;

use super::check::check_in;
use super::outline::{OutlineParams, piece_outline_with};
use crate::tile::TileGeometry;

/// A half segment at least this many joint sizes long carries a rounded tab; shorter ones a hook.
pub const TAB_ROOM: f64 = 1.5;
/// How far a tab reaches across the edge, in joint sizes (neck plus head).
pub const TAB_REACH: f64 = 1.25;
/// How far a hook reaches across the edge, in joint sizes.
pub const HOOK_REACH: f64 = 0.8;
/// Straight pieces of a tab's round head.
const HEAD_SEGMENTS: usize = 24;
/// Joint sizes tried per kind, as fractions of the requested size, largest first.
const SCALES: [f64; 3] = [1.0, 0.75, 0.5];

/// The two interlocks of section 6, and the fallback where neither fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// A finger with a barb, for edges too thin for a tab.
    Hook,
    /// A round head on a narrower neck.
    Tab,
    /// No interlock: the straight segment, glued. Chosen only where no tab or hook fits the tiles
    /// that carry the edge's colour (it would cut through a thin band, into a hole, or be thinner
    /// than the minimum feature), so that no joint ever cuts a piece apart.
    Butt,
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Hook => "hook",
            JointKind::Tab => "tab",
            JointKind::Butt => "butt",
        }
    }
}

/// The joint of an edge colour: its kind and size (mm; a tab's head diameter, a hook reaches
/// [`HOOK_REACH`] of it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    pub size: f64,
}

impl Joint {
    pub const BUTT: Joint = Joint { kind: JointKind::Butt, size: 0.0 };

    /// The joint section 6 gives a segment `width` mm wide with joints of size `joint` mm.
    pub fn preferred(width: f64, joint: f64) -> Joint {
        Joint { kind: kind(width, joint), size: joint }
    }

    /// How far it reaches into the neighbour (and its slot into the tile), in mm.
    pub fn reach(self) -> f64 {
        match self.kind {
            JointKind::Tab => TAB_REACH * self.size,
            JointKind::Hook => HOOK_REACH * self.size,
            JointKind::Butt => 0.0,
        }
    }
}

/// The joints worth trying on a segment `width` mm wide, best first: tabs where the segment has
/// room for them, then hooks, each at `SCALES` of `joint`, then the butt edge.
pub fn candidates(width: f64, joint: f64) -> Vec<Joint> {
    let mut out = Vec::new();
    for kind in [JointKind::Tab, JointKind::Hook] {
        for s in SCALES {
            let size = s * joint;
            if kind == JointKind::Tab && width / 2.0 < TAB_ROOM * size {
                continue;
            }
            out.push(Joint { kind, size });
        }
    }
    out.push(Joint::BUTT);
    out
}

/// The kind of joint section 6 gives an edge segment `width` mm wide with joints of size `joint` mm.
pub fn kind(width: f64, joint: f64) -> JointKind {
    if width / 2.0 >= TAB_ROOM * joint { JointKind::Tab } else { JointKind::Hook }
}

/// How far the preferred joint of a segment reaches into the neighbour, in mm.
pub fn reach(width: f64, joint: f64) -> f64 {
    Joint::preferred(width, joint).reach()
}

/// The shared joint curve of a segment `width` mm wide, in edge coordinates `(t, h)`: `t` along
/// the edge in the direction the tile's outline runs (from `-width / 2` to `width / 2`), `h`
/// outwards, the tile's own material at `h < 0`. Returns the points and, per point, whether it lies
/// inside a smooth curve (false at corners).
pub fn curve(width: f64, joint: Joint) -> (Vec<DVec2>, Vec<bool>) {
    let w = width;
    let size = joint.size;
    let mut half: Vec<(DVec2, bool)> = vec![(DVec2::new(-w / 2.0, 0.0), false)];
    match joint.kind {
        JointKind::Butt => {
            return (vec![DVec2::new(-w / 2.0, 0.0), DVec2::new(w / 2.0, 0.0)], vec![false, false]);
        }
        JointKind::Tab => {
            // Head of radius r centred over the first half, on a neck of half-width a: the head is
            // wider than the neck, so the tab cannot be pulled out across the edge.
            let (r, a, e) = (0.5 * size, 0.3 * size, 0.35 * size);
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
            let (len, head) = (HOOK_REACH * size, HOOK_REACH * size / 3.0);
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

/// The joint of every edge segment width (mm) of `cells` (every cell of every piece to be cut):
/// per width, the first of its [`candidates`] that fits every cell with that width on any side,
/// where fitting means that the joint adds no finding of the manufacturability check near its edge
/// (the check of the cell with butt edges is the baseline: what the cell itself has) and leaves
/// the cell one region. The joint depends only on the width, so any two edges of the same colour
/// still mate; the butt edge always fits, so a piece never falls apart for its joints.
pub fn choose(cells: &[TileGeometry], p: &OutlineParams, min_feature: f64, kerf: f64) -> Vec<(f64, Joint)> {
    // The cells are checked as traced, without the clearance pulled off their borders (which
    // would need a polygon offset per trial): black parts then need the minimum feature plus the
    // clearance they will lose. The export checks every piece as cut, clearance included.
    let min_feature = min_feature + p.clearance_mm;
    let traced = OutlineParams { clearance_mm: 0.0, ..p.clone() };
    let p = &traced;
    let key = |g: &TileGeometry| {
        let w = g.widths.map(f64::to_bits);
        (w, g.shape.rule, g.shape.exponent.to_bits(), g.shape.hole_radius.to_bits())
    };
    let mut distinct: HashMap<_, TileGeometry> = HashMap::new();
    for g in cells {
        distinct.entry(key(g)).or_insert(*g);
    }
    let mut geoms: Vec<TileGeometry> = distinct.into_values().collect();
    geoms.sort_by(|a, b| key(a).partial_cmp(&key(b)).expect("no NaN keys"));
    let t = p.tile_mm;
    let mut widths: Vec<f64> = geoms.iter().flat_map(|g| g.widths.map(|w| w * t)).collect();
    widths.sort_by(f64::total_cmp);
    widths.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let butt = |_: f64, _: usize, _: usize| Joint::BUTT;
    // Per cell: its check with butt edges (the baseline).
    let baseline: Vec<_> = geoms
        .par_iter()
        .map(|g| {
            let o = piece_outline_with(std::slice::from_ref(g), 1, p, &butt);
            (check_in(&o, min_feature, kerf, None), o.regions)
        })
        .collect();
    let fits = |g: usize, side: usize, j: Joint| {
        let geom = &geoms[g];
        let w = geom.widths[side] * t;
        let one = |_: f64, _: usize, s: usize| if s == side { j } else { Joint::BUTT };
        let o = piece_outline_with(std::slice::from_ref(geom), 1, p, &one);
        let mid = match side {
            0 => DVec2::new(0.5, 0.0),
            1 => DVec2::new(1.0, 0.5),
            2 => DVec2::new(0.5, 1.0),
            _ => DVec2::new(0.0, 0.5),
        } * t;
        let r = DVec2::splat(w / 2.0 + j.reach() + 2.0 * min_feature.max(kerf) + p.clearance_mm);
        let near = |v: &super::check::Violation| (v.at - mid).abs().cmple(r).all();
        let found = check_in(&o, min_feature, kerf, Some((mid - r, mid + r)));
        let (base, regions) = &baseline[g];
        o.regions <= *regions && found.iter().filter(|v| near(v)).count() <= base.iter().filter(|v| near(v)).count()
    };
    widths
        .par_iter()
        .map(|&w| {
            let uses: Vec<(usize, usize)> = (0..geoms.len())
                .flat_map(|g| (0..4).map(move |s| (g, s)))
                .filter(|&(g, s)| (geoms[g].widths[s] * t - w).abs() < 1e-9)
                .collect();
            let joint = candidates(w, p.joint_mm)
                .into_iter()
                .find(|&j| j.kind == JointKind::Butt || uses.iter().all(|&(g, s)| fits(g, s, j)))
                .unwrap_or(Joint::BUTT);
            (w, joint)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_are_point_symmetric_and_span_the_segment() {
        for w in [1.0, 8.4, 20.3] {
            let (pts, smooth) = curve(w, Joint::preferred(w, 2.5));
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
        let butt = curve(3.0, Joint::BUTT).0;
        assert_eq!(butt, vec![DVec2::new(-1.5, 0.0), DVec2::new(1.5, 0.0)]);
        assert_eq!(*candidates(1.0, 2.5).last().unwrap(), Joint::BUTT);
        assert_eq!(candidates(8.4, 2.5)[0], Joint::preferred(8.4, 2.5));
    }
}

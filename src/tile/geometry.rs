//! Outline of an elementary tile: edge segments, superellipse corner bites, optional central hole.

use crate::Invalid;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Straight pieces each corner bite is flattened into. The density is the area of the flattened
/// polygon, and the renderer draws the same polygon, so this only sets how round the curves look.
const SEGMENTS_PER_BITE: usize = 48;
/// Straight pieces of the flattened central hole of the `ring` rule.
const SEGMENTS_PER_HOLE: usize = 96;

/// Connection rule joining the four edge segments into one black piece (section 4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Straight bands between opposite edges, crossing in the middle.
    Cross,
    /// Four arcs between adjacent edges around a central white hole.
    Ring,
}

/// Inner shape parameters of a tile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    pub rule: Rule,
    /// Superellipse exponent of the corner bites: 2 gives the paper's elliptic arcs, larger values
    /// square the bites (thinner bands), values towards 1 flatten them (bands swell in the middle).
    pub exponent: f64,
    /// Radius of the central hole (`ring` only; 0 for `cross`).
    pub hole_radius: f64,
}

impl Shape {
    pub fn cross(exponent: f64) -> Self {
        Shape { rule: Rule::Cross, exponent, hole_radius: 0.0 }
    }

    pub fn ring(exponent: f64, hole_radius: f64) -> Self {
        Shape { rule: Rule::Ring, exponent, hole_radius }
    }
}

/// A fully specified elementary tile: edge segment widths (north, east, south, west) and shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileGeometry {
    pub widths: [f64; 4],
    pub shape: Shape,
}

/// The black region as polygons in the unit square: an outer boundary and an optional hole.
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    pub outer: Vec<DVec2>,
    pub hole: Option<Vec<DVec2>>,
}

/// Tile corner `c` lies between edge `c` and edge `c + 1` (north-east, south-east, south-west,
/// north-west). Returns the corner point, the direction along edge `c` towards its segment, and the
/// direction along edge `c + 1` towards its segment.
fn corner_frame(c: usize) -> (DVec2, DVec2, DVec2) {
    match c {
        0 => (DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0), DVec2::new(0.0, 1.0)),
        1 => (DVec2::new(1.0, 1.0), DVec2::new(0.0, -1.0), DVec2::new(-1.0, 0.0)),
        2 => (DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0), DVec2::new(0.0, -1.0)),
        _ => (DVec2::new(0.0, 0.0), DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0)),
    }
}

impl TileGeometry {
    pub fn new(widths: [f64; 4], shape: Shape) -> Self {
        TileGeometry { widths, shape }
    }

    /// The outer boundary: clockwise (in y-down coordinates) from the left end of the north segment,
    /// along each edge segment and then around the corner bite to the next edge.
    fn outer(&self) -> Vec<DVec2> {
        let q = 2.0 / self.shape.exponent;
        // (sin, cos) of each point's angle, the same at every corner. The ends are set exactly:
        // cos(pi/2) is 6e-17 in floating point, and its 2/p-th power is far from 0.
        let angles: [(f64, f64); SEGMENTS_PER_BITE + 1] = std::array::from_fn(|i| match i {
            0 => (0.0, 1.0),
            SEGMENTS_PER_BITE => (1.0, 0.0),
            _ => (std::f64::consts::FRAC_PI_2 * i as f64 / SEGMENTS_PER_BITE as f64).sin_cos(),
        });
        let mut pts = Vec::with_capacity(4 * (SEGMENTS_PER_BITE + 1));
        for c in 0..4 {
            let (k, u, v) = corner_frame(c);
            let a = 0.5 - self.widths[c] / 2.0;
            let b = 0.5 - self.widths[(c + 1) % 4] / 2.0;
            // The bite curve K + a cos^(2/p) u + b sin^(2/p) v runs from the end of edge c's
            // segment (theta = 0) to the start of edge c+1's segment (theta = pi/2).
            for &(s, co) in &angles {
                pts.push(k + a * co.powf(q) * u + b * s.powf(q) * v);
            }
        }
        pts
    }

    fn hole(&self) -> Option<Vec<DVec2>> {
        (self.shape.rule == Rule::Ring && self.shape.hole_radius > 0.0).then(|| {
            let r = self.shape.hole_radius;
            (0..SEGMENTS_PER_HOLE)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / SEGMENTS_PER_HOLE as f64;
                    DVec2::new(0.5 + r * t.cos(), 0.5 + r * t.sin())
                })
                .collect()
        })
    }

    pub fn outline(&self) -> Outline {
        Outline { outer: self.outer(), hole: self.hole() }
    }

    /// Density = black area / tile area, exact for the flattened outline.
    pub fn density(&self) -> f64 {
        self.outline().area()
    }

    /// The area of the central hole (0 without one): a ring's density is its cross's (same widths
    /// and exponent, the same outer boundary) minus this, to the last bit.
    pub fn hole_area(&self) -> f64 {
        self.hole().as_deref().map_or(0.0, polygon_area)
    }

    /// Largest central hole that keeps a black ring at least `min_feature` wide.
    pub fn max_hole_radius(widths: [f64; 4], exponent: f64, min_feature: f64) -> f64 {
        let outer = TileGeometry::new(widths, Shape::cross(exponent)).outer();
        distance_to_polygon(DVec2::splat(0.5), &outer) - min_feature
    }

    /// Checks the fabrication rules of section 4.1 and the issue: edge segments at least
    /// `min_feature` wide and leaving white on both sides, bites that meet the edges perpendicularly,
    /// and for `ring` a hole at least `min_feature` across inside a ring at least `min_feature` wide.
    pub fn check(&self, min_feature: f64) -> Result<(), Invalid> {
        for (edge, &w) in self.widths.iter().enumerate() {
            if !(w >= min_feature - 1e-12 && w <= 1.0 - 2.0 * min_feature) {
                return Err(
                    format!("edge {edge} width {w} outside [{min_feature}, {}]", 1.0 - 2.0 * min_feature).into()
                );
            }
        }
        let p = self.shape.exponent;
        if !(p > 1.0 && p.is_finite()) {
            return Err(format!("bite exponent {p} must be finite and above 1").into());
        }
        match self.shape.rule {
            Rule::Cross if self.shape.hole_radius != 0.0 => Err("a cross tile has no hole".into()),
            Rule::Cross => Ok(()),
            Rule::Ring => {
                let r = self.shape.hole_radius;
                let r_max = Self::max_hole_radius(self.widths, p, min_feature);
                if 2.0 * r < min_feature - 1e-12 || r > r_max + 1e-12 {
                    Err(format!("hole radius {r} outside [{}, {r_max}]", min_feature / 2.0).into())
                } else {
                    Ok(())
                }
            }
        }
    }
}

impl Outline {
    /// Black area: the outer polygon's area minus the hole's (shoelace formula).
    pub fn area(&self) -> f64 {
        polygon_area(&self.outer) - self.hole.as_deref().map_or(0.0, polygon_area)
    }

    /// Every polygon of the outline (outer first), for renderers and exporters.
    pub fn rings(&self) -> impl Iterator<Item = &[DVec2]> {
        std::iter::once(self.outer.as_slice()).chain(self.hole.as_deref())
    }
}

/// Unsigned area of a simple polygon.
pub fn polygon_area(pts: &[DVec2]) -> f64 {
    let n = pts.len();
    let twice: f64 = (0..n).map(|i| pts[i].perp_dot(pts[(i + 1) % n])).sum();
    twice.abs() / 2.0
}

fn distance_to_polygon(q: DVec2, pts: &[DVec2]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (a + t * ab - q).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Area of a superellipse quadrant with semi-axes a, b: a b Gamma(1+1/p)^2 / Gamma(1+2/p).
    fn quadrant(a: f64, b: f64, p: f64) -> f64 {
        // Lanczos approximation (g = 7), accurate to ~1e-13 for the arguments used here.
        fn gamma(x: f64) -> f64 {
            const C: [f64; 9] = [
                0.999_999_999_999_809_9,
                676.520_368_121_885_1,
                -1_259.139_216_722_402_8,
                771.323_428_777_653_1,
                -176.615_029_162_140_6,
                12.507_343_278_686_905,
                -0.138_571_095_265_720_12,
                9.984_369_578_019_572e-6,
                1.505_632_735_149_311_6e-7,
            ];
            let x = x - 1.0;
            let t = x + 7.5;
            let s: f64 = C[0] + (1..9).map(|i| C[i] / (x + i as f64)).sum::<f64>();
            (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * s
        }
        a * b * gamma(1.0 + 1.0 / p).powi(2) / gamma(1.0 + 2.0 / p)
    }

    #[test]
    fn cross_density_matches_the_superellipse_formula() {
        for &(w, p) in &[([0.1, 0.3, 0.5, 0.2], 2.0), ([0.6, 0.6, 0.6, 0.6], 6.0), ([0.05, 0.4, 0.05, 0.4], 1.5)] {
            let g = TileGeometry::new(w, Shape::cross(p));
            let bites: f64 = (0..4).map(|c| quadrant(0.5 - w[c] / 2.0, 0.5 - w[(c + 1) % 4] / 2.0, p)).sum();
            // Flattening only removes white (chords lie inside each convex bite), by well under 0.5%.
            let exact = 1.0 - bites;
            assert!((g.density() - exact).abs() < 0.005 * exact, "{} vs {exact}", g.density());
        }
    }

    #[test]
    fn ring_removes_its_hole_area() {
        let w = [0.6; 4];
        let cross = TileGeometry::new(w, Shape::cross(4.0)).density();
        let ring = TileGeometry::new(w, Shape::ring(4.0, 0.2)).density();
        let hole = std::f64::consts::PI * 0.04;
        assert!((cross - ring - hole).abs() < 0.002, "{cross} {ring}");
    }

    #[test]
    fn check_rejects_thin_rings_and_thin_edges() {
        let w = [0.3; 4];
        let r_max = TileGeometry::max_hole_radius(w, 4.0, 0.03);
        assert!(TileGeometry::new(w, Shape::ring(4.0, r_max)).check(0.03).is_ok());
        assert!(TileGeometry::new(w, Shape::ring(4.0, r_max + 0.01)).check(0.03).is_err());
        assert!(TileGeometry::new([0.01, 0.3, 0.3, 0.3], Shape::cross(4.0)).check(0.03).is_err());
    }
}

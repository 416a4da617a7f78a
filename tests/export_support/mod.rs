//! Helpers of the fabrication tests: a small multi-scale plan made from an image, SVG render-back
//! with resvg, areas of SVG paths and connected components.
#![allow(dead_code)]

use std::sync::LazyLock;

use resvg::{tiny_skia, usvg};
use wangfab::export::fab::{CUT_COLOUR, ExportOptions};
use wangfab::matching::CpuScorer;
use wangfab::plan::{Plan, validate};
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{MultiScaleOptions, tile_at};

use crate::common::{image_map, linear};

pub static SET: LazyLock<TileSet> = LazyLock::new(|| {
    let mut set = TileSet::build(TileSetParams::default()).unwrap();
    set.add_rcs(&[4, 2], Generator::Exact, 0);
    set
});

/// The coins image at `cols` columns, tiled with 4x4, 2x2 and 1x1 tiles.
pub fn plan(cols: usize) -> Plan {
    let map = image_map(&SET, "coins.png", cols);
    let opts = MultiScaleOptions::default();
    let plan = tile_at(&SET, &map, linear(&SET), &opts, &CpuScorer, opts.psi).plan;
    validate(&plan).unwrap();
    plan
}

/// A 20-column plan with pieces of every size.
pub static PLAN: LazyLock<Plan> = LazyLock::new(|| plan(20));

/// Export options for render-back: no kerf, so that the cut path is the part itself.
pub fn no_kerf() -> ExportOptions {
    ExportOptions { kerf_mm: 0.0, ..ExportOptions::default() }
}

/// The SVG with its cut paths filled black (non-zero rule) and unstroked, as the part will be.
pub fn filled(svg: &str) -> String {
    let from = format!(r#"fill="none" stroke="{CUT_COLOUR}""#);
    assert!(svg.contains(&from), "a cut group");
    svg.replace(&from, r##"fill="#000000" stroke="none""##)
}

/// The viewBox `(x, y, w, h)` of an SVG document.
pub fn view_box(svg: &str) -> [f64; 4] {
    let at = svg.find("viewBox=\"").unwrap() + 9;
    let v: Vec<f64> = svg[at..].split('"').next().unwrap().split(' ').map(|s| s.parse().unwrap()).collect();
    [v[0], v[1], v[2], v[3]]
}

/// A rendered SVG: coverage per pixel (0..=255), `px_per_mm` pixels per millimetre, pixel (0, 0)
/// at the viewBox origin.
pub struct Render {
    pub w: usize,
    pub h: usize,
    pub alpha: Vec<u8>,
    pub px_per_mm: f64,
    pub origin: (f64, f64),
}

impl Render {
    /// Black: at least half covered.
    pub fn black(&self, x: usize, y: usize) -> bool {
        self.alpha[y * self.w + x] >= 128
    }

    /// The pixel holding the point `(x, y)` mm.
    pub fn pixel(&self, x: f64, y: f64) -> (f64, f64) {
        ((x - self.origin.0) * self.px_per_mm, (y - self.origin.1) * self.px_per_mm)
    }
}

/// Renders `svg` (its cut paths filled) with resvg at `px_per_mm`.
pub fn render(svg: &str, px_per_mm: f64) -> Render {
    let svg = filled(svg);
    let vb = view_box(&svg);
    let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
    let (w, h) = ((vb[2] * px_per_mm).ceil() as usize, (vb[3] * px_per_mm).ceil() as usize);
    let mut pixmap = tiny_skia::Pixmap::new(w as u32, h as u32).unwrap();
    // usvg sizes the document in CSS pixels (96 per inch); scale that to px_per_mm.
    let s = (px_per_mm * vb[2] / tree.size().width() as f64) as f32;
    resvg::render(&tree, tiny_skia::Transform::from_scale(s, s), &mut pixmap.as_mut());
    let alpha = pixmap.pixels().iter().map(|p| p.alpha()).collect();
    Render { w, h, alpha, px_per_mm, origin: (vb[0], vb[1]) }
}

/// Signed area (mm^2, in the document's user units) of every path of an SVG, transforms applied,
/// curves flattened finely: outer boundaries count positive, holes negative.
pub fn svg_area(svg: &str) -> f64 {
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default()).unwrap();
    let root_scale = view_box(svg)[2] / tree.size().width() as f64;
    fn walk(g: &usvg::Group, total: &mut f64) {
        for n in g.children() {
            match n {
                usvg::Node::Group(g) => walk(g, total),
                usvg::Node::Path(p) => {
                    let t = p.abs_transform();
                    let mut pts: Vec<(f64, f64)> = Vec::new();
                    let flush = |pts: &mut Vec<(f64, f64)>, total: &mut f64| {
                        let n = pts.len();
                        *total +=
                            (0..n).map(|i| pts[i].0 * pts[(i + 1) % n].1 - pts[(i + 1) % n].0 * pts[i].1).sum::<f64>()
                                / 2.0;
                        pts.clear();
                    };
                    let map = |q: tiny_skia::Point| {
                        let mut q = q;
                        t.map_point(&mut q);
                        (q.x as f64, q.y as f64)
                    };
                    let mut last = (0.0, 0.0);
                    for seg in p.data().segments() {
                        use tiny_skia::PathSegment::*;
                        match seg {
                            MoveTo(q) => {
                                flush(&mut pts, total);
                                last = map(q);
                                pts.push(last);
                            }
                            LineTo(q) => {
                                last = map(q);
                                pts.push(last);
                            }
                            CubicTo(a, b, c) => {
                                let (p0, p1, p2, p3) = (last, map(a), map(b), map(c));
                                for k in 1..=16 {
                                    let u = k as f64 / 16.0;
                                    let v = 1.0 - u;
                                    let f = |a: f64, b: f64, c: f64, d: f64| {
                                        v * v * v * a + 3.0 * v * v * u * b + 3.0 * v * u * u * c + u * u * u * d
                                    };
                                    pts.push((f(p0.0, p1.0, p2.0, p3.0), f(p0.1, p1.1, p2.1, p3.1)));
                                }
                                last = p3;
                            }
                            QuadTo(..) => panic!("the exporter writes no quadratic curves"),
                            Close => flush(&mut pts, total),
                        }
                    }
                    flush(&mut pts, total);
                }
                _ => {}
            }
        }
    }
    let mut total = 0.0;
    walk(tree.root(), &mut total);
    total * root_scale * root_scale
}

/// 4-connected components of `mask` (`w` wide) with at least `min` pixels.
pub fn components(mask: &[bool], w: usize, min: usize) -> usize {
    let h = mask.len() / w;
    let mut seen = vec![false; mask.len()];
    let mut count = 0;
    for s in 0..mask.len() {
        if !mask[s] || seen[s] {
            continue;
        }
        let (mut size, mut stack) = (0, vec![s]);
        seen[s] = true;
        while let Some(p) = stack.pop() {
            size += 1;
            let (x, y) = (p % w, p / w);
            let mut nb = Vec::with_capacity(4);
            if x > 0 {
                nb.push(p - 1);
            }
            if x + 1 < w {
                nb.push(p + 1);
            }
            if y > 0 {
                nb.push(p - w);
            }
            if y + 1 < h {
                nb.push(p + w);
            }
            for q in nb {
                if mask[q] && !seen[q] {
                    seen[q] = true;
                    stack.push(q);
                }
            }
        }
        count += (size >= min) as usize;
    }
    count
}

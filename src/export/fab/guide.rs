//! The assembly guide: the wall's grid printed over pages (A4 or A3, portrait) with column letters
//! and row numbers, each piece's outline, type id and an arrow for its rotation (where the top of
//! its cut file, the engraved label's up, points on the wall), and an overview page with the whole
//! wall, the page windows and a small picture of the target image. Neighbouring pages share one
//! column or row so that a person can follow from one to the next.

use std::fmt::Write;

use super::svg::{escape, num};
use crate::plan::Plan;

/// Paper sizes, portrait.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Page {
    A4,
    A3,
}

impl Page {
    /// Width and height in mm.
    pub fn size(self) -> (f64, f64) {
        match self {
            Page::A4 => (210.0, 297.0),
            Page::A3 => (297.0, 420.0),
        }
    }
}

const MARGIN: f64 = 10.0;
const HEADER: f64 = 12.0;
/// Band of the column letters above and the row numbers left of the grid.
const LABEL_BAND: f64 = 7.0;
/// One wall cell on paper.
const CELL: f64 = 8.0;
/// Width of the target picture on the overview.
const PICTURE: f64 = 50.0;

/// Column letters as in a spreadsheet: A..Z, AA..
pub fn column_name(c: usize) -> String {
    let mut n = c + 1;
    let mut s = Vec::new();
    while n > 0 {
        s.push(b'A' + ((n - 1) % 26) as u8);
        n = (n - 1) / 26;
    }
    s.reverse();
    String::from_utf8(s).expect("ASCII")
}

/// Window starts along a side of `n` cells, at most `per` cells a page, neighbours sharing one,
/// and the cells each window spans: as few windows as fit, all of about the same size (so that no
/// page holds only a sliver of the wall).
fn starts(n: usize, per: usize) -> (Vec<usize>, usize) {
    if n <= per || per < 2 {
        return (vec![0], n.max(1));
    }
    let k = (n - 1).div_ceil(per - 1);
    let step = (n - 1).div_ceil(k);
    ((0..k).map(|i| i * step).collect(), step + 1)
}

/// A page window: columns `c0..c1`, rows `r0..r1`.
#[derive(Clone, Copy)]
struct Window {
    c0: usize,
    c1: usize,
    r0: usize,
    r1: usize,
}

fn windows(plan: &Plan, page: Page) -> Vec<Window> {
    let (pw, ph) = page.size();
    let cols = (((pw - 2.0 * MARGIN - LABEL_BAND) / CELL) as usize).max(2);
    let rows = (((ph - 2.0 * MARGIN - HEADER - LABEL_BAND) / CELL) as usize).max(2);
    let (gc, gr) = (plan.grid.cols, plan.grid.rows);
    let ((rs, rows), (cs, cols)) = (starts(gr, rows), starts(gc, cols));
    let mut out = Vec::new();
    for &r0 in &rs {
        for &c0 in &cs {
            out.push(Window { c0, c1: (c0 + cols).min(gc), r0, r1: (r0 + rows).min(gr) });
        }
    }
    out
}

fn svg_open(s: &mut String, page: Page, title: &str) {
    let (w, h) = page.size();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, "<title>{}</title>", escape(title));
    let _ = writeln!(s, r#"<text x="{MARGIN}" y="{}" font-size="5">{}</text>"#, MARGIN + 5.0, escape(title));
}

/// An arrow of length `len` centred at `(x, y)` pointing up turned by `r` clockwise quarter turns.
fn arrow(s: &mut String, x: f64, y: f64, len: f64, r: u8) {
    let h = len / 2.0;
    let _ = writeln!(
        s,
        r##"<path transform="translate({} {}) rotate({})" d="M0 {}V{}M{} {}L0 {}L{} {}" fill="none" stroke="#000" stroke-width="0.3"/>"##,
        num(x),
        num(y),
        90 * (r % 4) as u32,
        num(h),
        num(-h),
        num(-h / 2.0),
        num(-h / 2.0),
        num(-h),
        num(h / 2.0),
        num(-h / 2.0)
    );
}

/// One guide page.
fn page_svg(plan: &Plan, page: Page, win: Window, n: usize, total: usize) -> String {
    let title = format!(
        "wangfab assembly, page {n} of {total}: columns {}-{}, rows {}-{}",
        column_name(win.c0),
        column_name(win.c1 - 1),
        win.r0 + 1,
        win.r1
    );
    let mut s = String::new();
    svg_open(&mut s, page, &title);
    let (x0, y0) = (MARGIN + LABEL_BAND, MARGIN + HEADER + LABEL_BAND);
    let (w, h) = ((win.c1 - win.c0) as f64 * CELL, (win.r1 - win.r0) as f64 * CELL);
    let cx = |c: usize| x0 + (c - win.c0) as f64 * CELL;
    let cy = |r: usize| y0 + (r - win.r0) as f64 * CELL;
    s.push_str(r##"<g font-size="3" text-anchor="middle" fill="#000">"##);
    s.push('\n');
    for c in win.c0..win.c1 {
        let _ = writeln!(s, r#"<text x="{}" y="{}">{}</text>"#, num(cx(c) + CELL / 2.0), num(y0 - 2.0), column_name(c));
    }
    for r in win.r0..win.r1 {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{}</text>"#,
            num(x0 - LABEL_BAND / 2.0),
            num(cy(r) + CELL / 2.0 + 1.0),
            r + 1
        );
    }
    s.push_str("</g>\n");
    let mut grid = String::new();
    for c in win.c0..=win.c1 {
        let x = if c == win.c1 { x0 + w } else { cx(c) };
        let _ = write!(grid, "M{} {}V{}", num(x), num(y0), num(y0 + h));
    }
    for r in win.r0..=win.r1 {
        let y = if r == win.r1 { y0 + h } else { cy(r) };
        let _ = write!(grid, "M{} {}H{}", num(x0), num(y), num(x0 + w));
    }
    let _ = writeln!(s, r##"<path d="{grid}" fill="none" stroke="#bbb" stroke-width="0.1"/>"##);
    let _ = writeln!(
        s,
        r#"<clipPath id="window"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
        num(x0),
        num(y0),
        num(w),
        num(h)
    );
    s.push_str(r##"<g clip-path="url(#window)" font-size="2.2" text-anchor="middle" fill="#000">"##);
    s.push('\n');
    let index = plan.type_index();
    for p in &plan.placements {
        let k = plan.tile_types[index[p.type_id.as_str()]].size;
        let (c1, r1) = (p.col + k, p.row + k);
        if p.col >= win.c1 || c1 <= win.c0 || p.row >= win.r1 || r1 <= win.r0 {
            continue;
        }
        let (px, py) = (x0 + (p.col as f64 - win.c0 as f64) * CELL, y0 + (p.row as f64 - win.r0 as f64) * CELL);
        let side = k as f64 * CELL;
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000" stroke-width="0.35"/>"##,
            num(px + 0.3),
            num(py + 0.3),
            num(side - 0.6),
            num(side - 0.6)
        );
        // The label and arrow at the middle of the part of the piece this page shows.
        let vis = |a: usize, b: usize, lo: usize, hi: usize, o: f64| {
            let (a, b) = (a.max(lo), b.min(hi));
            o + ((a + b) as f64 / 2.0 - lo as f64) * CELL
        };
        let (mx, my) = (vis(p.col, c1, win.c0, win.c1, x0), vis(p.row, r1, win.r0, win.r1, y0));
        let _ = writeln!(s, r#"<text x="{}" y="{}">{}</text>"#, num(mx), num(my - 0.6), escape(&p.type_id));
        arrow(&mut s, mx, my + 1.9, 2.4, p.rotation);
    }
    s.push_str("</g>\n</svg>\n");
    s
}

/// Base64 of `bytes` (standard alphabet, padded), for the picture embedded in the overview.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                s.push(ABC[(v >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The target densities as a grey PNG (black where dense).
fn target_png(plan: &Plan) -> Vec<u8> {
    let t = &plan.target;
    let pixels: Vec<u8> = t.density.iter().map(|&d| (255.0 * (1.0 - d.clamp(0.0, 1.0))).round() as u8).collect();
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, t.cols as u32, t.rows as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().expect("PNG header into memory");
    w.write_image_data(&pixels).expect("PNG data into memory");
    w.finish().expect("PNG into memory");
    out
}

fn overview_svg(plan: &Plan, page: Page, wins: &[Window]) -> String {
    let (pw, ph) = page.size();
    let (gc, gr) = (plan.grid.cols as f64, plan.grid.rows as f64);
    let title =
        format!("wangfab assembly: {} x {} cells, {} pieces, {} pages", gc, gr, plan.placements.len(), wins.len());
    let mut s = String::new();
    svg_open(&mut s, page, &title);
    // The picture at the top right, the wall below it.
    let pic_h = PICTURE * gr / gc;
    let _ = writeln!(
        s,
        r#"<image x="{}" y="{}" width="{}" height="{}" preserveAspectRatio="none" style="image-rendering:pixelated" xlink:href="data:image/png;base64,{}"/>"#,
        num(pw - MARGIN - PICTURE),
        num(MARGIN + HEADER),
        num(PICTURE),
        num(pic_h),
        base64(&target_png(plan))
    );
    // Column letters above the wall and row numbers left of it, every `every` cells.
    let top = MARGIN + HEADER + pic_h + 5.0 + LABEL_BAND;
    let left = MARGIN + LABEL_BAND;
    let scale = ((pw - left - MARGIN) / gc).min((ph - top - MARGIN) / gr);
    let every =
        [1usize, 2, 5, 10, 20, 50, 100, 200, 500].into_iter().find(|&e| e as f64 * scale >= 4.0).unwrap_or(1000);
    let font = (every as f64 * scale * 0.6).clamp(1.5, 3.0);
    let _ = writeln!(s, r##"<g font-size="{}" fill="#000" text-anchor="middle">"##, num(font));
    for c in (0..plan.grid.cols).step_by(every) {
        let x = left + (c as f64 + 0.5) * scale;
        let _ = writeln!(s, r#"<text x="{}" y="{}">{}</text>"#, num(x), num(top - 1.5), column_name(c));
    }
    for r in (0..plan.grid.rows).step_by(every) {
        let y = top + (r as f64 + 0.5) * scale + font / 3.0;
        let _ = writeln!(s, r#"<text x="{}" y="{}">{}</text>"#, num(left - LABEL_BAND / 2.0), num(y), r + 1);
    }
    s.push_str("</g>\n");
    let index = plan.type_index();
    let mut outlines = String::new();
    for p in &plan.placements {
        let k = plan.tile_types[index[p.type_id.as_str()]].size as f64;
        let (x, y) = (left + p.col as f64 * scale, top + p.row as f64 * scale);
        let _ = write!(outlines, "M{} {}h{}v{}h{}Z", num(x), num(y), num(k * scale), num(k * scale), num(-k * scale));
    }
    let _ = writeln!(s, r##"<path d="{outlines}" fill="none" stroke="#000" stroke-width="0.1"/>"##);
    s.push_str(r##"<g fill="none" stroke="#0050c8" stroke-width="0.4" stroke-dasharray="2 1">"##);
    s.push('\n');
    for w in wins {
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
            num(left + w.c0 as f64 * scale),
            num(top + w.r0 as f64 * scale),
            num((w.c1 - w.c0) as f64 * scale),
            num((w.r1 - w.r0) as f64 * scale)
        );
    }
    s.push_str("</g>\n");
    s.push_str(r##"<g font-size="4" fill="#0050c8" text-anchor="middle">"##);
    s.push('\n');
    for (n, w) in wins.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{}</text>"#,
            num(left + (w.c0 + w.c1) as f64 / 2.0 * scale),
            num(top + (w.r0 + w.r1) as f64 / 2.0 * scale + 1.5),
            n + 1
        );
    }
    s.push_str("</g>\n</svg>\n");
    s
}

/// The guide's files: `overview.svg` and `page-NNN.svg`, with their contents.
pub fn guide(plan: &Plan, page: Page) -> Vec<(String, String)> {
    let wins = windows(plan, page);
    let mut out = vec![("overview.svg".to_string(), overview_svg(plan, page, &wins))];
    for (n, &w) in wins.iter().enumerate() {
        out.push((format!("page-{:03}.svg", n + 1), page_svg(plan, page, w, n + 1, wins.len())));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_pages_and_base64_are_right() {
        assert_eq!(column_name(0), "A");
        assert_eq!(column_name(25), "Z");
        assert_eq!(column_name(26), "AA");
        assert_eq!(column_name(27 * 26), "AAA");
        // Pages share one column: 0..9, 8..17, 16..25 (three of nine, not 10, 10 and a sliver).
        assert_eq!(starts(25, 10), (vec![0, 8, 16], 9));
        assert_eq!(starts(10, 10), (vec![0], 10));
        // 67 rows, 30 a page: 23, 23 and 23, not 30, 30 and 9.
        assert_eq!(starts(67, 30), (vec![0, 22, 44], 23));
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
    }
}

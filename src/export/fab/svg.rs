//! SVG cut files: millimetre units, the cut path as a hairline in red (the colour laser software
//! runs as a cut), the engraved label in blue in its own group. Curves go out as cubic Beziers:
//! each run of smooth points between two corners becomes Hermite cubics through every few of its
//! points (the tangents from the points beside them), corners stay corners.

use std::fmt::Write;

use glam::DVec2;

use super::outline::{Contour, PieceOutline};

/// Points of a smooth run that one cubic spans, at most.
const POINTS_PER_CUBIC: usize = 4;
/// Stroke of the cut path (0.001 in, the hairline laser drivers take as "cut").
pub const HAIRLINE_MM: f64 = 0.025;
pub const CUT_COLOUR: &str = "#ff0000";
pub const ENGRAVE_COLOUR: &str = "#0000ff";

/// Where a piece's type id is engraved (its centre, mm) and how tall it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Label {
    pub at: DVec2,
    pub height: f64,
    /// Whether there was room on the part (otherwise the label is beside it).
    pub on_part: bool,
    /// Turned a quarter counter-clockwise (reading upwards), to fit a vertical band.
    pub vertical: bool,
}

/// A number in micrometres, without trailing zeros.
pub fn num(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// `s` with the characters XML reserves escaped.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The path data of every boundary of `o`.
pub fn path_data(o: &PieceOutline) -> String {
    let mut d = String::new();
    for c in &o.contours {
        contour_data(c, &mut d);
    }
    d
}

fn contour_data(c: &Contour, d: &mut String) {
    let n = c.pts.len();
    let p = |i: usize| c.pts[i % n];
    let corners: Vec<usize> = (0..n).filter(|&i| !c.smooth[i]).collect();
    let point = |d: &mut String, q: DVec2| {
        let _ = write!(d, "{} {}", num(q.x), num(q.y));
    };
    // Tangent (per point index) at unwrapped index i of a run from a to b.
    let tangent = |i: usize, a: usize, b: usize, cyclic: bool| {
        if !cyclic && i == a {
            if b - a >= 2 { (-3.0 * p(a) + 4.0 * p(a + 1) - p(a + 2)) / 2.0 } else { p(a + 1) - p(a) }
        } else if !cyclic && i == b {
            if b - a >= 2 { (3.0 * p(b) - 4.0 * p(b - 1) + p(b - 2)) / 2.0 } else { p(b) - p(b - 1) }
        } else {
            (p(i + 1) - p(i + n - 1)) / 2.0
        }
    };
    let run = |d: &mut String, a: usize, b: usize, cyclic: bool| {
        let pieces = (b - a).div_ceil(POINTS_PER_CUBIC);
        for k in 0..pieces {
            let u = a + k * (b - a) / pieces;
            let v = a + (k + 1) * (b - a) / pieces;
            let h = (v - u) as f64 / 3.0;
            d.push('C');
            point(d, p(u) + h * tangent(u, a, b, cyclic));
            d.push(' ');
            point(d, p(v) - h * tangent(v, a, b, cyclic));
            d.push(' ');
            point(d, p(v));
        }
    };
    match corners.first() {
        None => {
            d.push('M');
            point(d, p(0));
            run(d, 0, n, true);
        }
        Some(&first) => {
            d.push('M');
            point(d, p(first));
            for (k, &a) in corners.iter().enumerate() {
                let next = corners.get(k + 1).copied().unwrap_or(first + n);
                if next - a == 1 {
                    d.push('L');
                    point(d, p(next));
                } else {
                    run(d, a, next, false);
                }
            }
        }
    }
    d.push('Z');
}

/// The engraving group: one label per `(text, label)`.
pub fn engrave_group(labels: &[(&str, Label)], out: &mut String) {
    let _ = writeln!(
        out,
        r#"<g id="engrave" fill="{ENGRAVE_COLOUR}" stroke="none" font-family="sans-serif" text-anchor="middle">"#
    );
    for (text, l) in labels {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="{}" dominant-baseline="central"{}>{}</text>"#,
            num(l.at.x),
            num(l.at.y),
            num(l.height),
            if l.vertical {
                format!(r#" transform="rotate(-90 {} {})""#, num(l.at.x), num(l.at.y))
            } else {
                String::new()
            },
            escape(text)
        );
    }
    out.push_str("</g>\n");
}

/// Opening tag of the cut group (unfilled hairline paths).
pub fn cut_group_open() -> String {
    format!(r#"<g id="cut" fill="none" stroke="{CUT_COLOUR}" stroke-width="{HAIRLINE_MM}">"#)
}

/// The cut file of one tile type: its cut path (`cut`, kerf compensated) in a frame `margin` mm
/// wider than the piece's square all round (and taller by the label when it is off the part).
pub fn type_svg(id: &str, cut: &PieceOutline, label: &Label, margin: f64, title: &str) -> String {
    let x0 = -margin;
    let w = cut.side + 2.0 * margin;
    let bottom = if label.on_part { cut.side + margin } else { (cut.side + margin).max(label.at.y + label.height) };
    let h = bottom + margin;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="{} {} {} {}">"#,
        num(w),
        num(h),
        num(x0),
        num(x0),
        num(w),
        num(h)
    );
    let _ = writeln!(s, "<title>{}</title>", escape(title));
    s.push_str(&cut_group_open());
    let _ = writeln!(s, "\n<path d=\"{}\"/>\n</g>", path_data(cut));
    engrave_group(&[(id, *label)], &mut s);
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_never_negative_zero() {
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(-12.3456), "-12.346");
    }

    #[test]
    fn corners_are_lines_and_smooth_runs_cubics() {
        let square = Contour { pts: vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y], smooth: vec![false; 4] };
        let mut d = String::new();
        contour_data(&square, &mut d);
        assert_eq!(d, "M0 0L1 0L1 1L0 1L0 0Z");
        let circle: Vec<DVec2> =
            (0..16).map(|i| DVec2::from_angle(std::f64::consts::TAU * i as f64 / 16.0) * 10.0).collect();
        let mut d = String::new();
        contour_data(&Contour { smooth: vec![true; 16], pts: circle }, &mut d);
        assert_eq!(d.matches('C').count(), 4);
    }
}

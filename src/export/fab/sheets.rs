//! Cutting sheets: every piece the plan needs, packed on sheets of the laser's bed with a spacing
//! between pieces and around the edge. Shelf packing, tallest footprints first: the pieces are
//! squares of three sizes, so rows of equal height waste little.

use std::fmt::Write;

use glam::DVec2;

use super::svg::{self, Label, cut_group_open, engrave_group, num};
use crate::Invalid;

/// One piece on a sheet: its type (index into the plan's types), where its square's top-left
/// corner lies (mm, y down) and the box it takes, cut path and label included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SheetPiece {
    pub ty: usize,
    pub at: DVec2,
    pub lo: DVec2,
    pub hi: DVec2,
}

/// Packs `counts[t]` pieces of each type `t`, whose footprint relative to its square's top-left
/// corner is `footprints[t]` (min, max), onto sheets of `sheet` mm.
pub fn pack(
    footprints: &[(DVec2, DVec2)],
    counts: &[usize],
    sheet: DVec2,
    spacing: f64,
) -> Result<Vec<Vec<SheetPiece>>, Invalid> {
    let mut order: Vec<usize> = (0..footprints.len()).filter(|&t| counts[t] > 0).collect();
    let size = |t: usize| footprints[t].1 - footprints[t].0;
    order.sort_by(|&a, &b| size(b).y.total_cmp(&size(a).y).then(a.cmp(&b)));
    let mut sheets: Vec<Vec<SheetPiece>> = Vec::new();
    let (mut x, mut y, mut shelf) = (spacing, spacing, 0.0f64);
    for t in order {
        let s = size(t);
        if s.x > sheet.x - 2.0 * spacing || s.y > sheet.y - 2.0 * spacing {
            return Err(format!(
                "a piece of {} x {} mm does not fit on a {} x {} mm sheet with {} mm spacing",
                num(s.x),
                num(s.y),
                num(sheet.x),
                num(sheet.y),
                num(spacing)
            )
            .into());
        }
        for _ in 0..counts[t] {
            if x + s.x > sheet.x - spacing {
                (x, y, shelf) = (spacing, y + shelf + spacing, 0.0);
            }
            if sheets.is_empty() || y + s.y > sheet.y - spacing {
                sheets.push(Vec::new());
                (x, y, shelf) = (spacing, spacing, 0.0);
            }
            let lo = DVec2::new(x, y);
            let at = lo - footprints[t].0;
            sheets.last_mut().expect("a sheet").push(SheetPiece { ty: t, at, lo, hi: lo + s });
            x += s.x + spacing;
            shelf = shelf.max(s.y);
        }
    }
    Ok(sheets)
}

/// The SVG of one sheet: each type on it defined once (`paths[t]`: its cut path data) and used per
/// piece, with its label.
pub fn sheet_svg(
    pieces: &[SheetPiece],
    ids: &[&str],
    paths: &[String],
    labels: &[Label],
    sheet: DVec2,
    title: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}">"#,
        w = num(sheet.x),
        h = num(sheet.y)
    );
    let _ = writeln!(s, "<title>{}</title>", svg::escape(title));
    let mut used: Vec<usize> = pieces.iter().map(|p| p.ty).collect();
    used.sort_unstable();
    used.dedup();
    s.push_str("<defs>\n");
    for &t in &used {
        let _ = writeln!(s, r#"<path id="{}" d="{}"/>"#, def_id(t), paths[t]);
    }
    s.push_str("</defs>\n");
    s.push_str(&cut_group_open());
    s.push('\n');
    for p in pieces {
        let _ = writeln!(s, r##"<use xlink:href="#{}" x="{}" y="{}"/>"##, def_id(p.ty), num(p.at.x), num(p.at.y));
    }
    s.push_str("</g>\n");
    let placed: Vec<(&str, Label)> =
        pieces.iter().map(|p| (ids[p.ty], Label { at: p.at + labels[p.ty].at, ..labels[p.ty] })).collect();
    engrave_group(&placed, &mut s);
    s.push_str("</svg>\n");
    s
}

/// The id of type `t`'s path in a sheet's definitions.
pub fn def_id(t: usize) -> String {
    format!("type-{t}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_fill_shelves_then_sheets_and_big_ones_are_refused() {
        let fp = [(DVec2::ZERO, DVec2::splat(30.0)), (DVec2::splat(-2.0), DVec2::splat(62.0))];
        let sheets = pack(&fp, &[10, 3], DVec2::new(200.0, 100.0), 2.0).unwrap();
        let placed: usize = sheets.iter().map(|s| s.len()).sum();
        assert_eq!(placed, 13);
        for s in &sheets {
            for (i, a) in s.iter().enumerate() {
                assert!(a.lo.cmpge(DVec2::splat(2.0)).all() && a.hi.cmple(DVec2::new(198.0, 98.0)).all());
                for b in &s[i + 1..] {
                    assert!(
                        a.hi.x + 2.0 <= b.lo.x + 1e-9
                            || b.hi.x + 2.0 <= a.lo.x + 1e-9
                            || a.hi.y + 2.0 <= b.lo.y + 1e-9
                            || b.hi.y + 2.0 <= a.lo.y + 1e-9
                    );
                }
            }
        }
        assert!(pack(&fp, &[0, 1], DVec2::new(60.0, 60.0), 2.0).is_err());
    }
}

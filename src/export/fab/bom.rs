//! The bill of materials (`bom.csv`): per tile type its size, mean density, how many pieces the plan
//! places, the footprint of one piece (cut path and label) and the sheet area all of them need
//! (footprint plus spacing, times the count).

use std::fmt::Write;

use super::TypeReport;

/// `label`: where the engraved id is, `part` (on the piece) or `beside` (on the scrap next to it:
/// no room on the part even at the smallest height), and `label_mm` its height.
pub const HEADER: &str = "type,size,density,count,width_mm,height_mm,part_area_mm2,sheet_area_mm2,label,label_mm";

/// Sheet area of `count` pieces of footprint `w x h` mm at `spacing` mm apart.
pub fn sheet_area(w: f64, h: f64, count: usize, spacing: f64) -> f64 {
    count as f64 * (w + spacing) * (h + spacing)
}

pub fn bom_csv(types: &[TypeReport], spacing: f64) -> String {
    let mut s = format!("{HEADER}\n");
    for t in types {
        let (w, h) = (t.footprint.1.x - t.footprint.0.x, t.footprint.1.y - t.footprint.0.y);
        let _ = writeln!(
            s,
            "{},{},{:.4},{},{:.2},{:.2},{:.2},{:.2},{},{:.2}",
            t.id,
            t.size,
            t.density,
            t.count,
            w,
            h,
            t.area_mm2,
            sheet_area(w, h, t.count, spacing),
            if t.label.on_part { "part" } else { "beside" },
            t.label.height
        );
    }
    s
}

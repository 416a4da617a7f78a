//! 3D printing (section 6: "the tiles can be fabricated through 3D printing or laser cutting"): the
//! black region of a piece extruded to a plate, as a closed binary STL. The two faces are the
//! ear-clipping triangulation of the outline with its holes, the sides one quad per boundary piece,
//! all on the same vertices, so every edge is shared by exactly two triangles.

use glam::{DVec2, DVec3};

use super::outline::{PieceOutline, signed_area};
use crate::Invalid;

/// The boundaries in y-up millimetres (the square at `[0, side]^2`), outer first and
/// counter-clockwise, without repeated points or points exactly in line with their neighbours
/// (the triangulation drops those, which would leave the sides with edges the faces do not have).
fn rings(o: &PieceOutline) -> Vec<Vec<DVec2>> {
    o.contours
        .iter()
        .map(|c| {
            let mut pts: Vec<DVec2> = c.pts.iter().rev().map(|p| DVec2::new(p.x, o.side - p.y)).collect();
            loop {
                let n = pts.len();
                let keep: Vec<bool> = (0..n)
                    .map(|i| {
                        let (a, b, c) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
                        (b - a).perp_dot(c - b) != 0.0 && a != b
                    })
                    .collect();
                if keep.iter().all(|&k| k) || n <= 3 {
                    break pts;
                }
                pts = pts.iter().zip(&keep).filter(|(_, k)| **k).map(|(p, _)| *p).collect();
            }
        })
        .collect()
}

/// The STL of `o` extruded to `thickness` mm; `name` goes into the header.
pub fn extrude(o: &PieceOutline, thickness: f64, name: &str) -> Result<Vec<u8>, Invalid> {
    let rings = rings(o);
    let mut flat = Vec::new();
    let mut holes = Vec::new();
    let mut first = Vec::new();
    for (i, r) in rings.iter().enumerate() {
        if i > 0 {
            holes.push(flat.len() / 2);
        }
        first.push(flat.len() / 2);
        flat.extend(r.iter().flat_map(|p| [p.x, p.y]));
    }
    let pts: Vec<DVec2> = rings.iter().flatten().copied().collect();
    let tris = earcutr::earcut(&flat, &holes, 2).map_err(|e| format!("cannot triangulate: {e:?}"))?;
    let mut faces: Vec<[DVec3; 3]> = Vec::with_capacity(2 * tris.len() + 2 * pts.len());
    let at = |i: usize, z: f64| pts[i].extend(z);
    for t in tris.chunks(3) {
        let (a, b, c) =
            if signed_area(&[pts[t[0]], pts[t[1]], pts[t[2]]]) > 0.0 { (t[0], t[1], t[2]) } else { (t[0], t[2], t[1]) };
        faces.push([at(a, thickness), at(b, thickness), at(c, thickness)]);
        faces.push([at(a, 0.0), at(c, 0.0), at(b, 0.0)]);
    }
    for (r, &start) in rings.iter().zip(&first) {
        let n = r.len();
        for i in 0..n {
            let (a, b) = (start + i, start + (i + 1) % n);
            faces.push([at(a, 0.0), at(b, 0.0), at(b, thickness)]);
            faces.push([at(a, 0.0), at(b, thickness), at(a, thickness)]);
        }
    }
    let mut out = Vec::with_capacity(84 + 50 * faces.len());
    let mut header = format!("wangfab tile {name}").into_bytes();
    header.resize(80, b' ');
    out.extend(header);
    out.extend((faces.len() as u32).to_le_bytes());
    for f in &faces {
        let n = (f[1] - f[0]).cross(f[2] - f[0]).normalize_or_zero();
        for v in std::iter::once(n).chain(f.iter().copied()) {
            for c in v.to_array() {
                out.extend((c as f32).to_le_bytes());
            }
        }
        out.extend([0, 0]);
    }
    Ok(out)
}

//! Edge widths ("colours") by bisection (section 4.2): the width `l` for which a tile with all four
//! edges of width `l` and the default cross shape reaches each of the palette's target densities.

use crate::tile::{Shape, TileGeometry};

/// Density of the reference tile: all four edges `l`, cross rule with the default exponent.
pub fn reference_density(l: f64, exponent: f64) -> f64 {
    TileGeometry::new([l; 4], Shape::cross(exponent)).density()
}

/// Width whose reference tile has density `target`; `None` when no width in (0, 1) reaches it.
pub fn width_for_density(target: f64, exponent: f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.0, 1.0);
    if !(reference_density(lo, exponent)..=reference_density(hi, exponent)).contains(&target) {
        return None;
    }
    // Density grows with l: the bites shrink as the segments widen.
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if reference_density(mid, exponent) < target { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_hits_the_targets() {
        for &t in &[0.1, 0.5, 0.9] {
            let l = width_for_density(t, 6.0).unwrap();
            assert!((reference_density(l, 6.0) - t).abs() < 1e-9);
        }
        assert!(width_for_density(0.01, 2.0).is_none(), "ellipse bites never get that thin");
    }
}

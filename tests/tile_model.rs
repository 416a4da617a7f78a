//! The parametric elementary tile (section 4.1) and the RES (section 4.2).

mod common;

use common::{components, default_set};
use proptest::prelude::*;
use wangfab::tile::{Rule, Shape, TileGeometry, rasterize};
use wangfab::tileset::{EXPONENT_MAX, EXPONENT_MIN, TileSet, TileSetParams};

const RASTER: usize = 1024;

/// The tile's raster: density within 0.5% of the exact area, one black piece that reaches every
/// edge segment, and for rings exactly one enclosed white hole.
fn check_raster(g: &TileGeometry) {
    let d = g.density();
    let r = rasterize(&g.outline(), RASTER);
    let f = r.black_fraction();
    assert!((f - d).abs() <= 0.005 * d, "{g:?}: raster {f} vs exact {d}");
    let (black, _) = components(&r.black, RASTER);
    assert_eq!(black, 1, "{g:?}: black must be one piece (no islands)");
    let white: Vec<bool> = r.black.iter().map(|b| !b).collect();
    let (white_parts, touching) = components(&white, RASTER);
    let holes = white_parts - touching;
    assert_eq!(holes, (g.shape.rule == Rule::Ring) as usize, "{g:?}: enclosed white holes");
    // Each edge segment is black at the edge midpoint.
    let mid = RASTER / 2;
    for (x, y) in [(mid, 0), (RASTER - 1, mid), (mid, RASTER - 1), (0, mid)] {
        assert!(r.black[y * RASTER + x], "{g:?}: edge segment missing at ({x}, {y})");
    }
}

#[test]
fn every_res_tile_is_one_fabricable_piece_with_its_exact_density() {
    let set = default_set();
    assert_eq!(set.elementary.len(), 24);
    for t in &set.elementary {
        t.geometry.check(set.params.min_feature).unwrap();
        check_raster(&t.geometry);
        assert!((t.density - t.geometry.density()).abs() < 1e-12);
    }
}

/// Variants (issue 8) obey every rule of the tile model, keep the class's edges, hold the RES tile
/// as variant 0, and spread the class's densities apart.
#[test]
fn variant_tiles_are_fabricable_pieces_of_their_class() {
    let res = default_set();
    let set = TileSet::build(TileSetParams { variants: 3, ..TileSetParams::default() }).unwrap();
    assert_eq!(set.elementary.len(), 72);
    for t in &set.elementary {
        t.geometry.check(set.params.min_feature).unwrap();
        check_raster(&t.geometry);
        assert!((t.density - t.geometry.density()).abs() < 1e-12);
        assert_eq!(t.edges, set.classes.rep(t.class));
        assert_eq!(
            (t.class, t.variant),
            (set.variant(t.class, t.variant).class, set.variant(t.class, t.variant).variant)
        );
    }
    for class in 0..24 {
        assert_eq!(set.variant(class, 0), &res.elementary[class], "variant 0 is the RES tile");
        let mut d: Vec<f64> = (0..3).map(|v| set.variant(class, v).density).collect();
        d.sort_by(f64::total_cmp);
        assert!(d[1] - d[0] > 1e-3 && d[2] - d[1] > 1e-3, "class {class}: variants {d:?} coincide");
    }
    // Deterministic, and a file round trip keeps them.
    let again = TileSet::build(TileSetParams { variants: 3, ..TileSetParams::default() }).unwrap();
    assert_eq!(again.to_json(), set.to_json());
    let back = TileSet::from_json(std::path::Path::new("variants.json"), &set.to_json()).unwrap();
    assert_eq!(back.elementary, set.elementary);
}

#[test]
fn res_densities_cover_the_range_evenly() {
    let set = default_set();
    let mut targets: Vec<f64> = set.elementary.iter().map(|t| t.target).collect();
    targets.sort_by(f64::total_cmp);
    for (i, t) in targets.iter().enumerate() {
        assert!((t - (0.1 + 0.8 * i as f64 / 23.0)).abs() < 1e-12, "each target used once");
    }
    let mean: f64 = set.elementary.iter().map(|t| (t.density - t.target).abs()).sum::<f64>() / 24.0;
    assert!(mean < 0.01, "mean RES density error {mean}");
}

#[test]
fn the_palette_reaches_the_papers_densities() {
    let set = default_set();
    for (&l, &d) in set.edge_widths.iter().zip(&[0.1, 0.5, 0.9]) {
        let g = TileGeometry::new([l; 4], Shape::cross(set.params.default_exponent));
        assert!((g.density() - d).abs() < 1e-6, "width {l}");
    }
    assert!(set.edge_widths.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn tile_sets_round_trip_through_json() {
    let set = default_set();
    let back = TileSet::from_json(std::path::Path::new("t.json"), &set.to_json()).unwrap();
    assert_eq!(back.elementary, set.elementary);
    assert_eq!(back.edge_widths, set.edge_widths);
    let broken =
        set.to_json().replacen("\"res-03\"", "\"res-03\", \"bogus\": 1", 1).replace("\"class\": 3", "\"class\": 4");
    assert!(TileSet::from_json(std::path::Path::new("t.json"), &broken).is_err());
}

#[test]
fn other_palettes_build() {
    for colors in [2, 4] {
        let set = TileSet::build(TileSetParams { colors, ..TileSetParams::default() }).unwrap();
        assert_eq!(set.elementary.len(), wangfab::tileset::class_count(colors));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Any geometry that passes the fabrication check rasterises to one piece of the exact density.
    #[test]
    fn random_fabricable_geometries_are_one_piece(
        w in proptest::array::uniform4(0.03f64..0.9),
        p in EXPONENT_MIN..EXPONENT_MAX,
        hole in proptest::option::of(0.0f64..1.0),
    ) {
        let shape = match hole {
            None => Shape::cross(p),
            Some(f) => {
                let r_max = TileGeometry::max_hole_radius(w, p, 0.03);
                prop_assume!(r_max > 0.03);
                Shape::ring(p, 0.015 + f * (r_max - 0.015))
            }
        };
        let g = TileGeometry::new(w, shape);
        prop_assume!(g.check(0.03).is_ok());
        check_raster(&g);
    }
}

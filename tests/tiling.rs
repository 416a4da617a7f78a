//! Single-scale tilings: validity of every plan, optimiser against the paper's greedy, the plan
//! file, and the halftone's fidelity to the densities.

mod common;

use std::sync::LazyLock;

use common::{IMAGES, default_set, field, image_map, linear};
use proptest::prelude::*;
use wangfab::density::{DensityMap, density_map};
use wangfab::export::{Staged, render_cells, write_halftone};
use wangfab::plan::{Plan, compute_stats, validate};
use wangfab::tileset::TileSet;
use wangfab::tiling::{Strategy as Tiler, single_scale_plan, tile_single_scale};

static SET: LazyLock<TileSet> = LazyLock::new(default_set);

fn plan_for(map: &DensityMap, strategy: Tiler) -> Plan {
    let edges = tile_single_scale(&SET, map, strategy);
    single_scale_plan(&SET, map, linear(&SET), &edges)
}

/// Random maps: a smooth ramp plus noise of random strength, of random size.
fn random_map() -> impl Strategy<Value = DensityMap> {
    (1usize..24, 1usize..24, 0.0f32..1.0, proptest::collection::vec(0.0f32..1.0, 24 * 24)).prop_map(
        |(w, h, noise, r)| {
            let values = (0..w * h)
                .map(|i| {
                    let ramp = ((i % w) as f32 / w as f32 + (i / w) as f32 / h as f32) / 2.0;
                    ((1.0 - noise) * ramp + noise * r[i]).clamp(0.0, 1.0)
                })
                .collect();
            density_map(&field(w, h, values), w, h, linear(&SET))
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn every_plan_validates(map in random_map(), greedy in any::<bool>()) {
        let strategy = if greedy { Tiler::Paper } else { Tiler::Optimize };
        let plan = plan_for(&map, strategy);
        prop_assert_eq!(validate(&plan), Ok(()));
        prop_assert_eq!(plan.placements.len(), map.cols * map.rows);
    }

    #[test]
    fn optimize_is_never_worse_than_scanline(map in random_map()) {
        let greedy = plan_for(&map, Tiler::Paper).stats.mean_error;
        let opt = plan_for(&map, Tiler::Optimize).stats.mean_error;
        prop_assert!(opt <= greedy + 1e-12, "{} > {}", opt, greedy);
    }
}

#[test]
fn optimize_beats_scanline_on_every_image() {
    for cols in [100, 200] {
        for name in IMAGES {
            let map = image_map(&SET, name, cols);
            let greedy = plan_for(&map, Tiler::Paper).stats.mean_error;
            let opt = plan_for(&map, Tiler::Optimize).stats.mean_error;
            println!("{name} at {cols} columns: scanline {greedy:.4}, optimize {opt:.4}");
            assert!(opt < greedy, "{name} at {cols}: optimize {opt} not below scanline {greedy}");
        }
    }
}

#[test]
fn plans_are_deterministic_and_round_trip() {
    let map = image_map(&SET, "moon.png", 60);
    let a = plan_for(&map, Tiler::Optimize);
    let b = plan_for(&map, Tiler::Optimize);
    assert_eq!(a.to_json(), b.to_json());
    let back: Plan = serde_json::from_str(&a.to_json()).unwrap();
    assert_eq!(back, a);
    assert_eq!(back.to_json(), a.to_json());
    assert_eq!(validate(&back), Ok(()));
}

#[test]
fn the_plan_file_has_the_agreed_names() {
    let map = image_map(&SET, "horse.png", 12);
    let v: serde_json::Value = serde_json::from_str(&plan_for(&map, Tiler::Optimize).to_json()).unwrap();
    assert_eq!(v["format"], "wangfab-plan/1");
    for key in ["grid", "colors", "edge_widths", "target", "tile_types", "placements", "stats"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let t = &v["tile_types"][0];
    for key in ["id", "size", "edges", "density", "origin"] {
        assert!(t.get(key).is_some(), "tile type lacks {key}");
    }
    for key in ["north", "east", "south", "west"] {
        assert!(t["edges"][key].is_array());
    }
    let p = &v["placements"][0];
    for key in ["type", "col", "row", "rotation"] {
        assert!(p.get(key).is_some(), "placement lacks {key}");
    }
    let s = &v["stats"];
    assert!(s["pieces"]["1"].is_u64() && s["pieces"]["total"].is_u64() && s["types"]["total"].is_u64());
    for key in ["reduction", "mean_error", "max_error"] {
        assert!(s[key].is_f64(), "stats lack {key}");
    }
}

/// The validator must reject what is wrong, or the property test above proves nothing.
#[test]
fn validation_catches_broken_plans() {
    let map = image_map(&SET, "coins.png", 10);
    let good = plan_for(&map, Tiler::Optimize);
    let broken = |f: &dyn Fn(&mut Plan)| {
        let mut p = good.clone();
        f(&mut p);
        validate(&p).expect_err("broken plan accepted").0
    };
    // Turning one cell whose tile is not rotation-symmetric breaks an edge.
    let i = good.placements.iter().position(|p| {
        let t = good.tile_types.iter().find(|t| t.id == p.type_id).unwrap();
        t.edges.rotated(1) != t.edges
    });
    let i = i.unwrap();
    assert!(broken(&|p| p.placements[i].rotation = (p.placements[i].rotation + 1) % 4).contains("match"));
    assert!(broken(&|p| p.placements[3].col = 4).contains("covered"));
    assert!(broken(&|p| p.placements[0].type_id = "nope".into()).contains("unknown"));
    assert!(broken(&|p| p.placements[0].rotation = 4).contains("rotation"));
    assert!(broken(&|p| p.stats.mean_error += 0.01).contains("stats"));
    assert!(broken(&|p| p.format = "x".into()).contains("format"));
    assert!(
        broken(&|p| {
            p.placements.pop();
        })
        .contains("not covered")
    );
}

#[test]
fn stats_match_an_independent_count() {
    let map = image_map(&SET, "text.png", 40);
    let plan = plan_for(&map, Tiler::Optimize);
    let s = compute_stats(&plan);
    let density: std::collections::HashMap<&str, f64> =
        plan.tile_types.iter().map(|t| (t.id.as_str(), t.density[0])).collect();
    let errors: Vec<f64> = plan
        .placements
        .iter()
        .map(|p| (plan.target.density[p.row * plan.grid.cols + p.col] - density[p.type_id.as_str()]).abs())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!((s.mean_error - mean).abs() < 1e-12);
    assert_eq!(s.max_error, errors.iter().cloned().fold(0.0, f64::max));
    assert_eq!(s.pieces["total"], 40 * plan.grid.rows);
    assert_eq!(s.reduction, 0.0);
}

#[test]
fn halftone_cells_have_their_tiles_density() {
    let map = image_map(&SET, "coins.png", 16);
    let plan = plan_for(&map, Tiler::Optimize);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("halftone.png");
    let mut staged = Staged::new();
    let px = 64;
    write_halftone(&render_cells(&plan).unwrap(), px, &path, &mut staged).unwrap();
    staged.commit().unwrap();
    let img = image::open(&path).unwrap().to_luma8();
    assert_eq!((img.width() as usize, img.height() as usize), (16 * px, plan.grid.rows * px));
    let density = wangfab::plan::cell_densities(&plan);
    for r in 0..plan.grid.rows {
        for c in 0..16 {
            let mut black = 0;
            for y in 0..px {
                for x in 0..px {
                    black += (img.get_pixel((c * px + x) as u32, (r * px + y) as u32)[0] < 128) as usize;
                }
            }
            let f = black as f64 / (px * px) as f64;
            let d = density[r * 16 + c];
            assert!((f - d).abs() <= 0.02, "cell ({c}, {r}): black {f} vs density {d}");
        }
    }
}

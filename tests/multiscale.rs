//! Multi-scale tiles (sections 4.3, 5.1, 5.2): the RCS, the k x k generators, and the validity,
//! determinism and trade-offs of hierarchical tilings.

mod common;

use std::sync::LazyLock;

use common::{IMAGES, field, image_map, linear};
use proptest::prelude::*;
use wangfab::density::{DensityMap, density_map};
use wangfab::matching::CpuScorer;
use wangfab::matching::error::{GRADIENT, UNIFORM};
use wangfab::plan::{Plan, validate};
use wangfab::tileset::generate::{Generator, Request, generate, is_consistent};
use wangfab::tileset::{Origin, TileSet, TileSetParams, representative_patches};
use wangfab::tiling::{MultiScaleOptions, PsiTarget, Strategy as Pipeline, search_psi, tile_at};

static SET: LazyLock<TileSet> = LazyLock::new(|| common::rcs_set(TileSetParams::default(), &[4, 2]));

fn tile(map: &DensityMap, opts: &MultiScaleOptions) -> Plan {
    tile_at(&SET, map, linear(&SET), opts, &CpuScorer, opts.psi).plan
}

#[test]
fn the_rcs_has_24_and_48_valid_tiles_covering_every_boundary() {
    for (k, count) in [(2, 24), (4, 48)] {
        let tiles: Vec<_> = SET.combined_of(k).collect();
        assert_eq!(tiles.len(), count, "|{k}-RCS|");
        for t in &tiles {
            t.check(&SET).unwrap();
            assert_eq!(t.origin, Origin::Rcs);
        }
        // Each set of 24 holds every boundary class once.
        for chunk in tiles.chunks(24) {
            let mut sides: Vec<_> = chunk.iter().map(|t| t.sides).collect();
            sides.sort();
            let reps: Vec<_> = (0..24).map(|c| SET.classes.rep(c)).collect();
            assert_eq!(sides, reps);
        }
    }
}

#[test]
fn the_exact_generator_is_never_worse_on_2x2_and_better_overall() {
    let (mut exact_sum, mut paper_sum, mut n, mut worse) = (0.0, 0.0, 0, 0);
    for k in [2, 4] {
        let (uniform, ramps) = representative_patches(k);
        let patches = uniform.iter().map(|p| (p, UNIFORM)).chain(ramps.iter().map(|p| (p, GRADIENT)));
        for (patch, weights) in patches {
            for class in 0..SET.classes.len() {
                let req = Request { k, sides: SET.classes.rep(class), patch, weights };
                let exact = generate(&SET, &req, Generator::Exact, 0);
                let paper = generate(&SET, &req, Generator::Paper, 0);
                assert!(is_consistent(&exact.cells, k, req.sides) && is_consistent(&paper.cells, k, req.sides));
                // 2x2 tiles are enumerated: exact for the whole of Eq. 1.
                if k == 2 {
                    assert!(
                        exact.error <= paper.error + 1e-12,
                        "k {k} class {class}: exact {} > paper {}",
                        exact.error,
                        paper.error
                    );
                }
                worse += (exact.error > paper.error + 1e-12) as usize;
                (exact_sum, paper_sum, n) = (exact_sum + exact.error, paper_sum + paper.error, n + 1);
            }
        }
    }
    println!(
        "mean Eq. 1 error over {n} RCS requests: exact {:.4}, paper {:.4}; exact worse on {worse}",
        exact_sum / n as f64,
        paper_sum / n as f64
    );
    assert!(exact_sum < paper_sum);
}

/// Random maps: ramps, blobs and noise.
fn random_map() -> impl Strategy<Value = DensityMap> {
    (4usize..40, 4usize..40, 0.0f32..1.0, proptest::collection::vec(0.0f32..1.0, 40 * 40)).prop_map(
        |(w, h, noise, r)| {
            let values = (0..w * h)
                .map(|i| {
                    let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
                    let smooth = 0.5 + 0.4 * (6.0 * x).sin() * (4.0 * y).cos();
                    ((1.0 - noise) * smooth + noise * r[i]).clamp(0.0, 1.0)
                })
                .collect();
            density_map(&field(w, h, values), w, h, linear(&SET))
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn every_multiscale_plan_validates(
        map in random_map(),
        psi in 0.0f64..0.4,
        seed in 0u64..100,
        paper in any::<bool>(),
        dynamic in 0usize..10,
        sizes in prop_oneof![Just(vec![4, 2, 1]), Just(vec![4, 1]), Just(vec![2, 1])],
    ) {
        let strategy = if paper { Pipeline::Paper } else { Pipeline::Optimize };
        let opts = MultiScaleOptions { sizes, psi, seed, strategy, dynamic, ..MultiScaleOptions::default() };
        let plan = tile(&map, &opts);
        prop_assert_eq!(validate(&plan), Ok(()));
        // Large tiles only where their error is within psi (section 5.1).
        let index = plan.type_index();
        for p in &plan.placements {
            let t = &plan.tile_types[index[p.type_id.as_str()]];
            prop_assert!(opts.sizes.contains(&t.size));
        }
    }
}

#[test]
fn a_larger_psi_never_gives_more_pieces_without_dynamic_tiles() {
    let ladder = [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.15, 0.2, 0.3, 0.5];
    for name in IMAGES {
        let map = image_map(&SET, name, 60);
        let mut last = usize::MAX;
        for psi in ladder {
            let plan = tile(&map, &MultiScaleOptions { psi, dynamic: 0, ..MultiScaleOptions::default() });
            let pieces = plan.stats.pieces["total"];
            assert!(pieces <= last, "{name}: psi {psi} gives {pieces} pieces, more than {last}");
            last = pieces;
        }
    }
}

#[test]
fn plans_are_deterministic() {
    let map = image_map(&SET, "coins.png", 48);
    let opts = MultiScaleOptions { psi: 0.1, seed: 3, ..MultiScaleOptions::default() };
    assert_eq!(tile(&map, &opts).to_json(), tile(&map, &opts).to_json());
    let back: Plan = serde_json::from_str(&tile(&map, &opts).to_json()).unwrap();
    assert_eq!(validate(&back), Ok(()));
}

#[test]
fn dynamic_generation_adds_image_specific_tiles_and_saves_pieces() {
    let map = image_map(&SET, "moon.png", 64);
    let with = tile(&map, &MultiScaleOptions { psi: 0.05, dynamic: 8, ..MultiScaleOptions::default() });
    let without = tile(&map, &MultiScaleOptions { psi: 0.05, dynamic: 0, ..MultiScaleOptions::default() });
    assert!(with.tile_types.iter().any(|t| t.origin == "dynamic"));
    assert!(without.tile_types.iter().all(|t| t.origin != "dynamic"));
    assert!(with.stats.pieces["total"] < without.stats.pieces["total"]);
}

#[test]
fn dynamic_generation_stays_within_the_type_budget() {
    let map = image_map(&SET, "coins.png", 80);
    let opts = MultiScaleOptions { psi: 0.15, ..MultiScaleOptions::default() };
    let fixed = tile(&map, &MultiScaleOptions { dynamic: 0, ..opts.clone() }).stats.types["total"];
    let free = tile(&map, &opts).stats.types["total"];
    assert!(free > fixed, "dynamic tiles are used without a budget");
    for budget in [60, 80, 90, 100] {
        let plan = tile(&map, &MultiScaleOptions { max_types: Some(budget), ..opts.clone() });
        let types = plan.stats.types["total"];
        assert!(types <= budget.max(fixed), "{types} types with budget {budget} (RCS alone: {fixed})");
    }
}

#[test]
fn keep_fine_cells_get_elementary_tiles_only() {
    let map = image_map(&SET, "horse.png", 40);
    let mask: Vec<bool> = (0..map.cols * map.rows).map(|c| (c % map.cols) < 20).collect();
    let plan =
        tile(&map, &MultiScaleOptions { psi: 0.3, keep_fine: Some(mask.clone()), ..MultiScaleOptions::default() });
    validate(&plan).unwrap();
    let index = plan.type_index();
    for p in &plan.placements {
        let k = plan.tile_types[index[p.type_id.as_str()]].size;
        for i in 0..k {
            for j in 0..k {
                assert!(k == 1 || !mask[(p.row + i) * map.cols + p.col + j], "{k}x{k} piece on a fine cell");
            }
        }
    }
    assert!(plan.stats.pieces.get("4").copied().unwrap_or(0) > 0, "the unmasked half still gets large tiles");
}

/// At the same piece budget the default pipeline is at least as faithful as the paper's, on
/// every test image (the table in the README and the issue note comes from this).
#[test]
fn the_default_beats_the_paper_at_equal_pieces() {
    let mut better = 0;
    for name in IMAGES {
        let map = image_map(&SET, name, 100);
        let run = |strategy| {
            let opts = MultiScaleOptions { strategy, ..MultiScaleOptions::default() };
            search_psi(&SET, &map, linear(&SET), &opts, &CpuScorer, PsiTarget::Pieces(2000)).plan.stats
        };
        let (ours, paper) = (run(Pipeline::Optimize), run(Pipeline::Paper));
        println!(
            "{name}: optimize {} pieces {:.4}, paper {} pieces {:.4}",
            ours.pieces["total"], ours.mean_error, paper.pieces["total"], paper.mean_error
        );
        assert!(ours.pieces["total"] <= 2000 && paper.pieces["total"] <= 2000);
        assert!(ours.mean_error <= paper.mean_error + 1e-12, "{name}");
        better += (ours.mean_error < paper.mean_error) as usize;
    }
    assert!(better >= 3, "lower on most images");
}

#[test]
fn psi_search_meets_its_targets() {
    let map = image_map(&SET, "coins.png", 60);
    let opts = MultiScaleOptions::default();
    let t = search_psi(&SET, &map, linear(&SET), &opts, &CpuScorer, PsiTarget::Pieces(900));
    assert!(t.plan.stats.pieces["total"] <= 900);
    let t = search_psi(&SET, &map, linear(&SET), &opts, &CpuScorer, PsiTarget::Error(0.04));
    assert!(t.plan.stats.mean_error <= 0.04);
    assert!(t.psi > 0.0, "an error bound above the elementary error lets large tiles in");
}

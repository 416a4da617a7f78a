//! Spending the type budget (issue 8): variants in tilings, the budget over all sizes, the
//! allocation search, and the perceived objective.

mod common;

use std::sync::LazyLock;

use common::{IMAGES, image_map, linear};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::density::DensityMap;
use wangfab::matching::CpuScorer;
use wangfab::plan::{Plan, cell_densities, validate};
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{MultiScaleOptions, Objective, allocate, tile_at};

fn set_with(variants: usize) -> TileSet {
    common::rcs_set(TileSetParams { variants, ..TileSetParams::default() }, &[4, 2])
}

static SETS: LazyLock<[TileSet; 2]> = LazyLock::new(|| [set_with(1), set_with(2)]);

fn tile(set: &TileSet, map: &DensityMap, opts: &MultiScaleOptions) -> Plan {
    tile_at(set, map, linear(set), opts, &CpuScorer, opts.psi).plan
}

/// The perceived error by direct 2-D convolution: for each cell, the Gaussian-weighted mean of
/// the errors of the cells within 3 sigma (weights renormalised over the cells inside the grid).
fn perceived_by_hand(plan: &Plan, sigma: f64) -> f64 {
    let (cols, rows) = (plan.grid.cols as i64, plan.grid.rows as i64);
    let d = cell_densities(plan);
    let e: Vec<f64> = plan.target.density.iter().zip(&d).map(|(t, d)| t - d).collect();
    let r = (3.0 * sigma).ceil() as i64;
    let mut total = 0.0;
    for y in 0..rows {
        for x in 0..cols {
            let (mut sum, mut weight) = (0.0, 0.0);
            for qy in (y - r).max(0)..=(y + r).min(rows - 1) {
                for qx in (x - r).max(0)..=(x + r).min(cols - 1) {
                    let d2 = ((qx - x).pow(2) + (qy - y).pow(2)) as f64;
                    let w = if sigma > 0.0 { (-0.5 * d2 / (sigma * sigma)).exp() } else { 1.0 };
                    sum += w * e[(qy * cols + qx) as usize];
                    weight += w;
                }
            }
            total += (sum / weight).abs();
        }
    }
    total / (cols * rows) as f64
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Plans with variants validate; the stats' perceived error equals the direct convolution;
    /// the perceived objective never has a higher perceived error than the cell objective (it
    /// starts from the cell optimum and only takes moves that lower it).
    #[test]
    fn plans_validate_and_report_the_perceived_error(
        w in 6usize..30,
        h in 6usize..30,
        seed in 0u64..1000,
        variants in 0usize..2,
        sigma in prop_oneof![Just(0.0), Just(0.7), Just(1.0), Just(2.0)],
        psi in 0.0f64..0.3,
    ) {
        let set = &SETS[variants];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let density: Vec<f32> = (0..w * h)
            .map(|i| {
                let smooth = 0.5 + 0.35 * ((i % w) as f32 * 0.4).sin();
                0.1 + 0.8 * (0.7 * smooth + 0.3 * rng.random::<f32>())
            })
            .collect();
        let map = DensityMap { cols: w, rows: h, density };
        let cell = tile(set, &map, &MultiScaleOptions { psi, sigma, ..MultiScaleOptions::default() });
        let perceived = tile(set, &map, &MultiScaleOptions { psi, sigma, objective: Objective::Perceived, ..MultiScaleOptions::default() });
        for plan in [&cell, &perceived] {
            prop_assert_eq!(validate(plan), Ok(()));
            let reported = plan.stats.perceived_error.unwrap();
            let by_hand = perceived_by_hand(plan, sigma);
            prop_assert!((reported - by_hand).abs() < 1e-9, "reported {} vs direct {}", reported, by_hand);
        }
        prop_assert!(perceived.stats.perceived_error.unwrap() <= cell.stats.perceived_error.unwrap() + 1e-12);
    }
}

#[test]
fn sigma_zero_is_the_mean_cell_error() {
    let map = image_map(&SETS[0], "coins.png", 40);
    let plan = tile(&SETS[0], &map, &MultiScaleOptions { sigma: 0.0, ..MultiScaleOptions::default() });
    assert!((plan.stats.perceived_error.unwrap() - plan.stats.mean_error).abs() < 1e-12);
}

#[test]
fn the_validator_rejects_a_wrong_perceived_error() {
    let map = image_map(&SETS[0], "moon.png", 30);
    let mut plan = tile(&SETS[0], &map, &MultiScaleOptions::default());
    plan.stats.perceived_error = plan.stats.perceived_error.map(|p| p + 0.01);
    assert!(validate(&plan).unwrap_err().0.contains("stats"));
}

#[test]
fn variants_lower_the_single_scale_error_on_every_image() {
    for name in IMAGES {
        let map = image_map(&SETS[0], name, 60);
        let opts = MultiScaleOptions { sizes: vec![1], ..MultiScaleOptions::default() };
        let one = tile(&SETS[0], &map, &opts);
        let two = tile(&SETS[1], &map, &opts);
        assert_eq!(validate(&two), Ok(()));
        assert!(two.tile_types.iter().any(|t| t.id.ends_with("-1")), "{name}: a variant is used");
        assert!(
            two.stats.mean_error < one.stats.mean_error,
            "{name}: {} vs {}",
            two.stats.mean_error,
            one.stats.mean_error
        );
    }
}

#[test]
fn tilings_stay_within_the_type_budget() {
    let map = image_map(&SETS[1], "coins.png", 60);
    let opts = MultiScaleOptions { psi: 0.12, ..MultiScaleOptions::default() };
    let free = tile(&SETS[1], &map, &opts).stats.types["total"];
    for budget in [60, 70, 80] {
        assert!(budget < free, "the budget binds");
        let plan = tile(&SETS[1], &map, &MultiScaleOptions { max_types: Some(budget), ..opts.clone() });
        assert_eq!(validate(&plan), Ok(()));
        assert!(plan.stats.types["total"] <= budget, "{} types over {budget}", plan.stats.types["total"]);
    }
}

/// Along the ladder of caps, the candidates of a budget include those of every smaller one: a
/// larger budget never gives a higher error for the same pieces and seed.
#[test]
fn a_larger_type_budget_never_gives_a_higher_error() {
    let map = image_map(&SETS[0], "brick.png", 32);
    let opts = MultiScaleOptions::default();
    let params = TileSetParams::default();
    let pieces = 300;
    let mut last = f64::INFINITY;
    for budget in [24, 48, 72] {
        let a = allocate(&params, &map, linear(&SETS[0]), &opts, &CpuScorer, (budget, pieces), (Generator::Exact, 0))
            .unwrap();
        let s = &a.tiled.plan.stats;
        assert_eq!(validate(&a.tiled.plan), Ok(()));
        assert!(s.pieces["total"] <= pieces && s.types["total"] <= budget, "{budget}: {:?} {:?}", s.pieces, s.types);
        assert!(s.mean_error <= last, "budget {budget}: {} after {last}", s.mean_error);
        last = s.mean_error;
    }
}

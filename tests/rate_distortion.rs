//! The rate-distortion tiler (issue 12): every plan valid by an independent check, budgets met
//! or refused with the least that can be met, and the all-largest tiling at the fewest pieces.

mod common;

use std::collections::HashMap;

use common::{IMAGES, image_map, linear};
use proptest::prelude::*;
use wangfab::Error;
use wangfab::density::DensityMap;
use wangfab::matching::CpuScorer;
use wangfab::plan::{Plan, validate};
use wangfab::tileset::TileSet;
use wangfab::tiling::MultiScaleOptions;
use wangfab::tiling::rd::{Aim, least_pieces, tile_rd};

fn set() -> TileSet {
    common::rcs_set(Default::default(), &[4, 2, 1])
}

/// A `k x k` row-major square turned `r` clockwise quarter turns: new[i][j] = old[k-1-j][i].
fn turn<T: Copy>(v: &[T], k: usize, r: u8) -> Vec<T> {
    let mut out = v.to_vec();
    for _ in 0..r {
        let prev = out.clone();
        for i in 0..k {
            for j in 0..k {
                out[i * k + j] = prev[(k - 1 - j) * k + i];
            }
        }
    }
    out
}

/// Checks a plan without the library's plan code: every cell covered once, every unit edge
/// matched by both cells beside it (edge colours from each type's canonical sides, turned here),
/// one piece per placement, and the stats' pieces, types and mean error recomputed.
fn recheck(plan: &Plan) {
    let (cols, rows) = (plan.grid.cols, plan.grid.rows);
    let types: HashMap<&str, _> = plan.tile_types.iter().map(|t| (t.id.as_str(), t)).collect();
    let mut density = vec![f64::NAN; cols * rows];
    // Each cell's (north, east, south, west) colours as laid.
    let mut sides = vec![[u8::MAX; 4]; cols * rows];
    let mut used = std::collections::HashSet::new();
    for p in &plan.placements {
        let t = types[p.type_id.as_str()];
        used.insert(t.id.as_str());
        let k = t.size;
        assert!(p.col + k <= cols && p.row + k <= rows, "{} outside the grid", t.id);
        // The boundary unit edges clockwise from the top-left corner: north left to right, east
        // top to bottom, south right to left, west bottom to top; a quarter turn shifts them by k.
        let ring: Vec<u8> = t
            .edges
            .north
            .iter()
            .chain(&t.edges.east)
            .chain(t.edges.south.iter().rev())
            .chain(t.edges.west.iter().rev())
            .copied()
            .collect();
        let shift = (4 * k - (p.rotation as usize % 4) * k) % (4 * k);
        let at = |i: usize| ring[(i + shift) % (4 * k)];
        let d = turn(&t.density, k, p.rotation);
        for i in 0..k {
            for j in 0..k {
                let c = (p.row + i) * cols + p.col + j;
                assert!(density[c].is_nan(), "cell {c} covered twice");
                density[c] = d[i * k + j];
                let s = &mut sides[c];
                if i == 0 {
                    s[0] = at(j);
                }
                if j == k - 1 {
                    s[1] = at(k + i);
                }
                if i == k - 1 {
                    s[2] = at(3 * k - 1 - j);
                }
                if j == 0 {
                    s[3] = at(4 * k - 1 - i);
                }
            }
        }
    }
    assert!(density.iter().all(|d| !d.is_nan()), "every cell covered");
    for r in 0..rows {
        for c in 0..cols {
            let s = sides[r * cols + c];
            if c + 1 < cols && s[1] != u8::MAX {
                let o = sides[r * cols + c + 1][3];
                assert!(o == u8::MAX || o == s[1], "vertical edge east of ({c}, {r})");
            }
            if r + 1 < rows && s[2] != u8::MAX {
                let o = sides[(r + 1) * cols + c][0];
                assert!(o == u8::MAX || o == s[2], "horizontal edge south of ({c}, {r})");
            }
        }
    }
    let error: f64 =
        plan.target.density.iter().zip(&density).map(|(t, d)| (t - d).abs()).sum::<f64>() / (cols * rows) as f64;
    assert!((error - plan.stats.mean_error).abs() < 1e-6, "mean error {error} vs {}", plan.stats.mean_error);
    assert_eq!(plan.stats.pieces["total"], plan.placements.len());
    assert_eq!(plan.stats.types["total"], used.len());
}

fn random_map() -> impl Strategy<Value = DensityMap> {
    (3usize..26, 3usize..22, any::<u64>()).prop_map(|(cols, rows, seed)| {
        let mut x = seed | 1;
        let density = (0..cols * rows)
            .map(|i| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let smooth = 0.5 + 0.35 * ((i % cols) as f32 * 0.4).sin() * ((i / cols) as f32 * 0.3).cos();
                (0.7 * smooth + 0.3 * (x % 1000) as f32 / 1000.0).clamp(0.1, 0.9)
            })
            .collect();
        DensityMap::new(cols, rows, density)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn every_plan_is_valid_and_meets_its_piece_budget(map in random_map(), f in 0.0f64..1.0, lambda in 0.0f64..0.3) {
        let set = set();
        let opts = MultiScaleOptions { dynamic: 2, ..Default::default() };
        let at = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Lambda(lambda)).unwrap();
        validate(&at.plan).unwrap();
        recheck(&at.plan);
        let (cells, p_min) = (map.cols * map.rows, least_pieces(map.cols, map.rows, &opts.sizes, None));
        let budget = p_min + ((cells - p_min) as f64 * f) as usize;
        let r = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(budget)).unwrap();
        validate(&r.plan).unwrap();
        recheck(&r.plan);
        prop_assert!(r.plan.stats.pieces["total"] <= budget);
        let t = tile_rd(&set, &map, linear(&set), &MultiScaleOptions { max_types: Some(30), ..opts.clone() }, &CpuScorer, Aim::Pieces(budget)).unwrap();
        recheck(&t.plan);
        prop_assert!(t.plan.stats.types["total"] <= 30 && t.plan.stats.pieces["total"] <= budget);
        let below = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(p_min - 1));
        prop_assert!(matches!(below, Err(Error::Budget(ref m)) if m.contains(&p_min.to_string())));
    }
}

#[test]
fn least_pieces_counts_the_all_largest_tiling() {
    // 10 x 7: two 4x4 blocks, then 2x2 quadrants (one row of them), then cells.
    // Two 4x4 blocks and two 2x2 quadrants on top; below, six quadrants and a row of 10 cells.
    assert_eq!(least_pieces(10, 7, &[4, 2, 1], None), 2 + 2 + 5 + 10);
    assert_eq!(least_pieces(8, 8, &[4, 2, 1], None), 4);
    assert_eq!(least_pieces(8, 8, &[2, 1], None), 16);
    assert_eq!(least_pieces(5, 5, &[1], None), 25);
    assert_eq!(least_pieces(5, 4, &[4, 1], None), 1 + 4);
}

#[test]
fn the_fewest_pieces_give_a_valid_all_largest_plan_on_every_image() {
    let set = set();
    for name in IMAGES {
        let map = image_map(&set, name, 100);
        let p_min = least_pieces(map.cols, map.rows, &[4, 2, 1], None);
        let opts = MultiScaleOptions { max_types: Some(90), ..Default::default() };
        let r = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(p_min)).unwrap();
        validate(&r.plan).unwrap();
        recheck(&r.plan);
        assert_eq!(r.plan.stats.pieces["total"], p_min, "{name}");
        assert!(r.plan.stats.types["total"] <= 90, "{name}");
    }
}

#[test]
fn type_budgets_below_the_classes_are_refused() {
    let set = set();
    let map = image_map(&set, "moon.png", 20);
    let opts = MultiScaleOptions { max_types: Some(23), ..Default::default() };
    let r = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(200));
    assert!(matches!(r, Err(Error::Budget(ref m)) if m.contains("24")), "{:?}", r.err());
}

#[test]
fn the_sweep_front_never_rises_with_the_budgets() {
    let dir = tempfile::tempdir().unwrap();
    let img = common::data("moon.png");
    // 24 x 16 cells: 24 blocks of 4x4 at the fewest pieces, 384 cells at the most.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wangfab"))
        .args(["sweep", img.to_str().unwrap(), "--cols", "24", "--rows", "16", "--pieces", "24:384:5"])
        .args(["--types", "30,48", "--out", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("pareto.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect();
    assert_eq!(rows.len(), 10);
    let num = |r: &Vec<String>, i: usize| r[i].parse::<f64>().unwrap();
    // types_budget, pieces_budget, variants, price, pieces, types, .., mean_error (9).
    for r in &rows {
        assert!(num(r, 4) <= num(r, 1) && num(r, 5) <= num(r, 0), "budgets met: {r:?}");
    }
    for budget in [&rows[..5], &rows[5..]] {
        for w in budget.windows(2) {
            assert!(num(&w[1], 9) <= num(&w[0], 9), "more pieces, no more error: {w:?}");
        }
    }
    for (a, b) in rows[..5].iter().zip(&rows[5..]) {
        assert!(num(b, 9) <= num(a, 9), "more types, no more error: {a:?} {b:?}");
    }
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("panicked"));
}

/// A tiling asked to stop (`MultiScaleOptions::stop`, the viewer's Cancel) returns
/// `Error::Stopped` at the next step of its search: it asks a handful of times after the request,
/// where the whole search asks dozens of times.
#[test]
fn a_stopped_search_ends_at_its_next_step() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use wangfab::tiling::Stop;
    let set = set();
    let map = image_map(&set, "coins.png", 32);
    let counted = |from: usize| {
        let asked = Arc::new(AtomicUsize::new(0));
        let a = asked.clone();
        let stop = Stop::when(move || a.fetch_add(1, Ordering::SeqCst) + 1 >= from);
        (asked, MultiScaleOptions { stop, ..Default::default() })
    };
    let (asked, opts) = counted(usize::MAX);
    let whole = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(80));
    assert!(whole.is_ok());
    let whole = asked.load(Ordering::SeqCst);
    assert!(whole > 20, "the whole search asks at every step ({whole})");
    for from in [1, 4, 10] {
        let (asked, opts) = counted(from);
        let r = tile_rd(&set, &map, linear(&set), &opts, &CpuScorer, Aim::Pieces(80));
        assert!(matches!(r, Err(Error::Stopped)), "asked to stop at {from}");
        let n = asked.load(Ordering::SeqCst);
        assert!(n <= from + 10, "asked {n} times after a stop at the {from}th of {whole}");
    }
}

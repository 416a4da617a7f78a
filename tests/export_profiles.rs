//! Cuttable by construction (issue 13): a tile set built for a fabrication profile, with random
//! sizes (kerf, minimum feature, clearance), tiles random density maps into plans whose every
//! piece passes the manufacturability check, with every STL closed, manifold and one body, every
//! cut path one region (ids may still fall back to beside the part, as bom.csv states); the plan records its profile and the export refuses it under sizes it
//! cannot be cut with. Re-exporting into a used folder leaves exactly the new files.

mod common;
mod export_support;

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::density::{DensityMap, Mapping, RangeMode};
use wangfab::export::fab::{ExportOptions, FabProfile, export, piece_outlines};
use wangfab::matching::CpuScorer;
use wangfab::plan::{Plan, validate};
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::{MultiScaleOptions, tile_at};

/// A smooth random map of `cols x rows` cells over the set's range, with flat patches at both ends.
fn random_map(set: &TileSet, cols: usize, rows: usize, seed: u64) -> DensityMap {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = set.params.density_range;
    let bumps: Vec<(f64, f64, f64, f64)> = (0..6)
        .map(|_| {
            (
                rng.random::<f64>() * cols as f64,
                rng.random::<f64>() * rows as f64,
                2.0 + 4.0 * rng.random::<f64>(),
                rng.random::<f64>() * 2.0 - 1.0,
            )
        })
        .collect();
    let density = (0..rows * cols)
        .map(|i| {
            let (x, y) = ((i % cols) as f64, (i / cols) as f64);
            let v: f64 = 0.5
                + bumps
                    .iter()
                    .map(|&(bx, by, s, a)| a * (-((x - bx).powi(2) + (y - by).powi(2)) / (s * s)).exp())
                    .sum::<f64>();
            (lo + (hi - lo) * v.clamp(0.0, 1.0)) as f32
        })
        .collect();
    DensityMap::new(cols, rows, density)
}

fn plan_for(profile: &FabProfile, seed: u64) -> Plan {
    let params = TileSetParams { fab: Some(profile.clone()), ..TileSetParams::default() };
    let set = common::rcs_set(params, &[4, 2]);
    let map = random_map(&set, 14, 10, seed);
    let opts = MultiScaleOptions::default();
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    let plan = tile_at(&set, &map, mapping, &opts, &CpuScorer, opts.psi).plan;
    validate(&plan).unwrap();
    plan
}

/// Closed, consistently wound (every directed edge once, its twin once) and one body.
fn assert_stl_one_closed_body(bytes: &[u8], what: &str) {
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "{what}");
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    let mut ids: HashMap<[u32; 3], usize> = HashMap::new();
    let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
    let mut tris = Vec::with_capacity(n);
    for i in 0..n {
        let base = 84 + 50 * i + 12;
        let idx: Vec<usize> = (0..3)
            .map(|j| {
                let p = [f(base + 12 * j), f(base + 12 * j + 4), f(base + 12 * j + 8)].map(f32::to_bits);
                let len = ids.len();
                *ids.entry(p).or_insert(len)
            })
            .collect();
        for j in 0..3 {
            *edges.entry((idx[j], idx[(j + 1) % 3])).or_insert(0) += 1;
        }
        tris.push([idx[0], idx[1], idx[2]]);
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1, "{what}: edge {a}-{b} used {count} times one way");
        assert_eq!(edges.get(&(b, a)), Some(&1), "{what}: edge {a}-{b} has no twin");
    }
    // Bodies: vertices joined by triangles (union-find).
    let mut parent: Vec<usize> = (0..ids.len()).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        p[x] = r;
        r
    }
    for t in &tris {
        for j in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[j]));
            parent[a] = b;
        }
    }
    let bodies: BTreeSet<usize> = (0..ids.len()).map(|v| find(&mut parent, v)).collect();
    assert_eq!(bodies.len(), 1, "{what}: {} bodies", bodies.len());
}

fn files_under(dir: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out
}

fn check_plan(profile: &FabProfile, seed: u64) {
    let plan = plan_for(profile, seed);
    assert_eq!(plan.fab.as_ref(), Some(profile), "the plan records its profile");
    let dir = tempfile::tempdir().unwrap();
    let opts = ExportOptions { stl: true, ..ExportOptions::from_profile(profile) };
    let report = export(&plan, dir.path(), &opts).unwrap();
    let what = profile.describe();
    for t in &report.types {
        assert!(t.violations.is_empty(), "{what}: type {}: {:?}", t.id, t.violations);
        let stl = std::fs::read(dir.path().join(format!("types/{}.stl", t.file_stem))).unwrap();
        assert_stl_one_closed_body(&stl, &format!("{what}: type {}", t.id));
    }
    for (o, t) in piece_outlines(&plan, &opts).unwrap().iter().zip(&report.types) {
        assert_eq!(o.regions, 1, "{what}: type {}", t.id);
        let cut = o.kerfed(opts.kerf_mm);
        assert!(cut.regions == 1 && cut.crossings.is_empty(), "{what}: type {}: cut path", t.id);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn plans_built_for_random_profiles_are_cuttable(
        laser in proptest::bool::ANY,
        kerf in 0.0f64..0.2,
        min_feature in 0.3f64..0.5,
        clearance in 0.05f64..0.15,
        seed in 0u64..1000,
    ) {
        let name = if laser { "laser-3mm" } else { "print-pla" };
        let base = FabProfile::named(name).unwrap();
        let profile = FabProfile { kerf_mm: kerf, min_feature_mm: min_feature, clearance_mm: clearance, ..base };
        check_plan(&profile, seed);
    }
}

#[test]
fn the_named_profiles_are_cuttable() {
    for name in FabProfile::NAMES {
        check_plan(&FabProfile::named(name).unwrap(), 7);
    }
}

#[test]
fn a_plan_that_cannot_be_cut_with_the_profile_is_refused_and_nothing_written() {
    let plan = export_support::PLAN.clone();
    let dir = tempfile::tempdir().unwrap();
    // The default set's 1 mm edges under 1.2 mm features.
    let profile = FabProfile { min_feature_mm: 1.2, ..FabProfile::named("laser-3mm").unwrap() };
    let err = export(&plan, dir.path(), &ExportOptions::from_profile(&profile)).unwrap_err().to_string();
    assert!(err.contains("cannot be cut with profile laser-3mm") && !err.contains('\n'), "{err}");
    assert!(files_under(dir.path()).is_empty());
}

#[test]
fn reexporting_a_smaller_plan_leaves_exactly_its_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    let big = export_support::plan(24);
    let small = export_support::plan(8);
    let opts = ExportOptions { stl: true, ..ExportOptions::default() };
    export(&big, dir.path(), &opts).unwrap();
    let before = files_under(dir.path());
    let report = export(&small, dir.path(), &ExportOptions::default()).unwrap();
    let after = files_under(dir.path());
    let mut want: BTreeSet<String> =
        report.files.iter().map(|p| p.strip_prefix(dir.path()).unwrap().to_string_lossy().into_owned()).collect();
    want.insert("notes.txt".to_string());
    assert!(before.len() > after.len(), "{} files before, {} after", before.len(), after.len());
    assert_eq!(after, want);
}

//! The fabrication files of a plan (issue "Fabrication output"): the cut files render back to the
//! plan's densities as one piece each, the DXF reads back closed with the SVG's areas, the STL is
//! closed with the right volume, the sheets hold every piece once without overlap, and the output is
//! deterministic.

mod common;
mod export_support;

use std::collections::{HashMap, HashSet};
use std::path::Path;

use export_support::{PLAN, components, no_kerf, render, svg_area};
use wangfab::export::fab::{BOM_HEADER, CUT_LAYER, ENGRAVE_LAYER, ExportOptions, ExportReport, Problem, export};

fn export_to(dir: &Path, opts: &ExportOptions) -> ExportReport {
    export(&PLAN, dir, opts).unwrap()
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

/// Black fraction per cell of a `k x k` piece whose square's top-left corner is at `at` (mm) in a
/// render, counting the pixels of the box `lo..hi` (mm) to the cell they are nearest, so that a tab
/// outside the square counts for the cell whose edge carries it.
fn cell_fractions(
    r: &export_support::Render,
    at: (f64, f64),
    k: usize,
    cell_mm: f64,
    lo: (f64, f64),
    hi: (f64, f64),
) -> Vec<f64> {
    let mut black = vec![0usize; k * k];
    let (x0, y0) = r.pixel(lo.0, lo.1);
    let (x1, y1) = r.pixel(hi.0, hi.1);
    let clamp = |v: f64| (v.floor().max(0.0) as usize).min(k - 1);
    for y in (y0.floor().max(0.0) as usize)..(y1.ceil() as usize).min(r.h) {
        for x in (x0.floor().max(0.0) as usize)..(x1.ceil() as usize).min(r.w) {
            if r.black(x, y) {
                let (mx, my) =
                    (r.origin.0 + (x as f64 + 0.5) / r.px_per_mm, r.origin.1 + (y as f64 + 0.5) / r.px_per_mm);
                black[clamp((my - at.1) / cell_mm) * k + clamp((mx - at.0) / cell_mm)] += 1;
            }
        }
    }
    let per_cell = (cell_mm * r.px_per_mm).powi(2);
    black.iter().map(|&b| b as f64 / per_cell).collect()
}

#[test]
fn every_cut_file_renders_back_to_the_plans_densities_as_one_piece() {
    let dir = tempfile::tempdir().unwrap();
    let opts = no_kerf();
    let report = export_to(dir.path(), &opts);
    let sizes: HashSet<usize> = report.types.iter().map(|t| t.size).collect();
    assert_eq!(sizes, HashSet::from([1, 2, 4]), "the test plan has pieces of every size");
    let t_mm = opts.tile_mm;
    for (t, ty) in report.types.iter().zip(&PLAN.tile_types) {
        let svg = read(dir.path(), &format!("types/{}.svg", t.file_stem));
        let k = t.size;
        let side = k as f64 * t_mm;
        // 64 px per cell: each cell's black fraction is its density, joints included.
        let r = render(&svg, 64.0 / t_mm);
        let m = 5.0;
        let fractions = cell_fractions(&r, (0.0, 0.0), k, t_mm, (-m, -m), (side + m, side + m));
        for (i, (&f, &d)) in fractions.iter().zip(&ty.density).enumerate() {
            assert!((f - d).abs() <= 0.02, "type {} cell {i}: black {f:.4}, density {d:.4}", t.id);
        }
        // One black component (finely, so that the thin hooks stay whole), unless the check says
        // a joint cuts the part.
        if t.violations.iter().all(|v| v.problem != Problem::Crossing) {
            let fine = render(&svg, 256.0 / t_mm);
            let mask: Vec<bool> = fine.alpha.iter().map(|&a| a >= 128).collect();
            assert_eq!(components(&mask, fine.w, 1), 1, "type {} is one piece", t.id);
        }
    }
}

#[test]
fn kerf_compensation_moves_every_outline_out_by_half_the_kerf() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let opts = ExportOptions { kerf_mm: 0.1, ..no_kerf() };
    let nominal = export_to(a.path(), &no_kerf());
    let kerfed = export_to(b.path(), &opts);
    for (n, k) in nominal.types.iter().zip(&kerfed.types) {
        let name = format!("types/{}.svg", n.file_stem);
        let (an, ak) = (svg_area(&read(a.path(), &name)), svg_area(&read(b.path(), &name)));
        assert!((an - n.area_mm2).abs() < 0.005 * n.area_mm2, "type {}: svg {an} vs {}", n.id, n.area_mm2);
        // The part grows by about half the kerf times its perimeter.
        let perimeter = wangfab::export::fab::piece_outlines(&PLAN, &opts).unwrap()
            [nominal.types.iter().position(|t| t.id == n.id).unwrap()]
        .segments()
        .map(|(p, q)| p.distance(q))
        .sum::<f64>();
        let grown = ak - an;
        assert!(
            (grown - 0.05 * perimeter).abs() < 0.1 * 0.05 * perimeter,
            "type {}: {grown} vs {}",
            k.id,
            0.05 * perimeter
        );
    }
}

#[test]
fn dxf_files_read_back_closed_with_the_svg_areas() {
    let dir = tempfile::tempdir().unwrap();
    let report = export_to(dir.path(), &ExportOptions::default());
    for t in &report.types {
        let d = dxf::Drawing::load_file(dir.path().join(format!("types/{}.dxf", t.file_stem))).unwrap();
        let (mut area, mut polylines, mut texts) = (0.0, 0, 0);
        for e in d.entities() {
            match &e.specific {
                dxf::entities::EntityType::LwPolyline(p) => {
                    assert_eq!(e.common.layer, CUT_LAYER);
                    assert!(p.is_closed(), "type {}: closed", t.id);
                    let v = &p.vertices;
                    let n = v.len();
                    area += (0..n).map(|i| v[i].x * v[(i + 1) % n].y - v[(i + 1) % n].x * v[i].y).sum::<f64>() / 2.0;
                    polylines += 1;
                }
                dxf::entities::EntityType::Text(x) => {
                    assert_eq!(e.common.layer, ENGRAVE_LAYER);
                    assert_eq!(x.value, t.id);
                    texts += 1;
                }
                other => panic!("unexpected entity {other:?}"),
            }
        }
        assert!(polylines >= 1 && texts == 1);
        // y up: outer boundaries counter-clockwise, holes clockwise, so the sum is the part's area.
        let svg = svg_area(&std::fs::read_to_string(dir.path().join(format!("types/{}.svg", t.file_stem))).unwrap());
        assert!((area - svg).abs() < 0.005 * svg, "type {}: dxf {area} vs svg {svg}", t.id);
    }
    // Sheets: one block per type on the sheet, one insert per piece.
    for (n, pieces) in report.sheets.iter().enumerate() {
        let d = dxf::Drawing::load_file(dir.path().join(format!("sheets/sheet-{:03}.dxf", n + 1))).unwrap();
        let inserts = d.entities().filter(|e| matches!(e.specific, dxf::entities::EntityType::Insert(_))).count();
        assert_eq!(inserts, pieces.len());
        let used: HashSet<usize> = pieces.iter().map(|p| p.ty).collect();
        let blocks: HashSet<String> = d.blocks().map(|b| b.name.clone()).collect();
        for t in used {
            assert!(blocks.contains(&wangfab::export::fab::block_name(&report.types[t].id)));
        }
    }
}

#[test]
fn stl_pieces_are_closed_and_hold_area_times_thickness() {
    let dir = tempfile::tempdir().unwrap();
    let opts = ExportOptions { stl: true, thickness_mm: 4.0, ..ExportOptions::default() };
    let report = export_to(dir.path(), &opts);
    for t in &report.types {
        let bytes = std::fs::read(dir.path().join(format!("types/{}.stl", t.file_stem))).unwrap();
        let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        assert_eq!(bytes.len(), 84 + 50 * n);
        let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        let mut ids: HashMap<[u32; 3], usize> = HashMap::new();
        let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
        let mut volume = 0.0;
        for i in 0..n {
            let base = 84 + 50 * i + 12;
            let v: Vec<[f32; 3]> =
                (0..3).map(|j| [f(base + 12 * j), f(base + 12 * j + 4), f(base + 12 * j + 8)]).collect();
            let idx: Vec<usize> = v
                .iter()
                .map(|p| {
                    let len = ids.len();
                    *ids.entry(p.map(f32::to_bits)).or_insert(len)
                })
                .collect();
            for j in 0..3 {
                *edges.entry((idx[j], idx[(j + 1) % 3])).or_insert(0) += 1;
            }
            let p: Vec<[f64; 3]> = v.iter().map(|p| p.map(f64::from)).collect();
            let cross = [
                p[1][1] * p[2][2] - p[1][2] * p[2][1],
                p[1][2] * p[2][0] - p[1][0] * p[2][2],
                p[1][0] * p[2][1] - p[1][1] * p[2][0],
            ];
            volume += (p[0][0] * cross[0] + p[0][1] * cross[1] + p[0][2] * cross[2]) / 6.0;
        }
        // Every edge in both directions exactly once: each is shared by two triangles that agree
        // on the orientation.
        for (&(a, b), &count) in &edges {
            assert_eq!(count, 1, "type {}: edge {a}-{b} used {count} times one way", t.id);
            assert_eq!(edges.get(&(b, a)), Some(&1), "type {}: edge {a}-{b} has no twin", t.id);
        }
        let want = t.area_mm2 * 4.0;
        assert!((volume - want).abs() < 0.005 * want, "type {}: volume {volume} vs {want}", t.id);
    }
}

#[test]
fn sheets_hold_every_piece_of_the_bom_once_without_overlap() {
    let dir = tempfile::tempdir().unwrap();
    let opts = ExportOptions { sheet_mm: [300.0, 200.0], ..no_kerf() };
    let report = export_to(dir.path(), &opts);
    let bom = read(dir.path(), "bom.csv");
    let mut lines = bom.lines();
    assert_eq!(lines.next(), Some(BOM_HEADER));
    let mut bom_counts = HashMap::new();
    for (line, t) in lines.zip(&report.types) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0], t.id);
        assert_eq!(f[1].parse::<usize>().unwrap(), t.size);
        bom_counts.insert(t.id.clone(), f[3].parse::<usize>().unwrap());
    }
    let mut plan_counts = HashMap::new();
    for p in &PLAN.placements {
        *plan_counts.entry(p.type_id.clone()).or_insert(0) += 1;
    }
    assert_eq!(bom_counts, plan_counts, "the BOM counts the plan's pieces");
    let mut placed = HashMap::new();
    let s = opts.spacing_mm;
    for (n, pieces) in report.sheets.iter().enumerate() {
        for (i, a) in pieces.iter().enumerate() {
            *placed.entry(report.types[a.ty].id.clone()).or_insert(0) += 1;
            assert!(
                a.lo.x >= s - 1e-9 && a.lo.y >= s - 1e-9 && a.hi.x <= 300.0 - s + 1e-9 && a.hi.y <= 200.0 - s + 1e-9
            );
            let fp = report.types[a.ty].footprint;
            assert!((a.lo - (a.at + fp.0)).length() < 1e-9 && (a.hi - (a.at + fp.1)).length() < 1e-9);
            for b in &pieces[i + 1..] {
                let apart = a.hi.x + s <= b.lo.x + 1e-9
                    || b.hi.x + s <= a.lo.x + 1e-9
                    || a.hi.y + s <= b.lo.y + 1e-9
                    || b.hi.y + s <= a.lo.y + 1e-9;
                assert!(apart, "sheet {n}: {a:?} and {b:?} overlap");
            }
        }
        // The sheet renders back to each piece's densities where the packing put it.
        let svg = read(dir.path(), &format!("sheets/sheet-{:03}.svg", n + 1));
        assert_eq!(svg.matches("<use ").count(), pieces.len());
        let r = render(&svg, 64.0 / opts.tile_mm);
        for p in pieces {
            let t = &report.types[p.ty];
            let fr = cell_fractions(&r, (p.at.x, p.at.y), t.size, opts.tile_mm, (p.lo.x, p.lo.y), (p.hi.x, p.hi.y));
            for (&f, &d) in fr.iter().zip(&PLAN.tile_types[p.ty].density) {
                assert!((f - d).abs() <= 0.02, "sheet {n}, type {}: black {f:.4}, density {d:.4}", t.id);
            }
        }
    }
    assert_eq!(placed, plan_counts, "every piece placed exactly once");
}

#[test]
fn the_same_plan_gives_the_same_bytes() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let opts = ExportOptions { stl: true, ..ExportOptions::default() };
    let ra = export_to(a.path(), &opts);
    export_to(b.path(), &opts);
    assert!(ra.files.len() > 10 && ra.pages >= 1);
    for f in &ra.files {
        let rel = f.strip_prefix(a.path()).unwrap();
        assert_eq!(std::fs::read(f).unwrap(), std::fs::read(b.path().join(rel)).unwrap(), "{}", rel.display());
    }
}

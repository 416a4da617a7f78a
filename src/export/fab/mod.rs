//! Fabrication output ("Fabricable Multi-Scale Wang Tiles", section 6): what a maker sends to a laser
//! cutter or 3D printer and follows on the wall.
//!
//! For a plan, [`export`] writes into a folder:
//! - `types/<id>.svg` and `.dxf`: the cut file of each tile type at physical size, kerf compensated,
//!   with interlocking joints on the black segment of every border edge and the id engraved;
//!   `types/<id>.stl` with `stl`: the piece extruded for printing;
//! - `sheets/sheet-NNN.svg` and `.dxf`: every piece the plan needs, packed on the cutter's sheets;
//! - `guide/overview.svg` and `guide/page-NNN.svg`: the assembly guide;
//! - `bom.csv`: the bill of materials; `check.csv`: what the manufacturability check found.
//!
//! The geometry of a type is computed once and shared by every file and piece that shows it. Every
//! file is staged and renamed into place only when all are written.

mod bom;
mod check;
mod dxf;
mod guide;
mod joint;
mod neighbours;
mod outline;
mod poly;
mod profile;
mod sheets;
mod stl;
mod svg;

use std::collections::HashMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

use glam::DVec2;
use rayon::prelude::*;

pub use crate::plan::FabProfile;
pub use bom::{HEADER as BOM_HEADER, sheet_area};
pub use check::{Problem, Violation, check, check_cut, crossings};
pub use dxf::{CUT_LAYER, ENGRAVE_LAYER, block_name};
pub use guide::{Page, column_name};
pub use joint::{
    HOOK_REACH, Joint, JointKind, TAB_REACH, TAB_ROOM, candidates as joint_candidates, choose as choose_joints,
    curve as joint_curve, kind as joint_kind,
};
pub use outline::{
    Contour, OutlineParams, PieceOutline, piece_outline, piece_outline_with, point_segment, signed_area,
};
pub use profile::FabLimits;
pub use sheets::{SheetPiece, def_id, pack};
pub use svg::{CUT_COLOUR, ENGRAVE_COLOUR, Label, path_data};

use super::{Staged, render_cells};
use crate::Error;
use crate::limits::number;
use crate::plan::{Plan, validate};

/// The largest cell side (mm).
pub const MAX_TILE_MM: f64 = 500.0;
/// The largest plate thickness of the printed pieces (mm).
pub const MAX_THICKNESS_MM: f64 = 100.0;
/// The largest sheet side (mm).
pub const MAX_SHEET_MM: f64 = 5000.0;

/// The sizes and choices of an export, in millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// Side of one elementary cell (the paper: 30 mm).
    pub tile_mm: f64,
    /// Width of the cut; outlines run half of it outside the part.
    pub kerf_mm: f64,
    /// Size of a joint: a tab's head diameter; hooks reach [`HOOK_REACH`] of it across the edge.
    pub joint_mm: f64,
    /// Play between mating joints (each side pulled back by half of it).
    pub clearance_mm: f64,
    /// The narrowest black part the process makes (the paper: 0.1 mm).
    pub min_feature_mm: f64,
    /// Plate thickness of the printed pieces.
    pub thickness_mm: f64,
    /// Also write an STL per type.
    pub stl: bool,
    /// Sheet width and height.
    pub sheet_mm: [f64; 2],
    /// Space between pieces on a sheet and around its edge.
    pub spacing_mm: f64,
    /// Paper of the assembly guide.
    pub page: Page,
    /// The fabrication profile the sizes come from, when one is in effect: then a plan whose
    /// pieces cannot be cut with them is refused (nothing is written) instead of reported.
    pub profile: Option<String>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions::DEFAULT
    }
}

impl ExportOptions {
    /// The paper's 30 mm cells and 0.1 mm features, a 0.1 mm laser kerf, 600 x 400 mm sheets.
    pub const DEFAULT: ExportOptions = ExportOptions {
        tile_mm: 30.0,
        kerf_mm: 0.1,
        joint_mm: 2.5,
        clearance_mm: 0.05,
        min_feature_mm: 0.1,
        thickness_mm: 3.0,
        stl: false,
        sheet_mm: [600.0, 400.0],
        spacing_mm: 2.0,
        page: Page::A4,
        profile: None,
    };

    /// The sizes of a fabrication profile, the rest as [`ExportOptions::DEFAULT`].
    pub fn from_profile(p: &FabProfile) -> ExportOptions {
        ExportOptions {
            tile_mm: p.tile_mm,
            kerf_mm: p.kerf_mm,
            joint_mm: p.joint_mm,
            clearance_mm: p.clearance_mm,
            min_feature_mm: p.min_feature_mm,
            thickness_mm: p.thickness_mm,
            profile: Some(p.name.clone()),
            ..ExportOptions::DEFAULT
        }
    }

    /// Checks the sizes on their own (before any plan is read or any work done).
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Param(m));
        for (name, v) in [
            ("tile_mm", self.tile_mm),
            ("joint_mm", self.joint_mm),
            ("min_feature_mm", self.min_feature_mm),
            ("thickness_mm", self.thickness_mm),
            ("spacing_mm", self.spacing_mm),
            ("sheet_mm width", self.sheet_mm[0]),
            ("sheet_mm height", self.sheet_mm[1]),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} {} must be a positive number", number(v)));
            }
        }
        for (name, v) in [("kerf_mm", self.kerf_mm), ("clearance_mm", self.clearance_mm)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("{name} {} must be zero or a positive number", number(v)));
            }
        }
        // Physical bounds: a tile a hand can hold, a sheet a cutter takes, a plate, not a wall.
        for (name, v, max) in [
            ("tile_mm", self.tile_mm, MAX_TILE_MM),
            ("thickness_mm", self.thickness_mm, MAX_THICKNESS_MM),
            ("sheet_mm width", self.sheet_mm[0], MAX_SHEET_MM),
            ("sheet_mm height", self.sheet_mm[1], MAX_SHEET_MM),
            ("min_feature_mm", self.min_feature_mm, self.tile_mm / 4.0),
            ("spacing_mm", self.spacing_mm, self.sheet_mm[0].min(self.sheet_mm[1]) / 4.0),
        ] {
            if v > max {
                return bad(format!("{name} {} is over {} mm", number(v), number(max)));
            }
        }
        if self.kerf_mm > self.min_feature_mm {
            return bad(format!(
                "kerf_mm {} is wider than min_feature_mm {}: the cut would burn away the finest parts",
                self.kerf_mm, self.min_feature_mm
            ));
        }
        if self.spacing_mm < self.kerf_mm {
            return bad(format!("spacing_mm {} must be at least the kerf ({})", self.spacing_mm, self.kerf_mm));
        }
        if self.clearance_mm >= self.joint_mm / 4.0 {
            return bad(format!(
                "clearance_mm {} must be under a quarter of joint_mm {}",
                self.clearance_mm, self.joint_mm
            ));
        }
        let reach = TAB_REACH * self.joint_mm;
        if reach > self.tile_mm / 4.0 {
            return bad(format!(
                "joint_mm {} is too large for {} mm tiles: its tabs would reach {reach} mm, over a quarter of the tile",
                self.joint_mm, self.tile_mm
            ));
        }
        Ok(())
    }

    /// Checks the sizes against the plan's edges.
    fn validate_for(&self, plan: &Plan) -> Result<(), Error> {
        let widest = plan.edge_widths.iter().copied().fold(0.0, f64::max) * self.tile_mm;
        if 2.0 * TAB_ROOM * self.joint_mm > widest {
            return Err(Error::Param(format!(
                "joint_mm {} is larger than the edges: a tab needs {} mm of segment, the widest is {} mm",
                self.joint_mm,
                2.0 * TAB_ROOM * self.joint_mm,
                svg::num(widest)
            )));
        }
        Ok(())
    }

    /// The outline sizes of the export (joints chosen per plan).
    pub fn outline_params(&self) -> OutlineParams {
        OutlineParams::new(self.tile_mm, self.joint_mm, self.clearance_mm)
    }

    /// Height of the engraved labels.
    pub fn label_mm(&self) -> f64 {
        self.tile_mm / 10.0
    }
}

/// Label heights tried, as fractions of [`ExportOptions::label_mm`], largest first.
const LABEL_SCALES: [f64; 6] = [1.0, 0.8, 0.6, 0.45, 0.35, 0.25];
/// The smallest engraved label (mm) worth making.
const MIN_LABEL_MM: f64 = 0.8;

/// What was made of one tile type.
#[derive(Clone, Debug, PartialEq)]
pub struct TypeReport {
    pub id: String,
    pub size: usize,
    /// Mean of its cell densities.
    pub density: f64,
    /// Pieces the plan places.
    pub count: usize,
    /// Black area of one piece (nominal outline), mm^2.
    pub area_mm2: f64,
    /// Box one piece takes (cut path and label), relative to its square's top-left corner.
    pub footprint: (DVec2, DVec2),
    pub label: Label,
    /// Its cut files' name without extension, in `types/`.
    pub file_stem: String,
    pub violations: Vec<Violation>,
}

/// What [`export`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportReport {
    pub types: Vec<TypeReport>,
    /// Per sheet, its pieces (`ty` indexes `types`).
    pub sheets: Vec<Vec<SheetPiece>>,
    /// Guide pages besides the overview.
    pub pages: usize,
    pub files: Vec<PathBuf>,
}

impl ExportReport {
    pub fn violations(&self) -> usize {
        self.types.iter().map(|t| t.violations.len()).sum()
    }
}

/// The nominal outline (before kerf compensation) of every tile type of a validated plan, in the
/// plan's order.
pub fn piece_outlines(plan: &Plan, opts: &ExportOptions) -> Result<Vec<PieceOutline>, Error> {
    Ok(outlines_and_params(plan, opts)?.0)
}

/// The outline sizes of a plan's export: the options' sizes and the joint chosen for each edge
/// width of the plan (see [`choose_joints`]).
pub fn plan_outline_params(plan: &Plan, opts: &ExportOptions) -> Result<OutlineParams, Error> {
    let cells = render_cells(plan)?;
    let mut params = opts.outline_params();
    params.joints = joint::choose(&cells.geometries, &params, opts.min_feature_mm, opts.kerf_mm);
    Ok(params)
}

fn outlines_and_params(plan: &Plan, opts: &ExportOptions) -> Result<(Vec<PieceOutline>, OutlineParams), Error> {
    let cells = render_cells(plan)?;
    let mut params = opts.outline_params();
    params.joints = joint::choose(&cells.geometries, &params, opts.min_feature_mm, opts.kerf_mm);
    let mut at = 0;
    let ranges: Vec<(usize, usize)> = plan
        .tile_types
        .iter()
        .map(|t| {
            let r = (at, t.size);
            at += t.size * t.size;
            r
        })
        .collect();
    let outlines =
        ranges.par_iter().map(|&(a, k)| piece_outline(&cells.geometries[a..a + k * k], k, &params)).collect();
    Ok((outlines, params))
}

/// A file name for a type id: its letters, digits, `-`, `_` and `.`, others as `_`.
fn file_stem(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect()
}

/// One file stem per id, all distinct even where the file system ignores case: an id's
/// [`file_stem`], or when that is taken the first of `stem-2`, `stem-3`, ... that is free.
fn unique_stems<'a>(ids: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut taken = std::collections::HashSet::new();
    ids.map(|id| {
        let stem = file_stem(id);
        let mut name = stem.clone();
        let mut n = 1;
        while !taken.insert(name.to_lowercase()) {
            n += 1;
            name = format!("{stem}-{n}");
        }
        name
    })
    .collect()
}

/// Everything written for one type.
struct TypeFiles {
    report: TypeReport,
    path: String,
    svg: String,
    dxf: Vec<u8>,
    stl: Option<Vec<u8>>,
    cut: PieceOutline,
}

/// Writes every fabrication file of `plan` into `dir` (see the module documentation). Nothing is
/// written when the plan or the sizes are unusable; `--strict`-style refusals are the caller's
/// (the report lists the violations).
pub fn export(plan: &Plan, dir: &Path, opts: &ExportOptions) -> Result<ExportReport, Error> {
    export_into(plan, dir, opts, None)
}

/// [`export`] into `staged`, to be committed with the caller's other files (the export's folders
/// are merged into an existing `dir` then, not swapped in whole).
pub fn export_staged(
    plan: &Plan,
    dir: &Path,
    opts: &ExportOptions,
    staged: &mut Staged,
) -> Result<ExportReport, Error> {
    export_into(plan, dir, opts, Some(staged))
}

fn export_into(
    plan: &Plan,
    dir: &Path,
    opts: &ExportOptions,
    staged: Option<&mut Staged>,
) -> Result<ExportReport, Error> {
    opts.validate()?;
    validate(plan).map_err(|e| Error::Param(format!("invalid plan: {e}")))?;
    opts.validate_for(plan)?;
    let (outlines, params) = outlines_and_params(plan, opts)?;
    let reach = params.joints.iter().map(|&(_, j)| j.reach()).fold(0.0, f64::max);
    let gaps = neighbours::neighbour_gaps(plan, &outlines, opts.tile_mm, opts.clearance_mm, reach);
    let mut counts = vec![0usize; plan.tile_types.len()];
    let index = plan.type_index();
    for p in &plan.placements {
        counts[index[p.type_id.as_str()]] += 1;
    }
    let stems = unique_stems(plan.tile_types.iter().map(|t| t.id.as_str()));
    let margin = plan.edge_widths.iter().map(|&w| joint::reach(w * opts.tile_mm, opts.joint_mm)).fold(0.0, f64::max)
        + opts.kerf_mm
        + 1.0;
    let h = opts.label_mm();
    let files: Vec<TypeFiles> = (0..plan.tile_types.len())
        .into_par_iter()
        .map(|i| -> Result<TypeFiles, Error> {
            let t = &plan.tile_types[i];
            let nominal = &outlines[i];
            let cut = nominal.kerfed(opts.kerf_mm);
            let mut violations = check(nominal, opts.min_feature_mm, opts.kerf_mm);
            violations.extend(check_cut(&cut));
            violations.extend(gaps[i].iter().copied());
            let (lo, hi) = cut.bounds();
            // About 0.6 of the height per character, and the height itself: the largest of the
            // label heights that fits on the part (the engraving stays on the piece), else beside
            // it at full height (the types listed as "beside" in bom.csv).
            let chars = t.id.chars().count();
            let heights: Vec<f64> = LABEL_SCALES.iter().map(|s| s * h).filter(|&x| x >= MIN_LABEL_MM).collect();
            let label_margin = opts.clearance_mm / 2.0 + opts.min_feature_mm / 2.0;
            let label = match nominal.label_fit(chars, &heights, label_margin) {
                Some((at, height, vertical)) => Label { at, height, on_part: true, vertical },
                None => {
                    Label { at: DVec2::new(nominal.side / 2.0, hi.y + h), height: h, on_part: false, vertical: false }
                }
            };
            let half = DVec2::new(0.3 * label.height * chars as f64, 0.5 * label.height);
            let footprint = if label.on_part { (lo, hi) } else { (lo.min(label.at - half), hi.max(label.at + half)) };
            let density = t.density.iter().sum::<f64>() / t.density.len() as f64;
            let title = format!("wangfab tile {}: {k} x {k} cells of {} mm", t.id, svg::num(opts.tile_mm), k = t.size);
            let stl = if opts.stl {
                Some(
                    stl::extrude(nominal, opts.thickness_mm, &t.id)
                        .map_err(|e| Error::Param(format!("tile type {}: {e}", t.id)))?,
                )
            } else {
                None
            };
            Ok(TypeFiles {
                svg: svg::type_svg(&t.id, &cut, &label, margin, &title),
                dxf: dxf::type_dxf(&t.id, &cut, &label),
                stl,
                path: svg::path_data(&cut),
                report: TypeReport {
                    id: t.id.clone(),
                    size: t.size,
                    density,
                    count: counts[i],
                    area_mm2: nominal.area(),
                    footprint,
                    label,
                    file_stem: stems[i].clone(),
                    violations,
                },
                cut,
            })
        })
        .collect::<Result<_, _>>()?;
    if let Some(profile) = &opts.profile {
        let bad: Vec<&TypeReport> = files.iter().map(|f| &f.report).filter(|r| !r.violations.is_empty()).collect();
        if let Some(first) = bad.first() {
            let v = first.violations[0];
            return Err(Error::Param(format!(
                "the plan cannot be cut with profile {profile} (kerf {} mm, minimum feature {} mm, clearance {} mm): \
                 {} problems in {} types, first {} {} at ({:.2}, {:.2}) mm of type {}",
                opts.kerf_mm,
                opts.min_feature_mm,
                opts.clearance_mm,
                bad.iter().map(|r| r.violations.len()).sum::<usize>(),
                bad.len(),
                v.problem.name(),
                svg::num(v.width),
                v.at.x,
                v.at.y,
                first.id
            )));
        }
    }
    let footprints: Vec<(DVec2, DVec2)> = files.iter().map(|f| f.report.footprint).collect();
    let sheet = DVec2::new(opts.sheet_mm[0], opts.sheet_mm[1]);
    let sheets = pack(&footprints, &counts, sheet, opts.spacing_mm)?;
    let ids: Vec<&str> = files.iter().map(|f| f.report.id.as_str()).collect();
    let paths: Vec<String> = files.iter().map(|f| f.path.clone()).collect();
    let labels: Vec<Label> = files.iter().map(|f| f.report.label).collect();
    let sheet_files: Vec<(String, Vec<u8>)> = sheets
        .par_iter()
        .enumerate()
        .map(|(n, pieces)| {
            let title = format!("wangfab sheet {} of {}: {} pieces", n + 1, sheets.len(), pieces.len());
            let svg = sheets::sheet_svg(pieces, &ids, &paths, &labels, sheet, &title);
            let mut used: Vec<usize> = pieces.iter().map(|p| p.ty).collect();
            used.sort_unstable();
            used.dedup();
            let local: HashMap<usize, usize> = used.iter().enumerate().map(|(l, &t)| (t, l)).collect();
            let types: Vec<(&str, &PieceOutline, Label)> =
                used.iter().map(|&t| (ids[t], &files[t].cut, labels[t])).collect();
            let placed: Vec<dxf::Placed> = pieces.iter().map(|p| dxf::Placed { ty: local[&p.ty], at: p.at }).collect();
            (svg, dxf::sheet_dxf(&types, &placed, sheet.y))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .enumerate()
        .flat_map(|(n, (svg, dxf))| {
            [
                (format!("sheets/sheet-{:03}.svg", n + 1), svg.into_bytes()),
                (format!("sheets/sheet-{:03}.dxf", n + 1), dxf),
            ]
        })
        .collect();
    let guide = guide::guide(plan, opts.page);
    let reports: Vec<TypeReport> = files.iter().map(|f| f.report.clone()).collect();
    let mut check_csv = String::from("type,problem,x_mm,y_mm,width_mm\n");
    for r in &reports {
        for v in &r.violations {
            let _ = writeln!(check_csv, "{},{},{:.3},{:.3},{:.3}", r.id, v.problem.name(), v.at.x, v.at.y, v.width);
        }
    }

    // Everything is computed: write it all or nothing.
    let mut out: Vec<(String, Vec<u8>)> = Vec::new();
    for f in files {
        let base = format!("types/{}", f.report.file_stem);
        out.push((format!("{base}.svg"), f.svg.into_bytes()));
        out.push((format!("{base}.dxf"), f.dxf));
        if let Some(stl) = f.stl {
            out.push((format!("{base}.stl"), stl));
        }
    }
    out.extend(sheet_files);
    out.extend(guide.into_iter().map(|(name, svg)| (format!("guide/{name}"), svg.into_bytes())));
    out.push(("bom.csv".to_string(), bom::bom_csv(&reports, opts.spacing_mm).into_bytes()));
    out.push(("check.csv".to_string(), check_csv.into_bytes()));
    let written = match staged {
        // With the caller's other files (`tile --export`): committed together.
        Some(staged) => {
            let mut written = Vec::with_capacity(out.len());
            for (name, bytes) in &out {
                let p = dir.join(name);
                staged.write(&p, bytes)?;
                written.push(p);
            }
            written
        }
        None => replace_export(dir, &out)?,
    };
    Ok(ExportReport { types: reports, sheets, pages: guide_pages(&written), files: written })
}

/// The folders an export owns whole inside its output folder, and its files there.
const OWNED_DIRS: [&str; 3] = ["types", "sheets", "guide"];

/// Writes `out` (paths relative to `dir`) so that `dir` holds this export and nothing of a previous
/// one: everything is staged in a fresh folder inside `dir` (all or nothing, by [`Staged`]), then
/// each folder the export owns (`types/`, `sheets/`, `guide/`) is swapped in whole for the old one
/// and the loose files renamed over theirs. Files of the user's beside them are left alone.
fn replace_export(dir: &Path, out: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, Error> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e: std::io::Error| Error::Output { path: p.clone(), why: e.to_string() }
    };
    let stage = dir.join(format!(".wangfab-export-{}", std::process::id()));
    if stage.exists() {
        std::fs::remove_dir_all(&stage).map_err(io(&stage))?;
    }
    let new = stage.join("new");
    let old = stage.join("old");
    for sub in OWNED_DIRS {
        let d = new.join(sub);
        std::fs::create_dir_all(&d).map_err(io(&d))?;
    }
    std::fs::create_dir_all(&old).map_err(io(&old))?;
    let result = (|| -> Result<(), Error> {
        let mut staged = Staged::new();
        for (name, bytes) in out {
            staged.write(&new.join(name), bytes)?;
        }
        staged.commit()?;
        for sub in OWNED_DIRS {
            let (from, to) = (new.join(sub), dir.join(sub));
            if to.exists() {
                std::fs::rename(&to, old.join(sub)).map_err(io(&to))?;
            }
            std::fs::rename(&from, &to).map_err(io(&to))?;
        }
        for (name, _) in out.iter().filter(|(n, _)| !n.contains('/')) {
            let to = dir.join(name);
            std::fs::rename(new.join(name), &to).map_err(io(&to))?;
        }
        Ok(())
    })();
    let cleaned = std::fs::remove_dir_all(&stage).map_err(io(&stage));
    result?;
    cleaned?;
    Ok(out.iter().map(|(name, _)| dir.join(name)).collect())
}

/// Guide pages among the written files.
fn guide_pages(files: &[PathBuf]) -> usize {
    files.iter().filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("page-"))).count()
}

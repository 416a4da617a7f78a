//! Tile sets: the edge palette, boundary classes and the representative elementary set (RES).

mod classes;
mod combined;
pub mod cost;
mod edge_cost;
pub mod generate;
mod res;
mod variants;
mod widths;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use classes::{BoundaryClasses, class_count, rotate, rotate_cw};
pub use combined::{
    ClassMatch, CombinedTile, Origin, PatchSet, REPLICATION, build_rcs, match_patches, replicated_slots,
    representative_patches,
};
pub use edge_cost::DensityCost;
pub use res::{EXPONENT_MAX, EXPONENT_MIN, closest_shape, closest_shape_within};
pub use variants::{MAX_TRAINING_STEPS, Training};
pub use widths::{reference_density, width_for_density};

use crate::Error;
use crate::Invalid;
use crate::export::fab::FabProfile;
use crate::limits::number;
use crate::tile::TileGeometry;

/// Parameters of a tile set (sections 4.1 and 4.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileSetParams {
    /// Number of edge colours (segment widths); the paper uses 3.
    pub colors: usize,
    /// Densities the set covers; images are mapped onto this range.
    pub density_range: (f64, f64),
    /// Thinnest black band and smallest white hole, in units of the tile side.
    pub min_feature: f64,
    /// Bite exponent of the reference cross used for the edge widths' bisection.
    pub default_exponent: f64,
    /// Interior variants per boundary class (1 = the paper's RES; see `tileset::variants`).
    #[serde(default = "one")]
    pub variants: usize,
    /// The fabrication profile the set is built for (`None`: the paper's set, as before). With
    /// one, [`TileSet::build`] raises the thinnest edge to one that carries a joint (narrowing the
    /// density range from below), the thinnest band to the profile's minimum feature with its
    /// clearance and kerf, and keeps holes a joint slot and a band away from the edges.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fab: Option<FabProfile>,
    /// How the variants (`variants` > 1) are trained; sets saved before it was recorded were
    /// trained with the default.
    #[serde(default)]
    pub training: Training,
}

impl TileSetParams {
    /// How far (tile sides) holes keep from the tile's edges: 0 without a profile.
    pub fn hole_margin(&self) -> f64 {
        self.fab.as_ref().map_or(0.0, FabProfile::hole_margin)
    }
}

fn one() -> usize {
    1
}

/// The most variants per class (a cell's choice stays a small table lookup).
pub const MAX_VARIANTS: usize = 8;

impl Default for TileSetParams {
    fn default() -> Self {
        TileSetParams {
            colors: 3,
            density_range: (0.1, 0.9),
            min_feature: 0.03,
            default_exponent: 6.0,
            variants: 1,
            fab: None,
            training: Training::default(),
        }
    }
}

/// One tile of the RES, in its canonical orientation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElementaryTile {
    pub id: String,
    pub class: usize,
    /// Which of the class's interior variants (0 with one variant per class).
    #[serde(default)]
    pub variant: usize,
    /// Edge colours (north, east, south, west) = the class's canonical tuple.
    pub edges: [u8; 4],
    pub geometry: TileGeometry,
    pub density: f64,
    /// The RES target density this tile was matched to.
    pub target: f64,
}

/// The elementary tile set: `variants` tiles per boundary class.
#[derive(Clone, Debug)]
pub struct TileSet {
    pub params: TileSetParams,
    /// Segment width of each colour, thinnest first.
    pub edge_widths: Vec<f64>,
    pub classes: BoundaryClasses,
    /// Variant v of class c at `v * classes + c`: the first `classes` tiles are indexed by class.
    pub elementary: Vec<ElementaryTile>,
    /// Combined tiles of every size built so far (the k-RCS, section 4.3).
    pub combined: Vec<CombinedTile>,
    /// Density of each variant for each edge tuple index (see [`BoundaryClasses::index`]),
    /// at `tuple * variants + v`.
    tuple_density: Vec<f64>,
}

/// The tile set file (`wangfab tileset` writes it, `wangfab tile --tileset` reads it).
#[derive(Serialize, Deserialize)]
struct TileSetFile {
    format: String,
    params: TileSetParams,
    edge_widths: Vec<f64>,
    elementary: Vec<ElementaryTile>,
    #[serde(default)]
    combined: Vec<CombinedTile>,
}

const FORMAT: &str = "wangfab-tileset/1";

/// The parameters of a tile set file, field by field (a built set has checked them already).
fn check_params(p: &TileSetParams) -> Result<(), Invalid> {
    let (lo, hi) = p.density_range;
    if !(2..=6).contains(&p.colors) {
        return Err(format!("colors {} must be 2 to 6", p.colors).into());
    }
    if !(0.0 < lo && lo < hi && hi < 1.0) {
        return Err(format!("density_range [{}, {}] must satisfy 0 < lo < hi < 1", number(lo), number(hi)).into());
    }
    if !(p.min_feature > 0.0 && p.min_feature < 0.25) {
        return Err(format!("min_feature {} must be within (0, 0.25) tile sides", number(p.min_feature)).into());
    }
    if !(EXPONENT_MIN..=EXPONENT_MAX).contains(&p.default_exponent) {
        return Err(format!(
            "default_exponent {} must be {EXPONENT_MIN} to {EXPONENT_MAX}",
            number(p.default_exponent)
        )
        .into());
    }
    if !(1..=MAX_VARIANTS).contains(&p.variants) {
        return Err(format!("variants {} must be 1 to {MAX_VARIANTS}", p.variants).into());
    }
    p.training.check()
}

impl TileSet {
    /// Builds the palette by bisection and the RES by Hungarian matching.
    pub fn build(mut params: TileSetParams) -> Result<TileSet, Error> {
        if let Some(fab) = params.fab.clone() {
            fab.validate()?;
            let lim = fab.limits();
            params.min_feature = params.min_feature.max(lim.min_feature);
            // The thinnest colour is the thinnest edge that carries a joint.
            let lo = reference_density(lim.min_width, params.default_exponent) + 1e-6;
            if lo >= params.density_range.1 {
                return Err(Error::Param(format!(
                    "profile {}: its thinnest jointed edge ({:.2} mm) leaves no density range",
                    fab.describe(),
                    lim.min_width * fab.tile_mm
                )));
            }
            params.density_range.0 = params.density_range.0.max(lo);
        }
        let (lo, hi) = params.density_range;
        if !(params.colors >= 2 && params.colors <= 6) {
            return Err(Error::Param(format!("colors must be 2 to 6, not {}", params.colors)));
        }
        if !(0.0 < lo && lo < hi && hi < 1.0) {
            return Err(Error::Param(format!("density range [{lo}, {hi}] must satisfy 0 < lo < hi < 1")));
        }
        let n = params.colors;
        let edge_widths = (0..n)
            .map(|i| {
                let t = lo + (hi - lo) * i as f64 / (n - 1) as f64;
                width_for_density(t, params.default_exponent)
                    .filter(|&l| l >= params.min_feature && l <= 1.0 - 2.0 * params.min_feature)
                    .ok_or_else(|| Error::Param(format!("no fabricable edge width gives density {t}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if !(1..=MAX_VARIANTS).contains(&params.variants) {
            return Err(Error::Param(format!("variants must be 1 to {MAX_VARIANTS}, not {}", params.variants)));
        }
        params.training.check()?;
        let classes = BoundaryClasses::new(n);
        let mut elementary = res::build_res(&params, &classes, &edge_widths);
        if params.variants > 1 {
            elementary = variants::build_variants(&params, &classes, &edge_widths, elementary);
        }
        Ok(Self::assemble(params, edge_widths, classes, elementary))
    }

    fn assemble(
        params: TileSetParams,
        edge_widths: Vec<f64>,
        classes: BoundaryClasses,
        elementary: Vec<ElementaryTile>,
    ) -> TileSet {
        let (n, v) = (classes.len(), params.variants);
        let tuple_density = (0..params.colors.pow(4))
            .flat_map(|i| {
                let class = classes.classify_index(i).0;
                (0..v).map(|var| elementary[var * n + class].density).collect::<Vec<_>>()
            })
            .collect();
        TileSet { params, edge_widths, classes, elementary, combined: Vec::new(), tuple_density }
    }

    /// Interior variants per boundary class.
    #[inline]
    pub fn variants(&self) -> usize {
        self.params.variants
    }

    /// Density of variant 0 of the elementary tile with edge tuple index `i` (any rotation).
    #[inline]
    pub fn tuple_density(&self, i: usize) -> f64 {
        self.tuple_density[i * self.params.variants]
    }

    /// Densities of every variant of the elementary tile with edge tuple index `i`.
    #[inline]
    pub fn tuple_densities(&self, i: usize) -> &[f64] {
        let v = self.params.variants;
        &self.tuple_density[i * v..][..v]
    }

    /// The variant of class `class` whose density is closest to `target` (lowest on ties).
    pub fn closest_variant(&self, class: usize, target: f64) -> usize {
        let n = self.classes.len();
        (0..self.variants())
            .min_by(|&a, &b| {
                let d = |v: usize| (self.elementary[v * n + class].density - target).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0)
    }

    /// Variant `variant` of class `class`.
    #[inline]
    pub fn variant(&self, class: usize, variant: usize) -> &ElementaryTile {
        &self.elementary[variant * self.classes.len() + class]
    }

    pub fn colors(&self) -> usize {
        self.params.colors
    }

    pub fn to_json(&self) -> String {
        let file = TileSetFile {
            format: FORMAT.into(),
            params: self.params.clone(),
            edge_widths: self.edge_widths.clone(),
            elementary: self.elementary.clone(),
            combined: self.combined.clone(),
        };
        serde_json::to_string_pretty(&file).expect("tile sets serialise")
    }

    /// Reads and checks a tile set file: format, one tile per class with the class's edges, widths
    /// matching the palette, and every geometry fabricable.
    pub fn from_json(path: &Path, text: &str) -> Result<TileSet, Error> {
        let bad = |why: String| Error::Input { path: path.to_path_buf(), why };
        let mut file: TileSetFile = serde_json::from_str(text).map_err(|e| bad(format!("not a tile set: {e}")))?;
        if file.format != FORMAT {
            return Err(bad(format!("format is {:?}, expected {FORMAT:?}", file.format)));
        }
        let p = &file.params;
        check_params(p).map_err(|why| bad(format!("params: {why}")))?;
        if file.edge_widths.len() != p.colors {
            return Err(bad(format!("{} edge widths for {} colours", file.edge_widths.len(), p.colors)));
        }
        if !file.edge_widths.is_sorted_by(|a, b| a < b) || !file.edge_widths.iter().all(|w| *w > 0.0 && *w < 1.0) {
            return Err(bad(format!("edge_widths {:?} must rise within (0, 1)", file.edge_widths)));
        }
        let mut ids = std::collections::HashSet::new();
        let all_ids = file.elementary.iter().map(|t| &t.id).chain(file.combined.iter().map(|t| &t.id));
        if let Some(id) = all_ids.into_iter().find(|id| !ids.insert(id.as_str())) {
            return Err(bad(format!("tile id {id} is listed twice")));
        }
        let classes = BoundaryClasses::new(p.colors);
        let expected = classes.len() * p.variants;
        if !(1..=MAX_VARIANTS).contains(&p.variants) || file.elementary.len() != expected {
            return Err(bad(format!(
                "{} elementary tiles, expected {} ({} variants of {} classes)",
                file.elementary.len(),
                expected,
                p.variants,
                classes.len()
            )));
        }
        for (i, t) in file.elementary.iter_mut().enumerate() {
            let (class, variant) = (i % classes.len(), i / classes.len());
            let widths = classes.rep(class).map(|c| file.edge_widths[c as usize]);
            if t.class != class || t.variant != variant || t.edges != classes.rep(class) || t.geometry.widths != widths
            {
                return Err(bad(format!("tile {} does not have the edges of class {class}", t.id)));
            }
            t.geometry.check(p.min_feature).map_err(|e| bad(format!("tile {}: {e}", t.id)))?;
            if t.geometry.shape.exponent > crate::plan::MAX_EXPONENT {
                return Err(bad(format!("tile {}: bite exponent {} is too large", t.id, t.geometry.shape.exponent)));
            }
            if !(0.0..=1.0).contains(&t.target) {
                return Err(bad(format!("tile {}: target {} is not a density in [0, 1]", t.id, t.target)));
            }
            t.density = t.geometry.density();
        }
        let mut set = Self::assemble(file.params, file.edge_widths, classes, file.elementary);
        for t in &mut file.combined {
            // Files from before variants: every cell is variant 0.
            if t.variants.is_empty() {
                t.variants = vec![0; t.cells.len()];
            }
            t.check(&set).map_err(|e| bad(e.0))?;
        }
        set.combined = file.combined;
        Ok(set)
    }

    /// Adds the k-RCS for every size in `sizes` above 1 (section 4.3).
    pub fn add_rcs(&mut self, sizes: &[usize], generator: generate::Generator, seed: u64) {
        for &k in sizes.iter().filter(|&&k| k > 1) {
            if !self.combined.iter().any(|t| t.k == k && t.origin == Origin::Rcs) {
                let tiles = build_rcs(self, k, generator, seed);
                self.combined.extend(tiles);
            }
        }
    }

    /// The combined tiles of side `k`.
    pub fn combined_of(&self, k: usize) -> impl Iterator<Item = &CombinedTile> {
        self.combined.iter().filter(move |t| t.k == k)
    }

    /// The geometry of variant 0 of class `class`.
    pub fn geometry(&self, class: usize) -> &TileGeometry {
        &self.elementary[class].geometry
    }
}

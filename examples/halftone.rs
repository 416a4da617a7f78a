//! The main flow through the library: an image to a plan with a piece budget, the plan to a
//! halftone PNG, and the plan to cut files (SVG, DXF, sheets, guide, BOM).
//!
//! `cargo run --release --example halftone -- [IMAGE] [COLUMNS] [PIECES] [OUT]`
//! (defaults: the shipped sample, 60 columns, 900 pieces, `out/example`).

use std::path::PathBuf;

use wangfab::density::{LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::export::fab::{ExportOptions, export};
use wangfab::export::{Staged, render_cells, write_halftone};
use wangfab::matching::CpuScorer;
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};
use wangfab::tiling::MultiScaleOptions;
use wangfab::tiling::rd::{Aim, tile_rd};

fn main() -> Result<(), wangfab::Error> {
    let mut args = std::env::args().skip(1);
    let image = PathBuf::from(args.next().unwrap_or_else(|| "examples/sample.png".into()));
    let cols: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(60);
    let pieces: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(900);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/example".into()));

    // The tile set: the paper's 24 elementary tiles (section 4.2) and combined 2x2 and 4x4 tiles.
    let mut set = TileSet::build(TileSetParams::default())?;
    set.add_rcs(&[4, 2], Generator::Exact, 0);

    // The image as target densities on the tile set's range, at the image's aspect ratio.
    let field = load_field(&image, LoadOptions::default())?;
    let rows = field.rows_for(cols);
    let mapping = Mapping { mode: RangeMode::Linear, range: set.params.density_range };
    let map = density_map(&field, cols, rows, mapping);

    // The rate-distortion tiler: the least error it finds with at most `pieces` pieces.
    let tiled = tile_rd(&set, &map, mapping, &MultiScaleOptions::default(), &CpuScorer, Aim::Pieces(pieces))?;
    let plan = tiled.plan;
    println!(
        "{cols} x {rows} cells: {} pieces, {} types, mean error {:.2}% (lambda {:.4})",
        plan.stats.pieces["total"],
        plan.stats.types["total"],
        100.0 * plan.stats.mean_error,
        tiled.lambda
    );

    // The halftone, 16 pixels per cell, written all or nothing.
    let mut staged = Staged::new();
    write_halftone(&render_cells(&plan)?, 16, &out.join("halftone.png"), &mut staged)?;
    staged.write(&out.join("plan.json"), plan.to_json().as_bytes())?;
    staged.commit()?;

    // The cut files of the default laser profile.
    let report = export(&plan, &out.join("fab"), &ExportOptions::default())?;
    println!("{} files in {}, {} fabrication violations", report.files.len(), out.display(), report.violations());
    Ok(())
}

//! Export from the viewer: the plan, the halftone PNG and the diagnostic maps (as `wangfab tile`
//! writes them, all or nothing), the cut files (as `wangfab export`), the brick board, and
//! screenshots of the window.

use std::path::{Path, PathBuf};

use egui::ColorImage;

use super::pipeline::Scene;
use crate::Error;
use crate::brick::Board;
use crate::export::{Staged, default_px, write_error_map, write_halftone, write_placement_map};

/// Writes plan.json, halftone.png, placement.png and error.png into `dir`; returns what was written.
pub fn write_plan_files(scene: &Scene, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut staged = Staged::new();
    let files = ["plan.json", "halftone.png", "placement.png", "error.png"].map(|f| dir.join(f));
    staged.write(&files[0], scene.plan.to_json().as_bytes())?;
    write_halftone(&scene.tiles, default_px(scene.cols(), scene.rows()), &files[1], &mut staged)?;
    write_placement_map(&scene.plan, &files[2], &mut staged)?;
    write_error_map(&scene.plan, &files[3], &mut staged)?;
    staged.commit()?;
    Ok(files.to_vec())
}

/// Writes the fabrication files (cut files, sheets, guide, BOM; `wangfab export`'s defaults) of the
/// scene's plan into `dir`; returns the files written and the fabrication violations found.
pub fn write_cut_files(scene: &Scene, dir: &Path) -> Result<(Vec<PathBuf>, usize), Error> {
    let report = crate::export::fab::export(&scene.plan, dir, &crate::export::fab::ExportOptions::default())?;
    Ok((report.files.clone(), report.violations()))
}

/// Writes the board file and its PNG rendering into `dir`.
pub fn write_board_files(board: &Board, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let files = [dir.join("board.json"), dir.join("board.png")];
    let mut text = Vec::new();
    let output = |e: std::io::Error| Error::Output { path: dir.to_path_buf(), why: e.to_string() };
    crate::brick::io::write_board(board, &mut text).map_err(output)?;
    let mut png = Vec::new();
    let scale = crate::brick::render::min_scale(board.colors()).max(16);
    crate::brick::render::write_png(board, scale, &mut png).map_err(output)?;
    let mut staged = Staged::new();
    staged.write(&files[0], &text)?;
    staged.write(&files[1], &png)?;
    staged.commit()?;
    Ok(files.to_vec())
}

/// Writes a screenshot (or any egui image) as an RGBA PNG.
pub fn write_image(image: &ColorImage, dest: &Path) -> Result<(), Error> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
    let output = |why: String| Error::Output { path: dest.to_path_buf(), why };
    let buf = image::RgbaImage::from_raw(w as u32, h as u32, rgba)
        .ok_or_else(|| output("a screenshot of no pixels".into()))?;
    let mut bytes = Vec::new();
    buf.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).map_err(|e| output(e.to_string()))?;
    let mut staged = Staged::new();
    staged.write(dest, &bytes)?;
    staged.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::{DensityMap, Mapping, RangeMode};
    use crate::viewer::params::Params;
    use crate::viewer::pipeline::{Input, Tiler};

    #[test]
    fn plan_and_cut_files_are_written() {
        let density = (0..144).map(|i| 0.1 + 0.8 * (i % 12) as f32 / 11.0).collect();
        let mapping = Mapping { mode: RangeMode::Linear, range: (0.1, 0.9) };
        let input = Input::Map(DensityMap::new(12, 12, density), mapping);
        let (scene, _) = Tiler::default().tile(&input, &Params { cols: 12, ..Params::default() }, 12).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let files = write_plan_files(&scene, dir.path()).unwrap();
        assert!(files.iter().all(|f| f.is_file()));
        let (cut, _) = write_cut_files(&scene, &dir.path().join("fab")).unwrap();
        assert!(!cut.is_empty() && cut.iter().all(|f| f.is_file()));
    }
}

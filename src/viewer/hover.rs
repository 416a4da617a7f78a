//! What the pointer is over: the piece covering a cell, its type, size and rotation, the cell's
//! tile density and its error against the target.

use super::pipeline::Scene;

/// One line describing cell (col, row) of `scene`.
pub fn describe(scene: &Scene, col: usize, row: usize) -> String {
    let cell = row * scene.cols() + col;
    let p = &scene.plan.placements[scene.owner[cell] as usize];
    let k = scene.size[cell];
    let (d, t) = (scene.densities[cell], scene.plan.target.density[cell]);
    format!(
        "cell ({col}, {row}): type {} ({k}x{k}, rotation {}), density {d:.3}, target {t:.3}, error {:.3}",
        p.type_id,
        p.rotation,
        (t - d).abs()
    )
}

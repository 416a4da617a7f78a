//! Outputs of a plan: the halftone, placement and error images, the sweep plot, and staged
//! (all-or-nothing) writes.

pub mod fab;
mod maps;
mod plot;
mod render;
mod staged;

pub use maps::{ERROR_SCALE, heat, size_colour, write_error_map, write_placement_map};
pub use plot::{ParetoCurve, SweepPoint, write_pareto_plot, write_sweep_plot};
pub use render::{
    CellTiles, CpuHalftone, CpuStrips, StripSource, default_px, line_bytes, render_cells, write_halftone,
    write_halftone_with,
};
pub use staged::{Staged, abandon_all, check_writable};

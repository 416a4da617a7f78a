//! The standard throughput workloads (issue 17): a fixed, versioned set of runs on synthetic inputs
//! drawn from one seed, so that figures from different machines and releases compare. Each
//! workload is the library doing real work (the matching kernel of section 5.1, the halftone
//! renderer, hierarchical and single-scale tiling, the brick solver, the fabrication export);
//! each result is checked after it is timed ([`Prepared::verify`]), so a fast wrong answer cannot
//! score, and digested, so that the CPU and GPU results can be compared byte for byte.
//!
//! `wangfab bench` times them with a progress bar and prints a table; `benches/workloads.rs` runs
//! the same list under criterion: one source of truth for both.

mod inputs;
mod prepare;
mod timing;

use serde::Serialize;

pub use inputs::{brick_board, candidates, cell_tiles, density_map, quantised_map};
pub use prepare::{Prepared, prepare};
pub use timing::{Timing, host_copy_bandwidth, measure};

/// The version of the workload set: it changes whenever a workload or its input does, so that
/// figures are only compared within one version.
pub const SET_VERSION: &str = "wangfab-workloads/1";
/// The seed every synthetic input is drawn from.
pub const SEED: u64 = 17;
/// Matching candidates per superpixel (48 types in 4 rotations, as issue 3's figure).
pub const CANDIDATES: usize = 192;

/// How much of the set runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scope {
    /// Tiny inputs, for tests of the harness (not a benchmark).
    Tiny,
    /// A short run (about 30 s on a 2-core machine).
    Quick,
    /// The whole set (within 5 minutes on a 2-core machine).
    Full,
}

/// One workload.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Task {
    /// Eq. 1-4 of every candidate against every aligned `k x k` superpixel of a `side x side`
    /// superpixel map (`side * k` cells a side), top 16 kept.
    Matching { side: usize, k: usize, candidates: usize },
    /// The 1-bit halftone of a `cols x rows` wall of random tiles at `px` pixels per cell.
    Halftone { cols: usize, rows: usize, px: usize },
    /// The default multi-scale tiling (section 5) of a `side x side` noise map, with or without
    /// dynamic tiles.
    MultiScale { side: usize, dynamic: bool },
    /// The single-scale edge optimiser on a `side x side` noise map.
    SingleScale { side: usize },
    /// A brick Wang tiling of a `side x side` wall with windows and random boundary colours.
    Brick { side: usize },
    /// Every fabrication file of a `cols x rows` multi-scale plan (SVG, DXF, STL, sheets, guide).
    Export { cols: usize, rows: usize },
}

impl Task {
    /// A stable name, e.g. `matching k=4 2048^2`.
    pub fn name(&self) -> String {
        match *self {
            Task::Matching { side, k, candidates } => format!("matching k={k} {side}^2 n={candidates}"),
            Task::Halftone { cols, rows, px } => format!("halftone {cols}x{rows} px={px}"),
            Task::MultiScale { side, dynamic } => {
                format!("multi-scale {side}^2{}", if dynamic { " +dynamic" } else { "" })
            }
            Task::SingleScale { side } => format!("single-scale {side}^2"),
            Task::Brick { side } => format!("brick {side}^2"),
            Task::Export { cols, rows } => format!("export {cols}x{rows}"),
        }
    }

    /// What the throughput counts.
    pub fn unit(&self) -> &'static str {
        match self {
            Task::Matching { .. } => "evaluations",
            Task::Halftone { .. } => "pixels",
            Task::MultiScale { .. } | Task::SingleScale { .. } | Task::Brick { .. } => "cells",
            Task::Export { .. } => "pieces",
        }
    }

    /// Units of work in one run (pieces of an export are known after its plan is made, so it
    /// counts cells until then: see [`Prepared::work`]).
    pub fn work(&self) -> f64 {
        match *self {
            Task::Matching { side, candidates, .. } => (side * side * candidates) as f64,
            Task::Halftone { cols, rows, px } => (cols * rows * px * px) as f64,
            Task::MultiScale { side, .. } | Task::SingleScale { side } | Task::Brick { side } => (side * side) as f64,
            Task::Export { cols, rows } => (cols * rows) as f64,
        }
    }

    /// Whether the workload has a GPU kernel (the matching kernel, the halftone renderer, and
    /// multi-scale tiling through its matching).
    pub fn has_gpu(&self) -> bool {
        matches!(self, Task::Matching { .. } | Task::Halftone { .. } | Task::MultiScale { .. })
    }

    /// The bytes a run must move per unit at the least, where memory bounds it: a matching
    /// evaluation reads its superpixel's `k^2` 16-bit densities once for all candidates and
    /// writes the kept ranking (16 pairs of 32-bit words) once; a halftone pixel is one bit
    /// written. The limit column is the device's copy bandwidth over this.
    pub fn bytes_per_unit(&self) -> Option<f64> {
        match *self {
            Task::Matching { k, candidates, .. } => Some((2 * k * k + 16 * 8) as f64 / candidates as f64),
            Task::Halftone { .. } => Some(1.0 / 8.0),
            _ => None,
        }
    }
}

/// The workloads of `scope`, in the order they run.
pub fn workloads(scope: Scope) -> Vec<Task> {
    let matching = |sides: &[usize]| {
        sides.iter().flat_map(|&side| [1, 2, 4].map(|k| Task::Matching { side, k, candidates: CANDIDATES })).collect()
    };
    let mut set: Vec<Task> = match scope {
        Scope::Tiny => vec![Task::Matching { side: 32, k: 2, candidates: 24 }],
        Scope::Quick => matching(&[512]),
        Scope::Full => matching(&[512, 2048, 4096]),
    };
    set.extend(match scope {
        Scope::Tiny => vec![
            Task::Halftone { cols: 12, rows: 10, px: 16 },
            Task::MultiScale { side: 16, dynamic: true },
            Task::SingleScale { side: 16 },
            Task::Brick { side: 32 },
            Task::Export { cols: 8, rows: 8 },
        ],
        Scope::Quick => vec![
            Task::Halftone { cols: 100, rows: 120, px: 32 },
            Task::MultiScale { side: 100, dynamic: false },
            Task::MultiScale { side: 100, dynamic: true },
            Task::SingleScale { side: 512 },
            Task::Brick { side: 1024 },
            Task::Export { cols: 100, rows: 120 },
        ],
        Scope::Full => vec![
            Task::Halftone { cols: 100, rows: 120, px: 128 },
            Task::MultiScale { side: 100, dynamic: false },
            Task::MultiScale { side: 100, dynamic: true },
            Task::MultiScale { side: 1000, dynamic: false },
            Task::MultiScale { side: 1000, dynamic: true },
            Task::SingleScale { side: 2048 },
            Task::Brick { side: 1024 },
            Task::Brick { side: 4096 },
            Task::Export { cols: 100, rows: 120 },
        ],
    });
    set
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_within_each_scope() {
        for scope in [Scope::Tiny, Scope::Quick, Scope::Full] {
            let names: std::collections::HashSet<String> = workloads(scope).iter().map(Task::name).collect();
            assert_eq!(names.len(), workloads(scope).len(), "{scope:?}");
        }
    }
}

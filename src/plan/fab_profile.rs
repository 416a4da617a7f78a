//! The fabrication profile a plan records (its sizes, mm); what the profiles are and how they are
//! checked lives with the export (`crate::export::fab`), which turns them into cut files.

use serde::{Deserialize, Serialize};

/// The sizes (mm) of one way of making the tiles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FabProfile {
    /// The named profile it starts from (see [`FabProfile::NAMES`]).
    pub name: String,
    pub tile_mm: f64,
    pub kerf_mm: f64,
    pub min_feature_mm: f64,
    pub clearance_mm: f64,
    pub joint_mm: f64,
    pub thickness_mm: f64,
}

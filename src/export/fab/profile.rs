//! Fabrication profiles: the sizes of one way of making the tiles (tile side, kerf, minimum
//! feature, clearance, joint size, material thickness), known when the tile set is built so that
//! its edges, bands and holes leave room for the joints (section 6: "the thinnest boundary edge is
//! set to 3mm ... such that the joint can be fabricated"), recorded in the plan, and checked again
//! by the export.

use super::joint::{JointKind, TAB_REACH, choose};
use super::outline::OutlineParams;
use crate::Invalid;
use crate::plan::FabProfile;
use crate::tile::{Shape, TileGeometry};

/// Steps (mm) of the search for the thinnest edge that carries a joint.
const WIDTH_STEP: f64 = 0.25;

impl FabProfile {
    /// The named profiles.
    pub const NAMES: [&'static str; 2] = ["laser-3mm", "print-pla"];

    /// A named profile: `laser-3mm` (3 mm plywood or acrylic on a CO2 laser: 0.2 mm kerf, 0.5 mm
    /// features, 0.1 mm play) or `print-pla` (FDM printing with a 0.4 mm nozzle: no kerf, 0.8 mm
    /// features (two lines), 0.2 mm play, 3 mm plates).
    pub fn named(name: &str) -> Option<FabProfile> {
        let p = |kerf_mm, min_feature_mm, clearance_mm, joint_mm| FabProfile {
            name: name.to_string(),
            tile_mm: 30.0,
            kerf_mm,
            min_feature_mm,
            clearance_mm,
            joint_mm,
            thickness_mm: 3.0,
        };
        match name {
            "laser-3mm" => Some(p(0.2, 0.5, 0.1, 2.5)),
            "print-pla" => Some(p(0.0, 0.8, 0.2, 3.0)),
            _ => None,
        }
    }

    /// The outline sizes of the profile (joints chosen per plan).
    pub fn outline_params(&self) -> OutlineParams {
        OutlineParams::new(self.tile_mm, self.joint_mm, self.clearance_mm)
    }

    /// What a tile set built for the profile must keep to, in tile sides: the thinnest black band
    /// (the minimum feature with the clearance and kerf it loses), how far a hole keeps from the
    /// tile's edges (the deepest joint slot, a band beyond it), and the thinnest edge segment on
    /// which a joint fits.
    pub fn limits(&self) -> FabLimits {
        FabLimits {
            min_feature: self.band_mm() / self.tile_mm,
            hole_margin: self.hole_margin(),
            min_width: self.thinnest_jointed_width() / self.tile_mm,
        }
    }

    /// The thinnest black band (mm): the minimum feature with the clearance and kerf it loses.
    fn band_mm(&self) -> f64 {
        self.min_feature_mm + self.clearance_mm + self.kerf_mm
    }

    /// How far (tile sides) a hole keeps from the tile's edges: the deepest joint slot and a band.
    pub fn hole_margin(&self) -> f64 {
        (TAB_REACH * self.joint_mm + self.clearance_mm + self.band_mm()) / self.tile_mm
    }

    /// The thinnest edge segment (mm) on which a tab or hook passes the manufacturability check
    /// (a cross cell with four such edges); the widest segment tried when none does.
    pub fn thinnest_jointed_width(&self) -> f64 {
        let t = self.tile_mm;
        let params = self.outline_params();
        let start = (3.0 * self.min_feature_mm).max(WIDTH_STEP);
        let mut w = start;
        while w < t / 2.0 {
            let g = TileGeometry::new([w / t; 4], Shape::cross(6.0));
            let joint = choose(&[g], &params, self.min_feature_mm, self.kerf_mm);
            if joint.iter().all(|&(_, j)| j.kind != JointKind::Butt) {
                return w;
            }
            w += WIDTH_STEP;
        }
        w
    }

    /// Checks the sizes on their own.
    pub fn validate(&self) -> Result<(), Invalid> {
        for (name, v) in [
            ("tile_mm", self.tile_mm),
            ("joint_mm", self.joint_mm),
            ("min_feature_mm", self.min_feature_mm),
            ("thickness_mm", self.thickness_mm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} {v} must be a positive number").into());
            }
        }
        for (name, v) in [("kerf_mm", self.kerf_mm), ("clearance_mm", self.clearance_mm)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} {v} must be zero or a positive number").into());
            }
        }
        if TAB_REACH * self.joint_mm + self.band_mm() > self.tile_mm / 4.0 {
            return Err(format!(
                "profile {}: {} mm tiles are too small for {} mm joints and {} mm features",
                self.name, self.tile_mm, self.joint_mm, self.min_feature_mm
            )
            .into());
        }
        Ok(())
    }

    /// A short description for messages.
    pub fn describe(&self) -> String {
        format!(
            "{} ({} mm tiles, kerf {} mm, minimum feature {} mm, clearance {} mm, joints {} mm)",
            self.name, self.tile_mm, self.kerf_mm, self.min_feature_mm, self.clearance_mm, self.joint_mm
        )
    }
}

/// The limits a profile puts on a tile set, in tile sides (see [`FabProfile::limits`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FabLimits {
    pub min_feature: f64,
    pub hole_margin: f64,
    pub min_width: f64,
}

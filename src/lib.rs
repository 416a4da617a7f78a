//! wangfab: fabricable multi-scale Wang-tile halftones and brick Wang tilings.
//!
//! The crate follows the two papers it implements:
//! - Liu, Li, Lu, Deussen, Tu, *Fabricable Multi-Scale Wang Tiles*: the parametric elementary tile
//!   ([`tile`], section 4.1), the representative elementary set ([`tileset`], section 4.2), density
//!   maps ([`density`]), tilings ([`tiling`]), the plan ([`plan`]) and its renderings ([`export`]).
//! - Derouet-Jourdan, Kaji, Mizoguchi, *A linear algorithm for Brick Wang tiling* ([`brick`]).

pub mod brick;

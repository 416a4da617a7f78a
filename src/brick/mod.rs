//! Brick Wang tiling with constrained boundary, after Derouet-Jourdan, Kaji and Mizoguchi,
//! *A linear algorithm for Brick Wang tiling*.
//!
//! - [`board`]: the tiling problem: a board on the square grid (Def. 1, Def. 11), hand-placed tiles
//!   and boundary constraints β (section 2); periodic boards as in Remark 3.
//! - [`tileset`]: prototile sets, k-sequential permissiveness (Def. 7); the reduction of Lemma 9
//!   works for any permissive set. [`tiles`]: the brick Wang tiles W_B (Def. 10).
//! - [`condition`]: the conditions (c), (¬c), (*) and their propagation (Fig. 11).
//! - [`solve()`]: the linear-time decision and solution of section 4 (Theorem 13, Lemmas 9, 12, 15).
//! - [`io`], [`mask`], [`pattern`], [`render`]: the `wangfab-brick/1` board file, mask images,
//!   the running-bond pattern, and PNG / SVG renderings of the wall.

pub mod board;
pub mod condition;
mod cycle;
mod grid;
pub mod io;
pub mod mask;
pub mod pattern;
pub mod render;
mod search;
mod sequential;
pub mod solve;
pub mod tiles;
pub mod tileset;
mod torus;
mod traverse;
mod tree;

pub use board::{Board, BoardError, BoundaryLeg, Cell, Side, Tile};
pub use solve::{ComponentReport, Outcome, Shape, Unsolved, check, solve};
pub use tiles::BrickTiles;

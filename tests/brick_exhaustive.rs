//! Every region shape inside a 4 x 4 box (all 2^16 - 1 subsets, each connected component a
//! board), with random boundaries, plain and periodic, against a brute-force backtracking solver.

#[path = "brick_common.rs"]
mod common;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::brick::{Board, Cell, Outcome, Shape, check, solve};

use common::{brute_force_solvable, components, inner_edges, random_boundary, verify};

/// (colours, probability that a leg off the board is unconstrained, periodic)
const VARIANTS: [(usize, f64, bool); 4] = [(3, 0.0, false), (3, 0.0, false), (4, 0.15, false), (3, 0.0, true)];

#[test]
fn every_shape_in_a_4x4_box_agrees_with_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut solved, mut refuted, mut undecided) = (0, 0, 0);
    for mask in 1u32..1 << 16 {
        let cells: Vec<Cell> = (0..16).map(|k| if mask >> k & 1 == 1 { Cell::Free } else { Cell::Off }).collect();
        for (colors, open, periodic) in VARIANTS {
            let boundary = random_boundary(&cells, 4, 4, periodic, colors, open, &mut rng);
            let board = Board::new(4, 4, colors, periodic, &cells, boundary).unwrap();
            if !periodic {
                theorem_13_shapes(&board);
            }
            let expected = brute_force_solvable(&board);
            match solve(&board, rng.random()) {
                Ok(out) => {
                    assert!(expected, "mask {mask:#06x}: solved but brute force finds no tiling");
                    verify(&board, &out).unwrap_or_else(|e| panic!("mask {mask:#06x} {periodic}: {e}"));
                    solved += 1;
                }
                Err(err) if err.proved() => {
                    assert!(!expected, "mask {mask:#06x} periodic {periodic}: {err}");
                    refuted += 1;
                }
                Err(_) => undecided += 1,
            }
        }
    }
    assert!(refuted > 1000 && solved > 100_000, "solved {solved}, refuted {refuted}");
    // Every periodic board is decided too: the rings of a torus by the exact search.
    assert_eq!(undecided, 0, "undecided");
}

/// Theorem 13 on the shape: `always solvable` exactly for components that contain a cycle.
fn theorem_13_shapes(board: &Board) {
    let reports = check(board);
    let comps = components(board);
    assert_eq!(reports.len(), comps.len());
    for (report, comp) in reports.iter().zip(&comps) {
        assert_eq!(report.cells, comp.len());
        assert_eq!(report.first_cell, comp[0]);
        let has_cycle = inner_edges(board, comp) >= comp.len();
        assert_eq!(report.shape, if has_cycle { Shape::Cycle } else { Shape::Tree });
        if has_cycle {
            assert_eq!(report.outcome, Outcome::Solved);
        }
    }
}

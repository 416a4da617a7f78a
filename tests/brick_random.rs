//! Random larger boards (holes, hand-placed parts, periodic) with every output checked, and
//! Theorem 13 both ways.

#[path = "brick_common.rs"]
mod common;

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wangfab::brick::pattern::running_bond;
use wangfab::brick::{Board, BoundaryLeg, Cell, Outcome, Shape, check, solve};

use common::{SIDES, brute_force_solvable, components, inner_edges, neighbour, random_boundary, verify};

/// Cells with random holes and random rectangles of hand-placed running bond.
fn random_cells<R: Rng>(cols: usize, rows: usize, periodic: bool, holes: f64, rng: &mut R) -> Vec<Cell> {
    let mut cells: Vec<Cell> =
        (0..cols * rows).map(|_| if rng.random_bool(holes) { Cell::Off } else { Cell::Free }).collect();
    let rects = if cols >= 6 && rows >= 6 { rng.random_range(0..4) } else { 0 };
    for _ in 0..rects {
        let (w, h) = (rng.random_range(1..cols / 3), rng.random_range(1..rows / 3));
        let (x0, y0) = (rng.random_range(0..cols - w), rng.random_range(0..rows - h));
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                cells[y * cols + x] = Cell::Placed(running_bond(y, rows, periodic));
            }
        }
    }
    cells
}

/// The cells of a component as their own board, with the boundary constraints that reach them.
fn component_board(board: &Board, comp: &[(usize, usize)]) -> Board {
    let mut cells = vec![Cell::Off; board.cols() * board.rows()];
    for &(x, y) in comp {
        cells[y * board.cols() + x] = Cell::Free;
        for side in 0..4 {
            if let Some((nx, ny)) = neighbour(board, x, y, side)
                && let Cell::Placed(t) = board.cell(nx, ny)
            {
                cells[ny * board.cols() + nx] = Cell::Placed(t);
            }
        }
    }
    let boundary: Vec<BoundaryLeg> =
        board.boundary().iter().filter(|l| comp.contains(&(l.col, l.row))).copied().collect();
    Board::new(board.cols(), board.rows(), board.colors(), board.periodic(), &cells, boundary).unwrap()
}

#[test]
fn random_boards_with_holes_and_hand_placed_parts() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let (mut solved, mut refuted) = (0, 0);
    for round in 0..300 {
        let periodic = round % 3 == 0;
        let (cols, rows) = (rng.random_range(6..40), rng.random_range(6..40));
        let colors = rng.random_range(3..6);
        let cells = random_cells(cols, rows, periodic, rng.random_range(0.0..0.45), &mut rng);
        let open = if round % 4 == 1 { 0.1 } else { 0.0 };
        let boundary = random_boundary(&cells, cols, rows, periodic, colors, open, &mut rng);
        let board = Board::new(cols, rows, colors, periodic, &cells, boundary).unwrap();
        match solve(&board, round) {
            Ok(out) => {
                verify(&board, &out).unwrap_or_else(|e| panic!("round {round}: {e}"));
                solved += 1;
            }
            Err(err) => {
                // Only trees (and, on a torus, straight cycles) can fail; check small ones.
                assert_ne!(err.component.shape, Shape::Cycle, "round {round}: {err}");
                let comp = components(&board).swap_remove(err.component.index);
                assert_eq!(comp[0], err.component.first_cell);
                if let Outcome::NoTiling { cell, .. } = err.component.outcome {
                    assert!(comp.contains(&cell), "round {round}: conflict cell outside its component");
                }
                if err.proved() && comp.len() <= 12 {
                    assert!(!brute_force_solvable(&component_board(&board, &comp)), "round {round}: {err}");
                }
                refuted += 1;
            }
        }
    }
    assert!(solved > 30 && refuted > 30, "solved {solved}, refuted {refuted}");
}

#[test]
fn theorem_13_boards_with_a_cycle_always_solve() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for round in 0..200 {
        let (cols, rows) = (rng.random_range(3..50), rng.random_range(3..50));
        let mut cells = random_cells(cols, rows, false, 0.35, &mut rng);
        let board = Board::new(cols, rows, 3, false, &cells, vec![]).unwrap();
        // Keep only the components that contain a cycle.
        for comp in components(&board) {
            if inner_edges(&board, &comp) < comp.len() {
                for (x, y) in comp {
                    cells[y * cols + x] = Cell::Off;
                }
            }
        }
        if !cells.contains(&Cell::Free) {
            continue;
        }
        for _ in 0..5 {
            let boundary = random_boundary(&cells, cols, rows, false, 3, 0.0, &mut rng);
            let board = Board::new(cols, rows, 3, false, &cells, boundary).unwrap();
            assert!(check(&board).iter().all(|r| r.shape.always_solvable()));
            let out = solve(&board, rng.random()).unwrap_or_else(|e| panic!("round {round}: {e}"));
            verify(&board, &out).unwrap();
        }
    }
}

/// A random tree of `size` cells as an induced subgraph of the grid, in growth order, each cell
/// after the first with the side towards the cell it grew from.
fn random_tree<R: Rng>(cols: usize, rows: usize, size: usize, rng: &mut R) -> Vec<((usize, usize), usize)> {
    let mut tree = vec![((cols / 2, rows / 2), 4)];
    let mut on = vec![false; cols * rows];
    on[rows / 2 * cols + cols / 2] = true;
    let probe = Board::new(cols, rows, 3, false, &vec![Cell::Free; cols * rows], vec![]).unwrap();
    for _ in 0..size * 20 {
        if tree.len() == size {
            break;
        }
        let ((x, y), _) = tree[rng.random_range(0..tree.len())];
        let side = rng.random_range(0..4);
        let Some((nx, ny)) = neighbour(&probe, x, y, side) else { continue };
        let touching = (0..4).filter(|&s| neighbour(&probe, nx, ny, s).is_some_and(|(a, b)| on[b * cols + a])).count();
        if !on[ny * cols + nx] && touching == 1 {
            on[ny * cols + nx] = true;
            tree.push(((nx, ny), (side + 2) % 4));
        }
    }
    tree
}

/// The proof of Theorem 13: the root gets the non-tile (0, 0, 0, 0); each new leaf forces the leg
/// it hangs by to the colour the smaller tree had there.
fn unsolvable_boundary(cols: usize, rows: usize, tree: &[((usize, usize), usize)]) -> Vec<BoundaryLeg> {
    let probe = Board::new(cols, rows, 3, false, &vec![Cell::Free; cols * rows], vec![]).unwrap();
    let mut beta = std::collections::HashMap::new();
    let ((rx, ry), _) = tree[0];
    for side in 0..4 {
        beta.insert((rx, ry, side), 0u8);
    }
    for &((x, y), up) in &tree[1..] {
        let (ux, uy) = neighbour(&probe, x, y, up).unwrap();
        let c = beta.remove(&(ux, uy, (up + 2) % 4)).expect("the parent's leg was constrained");
        beta.insert((x, y, (up + 2) % 4), c);
        beta.insert((x, y, (up + 1) % 4), 0);
        beta.insert((x, y, (up + 3) % 4), 1);
    }
    beta.into_iter().map(|((col, row, side), color)| BoundaryLeg { col, row, side: SIDES[side], color }).collect()
}

#[test]
fn theorem_13_trees_have_an_unsolvable_boundary() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for round in 0..200 {
        let (cols, rows) = (rng.random_range(3..30), rng.random_range(3..30));
        let tree = random_tree(cols, rows, rng.random_range(1..cols * rows / 2 + 2), &mut rng);
        let mut cells = vec![Cell::Off; cols * rows];
        for &((x, y), _) in &tree {
            cells[y * cols + x] = Cell::Free;
        }
        let board = Board::new(cols, rows, 3, false, &cells, unsolvable_boundary(cols, rows, &tree)).unwrap();
        let reports = check(&board);
        assert_eq!(reports.len(), 1);
        assert_eq!(reports[0].shape, Shape::Tree);
        let err = solve(&board, round).expect_err("the proof's boundary admits no tiling");
        assert!(err.proved());
        let Outcome::NoTiling { cell, .. } = err.component.outcome else { unreachable!() };
        assert!(tree.iter().any(|&(c, _)| c == cell));
        if tree.len() <= 10 {
            assert!(!brute_force_solvable(&board), "round {round}");
        }
        // The same tree with random boundaries: solver and brute force agree.
        if tree.len() <= 10 {
            let boundary = random_boundary(&cells, cols, rows, false, 3, 0.0, &mut rng);
            let board = Board::new(cols, rows, 3, false, &cells, boundary).unwrap();
            assert_eq!(solve(&board, round).is_ok(), brute_force_solvable(&board));
        }
    }
}

#[test]
fn a_16_million_cell_board_solves_without_recursion() {
    // A single snake-shaped tree and a full square: deep traversals, one per component kind.
    let side = 4096;
    let cells: Vec<Cell> =
        (0..side * side)
            .map(|k| {
                if (k / side) % 2 == 0 || k % side == [side - 1, 0][(k / side / 2) % 2] {
                    Cell::Free
                } else {
                    Cell::Off
                }
            })
            .collect();
    let board = Board::new(side, side, 3, false, &cells, vec![]).unwrap();
    let out = solve(&board, 1).unwrap();
    assert_eq!(out.free_cells(), 0);
    let full = Board::new(side, side, 3, true, &vec![Cell::Free; side * side], vec![]).unwrap();
    assert_eq!(solve(&full, 2).unwrap().free_cells(), 0);
}

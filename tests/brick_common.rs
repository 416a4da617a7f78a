//! Shared by the brick tests: an independent checker of solved boards, a brute-force solver, and
//! random boards. Nothing here uses the solver's own machinery, only the public `Board` type.
#![allow(dead_code)]

use std::collections::HashMap;

use rand::{Rng, RngExt};
use wangfab::brick::{Board, BoundaryLeg, Cell, Side, Tile};

pub const SIDES: [Side; 4] = [Side::East, Side::North, Side::West, Side::South];

fn opposite(side: usize) -> usize {
    (side + 2) % 4
}

pub fn is_brick([e, n, w, s]: [u8; 4]) -> bool {
    (e == w && n != s) || (e != w && n == s)
}

/// The neighbour of (x, y) across `side`, or `None` off the grid.
pub fn neighbour(b: &Board, x: usize, y: usize, side: usize) -> Option<(usize, usize)> {
    let (dx, dy) = [(1, 0), (0, -1), (-1, 0), (0, 1)][side];
    let (nx, ny) = (x as isize + dx, y as isize + dy);
    let (w, h) = (b.cols() as isize, b.rows() as isize);
    if b.periodic() {
        Some((nx.rem_euclid(w) as usize, ny.rem_euclid(h) as usize))
    } else if nx < 0 || ny < 0 || nx >= w || ny >= h {
        None
    } else {
        Some((nx as usize, ny as usize))
    }
}

/// The cell across `side`, if it is on the board.
pub fn on_board_neighbour(b: &Board, x: usize, y: usize, side: usize) -> Option<(usize, usize)> {
    neighbour(b, x, y, side).filter(|&(nx, ny)| b.cell(nx, ny) != Cell::Off)
}

pub fn boundary_map(b: &Board) -> HashMap<(usize, usize, usize), u8> {
    b.boundary().iter().map(|l| ((l.col, l.row, l.side.index()), l.color)).collect()
}

/// Checks that `output` is a full extension of `input`: every free cell tiled with a brick tile,
/// hand-placed tiles kept, neighbours agreeing, boundary constraints met.
pub fn verify(input: &Board, output: &Board) -> Result<(), String> {
    if (input.cols(), input.rows(), input.colors(), input.periodic())
        != (output.cols(), output.rows(), output.colors(), output.periodic())
    {
        return Err("board parameters changed".into());
    }
    let boundary = boundary_map(input);
    for y in 0..input.rows() {
        for x in 0..input.cols() {
            let tile = match (input.cell(x, y), output.cell(x, y)) {
                (Cell::Off, Cell::Off) => continue,
                (Cell::Placed(a), Cell::Placed(b)) if a == b => a.0,
                (Cell::Free, Cell::Placed(Tile(t))) => t,
                (a, b) => return Err(format!("cell ({x}, {y}): {a:?} became {b:?}")),
            };
            if !is_brick(tile) || tile.iter().any(|&c| c as usize >= input.colors()) {
                return Err(format!("cell ({x}, {y}): {tile:?} is not a brick tile"));
            }
            for side in 0..4 {
                match on_board_neighbour(input, x, y, side) {
                    Some((nx, ny)) => {
                        let Cell::Placed(Tile(other)) = output.cell(nx, ny) else {
                            return Err(format!("cell ({nx}, {ny}) not tiled"));
                        };
                        if other[opposite(side)] != tile[side] {
                            return Err(format!("cells ({x}, {y}) and ({nx}, {ny}) disagree"));
                        }
                    }
                    None => {
                        if let Some(&c) = boundary.get(&(x, y, side))
                            && c != tile[side]
                        {
                            return Err(format!("cell ({x}, {y}) side {side}: boundary {c}, tile {}", tile[side]));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// Connected components of the free cells, each in breadth-first order.
pub fn components(b: &Board) -> Vec<Vec<(usize, usize)>> {
    let mut seen = vec![false; b.cols() * b.rows()];
    let mut out = Vec::new();
    for y in 0..b.rows() {
        for x in 0..b.cols() {
            if b.cell(x, y) != Cell::Free || seen[y * b.cols() + x] {
                continue;
            }
            seen[y * b.cols() + x] = true;
            let mut comp = vec![(x, y)];
            let mut head = 0;
            while head < comp.len() {
                let (cx, cy) = comp[head];
                head += 1;
                for side in 0..4 {
                    if let Some((nx, ny)) = neighbour(b, cx, cy, side)
                        && b.cell(nx, ny) == Cell::Free
                        && !seen[ny * b.cols() + nx]
                    {
                        seen[ny * b.cols() + nx] = true;
                        comp.push((nx, ny));
                    }
                }
            }
            out.push(comp);
        }
    }
    out
}

/// Number of edges between free cells of a component (a component with as many edges as cells or
/// more contains a cycle).
pub fn inner_edges(b: &Board, comp: &[(usize, usize)]) -> usize {
    let mut n = 0;
    for &(x, y) in comp {
        for side in [0, 3] {
            if let Some((nx, ny)) = neighbour(b, x, y, side) {
                n += (b.cell(nx, ny) == Cell::Free) as usize;
            }
        }
    }
    n
}

/// Brute force: whether some tiling exists, by backtracking over each component separately.
pub fn brute_force_solvable(b: &Board) -> bool {
    let colors = b.colors() as u8;
    let tiles: Vec<[u8; 4]> = (0..(colors as u32).pow(4))
        .map(|k| [0, 1, 2, 3].map(|j| (k / (colors as u32).pow(j) % colors as u32) as u8))
        .filter(|t| is_brick(*t))
        .collect();
    let boundary = boundary_map(b);
    components(b).iter().all(|comp| {
        let mut assigned: HashMap<(usize, usize), [u8; 4]> = HashMap::new();
        backtrack(b, comp, 0, &tiles, &boundary, &mut assigned)
    })
}

fn backtrack(
    b: &Board,
    comp: &[(usize, usize)],
    k: usize,
    tiles: &[[u8; 4]],
    boundary: &HashMap<(usize, usize, usize), u8>,
    assigned: &mut HashMap<(usize, usize), [u8; 4]>,
) -> bool {
    let Some(&(x, y)) = comp.get(k) else { return true };
    for &t in tiles {
        let fits = (0..4).all(|side| match on_board_neighbour(b, x, y, side) {
            Some((nx, ny)) => match b.cell(nx, ny) {
                Cell::Placed(Tile(o)) => o[opposite(side)] == t[side],
                _ => assigned.get(&(nx, ny)).is_none_or(|o| o[opposite(side)] == t[side]),
            },
            None => boundary.get(&(x, y, side)).is_none_or(|&c| c == t[side]),
        });
        if fits {
            assigned.insert((x, y), t);
            if backtrack(b, comp, k + 1, tiles, boundary, assigned) {
                return true;
            }
            assigned.remove(&(x, y));
        }
    }
    false
}

/// Random constraints on the legs of on-board cells that lead off the board; each leg is left
/// unconstrained with probability `open`.
pub fn random_boundary<R: Rng>(
    cells: &[Cell],
    cols: usize,
    rows: usize,
    periodic: bool,
    colors: usize,
    open: f64,
    rng: &mut R,
) -> Vec<BoundaryLeg> {
    let mut out = Vec::new();
    for y in 0..rows {
        for x in 0..cols {
            if cells[y * cols + x] != Cell::Free {
                continue;
            }
            for side in 0..4 {
                let (dx, dy) = [(1isize, 0isize), (0, -1), (-1, 0), (0, 1)][side];
                let (nx, ny) = (x as isize + dx, y as isize + dy);
                let off = if periodic {
                    let (nx, ny) = (nx.rem_euclid(cols as isize) as usize, ny.rem_euclid(rows as isize) as usize);
                    cells[ny * cols + nx] == Cell::Off
                } else {
                    nx < 0
                        || ny < 0
                        || nx >= cols as isize
                        || ny >= rows as isize
                        || cells[ny as usize * cols + nx as usize] == Cell::Off
                };
                if off && !rng.random_bool(open) {
                    out.push(BoundaryLeg {
                        col: x,
                        row: y,
                        side: SIDES[side],
                        color: rng.random_range(0..colors) as u8,
                    });
                }
            }
        }
    }
    out
}

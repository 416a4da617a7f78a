//! Boards (Def. 1) on the square grid (Def. 11): cells to be tiled, hand-placed tiles, and the
//! boundary constraints β on the legs that lead off the board (section 2).
//!
//! Everything off the board (outside, holes) is the constrainer v₀. A hand-placed tile acts as
//! part of the constrainer for the legs that touch it: its colours constrain its free neighbours.

use thiserror::Error;

use super::grid::{FREE, Grid, NONE, OFF, PLACED};
use super::tiles::is_brick;

/// The most colours a board may have (colours are `0..colors`).
pub const MAX_COLORS: usize = 254;

/// A side of a cell; the legs of a cell are ordered east, north, west, south (Example 4).
/// Rows grow downwards, so north is row − 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    East,
    North,
    West,
    South,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::East, Side::North, Side::West, Side::South];

    /// Position of this leg in a tile `[e, n, w, s]`.
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        ["east", "north", "west", "south"][self.index()]
    }

    pub fn from_name(name: &str) -> Option<Side> {
        Side::ALL.into_iter().find(|side| side.name() == name)
    }

    /// Column and row offset to the neighbour across this side.
    pub fn offset(self) -> (isize, isize) {
        [(1, 0), (0, -1), (-1, 0), (0, 1)][self.index()]
    }
}

/// A tile: the colours of its legs `[east, north, west, south]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Tile(pub [u8; 4]);

/// One entry of the board's cell array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cell {
    /// Not on the board (outside or a hole): part of the constrainer.
    Off,
    /// To be tiled.
    Free,
    /// A hand-placed tile, kept as it is.
    Placed(Tile),
}

/// A boundary constraint: the colour of the leg of cell (`col`, `row`) on `side`, which leads off
/// the board. A leg off the board without an entry is unconstrained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoundaryLeg {
    pub col: usize,
    pub row: usize,
    pub side: Side,
    pub color: u8,
}

/// Why a board is not a valid tiling problem.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum BoardError {
    #[error("a brick Wang tiling needs at least 3 colours (Def. 10), got {0}")]
    TooFewColors(usize),
    #[error("at most {MAX_COLORS} colours are supported, got {0}")]
    TooManyColors(usize),
    #[error("empty board: no cell is on the board")]
    Empty,
    #[error("{cols} x {rows} board needs {} cells, got {got}", cols * rows)]
    CellCount { cols: usize, rows: usize, got: usize },
    #[error("a periodic board needs at least 3 columns and 3 rows, got {cols} x {rows}")]
    PeriodicTooSmall { cols: usize, rows: usize },
    #[error("cell ({col}, {row}): colour {color} out of range 0..{colors}")]
    TileColor { col: usize, row: usize, color: u8, colors: usize },
    #[error("cell ({col}, {row}): hand-placed tile {tile:?} is not a brick tile (Def. 10)")]
    NotBrick { col: usize, row: usize, tile: [u8; 4] },
    #[error("hand-placed tiles at ({}, {}) and ({}, {}) disagree on their shared leg", a.0, a.1, b.0, b.1)]
    PlacedConflict { a: (usize, usize), b: (usize, usize) },
    #[error("boundary entry ({col}, {row}, {}): cell is outside the {cols} x {rows} board", side.name())]
    BoundaryOutside { col: usize, row: usize, side: Side, cols: usize, rows: usize },
    #[error("boundary entry ({col}, {row}, {}): the cell is not on the board", side.name())]
    BoundaryOffCell { col: usize, row: usize, side: Side },
    #[error("boundary entry ({col}, {row}, {}): the leg leads to a cell on the board, not off it", side.name())]
    BoundaryInner { col: usize, row: usize, side: Side },
    #[error("boundary entry ({col}, {row}, {}): colour {color} out of range 0..{colors}", side.name())]
    BoundaryColor { col: usize, row: usize, side: Side, color: u8, colors: usize },
    #[error("boundary entry ({col}, {row}, {}): colour {color} conflicts with {with}", side.name())]
    BoundaryConflict { col: usize, row: usize, side: Side, color: u8, with: &'static str },
}

/// A validated tiling problem (G, C, W_B) with boundary constraints β.
#[derive(Clone, Debug)]
pub struct Board {
    colors: usize,
    pub(crate) grid: Grid,
    boundary: Vec<BoundaryLeg>,
}

impl Board {
    /// Validates and builds a board; `cells` are row by row, `cols * rows` of them.
    pub fn new(
        cols: usize,
        rows: usize,
        colors: usize,
        periodic: bool,
        cells: &[Cell],
        boundary: Vec<BoundaryLeg>,
    ) -> Result<Board, BoardError> {
        if colors < 3 {
            return Err(BoardError::TooFewColors(colors));
        }
        if colors > MAX_COLORS {
            return Err(BoardError::TooManyColors(colors));
        }
        if cells.len() != cols * rows {
            return Err(BoardError::CellCount { cols, rows, got: cells.len() });
        }
        if cells.iter().all(|cell| *cell == Cell::Off) {
            return Err(BoardError::Empty);
        }
        if periodic && (cols < 3 || rows < 3) {
            return Err(BoardError::PeriodicTooSmall { cols, rows });
        }
        let mut grid = Grid::new(cols, rows, periodic);
        for (k, cell) in cells.iter().enumerate() {
            let (col, row) = (k % cols, k / cols);
            let i = grid.index(col, row);
            grid.kind[i] = match cell {
                Cell::Off => OFF,
                Cell::Free => FREE,
                Cell::Placed(Tile(tile)) => {
                    if let Some(&color) = tile.iter().find(|&&c| c as usize >= colors) {
                        return Err(BoardError::TileColor { col, row, color, colors });
                    }
                    if !is_brick(*tile) {
                        return Err(BoardError::NotBrick { col, row, tile: *tile });
                    }
                    PLACED
                }
            };
        }
        for (k, cell) in cells.iter().enumerate() {
            if let Cell::Placed(Tile(tile)) = cell {
                let i = grid.index(k % cols, k / cols);
                for (side, e) in grid.edge_indices(i).into_iter().enumerate() {
                    if grid.edge[e] != NONE && grid.edge[e] != tile[side] {
                        let b = grid.coords(grid.step(i, side));
                        return Err(BoardError::PlacedConflict { a: (k % cols, k / cols), b });
                    }
                    grid.edge[e] = tile[side];
                }
            }
        }
        for leg in &boundary {
            apply_boundary(&mut grid, colors, leg)?;
        }
        Ok(Board { colors, grid, boundary })
    }

    pub fn cols(&self) -> usize {
        self.grid.cols
    }

    pub fn rows(&self) -> usize {
        self.grid.rows
    }

    pub fn colors(&self) -> usize {
        self.colors
    }

    pub fn periodic(&self) -> bool {
        self.grid.periodic
    }

    pub fn boundary(&self) -> &[BoundaryLeg] {
        &self.boundary
    }

    pub fn cell(&self, col: usize, row: usize) -> Cell {
        let i = self.grid.index(col, row);
        match self.grid.kind[i] {
            FREE => Cell::Free,
            PLACED => Cell::Placed(Tile(self.grid.legs(i))),
            _ => Cell::Off,
        }
    }

    /// Number of cells still to be tiled.
    pub fn free_cells(&self) -> usize {
        self.grid.cells().filter(|&i| self.grid.kind[i] == FREE).count()
    }

    /// The same problem with the free cells tiled as in `grid`.
    pub(crate) fn with_tiling(&self, mut grid: Grid) -> Board {
        for kind in grid.kind.iter_mut() {
            if *kind == FREE {
                *kind = PLACED;
            }
        }
        Board { colors: self.colors, grid, boundary: self.boundary.clone() }
    }
}

fn apply_boundary(grid: &mut Grid, colors: usize, leg: &BoundaryLeg) -> Result<(), BoardError> {
    let BoundaryLeg { col, row, side, color } = *leg;
    let (cols, rows) = (grid.cols, grid.rows);
    if col >= cols || row >= rows {
        return Err(BoardError::BoundaryOutside { col, row, side, cols, rows });
    }
    let i = grid.index(col, row);
    let kind = grid.kind[i];
    if kind == OFF {
        return Err(BoardError::BoundaryOffCell { col, row, side });
    }
    if grid.kind[grid.step(i, side.index())] != OFF {
        return Err(BoardError::BoundaryInner { col, row, side });
    }
    if color as usize >= colors {
        return Err(BoardError::BoundaryColor { col, row, side, color, colors });
    }
    let e = grid.edge_index(i, side.index());
    let with = if kind == PLACED { "the hand-placed tile there" } else { "another entry for the same leg" };
    match grid.edge[e] {
        NONE => grid.edge[e] = color,
        c if c == color => {}
        _ => return Err(BoardError::BoundaryConflict { col, row, side, color, with }),
    }
    Ok(())
}

//! Boards from images: a mask (dark pixels are on the board, one pixel per cell), boundary colours
//! at random or from a running-bond wall around the region, and an optional second image of
//! hand-placed areas filled with the running bond (as in the paper's Fig. 13).

use image::{DynamicImage, GenericImageView};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use super::board::{Board, BoardError, BoundaryLeg, Cell, MAX_COLORS, Side};
use super::pattern::running_bond;

/// Colours for the legs that lead off the board.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Border {
    /// Unconstrained.
    Open,
    /// Uniformly random colours from a generator seeded with the given seed.
    Random(u64),
    /// As a running-bond wall around the region would have them.
    Pattern,
}

#[derive(Debug, Error)]
pub enum MaskError {
    #[error("hand-placed image is {hand:?} pixels but the mask is {mask:?}")]
    SizeMismatch { mask: (u32, u32), hand: (u32, u32) },
    #[error(transparent)]
    Board(#[from] BoardError),
}

/// Whether a pixel is dark: luminance below half, and not transparent.
fn dark(image: &DynamicImage) -> Vec<bool> {
    image.to_luma_alpha8().pixels().map(|p| p.0[0] < 128 && p.0[1] >= 128).collect()
}

/// The board drawn by `mask`, with hand-placed areas from `hand` (dark there and on the board).
pub fn board_from_mask(
    mask: &DynamicImage,
    hand: Option<&DynamicImage>,
    colors: usize,
    periodic: bool,
    border: Border,
) -> Result<Board, MaskError> {
    if colors < 3 {
        return Err(BoardError::TooFewColors(colors).into());
    }
    if colors > MAX_COLORS {
        return Err(BoardError::TooManyColors(colors).into());
    }
    let (cols, rows) = mask.dimensions();
    let (cols, rows) = (cols as usize, rows as usize);
    let on = dark(mask);
    let placed = match hand {
        Some(hand) if hand.dimensions() != mask.dimensions() => {
            return Err(MaskError::SizeMismatch { mask: mask.dimensions(), hand: hand.dimensions() });
        }
        Some(hand) => dark(hand),
        None => vec![false; on.len()],
    };
    let cells: Vec<Cell> = (0..on.len())
        .map(|k| match (on[k], placed[k]) {
            (false, _) => Cell::Off,
            (true, false) => Cell::Free,
            (true, true) => Cell::Placed(running_bond(k / cols, rows, periodic)),
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(if let Border::Random(seed) = border { seed } else { 0 });
    let mut boundary = Vec::new();
    if border != Border::Open {
        for (k, cell) in cells.iter().enumerate() {
            if *cell != Cell::Free {
                continue;
            }
            let (col, row) = (k % cols, k / cols);
            for side in Side::ALL {
                let (dx, dy) = side.offset();
                let (x, y) = (col as isize + dx, row as isize + dy);
                let (x, y) = if periodic { (x.rem_euclid(cols as isize), y.rem_euclid(rows as isize)) } else { (x, y) };
                let inside = x >= 0 && y >= 0 && (x as usize) < cols && (y as usize) < rows;
                if inside && cells[y as usize * cols + x as usize] != Cell::Off {
                    continue;
                }
                let color = match border {
                    Border::Pattern => running_bond(row, rows, periodic).0[side.index()],
                    _ => rng.random_range(0..colors) as u8,
                };
                boundary.push(BoundaryLeg { col, row, side, color });
            }
        }
    }
    Ok(Board::new(cols, rows, colors, periodic, &cells, boundary)?)
}

//! A regular running-bond wall as brick tiles, for `--border pattern` and hand-placed areas (the
//! paper's smiley, Fig. 13, fills its hand-tiled parts with a regular pattern).
//!
//! Every tile runs east-west at colour 1, so the bed joints are continuous; the head joints of a
//! course sit at colour 0 and 2 in turn, half a brick apart. On a torus with an odd number of rows
//! the last course uses colour 1 so that the pattern still closes up.

use super::board::Tile;

/// Colour of the head joints along the top of row `row`.
fn head_joint(row: usize, rows: usize, periodic: bool) -> u8 {
    if periodic && rows % 2 == 1 && row == rows - 1 { 1 } else { [0, 2][row % 2] }
}

/// The running-bond tile at row `row` of a board with `rows` rows.
pub fn running_bond(row: usize, rows: usize, periodic: bool) -> Tile {
    let north = head_joint(row, rows, periodic);
    let south = head_joint(if periodic { (row + 1) % rows } else { row + 1 }, rows, periodic);
    Tile([1, north, 1, south])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brick::tiles::is_brick;

    #[test]
    fn running_bond_tiles_fit_together() {
        for rows in 3..8 {
            for periodic in [false, true] {
                for row in 0..rows {
                    let Tile(t) = running_bond(row, rows, periodic);
                    assert!(is_brick(t));
                    if periodic || row + 1 < rows {
                        let Tile(below) = running_bond((row + 1) % rows, rows, periodic);
                        assert_eq!(t[3], below[1]);
                    }
                }
            }
        }
    }
}

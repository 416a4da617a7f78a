//! The brick Wang tiles W_B (Def. 10): `(e, n, w, s)` with `(e = w and n ≠ s)` or
//! `(e ≠ w and n = s)`. Each tile is where the corners of four bricks meet, crossed by one
//! straight mortar line (east-west when `e = w`, north-south when `n = s`), never a cross.

use rand::{Rng, RngExt};

use super::tileset::{Permissive, Prototiles};

/// Def. 10 without the colour range.
#[inline]
pub fn is_brick([e, n, w, s]: [u8; 4]) -> bool {
    (e == w) != (n == s)
}

/// The brick Wang tiles over `colors` colours (#C ≥ 3).
#[derive(Debug, Clone, Copy)]
pub struct BrickTiles {
    colors: usize,
}

impl BrickTiles {
    /// W_B over `colors` colours; "it is easy to see that W_B is 4-sequentially permissive"
    /// (section 3): with one leg free, its opposite leg and the other pair fix what it must be.
    pub fn permissive(colors: usize) -> Permissive<BrickTiles> {
        assert!(colors >= 3, "brick Wang tiles need #C >= 3 (Def. 10)");
        Permissive::proved(BrickTiles { colors })
    }
}

/// A colour of `0..colors` other than `avoid`, uniformly.
#[inline]
pub(crate) fn color_other_than<R: Rng>(colors: usize, avoid: u8, rng: &mut R) -> u8 {
    let c = rng.random_range(0..colors - 1) as u8;
    if c >= avoid { c + 1 } else { c }
}

impl Prototiles<4> for BrickTiles {
    fn colors(&self) -> usize {
        self.colors
    }

    fn contains(&self, legs: [u8; 4]) -> bool {
        legs.iter().all(|&c| (c as usize) < self.colors) && is_brick(legs)
    }

    /// If the other pair of legs agree, the free leg must differ from its opposite; otherwise it
    /// must equal it.
    #[inline]
    fn complete<R: Rng>(&self, legs: [u8; 4], free: usize, rng: &mut R) -> Option<u8> {
        let opposite = legs[(free + 2) & 3];
        Some(if legs[(free + 1) & 3] == legs[(free + 3) & 3] {
            color_other_than(self.colors, opposite, rng)
        } else {
            opposite
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn brick_tiles_are_sequentially_permissive() {
        for colors in 3..6 {
            assert!(Permissive::check(BrickTiles { colors }).is_ok());
        }
    }

    #[test]
    fn there_are_2_c2_c_minus_1_brick_tiles() {
        for colors in 3..6u8 {
            let count = (0..colors)
                .flat_map(|e| (0..colors).flat_map(move |n| (0..colors).map(move |w| (e, n, w))))
                .map(|(e, n, w)| (0..colors).filter(|&s| is_brick([e, n, w, s])).count())
                .sum::<usize>();
            let c = colors as usize;
            assert_eq!(count, 2 * c * c * (c - 1));
        }
    }

    #[test]
    fn completion_gives_a_brick_tile() {
        let tiles = BrickTiles::permissive(3);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for code in 0..81u32 {
            let legs = [0, 1, 2, 3].map(|k| (code / 3u32.pow(k) % 3) as u8);
            for free in 0..4 {
                let mut tile = legs;
                tile[free] = tiles.complete(legs, free, &mut rng);
                assert!(tiles.tiles().contains(tile), "{legs:?} free {free} -> {tile:?}");
            }
        }
    }
}

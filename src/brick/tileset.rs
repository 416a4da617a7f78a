//! Prototile sets (Def. 2) and k-sequential permissiveness (Def. 7).
//!
//! A set W_k ⊂ C^k is k-sequentially permissive when every projection dropping one factor is onto
//! C^(k−1): a cell with k legs can always be tiled as long as one of its legs is still free. This is
//! what makes the reduction of Lemma 9 work (see `brick::sequential`), so any tile set that passes
//! [`Permissive::check`] can reuse the solver's leaf-to-root tiling.

use rand::{Rng, RngExt};

/// A set of prototiles W_k ⊂ C^k for cells with `K` legs, over the colours `0..colors()`.
pub trait Prototiles<const K: usize> {
    /// Number of colours #C.
    fn colors(&self) -> usize;

    /// Whether `legs` is a prototile.
    fn contains(&self, legs: [u8; K]) -> bool;

    /// A colour for leg `free` that makes `legs` a prototile (the other legs as given), chosen with
    /// `rng` among those that do; `None` if there is none. The default scans every colour.
    fn complete<R: Rng>(&self, mut legs: [u8; K], free: usize, rng: &mut R) -> Option<u8> {
        let colors = self.colors();
        let start = rng.random_range(0..colors);
        (0..colors).map(|k| ((start + k) % colors) as u8).find(|&c| {
            legs[free] = c;
            self.contains(legs)
        })
    }
}

/// A witness that a tile set is not sequentially permissive: with the other legs as in `legs`,
/// no colour on leg `free` gives a prototile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotPermissive<const K: usize> {
    pub free: usize,
    pub legs: [u8; K],
}

/// A tile set known to be K-sequentially permissive (Def. 7), by check or by proof.
#[derive(Debug, Clone)]
pub struct Permissive<T>(T);

impl<T> Permissive<T> {
    /// Trusts that `tiles` is permissive: for sets proved so, such as the brick tiles (Def. 10).
    pub(crate) fn proved(tiles: T) -> Permissive<T> {
        Permissive(tiles)
    }

    pub fn tiles(&self) -> &T {
        &self.0
    }

    /// Checks Def. 7 exhaustively: for every leg and every colouring of the other K − 1 legs,
    /// some colour completes a prototile. Costs K·#C^K membership tests.
    pub fn check<const K: usize>(tiles: T) -> Result<Permissive<T>, NotPermissive<K>>
    where
        T: Prototiles<K>,
    {
        let colors = tiles.colors();
        for free in 0..K {
            let mut legs = [0u8; K];
            loop {
                let completes = (0..colors).any(|c| {
                    let mut tile = legs;
                    tile[free] = c as u8;
                    tiles.contains(tile)
                });
                if !completes {
                    return Err(NotPermissive { free, legs });
                }
                if !next_tuple(&mut legs, free, colors) {
                    break;
                }
            }
        }
        Ok(Permissive(tiles))
    }

    /// Def. 7 in use: the colour for the one free leg of a cell whose other legs are set.
    pub fn complete<const K: usize, R: Rng>(&self, legs: [u8; K], free: usize, rng: &mut R) -> u8
    where
        T: Prototiles<K>,
    {
        self.0.complete(legs, free, rng).expect("a permissive tile set completes every cell (Def. 7)")
    }
}

/// Advances `legs` (all positions but `skip`) to the next tuple of C^(K−1); false after the last.
fn next_tuple<const K: usize>(legs: &mut [u8; K], skip: usize, colors: usize) -> bool {
    for k in (0..K).filter(|&k| k != skip) {
        if (legs[k] as usize) + 1 < colors {
            legs[k] += 1;
            return true;
        }
        legs[k] = 0;
    }
    false
}

/// An explicit prototile set, for tile sets given as a list (for example those of Example 8).
#[derive(Debug, Clone)]
pub struct TileTable<const K: usize> {
    colors: usize,
    tiles: std::collections::HashSet<[u8; K]>,
}

impl<const K: usize> TileTable<K> {
    pub fn new(colors: usize, tiles: impl IntoIterator<Item = [u8; K]>) -> TileTable<K> {
        TileTable { colors, tiles: tiles.into_iter().collect() }
    }
}

impl<const K: usize> Prototiles<K> for TileTable<K> {
    fn colors(&self) -> usize {
        self.colors
    }

    fn contains(&self, legs: [u8; K]) -> bool {
        self.tiles.contains(&legs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_table_missing_a_completion_is_not_permissive() {
        // Every (k - 1)-tuple of C^1 extends on either leg: permissive.
        let table = TileTable::new(2, [[0, 0], [0, 1], [1, 0]]);
        assert!(Permissive::check(table).is_ok());
        // Nothing extends leg 1 = 1 on leg 0: the witness says so.
        let table = TileTable::new(2, [[0, 0], [1, 0]]);
        let err = Permissive::check(table.clone()).unwrap_err();
        assert_eq!(err, NotPermissive { free: 0, legs: [0, 1] });
        assert!((0..2).all(|c| !table.contains([c, 1])));
    }

    #[test]
    fn completion_of_a_permissive_table_is_a_tile() {
        let all = (0..3u8).flat_map(|a| (0..3u8).map(move |b| [a, b])).filter(|t| t != &[2, 2]);
        let permissive = Permissive::check(TileTable::new(3, all)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for legs in [[2, 0], [0, 2], [1, 1]] {
            for free in 0..2 {
                let mut tile = legs;
                tile[free] = permissive.complete(legs, free, &mut rng);
                assert!(permissive.tiles().contains(tile));
            }
        }
    }
}

//! Boundary classes: edge-colour 4-tuples up to rotation (section 4.2).

/// One clockwise quarter turn of an edge tuple (north, east, south, west):
/// north' = west, east' = north, south' = east, west' = south.
pub fn rotate_cw(t: [u8; 4]) -> [u8; 4] {
    [t[3], t[0], t[1], t[2]]
}

/// `t` turned by `r` clockwise quarter turns.
pub fn rotate(t: [u8; 4], r: u8) -> [u8; 4] {
    (0..r % 4).fold(t, |t, _| rotate_cw(t))
}

/// Number of classes for `n` colours by Burnside's lemma: (n^4 + n^2 + 2n) / 4.
pub fn class_count(n: usize) -> usize {
    (n.pow(4) + n.pow(2) + 2 * n) / 4
}

/// The rotation classes of all `colors^4` edge tuples.
#[derive(Clone, Debug)]
pub struct BoundaryClasses {
    colors: usize,
    /// Canonical (lexicographically smallest) member of each class, in increasing order.
    reps: Vec<[u8; 4]>,
    /// For each tuple index: its class and the smallest r with `rotate(reps[class], r) == tuple`.
    of_tuple: Vec<(u16, u8)>,
}

impl BoundaryClasses {
    pub fn new(colors: usize) -> Self {
        assert!((1..=15).contains(&colors), "1 to 15 edge colours");
        let tuples: Vec<[u8; 4]> = (0..colors.pow(4)).map(|i| Self::tuple_of(colors, i)).collect();
        let canon = |t: [u8; 4]| (0..4).map(|r| rotate(t, r)).min().unwrap();
        let mut reps: Vec<[u8; 4]> = tuples.iter().map(|&t| canon(t)).collect();
        reps.sort();
        reps.dedup();
        let of_tuple = tuples
            .iter()
            .map(|&t| {
                let class = reps.binary_search(&canon(t)).unwrap();
                let r = (0..4).find(|&r| rotate(reps[class], r) == t).unwrap();
                (class as u16, r)
            })
            .collect();
        BoundaryClasses { colors, reps, of_tuple }
    }

    pub fn colors(&self) -> usize {
        self.colors
    }

    pub fn len(&self) -> usize {
        self.reps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.reps.is_empty()
    }

    /// Canonical edge tuple of a class.
    pub fn rep(&self, class: usize) -> [u8; 4] {
        self.reps[class]
    }

    /// Index of a tuple: north * n^3 + east * n^2 + south * n + west.
    pub fn index(&self, t: [u8; 4]) -> usize {
        t.iter().fold(0, |acc, &c| acc * self.colors + c as usize)
    }

    fn tuple_of(colors: usize, mut i: usize) -> [u8; 4] {
        let mut t = [0u8; 4];
        for slot in t.iter_mut().rev() {
            *slot = (i % colors) as u8;
            i /= colors;
        }
        t
    }

    /// Class of a tuple and the clockwise quarter turns that bring the class's canonical tile onto it.
    pub fn classify(&self, t: [u8; 4]) -> (usize, u8) {
        let (c, r) = self.of_tuple[self.index(t)];
        (c as usize, r)
    }

    /// `classify` by tuple index, for the inner loops of the tilers.
    pub fn classify_index(&self, i: usize) -> (usize, u8) {
        let (c, r) = self.of_tuple[i];
        (c as usize, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_counts_follow_burnside() {
        for n in 1..=5 {
            assert_eq!(BoundaryClasses::new(n).len(), class_count(n), "n = {n}");
        }
        assert_eq!(class_count(3), 24);
    }

    #[test]
    fn every_tuple_is_its_class_rep_rotated() {
        let c = BoundaryClasses::new(3);
        for i in 0..81 {
            let t = BoundaryClasses::tuple_of(3, i);
            let (class, r) = c.classify(t);
            assert_eq!(rotate(c.rep(class), r), t);
            assert_eq!(c.index(t), i);
        }
    }
}

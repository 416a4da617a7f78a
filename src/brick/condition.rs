//! Conditions on a leg (section 4): `(c)` it must be colour c, `(¬c)` it must not be c, `(*)` any
//! colour, and their inference across a brick tile (Fig. 11). All of it assumes #C ≥ 3.

use std::fmt;

use rand::{Rng, RngExt};

use super::tiles::color_other_than;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Condition {
    /// `(c)`: must match c.
    Is(u8),
    /// `(¬c)`: must not match c.
    IsNot(u8),
    /// `(*)`: any colour.
    Any,
}

use Condition::{Any, Is, IsNot};

impl Condition {
    pub fn admits(self, x: u8) -> bool {
        match self {
            Is(c) => x == c,
            IsNot(c) => x != c,
            Any => true,
        }
    }

    /// The overline of Fig. 11: the colours x for which some colour admitted here differs from x.
    /// `(a)` becomes `(¬a)`, `(¬a)` and `(*)` become `(*)`.
    pub fn negated(self) -> Condition {
        match self {
            Is(c) => IsNot(c),
            _ => Any,
        }
    }

    /// Storage in two bytes, for per-cell arrays.
    pub(crate) fn pack(self) -> u16 {
        match self {
            Is(c) => c as u16,
            IsNot(c) => 0x100 | c as u16,
            Any => 0x200,
        }
    }

    pub(crate) fn unpack(code: u16) -> Condition {
        match code >> 8 {
            0 => Is(code as u8),
            1 => IsNot(code as u8),
            _ => Any,
        }
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Is(c) => write!(f, "= {c}"),
            IsNot(c) => write!(f, "!= {c}"),
            Any => write!(f, "any"),
        }
    }
}

/// Whether two legs under conditions `f`, `g` can take the same colour.
pub fn can_equal(f: Condition, g: Condition) -> bool {
    match (f, g) {
        (Is(a), Is(b)) => a == b,
        (Is(a), IsNot(b)) | (IsNot(b), Is(a)) => a != b,
        _ => true,
    }
}

/// Whether two legs under conditions `f`, `g` can take different colours.
pub fn can_differ(f: Condition, g: Condition) -> bool {
    !matches!((f, g), (Is(a), Is(b)) if a == b)
}

/// Fig. 11: the weakest condition on leg `out` of a brick tile whose other legs carry `conds`.
/// The leg pairs with its opposite `o`; the other pair `p, q` decides whether they agree.
pub fn infer(conds: [Condition; 4], out: usize) -> Condition {
    let (o, p, q) = (conds[(out + 2) & 3], conds[(out + 1) & 3], conds[(out + 3) & 3]);
    match (can_differ(p, q), can_equal(p, q)) {
        (true, true) => Any,
        (true, false) => o,
        // p, q are forced equal: the tile runs across them, so `out` must differ from `o`.
        (false, _) => o.negated(),
    }
}

/// A random colour of `0..colors` admitted by `f` and not in `avoid`.
pub fn pick<R: Rng>(f: Condition, avoid: &[u8], colors: usize, rng: &mut R) -> Option<u8> {
    match f {
        Is(c) => (!avoid.contains(&c)).then_some(c),
        IsNot(c) if avoid.is_empty() => Some(color_other_than(colors, c, rng)),
        _ => {
            let start = rng.random_range(0..colors);
            (0..colors).map(|k| ((start + k) % colors) as u8).find(|&x| f.admits(x) && !avoid.contains(&x))
        }
    }
}

fn pick_equal<R: Rng>(f: Condition, g: Condition, colors: usize, rng: &mut R) -> Option<(u8, u8)> {
    let x = match (f, g) {
        (Is(a), _) => g.admits(a).then_some(a)?,
        (_, Is(b)) => f.admits(b).then_some(b)?,
        (IsNot(a), IsNot(b)) => pick(Any, &[a, b], colors, rng)?,
        (IsNot(a), Any) | (Any, IsNot(a)) => pick(IsNot(a), &[], colors, rng)?,
        (Any, Any) => pick(Any, &[], colors, rng)?,
    };
    Some((x, x))
}

fn pick_differ<R: Rng>(f: Condition, g: Condition, colors: usize, rng: &mut R) -> Option<(u8, u8)> {
    if let Is(a) = f {
        return Some((a, pick(g, &[a], colors, rng)?));
    }
    let y = pick(g, &[], colors, rng)?;
    Some((pick(f, &[y], colors, rng)?, y))
}

/// A brick tile whose legs meet `conds`, chosen at random; `None` if there is none.
pub fn pick_tile<R: Rng>(conds: [Condition; 4], colors: usize, rng: &mut R) -> Option<[u8; 4]> {
    let across_ew = |rng: &mut R| {
        let (e, w) = pick_equal(conds[0], conds[2], colors, rng)?;
        let (n, s) = pick_differ(conds[1], conds[3], colors, rng)?;
        Some([e, n, w, s])
    };
    let across_ns = |rng: &mut R| {
        let (e, w) = pick_differ(conds[0], conds[2], colors, rng)?;
        let (n, s) = pick_equal(conds[1], conds[3], colors, rng)?;
        Some([e, n, w, s])
    };
    if rng.random_bool(0.5) {
        across_ew(rng).or_else(|| across_ns(rng))
    } else {
        across_ns(rng).or_else(|| across_ew(rng))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brick::tiles::is_brick;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn all_conditions(colors: u8) -> Vec<Condition> {
        (0..colors).flat_map(|c| [Is(c), IsNot(c)]).chain([Any]).collect()
    }

    fn brick_tiles(colors: u8) -> impl Iterator<Item = [u8; 4]> {
        (0..256u32)
            .map(|k| [0, 1, 2, 3].map(|j| (k >> (2 * j) & 3) as u8))
            .filter(move |t| is_brick(*t) && t.iter().all(|&c| c < colors))
    }

    /// Fig. 11 exactly: the inferred condition admits x iff some tile with that leg x meets the
    /// other three conditions.
    #[test]
    fn inference_is_exact() {
        for colors in [3, 4] {
            inference_is_exact_for(colors);
        }
    }

    fn inference_is_exact_for(colors: u8) {
        let all = all_conditions(colors);
        for &a in &all {
            for &b in &all {
                for &c in &all {
                    for out in 0..4 {
                        let mut conds = [Any; 4];
                        let others = [(out + 1) & 3, (out + 2) & 3, (out + 3) & 3];
                        for (k, f) in others.iter().zip([a, b, c]) {
                            conds[*k] = f;
                        }
                        let inferred = infer(conds, out);
                        for x in 0..colors {
                            let exists = brick_tiles(colors)
                                .any(|t| t[out] == x && others.iter().all(|&k| conds[k].admits(t[k])));
                            assert_eq!(inferred.admits(x), exists, "{conds:?} out {out} x {x}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn pick_tile_finds_a_tile_iff_one_exists() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for colors in [3, 4] {
            let all = all_conditions(colors);
            for code in 0..all.len().pow(4) {
                let conds = [0, 1, 2, 3].map(|j| all[code / all.len().pow(j) % all.len()]);
                let exists = brick_tiles(colors).any(|t| (0..4).all(|k| conds[k].admits(t[k])));
                match pick_tile(conds, colors as usize, &mut rng) {
                    Some(t) => assert!(is_brick(t) && (0..4).all(|k| conds[k].admits(t[k]) && t[k] < colors)),
                    None => assert!(!exists, "{conds:?}"),
                }
            }
        }
    }

    #[test]
    fn conditions_pack_losslessly() {
        for f in all_conditions(4) {
            assert_eq!(Condition::unpack(f.pack()), f);
        }
    }
}

//! Representative combined tile sets (RCS, section 4.3): k x k tiles made of elementary RES tiles
//! whose internal unit edges all match and whose sides each carry one colour on all k unit edges
//! (24 boundary classes up to rotation, as for the RES).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::generate::{Frontier, Generated, Generator, Request, Screen, generate, is_consistent};
use super::{BoundaryClasses, TileSet};
use crate::Invalid;
use crate::matching::assign;
use crate::matching::error::{GRADIENT, MAX_K, UNIFORM, Weights};

/// Where a combined tile comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Origin {
    /// The image-independent RCS.
    Rcs,
    /// Generated for one image during tiling (section 5.2).
    Dynamic,
}

/// A k x k combined tile in its canonical orientation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CombinedTile {
    pub id: String,
    pub k: usize,
    /// Side colours (north, east, south, west): every unit edge of a side has that colour.
    pub sides: [u8; 4],
    /// Edge tuple (north, east, south, west) of every cell as laid, row-major.
    pub cells: Vec<[u8; 4]>,
    /// Interior variant of every cell's elementary tile, row-major.
    #[serde(default)]
    pub variants: Vec<u8>,
    /// Density of every cell (its elementary tile's), row-major.
    pub density: Vec<f64>,
    pub origin: Origin,
    /// The density patch it was generated for and its Eq. 1 error against it (for a tile refitted
    /// to the pieces laid with it, the mean of their patches and the mean cell error over them).
    pub patch: Vec<f64>,
    pub error: f64,
}

impl CombinedTile {
    /// Builds a tile from a colouring generated for `patch`, taking each cell's density from
    /// its elementary tile (the variant the generator chose).
    pub fn new(set: &TileSet, id: String, origin: Origin, sides: [u8; 4], patch: Vec<f64>, g: Generated) -> Self {
        let k = (patch.len() as f64).sqrt().round() as usize;
        let density = g
            .cells
            .iter()
            .zip(&g.variants)
            .map(|(&t, &v)| set.tuple_densities(set.classes.index(t))[v as usize])
            .collect();
        CombinedTile { id, k, sides, cells: g.cells, variants: g.variants, density, origin, patch, error: g.error }
    }

    /// Checks that the tile is a valid Wang tile made of RES tiles: internal edges match, the
    /// boundary carries the sides, and each density is its elementary tile's.
    pub fn check(&self, set: &TileSet) -> Result<(), Invalid> {
        let k = self.k;
        if !(2..=MAX_K).contains(&k) {
            return Err(format!("{}: size {k} is not 2 to {MAX_K}", self.id).into());
        }
        if self.cells.len() != k * k || self.density.len() != k * k || self.variants.len() != k * k {
            return Err(format!("{}: {} cells for a {k} x {k} tile", self.id, self.cells.len()).into());
        }
        if self.patch.len() != k * k || !self.patch.iter().all(|d| (0.0..=1.0).contains(d)) {
            return Err(format!("{}: patch must be {} densities in [0, 1]", self.id, k * k).into());
        }
        if !(self.error.is_finite() && self.error >= 0.0) {
            return Err(format!("{}: error {} must be a finite number, at least 0", self.id, self.error).into());
        }
        if self.cells.iter().flatten().chain(&self.sides).any(|&c| c as usize >= set.colors()) {
            return Err(format!("{}: edge colour out of range", self.id).into());
        }
        if !is_consistent(&self.cells, k, self.sides) {
            return Err(format!("{}: internal edges do not match", self.id).into());
        }
        for (c, (&t, &v)) in self.cells.iter().zip(&self.variants).enumerate() {
            let Some(&d) = set.tuple_densities(set.classes.index(t)).get(v as usize) else {
                return Err(format!("{}: cell {c} has variant {v} of {}", self.id, set.variants()).into());
            };
            if (self.density[c] - d).abs() > 1e-9 {
                return Err(format!("{}: cell {c} density is not its elementary tile's", self.id).into());
            }
        }
        Ok(())
    }
}

/// The representative density patches of section 4.3.2 for side k: 8 uniform densities
/// 0.15, 0.25, ..., 0.85, and (for k = 4) 8 linear ramps, 4 horizontal and 4 diagonal, with
/// means 0.35 and 0.65 and spans 0.2 and 0.4 (rotations of a tile cover the other directions).
pub fn representative_patches(k: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let uniform = (0..8).map(|i| vec![0.15 + 0.1 * i as f64; k * k]).collect();
    let mut ramps = Vec::new();
    if k >= 4 {
        for diagonal in [false, true] {
            for (mean, span) in [(0.35, 0.2), (0.35, 0.4), (0.65, 0.2), (0.65, 0.4)] {
                let patch = (0..k * k)
                    .map(|c| {
                        let (i, j) = ((c / k) as f64, (c % k) as f64);
                        let t = if diagonal { (i + j) / (2.0 * (k - 1) as f64) } else { j / (k - 1) as f64 };
                        mean + span * (t - 0.5)
                    })
                    .collect();
                ramps.push(patch);
            }
        }
    }
    (uniform, ramps)
}

/// How often each of the 8 patches is replicated to give 24 slots (section 4.3.3): thick-edged
/// boundaries are the majority, and thick edges on light tiles streak, so the light patches get
/// fewer copies.
pub const REPLICATION: [usize; 8] = [2, 2, 2, 4, 4, 4, 3, 3];

/// One patch index per class slot: the 8 patches replicated in the proportions of
/// [`REPLICATION`] (exactly those counts for the 24 classes of 3 colours).
pub fn replicated_slots(classes: usize) -> Vec<usize> {
    let total: usize = REPLICATION.iter().sum();
    let mut counts: Vec<usize> = REPLICATION.iter().map(|&r| r * classes / total).collect();
    // Largest remainders first, lower patch index on ties.
    let mut order: Vec<usize> = (0..8).collect();
    order.sort_by_key(|&p| (std::cmp::Reverse(REPLICATION[p] * classes % total), p));
    let missing = classes - counts.iter().sum::<usize>();
    order.iter().take(missing).for_each(|&p| counts[p] += 1);
    counts.iter().enumerate().flat_map(|(p, &n)| std::iter::repeat_n(p, n)).collect()
}

/// Density patches of side k to match to the boundary classes (section 4.3.3).
pub struct PatchSet<'a> {
    pub k: usize,
    pub patches: &'a [Vec<f64>],
    /// The weight set of each patch.
    pub weights: &'a [Weights],
    /// One patch index per slot (patches replicated; fewer slots than classes leave classes out).
    pub slots: &'a [usize],
}

/// How [`match_patches`] prices a (boundary class, patch) pair for the assignment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ClassMatch {
    /// Every pair's tile generated, the assignment on their Eq. 1 errors (section 4.3.3).
    #[default]
    Generated,
    /// Every pair screened by the Eq. 1 error of its least-sum colouring ([`Screen`]: one path
    /// search, no refinement), the assignment on those, and only the assigned pairs' tiles
    /// generated: for the 24 x 8 pairs of a round of dynamic 4 x 4 tiles about half the time
    /// (8 tiles generated, not 192), and the tiles differ where the screen ranks two classes of a
    /// patch otherwise than their tiles would.
    Screened,
}

/// Generates, for every boundary class and every patch, a tile (or screens the pair, see
/// [`ClassMatch`]); then assigns the slots to classes by the Hungarian algorithm on the Eq. 1
/// errors. Returns one tile per class that got a slot (every class when there are at least as many
/// slots as classes); `ids` names the tiles by class.
pub fn match_patches(
    set: &TileSet,
    job: &PatchSet,
    (generator, class_match): (Generator, ClassMatch),
    seed: u64,
    origin: Origin,
    ids: impl Fn(usize) -> String,
) -> Vec<CombinedTile> {
    let PatchSet { k, patches, weights, slots } = *job;
    let classes: &BoundaryClasses = &set.classes;
    let jobs: Vec<(usize, usize)> = (0..classes.len()).flat_map(|c| (0..patches.len()).map(move |p| (c, p))).collect();
    let request = |c: usize, p: usize| Request { k, sides: classes.rep(c), patch: &patches[p], weights: weights[p] };
    // Per job (class-major): its tile when generated now, and the error the assignment sees.
    let (mut generated, errors): (Vec<Option<Generated>>, Vec<f64>) = match class_match {
        ClassMatch::Generated => jobs
            .par_iter()
            .map(|&(c, p)| {
                let g = generate(set, &request(c, p), generator, seed);
                let e = g.error;
                (Some(g), e)
            })
            .unzip(),
        ClassMatch::Screened => {
            let screens: Vec<Screen> =
                patches.par_iter().zip(weights).map(|(patch, &w)| Screen::new(set, k, patch, w)).collect();
            let frontiers: Vec<Frontier> =
                (0..classes.len()).into_par_iter().map(|c| Frontier::new(set, k, classes.rep(c))).collect();
            let errors = jobs.par_iter().map(|&(c, p)| screens[p].error(&frontiers[c])).collect();
            (vec![None; jobs.len()], errors)
        }
    };
    // Rows: classes; columns: slots (padded with zero-cost dummies when there are fewer slots).
    let n = classes.len().max(slots.len());
    let costs: Vec<Vec<f64>> = (0..n)
        .map(|c| {
            (0..n)
                .map(|s| if c < classes.len() && s < slots.len() { errors[c * patches.len() + slots[s]] } else { 0.0 })
                .collect()
        })
        .collect();
    let assignment = assign(&costs);
    let chosen: Vec<(usize, usize)> =
        (0..classes.len()).filter(|&c| assignment[c] < slots.len()).map(|c| (c, slots[assignment[c]])).collect();
    let kept: Vec<Option<Generated>> = chosen.iter().map(|&(c, p)| generated[c * patches.len() + p].take()).collect();
    let tiles: Vec<Generated> = chosen
        .par_iter()
        .zip(kept)
        .map(|(&(c, p), g)| g.unwrap_or_else(|| generate(set, &request(c, p), generator, seed)))
        .collect();
    chosen
        .iter()
        .zip(tiles)
        .map(|(&(c, p), g)| CombinedTile::new(set, ids(c), origin, classes.rep(c), patches[p].clone(), g))
        .collect()
}

/// The k-RCS: 24 tiles for the uniform patches (uniform weight set) and, for k >= 4, 24 for the
/// gradient patches (gradient weight set).
pub fn build_rcs(set: &TileSet, k: usize, generator: Generator, seed: u64) -> Vec<CombinedTile> {
    let (uniform, ramps) = representative_patches(k);
    let classes = set.classes.len();
    let slots = replicated_slots(classes);
    let mut tiles = match_patches(
        set,
        &PatchSet { k, patches: &uniform, weights: &[UNIFORM; 8], slots: &slots },
        (generator, ClassMatch::Generated),
        seed,
        Origin::Rcs,
        |c| format!("rcs{k}-{c:02}"),
    );
    if !ramps.is_empty() {
        tiles.extend(match_patches(
            set,
            &PatchSet { k, patches: &ramps, weights: &[GRADIENT; 8], slots: &slots },
            (generator, ClassMatch::Generated),
            seed,
            Origin::Rcs,
            |c| format!("rcs{k}-{:02}", classes + c),
        ));
    }
    tiles
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tileset::TileSetParams;

    /// A screened match gives each of three patches to a distinct class, the assignment of least
    /// total screen error (brute force over every injective assignment), each tile the one the
    /// generator makes for its pair; the generated match's tiles are the generator's too, under
    /// the assignment of least total generated error.
    #[test]
    fn a_match_takes_the_least_assignment_and_generates_its_pairs() {
        let set = TileSet::build(TileSetParams::default()).unwrap();
        let k = 4;
        let patches: Vec<Vec<f64>> =
            (0..3).map(|p| (0..k * k).map(|j| 0.2 + 0.6 * ((j * 7 + 11 * p) % 9) as f64 / 8.0).collect()).collect();
        let weights = [GRADIENT, UNIFORM, GRADIENT];
        let job = PatchSet { k, patches: &patches, weights: &weights, slots: &[0, 1, 2] };
        let classes = set.classes.len();
        for class_match in [ClassMatch::Screened, ClassMatch::Generated] {
            let cost = |c: usize, p: usize| match class_match {
                ClassMatch::Screened => {
                    Screen::new(&set, k, &patches[p], weights[p]).error(&Frontier::new(&set, k, set.classes.rep(c)))
                }
                ClassMatch::Generated => {
                    let req = Request { k, sides: set.classes.rep(c), patch: &patches[p], weights: weights[p] };
                    generate(&set, &req, Generator::Exact, 0).error
                }
            };
            let costs: Vec<Vec<f64>> = (0..classes).map(|c| (0..3).map(|p| cost(c, p)).collect()).collect();
            let mut least = f64::INFINITY;
            for a in 0..classes {
                for b in (0..classes).filter(|&b| b != a) {
                    for c in (0..classes).filter(|&c| c != a && c != b) {
                        least = least.min(costs[a][0] + costs[b][1] + costs[c][2]);
                    }
                }
            }
            let tiles =
                match_patches(&set, &job, (Generator::Exact, class_match), 0, Origin::Dynamic, |c| format!("t{c}"));
            assert_eq!(tiles.len(), 3, "{class_match:?}");
            let (mut total, mut given) = (0.0, Vec::new());
            for t in &tiles {
                let c: usize = t.id[1..].parse().unwrap();
                let p = patches.iter().position(|q| *q == t.patch).unwrap();
                let req = Request { k, sides: set.classes.rep(c), patch: &patches[p], weights: weights[p] };
                let g = generate(&set, &req, Generator::Exact, 0);
                assert_eq!((&t.cells, &t.variants, t.error), (&g.cells, &g.variants, g.error), "{class_match:?}");
                assert_eq!(t.sides, set.classes.rep(c));
                t.check(&set).unwrap();
                total += costs[c][p];
                given.push(p);
            }
            given.sort_unstable();
            assert_eq!(given, [0, 1, 2], "{class_match:?}: every patch once");
            assert!((total - least).abs() < 1e-9, "{class_match:?}: {total} against the least {least}");
        }
    }
}

//! The paper's k x k generation (section 4.3.4): density-first fill, then repeated replacement of
//! tiles with mismatched edges by elementary tiles with fewer mismatches whose density error is
//! under a threshold (0.05, raised by 0.05 whenever a round replaces nothing), until every edge
//! matches; 50 restarts from different initial states, keeping the least Eq. 1 error.

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Problem;
use crate::matching::error::LEVELS;

const RESTARTS: usize = 50;
const THRESHOLD_STEP: f64 = 0.05;
/// Initial states choose among the tuples this close to the best density (restart 0 takes the best).
const INITIAL_SPREAD: f64 = 0.02;

/// The colour each edge of cell (i, j) must match: the side colour on the boundary, else the
/// neighbour's facing edge.
fn wanted(p: &Problem, cells: &[[u8; 4]], i: usize, j: usize) -> [u8; 4] {
    let k = p.k;
    let b = p.boundary(i, j);
    [
        b[0].unwrap_or_else(|| cells[(i.wrapping_sub(1)) * k + j][2]),
        b[1].unwrap_or_else(|| cells[i * k + j + 1][3]),
        b[2].unwrap_or_else(|| cells[(i + 1) * k + j][0]),
        b[3].unwrap_or_else(|| cells[i * k + j - 1][1]),
    ]
}

fn mismatches(t: [u8; 4], want: [u8; 4]) -> usize {
    (0..4).filter(|&d| t[d] != want[d]).count()
}

pub fn generate(p: &Problem, seed: u64) -> Vec<[u8; 4]> {
    let k = p.k;
    let tuples: Vec<[u8; 4]> = (0..p.n.pow(4))
        .map(|mut i| {
            let mut t = [0u8; 4];
            for slot in t.iter_mut().rev() {
                *slot = (i % p.n) as u8;
                i /= p.n;
            }
            t
        })
        .collect();
    let derr = |cell: usize, t: [u8; 4]| p.cell_error(cell, p.index(t)) as f64 / LEVELS as f64;
    let sides_key = p.sides.iter().fold(k as u64, |acc, &c| acc * 7 + c as u64);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ sides_key.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut best: Option<(u32, Vec<[u8; 4]>)> = None;
    for restart in 0..RESTARTS {
        let mut cells: Vec<[u8; 4]> = (0..k * k)
            .map(|cell| {
                let least = tuples.iter().map(|&t| derr(cell, t)).fold(f64::INFINITY, f64::min);
                let spread = if restart == 0 { 1e-12 } else { INITIAL_SPREAD };
                let near: Vec<[u8; 4]> = tuples.iter().copied().filter(|&t| derr(cell, t) <= least + spread).collect();
                near[rng.random_range(0..near.len())]
            })
            .collect();
        let mut threshold = THRESHOLD_STEP;
        loop {
            let mut open: Vec<usize> =
                (0..k * k).filter(|&c| mismatches(cells[c], wanted(p, &cells, c / k, c % k)) > 0).collect();
            if open.is_empty() {
                break;
            }
            open.shuffle(&mut rng);
            let mut replaced = false;
            for c in open {
                let want = wanted(p, &cells, c / k, c % k);
                let now = mismatches(cells[c], want);
                let better =
                    tuples.iter().copied().filter(|&t| mismatches(t, want) < now && derr(c, t) < threshold).min_by(
                        |&a, &b| mismatches(a, want).cmp(&mismatches(b, want)).then(derr(c, a).total_cmp(&derr(c, b))),
                    );
                if let Some(t) = better {
                    cells[c] = t;
                    replaced = true;
                }
            }
            if !replaced {
                threshold += THRESHOLD_STEP;
            }
        }
        let e = p.error(&cells);
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, cells));
        }
    }
    best.expect("at least one restart").1
}

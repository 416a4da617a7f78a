//! Dynamic multi-scale tile generation (section 5.2): new k x k tiles for the superpixels a level
//! could not tile with its RCS.
//!
//! Each cell gets a directional vector, the sum over its 8 neighbours of the density difference
//! times the unit direction to the neighbour; a superpixel's vector is the mean over its cells.
//! The superpixels are clustered by (vector, mean density) with k-means (k-means++ start from a
//! seeded generator), each cluster's mean patch is its proxy, and the proxies are matched to the
//! boundary classes by the Hungarian algorithm through the k x k tile generator.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::density::DensityMap;
use crate::matching::error::{GRADIENT, UNIFORM, gradients, is_uniform, quantise};
use crate::tileset::generate::Generator;
use crate::tileset::{ClassMatch, CombinedTile, Origin, PatchSet, TileSet, match_patches};

const KMEANS_ITERATIONS: usize = 30;

pub struct DynamicParams {
    /// Clusters (new tile types) at most.
    pub groups: usize,
    pub generator: Generator,
    /// How the proxies are matched to the boundary classes.
    pub class_match: ClassMatch,
    pub seed: u64,
    /// Mean gradient magnitude up to which a proxy counts as uniform (weight set choice).
    pub gradient_threshold: f64,
}

/// (mean directional vector x, y, mean density) of the superpixel at (i, j).
fn feature(map: &DensityMap, k: usize, i: usize, j: usize) -> [f64; 3] {
    let (mut vx, mut vy, mut mean) = (0.0, 0.0, 0.0);
    for y in j * k..(j + 1) * k {
        for x in i * k..(i + 1) * k {
            let d = map.at(x, y) as f64;
            mean += d;
            for (dx, dy) in [(-1i64, -1i64), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= map.cols as i64 || ny >= map.rows as i64 {
                    continue;
                }
                let diff = map.at(nx as usize, ny as usize) as f64 - d;
                let len = ((dx * dx + dy * dy) as f64).sqrt();
                vx += diff * dx as f64 / len;
                vy += diff * dy as f64 / len;
            }
        }
    }
    let n = (k * k) as f64;
    [vx / n, vy / n, mean / n]
}

fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|d| (a[d] - b[d]).powi(2)).sum()
}

/// k-means with a k-means++ start; returns each point's cluster.
pub fn kmeans(points: &[[f64; 3]], groups: usize, seed: u64) -> Vec<usize> {
    lloyd(points, kmeans_pp(points, groups, seed))
}

/// The k-means++ start: a seeded random point, then up to `groups` in all, each drawn with
/// probability proportional to its squared distance from the nearest one drawn.
fn kmeans_pp(points: &[[f64; 3]], groups: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut centres = vec![points[rng.random_range(0..points.len())]];
    while centres.len() < groups {
        let d: Vec<f64> =
            points.par_iter().map(|p| centres.iter().map(|c| dist2(p, c)).fold(f64::INFINITY, f64::min)).collect();
        let total: f64 = d.iter().sum();
        if total <= 0.0 {
            break;
        }
        let mut pick = rng.random::<f64>() * total;
        let idx = d.iter().position(|&w| {
            pick -= w;
            pick <= 0.0
        });
        centres.push(points[idx.unwrap_or(points.len() - 1)]);
    }
    centres
}

/// Lloyd's iterations from `centres`: each point to its nearest centre, each centre to its
/// members' mean, until nothing moves (at most [`KMEANS_ITERATIONS`]).
fn lloyd(points: &[[f64; 3]], mut centres: Vec<[f64; 3]>) -> Vec<usize> {
    let mut assign = vec![0; points.len()];
    for _ in 0..KMEANS_ITERATIONS {
        // The nearest centre, the lowest index on ties.
        let next: Vec<usize> = points
            .par_iter()
            .map(|p| {
                let mut best = (0, dist2(p, &centres[0]));
                for (c, centre) in centres.iter().enumerate().skip(1) {
                    let d = dist2(p, centre);
                    if d < best.1 {
                        best = (c, d);
                    }
                }
                best.0
            })
            .collect();
        let changed = next != assign;
        assign = next;
        // Each centre the mean of its members, summed in point order (from -0.0, as `Sum` does).
        let mut sums = vec![([-0.0f64; 3], 0usize); centres.len()];
        for (p, &c) in points.iter().zip(&assign) {
            (0..3).for_each(|d| sums[c].0[d] += p[d]);
            sums[c].1 += 1;
        }
        for (centre, (sum, members)) in centres.iter_mut().zip(sums) {
            if members > 0 {
                *centre = sum.map(|s| s / members as f64);
            }
        }
        if !changed {
            break;
        }
    }
    assign
}

/// New k x k tiles (origin "dynamic") for the untiled superpixels `left`.
pub fn generate_dynamic(
    set: &TileSet,
    map: &DensityMap,
    k: usize,
    left: &[(usize, usize)],
    p: &DynamicParams,
) -> Vec<CombinedTile> {
    let groups = p.groups.min(left.len()).min(set.classes.len());
    if groups == 0 {
        return Vec::new();
    }
    // Raster order, so that the clusters do not depend on the order a level visited them in.
    let mut left = left.to_vec();
    left.sort_by_key(|&(i, j)| (j, i));
    let points: Vec<[f64; 3]> = left.par_iter().map(|&(i, j)| feature(map, k, i, j)).collect();
    let assign = kmeans(&points, groups, p.seed);
    let mut proxies = vec![vec![0.0; k * k]; groups];
    let mut counts = vec![0usize; groups];
    for (&(i, j), &g) in left.iter().zip(&assign) {
        counts[g] += 1;
        for (c, v) in proxies[g].iter_mut().enumerate() {
            *v += map.at(i * k + c % k, j * k + c / k) as f64;
        }
    }
    let (proxies, counts): (Vec<Vec<f64>>, Vec<usize>) =
        proxies.into_iter().zip(counts).filter(|(_, n)| *n > 0).unzip();
    let proxies: Vec<Vec<f64>> =
        proxies.into_iter().zip(&counts).map(|(p, &n)| p.iter().map(|v| v / n as f64).collect()).collect();
    let weights: Vec<_> = proxies
        .iter()
        .map(|patch| {
            let q: Vec<u16> = patch.iter().map(|&d| quantise(d as f32)).collect();
            if is_uniform(&gradients(&q, k), k, p.gradient_threshold) { UNIFORM } else { GRADIENT }
        })
        .collect();
    let slots: Vec<usize> = (0..proxies.len()).collect();
    match_patches(
        set,
        &PatchSet { k, patches: &proxies, weights: &weights, slots: &slots },
        (p.generator, p.class_match),
        p.seed,
        Origin::Dynamic,
        |c| format!("dyn{k}-{c:02}"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lloyd's iterations written out plainly: each point to its nearest centre (lowest index on
    /// ties), each centre to its members' mean (one sum per centre and coordinate), until nothing
    /// moves.
    fn plain_lloyd(points: &[[f64; 3]], mut centres: Vec<[f64; 3]>) -> Vec<usize> {
        let mut assign = vec![0; points.len()];
        for _ in 0..KMEANS_ITERATIONS {
            let next: Vec<usize> = points
                .iter()
                .map(|p| {
                    (0..centres.len()).fold(0, |b, c| if dist2(p, &centres[c]) < dist2(p, &centres[b]) { c } else { b })
                })
                .collect();
            let changed = next != assign;
            assign = next;
            for (c, centre) in centres.iter_mut().enumerate() {
                let members: Vec<&[f64; 3]> =
                    points.iter().zip(&assign).filter(|(_, a)| **a == c).map(|(p, _)| p).collect();
                if !members.is_empty() {
                    *centre = [0, 1, 2].map(|d| members.iter().map(|m| m[d]).sum::<f64>() / members.len() as f64);
                }
            }
            if !changed {
                break;
            }
        }
        assign
    }

    proptest::proptest! {
        /// The clustering is Lloyd's, exactly: the same clusters as the plain iterations, on
        /// random points with repeated coordinates (ties) and empty clusters.
        #[test]
        fn kmeans_is_lloyds_iterations(
            coords in proptest::collection::vec(0u8..6, 3..120),
            groups in 1usize..9,
            seed in 0u64..1000,
        ) {
            let points: Vec<[f64; 3]> =
                coords.chunks_exact(3).map(|c| [0, 1, 2].map(|d| c[d] as f64 * 0.1 - 0.2)).collect();
            proptest::prop_assume!(!points.is_empty());
            let start = kmeans_pp(&points, groups, seed);
            proptest::prop_assert_eq!(kmeans(&points, groups, seed), plain_lloyd(&points, start));
        }
    }
}

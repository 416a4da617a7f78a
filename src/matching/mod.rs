//! Optimal matching (Kuhn-Munkres, sections 4.2 and 4.3.3), the matching error (Eq. 1-4) and the
//! ranking of candidate tiles against superpixels.

pub mod error;
mod scorer;

pub use scorer::{Candidates, CpuScorer, NONE, QuantisedMap, Ranking, ScoreParams, Scorer, insert_ranked};

use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;

/// Weights are compared as integers in units of 1e-9 so that the assignment is exact and
/// deterministic whatever the platform's floating-point rounding.
const WEIGHT_SCALE: f64 = 1e9;

/// Minimum-weight perfect matching of a square cost matrix: `result[row] = column`.
/// `costs` must be square with finite entries.
pub fn assign(costs: &[Vec<f64>]) -> Vec<usize> {
    let n = costs.len();
    assert!(costs.iter().all(|r| r.len() == n), "assignment needs a square cost matrix");
    if n == 0 {
        return Vec::new();
    }
    let weights = Matrix::from_fn(n, n, |(i, j)| {
        let c = costs[i][j];
        assert!(c.is_finite(), "assignment cost must be finite");
        (c * WEIGHT_SCALE).round() as i64
    });
    kuhn_munkres_min(&weights).1
}

/// Total cost of an assignment.
pub fn assignment_cost(costs: &[Vec<f64>], assignment: &[usize]) -> f64 {
    assignment.iter().enumerate().map(|(i, &j)| costs[i][j]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every permutation, by Heap's algorithm.
    fn brute_force(costs: &[Vec<f64>]) -> f64 {
        let n = costs.len();
        let mut perm: Vec<usize> = (0..n).collect();
        let mut best = assignment_cost(costs, &perm);
        let mut c = vec![0; n];
        let mut i = 0;
        while i < n {
            if c[i] < i {
                if i % 2 == 0 {
                    perm.swap(0, i)
                } else {
                    perm.swap(c[i], i)
                }
                best = best.min(assignment_cost(costs, &perm));
                c[i] += 1;
                i = 0;
            } else {
                c[i] = 0;
                i += 1;
            }
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn hungarian_is_optimal_against_brute_force(
            n in 1usize..=7,
            seed in proptest::collection::vec(0.0f64..1.0, 49),
        ) {
            let costs: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| seed[i * 7 + j]).collect()).collect();
            let a = assign(&costs);
            let mut seen = a.clone();
            seen.sort();
            prop_assert_eq!(seen, (0..n).collect::<Vec<_>>());
            prop_assert!((assignment_cost(&costs, &a) - brute_force(&costs)).abs() < 1e-6);
        }
    }
}

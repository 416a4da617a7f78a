//! A memoising [`Scorer`]: the ranking of candidates (Eq. 1 for every superpixel) depends on the
//! quantised map, the candidates and the scoring parameters, never on psi, so a psi change
//! re-ranks nothing and the hierarchical tiling only redoes its cheap placement passes.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Mutex;

use crate::matching::{Candidates, QuantisedMap, Ranking, ScoreParams, Scorer};

/// Rankings kept; the oldest is dropped past this (a tiling asks for a few per level).
const CAPACITY: usize = 64;

/// Wraps a scorer and remembers its rankings by a fingerprint of the inputs.
pub struct CachingScorer {
    inner: Box<dyn Scorer>,
    memo: Mutex<Memo>,
}

#[derive(Default)]
struct Memo {
    rankings: HashMap<u64, Ranking>,
    /// Keys in insertion order, for eviction.
    order: Vec<u64>,
    hits: u64,
    misses: u64,
}

/// A 64-bit fingerprint of everything a ranking depends on: the superpixels ranked too, when
/// only some are.
fn fingerprint(map: &QuantisedMap, cands: &Candidates, params: &ScoreParams, at: Option<&[(usize, usize)]>) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (map.cols, map.rows, &map.q).hash(&mut h);
    (cands.k, &cands.density).hash(&mut h);
    (params.gradient_threshold.to_bits(), params.keep).hash(&mut h);
    at.hash(&mut h);
    h.finish()
}

impl CachingScorer {
    pub fn new(inner: Box<dyn Scorer>) -> Self {
        CachingScorer { inner, memo: Mutex::default() }
    }

    /// (hits, misses) so far.
    pub fn counts(&self) -> (u64, u64) {
        let m = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        (m.hits, m.misses)
    }

    /// The ranking remembered under `key`, or the one `rank` makes, remembered from now on.
    fn remembered(&self, key: u64, rank: impl FnOnce() -> Ranking) -> Ranking {
        {
            let mut m = self.memo.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(r) = m.rankings.get(&key).cloned() {
                m.hits += 1;
                return r;
            }
            m.misses += 1;
        }
        let ranking = rank();
        let mut m = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        if m.rankings.insert(key, ranking.clone()).is_none() {
            m.order.push(key);
            if m.order.len() > CAPACITY {
                let old = m.order.remove(0);
                m.rankings.remove(&old);
            }
        }
        ranking
    }
}

impl Scorer for CachingScorer {
    fn name(&self) -> String {
        format!("{} (rankings cached)", self.inner.name())
    }

    fn rank(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams) -> Ranking {
        self.remembered(fingerprint(map, cands, params, None), || self.inner.rank(map, cands, params))
    }

    fn rank_at(&self, map: &QuantisedMap, cands: &Candidates, params: &ScoreParams, at: &[(usize, usize)]) -> Ranking {
        self.remembered(fingerprint(map, cands, params, Some(at)), || self.inner.rank_at(map, cands, params, at))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::DensityMap;
    use crate::matching::CpuScorer;

    #[test]
    fn cached_rankings_equal_the_inner_scorer() {
        let density: Vec<f32> = (0..64).map(|i| 0.1 + 0.8 * (i % 7) as f32 / 7.0).collect();
        let map = QuantisedMap::new(&DensityMap::new(8, 8, density));
        let cands = Candidates { k: 2, density: (0..40).map(|i| (i * 97 % 4096) as u16).collect() };
        let params = ScoreParams::default();
        let cache = CachingScorer::new(Box::new(CpuScorer));
        let first = cache.rank(&map, &cands, &params);
        let second = cache.rank(&map, &cands, &params);
        assert_eq!(first, CpuScorer.rank(&map, &cands, &params));
        assert_eq!(first, second);
        assert_eq!(cache.counts(), (1, 1));
    }

    /// A ranking of some superpixels is remembered under them: the same ones hit, others (or
    /// all of them) are ranked anew.
    #[test]
    fn rankings_of_some_superpixels_are_remembered_by_them() {
        let density: Vec<f32> = (0..64).map(|i| 0.1 + 0.8 * (i % 7) as f32 / 7.0).collect();
        let map = QuantisedMap::new(&DensityMap::new(8, 8, density));
        let cands = Candidates { k: 2, density: (0..40).map(|i| (i * 97 % 4096) as u16).collect() };
        let params = ScoreParams::default();
        let cache = CachingScorer::new(Box::new(CpuScorer));
        let (a, b) = ([(0, 0), (3, 1)], [(1, 2)]);
        assert_eq!(cache.rank_at(&map, &cands, &params, &a), CpuScorer.rank_at(&map, &cands, &params, &a));
        assert_eq!(cache.rank_at(&map, &cands, &params, &b), CpuScorer.rank_at(&map, &cands, &params, &b));
        assert_eq!(cache.rank(&map, &cands, &params), CpuScorer.rank(&map, &cands, &params));
        assert_eq!(cache.rank_at(&map, &cands, &params, &a), CpuScorer.rank_at(&map, &cands, &params, &a));
        assert_eq!(cache.counts(), (1, 3));
    }
}

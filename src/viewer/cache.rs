//! A memoising [`Scorer`]: the ranking of candidates (Eq. 1 for every superpixel) depends on the
//! quantised map, the candidates and the scoring parameters, never on psi, so a psi change
//! re-ranks nothing and the hierarchical tiling only redoes its cheap placement passes.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Mutex;

use crate::matching::{Candidates, QuantisedMap, Ranking, ScoreParams, Scorer};

/// Rankings kept at most (a tiling asks for a few per level).
const CAPACITY: usize = 64;

/// Bytes of rankings kept at most: at 1000 x 1000 cells one 2x2 ranking takes 32 MiB.
const MAX_BYTES: usize = 256 << 20;

/// Wraps a scorer and remembers its rankings by a fingerprint of the inputs; past
/// [`CAPACITY`] rankings or [`MAX_BYTES`], the least recently used go.
pub struct CachingScorer {
    inner: Box<dyn Scorer>,
    memo: Mutex<Memo>,
    limits: (usize, usize),
}

#[derive(Default)]
struct Memo {
    rankings: HashMap<u64, Ranking>,
    /// Keys from the least to the most recently used, for eviction.
    order: Vec<u64>,
    bytes: usize,
    hits: u64,
    misses: u64,
}

/// The bytes a ranking holds.
fn bytes_of(r: &Ranking) -> usize {
    r.entries.len() * size_of::<(u32, u32)>()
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
        Self::with_limits(inner, CAPACITY, MAX_BYTES)
    }

    /// A cache of at most `rankings` rankings and `bytes` bytes of them.
    fn with_limits(inner: Box<dyn Scorer>, rankings: usize, bytes: usize) -> Self {
        CachingScorer { inner, memo: Mutex::default(), limits: (rankings, bytes) }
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
                m.order.retain(|&k| k != key);
                m.order.push(key);
                return r;
            }
            m.misses += 1;
        }
        let ranking = rank();
        let mut m = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        if m.rankings.insert(key, ranking.clone()).is_none() {
            m.order.push(key);
            m.bytes += bytes_of(&ranking);
            let (most, most_bytes) = self.limits;
            while m.order.len() > most || (m.bytes > most_bytes && m.order.len() > 1) {
                let old = m.order.remove(0);
                if let Some(r) = m.rankings.remove(&old) {
                    m.bytes -= bytes_of(&r);
                }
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

    /// An 8 x 8 map and 40 candidates of side 2.
    fn fixture() -> (QuantisedMap, Candidates, ScoreParams) {
        let density: Vec<f32> = (0..64).map(|i| 0.1 + 0.8 * (i % 7) as f32 / 7.0).collect();
        let map = QuantisedMap::new(&DensityMap::new(8, 8, density));
        let cands = Candidates { k: 2, density: (0..40).map(|i| (i * 97 % 4096) as u16).collect() };
        (map, cands, ScoreParams::default())
    }

    #[test]
    fn cached_rankings_equal_the_inner_scorer() {
        let (map, cands, params) = fixture();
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
        let (map, cands, params) = fixture();
        let cache = CachingScorer::new(Box::new(CpuScorer));
        let (a, b) = ([(0, 0), (3, 1)], [(1, 2)]);
        assert_eq!(cache.rank_at(&map, &cands, &params, &a), CpuScorer.rank_at(&map, &cands, &params, &a));
        assert_eq!(cache.rank_at(&map, &cands, &params, &b), CpuScorer.rank_at(&map, &cands, &params, &b));
        assert_eq!(cache.rank(&map, &cands, &params), CpuScorer.rank(&map, &cands, &params));
        assert_eq!(cache.rank_at(&map, &cands, &params, &a), CpuScorer.rank_at(&map, &cands, &params, &a));
        assert_eq!(cache.counts(), (1, 3));
    }

    /// Past its limits the cache drops the least recently used ranking, by count and by bytes.
    #[test]
    fn the_least_recently_used_ranking_goes_first() {
        let (map, cands, params) = fixture();
        let [a, b, c] = [[(0, 0)], [(1, 1)], [(2, 2)]];
        let bytes = bytes_of(&CpuScorer.rank(&map, &cands, &params));
        for cache in [
            CachingScorer::with_limits(Box::new(CpuScorer), 2, usize::MAX),
            CachingScorer::with_limits(Box::new(CpuScorer), 64, 2 * bytes),
        ] {
            cache.rank_at(&map, &cands, &params, &a);
            cache.rank_at(&map, &cands, &params, &b);
            cache.rank_at(&map, &cands, &params, &a); // a hit: b is now the least recently used
            cache.rank_at(&map, &cands, &params, &c); // b goes
            assert_eq!(cache.counts(), (1, 3));
            cache.rank_at(&map, &cands, &params, &a);
            assert_eq!(cache.counts(), (2, 3), "a stays");
            cache.rank_at(&map, &cands, &params, &b);
            assert_eq!(cache.counts(), (2, 4), "b went");
        }
    }
}

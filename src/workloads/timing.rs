//! Timing a prepared workload (warm-up, then repetitions: median and spread) and the host's copy
//! bandwidth, the bound the limit column divides by on the CPU.

use std::hint::black_box;
use std::time::Instant;

use serde::Serialize;

use super::Prepared;
use crate::Error;

/// The seconds of the timed runs of one workload.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    pub runs: usize,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
}

impl Timing {
    /// (max - min) / median: how much the runs disagree.
    pub fn spread(&self) -> f64 {
        (self.max_s - self.min_s) / self.median_s.max(f64::MIN_POSITIVE)
    }
}

/// Runs `p` once to warm up, then as `plan` asks given the warm-up's seconds: whether the warm-up
/// counts as a timed run (a run of many seconds is its own warm-up) and how many timed runs follow
/// it; at least one run is timed. `progress` is told after each run.
pub fn measure(
    p: &mut Prepared,
    plan: impl FnOnce(f64) -> (bool, usize),
    progress: &mut dyn FnMut(),
) -> Result<Timing, Error> {
    let start = Instant::now();
    p.run()?;
    let first = start.elapsed().as_secs_f64();
    progress();
    let (counts, more) = plan(first);
    let mut times = if counts { vec![first] } else { Vec::new() };
    for _ in 0..more.max(usize::from(times.is_empty())) {
        let start = Instant::now();
        p.run()?;
        times.push(start.elapsed().as_secs_f64());
        progress();
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let median = if n % 2 == 1 { times[n / 2] } else { 0.5 * (times[n / 2 - 1] + times[n / 2]) };
    Ok(Timing { runs: n, median_s: median, min_s: times[0], max_s: times[n - 1] })
}

/// Bytes per second that one `memcpy` of a `bytes` buffer moves (read plus write), the best of
/// five after a first touch.
pub fn host_copy_bandwidth(bytes: usize) -> f64 {
    let src = vec![1u8; bytes];
    let mut dst = vec![0u8; bytes];
    dst.copy_from_slice(&src);
    let best = (0..5)
        .map(|_| {
            let start = Instant::now();
            dst.copy_from_slice(black_box(&src));
            black_box(&dst);
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    2.0 * bytes as f64 / best.max(1e-9)
}

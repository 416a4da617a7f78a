//! The matching kernel (`shaders/match_error.wgsl`, Eq. 1-4) against `CpuScorer`: rankings must be
//! equal, ties included, on random inputs and on sizes that force the work into chunks.

mod gpu_common;

use std::process::ExitCode;
use std::sync::Arc;

use gpu_common::{Mix, gpu};
use proptest::prelude::*;
use wangfab::gpu::{GpuContext, GpuScorer, MAX_KEEP};
use wangfab::matching::{Candidates, CpuScorer, QuantisedMap, ScoreParams, Scorer};

fn main() -> ExitCode {
    gpu_common::run(vec![
        ("gpu_ranking_equals_cpu", |_| gpu_ranking_equals_cpu()),
        ("long_rankings_come_from_the_full_table", long_rankings_come_from_the_full_table),
        ("small_chunks_split_rows_and_columns", small_chunks_split_rows_and_columns),
        ("more_than_65535_workgroup_rows", more_than_65535_workgroup_rows),
        ("results_over_128_mib_are_split", results_over_128_mib_are_split),
    ])
}

fn map(cols: usize, rows: usize, seed: u64) -> QuantisedMap {
    let mut mix = Mix::new(seed);
    QuantisedMap { cols, rows, q: (0..cols * rows).map(|_| mix.density()).collect() }
}

fn candidates(k: usize, n: usize, seed: u64) -> Candidates {
    let mut mix = Mix::new(seed ^ 0x5555);
    Candidates { k, density: (0..n * k * k).map(|_| mix.density()).collect() }
}

fn assert_same(scorer: &GpuScorer, m: &QuantisedMap, c: &Candidates, p: &ScoreParams) {
    let gpu = scorer.try_rank(m, c, p).expect("GPU ranking");
    let cpu = CpuScorer.rank(m, c, p);
    assert!(
        gpu == cpu,
        "GPU and CPU rankings differ (k = {}, {} x {} cells, {} candidates)",
        c.k,
        m.cols,
        m.rows,
        c.len()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    fn gpu_ranking_equals_cpu(
        cols in 0usize..150,
        rows in 0usize..40,
        k in 1usize..=8,
        n in 0usize..48,
        keep in 1usize..=40,
        threshold in prop_oneof![Just(0.0), Just(0.04), 0.0f64..0.3],
        seed in any::<u64>(),
    ) {
        let gpu = gpu().expect("the tests' device");
        let params = ScoreParams { gradient_threshold: threshold, keep };
        assert_same(&GpuScorer::new(gpu.clone()), &map(cols, rows, seed), &candidates(k, n, seed), &params);
    }
}

fn long_rankings_come_from_the_full_table(gpu: &Arc<GpuContext>) {
    let params = ScoreParams { keep: MAX_KEEP + 9, ..ScoreParams::default() };
    assert_same(&GpuScorer::new(gpu.clone()), &map(200, 120, 7), &candidates(4, 60, 7), &params);
}

fn small_chunks_split_rows_and_columns(gpu: &Arc<GpuContext>) {
    // 4 KiB chunks: dozens of rectangles, several across each row.
    let scorer = GpuScorer::new(gpu.clone()).with_chunk_bytes(4096);
    for (k, keep) in [(1, 3), (2, 16), (4, 40)] {
        let params = ScoreParams { keep, ..ScoreParams::default() };
        assert_same(&scorer, &map(300, 96, k as u64), &candidates(k, 20, 3), &params);
    }
}

fn more_than_65535_workgroup_rows(gpu: &Arc<GpuContext>) {
    // 70000 superpixel rows: more workgroups in y than one dispatch may have.
    let params = ScoreParams { keep: 2, ..ScoreParams::default() };
    assert_same(&GpuScorer::new(gpu.clone()), &map(64, 70_000, 11), &candidates(1, 4, 11), &params);
}

fn results_over_128_mib_are_split(gpu: &Arc<GpuContext>) {
    // 1024 x 1024 superpixels x 17 kept x 8 bytes = 136 MiB of results, over lavapipe's binding.
    let params = ScoreParams { keep: 17, ..ScoreParams::default() };
    let m = map(1024, 1024, 13);
    assert!((m.cols * m.rows * 17 * 8) as u64 > gpu.max_binding(128 << 20));
    assert_same(&GpuScorer::new(gpu.clone()), &m, &candidates(1, 20, 13), &params);
}

//! The workloads of `wangfab bench` under criterion, from the same definitions
//! (`wangfab::workloads`): the quick set on the CPU, and on the GPU when there is one. Run with
//! `cargo bench --bench workloads`; `WANGFAB_WORKLOADS=full` runs the full set.

use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use wangfab::gpu::{CpuReason, GpuContext, Place};
use wangfab::workloads::{Scope, prepare, workloads};

fn run(c: &mut Criterion) {
    let scope = if std::env::var("WANGFAB_WORKLOADS").as_deref() == Ok("full") { Scope::Full } else { Scope::Quick };
    let mut places = vec![Place::Cpu(CpuReason::Chosen)];
    match GpuContext::request() {
        Ok(gpu) => places.push(Place::Gpu(Arc::new(gpu))),
        Err(e) => println!("no GPU, the CPU only: {e}"),
    }
    let scratch = std::env::temp_dir();
    let mut g = c.benchmark_group("workloads");
    g.sample_size(10).warm_up_time(Duration::from_secs(1));
    for task in workloads(scope) {
        for place in places.iter().filter(|p| task.has_gpu() || matches!(p, Place::Cpu(_))) {
            let mut p = prepare(&task, place, &scratch).expect("the workload's input builds");
            p.run().expect("a run");
            p.verify().expect("a right result");
            g.throughput(Throughput::Elements(p.work() as u64));
            let on = if matches!(place, Place::Gpu(_)) { "gpu" } else { "cpu" };
            g.bench_function(format!("{} on {on}", task.name()), |b| b.iter(|| p.run().expect("a run")));
        }
    }
    g.finish();
}

criterion_group!(benches, run);
criterion_main!(benches);

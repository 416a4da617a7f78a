//! `wangfab bench`: the standard throughput benchmark (issue 17). Runs the library's workload set
//! ([`wangfab::workloads`]) on the CPU, the GPU or both, each checked and (on both) compared byte
//! for byte, and prints a table with each figure beside the machine's own bound: the device's
//! copy bandwidth over the bytes a unit of work must move. `--json` keeps all of it.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use super::choices::DeviceArg;
use super::device::place;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use wangfab::export::Staged;
use wangfab::gpu::{CpuReason, Place, copy_bandwidth};
use wangfab::workloads::{SET_VERSION, Scope, Task, Timing, host_copy_bandwidth, measure, prepare, workloads};

/// Where the workloads run (`--device`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchDevice {
    /// A hardware GPU when there is one, the CPU otherwise.
    Auto,
    /// The GPU (a software one included).
    Gpu,
    /// The CPU path.
    Cpu,
    /// The CPU and the GPU, their results compared byte for byte.
    All,
}

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Where the workloads run.
    #[arg(long, value_enum, default_value_t = BenchDevice::Auto)]
    pub device: BenchDevice,
    /// The short set (about 30 s on a 2-core machine) instead of the full one (about 5 minutes).
    #[arg(long)]
    pub quick: bool,
    /// Also write the machine, the workload set and every figure as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Tiny inputs, to test the harness: the figures mean nothing.
    #[arg(long, hide = true, conflicts_with = "quick")]
    pub tiny: bool,
}

/// Bytes of the buffers the copy bandwidth is measured on.
const COPY_BYTES: usize = 256 << 20;
/// Timed runs per workload, after one warm-up run. A run longer than `LONG_RUN_S` is its own
/// warm-up and counts, with two more runs, or one more past `VERY_LONG_RUN_S`.
const RUNS: usize = 3;
const LONG_RUN_S: f64 = 2.0;
const VERY_LONG_RUN_S: f64 = 10.0;
/// On a software adapter (lavapipe) the GPU runs only workloads of at most this many units.
const SOFTWARE_MAX_WORK: f64 = 2e8;

#[derive(Serialize)]
struct Report {
    wangfab: &'static str,
    workload_set: &'static str,
    scope: Scope,
    machine: Machine,
    results: Vec<Row>,
}

#[derive(Serialize)]
struct Machine {
    cpu: String,
    threads: usize,
    /// The GPU adapter, or None with `gpu_unavailable` saying why.
    gpu: Option<Adapter>,
    gpu_unavailable: Option<String>,
    /// Copy bandwidth, bytes per second read plus written.
    cpu_copy_bytes_per_s: f64,
    gpu_copy_bytes_per_s: Option<f64>,
}

#[derive(Serialize)]
struct Adapter {
    name: String,
    driver: String,
    driver_info: String,
    backend: String,
    software: bool,
}

#[derive(Serialize)]
struct Row {
    workload: String,
    task: Task,
    device: &'static str,
    unit: &'static str,
    /// Units of work per run.
    work: f64,
    /// None when the workload did not run here (`skipped` says why).
    timing: Option<Timing>,
    throughput: Option<f64>,
    bytes_per_unit: Option<f64>,
    /// The throughput the device's copy bandwidth would allow, and the fraction reached.
    limit: Option<f64>,
    fraction_of_limit: Option<f64>,
    digest: Option<String>,
    skipped: Option<String>,
}

/// The CPU's model name (Linux), or the architecture.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("model name").map(|v| v.trim_start_matches([' ', '\t', ':']).to_string()))
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// The places `device` asks for (on the process's one GPU context), and why there is no GPU
/// among them when there is none.
fn places(device: BenchDevice) -> anyhow::Result<(Vec<Place>, Option<String>)> {
    let cpu = Place::Cpu(CpuReason::Chosen);
    Ok(match device {
        BenchDevice::Cpu => (vec![cpu], Some("--device cpu".into())),
        BenchDevice::Gpu => (vec![place(DeviceArg::Gpu)?], None),
        BenchDevice::Auto => match place(DeviceArg::Auto)? {
            Place::Cpu(why) => (vec![Place::Cpu(why.clone())], Some(why.to_string())),
            gpu => (vec![gpu], None),
        },
        BenchDevice::All => match place(DeviceArg::Gpu) {
            Ok(gpu) => (vec![cpu, gpu], None),
            Err(e) => (vec![cpu], Some(e.to_string())),
        },
    })
}

fn device_name(place: &Place) -> &'static str {
    match place {
        Place::Gpu(_) => "gpu",
        Place::Cpu(_) => "cpu",
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let scope = if args.tiny {
        Scope::Tiny
    } else if args.quick {
        Scope::Quick
    } else {
        Scope::Full
    };
    if let Some(json) = &args.json {
        wangfab::export::check_writable(json.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")))?;
    }
    let (places, no_gpu) = places(args.device)?;
    let gpu = places.iter().find_map(|p| match p {
        Place::Gpu(gpu) => Some(gpu.clone()),
        Place::Cpu(_) => None,
    });
    let copy_bytes = if scope == Scope::Tiny { 1 << 20 } else { COPY_BYTES };
    let machine = Machine {
        cpu: cpu_model(),
        threads: rayon::current_num_threads(),
        gpu: gpu.as_ref().map(|g| Adapter {
            name: g.info.name.clone(),
            driver: g.info.driver.clone(),
            driver_info: g.info.driver_info.clone(),
            backend: format!("{:?}", g.info.backend),
            software: g.is_software(),
        }),
        gpu_unavailable: no_gpu.clone(),
        cpu_copy_bytes_per_s: host_copy_bandwidth(copy_bytes),
        gpu_copy_bytes_per_s: gpu.as_ref().map(|g| copy_bandwidth(g, copy_bytes as u64)).transpose()?,
    };
    println!("wangfab {} bench, {SET_VERSION} ({scope:?})", env!("CARGO_PKG_VERSION"));
    println!("CPU: {} ({} threads), copy {:.1} GB/s", machine.cpu, machine.threads, machine.cpu_copy_bytes_per_s / 1e9);
    match (&gpu, &no_gpu) {
        (Some(g), _) => println!(
            "GPU: {} (driver {} {}, {:?}), copy {:.1} GB/s",
            g.info.name,
            g.info.driver,
            g.info.driver_info,
            g.info.backend,
            machine.gpu_copy_bytes_per_s.unwrap_or(f64::NAN) / 1e9
        ),
        (None, Some(why)) => println!("GPU: none used ({why})"),
        (None, None) => {}
    }
    let tasks = workloads(scope);
    let plan: Vec<(&Task, &Place)> = tasks
        .iter()
        .flat_map(|t| places.iter().filter(move |p| t.has_gpu() || matches!(p, Place::Cpu(_))).map(move |p| (t, p)))
        .collect();
    let bar = ProgressBar::new(plan.len() as u64 * (1 + RUNS) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let scratch = std::env::temp_dir();
    let mut results = Vec::new();
    let started = Instant::now();
    for (task, place) in plan {
        bar.set_message(format!("{} on {}", task.name(), device_name(place)));
        results.push(run_one(task, place, &scratch, &machine, &bar)?);
    }
    bar.finish_and_clear();
    print_table(&results);
    println!("{} workloads in {:.0} s", results.len(), started.elapsed().as_secs_f64());
    let differ = disagreements(&results);
    if let Some(json) = &args.json {
        let report = Report { wangfab: env!("CARGO_PKG_VERSION"), workload_set: SET_VERSION, scope, machine, results };
        let mut staged = Staged::new();
        staged.write(json, serde_json::to_string_pretty(&report)?.as_bytes())?;
        staged.commit()?;
        println!("wrote {}", json.display());
    }
    if let Some(name) = differ.first() {
        anyhow::bail!("the CPU and GPU results of {name} differ ({} workloads disagree)", differ.len());
    }
    Ok(ExitCode::SUCCESS)
}

/// Prepares, times and checks `task` at `place`.
fn run_one(task: &Task, place: &Place, scratch: &Path, machine: &Machine, bar: &ProgressBar) -> anyhow::Result<Row> {
    let mut row = Row {
        workload: task.name(),
        task: task.clone(),
        device: device_name(place),
        unit: task.unit(),
        work: task.work(),
        timing: None,
        throughput: None,
        bytes_per_unit: task.bytes_per_unit(),
        limit: None,
        fraction_of_limit: None,
        digest: None,
        skipped: None,
    };
    if let Place::Gpu(gpu) = place
        && gpu.is_software()
        && task.work() > SOFTWARE_MAX_WORK
    {
        row.skipped = Some(format!("over {SOFTWARE_MAX_WORK:.0e} {} on the software adapter", task.unit()));
        bar.inc(1 + RUNS as u64);
        return Ok(row);
    }
    let mut prepared = prepare(task, place, scratch)?;
    let start = bar.position();
    let timing = measure(
        &mut prepared,
        |first| match first {
            s if s > VERY_LONG_RUN_S => (true, 1),
            s if s > LONG_RUN_S => (true, RUNS - 1),
            _ => (false, RUNS),
        },
        &mut || bar.inc(1),
    )?;
    // The bar counts 1 + RUNS runs a workload, however many it took.
    bar.set_position(start + 1 + RUNS as u64);
    let digest =
        prepared.verify().map_err(|why| anyhow::anyhow!("{} on {}: wrong result: {why}", task.name(), row.device))?;
    let work = prepared.work();
    let throughput = work / timing.median_s.max(1e-12);
    let bandwidth = match place {
        Place::Gpu(_) => machine.gpu_copy_bytes_per_s,
        Place::Cpu(_) => Some(machine.cpu_copy_bytes_per_s),
    };
    let limit = bandwidth.zip(task.bytes_per_unit()).map(|(b, per)| b / per);
    row.work = work;
    row.throughput = Some(throughput);
    row.limit = limit;
    row.fraction_of_limit = limit.map(|l| throughput / l);
    row.digest = Some(format!("{digest:016x}"));
    row.timing = Some(timing);
    Ok(row)
}

/// The workloads whose CPU and GPU digests differ.
fn disagreements(rows: &[Row]) -> Vec<String> {
    let digest = |name: &str, device: &str| {
        rows.iter().find(|r| r.workload == name && r.device == device).and_then(|r| r.digest.clone())
    };
    rows.iter()
        .filter(|r| r.device == "gpu")
        .filter(|r| matches!((digest(&r.workload, "cpu"), &r.digest), (Some(a), Some(b)) if &a != b))
        .map(|r| r.workload.clone())
        .collect()
}

/// A number with an SI prefix.
fn si(v: f64) -> String {
    let (scale, prefix) =
        [(1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k")].into_iter().find(|(s, _)| v >= *s).unwrap_or((1.0, ""));
    format!("{:.2} {prefix}", v / scale)
}

fn print_table(rows: &[Row]) {
    println!(
        "{:<34} {:<4} {:>10} {:>7} {:>22} {:>18} {:>7}",
        "workload", "on", "median", "spread", "throughput", "limit", "of lim"
    );
    for r in rows {
        let Some(t) = &r.timing else {
            println!("{:<34} {:<4} skipped: {}", r.workload, r.device, r.skipped.as_deref().unwrap_or(""));
            continue;
        };
        let per_s = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{}{}/s", si(v), r.unit));
        println!(
            "{:<34} {:<4} {:>8.1}ms {:>6.0}% {:>22} {:>18} {:>7}",
            r.workload,
            r.device,
            t.median_s * 1e3,
            100.0 * t.spread(),
            per_s(r.throughput),
            per_s(r.limit),
            r.fraction_of_limit.map_or("-".to_string(), |f| format!("{:.1}%", 100.0 * f)),
        );
    }
}

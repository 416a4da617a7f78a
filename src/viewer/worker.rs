//! The job thread. The window posts requests and never waits (tests may, with [`Worker::wait`]);
//! every request carries a generation and only the latest one is worked on: a parameter change
//! makes the queued stale jobs vanish and the result of a running one is dropped. Large grids get a
//! quick low-resolution preview first. A psi sweep for the trade-off plot runs point by point in
//! the gaps between jobs, on the same ranking cache.

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::params::{Aim, Params};
use super::pipeline::{Input, Scene, Tiler, Times};
use crate::gpu::GpuContext;
use crate::tileset::TileSet;
use crate::tiling::Stop;

/// Grids with more cells than this are previewed first, at a lower resolution.
pub const PREVIEW_CELLS: usize = 40_000;

/// About the cells of a preview, at every grid size: its tiling takes about 40 ms on the 2-core
/// reference machine, so the first look at a change costs the same however large the grid.
pub const PREVIEW_SIZE: usize = 16_384;

/// The columns of the preview of a `cols x rows` grid: the aspect kept, about [`PREVIEW_SIZE`]
/// cells, 4 columns at least.
pub fn preview_cols(cols: usize, rows: usize) -> usize {
    let scale = (PREVIEW_SIZE as f64 / (cols * rows).max(1) as f64).sqrt();
    ((cols as f64 * scale) as usize).clamp(4, cols)
}

/// The window is woken to draw the progress of a tiling only once it has run this long: under
/// lavapipe each frame takes the CPU from the tiling for about 20 ms, and a psi change at 200^2
/// cells is done in about 100 ms (the bar drawn with the change stays until the result).
const PROGRESS_AFTER: Duration = Duration::from_millis(150);

pub enum Request {
    Tile { generation: u64, input: Arc<Input>, params: Params },
    Sweep { generation: u64, input: Arc<Input>, params: Params, psis: Vec<f64> },
    TileSet(Option<Box<TileSet>>),
}

pub enum Reply {
    Tiled {
        generation: u64,
        preview: bool,
        scene: Arc<Scene>,
        times: Times,
        device: String,
    },
    Failed {
        generation: u64,
        why: String,
    },
    SweepPoint {
        generation: u64,
        scene: Arc<Scene>,
    },
    /// The sweep has all its points, or stopped on a tiling error.
    SweepDone {
        generation: u64,
    },
}

/// How far the running job is, for the progress bar.
#[derive(Default)]
pub struct Progress {
    /// Per mille.
    pub done: AtomicU32,
    pub stage: Mutex<String>,
}

impl Progress {
    fn set(&self, done: u32, stage: &str) {
        self.done.store(done, Ordering::Relaxed);
        *self.stage.lock().unwrap_or_else(|e| e.into_inner()) = stage.to_string();
    }
}

pub struct Worker {
    tx: Option<Sender<Request>>,
    rx: Receiver<Reply>,
    /// The generation of the newest tiling request.
    latest: Arc<AtomicU64>,
    sweep_latest: Arc<AtomicU64>,
    pub progress: Arc<Progress>,
    repaint: Arc<Mutex<Option<egui::Context>>>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the job thread; its GPU kernels run on `gpu` when given.
    pub fn start(gpu: Option<Arc<GpuContext>>) -> Worker {
        let (tx, requests) = channel();
        let (replies, rx) = channel();
        let latest = Arc::new(AtomicU64::new(0));
        let sweep_latest = Arc::new(AtomicU64::new(0));
        let progress = Arc::new(Progress::default());
        let repaint = Arc::new(Mutex::new(None::<egui::Context>));
        let (started, timer) = channel();
        let running = Arc::new(AtomicU64::new(0));
        let job = Job {
            requests,
            replies,
            latest: latest.clone(),
            sweep_latest: sweep_latest.clone(),
            progress: progress.clone(),
            repaint: repaint.clone(),
            gpu,
            running: running.clone(),
            started,
        };
        let thread = std::thread::Builder::new()
            .name("wangfab-viewer-tiling".into())
            .spawn(move || job.run())
            .expect("the tiling thread starts");
        let waker = repaint.clone();
        // Ends when the job thread does (its sender dropped).
        std::thread::Builder::new()
            .name("wangfab-viewer-progress".into())
            .spawn(move || wake_when_long(timer, &running, &waker))
            .expect("the progress thread starts");
        Worker { tx: Some(tx), rx, latest, sweep_latest, progress, repaint, thread: Some(thread) }
    }

    /// The context to wake when a result arrives.
    pub fn set_context(&self, ctx: &egui::Context) {
        let mut r = self.repaint.lock().unwrap_or_else(|e| e.into_inner());
        if r.is_none() {
            *r = Some(ctx.clone());
        }
    }

    fn send(&self, r: Request) {
        if let Some(tx) = &self.tx {
            // The thread only ends when the worker is dropped.
            let _ = tx.send(r);
        }
    }

    /// Posts a tiling; `generation` must grow from call to call.
    pub fn tile(&self, generation: u64, input: Arc<Input>, params: Params) {
        self.latest.store(generation, Ordering::SeqCst);
        self.progress.set(0, "queued");
        self.send(Request::Tile { generation, input, params });
    }

    pub fn sweep(&self, generation: u64, input: Arc<Input>, params: Params, psis: Vec<f64>) {
        self.sweep_latest.store(generation, Ordering::SeqCst);
        self.send(Request::Sweep { generation, input, params, psis });
    }

    /// Makes every tiling before `generation` and every sweep before `sweep` stale: a running
    /// tiling's search stops at its next step and replies nothing, a sweep at its next point.
    pub fn cancel(&self, generation: u64, sweep: u64) {
        self.latest.store(generation, Ordering::SeqCst);
        self.sweep_latest.store(sweep, Ordering::SeqCst);
        self.progress.set(0, "cancelled");
    }

    pub fn set_tileset(&self, set: Option<Box<TileSet>>) {
        self.send(Request::TileSet(set));
    }

    /// The replies that arrived, without waiting.
    pub fn poll(&self) -> Vec<Reply> {
        self.rx.try_iter().collect()
    }

    /// Blocks for the next reply (for tests and the benchmark).
    pub fn wait(&self) -> Option<Reply> {
        self.rx.recv().ok()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.latest.store(u64::MAX, Ordering::SeqCst);
        self.sweep_latest.store(u64::MAX, Ordering::SeqCst);
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

struct Job {
    requests: Receiver<Request>,
    replies: Sender<Reply>,
    latest: Arc<AtomicU64>,
    sweep_latest: Arc<AtomicU64>,
    progress: Arc<Progress>,
    repaint: Arc<Mutex<Option<egui::Context>>>,
    gpu: Option<Arc<GpuContext>>,
    /// The generation + 1 of the tiling running, 0 when none.
    running: Arc<AtomicU64>,
    /// Tells the progress thread when each tiling started (see [`wake_when_long`]).
    started: Sender<(u64, Instant)>,
}

/// Wakes the window once each tiling `started` has run [`PROGRESS_AFTER`], when it is still
/// `running`, so that its progress is drawn.
fn wake_when_long(started: Receiver<(u64, Instant)>, running: &AtomicU64, repaint: &Mutex<Option<egui::Context>>) {
    for (generation, at) in started {
        std::thread::sleep((at + PROGRESS_AFTER).saturating_duration_since(Instant::now()));
        if running.load(Ordering::SeqCst) == generation + 1 {
            wake(repaint);
        }
    }
}

/// Asks the window (once it has given its context) for a frame.
fn wake(repaint: &Mutex<Option<egui::Context>>) {
    if let Some(ctx) = &*repaint.lock().unwrap_or_else(|e| e.into_inner()) {
        ctx.request_repaint();
    }
}

/// A sweep in progress: the points still to tile.
struct Sweep {
    generation: u64,
    input: Arc<Input>,
    params: Params,
    psis: Vec<f64>,
}

impl Job {
    fn run(self) {
        // Made on this thread: scorers need not be `Send`.
        let mut tiler = Tiler::new(self.gpu.clone());
        let mut tile = None;
        let mut sweep: Option<Sweep> = None;
        loop {
            // Block only when there is nothing to do; then take everything queued, keeping the
            // newest request of each kind.
            if tile.is_none() && sweep.as_ref().is_none_or(|s| s.psis.is_empty()) {
                match self.requests.recv() {
                    Ok(r) => take(&mut tiler, r, &mut tile, &mut sweep),
                    Err(_) => return,
                }
            }
            loop {
                match self.requests.try_recv() {
                    Ok(r) => take(&mut tiler, r, &mut tile, &mut sweep),
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            if let Some((generation, input, params)) = tile.take() {
                self.tile(&mut tiler, generation, &input, &params);
            } else if let Some(s) = sweep.as_mut() {
                if superseded(&self.sweep_latest, s.generation) {
                    sweep = None;
                    continue;
                }
                if let Some(psi) = s.psis.pop() {
                    let params = Params { psi, aim: Aim::Psi, ..s.params.clone() };
                    let stop = until_superseded(&self.sweep_latest, s.generation);
                    match tiler.tile_until(&s.input, &params, params.cols, &stop) {
                        Ok((scene, _)) => {
                            self.reply(Reply::SweepPoint { generation: s.generation, scene: Arc::new(scene) })
                        }
                        Err(_) => s.psis.clear(),
                    }
                    if s.psis.is_empty() {
                        self.reply(Reply::SweepDone { generation: s.generation });
                    }
                }
            }
        }
    }

    fn reply(&self, r: Reply) {
        // The window may have closed; nothing to do then.
        let _ = self.replies.send(r);
        wake(&self.repaint);
    }

    /// Moves the progress bar of the tiling that started at `since`, and wakes the window to draw
    /// it once the tiling has run [`PROGRESS_AFTER`] (the window does not repaint on a timer:
    /// under lavapipe each frame would take the CPU from the tiling).
    fn stage(&self, since: Instant, done: u32, stage: &str) {
        self.progress.set(done, stage);
        if since.elapsed() >= PROGRESS_AFTER {
            wake(&self.repaint);
        }
    }

    fn stale(&self, generation: u64) -> bool {
        superseded(&self.latest, generation)
    }

    fn tile(&self, tiler: &mut Tiler, generation: u64, input: &Input, params: &Params) {
        if self.stale(generation) {
            return;
        }
        let since = Instant::now();
        self.running.store(generation + 1, Ordering::SeqCst);
        // The progress thread only ends with this one.
        let _ = self.started.send((generation, since));
        self.tile_now(tiler, generation, input, params, since);
        self.running.store(0, Ordering::SeqCst);
    }

    /// [`Self::tile`]'s work: the preview of a large grid, then the tiling, for the job that
    /// started at `since`.
    fn tile_now(&self, tiler: &mut Tiler, generation: u64, input: &Input, params: &Params, since: Instant) {
        let (cols, rows) = input.grid(params.cols);
        // A newer change or Cancel stops the searches at their next step.
        let stop = until_superseded(&self.latest, generation);
        if matches!(input, Input::Field(_)) && cols * rows > PREVIEW_CELLS {
            self.stage(since, 50, "preview");
            let preview = Params { cols: preview_cols(cols, rows), ..params.clone() };
            if let Ok((scene, times)) = tiler.tile_until(input, &preview, preview.cols, &stop) {
                if self.stale(generation) {
                    return;
                }
                let device = tiler.device_line(params.device).unwrap_or_default().to_string();
                self.reply(Reply::Tiled { generation, preview: true, scene: Arc::new(scene), times, device });
            }
        }
        if self.stale(generation) {
            return;
        }
        self.stage(since, 300, &format!("tiling {cols} x {rows}"));
        let result = tiler.tile_until(input, params, params.cols, &stop);
        // The reply wakes the window.
        self.progress.set(1000, "done");
        if self.stale(generation) {
            return;
        }
        let device = tiler.device_line(params.device).unwrap_or_default().to_string();
        self.reply(match result {
            Ok((scene, times)) => Reply::Tiled { generation, preview: false, scene: Arc::new(scene), times, device },
            Err(why) => Reply::Failed { generation, why: why.to_string() },
        });
    }
}

/// Whether a newer generation (or Cancel) replaced `generation` in `latest`.
fn superseded(latest: &AtomicU64, generation: u64) -> bool {
    latest.load(Ordering::SeqCst) != generation
}

/// A stop for the searches of a job of `generation`: asks once `latest` moved on.
fn until_superseded(latest: &Arc<AtomicU64>, generation: u64) -> Stop {
    let latest = latest.clone();
    Stop::when(move || superseded(&latest, generation))
}

/// Queues request `r`, replacing an older one of its kind.
fn take(tiler: &mut Tiler, r: Request, tile: &mut Option<(u64, Arc<Input>, Params)>, sweep: &mut Option<Sweep>) {
    match r {
        Request::Tile { generation, input, params } => *tile = Some((generation, input, params)),
        Request::Sweep { generation, input, params, mut psis } => {
            // Popped from the back: the lowest psi first.
            psis.reverse();
            *sweep = Some(Sweep { generation, input, params, psis });
        }
        Request::TileSet(set) => tiler.set_base(set.map(|s| *s)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    /// How many times [`wake_when_long`] wakes a window for one tiling that started `ago`, of
    /// `generation`, while `running` holds the running tiling's generation + 1.
    fn wakes(generation: u64, ago: Duration, running: u64) -> usize {
        let ctx = egui::Context::default();
        let count = Arc::new(AtomicUsize::new(0));
        let seen = count.clone();
        ctx.set_request_repaint_callback(move |_| {
            seen.fetch_add(1, Ordering::SeqCst);
        });
        let (tx, rx) = channel();
        tx.send((generation, Instant::now() - ago)).unwrap();
        drop(tx);
        wake_when_long(rx, &AtomicU64::new(running), &Mutex::new(Some(ctx)));
        count.load(Ordering::SeqCst)
    }

    /// A preview has about [`PREVIEW_SIZE`] cells at every grid size and aspect over
    /// [`PREVIEW_CELLS`], never more, and fewer columns than the grid.
    #[test]
    fn a_preview_has_about_the_same_cells_at_every_size() {
        assert_eq!(preview_cols(1000, 1000), 128);
        for (cols, rows) in [(201, 200), (400, 100), (100, 401), (1000, 667), (5000, 3000), (16384, 16384)] {
            let pc = preview_cols(cols, rows);
            let pr = (pc as f64 * rows as f64 / cols as f64).round() as usize;
            assert!(pc < cols, "{cols} x {rows}: {pc} columns");
            let cells = pc * pr;
            assert!(cells <= PREVIEW_SIZE + pr && cells >= PREVIEW_SIZE * 9 / 10, "{cols} x {rows}: {pc} x {pr}");
        }
    }

    /// A tiling still running after the delay wakes the window once; one that ended, or was
    /// replaced by a newer one, does not.
    #[test]
    fn only_a_tiling_still_running_after_the_delay_wakes_the_window() {
        assert_eq!(wakes(5, Duration::ZERO, 6), 1, "still running");
        assert_eq!(wakes(5, Duration::from_secs(1), 6), 1, "still running, started long ago");
        assert_eq!(wakes(5, Duration::ZERO, 0), 0, "ended");
        assert_eq!(wakes(5, Duration::ZERO, 8), 0, "replaced by generation 7");
    }
}

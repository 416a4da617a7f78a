//! The viewer's window: open a file, move the parameters and see the halftone change, compare it
//! with the target, hover a tile, edit brick boards, export.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use egui::{Color32, Rect, Sense, Ui, pos2};

use super::brick::BrickEditor;
use super::browse::Browser;
use super::canvas::{Canvas, fill_around, whole_pixels};
use super::export::{write_board_files, write_cut_files, write_image, write_plan_files};
use super::hover::describe;
use super::params::Params;
use super::pipeline::{Input, Scene, Times};
use super::plot::{Sweep, sweep_psis};
use super::recent::Recent;
use super::source::{Source, open, plan_target};
use super::views::{Layout, View};
use super::worker::{PREVIEW_SIZE, Reply, Worker};
use super::{plot, stats};
use crate::gpu::{DeviceChoice, GpuContext, GpuError, Place};
use crate::tile::CpuCoverage;

/// How the viewer starts.
#[derive(Default)]
pub struct ViewerOptions {
    /// A file to open at once.
    pub path: Option<PathBuf>,
    /// Print one line per frame and per parameter change → halftone displayed.
    pub log_timing: bool,
    pub params: Params,
    /// Where the recent files are kept (None: in memory only).
    pub recent: Option<PathBuf>,
    /// The window's wgpu device, on which the GPU choice runs the compute kernels too (None: a
    /// device of their own is opened when the GPU is chosen).
    pub gpu: Option<Arc<GpuContext>>,
    /// The window is cleared to the panel colour before each frame (as `wangfab view`'s
    /// eframe window is, see [`eframe::App::clear_color`]), so the panels paint no background
    /// of their own: under lavapipe every layer over a pixel is shaded again on the CPU, and
    /// the panels' backgrounds were a third of each frame's pixels. Off, as for a host that
    /// draws the viewer into a window of its own, every panel paints its background.
    pub cleared: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Halftone,
    Brick,
}

/// A parameter change that is not on screen yet.
struct Pending {
    since: Instant,
    /// The tiling's own time, once its result arrived.
    tiling: Option<Duration>,
    /// The preview tiling's own time, from its arrival until a frame draws it.
    preview: Option<Duration>,
}

pub struct Viewer {
    worker: Worker,
    pub params: Params,
    input: Option<Arc<Input>>,
    /// Columns are the plan's own (a plan's target).
    cols_fixed: bool,
    generation: u64,
    pending: Option<Pending>,
    pub scene: Option<Arc<Scene>>,
    scene_id: u64,
    /// The scene is a low-resolution preview; the full tiling follows.
    pub preview: bool,
    times: Times,
    pub device: String,
    pub view: View,
    pub layout: Layout,
    pub canvas: Canvas,
    /// The window's device, and the device choice the canvas renders with.
    gpu: Option<Arc<GpuContext>>,
    canvas_device: Option<DeviceChoice>,
    /// The rectangle of the canvas in the last frame.
    pub canvas_rect: Option<Rect>,
    /// A drag that began on the split divider moves it.
    dragging_split: bool,
    /// The side panel is shown; the top bar's height in the last frame.
    pub panel_open: bool,
    top_height: Option<f32>,
    /// What the pointer is over.
    pub hover: Option<String>,
    /// The last message (an error, a file written).
    pub status: String,
    path_field: String,
    /// The file whose contents are shown.
    shown_path: Option<PathBuf>,
    recent: Recent,
    /// The Open dialog.
    pub browser: Browser,
    sweep: Sweep,
    /// The parameters the current sweep was run with (psi and aim aside).
    sweep_params: Option<Params>,
    pub mode: Mode,
    pub brick: BrickEditor,
    export_dir: String,
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    log_timing: bool,
    /// See [`ViewerOptions::cleared`].
    cleared: bool,
    frames: u64,
    last_frame: Option<Instant>,
    /// `--log-timing` lines of results the last frame drew, printed once it is presented: whether
    /// a preview, the change's time, the tiling's own and when the frame's UI pass ended.
    drawn: Vec<(bool, Instant, Duration, Instant)>,
}

impl Viewer {
    pub fn new(options: ViewerOptions) -> Viewer {
        let mut v = Viewer {
            worker: Worker::start(options.gpu.clone()),
            params: options.params,
            input: None,
            cols_fixed: false,
            generation: 0,
            pending: None,
            scene: None,
            scene_id: 0,
            preview: false,
            times: Times::new(),
            device: String::new(),
            view: View::Halftone,
            layout: Layout::Single,
            canvas: Canvas::default(),
            gpu: options.gpu,
            canvas_device: None,
            canvas_rect: None,
            dragging_split: false,
            panel_open: true,
            top_height: None,
            hover: None,
            status: String::new(),
            path_field: String::new(),
            shown_path: None,
            recent: Recent::at(options.recent),
            browser: Browser::default(),
            sweep: Sweep::default(),
            sweep_params: None,
            mode: Mode::Halftone,
            brick: BrickEditor::default(),
            export_dir: "out".into(),
            screenshot: Arc::default(),
            log_timing: options.log_timing,
            cleared: options.cleared,
            frames: 0,
            last_frame: None,
            drawn: Vec::new(),
        };
        if let Some(p) = options.path {
            v.open_path(&p);
        }
        v
    }

    /// Opens an image, density field, plan, tile set or brick board; errors go to the status line.
    pub fn open_path(&mut self, path: &Path) {
        match open(path) {
            // The field goes back to the file shown: a failed open changes nothing.
            Err(e) => {
                self.status = e.to_string();
                self.path_field = self.shown_path.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
            }
            Ok(source) => {
                self.path_field = path.display().to_string();
                self.shown_path = Some(path.to_path_buf());
                self.recent.add(path);
                self.status = format!("opened {}", path.display());
                self.open_source(source);
            }
        }
    }

    pub fn open_source(&mut self, source: Source) {
        match source {
            Source::Field(f) => {
                self.mode = Mode::Halftone;
                self.canvas.refit();
                self.cols_fixed = false;
                self.input = Some(Arc::new(Input::Field(f)));
                self.submit();
            }
            Source::Plan(plan) => {
                self.mode = Mode::Halftone;
                self.canvas.refit();
                let (map, mapping) = plan_target(&plan);
                self.params.cols = map.cols;
                self.cols_fixed = true;
                self.input = Some(Arc::new(Input::Map(map, mapping)));
                match Scene::new(*plan, None, Vec::new()) {
                    Ok(scene) => {
                        // Shown as it is; a parameter change re-tiles its target.
                        self.generation += 1;
                        self.pending = None;
                        self.show(Arc::new(scene), false, Times::new());
                        self.start_sweep();
                    }
                    Err(e) => self.status = e.to_string(),
                }
            }
            Source::TileSet(set) => {
                self.worker.set_tileset(Some(set));
                self.status = "tile set loaded: the next tilings use it".into();
                self.sweep_params = None;
                self.submit();
            }
            Source::Board(board) => {
                self.mode = Mode::Brick;
                self.brick = BrickEditor::open(&board);
            }
        }
    }

    /// Posts a tiling of the current input with the current parameters.
    pub fn submit(&mut self) {
        let Some(input) = self.input.clone() else { return };
        self.generation += 1;
        self.pending = Some(Pending { since: Instant::now(), tiling: None, preview: None });
        self.worker.tile(self.generation, input, self.params.clone());
        self.start_sweep();
    }

    /// Restarts the psi sweep when a parameter other than psi changed.
    fn start_sweep(&mut self) {
        let Some(input) = self.input.clone() else { return };
        let key = Params { psi: 0.0, aim: super::params::Aim::Psi, ..self.params.clone() };
        if self.sweep_params.as_ref() == Some(&key) {
            return;
        }
        self.sweep = Sweep { generation: self.sweep.generation + 1, points: Vec::new(), done: false };
        self.worker.sweep(self.sweep.generation, input, key.clone(), sweep_psis());
        self.sweep_params = Some(key);
    }

    /// Blocks until the latest tiling (not its preview) has arrived and is shown; for tests and
    /// scripts. Returns false when there is nothing to wait for.
    pub fn wait_for_tiling(&mut self) -> bool {
        while self.running() {
            match self.worker.wait() {
                Some(r) => self.handle(r),
                None => return false,
            }
        }
        true
    }

    /// Stops the running tiling and sweep (they reply nothing); the scene shown stays.
    pub fn cancel(&mut self) {
        self.generation += 1;
        self.sweep.generation += 1;
        self.worker.cancel(self.generation, self.sweep.generation);
        self.pending = None;
        self.sweep.done = true;
        self.sweep_params = None;
        self.status = "cancelled: showing the last tiling".into();
    }

    /// Whether the latest tiling has not arrived yet.
    pub fn running(&self) -> bool {
        self.pending.as_ref().is_some_and(|p| p.tiling.is_none())
    }

    /// Blocks until the sweep is complete.
    pub fn wait_for_sweep(&mut self) {
        while self.sweep_params.is_some() && !self.sweep.done {
            match self.worker.wait() {
                Some(r) => self.handle(r),
                None => return,
            }
        }
    }

    fn show(&mut self, scene: Arc<Scene>, preview: bool, times: Times) {
        self.scene = Some(scene);
        self.scene_id += 1;
        self.preview = preview;
        self.times = times;
        self.canvas.clear();
    }

    fn handle(&mut self, reply: Reply) {
        match reply {
            Reply::Tiled { generation, preview, scene, times, device } if generation == self.generation => {
                if let Some(p) = &mut self.pending {
                    let took = Some(times.iter().map(|t| t.1).sum());
                    if preview { p.preview = took } else { p.tiling = took }
                }
                self.device = device;
                self.show(scene, preview, times);
                if !preview {
                    self.status.clear();
                }
            }
            Reply::Failed { generation, why } if generation == self.generation => {
                self.pending = None;
                self.status = why;
            }
            Reply::SweepPoint { generation, scene } if generation == self.sweep.generation => {
                self.sweep.points.push(scene);
                self.sweep.points.sort_by(|a, b| a.psi.partial_cmp(&b.psi).unwrap_or(std::cmp::Ordering::Equal));
            }
            Reply::SweepDone { generation } if generation == self.sweep.generation => self.sweep.done = true,
            // Stale: a newer request superseded it.
            _ => {}
        }
    }

    /// The whole window, one frame.
    pub fn ui(&mut self, ui: &mut Ui) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        // A frame's later passes (a discarded layout) come before its paint.
        if ctx.current_pass_index() == 0 {
            self.log_presented(start);
        }
        self.worker.set_context(&ctx);
        for r in self.worker.poll() {
            self.handle(r);
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        if let Some(p) = dropped.first() {
            self.open_path(p);
        }
        if let Some(p) = self.browser.ui(&ctx) {
            self.open_path(&p);
        }
        self.save_screenshot();

        // The panels' frame, without its fill where the window is cleared to it.
        let bar = egui::Frame::side_top_panel(ui.style());
        let bar = if self.cleared { bar.fill(Color32::TRANSPARENT) } else { bar };
        let top = egui::Panel::top("files").frame(bar).show(ui, |ui| self.top_bar(ui)).response.rect.height();
        if self.top_height != Some(top) {
            // The bar wrapped onto another number of lines: lay the frame out again at once, not
            // at the next mouse move.
            self.top_height = Some(top);
            ctx.request_discard("the top bar changed height");
        }
        egui::Panel::bottom("status").frame(bar).show(ui, |ui| self.status_bar(ui));
        // A third of the window, 200 to 360 points; collapsible (the Panel button, or drag it shut).
        let width = (0.32 * ui.available_width()).clamp(200.0, 360.0);
        let mut open = self.panel_open;
        egui::Panel::left("controls").frame(bar).resizable(true).default_size(width).min_size(180.0).show_collapsible(
            ui,
            &mut open,
            |ui| {
                // The scroll area fades its ends into the background its frames declare: the
                // panel colour, painted or cleared to.
                let fill = egui::Frame::NONE.fill(ui.visuals().panel_fill);
                let below = egui::UiStackInfo::new(egui::UiKind::Frame).with_frame(fill);
                ui.scope_builder(egui::UiBuilder::new().ui_stack_info(below), |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| match self.mode {
                        Mode::Halftone => self.controls(ui),
                        Mode::Brick => self.brick.panel(ui),
                    });
                });
            },
        );
        self.panel_open = open;
        // The panel's background only where the canvas leaves it showing (and none where the
        // window is cleared to it): each layer over a pixel is shaded again, on the CPU under
        // lavapipe.
        let panel = ui.available_rect_before_wrap();
        let background = ui.painter().add(egui::Shape::Noop);
        let frame = egui::Frame::central_panel(ui.style()).fill(Color32::TRANSPARENT);
        let painted = egui::CentralPanel::default()
            .frame(frame)
            .show(ui, |ui| match self.mode {
                Mode::Halftone => self.central(ui),
                Mode::Brick => {
                    self.brick.canvas(ui);
                    None
                }
            })
            .inner;
        if !self.cleared {
            let fill = ui.visuals().panel_fill;
            let painted = painted.map(|r| whole_pixels(r, ui.pixels_per_point()));
            ui.painter().set(background, fill_around(panel, painted.as_slice(), fill));
        }

        self.log_frame(&ctx, start);
    }

    /// Prints the `--log-timing` lines of the results the previous frame drew: eframe starts this
    /// pass only once that frame's paint and present have returned, so `now` bounds its
    /// presentation from above (under lavapipe the paint takes 12-25 ms after the UI pass).
    fn log_presented(&mut self, now: Instant) {
        for (preview, since, took, drawn) in self.drawn.drain(..) {
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            let what = if preview { "preview " } else { "" };
            println!(
                "wangfab view: change -> {what}displayed {:.1} ms ({what}tiling {:.1} ms, UI pass done at {:.1} ms)",
                ms(now - since),
                ms(took),
                ms(drawn - since)
            );
        }
    }

    fn log_frame(&mut self, ctx: &egui::Context, start: Instant) {
        let now = Instant::now();
        if self.log_timing {
            let since = self.last_frame.map_or(0.0, |t| (now - t).as_secs_f64() * 1e3);
            let render = self
                .canvas
                .last_render
                .take()
                .map_or(String::new(), |d| format!(", view render {:.2} ms", d.as_secs_f64() * 1e3));
            println!(
                "wangfab view: frame {}: ui {:.2} ms, {since:.1} ms since the last frame{render}",
                self.frames,
                (now - start).as_secs_f64() * 1e3
            );
        }
        // The preview of the latest change arrived, and this frame drew it.
        if self.preview
            && let Some(p) = self.pending.as_mut()
            && let Some(took) = p.preview.take()
            && self.log_timing
        {
            self.drawn.push((true, p.since, took, now));
        }
        // The full result of the latest change arrived, and this frame drew it.
        if !self.preview
            && self.pending.as_ref().is_some_and(|p| p.tiling.is_some())
            && let Some(p) = self.pending.take()
            && self.log_timing
        {
            self.drawn.push((false, p.since, p.tiling.unwrap_or_default(), now));
        }
        // The next pass prints them, and begins right after this frame is presented.
        if !self.drawn.is_empty() {
            ctx.request_repaint();
        }
        self.frames += 1;
        self.last_frame = Some(now);
    }

    fn top_bar(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.toggle_value(&mut self.panel_open, "Panel").on_hover_text("show or hide the side panel");
            let label = ui.label("file");
            let field =
                ui.add(egui::TextEdit::singleline(&mut self.path_field).desired_width(160.0)).labelled_by(label.id);
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if enter {
                let p = PathBuf::from(self.path_field.trim());
                self.open_path(&p);
            }
            if ui
                .button("Open")
                .on_hover_text("choose a file in a folder listing (Enter in the field opens the path typed)")
                .clicked()
            {
                let near = PathBuf::from(self.path_field.trim());
                self.browser.show_at(&near);
            }
            let mut chosen = None;
            egui::ComboBox::new("recent", "recent").selected_text("files").show_ui(ui, |ui| {
                for p in &self.recent.paths {
                    if ui.selectable_label(false, p.display().to_string()).clicked() {
                        chosen = Some(p.clone());
                    }
                }
            });
            if let Some(p) = chosen {
                self.open_path(&p);
            }
            ui.separator();
            ui.selectable_value(&mut self.mode, Mode::Halftone, "Halftone mode");
            ui.selectable_value(&mut self.mode, Mode::Brick, "Brick mode");
            ui.separator();
            let label = ui.label("export to");
            ui.add(egui::TextEdit::singleline(&mut self.export_dir).desired_width(90.0)).labelled_by(label.id);
            if ui.button("Export").on_hover_text("plan.json, halftone.png, placement.png, error.png").clicked() {
                self.export();
            }
            if ui.button("Cut files").on_hover_text("SVG/DXF cut files, sheets, guide, BOM into fab/").clicked() {
                self.export_cut_files();
            }
            if ui.button("Screenshot").clicked() {
                let slot = self.screenshot.clone();
                let repaint = ui.ctx().clone();
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Screenshot(egui::ScreenshotCallback::new(
                    move |image| {
                        *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(image);
                        repaint.request_repaint();
                    },
                )));
            }
        });
    }

    fn export(&mut self) {
        let dir = PathBuf::from(self.export_dir.trim());
        let written = match self.mode {
            Mode::Halftone => match &self.scene {
                Some(scene) => write_plan_files(scene, &dir).map_err(|e| e.to_string()),
                None => Err("nothing to export: open an image or a plan first".to_string()),
            },
            Mode::Brick => match &self.brick.answer {
                super::brick::Answer::Solved(board) => write_board_files(board, &dir).map_err(|e| e.to_string()),
                _ => match self.brick.board() {
                    Ok(b) => write_board_files(&b, &dir).map_err(|e| e.to_string()),
                    Err(e) => Err(e.to_string()),
                },
            },
        };
        self.status = match written {
            Ok(files) => {
                format!("wrote {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "))
            }
            Err(e) => e,
        };
    }

    fn export_cut_files(&mut self) {
        let dir = Path::new(self.export_dir.trim()).join("fab");
        self.status = match (&self.scene, self.mode) {
            (Some(scene), Mode::Halftone) => match write_cut_files(scene, &dir) {
                Ok((files, 0)) => format!("wrote {} fabrication files into {}", files.len(), dir.display()),
                Ok((files, v)) => format!(
                    "wrote {} fabrication files into {} ({v} fabrication violations: see the guide)",
                    files.len(),
                    dir.display()
                ),
                Err(e) => e.to_string(),
            },
            _ => "cut files need a tiled plan (halftone mode)".into(),
        };
    }

    fn save_screenshot(&mut self) {
        let image = self.screenshot.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(image) = image {
            let dest = Path::new(self.export_dir.trim()).join("screenshot.png");
            let made = std::fs::create_dir_all(Path::new(self.export_dir.trim())).map_err(|e| e.to_string());
            self.status = match made.and_then(|_| write_image(&image, &dest).map_err(|e| e.to_string())) {
                Ok(()) => format!("wrote {}", dest.display()),
                Err(e) => format!("{}: {e}", dest.display()),
            };
        }
    }

    fn status_bar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if self.mode == Mode::Brick {
                ui.label(self.brick.hover.clone().unwrap_or_else(|| self.brick.status()));
            } else {
                if self.preview {
                    ui.label("preview (low resolution)");
                }
                if let Some(h) = &self.hover {
                    ui.label(h.as_str());
                } else if !self.status.is_empty() {
                    ui.label(self.status.as_str());
                } else if let Some(s) = &self.scene {
                    ui.label(stats::summary(s));
                }
            }
            // The running tiling's progress and Cancel, at the right end. They are laid out, hidden,
            // when nothing runs, so that egui knows their state when a tiling starts: otherwise
            // it draws an extra frame to style them, which under lavapipe takes the CPU from the
            // tiling.
            let running = self.running();
            let layout = egui::Layout::right_to_left(egui::Align::Center);
            let cancel = ui
                .with_layout(layout, |ui| {
                    if !running {
                        ui.set_invisible();
                    }
                    let cancel = ui.button("Cancel").on_hover_text("stop this tiling; the plan shown stays").clicked();
                    let p = &self.worker.progress;
                    let done = p.done.load(std::sync::atomic::Ordering::Relaxed) as f32 / 1000.0;
                    let stage = p.stage.lock().unwrap_or_else(|e| e.into_inner()).clone();
                    ui.add(egui::ProgressBar::new(done.max(0.02)).desired_width(160.0).text(stage));
                    cancel
                })
                .inner;
            if running && cancel {
                self.cancel();
            }
        });
    }

    fn controls(&mut self, ui: &mut Ui) {
        ui.heading("Parameters");
        if self.scene.as_ref().is_some_and(|s| s.psi.is_none()) && self.cols_fixed {
            ui.small("showing the plan as saved: moving a parameter re-tiles its target");
        }
        if self.params.ui(ui, self.cols_fixed) {
            self.submit();
        }
        ui.separator();
        if self.preview {
            ui.heading("Statistics (preview)").on_hover_text(format!(
                "of a low-resolution tiling (about {PREVIEW_SIZE} cells); the full one follows"
            ));
        } else {
            ui.heading("Statistics");
        }
        match &self.scene {
            Some(scene) => {
                stats::ui(ui, scene, &self.times, &self.device);
                ui.small(format!("halftone view supersampled on {}", self.canvas.coverage_name()));
            }
            None => {
                ui.label("open an image, density map, plan, tile set or brick board");
            }
        }
        ui.separator();
        ui.heading("Trade-off");
        if let Some(scene) = plot::ui(ui, &self.sweep, sweep_psis().len(), self.scene.as_deref()) {
            if let Some(psi) = scene.psi {
                self.params.psi = psi;
                self.params.aim = super::params::Aim::Psi;
            }
            // The sweep's tiling is the one these parameters give: shown at once, nothing re-tiled.
            self.generation += 1;
            self.pending = None;
            self.show(scene, false, Times::new());
        }
    }

    /// The view buttons and the canvas; returns the canvas's rectangle when it painted all of it.
    fn central(&mut self, ui: &mut Ui) -> Option<Rect> {
        ui.horizontal(|ui| {
            for v in View::ALL {
                if ui.selectable_label(self.layout == Layout::Single && self.view == v, v.name()).clicked() {
                    self.view = v;
                    self.layout = Layout::Single;
                }
            }
            ui.separator();
            if ui.selectable_label(self.layout == Layout::SideBySide, "Side by side").clicked() {
                self.layout = Layout::SideBySide;
            }
            let split = matches!(self.layout, Layout::Split(_));
            if ui.selectable_label(split, "Split").clicked() && !split {
                self.layout = Layout::Split(0.5);
            }
            if let Layout::Split(f) = &mut self.layout {
                ui.add(egui::Slider::new(f, 0.0..=1.0).show_value(false).text("split"));
            }
            if ui.button("Fit").on_hover_text("the whole wall (F)").clicked() {
                self.canvas.refit();
            }
            let px = self.actual_px();
            let hundred = format!("the halftone at {px} pixels per cell, as Export writes halftone.png (1)");
            if ui.button("100%").on_hover_text(hundred).clicked() {
                self.canvas.show_actual(px, ui.pixels_per_point());
            }
            ui.label(self.canvas.zoom_readout(ui.pixels_per_point())).on_hover_text("+ and - zoom by a level");
        });
        if self.scene.is_some() {
            super::views::legend(ui, if self.layout == Layout::Single { self.view } else { View::Target });
        }
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let Some(scene) = self.scene.clone() else {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "drop an image, a plan, a tile set or a brick board here",
                egui::FontId::proportional(16.0),
                Color32::GRAY,
            );
            return None;
        };
        // The rectangles the camera maps into, and which view each shows.
        let panes: Vec<(Rect, View)> = match self.layout {
            Layout::Single | Layout::Split(_) => vec![(rect, self.view)],
            Layout::SideBySide => {
                let mid = rect.center().x;
                vec![
                    (Rect::from_min_max(rect.min, pos2(mid - 2.0, rect.max.y)), View::Target),
                    (Rect::from_min_max(pos2(mid + 2.0, rect.min.y), rect.max), View::Halftone),
                ]
            }
        };
        self.canvas_on_device();
        self.canvas_rect = Some(rect);
        self.canvas.follow_grid(scene.cols(), scene.rows(), panes[0].0.size(), ui.pixels_per_point());
        let pointer = response.hover_pos();
        let pane = pointer.and_then(|p| panes.iter().find(|(r, _)| r.contains(p))).map_or(panes[0].0, |(r, _)| *r);
        if !self.drag_split(ui, &response, rect) && self.canvas.camera.handle(ui, &response, pane, response.dragged()) {
            self.canvas.moved = true;
        }
        self.zoom_keys(ui, pane);
        let painter = ui.painter_at(rect);
        // Grey where no texture lies, set once the textures say what they covered.
        let background = painter.add(egui::Shape::Noop);
        let grid = (scene.cols(), scene.rows());
        let covered: Vec<Rect> = match self.layout {
            Layout::Split(f) => {
                self.canvas.prepare(ui, &scene, self.scene_id, View::Target, rect);
                self.canvas.prepare(ui, &scene, self.scene_id, View::Halftone, rect);
                let x = rect.min.x + f * rect.width();
                let (halftone, target) = (
                    Rect::from_min_max(rect.min, pos2(x, rect.max.y)),
                    Rect::from_min_max(pos2(x, rect.min.y), rect.max),
                );
                let covered = [
                    self.canvas.paint(ui, View::Halftone, rect, halftone, grid),
                    self.canvas.paint(ui, View::Target, rect, target, grid),
                ];
                painter.line_segment([pos2(x, rect.min.y), pos2(x, rect.max.y)], (2.0, Color32::from_rgb(220, 40, 40)));
                covered.into_iter().flatten().collect()
            }
            _ => panes
                .iter()
                .filter_map(|&(r, v)| {
                    self.canvas.prepare(ui, &scene, self.scene_id, v, r);
                    self.canvas.paint(ui, v, r, r, grid)
                })
                .collect(),
        };
        painter.set(background, fill_around(rect, &covered, Color32::from_gray(60)));
        if let Some(why) = self.canvas.fallback.take() {
            self.status = why;
        }
        let hovered = pointer.and_then(|p| self.canvas.cell_at(pane, p, scene.cols(), scene.rows()));
        if let Some((c, r)) = hovered {
            // The hovered piece, outlined in every pane.
            let p = &scene.plan.placements[scene.owner[r * scene.cols() + c] as usize];
            let k = scene.size[r * scene.cols() + c] as f32;
            for &(pane, _) in &panes {
                let min = self.canvas.camera.to_screen(pane, pos2(p.col as f32, p.row as f32));
                let max = self.canvas.camera.to_screen(pane, pos2(p.col as f32 + k, p.row as f32 + k));
                let outline = egui::Stroke::new(2.0, Color32::from_rgb(255, 60, 200));
                ui.painter_at(pane).rect_stroke(Rect::from_min_max(min, max), 0.0, outline, egui::StrokeKind::Outside);
            }
        }
        self.hover = hovered.map(|(c, r)| describe(&scene, c, r));
        Some(rect)
    }
}

impl Viewer {
    /// Pixels per cell of "100%": those of the `halftone.png` that Export writes of the scene.
    fn actual_px(&self) -> usize {
        self.scene.as_ref().map_or(crate::export::default_px(1, 1), |s| crate::export::default_px(s.cols(), s.rows()))
    }

    /// Drags the split divider when a drag starts within a few points of it; true while it does
    /// (the camera does not pan then).
    fn drag_split(&mut self, ui: &Ui, response: &egui::Response, rect: Rect) -> bool {
        let Layout::Split(f) = &mut self.layout else { return false };
        let x = rect.min.x + *f * rect.width();
        let near = |p: Option<egui::Pos2>| p.is_some_and(|p| (p.x - x).abs() <= 6.0);
        if response.drag_started() && near(ui.input(|i| i.pointer.press_origin())) {
            self.dragging_split = true;
        }
        if !response.dragged() {
            self.dragging_split = false;
        }
        if self.dragging_split
            && let Some(p) = response.interact_pointer_pos()
        {
            *f = ((p.x - rect.min.x) / rect.width()).clamp(0.0, 1.0);
        }
        if near(response.hover_pos()) || self.dragging_split {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        self.dragging_split
    }

    /// F fits, 1 shows 100%, + and - zoom by a level (unless a text field has the keyboard).
    fn zoom_keys(&mut self, ui: &Ui, pane: Rect) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let ppp = ui.pixels_per_point();
        let (fit, actual, zoom_in, zoom_out) = ui.input(|i| {
            (
                i.key_pressed(egui::Key::F),
                i.key_pressed(egui::Key::Num1),
                i.key_pressed(egui::Key::Plus) || i.key_pressed(egui::Key::Equals),
                i.key_pressed(egui::Key::Minus),
            )
        });
        if fit {
            self.canvas.refit();
        }
        if actual {
            self.canvas.show_actual(self.actual_px(), ppp);
        }
        if zoom_in || zoom_out {
            self.canvas.step_zoom(pane, zoom_in, ppp);
        }
    }

    /// Supersamples the halftone view where the device parameter says, as matching does: the
    /// window's device for the GPU (the automatic choice takes it when it is a hardware GPU).
    fn canvas_on_device(&mut self) {
        if self.canvas_device == Some(self.params.device) {
            return;
        }
        self.canvas_device = Some(self.params.device);
        let gpu = self.gpu.clone();
        let coverage = match Place::choose(self.params.device, || gpu.ok_or(GpuError::NoAdapter)) {
            Ok(place) => place.rasterizer(),
            Err(e) => {
                self.status = format!("halftone view on the CPU: {e}");
                Box::new(CpuCoverage)
            }
        };
        self.canvas.set_coverage(coverage);
    }
}

impl eframe::App for Viewer {
    /// The panel colour, so that a viewer made [`ViewerOptions::cleared`] paints no panel
    /// background.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        Viewer::ui(self, ui);
    }
}

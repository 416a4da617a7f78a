//! The Open dialog: a folder listing in a window of the viewer's own (the file-dialog crates for
//! egui target egui 0.36; this viewer is on 0.37, and a native dialog needs a desktop portal that
//! a bare X server or a remote session lacks). Folders first, then the files the viewer opens
//! (images, density fields, plans, tile sets and brick boards), each sorted by name; a click on a
//! folder enters it, on a file opens it.

use std::path::{Path, PathBuf};

use egui::Context;

/// File extensions the viewer opens (see [`super::source::open`]), lower case.
const OPENS: [&str; 7] = ["png", "jpg", "jpeg", "tif", "tiff", "npy", "json"];

/// One row of the listing.
struct Entry {
    name: String,
    path: PathBuf,
    folder: bool,
}

/// The dialog's state: shown or not, the folder listed and its rows (hidden and empty at first).
#[derive(Default)]
pub struct Browser {
    pub shown: bool,
    dir: PathBuf,
    entries: Vec<Entry>,
    /// Why the folder could not be listed.
    error: Option<String>,
}

impl Browser {
    /// Shows the dialog on the folder of `near` (a file or folder; else the working folder).
    pub fn show_at(&mut self, near: &Path) {
        let dir = if near.is_dir() { near.to_path_buf() } else { near.parent().unwrap_or(Path::new("")).to_path_buf() };
        let dir = if dir.as_os_str().is_empty() || !dir.is_dir() { PathBuf::from(".") } else { dir };
        self.enter(dir);
        self.shown = true;
    }

    /// The folder listed.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn enter(&mut self, dir: PathBuf) {
        self.dir = std::fs::canonicalize(&dir).unwrap_or(dir);
        self.entries.clear();
        self.error = None;
        match std::fs::read_dir(&self.dir) {
            Ok(read) => {
                for e in read.flatten() {
                    let path = e.path();
                    let folder = path.is_dir();
                    let opens = path
                        .extension()
                        .and_then(|x| x.to_str())
                        .is_some_and(|x| OPENS.contains(&x.to_ascii_lowercase().as_str()));
                    if folder || opens {
                        let name = e.file_name().to_string_lossy().into_owned();
                        self.entries.push(Entry { name, path, folder });
                    }
                }
                self.entries.sort_by(|a, b| b.folder.cmp(&a.folder).then_with(|| a.name.cmp(&b.name)));
            }
            Err(e) => self.error = Some(format!("{}: {e}", self.dir.display())),
        }
    }

    /// Draws the dialog when shown; returns the file chosen (and hides the dialog then).
    pub fn ui(&mut self, ctx: &Context) -> Option<PathBuf> {
        if !self.shown {
            return None;
        }
        let mut chosen = None;
        let mut go = None;
        let mut shown = true;
        egui::Window::new("Open a file").open(&mut shown).collapsible(false).default_width(420.0).show(ctx, |ui| {
            ui.horizontal(|ui| {
                if ui.button("Up").on_hover_text("the folder above").clicked()
                    && let Some(parent) = self.dir.parent()
                {
                    go = Some(parent.to_path_buf());
                }
                ui.label(self.dir.display().to_string());
            });
            ui.label("images (PNG, JPEG, TIFF), density fields (.npy), plans, tile sets and brick boards (.json)");
            ui.separator();
            if let Some(e) = &self.error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            egui::ScrollArea::vertical().max_height(360.0).show(ui, |ui| {
                for e in &self.entries {
                    let label = if e.folder { format!("{}/", e.name) } else { e.name.clone() };
                    if ui.selectable_label(false, label).clicked() {
                        if e.folder {
                            go = Some(e.path.clone());
                        } else {
                            chosen = Some(e.path.clone());
                        }
                    }
                }
                if self.entries.is_empty() && self.error.is_none() {
                    ui.label("no folders or files the viewer opens here");
                }
            });
        });
        if let Some(dir) = go {
            self.enter(dir);
        }
        self.shown = shown && chosen.is_none();
        chosen
    }
}

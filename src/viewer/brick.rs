//! Brick mode: a board (opened from a `wangfab-brick/1` file or new), painted with the mouse
//! (cells to tile, holes, hand-placed tiles) as in a paint program (a stroke paints every cell it
//! crosses, a click paints one, Ctrl+Z / Ctrl+Shift+Z undo and redo strokes and parameter
//! changes) and solved live after every stroke; when no tiling exists, the solver's message and
//! the conflicting cell, highlighted; when the board breaks a rule, the cells that break it.

use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Ui};

use super::canvas::Camera;

use crate::brick::{Board, BoardError, BoundaryLeg, Cell, Tile, solve};

/// What a stroke paints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Cells to be tiled.
    Region,
    /// Cells off the board.
    Hole,
    /// The brush tile, hand-placed.
    Place,
}

/// The solver's answer for the current board.
pub enum Answer {
    Solved(Board),
    /// No tiling (or undecided): the message and the cell where the conditions conflict.
    Unsolved {
        message: String,
        cell: Option<(usize, usize)>,
    },
    /// Not a valid board (e.g. a hand-placed tile that disagrees with its neighbour): the
    /// message and the cells it names.
    Invalid {
        message: String,
        cells: Vec<(usize, usize)>,
    },
}

/// The cells a board error names.
fn error_cells(e: &BoardError) -> Vec<(usize, usize)> {
    match *e {
        BoardError::PlacedConflict { a, b } => vec![a, b],
        BoardError::TileColor { col, row, .. }
        | BoardError::NotBrick { col, row, .. }
        | BoardError::BoundaryOffCell { col, row, .. }
        | BoardError::BoundaryInner { col, row, .. }
        | BoardError::BoundaryColor { col, row, .. }
        | BoardError::BoundaryConflict { col, row, .. } => vec![(col, row)],
        _ => Vec::new(),
    }
}

/// What undo restores: the board and the solver's parameters.
#[derive(Clone, PartialEq)]
struct Snapshot {
    cols: usize,
    rows: usize,
    colors: usize,
    periodic: bool,
    cells: Vec<Cell>,
    boundary: Vec<BoundaryLeg>,
    seed: u64,
}

/// Undo steps kept.
const MAX_UNDO: usize = 200;

pub struct BrickEditor {
    pub cols: usize,
    pub rows: usize,
    pub colors: usize,
    pub periodic: bool,
    pub cells: Vec<Cell>,
    pub boundary: Vec<BoundaryLeg>,
    pub tool: Tool,
    /// The brush tile's legs [east, north, west, south].
    pub brush: [u8; 4],
    pub seed: u64,
    pub answer: Answer,
    /// Size of a new board.
    new_size: (usize, usize),
    /// Where the board was last drawn (screen points).
    pub board_rect: Option<Rect>,
    /// The states before each edit (newest last), and the undone ones.
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    /// The cell the stroke in progress painted last.
    stroke: Option<(usize, usize)>,
    /// "New board" was pressed with edits to lose: asking.
    confirm_new: bool,
    /// The last edit changed the seed or the colours (the next such change joins its step).
    param_run: bool,
    /// The view of the board; the board and canvas size it was fitted to; whether the user has
    /// zoomed or panned since (then it is not fitted again).
    pub camera: Camera,
    fitted: Option<(usize, usize, egui::Vec2)>,
    moved: bool,
    /// The cell under the pointer, described.
    pub hover: Option<String>,
}

/// Leg colours (up to 8 distinct, then repeating).
const PALETTE: [Color32; 8] = [
    Color32::from_rgb(230, 80, 60),
    Color32::from_rgb(70, 130, 220),
    Color32::from_rgb(250, 200, 60),
    Color32::from_rgb(90, 180, 90),
    Color32::from_rgb(170, 100, 200),
    Color32::from_rgb(60, 190, 190),
    Color32::from_rgb(240, 140, 190),
    Color32::from_rgb(140, 110, 80),
];

impl Default for BrickEditor {
    fn default() -> Self {
        let (cols, rows) = (16, 10);
        let mut e = BrickEditor {
            cols,
            rows,
            colors: 3,
            periodic: false,
            cells: vec![Cell::Free; cols * rows],
            boundary: Vec::new(),
            tool: Tool::Hole,
            brush: [0, 1, 0, 2],
            seed: 0,
            answer: Answer::Invalid { message: String::new(), cells: Vec::new() },
            new_size: (cols, rows),
            board_rect: None,
            undo: Vec::new(),
            redo: Vec::new(),
            stroke: None,
            confirm_new: false,
            param_run: false,
            camera: Camera::default(),
            fitted: None,
            moved: false,
            hover: None,
        };
        e.solve();
        e
    }
}

impl BrickEditor {
    /// Edits `board` (its boundary constraints are kept while they stay valid).
    pub fn open(board: &Board) -> Self {
        let (cols, rows) = (board.cols(), board.rows());
        let cells = (0..rows).flat_map(|r| (0..cols).map(move |c| (c, r))).map(|(c, r)| board.cell(c, r)).collect();
        let mut e = BrickEditor {
            cols,
            rows,
            colors: board.colors(),
            periodic: board.periodic(),
            cells,
            boundary: board.boundary().to_vec(),
            new_size: (cols, rows),
            ..Default::default()
        };
        e.solve();
        e
    }

    /// The current cells as a board, if valid.
    pub fn board(&self) -> Result<Board, BoardError> {
        Board::new(self.cols, self.rows, self.colors, self.periodic, &self.cells, self.boundary.clone())
    }

    /// Solves the board as it stands.
    pub fn solve(&mut self) {
        self.answer = match self.board() {
            Err(e) => Answer::Invalid { message: e.to_string(), cells: error_cells(&e) },
            Ok(board) => match solve(&board, self.seed) {
                Ok(solved) => Answer::Solved(solved),
                Err(u) => {
                    let cell = match &u.component.outcome {
                        crate::brick::Outcome::NoTiling { cell, .. } => Some(*cell),
                        _ => Some(u.component.first_cell),
                    };
                    Answer::Unsolved { message: u.to_string(), cell }
                }
            },
        };
    }

    /// One line: what the solver says.
    pub fn status(&self) -> String {
        match &self.answer {
            Answer::Solved(b) => format!("tiled: {} x {} board, {} colours", b.cols(), b.rows(), b.colors()),
            Answer::Unsolved { message, .. } => message.clone(),
            Answer::Invalid { message, .. } => format!("not a valid board: {message}"),
        }
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            cols: self.cols,
            rows: self.rows,
            colors: self.colors,
            periodic: self.periodic,
            cells: self.cells.clone(),
            boundary: self.boundary.clone(),
            seed: self.seed,
        }
    }

    fn restore(&mut self, s: Snapshot) {
        self.param_run = false;
        (self.cols, self.rows, self.colors, self.periodic, self.seed) = (s.cols, s.rows, s.colors, s.periodic, s.seed);
        (self.cells, self.boundary) = (s.cells, s.boundary);
        self.brush = self.brush.map(|c| c.min((self.colors - 1) as u8));
        self.solve();
    }

    /// Remembers the state before an edit, for undo.
    fn begin_edit(&mut self) {
        self.param_run = false;
        self.undo.push(self.snapshot());
        if self.undo.len() > MAX_UNDO {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Forgets the last remembered state when the edit after it changed nothing.
    fn end_edit(&mut self) {
        if self.undo.last().is_some_and(|s| *s == self.snapshot()) {
            self.undo.pop();
        }
    }

    /// Whether there are edits that a new board would lose.
    pub fn edited(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Undoes the last edit; false when there is none.
    pub fn undo(&mut self) -> bool {
        let Some(s) = self.undo.pop() else { return false };
        self.redo.push(self.snapshot());
        self.restore(s);
        true
    }

    /// Redoes the last undone edit; false when there is none.
    pub fn redo(&mut self) -> bool {
        let Some(s) = self.redo.pop() else { return false };
        self.undo.push(self.snapshot());
        self.restore(s);
        true
    }

    /// Whether the tool can paint: a hand-placed tile must be a brick tile.
    pub fn can_paint(&self) -> bool {
        self.tool != Tool::Place || crate::brick::tiles::is_brick(self.brush)
    }

    /// Paints `cells` with the tool (holes and cells to tile leave hand-placed tiles alone; the
    /// region tool erases them), then solves once; returns whether anything changed.
    pub fn paint_cells(&mut self, cells: &[(usize, usize)]) -> bool {
        if !self.can_paint() {
            return false;
        }
        let mut changed = false;
        for &(col, row) in cells {
            let i = row * self.cols + col;
            let new = match (self.tool, self.cells[i]) {
                (Tool::Hole, Cell::Placed(_)) => continue,
                (Tool::Hole, _) => Cell::Off,
                (Tool::Region, _) => Cell::Free,
                (Tool::Place, _) => Cell::Placed(Tile(self.brush)),
            };
            changed |= self.cells[i] != new;
            self.cells[i] = new;
        }
        if changed {
            self.prune_boundary();
            self.solve();
        }
        changed
    }

    /// Paints one cell (see [`paint_cells`](Self::paint_cells)), as one undoable edit.
    pub fn paint(&mut self, col: usize, row: usize) -> bool {
        self.begin_edit();
        let changed = self.paint_cells(&[(col, row)]);
        self.end_edit();
        changed
    }

    /// A new empty board of the size set in the panel, as one undoable edit.
    fn new_board(&mut self) {
        self.begin_edit();
        (self.cols, self.rows) = self.new_size;
        self.cells = vec![Cell::Free; self.cols * self.rows];
        self.boundary.clear();
        self.solve();
    }

    /// Ctrl+Z undoes, Ctrl+Shift+Z (or Ctrl+Y) redoes.
    pub fn shortcuts(&mut self, ui: &Ui) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let redo = [
            KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z),
            KeyboardShortcut::new(Modifiers::COMMAND, Key::Y),
        ];
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        if ui.input_mut(|i| redo.iter().any(|s| i.consume_shortcut(s))) {
            self.redo();
        } else if ui.input_mut(|i| i.consume_shortcut(&undo)) {
            self.undo();
        }
    }

    /// Drops boundary constraints that no longer lead off the board.
    fn prune_boundary(&mut self) {
        let (cols, rows) = (self.cols as isize, self.rows as isize);
        let on = |c: isize, r: isize, cells: &[Cell]| {
            c >= 0 && r >= 0 && c < cols && r < rows && cells[(r * cols + c) as usize] != Cell::Off
        };
        if self.periodic {
            return;
        }
        let cells = self.cells.clone();
        self.boundary.retain(|l| {
            let (dc, dr) = l.side.offset();
            let (c, r) = (l.col as isize, l.row as isize);
            on(c, r, &cells) && !on(c + dc, r + dr, &cells)
        });
    }

    /// The side panel: tools, brush, board size, solver status.
    pub fn panel(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.label("paint");
            ui.radio_value(&mut self.tool, Tool::Region, "region");
            ui.radio_value(&mut self.tool, Tool::Hole, "hole");
            ui.radio_value(&mut self.tool, Tool::Place, "tile");
        });
        ui.horizontal(|ui| {
            ui.label("brush");
            let max = (self.colors - 1) as u8;
            for (leg, name) in self.brush.iter_mut().zip(["e", "n", "w", "s"]) {
                let label = ui.label(name);
                ui.add(egui::DragValue::new(leg).range(0..=max)).labelled_by(label.id);
            }
        });
        if !crate::brick::tiles::is_brick(self.brush) {
            let why = "not a brick tile (e = w xor n = s): the tile brush does not paint";
            ui.colored_label(Color32::from_rgb(200, 80, 40), why);
        }
        ui.horizontal(|ui| {
            let label = ui.label("cols");
            ui.add(egui::DragValue::new(&mut self.new_size.0).range(1..=256)).labelled_by(label.id);
            let label = ui.label("rows");
            ui.add(egui::DragValue::new(&mut self.new_size.1).range(1..=256)).labelled_by(label.id);
            if ui.button("New board").on_hover_text("an empty board of this size (undoable)").clicked() {
                if self.edited() {
                    self.confirm_new = true;
                } else {
                    self.new_board();
                }
            }
        });
        if self.confirm_new {
            ui.horizontal(|ui| {
                ui.colored_label(Color32::from_rgb(230, 170, 60), "discard the edits?");
                if ui.button("Discard").clicked() {
                    self.confirm_new = false;
                    self.new_board();
                }
                if ui.button("Keep").clicked() {
                    self.confirm_new = false;
                }
            });
        }
        ui.horizontal(|ui| {
            if ui.add_enabled(!self.undo.is_empty(), egui::Button::new("Undo")).on_hover_text("Ctrl+Z").clicked() {
                self.undo();
            }
            if ui.add_enabled(!self.redo.is_empty(), egui::Button::new("Redo")).on_hover_text("Ctrl+Shift+Z").clicked()
            {
                self.redo();
            }
        });
        let before = self.snapshot();
        let label = ui.label("seed");
        let mut changed = ui.add(egui::DragValue::new(&mut self.seed)).labelled_by(label.id).changed();
        changed |= ui.add(egui::Slider::new(&mut self.colors, 3..=8).text("colours")).changed();
        if changed {
            // A drag over a parameter's values is one undo step.
            if !self.param_run {
                self.undo.push(before);
                self.redo.clear();
            }
            self.param_run = true;
            self.brush = self.brush.map(|c| c.min((self.colors - 1) as u8));
            self.solve();
        }
        ui.horizontal_wrapped(|ui| {
            ui.label("leg colours");
            for c in 0..self.colors {
                super::views::swatch(ui, PALETTE[c % PALETTE.len()], &c.to_string());
            }
        });
        ui.label(self.status());
    }

    /// The board, painted with the primary button; the wheel zooms about the pointer, the
    /// secondary or middle button pans, F fits, and the pointer's cell is described.
    pub fn canvas(&mut self, ui: &mut Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let ppp = ui.pixels_per_point();
        let (cols, rows) = (self.cols, self.rows);
        let refit = ui.input(|i| i.key_pressed(egui::Key::F)) && !ui.ctx().egui_wants_keyboard_input();
        if refit {
            self.moved = false;
        }
        if !self.moved && self.fitted != Some((cols, rows, rect.size())) || refit {
            self.camera = Camera::fit(cols, rows, rect.size(), ppp);
            self.fitted = Some((cols, rows, rect.size()));
        }
        let pan =
            response.dragged_by(egui::PointerButton::Secondary) || response.dragged_by(egui::PointerButton::Middle);
        if self.camera.handle(ui, &response, rect, pan) {
            self.moved = true;
        }
        let camera = self.camera;
        let board = Rect::from_min_max(
            camera.to_screen(rect, egui::pos2(0.0, 0.0)),
            camera.to_screen(rect, egui::pos2(cols as f32, rows as f32)),
        );
        self.board_rect = Some(board);
        self.shortcuts(ui);
        let cell_of = |p: Pos2| {
            let at = camera.to_cell(rect, p);
            (at.x >= 0.0 && at.y >= 0.0 && (at.x as usize) < cols && (at.y as usize) < rows)
                .then_some((at.x as usize, at.y as usize))
        };
        // A stroke: from the press on the board to the release, painting every cell on the line
        // between successive pointer positions; a click is a stroke of one cell.
        let (down, pos) = ui.input(|i| (i.pointer.primary_down(), i.pointer.interact_pos()));
        let pressed = (down && response.is_pointer_button_down_on()) || response.clicked();
        if pressed
            && self.stroke.is_none()
            && let Some(cell) = pos.and_then(cell_of)
        {
            self.begin_edit();
            self.paint_cells(&[cell]);
            self.stroke = Some(cell);
        }
        if let (Some(from), Some(p)) = (self.stroke, pos) {
            let at = camera.to_cell(rect, p);
            let to = (at.x.clamp(0.0, cols as f32 - 1.0) as usize, at.y.clamp(0.0, rows as f32 - 1.0) as usize);
            if to != from {
                self.paint_cells(&line(from, to));
                self.stroke = Some(to);
            }
        }
        if self.stroke.is_some() && !down {
            self.stroke = None;
            self.end_edit();
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(28));
        let shown = match &self.answer {
            Answer::Solved(b) => Some(b),
            _ => None,
        };
        let cell_rect = |c: usize, r: usize| {
            Rect::from_min_max(
                camera.to_screen(rect, egui::pos2(c as f32, r as f32)),
                camera.to_screen(rect, egui::pos2(c as f32 + 1.0, r as f32 + 1.0)),
            )
        };
        let Some(visible) = camera.visible(rect, cols, rows) else { return };
        for r in visible.row..visible.row + visible.rows {
            for c in visible.col..visible.col + visible.cols {
                let at = cell_rect(c, r);
                match shown.map_or(self.cells[r * cols + c], |b| b.cell(c, r)) {
                    Cell::Off => {
                        painter.rect_filled(at, 0.0, Color32::from_gray(40));
                    }
                    Cell::Free => {
                        painter.rect_filled(at, 0.0, Color32::from_gray(215));
                    }
                    Cell::Placed(Tile(legs)) => draw_tile(&painter, at, legs),
                }
                if matches!(self.cells[r * cols + c], Cell::Placed(_)) {
                    painter.rect_stroke(at.shrink(1.0), 0.0, Stroke::new(2.0, Color32::BLACK), StrokeKind::Inside);
                }
            }
        }
        let bad: Vec<(usize, usize)> = match &self.answer {
            Answer::Unsolved { cell: Some(cell), .. } => vec![*cell],
            Answer::Invalid { cells, .. } => cells.clone(),
            _ => Vec::new(),
        };
        for (c, r) in bad {
            painter.rect_stroke(cell_rect(c, r), 0.0, Stroke::new(3.0, Color32::RED), StrokeKind::Inside);
        }
        self.hover = response.hover_pos().and_then(cell_of).map(|(c, r)| {
            painter.rect_stroke(
                cell_rect(c, r),
                0.0,
                Stroke::new(2.0, Color32::from_rgb(255, 60, 200)),
                StrokeKind::Outside,
            );
            self.describe(c, r)
        });
    }

    /// One line about cell (c, r): what it is and, when tiled, its legs.
    pub fn describe(&self, c: usize, r: usize) -> String {
        let legs = |[e, n, w, s]: [u8; 4]| format!("e {e}, n {n}, w {w}, s {s}");
        let shown = match &self.answer {
            Answer::Solved(b) => Some(b.cell(c, r)),
            _ => None,
        };
        match (self.cells[r * self.cols + c], shown) {
            (Cell::Off, _) => format!("cell ({c}, {r}): hole"),
            (Cell::Placed(Tile(t)), _) => format!("cell ({c}, {r}): hand-placed tile {}", legs(t)),
            (Cell::Free, Some(Cell::Placed(Tile(t)))) => format!("cell ({c}, {r}): tiled {}", legs(t)),
            (Cell::Free, _) => format!("cell ({c}, {r}): to tile"),
        }
    }
}

/// The cells of the 8-connected line from `a` to `b` (both included; Bresenham).
fn line(a: (usize, usize), b: (usize, usize)) -> Vec<(usize, usize)> {
    let (mut x, mut y) = (a.0 as isize, a.1 as isize);
    let (x1, y1) = (b.0 as isize, b.1 as isize);
    let (dx, dy) = ((x1 - x).abs(), -(y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    let mut err = dx + dy;
    let mut out = vec![(x as usize, y as usize)];
    while (x, y) != (x1, y1) {
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
        out.push((x as usize, y as usize));
    }
    out
}

/// A tile as four triangles meeting in its centre, one per leg, coloured by the leg's colour.
fn draw_tile(painter: &egui::Painter, rect: Rect, [e, n, w, s]: [u8; 4]) {
    let c = rect.center();
    let (tl, tr, bl, br) = (rect.left_top(), rect.right_top(), rect.left_bottom(), rect.right_bottom());
    let tri = |a: Pos2, b: Pos2, colour: u8| {
        egui::Shape::convex_polygon(vec![a, b, c], PALETTE[colour as usize % PALETTE.len()], Stroke::NONE)
    };
    painter.add(tri(tr, br, e));
    painter.add(tri(tl, tr, n));
    painter.add(tri(bl, tl, w));
    painter.add(tri(br, bl, s));
    let edge = Stroke::new(0.5, Color32::from_gray(60));
    painter.line_segment([tl, br], edge);
    painter.line_segment([tr, bl], edge);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each step of the line moves to a neighbouring cell (8-connected) and it ends at `b`.
    #[test]
    fn lines_are_connected_and_reach_their_end() {
        for (a, b) in [((0, 0), (7, 3)), ((5, 5), (0, 9)), ((3, 3), (3, 3)), ((9, 0), (0, 0)), ((2, 8), (2, 1))] {
            let l = line(a, b);
            assert_eq!((l[0], *l.last().unwrap()), (a, b));
            let steps = (a.0.abs_diff(b.0)).max(a.1.abs_diff(b.1));
            assert_eq!(l.len(), steps + 1, "{a:?} -> {b:?}");
            for w in l.windows(2) {
                assert!(w[0].0.abs_diff(w[1].0) <= 1 && w[0].1.abs_diff(w[1].1) <= 1, "{a:?} -> {b:?}: {w:?}");
            }
        }
    }

    #[test]
    fn strokes_undo_and_redo_and_invalid_brushes_do_not_paint() {
        let mut e = BrickEditor::default();
        let fresh = e.cells.clone();
        e.tool = Tool::Hole;
        e.begin_edit();
        e.paint_cells(&line((0, 0), (5, 0)));
        e.end_edit();
        assert!((0..6).all(|c| e.cells[c] == Cell::Off));
        assert!(e.undo());
        assert_eq!(e.cells, fresh);
        assert!(e.redo());
        assert_eq!(e.cells[3], Cell::Off);
        e.tool = Tool::Place;
        e.brush = [0, 0, 0, 0];
        assert!(!e.paint(8, 8), "e = w and n = s is no brick tile");
        e.brush = [0, 1, 0, 2];
        assert!(e.paint(8, 8));
        e.tool = Tool::Hole;
        assert!(!e.paint(8, 8), "holes leave hand-placed tiles alone");
        assert_eq!(e.undo.len(), 2, "one step per edit that changed something");
    }
}

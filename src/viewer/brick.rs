//! Brick mode: a board (opened from a `wangfab-brick/1` file or new), painted with the mouse
//! (cells to tile, holes, hand-placed tiles) and solved live after every stroke; when no tiling
//! exists, the solver's message and the conflicting cell, highlighted.

use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Ui, vec2};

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
    /// Not a valid board (e.g. a hand-placed tile that disagrees with its neighbour).
    Invalid(String),
}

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
            answer: Answer::Invalid(String::new()),
            new_size: (cols, rows),
            board_rect: None,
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
            Err(e) => Answer::Invalid(e.to_string()),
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
            Answer::Invalid(e) => format!("not a valid board: {e}"),
        }
    }

    /// Paints `cell` with the tool; returns whether anything changed.
    pub fn paint(&mut self, col: usize, row: usize) -> bool {
        let new = match self.tool {
            Tool::Region => Cell::Free,
            Tool::Hole => Cell::Off,
            Tool::Place => Cell::Placed(Tile(self.brush)),
        };
        let i = row * self.cols + col;
        if self.cells[i] == new {
            return false;
        }
        self.cells[i] = new;
        self.prune_boundary();
        self.solve();
        true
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
            ui.label("tile");
            let max = (self.colors - 1) as u8;
            for (leg, name) in self.brush.iter_mut().zip(["e", "n", "w", "s"]) {
                let label = ui.label(name);
                ui.add(egui::DragValue::new(leg).range(0..=max)).labelled_by(label.id);
            }
        });
        if !crate::brick::tiles::is_brick(self.brush) {
            ui.colored_label(Color32::from_rgb(200, 80, 40), "not a brick tile (e = w xor n = s)");
        }
        ui.horizontal(|ui| {
            let label = ui.label("cols");
            ui.add(egui::DragValue::new(&mut self.new_size.0).range(1..=256)).labelled_by(label.id);
            let label = ui.label("rows");
            ui.add(egui::DragValue::new(&mut self.new_size.1).range(1..=256)).labelled_by(label.id);
            if ui.button("New board").clicked() {
                (self.cols, self.rows) = self.new_size;
                self.cells = vec![Cell::Free; self.cols * self.rows];
                self.boundary.clear();
                self.solve();
            }
        });
        let label = ui.label("seed");
        let mut changed = ui.add(egui::DragValue::new(&mut self.seed)).labelled_by(label.id).changed();
        changed |= ui.add(egui::Slider::new(&mut self.colors, 3..=8).text("colours")).changed();
        if changed {
            self.brush = self.brush.map(|c| c.min((self.colors - 1) as u8));
            self.solve();
        }
        ui.label(self.status());
    }

    /// The board, painted with the mouse.
    pub fn canvas(&mut self, ui: &mut Ui) {
        let avail = ui.available_rect_before_wrap();
        let unit = (avail.width() / self.cols as f32).min(avail.height() / self.rows as f32).max(1.0);
        let size = vec2(unit * self.cols as f32, unit * self.rows as f32);
        let rect = Rect::from_min_size(avail.min, size);
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        self.board_rect = Some(rect);
        if response.is_pointer_button_down_on()
            && let Some(p) = ui.input(|i| i.pointer.interact_pos())
        {
            let (c, r) = (((p.x - rect.min.x) / unit) as isize, ((p.y - rect.min.y) / unit) as isize);
            if c >= 0 && r >= 0 && (c as usize) < self.cols && (r as usize) < self.rows {
                self.paint(c as usize, r as usize);
            }
        }
        let painter = ui.painter_at(rect);
        let shown = match &self.answer {
            Answer::Solved(b) => Some(b),
            _ => None,
        };
        for r in 0..self.rows {
            for c in 0..self.cols {
                let min = rect.min + vec2(c as f32 * unit, r as f32 * unit);
                let cell_rect = Rect::from_min_size(min, vec2(unit, unit));
                let cell = shown.map_or(self.cells[r * self.cols + c], |b| b.cell(c, r));
                match cell {
                    Cell::Off => {
                        painter.rect_filled(cell_rect, 0.0, Color32::from_gray(40));
                    }
                    Cell::Free => {
                        painter.rect_filled(cell_rect, 0.0, Color32::from_gray(215));
                    }
                    Cell::Placed(Tile(legs)) => draw_tile(&painter, cell_rect, legs),
                }
                if matches!(self.cells[r * self.cols + c], Cell::Placed(_)) {
                    painter.rect_stroke(
                        cell_rect.shrink(1.0),
                        0.0,
                        Stroke::new(2.0, Color32::BLACK),
                        StrokeKind::Inside,
                    );
                }
            }
        }
        if let Answer::Unsolved { cell: Some((c, r)), .. } = self.answer {
            let min = rect.min + vec2(c as f32 * unit, r as f32 * unit);
            let bad = Rect::from_min_size(min, vec2(unit, unit));
            painter.rect_stroke(bad, 0.0, Stroke::new(3.0, Color32::RED), StrokeKind::Inside);
        }
    }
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

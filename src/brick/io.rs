//! The board file `wangfab-brick/1` (JSON), used for input and output alike:
//!
//! ```text
//! { "format": "wangfab-brick/1", "cols": W, "rows": H, "colors": C, "periodic": false,
//!   "cells": [ H rows of W entries: null (not on the board), "free" (to be tiled),
//!              or [e, n, w, s] (a hand-placed tile) ],
//!   "boundary": [ {"col": x, "row": y, "side": "east"|"north"|"west"|"south", "color": c} ] }
//! ```
//!
//! Rows grow downwards (north is row − 1). A solved board is the same document with every
//! `"free"` replaced by its tile.

use std::fmt;
use std::io::{self, Write};

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, de::IgnoredAny};
use thiserror::Error;

use super::board::{Board, BoardError, BoundaryLeg, Cell, Side, Tile};

pub const FORMAT: &str = "wangfab-brick/1";

#[derive(Debug, Error)]
pub enum ReadError {
    #[error("not a board file: {0}")]
    Json(serde_json::Error),
    #[error("unknown format {0:?}, expected \"{FORMAT}\"")]
    Format(String),
    #[error("\"cells\" has {got} rows, expected rows = {rows}")]
    RowCount { got: usize, rows: usize },
    #[error("row {row} of \"cells\" has {got} entries, expected cols = {cols}")]
    RowLength { row: usize, got: usize, cols: usize },
    #[error(transparent)]
    Board(#[from] BoardError),
}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    #[serde(flatten)]
    _rest: IgnoredAny,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Document {
    #[serde(rename = "format")]
    _format: String,
    cols: usize,
    rows: usize,
    colors: usize,
    #[serde(default)]
    periodic: bool,
    cells: Vec<Vec<Entry>>,
    #[serde(default)]
    boundary: Vec<LegEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LegEntry {
    col: usize,
    row: usize,
    side: SideName,
    color: Color,
}

struct Entry(Cell);
struct SideName(Side);
struct Color(u8);

/// Parses and validates a board file.
pub fn read_board(text: &str) -> Result<Board, ReadError> {
    let header: Header = serde_json::from_str(text).map_err(ReadError::Json)?;
    match header.format {
        Some(format) if format == FORMAT => {}
        Some(format) => return Err(ReadError::Format(format)),
        None => return Err(ReadError::Format(String::new())),
    }
    let doc: Document = serde_json::from_str(text).map_err(ReadError::Json)?;
    if doc.cells.len() != doc.rows {
        return Err(ReadError::RowCount { got: doc.cells.len(), rows: doc.rows });
    }
    if let Some((row, r)) = doc.cells.iter().enumerate().find(|(_, r)| r.len() != doc.cols) {
        return Err(ReadError::RowLength { row, got: r.len(), cols: doc.cols });
    }
    let cells: Vec<Cell> = doc.cells.into_iter().flatten().map(|e| e.0).collect();
    let boundary = doc
        .boundary
        .into_iter()
        .map(|l| BoundaryLeg { col: l.col, row: l.row, side: l.side.0, color: l.color.0 })
        .collect();
    Ok(Board::new(doc.cols, doc.rows, doc.colors, doc.periodic, &cells, boundary)?)
}

/// Writes `board` as a board file: one line per row of cells, one per boundary entry.
pub fn write_board<W: Write>(board: &Board, mut w: W) -> io::Result<()> {
    writeln!(w, "{{\"format\": \"{FORMAT}\",")?;
    writeln!(
        w,
        " \"cols\": {}, \"rows\": {}, \"colors\": {}, \"periodic\": {},",
        board.cols(),
        board.rows(),
        board.colors(),
        board.periodic()
    )?;
    writeln!(w, " \"cells\": [")?;
    for y in 0..board.rows() {
        w.write_all(b"  [")?;
        for x in 0..board.cols() {
            if x > 0 {
                w.write_all(b", ")?;
            }
            match board.cell(x, y) {
                Cell::Off => w.write_all(b"null")?,
                Cell::Free => w.write_all(b"\"free\"")?,
                Cell::Placed(Tile([e, n, ww, s])) => write!(w, "[{e}, {n}, {ww}, {s}]")?,
            }
        }
        w.write_all(if y + 1 < board.rows() { b"],\n" } else { b"]\n" })?;
    }
    writeln!(w, " ],")?;
    write!(w, " \"boundary\": [")?;
    for (k, l) in board.boundary().iter().enumerate() {
        let sep = if k == 0 { "\n" } else { ",\n" };
        write!(
            w,
            "{sep}  {{\"col\": {}, \"row\": {}, \"side\": \"{}\", \"color\": {}}}",
            l.col,
            l.row,
            l.side.name(),
            l.color
        )?;
    }
    writeln!(w, "{}]\n}}", if board.boundary().is_empty() { "" } else { "\n " })?;
    w.flush()
}

fn color<E: de::Error>(value: u64) -> Result<u8, E> {
    u8::try_from(value)
        .ok()
        .filter(|&c| (c as usize) < super::board::MAX_COLORS)
        .ok_or_else(|| E::custom(format!("colour {value} out of range")))
}

impl<'de> Deserialize<'de> for Entry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Entry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a cell: null, \"free\" or [e, n, w, s]")
            }
            fn visit_unit<E: de::Error>(self) -> Result<Entry, E> {
                Ok(Entry(Cell::Off))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Entry, E> {
                match v {
                    "free" => Ok(Entry(Cell::Free)),
                    _ => Err(E::custom(format!("unknown cell {v:?}, expected null, \"free\" or [e, n, w, s]"))),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Entry, A::Error> {
                let mut tile = [0u8; 4];
                for (k, leg) in tile.iter_mut().enumerate() {
                    let value: u64 = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(k, &self))?;
                    *leg = color(value)?;
                }
                if seq.next_element::<IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(5, &self));
                }
                Ok(Entry(Cell::Placed(Tile(tile))))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for SideName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Side::from_name(&name)
            .map(SideName)
            .ok_or_else(|| de::Error::custom(format!("unknown side {name:?}, expected east, north, west or south")))
    }
}

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        color(u64::deserialize(d)?).map(Color)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(cells: &str, boundary: &str) -> String {
        format!(
            r#"{{"format": "{FORMAT}", "cols": 2, "rows": 1, "colors": 3, "periodic": false,
               "cells": {cells}, "boundary": {boundary}}}"#
        )
    }

    #[test]
    fn board_round_trips() {
        let text = doc(r#"[["free", [0, 1, 0, 2]]]"#, r#"[{"col": 0, "row": 0, "side": "west", "color": 2}]"#);
        let board = read_board(&text).unwrap();
        let mut out = Vec::new();
        write_board(&board, &mut out).unwrap();
        let again = read_board(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(again.cell(0, 0), Cell::Free);
        assert_eq!(again.cell(1, 0), Cell::Placed(Tile([0, 1, 0, 2])));
        assert_eq!(again.boundary(), board.boundary());
    }

    #[test]
    fn bad_documents_say_what_is_wrong() {
        let err = |text: &str| read_board(text).unwrap_err().to_string();
        assert!(err(&doc(r#"[["free"]]"#, "[]")).contains("row 0 of \"cells\" has 1 entries"));
        assert!(err(&doc(r#"[["free", "fre"]]"#, "[]")).contains("unknown cell \"fre\""));
        assert!(err(&doc(r#"[["free", [0, 1, 0, 300]]]"#, "[]")).contains("colour 300 out of range"));
        assert!(
            err(&doc(r#"[["free", [0, 1, 0, 2]]]"#, r#"[{"col": 0, "row": 0, "side": "up", "color": 1}]"#))
                .contains("unknown side")
        );
        assert!(err(&doc(r#"[[null, null]]"#, "[]")).contains("empty board"));
        assert!(err(r#"{"format": "wangfab-brick/2", "cols": 1}"#).contains("unknown format"));
        assert!(err(&doc(r#"[["free", [0, 1, 0, 3]]]"#, "[]")).contains("out of range 0..3"));
    }
}

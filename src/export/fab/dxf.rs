//! DXF cut files (AutoCAD R2000, AC1015, read by every laser and CAM program): each boundary one
//! closed LWPOLYLINE on layer `CUT` (red), outer boundaries counter-clockwise and holes clockwise in
//! DXF's y-up frame, the type id a TEXT on layer `ENGRAVE` (blue). The bites are superellipses,
//! which DXF has no entity for, so they stay the polylines the density was computed from. Sheets
//! define each type once as a BLOCK and place it with INSERTs.
//!
//! The file is written here, group code by group code, rather than by a DXF library: the one the
//! tests read the files back with (`dxf`) gives every table head an invalid handle and a BLOCK the
//! handle of its ENDBLK, and writes imperial units and empty extents, all of which ezdxf's audit
//! repairs. This writer gives every object its own handle (allocated in file order, `$HANDSEED`
//! one past the last), every table record and entity its owner, a metric drawing
//! (`$INSUNITS` 4 = mm, `$MEASUREMENT` 1) with the real extents, and the two layouts and the
//! root dictionary an R2000 reader expects. `.ci/test` runs ezdxf's audit on a whole export: no
//! error, no fix.

use std::fmt::Write;

use glam::DVec2;

use super::outline::PieceOutline;
use super::svg::Label;

pub const CUT_LAYER: &str = "CUT";
pub const ENGRAVE_LAYER: &str = "ENGRAVE";

/// A DXF being written: the group codes so far and the next free handle.
struct Writer {
    out: String,
    next: u32,
}

/// Handles up to here are the fixed objects of every file (tables, the model and paper spaces,
/// the dictionaries and layouts); entities, blocks and their records take the ones after.
const FIRST_FREE: u32 = 0x30;

/// The fixed handles.
mod h {
    pub const VPORT: u32 = 0x10;
    pub const LTYPE: u32 = 0x11;
    pub const LAYER: u32 = 0x12;
    pub const STYLE: u32 = 0x13;
    pub const VIEW: u32 = 0x14;
    pub const UCS: u32 = 0x15;
    pub const APPID: u32 = 0x16;
    pub const DIMSTYLE: u32 = 0x17;
    pub const BLOCK_RECORD: u32 = 0x18;
    pub const MODEL_SPACE: u32 = 0x19;
    pub const PAPER_SPACE: u32 = 0x1A;
    pub const ROOT: u32 = 0x1B;
    pub const GROUPS: u32 = 0x1C;
    pub const LAYOUTS: u32 = 0x1D;
    pub const MODEL_LAYOUT: u32 = 0x1E;
    pub const PAPER_LAYOUT: u32 = 0x1F;
}

/// A coordinate: micrometre-exact (six decimals), no trailing zeros, no `-0`.
fn coord(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() { "0".to_string() } else { s.to_string() }
}

impl Writer {
    fn new() -> Writer {
        Writer { out: String::new(), next: FIRST_FREE }
    }

    fn pair(&mut self, code: u16, value: impl std::fmt::Display) -> &mut Self {
        let _ = write!(self.out, "{code}\n{value}\n");
        self
    }

    fn num(&mut self, code: u16, v: f64) -> &mut Self {
        self.pair(code, coord(v))
    }

    fn handle(&mut self) -> u32 {
        let h = self.next;
        self.next += 1;
        h
    }

    fn point(&mut self, code: u16, p: DVec2) -> &mut Self {
        self.num(code, p.x).num(code + 10, p.y).num(code + 20, 0.0)
    }
}

fn hex(h: u32) -> String {
    format!("{h:X}")
}

/// What a drawing holds: blocks (name, closed polylines in block coordinates) and, in model space,
/// block references (name, position), loose polylines and labels (text, centre, height).
#[derive(Default)]
struct Content {
    blocks: Vec<(String, Vec<Vec<DVec2>>)>,
    inserts: Vec<(String, DVec2)>,
    polylines: Vec<Vec<DVec2>>,
    /// Text, centre, height, turned a quarter counter-clockwise.
    texts: Vec<(String, DVec2, f64, bool)>,
    /// Extents of everything in model space.
    lo: DVec2,
    hi: DVec2,
}

fn header(w: &mut Writer, c: &Content, seed: u32) {
    w.pair(0, "SECTION").pair(2, "HEADER");
    w.pair(9, "$ACADVER").pair(1, "AC1015");
    w.pair(9, "$HANDSEED").pair(5, hex(seed));
    // Millimetres, metric.
    w.pair(9, "$INSUNITS").pair(70, 4);
    w.pair(9, "$MEASUREMENT").pair(70, 1);
    w.pair(9, "$EXTMIN").num(10, c.lo.x).num(20, c.lo.y).num(30, 0.0);
    w.pair(9, "$EXTMAX").num(10, c.hi.x).num(20, c.hi.y).num(30, 0.0);
    w.pair(9, "$LIMMIN").num(10, c.lo.x).num(20, c.lo.y);
    w.pair(9, "$LIMMAX").num(10, c.hi.x).num(20, c.hi.y);
    w.pair(0, "ENDSEC");
    w.pair(0, "SECTION").pair(2, "CLASSES").pair(0, "ENDSEC");
}

fn table_head(w: &mut Writer, name: &str, handle: u32, entries: usize) {
    w.pair(0, "TABLE").pair(2, name).pair(5, hex(handle)).pair(330, 0).pair(100, "AcDbSymbolTable");
    w.pair(70, entries);
}

fn record(w: &mut Writer, kind: &str, table: u32, subclass: &str) {
    let h = w.handle();
    w.pair(0, kind).pair(5, hex(h)).pair(330, hex(table));
    w.pair(100, "AcDbSymbolTableRecord").pair(100, subclass);
}

fn tables(w: &mut Writer, c: &Content, block_records: &[u32]) {
    w.pair(0, "SECTION").pair(2, "TABLES");
    table_head(w, "VPORT", h::VPORT, 1);
    record(w, "VPORT", h::VPORT, "AcDbViewportTableRecord");
    let centre = (c.lo + c.hi) / 2.0;
    let height = (c.hi.y - c.lo.y).max(c.hi.x - c.lo.x).max(1.0) * 1.1;
    w.pair(2, "*ACTIVE").pair(70, 0);
    w.num(10, 0.0).num(20, 0.0).num(11, 1.0).num(21, 1.0);
    w.num(12, centre.x).num(22, centre.y);
    w.num(13, 0.0).num(23, 0.0).num(14, 1.0).num(24, 1.0).num(15, 1.0).num(25, 1.0);
    w.num(16, 0.0).num(26, 0.0).num(36, 1.0).num(17, 0.0).num(27, 0.0).num(37, 0.0);
    w.num(40, height).num(41, 1.5).num(42, 50.0).num(43, 0.0).num(44, 0.0).num(50, 0.0).num(51, 0.0);
    for (code, v) in [(71, 0), (72, 100), (73, 1), (74, 3), (75, 0), (76, 0), (77, 0), (78, 0)] {
        w.pair(code, v);
    }
    w.pair(0, "ENDTAB");

    table_head(w, "LTYPE", h::LTYPE, 3);
    for (name, desc) in [("ByBlock", ""), ("ByLayer", ""), ("Continuous", "Solid line")] {
        record(w, "LTYPE", h::LTYPE, "AcDbLinetypeTableRecord");
        w.pair(2, name).pair(70, 0).pair(3, desc).pair(72, 65).pair(73, 0).num(40, 0.0);
    }
    w.pair(0, "ENDTAB");

    table_head(w, "LAYER", h::LAYER, 3);
    for (name, colour) in [("0", 7), (CUT_LAYER, 1), (ENGRAVE_LAYER, 5)] {
        record(w, "LAYER", h::LAYER, "AcDbLayerTableRecord");
        w.pair(2, name).pair(70, 0).pair(62, colour).pair(6, "Continuous").pair(370, -3).pair(390, 0);
    }
    w.pair(0, "ENDTAB");

    table_head(w, "STYLE", h::STYLE, 1);
    record(w, "STYLE", h::STYLE, "AcDbTextStyleTableRecord");
    w.pair(2, "Standard").pair(70, 0).num(40, 0.0).num(41, 1.0).num(50, 0.0).pair(71, 0).num(42, 2.5);
    w.pair(3, "txt").pair(4, "");
    w.pair(0, "ENDTAB");

    table_head(w, "VIEW", h::VIEW, 0);
    w.pair(0, "ENDTAB");
    table_head(w, "UCS", h::UCS, 0);
    w.pair(0, "ENDTAB");

    table_head(w, "APPID", h::APPID, 1);
    record(w, "APPID", h::APPID, "AcDbRegAppTableRecord");
    w.pair(2, "ACAD").pair(70, 0);
    w.pair(0, "ENDTAB");

    table_head(w, "DIMSTYLE", h::DIMSTYLE, 1);
    w.pair(100, "AcDbDimStyleTable").pair(71, 0);
    let d = w.handle();
    w.pair(0, "DIMSTYLE").pair(105, hex(d)).pair(330, hex(h::DIMSTYLE));
    w.pair(100, "AcDbSymbolTableRecord").pair(100, "AcDbDimStyleTableRecord").pair(2, "Standard").pair(70, 0);
    w.pair(0, "ENDTAB");

    table_head(w, "BLOCK_RECORD", h::BLOCK_RECORD, 2 + c.blocks.len());
    let names = ["*Model_Space".to_string(), "*Paper_Space".to_string()];
    let all = [h::MODEL_SPACE, h::PAPER_SPACE].into_iter().chain(block_records.iter().copied());
    for (name, handle) in names.iter().chain(c.blocks.iter().map(|(n, _)| n)).zip(all) {
        w.pair(0, "BLOCK_RECORD").pair(5, hex(handle)).pair(330, hex(h::BLOCK_RECORD));
        w.pair(100, "AcDbSymbolTableRecord").pair(100, "AcDbBlockTableRecord").pair(2, name);
    }
    w.pair(0, "ENDTAB");
    w.pair(0, "ENDSEC");
}

fn entity(w: &mut Writer, kind: &str, owner: u32, layer: &str) {
    let h = w.handle();
    w.pair(0, kind).pair(5, hex(h)).pair(330, hex(owner)).pair(100, "AcDbEntity").pair(8, layer);
}

fn lwpolyline(w: &mut Writer, pts: &[DVec2], owner: u32) {
    entity(w, "LWPOLYLINE", owner, CUT_LAYER);
    w.pair(100, "AcDbPolyline").pair(90, pts.len()).pair(70, 1);
    for p in pts {
        w.num(10, p.x).num(20, p.y);
    }
}

fn block(w: &mut Writer, name: &str, owner: u32, paper: bool, polylines: &[Vec<DVec2>]) {
    let begin = |w: &mut Writer, kind: &str| {
        let h = w.handle();
        w.pair(0, kind).pair(5, hex(h)).pair(330, hex(owner)).pair(100, "AcDbEntity");
        if paper {
            w.pair(67, 1);
        }
        w.pair(8, "0");
    };
    begin(w, "BLOCK");
    w.pair(100, "AcDbBlockBegin").pair(2, name).pair(70, 0).point(10, DVec2::ZERO).pair(3, name).pair(1, "");
    for pts in polylines {
        lwpolyline(w, pts, owner);
    }
    begin(w, "ENDBLK");
    w.pair(100, "AcDbBlockEnd");
}

fn objects(w: &mut Writer) {
    w.pair(0, "SECTION").pair(2, "OBJECTS");
    w.pair(0, "DICTIONARY").pair(5, hex(h::ROOT)).pair(330, 0).pair(100, "AcDbDictionary").pair(281, 1);
    w.pair(3, "ACAD_GROUP").pair(350, hex(h::GROUPS)).pair(3, "ACAD_LAYOUT").pair(350, hex(h::LAYOUTS));
    w.pair(0, "DICTIONARY").pair(5, hex(h::GROUPS)).pair(330, hex(h::ROOT)).pair(100, "AcDbDictionary").pair(281, 1);
    w.pair(0, "DICTIONARY").pair(5, hex(h::LAYOUTS)).pair(330, hex(h::ROOT)).pair(100, "AcDbDictionary").pair(281, 1);
    w.pair(3, "Layout1").pair(350, hex(h::PAPER_LAYOUT)).pair(3, "Model").pair(350, hex(h::MODEL_LAYOUT));
    for (handle, name, space, order) in
        [(h::MODEL_LAYOUT, "Model", h::MODEL_SPACE, 0), (h::PAPER_LAYOUT, "Layout1", h::PAPER_SPACE, 1)]
    {
        w.pair(0, "LAYOUT").pair(5, hex(handle)).pair(330, hex(h::LAYOUTS));
        w.pair(100, "AcDbPlotSettings").pair(1, "").pair(4, "").pair(6, "");
        for code in 40..=49 {
            w.num(code, 0.0);
        }
        w.num(140, 0.0).num(141, 0.0).num(142, 1.0).num(143, 1.0);
        w.pair(70, 688).pair(72, 1).pair(73, 0).pair(74, 5).pair(7, "").pair(75, 16);
        w.num(147, 1.0).num(148, 0.0).num(149, 0.0);
        w.pair(100, "AcDbLayout").pair(1, name).pair(70, 1).pair(71, order);
        w.num(10, 0.0).num(20, 0.0).num(11, 420.0).num(21, 297.0);
        w.point(12, DVec2::ZERO).point(14, DVec2::ZERO).point(15, DVec2::ZERO);
        w.num(146, 0.0).point(13, DVec2::ZERO);
        w.num(16, 1.0).num(26, 0.0).num(36, 0.0).num(17, 0.0).num(27, 1.0).num(37, 0.0);
        w.pair(76, 0).pair(330, hex(space));
    }
    w.pair(0, "ENDSEC");
}

fn write(c: &Content) -> Vec<u8> {
    // Two passes: the header needs the handle seed, which is known once everything is numbered.
    let body = |w: &mut Writer| {
        let records: Vec<u32> = c.blocks.iter().map(|_| w.handle()).collect();
        tables(w, c, &records);
        w.pair(0, "SECTION").pair(2, "BLOCKS");
        block(w, "*Model_Space", h::MODEL_SPACE, false, &[]);
        block(w, "*Paper_Space", h::PAPER_SPACE, true, &[]);
        for ((name, polylines), &record) in c.blocks.iter().zip(&records) {
            block(w, name, record, false, polylines);
        }
        w.pair(0, "ENDSEC");
        w.pair(0, "SECTION").pair(2, "ENTITIES");
        for (name, at) in &c.inserts {
            entity(w, "INSERT", h::MODEL_SPACE, CUT_LAYER);
            w.pair(100, "AcDbBlockReference").pair(2, name).point(10, *at);
        }
        for pts in &c.polylines {
            lwpolyline(w, pts, h::MODEL_SPACE);
        }
        for (value, at, height, vertical) in &c.texts {
            entity(w, "TEXT", h::MODEL_SPACE, ENGRAVE_LAYER);
            w.pair(100, "AcDbText").point(10, *at).num(40, *height).pair(1, value);
            if *vertical {
                w.num(50, 90.0);
            }
            w.pair(72, 1).point(11, *at);
            w.pair(100, "AcDbText").pair(73, 2);
        }
        w.pair(0, "ENDSEC");
        objects(w);
        w.pair(0, "EOF");
    };
    let mut rest = Writer::new();
    body(&mut rest);
    let mut w = Writer::new();
    header(&mut w, c, rest.next);
    w.out.push_str(&rest.out);
    w.out.into_bytes()
}

/// The closed polylines of `o` in DXF's frame (y up: a point `(x, y)` of the outline is
/// `(x, -y)`), shifted by `at`. The flip turns every boundary over, so each is written backwards
/// to keep outer boundaries counter-clockwise.
fn polylines(o: &PieceOutline, at: DVec2) -> Vec<Vec<DVec2>> {
    o.contours.iter().map(|c| c.pts.iter().rev().map(|p| DVec2::new(at.x + p.x, at.y - p.y)).collect()).collect()
}

/// The box a label of `chars` characters takes about its centre (0.6 of the height per character).
fn text_half(chars: usize, l: &Label) -> DVec2 {
    let h = DVec2::new(0.3 * l.height * chars as f64, 0.5 * l.height);
    if l.vertical { DVec2::new(h.y, h.x) } else { h }
}

fn extend(c: &mut Content, lo: DVec2, hi: DVec2) {
    c.lo = c.lo.min(lo);
    c.hi = c.hi.max(hi);
}

fn empty() -> Content {
    Content { lo: DVec2::splat(f64::INFINITY), hi: DVec2::splat(f64::NEG_INFINITY), ..Default::default() }
}

fn finish(mut c: Content) -> Content {
    if !c.lo.is_finite() || !c.hi.is_finite() {
        (c.lo, c.hi) = (DVec2::ZERO, DVec2::ZERO);
    }
    c
}

/// The cut file of one tile type, the piece's square at `[0, side] x [-side, 0]`.
pub fn type_dxf(id: &str, cut: &PieceOutline, label: &Label) -> Vec<u8> {
    let mut c = empty();
    c.polylines = polylines(cut, DVec2::ZERO);
    for p in c.polylines.clone().iter().flatten() {
        extend(&mut c, *p, *p);
    }
    let at = DVec2::new(label.at.x, -label.at.y);
    let half = text_half(id.chars().count(), label);
    extend(&mut c, at - half, at + half);
    c.texts.push((id.to_string(), at, label.height, label.vertical));
    write(&finish(c))
}

/// A piece on a sheet: its type (index into the sheet's types) and where its square's top-left
/// corner lies, in the sheet's y-down millimetres.
pub struct Placed {
    pub ty: usize,
    pub at: DVec2,
}

/// One sheet `height` mm tall: a block per type (`types`: id, cut outline, label) and an insert
/// and label per piece.
pub fn sheet_dxf(types: &[(&str, &PieceOutline, Label)], pieces: &[Placed], height: f64) -> Vec<u8> {
    let mut c = empty();
    let mut boxes = Vec::with_capacity(types.len());
    for &(id, cut, _) in types {
        let polys = polylines(cut, DVec2::ZERO);
        let (lo, hi) = polys
            .iter()
            .flatten()
            .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(l, h), &p| (l.min(p), h.max(p)));
        boxes.push((lo, hi));
        c.blocks.push((block_name(id), polys));
    }
    for p in pieces {
        let id = types[p.ty].0;
        let at = DVec2::new(p.at.x, height - p.at.y);
        extend(&mut c, at + boxes[p.ty].0, at + boxes[p.ty].1);
        c.inserts.push((block_name(id), at));
    }
    for p in pieces {
        let (id, _, label) = &types[p.ty];
        let at = DVec2::new(p.at.x + label.at.x, height - p.at.y - label.at.y);
        let half = text_half(id.chars().count(), label);
        extend(&mut c, at - half, at + half);
        c.texts.push((id.to_string(), at, label.height, label.vertical));
    }
    write(&finish(c))
}

/// The block that holds type `id`'s outline.
pub fn block_name(id: &str) -> String {
    format!("TILE_{id}")
}

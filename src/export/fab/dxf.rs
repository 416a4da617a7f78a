//! DXF cut files (AutoCAD R2000, read by every laser and CAM program): each boundary one closed
//! LWPOLYLINE on layer `CUT` (red), outer boundaries counter-clockwise and holes clockwise in
//! DXF's y-up frame, the type id a TEXT on layer `ENGRAVE` (blue). The bites are superellipses,
//! which DXF has no entity for, so they stay the polylines the density was computed from. Sheets
//! define each type once as a BLOCK and place it with INSERTs.

use dxf::entities::{Entity, EntityType, Insert, LwPolyline, Text};
use dxf::enums::{AcadVersion, HorizontalTextJustification, Units, VerticalTextJustification};
use dxf::tables::Layer;
use dxf::{Block, Color, Drawing, LwPolylineVertex, Point};
use glam::DVec2;

use super::outline::PieceOutline;
use super::svg::Label;

pub const CUT_LAYER: &str = "CUT";
pub const ENGRAVE_LAYER: &str = "ENGRAVE";

/// A drawing in millimetres with the two layers and no clock- or random-dependent header values,
/// so that the same input gives the same bytes.
fn drawing() -> Drawing {
    let mut d = Drawing::new();
    d.header.version = AcadVersion::R2000;
    d.header.default_drawing_units = Units::Millimeters;
    d.header.creation_date = Default::default();
    d.header.creation_date_universal = Default::default();
    d.header.update_date = Default::default();
    d.header.update_date_universal = Default::default();
    d.header.fingerprint_guid = Default::default();
    d.header.version_guid = Default::default();
    for (name, colour) in [(CUT_LAYER, 1), (ENGRAVE_LAYER, 5)] {
        d.add_layer(Layer { name: name.to_string(), color: Color::from_index(colour), ..Default::default() });
    }
    d
}

fn on_layer(specific: EntityType, layer: &str) -> Entity {
    let mut e = Entity::new(specific);
    e.common.layer = layer.to_string();
    e
}

/// The closed polylines of `o` in DXF's frame (y up: a point `(x, y)` of the outline is
/// `(x, -y)`), shifted by `at`. The flip turns every boundary over, so each is written backwards
/// to keep outer boundaries counter-clockwise.
fn polylines(o: &PieceOutline, at: DVec2) -> Vec<Entity> {
    o.contours
        .iter()
        .map(|c| {
            let mut poly = LwPolyline::default();
            poly.set_is_closed(true);
            poly.vertices = c
                .pts
                .iter()
                .rev()
                .map(|p| LwPolylineVertex { x: at.x + p.x, y: at.y - p.y, ..Default::default() })
                .collect();
            on_layer(EntityType::LwPolyline(poly), CUT_LAYER)
        })
        .collect()
}

fn text(value: &str, l: &Label, at: DVec2) -> Entity {
    let p = Point::new(at.x + l.at.x, at.y - l.at.y, 0.0);
    let t = Text {
        location: p.clone(),
        second_alignment_point: p,
        text_height: l.height,
        value: value.to_string(),
        horizontal_text_justification: HorizontalTextJustification::Center,
        vertical_text_justification: VerticalTextJustification::Middle,
        ..Default::default()
    };
    on_layer(EntityType::Text(t), ENGRAVE_LAYER)
}

fn bytes(d: &Drawing) -> Vec<u8> {
    let mut out = Vec::new();
    d.save(&mut out).expect("writing a DXF into memory does not fail");
    out
}

/// The cut file of one tile type, the piece's square at `[0, side] x [-side, 0]`.
pub fn type_dxf(id: &str, cut: &PieceOutline, label: &Label) -> Vec<u8> {
    let mut d = drawing();
    for e in polylines(cut, DVec2::ZERO) {
        d.add_entity(e);
    }
    d.add_entity(text(id, label, DVec2::ZERO));
    bytes(&d)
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
    let mut d = drawing();
    for &(id, cut, _) in types {
        let block = Block {
            name: block_name(id),
            layer: CUT_LAYER.to_string(),
            entities: polylines(cut, DVec2::ZERO),
            ..Default::default()
        };
        d.add_block(block);
    }
    for p in pieces {
        let (id, _, label) = &types[p.ty];
        let at = DVec2::new(p.at.x, height - p.at.y);
        let insert = Insert { name: block_name(id), location: Point::new(at.x, at.y, 0.0), ..Default::default() };
        d.add_entity(on_layer(EntityType::Insert(insert), CUT_LAYER));
        d.add_entity(text(id, label, at));
    }
    bytes(&d)
}

/// The block that holds type `id`'s outline.
pub fn block_name(id: &str) -> String {
    format!("TILE_{id}")
}

//! What the viewer opens: an image or density field, a saved plan, a tile set or a brick board,
//! told apart by content (a JSON document's `format`), never by a panic on a bad file.

use std::path::Path;

use crate::Error;
use crate::brick::Board;
use crate::density::{DensityMap, Field, LoadOptions, Mapping, RangeMode, load_field};
use crate::input::read_document;
use crate::plan::Plan;
use crate::tileset::TileSet;

/// An opened file.
pub enum Source {
    /// An image or density field, tiled at the panel's columns.
    Field(Field),
    /// A saved plan: shown as it is, and re-tiled from its own target when a parameter moves.
    Plan(Box<Plan>),
    /// A tile set written by `wangfab tileset`: used for the following tilings.
    TileSet(Box<TileSet>),
    /// A brick board (`wangfab-brick/1`): opens brick mode.
    Board(Board),
}

/// Opens `path`; the error is one line naming the file and the problem.
pub fn open(path: &Path) -> Result<Source, Error> {
    let bad = |why: String| Error::Input { path: path.to_path_buf(), why };
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if !is_json {
        return load_field(path, LoadOptions::default()).map(Source::Field);
    }
    let text = read_document(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    match value.get("format").and_then(|f| f.as_str()) {
        Some(crate::plan::FORMAT) => {
            Plan::from_json(&text).map(|plan| Source::Plan(Box::new(plan))).map_err(|e| bad(e.0))
        }
        Some(crate::brick::io::FORMAT) => {
            crate::brick::io::read_board(&text).map(Source::Board).map_err(|e| bad(e.to_string()))
        }
        _ => TileSet::from_json(path, &text).map(|s| Source::TileSet(Box::new(s))),
    }
}

/// The target of a saved plan as a density map, and the mapping it was made with.
pub fn plan_target(plan: &Plan) -> (DensityMap, Mapping) {
    let t = &plan.target;
    let mapping = t.mapping.unwrap_or(Mapping { mode: RangeMode::Linear, range: (0.1, 0.9) });
    (DensityMap::new(t.cols, t.rows, t.density.iter().map(|&d| d as f32).collect()), mapping)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_files_are_one_line_errors() {
        let dir = tempfile::tempdir().unwrap();
        let missing = open(&dir.path().join("missing.png")).err().unwrap();
        assert!(missing.to_string().contains("missing.png"), "{missing}");
        let junk = dir.path().join("junk.json");
        std::fs::write(&junk, "{ not json").unwrap();
        assert!(open(&junk).err().unwrap().to_string().contains("not JSON"));
        let other = dir.path().join("other.json");
        std::fs::write(&other, r#"{"format": "wangfab-plan/1"}"#).unwrap();
        assert!(open(&other).err().unwrap().to_string().contains("not a plan"));
        let png = dir.path().join("not.png");
        std::fs::write(&png, b"not a png").unwrap();
        assert!(open(&png).is_err());
    }
}

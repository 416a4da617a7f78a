//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use wangfab::density::{DensityMap, Field, LoadOptions, Mapping, RangeMode, density_map, load_field};
use wangfab::tileset::generate::Generator;
use wangfab::tileset::{TileSet, TileSetParams};

pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// The development images shipped in tests/data.
pub const IMAGES: [&str; 5] = ["brick.png", "coins.png", "horse.png", "moon.png", "text.png"];

pub fn default_set() -> TileSet {
    TileSet::build(TileSetParams::default()).expect("default tile set builds")
}

/// The tile set of `params` with the representative combined sets (RCS) of `sizes`, exact
/// generator, seed 0: the fixture of the multi-scale tests.
pub fn rcs_set(params: TileSetParams, sizes: &[usize]) -> TileSet {
    let mut set = TileSet::build(params).expect("the tile set builds");
    set.add_rcs(sizes, Generator::Exact, 0);
    set
}

pub fn linear(set: &TileSet) -> Mapping {
    Mapping { mode: RangeMode::Linear, range: set.params.density_range }
}

/// An image resampled to `cols` columns (rows from its aspect ratio).
pub fn image_map(set: &TileSet, name: &str, cols: usize) -> DensityMap {
    let field = load_field(&data(name), LoadOptions::default()).expect("test image loads");
    let rows = ((cols as f64 * field.height as f64 / field.width as f64).round() as usize).max(1);
    density_map(&field, cols, rows, linear(set))
}

pub fn field(width: usize, height: usize, values: Vec<f32>) -> Field {
    Field { width, height, values }
}

/// Number of 4-connected components of `true` pixels in a `size x size` mask, and how many of them
/// touch the mask's border.
pub fn components(mask: &[bool], size: usize) -> (usize, usize) {
    let mut seen = vec![false; mask.len()];
    let (mut count, mut touching) = (0, 0);
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        count += 1;
        let mut border = false;
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(p) = stack.pop() {
            let (x, y) = (p % size, p / size);
            border |= x == 0 || y == 0 || x + 1 == size || y + 1 == size;
            let mut push = |q: usize| {
                if mask[q] && !seen[q] {
                    seen[q] = true;
                    stack.push(q);
                }
            };
            if x > 0 {
                push(p - 1)
            }
            if x + 1 < size {
                push(p + 1)
            }
            if y > 0 {
                push(p - size)
            }
            if y + 1 < size {
                push(p + size)
            }
        }
        touching += border as usize;
    }
    (count, touching)
}

/// CRC-32 (PNG chunks), for hand-made test images.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

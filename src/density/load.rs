//! Reading images (PNG, JPEG, TIFF, ...) and density fields (16-bit PNG, `.npy`) into a [`Field`].

use std::path::Path;

use image::DynamicImage;

use super::Field;
use crate::Error;
use crate::Invalid;
use crate::input::MAX_SIDE;
use crate::input::decode_image;
use crate::limits::{DEFAULT_MAX_MEMORY, check_memory, product};

/// What a field keeps per pixel after decoding: its luminance as f32 and the values.
const FIELD_BYTES_PER_PIXEL: u64 = 8;
/// Largest tiling grid, in cells (4096 x 4096 = 16.8 million fits with room to spare).
pub const MAX_CELLS: usize = 1 << 26;

/// What the input's values mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputValues {
    /// `.npy` and 16-bit grayscale PNG are density fields, everything else images.
    Auto,
    /// Luminance: density = 1 - value.
    Luminance,
    /// The values are densities in [0, 1].
    Density,
}

#[derive(Clone, Copy, Debug)]
pub struct LoadOptions {
    pub values: InputValues,
    /// The memory the input may take (`--max-memory`), checked from its header.
    pub max_memory: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { values: InputValues::Auto, max_memory: DEFAULT_MAX_MEMORY }
    }
}

/// Loads `path` as a darkness field in [0, 1].
pub fn load_field(path: &Path, opts: LoadOptions) -> Result<Field, Error> {
    let bad = |why: String| Error::Input { path: path.to_path_buf(), why };
    let is_npy = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let field = if is_npy {
        let len = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?.len();
        check_memory(&format!("{}: a file of {len} bytes", path.display()), product(&[len, 2]), opts.max_memory)?;
        let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
        let (width, height, values) = read_npy(&bytes).map_err(|e| bad(crate::one_line(&e.0)))?;
        let invert = opts.values == InputValues::Luminance;
        Field { width, height, values: values.into_iter().map(|v| if invert { 1.0 - v } else { v }).collect() }
    } else {
        let img = decode_image(path, FIELD_BYTES_PER_PIXEL, opts.max_memory)?;
        let sixteen_bit_gray = matches!(img, DynamicImage::ImageLuma16(_));
        let as_density = match opts.values {
            InputValues::Auto => sixteen_bit_gray,
            InputValues::Luminance => false,
            InputValues::Density => true,
        };
        let luma = img.to_luma32f();
        let (width, height) = (luma.width() as usize, luma.height() as usize);
        let values = luma.into_raw().into_iter().map(|v| if as_density { v } else { 1.0 - v }).collect();
        Field { width, height, values }
    };
    if field.width == 0 || field.height == 0 {
        return Err(bad("the image has zero size".into()));
    }
    if let Some(v) = field.values.iter().find(|v| !v.is_finite() || !(0.0..=1.0).contains(*v)) {
        return Err(bad(format!("value {v} is not a density in [0, 1]")));
    }
    Ok(field)
}

/// A 2-D little- or big-endian `f4`/`f8` array in C order, as rows x columns.
fn read_npy(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>), Invalid> {
    check_npy_shape(bytes)?;
    let npy = npyz::NpyFile::new(bytes).map_err(|e| format!("not a .npy file: {e}"))?;
    let item = npy.dtype().num_bytes().unwrap_or(0) as u64;
    let shape: Vec<u64> = npy.shape().to_vec();
    if npy.order() != npyz::Order::C {
        return Err("Fortran-ordered arrays are not supported; save with C order".into());
    }
    let [rows, cols] = shape[..] else {
        return Err(format!("expected a 2-D array, found shape {shape:?}").into());
    };
    if rows == 0 || cols == 0 || rows > MAX_SIDE as u64 || cols > MAX_SIDE as u64 {
        return Err(format!("array of {rows} x {cols} is empty or over {MAX_SIDE} a side").into());
    }
    // The header's shape against the data that follows it (the decoder would allocate first).
    if product(&[rows, cols, item]) > bytes.len() as u64 {
        return Err(format!("array of {rows} x {cols} needs more data than the file holds").into());
    }
    let (rows, cols) = (rows as usize, cols as usize);
    let descr = npy.dtype().descr();
    let values: Vec<f32> = if descr.contains("f4") {
        npy.into_vec::<f32>().map_err(|e| e.to_string())?
    } else if descr.contains("f8") {
        npy.into_vec::<f64>().map_err(|e| e.to_string())?.into_iter().map(|v| v as f32).collect()
    } else {
        return Err(format!("dtype {descr} is not a float array (f4 or f8)").into());
    };
    Ok((cols, rows, values))
}

/// The `shape` of a `.npy` header, read before the parser sees it: the parser multiplies the
/// dimensions without checking, so shapes whose size overflows, or that are not plain sizes, are
/// refused here. Headers without a shape are left to the parser's own errors.
fn check_npy_shape(bytes: &[u8]) -> Result<(), Invalid> {
    let header = match bytes.get(6) {
        Some(1) => bytes.get(8..10).map(|l| 10..10 + u16::from_le_bytes([l[0], l[1]]) as usize),
        Some(2 | 3) => bytes.get(8..12).map(|l| 12..12 + u32::from_le_bytes([l[0], l[1], l[2], l[3]]) as usize),
        _ => None,
    };
    let Some(text) = header.and_then(|r| bytes.get(r)).and_then(|h| std::str::from_utf8(h).ok()) else {
        return Ok(());
    };
    let Some(dims) =
        text.split_once("shape").and_then(|(_, rest)| rest.split_once('(')).and_then(|(_, r)| r.split_once(')'))
    else {
        return Ok(());
    };
    // Bytes of the widest element times every dimension (zeros too: the parser multiplies them
    // in its own order).
    let mut size: u64 = 16;
    for d in dims.0.split(',').map(str::trim).filter(|d| !d.is_empty()) {
        // Python 2's numpy wrote long integers as `3L`.
        let d: u64 = d
            .trim_end_matches('L')
            .parse()
            .map_err(|_| format!("array shape ({}) is not a list of sizes", dims.0.trim()))?;
        size = size.checked_mul(d.max(1)).ok_or_else(|| format!("array shape ({}) is too large", dims.0.trim()))?;
    }
    Ok(())
}

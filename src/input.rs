//! Input images decoded within limits: the header is read first and the decoding refused when the
//! image is larger than [`MAX_SIDE`] or would need more than the memory limit (with what the
//! caller makes of every pixel); the file must be complete (a JPEG's end-of-image marker, a PNG's
//! `IEND` chunk), since the decoders fill a truncated image with grey and say nothing. JSON
//! documents (plans, tile sets, brick boards) are read whole up to [`MAX_DOCUMENT`] bytes.

use std::io::{Cursor, Read};
use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader, Limits};

use crate::Error;
use crate::limits::{check_memory, product};

/// Largest input side accepted before decoding (the header is checked against it).
pub const MAX_SIDE: u32 = 1 << 16;

/// Largest JSON document read (a plan of a million cells stays far below it).
pub const MAX_DOCUMENT: u64 = 1 << 30;

/// Reads at most `limit` bytes of UTF-8 text from `reader`; more is an error (`InvalidData`),
/// so a huge or endless stream costs no more than `limit` bytes of memory.
pub fn read_text(reader: impl Read, limit: u64) -> Result<String, std::io::Error> {
    let mut text = String::new();
    reader.take(limit.saturating_add(1)).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        let why = format!("over {limit} bytes is too large a document");
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, why));
    }
    Ok(text)
}

/// The text of the JSON document at `path`, at most [`MAX_DOCUMENT`] bytes.
pub fn read_document(path: &Path) -> Result<String, Error> {
    let bad = |why: String| Error::Input { path: path.to_path_buf(), why };
    let file = std::fs::File::open(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    read_text(file, MAX_DOCUMENT).map_err(|e| bad(e.to_string()))
}

/// Reads and decodes the image at `path`. `per_pixel` is what the caller keeps per pixel after
/// decoding (bytes), counted in the memory estimate with the decoded image itself.
pub fn decode_image(path: &Path, per_pixel: u64, max_memory: u64) -> Result<DynamicImage, Error> {
    let bad = |why: String| Error::Input { path: path.to_path_buf(), why: crate::one_line(&why) };
    let len = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?.len();
    check_memory(&format!("{}: a file of {len} bytes", path.display()), len, max_memory)?;
    let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    let reader = ImageReader::new(Cursor::new(&bytes[..])).with_guessed_format().map_err(|e| bad(e.to_string()))?;
    let format = reader.format().ok_or_else(|| bad("not an image the decoder recognises".into()))?;
    match format {
        ImageFormat::Jpeg if !jpeg_is_complete(&bytes) => {
            return Err(bad("truncated JPEG (no end-of-image marker)".into()));
        }
        ImageFormat::Png if !png_is_complete(&bytes) => return Err(bad("truncated PNG (no IEND chunk)".into())),
        _ => {}
    }
    let mut reader = reader;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(max_memory);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(|e| bad(e.to_string()))?;
    let (w, h) = decoder.dimensions();
    if w == 0 || h == 0 {
        return Err(bad("the image has zero size".into()));
    }
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(bad(format!("{w} x {h} pixels is over the {MAX_SIDE} a side this build reads")));
    }
    let decoded = decoder.color_type().bytes_per_pixel() as u64;
    let what = format!("{}: a {w} x {h} image", path.display());
    check_memory(&what, product(&[w as u64, h as u64, decoded + per_pixel]), max_memory)?;
    DynamicImage::from_decoder(decoder).map_err(|e| bad(e.to_string()))
}

/// Whether a JPEG stream reaches its end-of-image marker: segments are skipped by their lengths,
/// entropy-coded data up to the next marker (0xFF not followed by a stuffed 0 or a restart).
fn jpeg_is_complete(b: &[u8]) -> bool {
    const SOI: u8 = 0xD8;
    const EOI: u8 = 0xD9;
    const SOS: u8 = 0xDA;
    if b.len() < 4 || b[0] != 0xFF || b[1] != SOI {
        return false;
    }
    let mut i = 2;
    while i + 1 < b.len() {
        if b[i] != 0xFF {
            return false;
        }
        let marker = b[i + 1];
        match marker {
            EOI => return true,
            0xFF => i += 1,
            0x01 | 0xD0..=0xD7 => i += 2,
            _ => {
                let Some(len) = b.get(i + 2..i + 4).map(|l| u16::from_be_bytes([l[0], l[1]]) as usize) else {
                    return false;
                };
                i += 2 + len;
                if marker == SOS {
                    // Entropy-coded data: to the next 0xFF that is not 0xFF00 or a restart marker.
                    while i + 1 < b.len() && !(b[i] == 0xFF && b[i + 1] != 0 && !(0xD0..=0xD7).contains(&b[i + 1])) {
                        i += 1;
                    }
                }
            }
        }
    }
    false
}

/// Whether a PNG stream holds its closing `IEND` chunk (anything after it is ignored, as decoders do).
fn png_is_complete(b: &[u8]) -> bool {
    const IEND: [u8; 8] = [b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    b.windows(IEND.len()).rev().take(1 << 16).any(|w| w == IEND)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jpeg() -> Vec<u8> {
        let img = image::RgbImage::from_fn(40, 30, |x, y| image::Rgb([(x * 6) as u8, (y * 8) as u8, 77]));
        let mut bytes = Vec::new();
        img.write_to(&mut Cursor::new(&mut bytes), ImageFormat::Jpeg).unwrap();
        bytes
    }

    #[test]
    fn a_jpeg_is_complete_only_up_to_its_end_marker() {
        let b = jpeg();
        assert!(jpeg_is_complete(&b));
        for cut in [b.len() - 1, b.len() * 3 / 4, b.len() / 2, 20, 3] {
            assert!(!jpeg_is_complete(&b[..cut]), "cut at {cut} of {}", b.len());
        }
        let mut padded = b.clone();
        padded.extend_from_slice(b"trailing");
        assert!(jpeg_is_complete(&padded));
    }

    #[test]
    fn a_png_needs_its_iend_chunk() {
        let mut b = Vec::new();
        image::GrayImage::new(5, 5).write_to(&mut Cursor::new(&mut b), ImageFormat::Png).unwrap();
        assert!(png_is_complete(&b));
        assert!(!png_is_complete(&b[..b.len() - 4]));
    }

    #[test]
    fn a_huge_header_is_refused_before_decoding() {
        // A JPEG header that claims 65500 x 65500 pixels, with no image data behind it.
        let mut b = jpeg();
        let sof = b.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
        b[sof + 5..sof + 9].copy_from_slice(&[0xFF, 0xDC, 0xFF, 0xDC]);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.jpg");
        std::fs::write(&path, &b).unwrap();
        let e = decode_image(&path, 4, 2 << 30).unwrap_err().to_string();
        assert!(e.contains("65500 x 65500 image needs about") && e.contains("max_memory"), "{e}");
    }

    #[test]
    fn a_document_over_the_limit_is_refused_without_reading_it_all() {
        assert_eq!(read_text(&b"{}"[..], 2).unwrap(), "{}");
        let e = read_text(std::io::repeat(b' '), 1000).unwrap_err().to_string();
        assert!(e.contains("over 1000 bytes"), "{e}");
        assert!(read_text(&[0xFFu8, 0xFE][..], 10).is_err());
    }
}

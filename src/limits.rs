//! Limits decided before any work: how much memory a run may plan for (`max_memory`), and the
//! estimate of what an input or a grid will need, checked against it from the header and the
//! options alone.

use crate::Error;
use crate::Invalid;

/// The default of `max_memory`: 2 GiB, so that a run stays well inside a 4 GB address space
/// (threads, the Vulkan driver and the allocator take their share).
pub const DEFAULT_MAX_MEMORY: u64 = 2 << 30;
/// `max_memory`'s default as the command line spells it.
pub const DEFAULT_MAX_MEMORY_ARG: &str = "2G";

/// What a multi-scale tiling keeps per cell, all stages and outputs together (4096 x 4096 cells
/// take 1.4 GB on the reference machine: 83 bytes a cell; rounded up).
pub const TILING_BYTES_PER_CELL: u64 = 128;

/// Fails when a `cols x rows` tiling would need more than `limit` bytes.
pub fn check_grid(cols: usize, rows: usize, limit: u64) -> Result<(), Error> {
    check_cells("a tiling", cols, rows, TILING_BYTES_PER_CELL, limit)
}

/// What the rate-distortion tiler keeps per cell (1000 x 1000 cells took 379 MB on the
/// reference machine, the block steps' memo of 64 MiB included: 379 bytes a cell; rounded up).
pub const RD_TILING_BYTES_PER_CELL: u64 = 512;

/// Fails when a rate-distortion tiling of `cols x rows` cells would need more than `limit` bytes.
pub fn check_rd_grid(cols: usize, rows: usize, limit: u64) -> Result<(), Error> {
    check_cells("a rate-distortion tiling", cols, rows, RD_TILING_BYTES_PER_CELL, limit)
}

/// Fails when `what` of `cols x rows` cells at `per_cell` bytes a cell would need more than
/// `limit` bytes.
fn check_cells(what: &str, cols: usize, rows: usize, per_cell: u64, limit: u64) -> Result<(), Error> {
    let need = product(&[cols as u64, rows as u64, per_cell]);
    check_memory(&format!("{what} of {cols} x {rows} cells"), need, limit)
}

/// Parses a size in bytes: a number with an optional `K`, `M`, `G` or `T` (powers of 1024).
pub fn parse_memory(s: &str) -> Result<u64, Invalid> {
    let t = s.trim();
    let (number, unit) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => (&t[..i], c.to_ascii_uppercase()),
        _ => (t, 'B'),
    };
    let scale = match unit {
        'B' => 1u64,
        'K' => 1 << 10,
        'M' => 1 << 20,
        'G' => 1 << 30,
        'T' => 1 << 40,
        _ => return Err(format!("{s:?} is not a size (e.g. 512M, 2G)").into()),
    };
    let v: f64 = number.trim().parse().map_err(|_| format!("{s:?} is not a size (e.g. 512M, 2G)"))?;
    let bytes = v * scale as f64;
    if !(bytes.is_finite() && bytes >= (1u64 << 20) as f64 && bytes <= (1u64 << 50) as f64) {
        return Err(format!("{s:?} must be between 1M and 1024T").into());
    }
    Ok(bytes as u64)
}

/// A number for a message: as written when it is of a sensible size, in exponent form otherwise
/// (`1e308`, not 309 digits).
pub fn number(v: f64) -> String {
    if v == 0.0 || (1e-6..1e9).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

/// `bytes` for a person: `1.5 GB`, `300 MB`.
pub fn format_bytes(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 => format!("{:.1} GB", b as f64 / (1u64 << 30) as f64),
        b => format!("{} MB", b.div_ceil(1 << 20)),
    }
}

/// Fails when `need` bytes (for `what`) are over `limit`, with one line naming both and the option
/// that raises the limit.
pub fn check_memory(what: &str, need: u64, limit: u64) -> Result<(), Error> {
    if need > limit {
        return Err(Error::Param(format!(
            "{what} needs about {}, over the {} of max_memory (raise it to go on)",
            format_bytes(need),
            format_bytes(limit)
        )));
    }
    Ok(())
}

/// `a * b * c` in bytes, saturating instead of wrapping (an estimate only has to be too large).
pub fn product(factors: &[u64]) -> u64 {
    factors.iter().fold(1u64, |acc, &f| acc.saturating_mul(f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_their_units_and_refuse_nonsense() {
        assert_eq!(parse_memory("2G"), Ok(2 << 30));
        assert_eq!(parse_memory("512m"), Ok(512 << 20));
        assert_eq!(parse_memory("1.5G"), Ok(3 << 29));
        assert_eq!(parse_memory("1048576"), Ok(1 << 20));
        for bad in ["", "G", "-1G", "1e400", "NaN", "2Q", "100K"] {
            assert!(parse_memory(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_need_over_the_limit_names_the_option() {
        assert!(check_memory("x", 10, 10).is_ok());
        let e = check_memory("a 65500 x 65500 image", product(&[65500, 65500, 7]), 2 << 30).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a 65500 x 65500 image needs about 28.0 GB, over the 2.0 GB of max_memory (raise it to go on)"
        );
        assert_eq!(product(&[u64::MAX, 2]), u64::MAX);
        assert_eq!([number(1e308), number(-0.1), number(2.5e-9), number(f64::NAN)], ["1e308", "-0.1", "2.5e-9", "NaN"]);
    }
}

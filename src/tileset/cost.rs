//! What building the combined tiles of a set costs, estimated before any work, so that option
//! combinations that would run for minutes are refused with a line instead.
//!
//! The exact generator answers one request per (boundary class, density patch) for the Hungarian
//! assignment, each a dynamic programme over the raster frontier: about `n^(k+2) k^2` steps for
//! `n` colours and side `k`. Calibrated on the 2-core reference machine, where 6 colours with 4x4
//! tiles took 235 s and 3 colours with 8x8 tiles 37 s: 5e-8 s a step is on the slow side of both.

use super::class_count;
use super::combined::representative_patches;
use super::generate::Generator;
use crate::Error;
use crate::limits::number;

/// Seconds per dynamic-programming step (the slower of the two calibrations, rounded up).
const SECONDS_PER_STEP: f64 = 5e-8;
/// The longest build accepted without being asked for.
pub const MAX_BUILD_SECONDS: f64 = 20.0;

/// Estimated seconds to build the k x k tiles of a set with `colors` colours by `generator`
/// (the paper's randomised search is bounded by its restarts, and not estimated).
pub fn build_seconds(colors: usize, k: usize, generator: Generator) -> f64 {
    if generator == Generator::Paper || k < 2 {
        return 0.0;
    }
    let (uniform, ramps) = representative_patches(k);
    let requests = (class_count(colors) * (uniform.len() + ramps.len())) as f64;
    requests * (colors as f64).powi(k as i32 + 2) * (k * k) as f64 * SECONDS_PER_STEP
}

/// Fails, naming the options, when building the k x k tiles would take over [`MAX_BUILD_SECONDS`].
pub fn check_build(colors: usize, k: usize, generator: Generator) -> Result<(), Error> {
    let s = build_seconds(colors, k, generator);
    if s > MAX_BUILD_SECONDS {
        return Err(Error::Param(format!(
            "building the {k}x{k} tiles for {colors} colours would take about {} s ({} boundary classes, \
             exact generator): use fewer --colors, drop {k} from --sizes, or pass --generator paper",
            number(s.round()),
            class_count(colors)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_the_slow_combinations_are_refused() {
        for (colors, k) in [(3, 2), (3, 4), (4, 4), (6, 2)] {
            assert!(check_build(colors, k, Generator::Exact).is_ok(), "{colors} colours, {k}x{k}");
        }
        for (colors, k) in [(6, 4), (3, 8), (5, 8)] {
            let e = check_build(colors, k, Generator::Exact).unwrap_err().to_string();
            assert!(e.contains(&format!("{k}x{k} tiles for {colors} colours")), "{e}");
            assert!(check_build(colors, k, Generator::Paper).is_ok());
        }
    }
}

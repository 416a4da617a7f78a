//! The perceived error (issue 8): people see a wall from a distance and the eye averages
//! neighbouring tiles, so halftoning measures the error after a low-pass filter. Here the filter
//! is a Gaussian of `sigma` cells, truncated at 3 sigma and renormalised at the wall's border (a
//! uniform error stays that error at the border); the perceived error is the mean over cells of
//! |G_sigma * (T - D)|. sigma = 0 gives the mean cell error.

/// The truncated, unnormalised 1-D Gaussian of `sigma` cells: weights for offsets -R..=R.
pub fn gaussian_taps(sigma: f64) -> Vec<f64> {
    let radius = (3.0 * sigma).ceil() as usize;
    (0..=2 * radius)
        .map(|i| {
            let x = i as f64 - radius as f64;
            if sigma > 0.0 { (-0.5 * x * x / (sigma * sigma)).exp() } else { 1.0 }
        })
        .collect()
}

/// Per position of a line of `len` cells, the sum of the taps that fall inside it.
pub fn tap_norms(taps: &[f64], len: usize) -> Vec<f64> {
    let radius = taps.len() / 2;
    (0..len)
        .map(|p| {
            (0..taps.len()).filter(|&i| (p + i).checked_sub(radius).is_some_and(|q| q < len)).map(|i| taps[i]).sum()
        })
        .collect()
}

/// 1-D pass of the border-renormalised filter along rows (`stride` 1) or columns (`stride` cols).
fn blur_line(values: &[f64], out: &mut [f64], taps: &[f64], norms: &[f64], len: usize, start: usize, stride: usize) {
    let radius = taps.len() / 2;
    for p in 0..len {
        let lo = p.saturating_sub(radius);
        let hi = (p + radius).min(len - 1);
        let sum: f64 = (lo..=hi).map(|q| taps[q + radius - p] * values[start + q * stride]).sum();
        out[start + p * stride] = sum / norms[p];
    }
}

/// G_sigma * `values` on a `cols x rows` grid (row-major), separably.
pub fn blur(values: &[f64], cols: usize, rows: usize, sigma: f64) -> Vec<f64> {
    let taps = gaussian_taps(sigma);
    let (norm_x, norm_y) = (tap_norms(&taps, cols), tap_norms(&taps, rows));
    let mut across = vec![0.0; values.len()];
    for r in 0..rows {
        blur_line(values, &mut across, &taps, &norm_x, cols, r * cols, 1);
    }
    let mut out = vec![0.0; values.len()];
    for c in 0..cols {
        blur_line(&across, &mut out, &taps, &norm_y, rows, c, cols);
    }
    out
}

/// Mean over cells of |G_sigma * (target - density)|.
pub fn perceived_error(target: &[f64], density: &[f64], cols: usize, rows: usize, sigma: f64) -> f64 {
    let diff: Vec<f64> = target.iter().zip(density).map(|(t, d)| t - d).collect();
    blur(&diff, cols, rows, sigma).iter().map(|e| e.abs()).sum::<f64>() / diff.len().max(1) as f64
}

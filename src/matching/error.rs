//! The matching error of a density patch D against a k x k tile T (section 4.3.5, Eq. 1-4):
//!
//! Error(D, T) = alpha E_avg + beta E_max + gamma E_grad, with E_avg = mean |D_ij - T_ij| (Eq. 2),
//! E_max = max |D_ij - T_ij| (Eq. 3) and E_grad = mean over the (k-1)^2 inner grid points of
//! |G_D - G_T|, G the gradient magnitude (Eq. 4). For k = 1 it is |D - T|.
//!
//! Everything is computed in exact integers so that every backend (the CPU reference here, the GPU
//! kernel in `shaders/match_error.wgsl`) ranks candidates identically: densities are quantised to
//! multiples of 1/4095, weights are tenths, the gradient at an inner point is the L1 norm of the
//! central differences of the four cells around it, and the three means are brought onto the common
//! denominator 2 k^2 (k-1)^2. [`error_scale`] turns the integer back into a density error.

/// Densities are multiples of 1 / `LEVELS`.
pub const LEVELS: u32 = 4095;

/// Largest tile side the integer error supports (u32 does not overflow up to 8).
pub const MAX_K: usize = 8;

/// A weight set (alpha, beta, gamma) in tenths; the three sum to 10.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Weights {
    pub alpha: u32,
    pub beta: u32,
    pub gamma: u32,
}

/// Weights for uniform (low-gradient) patches: the max error dominates (section 4.3.5).
pub const UNIFORM: Weights = Weights { alpha: 2, beta: 6, gamma: 2 };
/// Weights for non-uniform patches: average and gradient error dominate.
pub const GRADIENT: Weights = Weights { alpha: 4, beta: 2, gamma: 4 };

/// A density quantised to a multiple of 1/4095.
pub fn quantise(d: f32) -> u16 {
    (d.clamp(0.0, 1.0) * LEVELS as f32).round() as u16
}

/// Twice the L1 gradient magnitude at inner point (i, j), between cells (i..i+2, j..j+2).
#[inline]
pub fn gradient2(p: &[u16], k: usize, i: usize, j: usize) -> u32 {
    let a = p[i * k + j] as i32;
    let b = p[i * k + j + 1] as i32;
    let c = p[(i + 1) * k + j] as i32;
    let d = p[(i + 1) * k + j + 1] as i32;
    ((b - a + d - c).abs() + (c - a + d - b).abs()) as u32
}

/// The (k-1)^2 values of [`gradient2`], row-major.
pub fn gradients(p: &[u16], k: usize) -> Vec<u32> {
    let mut out = Vec::with_capacity(k.saturating_sub(1).pow(2));
    gradients_into(p, k, &mut out);
    out
}

/// [`gradients`] into a reused buffer.
pub fn gradients_into(p: &[u16], k: usize, out: &mut Vec<u32>) {
    out.clear();
    out.resize(k.saturating_sub(1).pow(2), 0);
    gradients_to(p, k, out);
}

/// [`gradients`] into `out`, exactly (k-1)^2 long (a buffer on the stack: the generator's trials).
pub fn gradients_to(p: &[u16], k: usize, out: &mut [u32]) {
    let inner = k.saturating_sub(1);
    assert_eq!(out.len(), inner * inner, "room for the (k-1)^2 gradients");
    for i in 0..inner {
        for j in 0..inner {
            out[i * inner + j] = gradient2(p, k, i, j);
        }
    }
}

/// The integer that [`patch_error`] returns for an error of 1.0 in density.
pub fn error_scale(k: usize) -> f64 {
    if k == 1 { LEVELS as f64 } else { (10 * 2 * k * k * (k - 1) * (k - 1)) as f64 * LEVELS as f64 }
}

/// Whether a target patch counts as uniform: its mean gradient magnitude (in density per cell) is
/// at most `threshold`.
pub fn is_uniform(target_gradients: &[u32], k: usize, threshold: f64) -> bool {
    let sum: u32 = target_gradients.iter().sum();
    (sum as f64) <= threshold * (2 * (k - 1) * (k - 1)) as f64 * LEVELS as f64
}

/// Eq. 1 times [`error_scale`]: `target` and `tile` are k x k quantised densities, `target_grad`
/// and `tile_grad` their [`gradients`].
pub fn patch_error(target: &[u16], target_grad: &[u32], tile: &[u16], tile_grad: &[u32], k: usize, w: Weights) -> u32 {
    let (mut sum, mut max) = (0u32, 0u32);
    for (&t, &d) in target.iter().zip(tile) {
        let e = (t as i32 - d as i32).unsigned_abs();
        sum += e;
        max = max.max(e);
    }
    if k == 1 {
        return sum;
    }
    let grad: u32 = target_grad.iter().zip(tile_grad).map(|(&a, &b)| (a as i32 - b as i32).unsigned_abs()).sum();
    let inner = ((k - 1) * (k - 1)) as u32;
    let cells = (k * k) as u32;
    // alpha sum/k^2 + beta max + gamma grad/(2 (k-1)^2), all over the denominator 2 k^2 (k-1)^2.
    w.alpha * sum * 2 * inner + w.beta * max * 2 * cells * inner + w.gamma * grad * cells
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 1-4 in floating point, written out independently.
    fn reference(d: &[f64], t: &[f64], k: usize, (a, b, g): (f64, f64, f64)) -> f64 {
        let diff: Vec<f64> = d.iter().zip(t).map(|(x, y)| (x - y).abs()).collect();
        let avg = diff.iter().sum::<f64>() / (k * k) as f64;
        let max = diff.iter().cloned().fold(0.0, f64::max);
        let grad = |p: &[f64], i: usize, j: usize| {
            let gx = (p[i * k + j + 1] - p[i * k + j] + p[(i + 1) * k + j + 1] - p[(i + 1) * k + j]) / 2.0;
            let gy = (p[(i + 1) * k + j] - p[i * k + j] + p[(i + 1) * k + j + 1] - p[i * k + j + 1]) / 2.0;
            gx.abs() + gy.abs()
        };
        let mut e_grad = 0.0;
        for i in 0..k - 1 {
            for j in 0..k - 1 {
                e_grad += (grad(d, i, j) - grad(t, i, j)).abs();
            }
        }
        a * avg + b * max + g * e_grad / ((k - 1) * (k - 1)) as f64
    }

    #[test]
    fn integer_error_equals_the_equations() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12345);
        let mut next = || rng.random::<f64>();
        for k in [2, 3, 4, 8] {
            for w in [UNIFORM, GRADIENT] {
                let d: Vec<u16> = (0..k * k).map(|_| quantise(next() as f32)).collect();
                let t: Vec<u16> = (0..k * k).map(|_| quantise(next() as f32)).collect();
                let e = patch_error(&d, &gradients(&d, k), &t, &gradients(&t, k), k, w) as f64 / error_scale(k);
                let f = |p: &[u16]| p.iter().map(|&v| v as f64 / LEVELS as f64).collect::<Vec<_>>();
                let r =
                    reference(&f(&d), &f(&t), k, (w.alpha as f64 / 10.0, w.beta as f64 / 10.0, w.gamma as f64 / 10.0));
                assert!((e - r).abs() < 1e-9, "k = {k}: {e} vs {r}");
            }
        }
    }

    #[test]
    fn k1_is_the_absolute_difference() {
        let e = patch_error(&[quantise(0.3)], &[], &[quantise(0.55)], &[], 1, UNIFORM);
        assert!((e as f64 / error_scale(1) - 0.25).abs() < 1e-3);
    }
}

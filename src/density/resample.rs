//! Area-averaging resampling: each cell is the exact mean of the field over its footprint.

use super::Field;

/// For each output sample along one axis: the input samples it overlaps and their overlap lengths,
/// normalised to sum to 1.
fn axis_weights(len_in: usize, len_out: usize) -> Vec<Vec<(usize, f32)>> {
    let scale = len_in as f64 / len_out as f64;
    (0..len_out)
        .map(|o| {
            let (a, b) = (o as f64 * scale, (o + 1) as f64 * scale);
            let first = a.floor() as usize;
            let last = (b.ceil() as usize).min(len_in);
            (first..last)
                .map(|i| {
                    let overlap = (b.min(i as f64 + 1.0) - a.max(i as f64)).max(0.0);
                    (i, (overlap / scale) as f32)
                })
                .filter(|&(_, w)| w > 0.0)
                .collect()
        })
        .collect()
}

/// Box-filter resampling of `field` to `cols x rows` (separable: columns first, then rows).
pub fn resample(field: &Field, cols: usize, rows: usize) -> Vec<f32> {
    let wx = axis_weights(field.width, cols);
    let wy = axis_weights(field.height, rows);
    let mut tmp = vec![0f32; field.height * cols];
    for y in 0..field.height {
        let src = &field.values[y * field.width..(y + 1) * field.width];
        for (c, w) in wx.iter().enumerate() {
            tmp[y * cols + c] = w.iter().map(|&(i, w)| src[i] * w).sum();
        }
    }
    let mut out = vec![0f32; cols * rows];
    for (r, w) in wy.iter().enumerate() {
        for &(y, wt) in w {
            for c in 0..cols {
                out[r * cols + c] += tmp[y * cols + c] * wt;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averages_exact_footprints() {
        // 3 x 1 field onto 2 cells: cell 0 = (a + b/2) / 1.5, cell 1 = (b/2 + c) / 1.5.
        let f = Field { width: 3, height: 1, values: vec![0.0, 0.6, 0.9] };
        let out = resample(&f, 2, 1);
        assert!((out[0] - 0.2).abs() < 1e-6 && (out[1] - 0.8).abs() < 1e-6, "{out:?}");
    }

    #[test]
    fn preserves_the_mean() {
        let values: Vec<f32> = (0..37 * 23).map(|i| ((i * 7919) % 101) as f32 / 100.0).collect();
        let f = Field { width: 37, height: 23, values };
        let mean_in: f32 = f.values.iter().sum::<f32>() / f.values.len() as f32;
        let out = resample(&f, 10, 5);
        let mean_out: f32 = out.iter().sum::<f32>() / out.len() as f32;
        assert!((mean_in - mean_out).abs() < 1e-4);
    }
}

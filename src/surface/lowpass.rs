//! The 10 mm low-pass of the paper's rough profiles (docs/model.md#surfaces, step 4).
//!
//! The grid is not periodic, so it is extended by mirroring (half-sample symmetric, the DCT-II
//! extension) before an ideal radial filter in the Fourier domain: the extension is continuous
//! across the borders, so the filter does not ring at the plate edges as a periodic one would.

use rustfft::num_complex::Complex;
use rustfft::{FftDirection, FftPlanner};

/// 2-D complex FFT in place over a row-major `rows × cols` array (unnormalised).
fn fft2(data: &mut [Complex<f64>], rows: usize, cols: usize, direction: FftDirection) {
    let mut planner = FftPlanner::new();
    planner.plan_fft(cols, direction).process(data);
    let mut transposed = vec![Complex::default(); rows * cols];
    transpose(data, &mut transposed, rows, cols);
    planner.plan_fft(rows, direction).process(&mut transposed);
    transpose(&transposed, data, cols, rows);
}

fn transpose(src: &[Complex<f64>], dst: &mut [Complex<f64>], rows: usize, cols: usize) {
    for i in 0..rows {
        for j in 0..cols {
            dst[j * rows + i] = src[i * cols + j];
        }
    }
}

/// Signed spatial frequency of FFT bin `k` of `n`, in cycles per metre.
fn bin_frequency(k: usize, n: usize, spacing_m: f64) -> f64 {
    let signed = if k <= n / 2 {
        k as f64
    } else {
        k as f64 - n as f64
    };
    signed / (n as f64 * spacing_m)
}

/// Spectrum of the mirror-extended `2·rows × 2·cols` grid.
fn mirrored_spectrum(values: &[f64], rows: usize, cols: usize) -> Vec<Complex<f64>> {
    let (er, ec) = (2 * rows, 2 * cols);
    let mut ext = vec![Complex::default(); er * ec];
    for i in 0..er {
        let si = if i < rows { i } else { er - 1 - i };
        for j in 0..ec {
            let sj = if j < cols { j } else { ec - 1 - j };
            ext[i * ec + j] = Complex::new(values[si * cols + sj], 0.0);
        }
    }
    fft2(&mut ext, er, ec, FftDirection::Forward);
    ext
}

/// Visit every bin of the extended spectrum with its radial frequency in cycles/m.
fn for_each_bin(rows: usize, cols: usize, spacing_m: f64, mut visit: impl FnMut(usize, f64)) {
    let (er, ec) = (2 * rows, 2 * cols);
    for i in 0..er {
        let fy = bin_frequency(i, er, spacing_m);
        for j in 0..ec {
            let fx = bin_frequency(j, ec, spacing_m);
            visit(i * ec + j, fx.hypot(fy));
        }
    }
}

/// Remove every wavelength shorter than `cutoff_m` (radial spatial frequency > 1/cutoff).
///
/// When the grid cannot carry such wavelengths (2Δ ≥ cutoff) the values are returned as they are.
pub fn lowpass_mirrored(
    values: &mut [f64],
    rows: usize,
    cols: usize,
    spacing_m: f64,
    cutoff_m: f64,
) {
    if 2.0 * spacing_m >= cutoff_m {
        return;
    }
    let mut spectrum = mirrored_spectrum(values, rows, cols);
    let f_cut = 1.0 / cutoff_m;
    for_each_bin(rows, cols, spacing_m, |k, f| {
        if f > f_cut {
            spectrum[k] = Complex::default();
        }
    });
    let (er, ec) = (2 * rows, 2 * cols);
    fft2(&mut spectrum, er, ec, FftDirection::Inverse);
    let scale = 1.0 / (er * ec) as f64;
    for i in 0..rows {
        for j in 0..cols {
            values[i * cols + j] = spectrum[i * ec + j].re * scale;
        }
    }
}

/// Spectral energy of the mirror-extended grid at wavelengths shorter than `cutoff_m`, and the
/// total energy without the mean: `(above, total)`. Used to check the low-pass.
pub fn mirrored_spectrum_energy_above(
    values: &[f64],
    rows: usize,
    cols: usize,
    spacing_m: f64,
    cutoff_m: f64,
) -> (f64, f64) {
    let spectrum = mirrored_spectrum(values, rows, cols);
    let f_cut = 1.0 / cutoff_m;
    let (mut above, mut total) = (0.0, 0.0);
    for_each_bin(rows, cols, spacing_m, |k, f| {
        let e = spectrum[k].norm_sqr();
        if k != 0 {
            total += e;
        }
        if f > f_cut {
            above += e;
        }
    });
    (above, total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_long_waves_and_removes_short_ones() {
        let (rows, cols, dx) = (40, 64, 0.002);
        // A 32 mm wave plus a 5.33 mm one: both whole periods of the 256 mm mirror extension, so
        // each sits on one Fourier bin.
        let wave = |x: f64, l: f64| (2.0 * std::f64::consts::PI * x / l).cos();
        let mut v: Vec<f64> = (0..rows * cols)
            .map(|k| {
                let x = ((k % cols) as f64 + 0.5) * dx;
                wave(x, 0.032) + 0.5 * wave(x, 0.256 / 48.0)
            })
            .collect();
        let (above, total) = mirrored_spectrum_energy_above(&v, rows, cols, dx, 0.010);
        assert!(above / total > 0.1);
        lowpass_mirrored(&mut v, rows, cols, dx, 0.010);
        for (k, value) in v.iter().enumerate() {
            let x = ((k % cols) as f64 + 0.5) * dx;
            assert!((value - wave(x, 0.032)).abs() < 1e-9, "{k}: {value}");
        }
        let (above, total) = mirrored_spectrum_energy_above(&v, rows, cols, dx, 0.010);
        assert!(above / total < 1e-24, "{above} {total}");
    }
}

//! Transforms of real rows of even length N by one complex transform of length N/2 and a pass of
//! twiddles: the row x is packed as z_j = x_2j + i x_2j+1, and the pass turns Z = FFT(z) into
//! the N/2 + 1 bins of X (forward) or back (inverse). This is realfft's method with its
//! operations in its order, so the values are realfft's to the bit (tested).
//!
//! Written here because realfft runs that pass behind a trait object, compiled for the
//! baseline target, one bin at a time: at 5 mm it took as long as the half-length transform it
//! follows (docs/physics.md, round 9). Here the pass is compiled for AVX2 as well
//! (`simd::dispatch_avx2`), on bins laid out so that it vectorises: the bins k and N/2 − k it
//! pairs are taken from two arrays read in the same direction.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftNum, FftPlanner};

use crate::simd::dispatch_avx2;

/// A real-row transform of one even length, both directions.
pub(crate) struct RealRowTransform<T: FftNum> {
    forward: Arc<dyn Fft<T>>,
    inverse: Arc<dyn Fft<T>>,
    /// e^(−2πik/N) / 2 for k = 1, 2, … below N/4 (forward pass).
    forward_twiddles: Vec<Complex<T>>,
    /// e^(+2πik/N) for the same k (inverse pass).
    inverse_twiddles: Vec<Complex<T>>,
}

impl<T: FftNum> RealRowTransform<T> {
    /// The transform of rows of `len` samples (even, at least 2).
    pub fn new(len: usize, planner: &mut FftPlanner<T>) -> Self {
        assert!(
            len >= 2 && len % 2 == 0,
            "real rows of even length, got {len}"
        );
        let sample = |v: f64| T::from_f64(v).expect("a twiddle is a sample");
        let twiddles: Vec<Complex<T>> = (1..len.div_ceil(4))
            .map(|k| {
                let angle = -2.0 * std::f64::consts::PI / len as f64 * k as f64;
                Complex::new(sample(angle.cos()), sample(angle.sin()))
            })
            .collect();
        let half = sample(0.5);
        RealRowTransform {
            forward: planner.plan_fft_forward(len / 2),
            inverse: planner.plan_fft_inverse(len / 2),
            forward_twiddles: twiddles.iter().map(|w| *w * half).collect(),
            inverse_twiddles: twiddles.iter().map(|w| w.conj()).collect(),
        }
    }

    /// Packed samples of one row: N/2.
    pub fn packed_len(&self) -> usize {
        self.forward.len()
    }

    /// Scratch the transforms and their passes need (complex values).
    pub fn scratch_len(&self) -> usize {
        self.forward
            .get_outofplace_scratch_len()
            .max(self.inverse.get_outofplace_scratch_len())
            .max(self.forward_twiddles.len())
    }

    /// bins ← the N/2 + 1 bins of the real row packed in `packed` (which is overwritten).
    pub fn forward(
        &self,
        packed: &mut [Complex<T>],
        bins: &mut [Complex<T>],
        scratch: &mut [Complex<T>],
    ) {
        let n = self.packed_len();
        assert_eq!(bins.len(), n + 1);
        self.forward
            .process_outofplace_with_scratch(packed, &mut bins[..n], scratch);
        let first = bins[0];
        bins[0] = Complex::new(first.re + first.im, T::zero());
        bins[n] = Complex::new(first.re - first.im, T::zero());
        untwist(bins, &self.forward_twiddles, scratch);
        if (n + 1) % 2 == 1 {
            let centre = &mut bins[n / 2];
            centre.im = -centre.im;
        }
    }

    /// packed ← the real row (packed, N times its value) of the N/2 + 1 bins in `bins`, whose
    /// first and last imaginary parts must be zero (`bins` is overwritten).
    pub fn inverse(
        &self,
        bins: &mut [Complex<T>],
        packed: &mut [Complex<T>],
        scratch: &mut [Complex<T>],
    ) {
        let n = self.packed_len();
        assert_eq!(bins.len(), n + 1);
        let (first, last) = (bins[0], bins[n]);
        let (sum, diff) = (first + last, first - last);
        bins[0] = Complex::new(sum.re - sum.im, diff.re - diff.im);
        twist(bins, &self.inverse_twiddles, scratch);
        if (n + 1) % 2 == 1 {
            let centre = bins[n / 2];
            bins[n / 2] = (centre + centre).conj();
        }
        self.inverse
            .process_outofplace_with_scratch(&mut bins[..n], packed, scratch);
    }
}

/// Copies the bins N/2 − k, for k = 1 … `pairs`, into `reversed[k − 1]`, so that the passes
/// read both bins of a pair going up.
fn reversed_partners<T: Copy>(bins: &[Complex<T>], pairs: usize, reversed: &mut [Complex<T>]) {
    let n = bins.len() - 1;
    for (r, b) in reversed[..pairs]
        .iter_mut()
        .zip(bins[n - pairs..n].iter().rev())
    {
        *r = *b;
    }
}

/// Writes `reversed[k − 1]` back to bin N/2 − k.
fn restore_partners<T: Copy>(bins: &mut [Complex<T>], pairs: usize, reversed: &[Complex<T>]) {
    let n = bins.len() - 1;
    for (b, r) in bins[n - pairs..n].iter_mut().rev().zip(&reversed[..pairs]) {
        *b = *r;
    }
}

/// Of a pair of bins (a, b) and its twiddle w: a + b, a − b and the real and imaginary parts
/// of the twiddled terms both passes combine them with (realfft's operations in its order).
#[inline(always)]
fn pair_terms<T: FftNum>(
    a: Complex<T>,
    b: Complex<T>,
    twiddle: Complex<T>,
) -> (Complex<T>, Complex<T>, T, T) {
    let (sum, diff) = (a + b, a - b);
    let (re_sum, im_sum) = (sum * twiddle.re, sum * twiddle.im);
    let (re_diff, im_diff) = (diff * twiddle.re, diff * twiddle.im);
    (sum, diff, re_sum.im + im_diff.re, im_sum.im - re_diff.re)
}

dispatch_avx2! {
    /// The forward pass on the pairs (k, N/2 − k), k = 1 … below N/4, with the partners in
    /// `scratch` (as realfft: sum and difference of the pair, twiddled by w_k / 2).
    fn untwist<T: FftNum>(bins: &mut [Complex<T>], twiddles: &[Complex<T>], scratch: &mut [Complex<T>]) {
        let pairs = twiddles.len();
        reversed_partners(bins, pairs, scratch);
        let half = T::from_f64(0.5).expect("0.5 is a sample");
        for ((out, out_rev), twiddle) in bins[1..=pairs]
            .iter_mut()
            .zip(scratch[..pairs].iter_mut())
            .zip(twiddles)
        {
            let (sum, diff, twiddled_re, twiddled_im) = pair_terms(*out, *out_rev, *twiddle);
            let (half_sum_re, half_diff_im) = (half * sum.re, half * diff.im);
            *out = Complex::new(half_sum_re + twiddled_re, half_diff_im + twiddled_im);
            *out_rev = Complex::new(half_sum_re - twiddled_re, twiddled_im - half_diff_im);
        }
        restore_partners(bins, pairs, scratch);
    }
}

dispatch_avx2! {
    /// The inverse pass on the same pairs, with the conjugate twiddles (as realfft).
    fn twist<T: FftNum>(bins: &mut [Complex<T>], twiddles: &[Complex<T>], scratch: &mut [Complex<T>]) {
        let pairs = twiddles.len();
        reversed_partners(bins, pairs, scratch);
        for ((input, input_rev), twiddle) in bins[1..=pairs]
            .iter_mut()
            .zip(scratch[..pairs].iter_mut())
            .zip(twiddles)
        {
            let (sum, diff, twiddled_re, twiddled_im) = pair_terms(*input, *input_rev, *twiddle);
            *input = Complex::new(sum.re - twiddled_re, diff.im - twiddled_im);
            *input_rev = Complex::new(sum.re + twiddled_re, -twiddled_im - diff.im);
        }
        restore_partners(bins, pairs, scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use realfft::RealFftPlanner;

    /// A pseudo-random row of `len` samples.
    fn row<T: FftNum>(len: usize) -> Vec<T> {
        (0..len)
            .map(|k| T::from_f64(((k * 7919) % 101) as f64 / 101.0 - 0.4).expect("a sample"))
            .collect()
    }

    fn packed<T: FftNum>(x: &[T]) -> Vec<Complex<T>> {
        x.chunks(2).map(|p| Complex::new(p[0], p[1])).collect()
    }

    /// Both directions against realfft, to the bit, at lengths with N/2 even and odd.
    fn check_against_realfft<T: FftNum>(len: usize) {
        let transform = RealRowTransform::<T>::new(len, &mut FftPlanner::new());
        let mut real_planner = RealFftPlanner::<T>::new();
        let (forward, inverse) = (
            real_planner.plan_fft_forward(len),
            real_planner.plan_fft_inverse(len),
        );
        let x = row::<T>(len);
        let mut expected = forward.make_output_vec();
        forward.process(&mut x.clone(), &mut expected).unwrap();
        let mut scratch = vec![Complex::new(T::zero(), T::zero()); transform.scratch_len()];
        let mut bins = vec![Complex::new(T::zero(), T::zero()); len / 2 + 1];
        transform.forward(&mut packed(&x), &mut bins, &mut scratch);
        assert_eq!(bins, expected, "forward, N = {len}");
        let mut expected_row = inverse.make_output_vec();
        inverse
            .process(&mut bins.clone(), &mut expected_row)
            .unwrap();
        let mut back = vec![Complex::new(T::zero(), T::zero()); len / 2];
        transform.inverse(&mut bins, &mut back, &mut scratch);
        assert_eq!(back, packed(&expected_row), "inverse, N = {len}");
    }

    #[test]
    fn real_rows_are_realfft_to_the_bit() {
        for len in [2, 4, 6, 10, 12, 720, 1680] {
            check_against_realfft::<f32>(len);
            check_against_realfft::<f64>(len);
        }
    }
}

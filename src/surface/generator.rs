//! The paper's rough profiles a, b, c (docs/model.md#surfaces, Fig. 3).
//!
//! Three lattices of 10 × 10, 30 × 30 and 90 × 90 random values are spread over the footprint,
//! interpolated onto the grid by Catmull–Rom bicubic convolution, summed cumulatively, low-passed
//! at the cutoff wavelength and normalised to [0, max height].
//!
//! The random values come from ChaCha8 seeded with `seed_from_u64`, turned into floats by
//! taking the top 53 bits of each `next_u64`: both steps are fixed algorithms, so a seed gives
//! the same lattice on every platform and with every version of the crates.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Surface, lowpass_mirrored, normalise_to_range};
use crate::error::{Result, require_positive};

/// Which of the paper's three profiles: a has only the 10 × 10 lattice, b adds 30 × 30, c adds
/// 90 × 90 (increasing lateral detail).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PaperProfile {
    /// 10 × 10 lattice only.
    A,
    /// 10 × 10 + 30 × 30.
    B,
    /// 10 × 10 + 30 × 30 + 90 × 90 (the paper's reference).
    C,
}

/// Lattice sizes, coarsest first.
const LATTICE_SIZES: [usize; 3] = [10, 30, 90];

impl PaperProfile {
    /// How many lattices are summed for this profile.
    fn lattice_count(self) -> usize {
        match self {
            PaperProfile::A => 1,
            PaperProfile::B => 2,
            PaperProfile::C => 3,
        }
    }
}

/// The three lattices' values in [0, 1) for `seed`, drawn in order 10², 30², 90² (row-major).
pub fn lattice_values(seed: u64) -> [Vec<f64>; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draw = |n: usize| -> Vec<f64> {
        (0..n)
            .map(|_| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
            .collect()
    };
    LATTICE_SIZES.map(|n| draw(n * n))
}

/// Catmull–Rom (Keys, a = −½) weights for the four nodes around fractional offset `t` ∈ [0, 1).
fn catmull_rom_weights(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        -0.5 * t3 + t2 - 0.5 * t,
        1.5 * t3 - 2.5 * t2 + 1.0,
        -1.5 * t3 + 2.0 * t2 + 0.5 * t,
        0.5 * t3 - 0.5 * t2,
    ]
}

/// Interpolation matrix row for each of `points` cell centres across a lattice of `nodes`
/// evenly spread over the same length: `(first node index, weights)` with clamped indices.
fn interpolation_stencils(nodes: usize, points: usize) -> Vec<([usize; 4], [f64; 4])> {
    (0..points)
        .map(|p| {
            let s = (p as f64 + 0.5) / points as f64 * (nodes - 1) as f64;
            let base = (s.floor() as usize).min(nodes - 2);
            let w = catmull_rom_weights(s - base as f64);
            let idx =
                [-1i64, 0, 1, 2].map(|o| (base as i64 + o).clamp(0, nodes as i64 - 1) as usize);
            (idx, w)
        })
        .collect()
}

/// One lattice interpolated along x at every column: `partial[r][j] = Σₖ wₖ(j) lattice[r][idxₖ(j)]`,
/// with the stencils of the rows, for the pass along y.
struct AlongX {
    partial: Vec<f64>,
    along_y: Vec<([usize; 4], [f64; 4])>,
}

impl AlongX {
    fn new(lattice: &[f64], n: usize, rows: usize, cols: usize) -> AlongX {
        let along_x = interpolation_stencils(n, cols);
        let mut partial = vec![0.0; n * cols];
        for (lattice_row, partial_row) in lattice.chunks(n).zip(partial.chunks_mut(cols)) {
            for (p, (idx, w)) in partial_row.iter_mut().zip(&along_x) {
                *p = w[0] * lattice_row[idx[0]]
                    + w[1] * lattice_row[idx[1]]
                    + w[2] * lattice_row[idx[2]]
                    + w[3] * lattice_row[idx[3]];
            }
        }
        AlongX {
            partial,
            along_y: interpolation_stencils(n, rows),
        }
    }

    /// Add the lattice's separable bicubic interpolation at grid row `i` to `heights_row`.
    fn add_row(&self, i: usize, heights_row: &mut [f64]) {
        let cols = heights_row.len();
        let (idx, w) = &self.along_y[i];
        let [a, b, c, d] = idx.map(|r| &self.partial[r * cols..(r + 1) * cols]);
        for ((((h, a), b), c), d) in heights_row.iter_mut().zip(a).zip(b).zip(c).zip(d) {
            *h += w[0] * a + w[1] * b + w[2] * c + w[3] * d;
        }
    }
}

/// The paper's rough profile on a `rows × cols` grid of spacing Δ: heights from 0 to
/// `max_height_m`, wavelengths shorter than `cutoff_m` removed.
pub fn paper_profile(
    profile: PaperProfile,
    seed: u64,
    rows: usize,
    cols: usize,
    spacing_m: f64,
    cutoff_m: f64,
    max_height_m: f64,
) -> Result<Surface> {
    require_positive("grid spacing (m)", spacing_m)?;
    require_positive("low-pass cutoff (m)", cutoff_m)?;
    require_positive("max height (m)", max_height_m)?;
    let lattices = lattice_values(seed);
    let interpolated: Vec<AlongX> = lattices
        .iter()
        .zip(&LATTICE_SIZES)
        .take(profile.lattice_count())
        .map(|(lattice, &n)| AlongX::new(lattice, n, rows, cols))
        .collect();
    let mut heights = vec![0.0; rows * cols];
    if cols > 0 {
        heights
            .par_chunks_mut(cols)
            .enumerate()
            .for_each(|(i, row)| interpolated.iter().for_each(|l| l.add_row(i, row)));
    }
    lowpass_mirrored(&mut heights, rows, cols, spacing_m, cutoff_m);
    normalise_to_range(&mut heights, max_height_m);
    Surface::new(rows, cols, spacing_m, heights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catmull_rom_is_interpolating_and_partition_of_unity() {
        for t in [0.0, 0.25, 0.5, 0.9] {
            let w = catmull_rom_weights(t);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        }
        assert_eq!(catmull_rom_weights(0.0), [0.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn lattice_sizes_match_the_paper() {
        let l = lattice_values(7);
        assert_eq!(l.each_ref().map(|v| v.len()), [100, 900, 8100]);
        assert!(l.iter().flatten().all(|v| (0.0..1.0).contains(v)));
    }
}

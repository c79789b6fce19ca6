//! The height map itself: a row-major grid of heights with its spacing, its statistics, and
//! the flat and power-law surfaces that need no generator.

use crate::error::{Error, Result, number_text, require_positive};
use crate::resources::ensure_fits;

/// A height map on a square grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    rows: usize,
    cols: usize,
    spacing_m: f64,
    heights_m: Vec<f64>,
}

/// Height statistics of a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSummary {
    /// Rows (along y).
    pub rows: usize,
    /// Columns (along x).
    pub cols: usize,
    /// Grid spacing Δ in m.
    pub spacing_m: f64,
    /// Lowest height in m.
    pub min_height_m: f64,
    /// Highest height in m.
    pub max_height_m: f64,
    /// Root mean square of the height about its mean, in m.
    pub rms_height_m: f64,
    /// Root mean square of |∇h| (central differences inside, one-sided at the edges).
    pub rms_slope: f64,
}

impl Surface {
    /// A surface from row-major heights; rejects empty grids, wrong lengths and non-finite values.
    pub fn new(rows: usize, cols: usize, spacing_m: f64, heights_m: Vec<f64>) -> Result<Self> {
        require_positive("grid spacing (m)", spacing_m)?;
        if rows == 0 || cols == 0 {
            return Err(Error::invalid(
                "surface grid",
                format!("{rows} x {cols}"),
                "at least 1 x 1 cells",
            ));
        }
        if heights_m.len() != rows * cols {
            return Err(Error::invalid(
                "surface heights",
                format!("{} values", heights_m.len()),
                &format!("rows x cols = {} values", rows * cols),
            ));
        }
        if let Some(k) = heights_m.iter().position(|h| !h.is_finite()) {
            return Err(Error::invalid(
                &format!("height at row {}, column {}", k / cols + 1, k % cols + 1),
                heights_m[k],
                "a finite number (m)",
            ));
        }
        Ok(Surface {
            rows,
            cols,
            spacing_m,
            heights_m,
        })
    }

    /// A flat surface (h = 0) of `rows × cols` cells: the flat-punch reference of Fig. 4a.
    pub fn flat(rows: usize, cols: usize, spacing_m: f64) -> Result<Self> {
        Self::new(rows, cols, spacing_m, vec![0.0; rows * cols])
    }

    /// The axisymmetric body f(r) = α^(1−n) rⁿ of Fig. 2, as heights h = −f on an odd square
    /// grid covering r ≤ α, so that one cell centre sits on the tip.
    pub fn power_law(exponent: f64, alpha_m: f64, spacing_m: f64) -> Result<Self> {
        let c = power_law_coefficient(exponent, alpha_m)?;
        require_positive("grid spacing (m)", spacing_m)?;
        let side = 2.0 * (alpha_m / spacing_m).round() + 1.0;
        ensure_fits(
            || {
                let side = number_text(side);
                format!("a power-law body of {side} x {side} cells")
            },
            (side * side * 8.0).min(u64::MAX as f64) as u64,
        )?;
        let half = (alpha_m / spacing_m).round() as usize;
        let n = 2 * half + 1;
        let heights = (0..n * n)
            .map(|k| {
                let x = (k % n) as f64 - half as f64;
                let y = (k / n) as f64 - half as f64;
                -c * (x.hypot(y) * spacing_m).powf(exponent)
            })
            .collect();
        Self::new(n, n, spacing_m, heights)
    }

    /// Number of rows (along y).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (along x).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Grid spacing Δ in m.
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// Row-major heights in m.
    pub fn heights_m(&self) -> &[f64] {
        &self.heights_m
    }

    /// Area of one cell, Δ², in m².
    pub fn cell_area_m2(&self) -> f64 {
        self.spacing_m * self.spacing_m
    }

    /// Area of the whole footprint in m².
    pub fn area_m2(&self) -> f64 {
        self.cell_area_m2() * (self.rows * self.cols) as f64
    }

    /// Highest height in m.
    pub fn max_height_m(&self) -> f64 {
        self.heights_m
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Initial gap g0 = max(h) − h to a rigid flat plate touching the highest point.
    pub fn initial_gap_m(&self) -> Vec<f64> {
        let top = self.max_height_m();
        self.heights_m.iter().map(|h| top - h).collect()
    }

    /// The same surface with every height multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Result<Self> {
        let heights = self.heights_m.iter().map(|h| h * factor).collect();
        Self::new(self.rows, self.cols, self.spacing_m, heights)
    }

    /// The surface sampled at spacing `factor × Δ` by bilinear interpolation at the coarse cell
    /// centres (the coarse grid covers the same footprint, rounded up to whole cells).
    pub fn coarsened(&self, factor: usize) -> Result<Self> {
        if factor <= 1 {
            return Ok(self.clone());
        }
        let rows = self.rows.div_ceil(factor);
        let cols = self.cols.div_ceil(factor);
        let f = factor as f64;
        let mut heights = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            let y = (i as f64 + 0.5) * f - 0.5;
            for j in 0..cols {
                let x = (j as f64 + 0.5) * f - 0.5;
                heights.push(self.bilinear_at_index(y, x));
            }
        }
        Self::new(rows, cols, self.spacing_m * f, heights)
    }

    /// Bilinear interpolation at fractional (row, column) index, clamped to the grid.
    fn bilinear_at_index(&self, y: f64, x: f64) -> f64 {
        let y = y.clamp(0.0, (self.rows - 1) as f64);
        let x = x.clamp(0.0, (self.cols - 1) as f64);
        let (i0, j0) = (y.floor() as usize, x.floor() as usize);
        let (i1, j1) = ((i0 + 1).min(self.rows - 1), (j0 + 1).min(self.cols - 1));
        let (ty, tx) = (y - i0 as f64, x - j0 as f64);
        let h = |i: usize, j: usize| self.heights_m[i * self.cols + j];
        let top = h(i0, j0) * (1.0 - tx) + h(i0, j1) * tx;
        let bottom = h(i1, j0) * (1.0 - tx) + h(i1, j1) * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// Min/max/rms height and rms slope.
    pub fn summary(&self) -> SurfaceSummary {
        let n = self.heights_m.len() as f64;
        let mean = self.heights_m.iter().sum::<f64>() / n;
        let var = self
            .heights_m
            .iter()
            .map(|h| (h - mean).powi(2))
            .sum::<f64>()
            / n;
        SurfaceSummary {
            rows: self.rows,
            cols: self.cols,
            spacing_m: self.spacing_m,
            min_height_m: self.heights_m.iter().copied().fold(f64::INFINITY, f64::min),
            max_height_m: self.max_height_m(),
            rms_height_m: var.sqrt(),
            rms_slope: self.rms_slope(),
        }
    }

    fn rms_slope(&self) -> f64 {
        let h = |i: usize, j: usize| self.heights_m[i * self.cols + j];
        let derivative = |len: usize, k: usize, at: &dyn Fn(usize) -> f64| -> f64 {
            if len < 2 {
                0.0
            } else if k == 0 {
                (at(1) - at(0)) / self.spacing_m
            } else if k == len - 1 {
                (at(k) - at(k - 1)) / self.spacing_m
            } else {
                (at(k + 1) - at(k - 1)) / (2.0 * self.spacing_m)
            }
        };
        let mut sum = 0.0;
        for i in 0..self.rows {
            for j in 0..self.cols {
                let dx = derivative(self.cols, j, &|k| h(i, k));
                let dy = derivative(self.rows, i, &|k| h(k, j));
                sum += dx * dx + dy * dy;
            }
        }
        (sum / self.heights_m.len() as f64).sqrt()
    }
}

/// Shift and scale `values` in place so they run exactly from 0 to `max` (all zero if constant).
pub fn normalise_to_range(values: &mut [f64], max: f64) {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    for v in values.iter_mut() {
        *v = if span > 0.0 {
            ((*v - lo) / span * max).clamp(0.0, max)
        } else {
            0.0
        };
    }
}

/// The shape factor c = α^(1−n) of the power-law body f(r) = c rⁿ of Fig. 2 (f(α) = α),
/// refusing an exponent below 1 or a non-positive α.
pub fn power_law_coefficient(exponent: f64, alpha_m: f64) -> Result<f64> {
    if !(exponent.is_finite() && exponent >= 1.0) {
        return Err(Error::invalid(
            "power-law exponent n",
            exponent,
            "a finite number >= 1",
        ));
    }
    require_positive("power-law alpha (m)", alpha_m)?;
    Ok(alpha_m.powf(1.0 - exponent))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_grids() {
        assert!(Surface::new(0, 3, 0.01, vec![]).is_err());
        assert!(Surface::new(2, 2, 0.01, vec![0.0; 3]).is_err());
        assert!(Surface::new(1, 1, -0.01, vec![0.0]).is_err());
        let err = Surface::new(1, 2, 0.01, vec![0.0, f64::NAN]).unwrap_err();
        assert!(err.to_string().contains("row 1, column 2"), "{err}");
    }

    #[test]
    fn power_law_tip_is_highest_and_centred() {
        let s = Surface::power_law(2.0, 0.25, 0.01).unwrap();
        assert_eq!(s.rows(), 51);
        assert_eq!(s.max_height_m(), 0.0);
        assert_eq!(s.heights_m()[25 * 51 + 25], 0.0);
        // At r = α the body height is α^(1-n) α^n = α.
        let edge = s.heights_m()[25 * 51 + 50];
        assert!((edge + 0.25).abs() < 1e-12, "{edge}");
    }

    #[test]
    fn summary_of_a_plane() {
        let heights: Vec<f64> = (0..12).map(|k| (k % 4) as f64 * 0.001).collect();
        let s = Surface::new(3, 4, 0.001, heights).unwrap();
        let sum = s.summary();
        assert_eq!(sum.min_height_m, 0.0);
        assert!((sum.max_height_m - 0.003).abs() < 1e-15);
        assert!((sum.rms_slope - 1.0).abs() < 1e-12, "{}", sum.rms_slope);
    }

    #[test]
    fn coarsening_keeps_a_plane() {
        let heights: Vec<f64> = (0..40).map(|k| (k % 8) as f64).collect();
        let s = Surface::new(5, 8, 1.0, heights).unwrap();
        let c = s.coarsened(2).unwrap();
        assert_eq!((c.rows(), c.cols()), (3, 4));
        assert_eq!(c.spacing_m(), 2.0);
        // Coarse centre j sits at fine index 2j + 0.5.
        assert!((c.heights_m()[1] - 2.5).abs() < 1e-12);
    }

    #[test]
    fn normalise_spans_exactly() {
        let mut v = vec![-3.0, 1.0, 5.0];
        normalise_to_range(&mut v, 0.001);
        assert_eq!(v, vec![0.0, 0.0005, 0.001]);
    }
}

//! The stencil preconditioner corrected at the edge of the free set by a Schur complement.
//!
//! The CG works on K restricted to the free set C, and the stencil S (the 3 × 3 core of
//! K⁻¹) restricted to C is a poor inverse of K_C where C has edges: on rough soil almost
//! every free cell is an edge cell (nine in ten at 5 mm). The inverse of a principal block is
//! (K_C)⁻¹ = B_CC − B_CF (B_FF)⁻¹ B_FC with B = K⁻¹. With B ≈ S and B_FF⁻¹ replaced by a
//! diagonal D⁻¹ on the band F of cells outside C next to it:
//!
//!   z = S_CC r − S_CF D⁻¹ S_FC r,  d_f = max(s₀ / EDGE_WEIGHT, Σ_{c ∈ C} |s_fc|).
//!
//! The second bound keeps [[S_CC, S_CF], [S_FC, D]] diagonally dominant (S is: its eight
//! neighbours sum to 0.79 of its centre, all negative), so z = M r with M symmetric positive
//! definite on C, whatever the shape of C.

use super::{ContactSolver, stencil_at};

/// s₀ / d_f on band cells where the dominance bound does not bind. The exact band solve would
/// give about 1; the band's own neighbours (outside the band) make the true correction larger.
/// Measured on the paper-reference curve at 5 mm (fine CG iterations before the round's other
/// changes): no correction 399; weight 1: 368; 1.5: 360; 2: 353; 3: 355; with the band's
/// couplings solved by Gauss–Seidel sweeps (weight 1: 359; 1.5: 347) at three times the cost.
const EDGE_WEIGHT: f64 = 2.0;

/// Stencil indices t (row-major 3 × 3) of the eight neighbours.
const NEIGHBOURS: [usize; 8] = [0, 1, 2, 3, 5, 6, 7, 8];

/// The band F (cells outside the free set C with a neighbour in it) and 1 / d_f on it. It
/// depends only on the free set, which stops changing after the first iterations of a solve,
/// so it is rebuilt only when the gap pass finds a different free set.
pub(super) struct Band {
    cells: Vec<usize>,
    inverse_diagonal: Vec<f64>,
    /// (S r)_f, then −(S r)_f / d_f, on the band cells in order.
    values: Vec<f64>,
    /// 1 on the band cells, else 0.
    in_band: Vec<u8>,
    current: bool,
}

impl Band {
    /// Bytes per grid cell the band may take (cells, 1 / d_f, values, flags).
    pub(super) const BYTES_PER_CELL: u64 = 3 * 8 + 1;

    pub(super) fn new(cells: usize) -> Self {
        Band {
            cells: Vec::new(),
            inverse_diagonal: Vec::new(),
            values: Vec::new(),
            in_band: vec![0; cells],
            current: false,
        }
    }

    /// The free set changed: rebuild before the next use.
    pub(super) fn invalidate(&mut self) {
        self.current = false;
    }
}

/// The in-grid neighbours of cell k of a `rows × cols` grid, with the stencil index t of each
/// (its position relative to k).
fn neighbours(k: usize, (rows, cols): (usize, usize)) -> impl Iterator<Item = (usize, usize)> {
    let (i, j) = (k / cols, k % cols);
    NEIGHBOURS.into_iter().filter_map(move |t| {
        let (ii, jj) = ((i + t / 3).checked_sub(1)?, (j + t % 3).checked_sub(1)?);
        (ii < rows && jj < cols).then_some((t, ii * cols + jj))
    })
}

impl ContactSolver {
    /// z = M r (module doc) on the free set and the Polak–Ribière sums z·r, z·r_old.
    ///
    /// The residual is zero outside C, so S_FC r = (S r)_F, and S_CF w = (S w)_C for w zero
    /// outside F: with w_f = (S r)_f / d_f, z = S (r − w) on C, two stencil sweeps (over F,
    /// then over C with −w written into the residual on F and cleared after).
    pub(super) fn precondition_edge_corrected(&mut self) -> (f64, f64) {
        let dims = (self.rows(), self.cols());
        if !self.band.current {
            self.build_band();
        }
        let s = &self.stencil;
        let band = &mut self.band;
        band.values.clear();
        band.values.extend(
            band.cells
                .iter()
                .zip(&band.inverse_diagonal)
                .map(|(&f, &inverse)| -stencil_at(s, &self.residual, dims, f) * inverse),
        );
        for (&f, &w) in band.cells.iter().zip(&band.values) {
            self.residual[f] = w;
        }
        let (mut rz, mut z_rold) = (0.0, 0.0);
        for &k in &self.free[..self.free_cells] {
            let z = stencil_at(s, &self.residual, dims, k);
            self.preconditioned[k] = z;
            rz += z * self.residual[k];
            z_rold += z * self.previous_residual[k];
        }
        for &f in &band.cells {
            self.residual[f] = 0.0;
        }
        (rz, z_rold)
    }

    /// The band of the current free set, in grid order, and d_f = max(s₀ / EDGE_WEIGHT,
    /// Σ_{c ∈ C} |s_fc|) on it.
    fn build_band(&mut self) {
        let dims = (self.rows(), self.cols());
        let band = &mut self.band;
        for &f in &band.cells {
            band.in_band[f] = 0;
        }
        band.cells.clear();
        for &c in &self.free[..self.free_cells] {
            for (_, f) in neighbours(c, dims) {
                if self.is_free[f] == 0 && band.in_band[f] == 0 {
                    band.in_band[f] = 1;
                    band.cells.push(f);
                }
            }
        }
        band.cells.sort_unstable();
        let floor = self.stencil[4] / EDGE_WEIGHT;
        band.inverse_diagonal.clear();
        band.inverse_diagonal.extend(band.cells.iter().map(|&f| {
            let dominance: f64 = neighbours(f, dims)
                .filter(|&(_, c)| self.is_free[c] == 1)
                .map(|(t, _)| self.stencil[t].abs())
                .sum();
            1.0 / floor.max(dominance)
        }));
        band.current = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Surface;

    /// M as a matrix on the free set `cells` of `solver`, column by column from M e_k.
    fn preconditioner_matrix(
        solver: &mut ContactSolver,
        cells: &[usize],
    ) -> nalgebra::DMatrix<f64> {
        solver.is_free.fill(0);
        for &k in cells {
            solver.is_free[k] = 1;
        }
        solver.free[..cells.len()].copy_from_slice(cells);
        solver.free_cells = cells.len();
        solver.band.invalidate();
        let mut m = nalgebra::DMatrix::zeros(cells.len(), cells.len());
        for (col, &k) in cells.iter().enumerate() {
            solver.residual.fill(0.0);
            solver.residual[k] = 1.0;
            solver.precondition_edge_corrected();
            for (row, &c) in cells.iter().enumerate() {
                m[(row, col)] = solver.preconditioned[c];
            }
        }
        m
    }

    /// On free sets with holes, single cells, concave corners and cells on the grid's border,
    /// M is symmetric and at least as positive definite as the stencil's diagonal dominance
    /// guarantees (s₀ minus the neighbours' |s|): the band bound holds it there.
    #[test]
    fn the_edge_corrected_stencil_is_symmetric_positive_definite() {
        let (rows, cols) = (11, 13);
        let mut solver = ContactSolver::new(&Surface::flat(rows, cols, 0.01).unwrap());
        let s = solver.stencil;
        let margin = s[4] - NEIGHBOURS.iter().map(|&t| s[t].abs()).sum::<f64>();
        assert!(margin > 0.2 * s[4]);
        let patterns: [&dyn Fn(usize, usize) -> bool; 4] = [
            // A block with one-cell holes on a lattice.
            &|i, j| (2..9).contains(&i) && (2..11).contains(&j) && !(i % 3 == 1 && j % 3 == 1),
            // A checkerboard: every free cell isolated, every band cell between four of them.
            &|i, j| (i + j) % 2 == 0,
            // An L with its concave corner, touching the border.
            &|i, j| i < 4 || j < 3,
            // Scattered spots of one to three cells.
            &|i, j| (i * 7 + j * 5) % 11 < 3,
        ];
        for (n, inside) in patterns.iter().enumerate() {
            let cells: Vec<usize> = (0..rows * cols)
                .filter(|&k| inside(k / cols, k % cols))
                .collect();
            let m = preconditioner_matrix(&mut solver, &cells);
            let asymmetry = (&m - m.transpose()).abs().max();
            assert!(
                asymmetry < 1e-12 * s[4],
                "pattern {n}: asymmetry {asymmetry:e}"
            );
            let lowest = m.symmetric_eigen().eigenvalues.min();
            assert!(
                lowest >= margin * (1.0 - 1e-9),
                "pattern {n}: {lowest:e} < {margin:e}"
            );
        }
    }

    /// z after the gap passes of `patterns` in turn (the free set of each given by the
    /// deflection: overlap on its cells, a gap elsewhere), each followed by M r.
    fn z_after_gap_passes(solver: &mut ContactSolver, patterns: &[Vec<usize>]) -> Vec<f64> {
        let (d, p) = (1e-3, vec![0.0; solver.cells()]);
        for cells in patterns {
            solver.deflection.fill(2.0 * d);
            for &k in cells {
                solver.deflection[k] = 0.5 * d + 1e-6 * k as f64;
            }
            solver.gap_and_residual(d, &p, None);
            solver.precondition_edge_corrected();
        }
        solver.preconditioned.clone()
    }

    /// The cached band follows the free set of the gap pass: after a pass that moves one
    /// free cell (the same count) or adds one, z is that of a band built for the new set.
    #[test]
    fn the_band_is_rebuilt_when_the_gap_pass_changes_the_free_set() {
        let (rows, cols) = (9, 10);
        let surface = Surface::flat(rows, cols, 0.01).unwrap();
        let spot = |extra: &[usize]| -> Vec<usize> {
            let mut cells: Vec<usize> = [23, 24, 33, 34, 35, 56]
                .into_iter()
                .chain(extra.iter().copied())
                .collect();
            cells.sort_unstable();
            cells
        };
        let first = spot(&[]);
        let moved: Vec<usize> = first.iter().map(|&k| if k == 56 { 67 } else { k }).collect();
        for next in [moved, spot(&[45])] {
            let mut cached = ContactSolver::new(&surface);
            let z = z_after_gap_passes(&mut cached, &[first.clone(), next.clone()]);
            let mut fresh = ContactSolver::new(&surface);
            let expected = z_after_gap_passes(&mut fresh, &[next.clone()]);
            assert_eq!(&cached.free[..cached.free_cells], &next[..]);
            for &k in &next {
                assert_eq!(z[k].to_bits(), expected[k].to_bits(), "cell {k}");
            }
        }
    }

    /// On a single cell the correction is s₀ − Σ s_n² / d_n over its eight neighbours (each
    /// band cell touches only it, so d_n = max(s₀ / EDGE_WEIGHT, |s_n|)).
    #[test]
    fn a_single_free_cell_gets_the_closed_form_correction() {
        let mut solver = ContactSolver::new(&Surface::flat(5, 5, 0.01).unwrap());
        let s = solver.stencil;
        let m = preconditioner_matrix(&mut solver, &[12]);
        let expected = s[4]
            - NEIGHBOURS
                .iter()
                .map(|&t| s[t] * s[t] / (s[4] / EDGE_WEIGHT).max(s[t].abs()))
                .sum::<f64>();
        assert!(
            (m[(0, 0)] - expected).abs() < 1e-12 * s[4],
            "{} {expected}",
            m[(0, 0)]
        );
        assert!(m[(0, 0)] < s[4]);
    }
}

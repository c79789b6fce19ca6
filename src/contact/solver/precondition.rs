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

/// Index offsets of the stencil positions from the upper-left neighbour (k − cols − 1).
fn neighbour_offsets(cols: usize) -> [usize; 9] {
    std::array::from_fn(|t| (t / 3) * cols + t % 3)
}

/// Stencil indices of the set bits of `mask`, lowest first.
fn bits(mut mask: u16) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let t = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            t
        })
    })
}

impl ContactSolver {
    /// z = M r (module doc) on the free set and the Polak–Ribière sums z·r, z·r_old.
    pub(super) fn precondition_edge_corrected(&mut self) -> (f64, f64) {
        let (rows, cols) = (self.rows(), self.cols());
        let s = self.stencil;
        let offsets = neighbour_offsets(cols);
        self.edges.clear();
        for idx in 0..self.free_cells {
            let k = self.free[idx];
            self.preconditioned[k] = stencil_at(&s, &self.residual, (rows, cols), k);
            let mask = self.band_mask(k, &offsets);
            if mask != 0 {
                self.edges.push((k, mask));
            }
        }
        // v_f = (S_FC r)_f and a_f = Σ |s_fc| on the band, scattered from its edge cells.
        for &(c, mask) in &self.edges {
            let (rc, base) = (self.residual[c], c - cols - 1);
            for t in bits(mask) {
                self.band_value[base + offsets[t]] += s[t] * rc;
                self.band_dominance[base + offsets[t]] -= s[t];
            }
        }
        let floor = s[4] / EDGE_WEIGHT;
        for &(c, mask) in &self.edges {
            let base = c - cols - 1;
            let correction: f64 = bits(mask)
                .map(|t| {
                    let f = base + offsets[t];
                    s[t] * self.band_value[f] / floor.max(self.band_dominance[f])
                })
                .sum();
            self.preconditioned[c] -= correction;
        }
        for &(c, mask) in &self.edges {
            let base = c - cols - 1;
            for t in bits(mask) {
                self.band_value[base + offsets[t]] = 0.0;
                self.band_dominance[base + offsets[t]] = 0.0;
            }
        }
        let (mut rz, mut z_rold) = (0.0, 0.0);
        for &k in &self.free[..self.free_cells] {
            let z = self.preconditioned[k];
            rz += z * self.residual[k];
            z_rold += z * self.previous_residual[k];
        }
        (rz, z_rold)
    }

    /// Bit t set for each in-grid neighbour (stencil index t) of cell k outside the free set.
    fn band_mask(&self, k: usize, offsets: &[usize; 9]) -> u16 {
        let (rows, cols) = (self.rows(), self.cols());
        let (i, j) = (k / cols, k % cols);
        let mut mask = 0u16;
        if i > 0 && j > 0 && i + 1 < rows && j + 1 < cols {
            let base = k - cols - 1;
            for t in NEIGHBOURS {
                mask |= u16::from(self.is_free[base + offsets[t]] == 0) << t;
            }
            return mask;
        }
        for t in NEIGHBOURS {
            let (ii, jj) = ((i + t / 3).checked_sub(1), (j + t % 3).checked_sub(1));
            if let (Some(ii), Some(jj)) = (ii, jj)
                && ii < rows
                && jj < cols
            {
                mask |= u16::from(self.is_free[ii * cols + jj] == 0) << t;
            }
        }
        mask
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

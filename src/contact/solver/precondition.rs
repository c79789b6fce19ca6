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

use super::{ContactSolver, stencil_at, written};

/// s₀ / d_f on band cells where the dominance bound does not bind. The exact band solve would
/// give about 1; the band's own neighbours (outside the band) make the true correction larger.
/// Measured on the paper-reference curve at 5 mm (fine CG iterations before the round's other
/// changes): no correction 399; weight 1: 368; 1.5: 360; 2: 353; 3: 355; with the band's
/// couplings solved by Gauss–Seidel sweeps (weight 1: 359; 1.5: 347) at three times the cost.
const EDGE_WEIGHT: f64 = 2.0;

/// Stencil indices t (row-major 3 × 3) of the eight neighbours, in the order of the bits of a
/// neighbour mask.
const NEIGHBOURS: [usize; 8] = [0, 1, 2, 3, 5, 6, 7, 8];

/// The band F (cells outside the free set C with a neighbour in it) and 1 / d_f on it. It
/// depends only on the free set, so it is rebuilt only when the gap pass finds a different
/// one (in about two in three iterations of a curve's solves), by whole-grid byte passes that
/// vectorise.
pub(super) struct Band {
    /// The band cells in grid order, the first `count`.
    cells: Vec<usize>,
    count: usize,
    inverse_diagonal: Vec<f64>,
    /// 1 / d for each mask of free neighbours (bit b for the stencil index NEIGHBOURS[b]).
    inverse_diagonal_by_mask: [f64; 256],
    /// Per cell outside C its mask of free neighbours (zero on C), and whether it is nonzero.
    masks: Vec<u8>,
    flags: Vec<u8>,
    /// 1 on the grid's border cells, where the stencil needs bounds checks.
    on_border: Vec<u8>,
    /// Scratch for (S r) on C ∪ F, zero while no preconditioning runs.
    smoothed: Vec<f64>,
    current: bool,
}

impl Band {
    /// Bytes per grid cell the band may take (cells, 1 / d_f, S r, three byte arrays).
    pub(super) const BYTES_PER_CELL: u64 = 3 * 8 + 3;

    pub(super) fn new((rows, cols): (usize, usize), s: &[f64; 9]) -> Self {
        let floor = s[4] / EDGE_WEIGHT;
        let inverse_diagonal_by_mask = std::array::from_fn(|mask| {
            let dominance: f64 = (0..8)
                .filter(|b| mask >> b & 1 == 1)
                .map(|b| s[NEIGHBOURS[b]].abs())
                .sum();
            1.0 / floor.max(dominance)
        });
        let on_border = (0..rows * cols)
            .map(|k| {
                let (i, j) = (k / cols, k % cols);
                u8::from(i == 0 || j == 0 || i + 1 == rows || j + 1 == cols)
            })
            .collect();
        Band {
            cells: written(0, rows * cols),
            count: 0,
            inverse_diagonal: Vec::new(),
            inverse_diagonal_by_mask,
            masks: written(0, rows * cols),
            flags: written(0, rows * cols),
            on_border,
            smoothed: written(0.0, rows * cols),
            current: false,
        }
    }

    /// The free set changed: rebuild before the next use.
    pub(super) fn invalidate(&mut self) {
        self.current = false;
    }
}

/// One row of free-neighbour masks: bit b set where the neighbour at stencil index
/// NEIGHBOURS[b] is free, for the free flags of the row `here` and the rows `above` and
/// `below` it (all zero off the grid); zero on free cells.
fn neighbour_masks(above: &[u8], here: &[u8], below: &[u8], masks: &mut [u8]) {
    let n = here.len();
    let at = |row: &[u8], j: usize, dj: isize| {
        j.checked_add_signed(dj)
            .and_then(|j| row.get(j))
            .copied()
            .unwrap_or(0)
    };
    let edge = |j: usize| {
        let bits = [
            at(above, j, -1),
            at(above, j, 0),
            at(above, j, 1),
            at(here, j, -1),
            at(here, j, 1),
            at(below, j, -1),
            at(below, j, 0),
            at(below, j, 1),
        ];
        let mask = bits.iter().enumerate().fold(0, |m, (b, &f)| m | f << b);
        mask * (here[j] ^ 1)
    };
    if n < 3 {
        for (j, mask) in masks.iter_mut().enumerate() {
            *mask = edge(j);
        }
        return;
    }
    masks[0] = edge(0);
    masks[n - 1] = edge(n - 1);
    let interior = masks[1..n - 1]
        .iter_mut()
        .zip(above.windows(3))
        .zip(here.windows(3))
        .zip(below.windows(3));
    for (((mask, a), h), b) in interior {
        let m = a[0] | a[1] << 1 | a[2] << 2 | h[0] << 3 | h[2] << 4 | b[0] << 5 | b[1] << 6;
        *mask = (m | b[2] << 7) * (h[1] ^ 1);
    }
}

impl ContactSolver {
    /// z = M r (module doc) on the free set and the Polak–Ribière sums z·r, z·r_old.
    ///
    /// The residual is zero outside C, so S_FC r = (S r)_F, and S_CF w = (S w)_C for w zero
    /// outside F: with w_f = (S r)_f / d_f, z = S (r − w) on C. S r is scattered from the
    /// cells of C, −w written into the residual on F for one stencil gather over C, and
    /// both cleared after.
    pub(super) fn precondition_edge_corrected(&mut self) -> (f64, f64) {
        let dims = (self.rows(), self.cols());
        let cols = dims.1;
        if !self.band.current {
            self.build_band();
        }
        let s = &self.stencil;
        // Scattering r_c with the mirrored stencil gives (S r)_f = Σ_c s(c − f) r_c (S is
        // symmetric except on grids under three cells wide).
        let mirrored: [f64; 9] = std::array::from_fn(|t| s[8 - t]);
        let band = &mut self.band;
        let free = &self.free[..self.free_cells];
        for &c in free {
            let rc = self.residual[c];
            if band.on_border[c] == 0 {
                for (di, weights) in mirrored.chunks_exact(3).enumerate() {
                    let start = c - cols - 1 + di * cols;
                    for (y, w) in band.smoothed[start..start + 3].iter_mut().zip(weights) {
                        *y += w * rc;
                    }
                }
            } else {
                scatter_at_border(&mirrored, rc, dims, c, &mut band.smoothed);
            }
        }
        let band_cells = &band.cells[..band.count];
        for (&f, &inverse) in band_cells.iter().zip(&band.inverse_diagonal) {
            self.residual[f] = -band.smoothed[f] * inverse;
            band.smoothed[f] = 0.0;
        }
        let (mut rz, mut z_rold) = (0.0, 0.0);
        for &c in free {
            band.smoothed[c] = 0.0;
            let r = &self.residual;
            let z = if band.on_border[c] == 0 {
                let rows3 = [c - cols - 1, c - 1, c + cols - 1].map(|start| &r[start..start + 3]);
                s.chunks_exact(3)
                    .zip(rows3)
                    .map(|(w, row)| w[0] * row[0] + w[1] * row[1] + w[2] * row[2])
                    .sum()
            } else {
                stencil_at(s, r, dims, c)
            };
            self.preconditioned[c] = z;
            rz += z * r[c];
            z_rold += z * self.previous_residual[c];
        }
        for &f in band_cells {
            self.residual[f] = 0.0;
        }
        (rz, z_rold)
    }

    /// The band of the current free set, in grid order, from the masks of free neighbours of
    /// every cell, and d_f = max(s₀ / EDGE_WEIGHT, Σ_{c ∈ C} |s_fc|) on it by the mask.
    fn build_band(&mut self) {
        let (rows, cols) = (self.rows(), self.cols());
        let band = &mut self.band;
        let none = vec![0; cols];
        let row = |i: usize| &self.is_free[i * cols..(i + 1) * cols];
        for (i, masks) in band.masks.chunks_exact_mut(cols).enumerate() {
            let above = if i > 0 { row(i - 1) } else { &none };
            let below = if i + 1 < rows { row(i + 1) } else { &none };
            neighbour_masks(above, row(i), below, masks);
        }
        for (flag, &mask) in band.flags.iter_mut().zip(&band.masks) {
            *flag = u8::from(mask != 0);
        }
        band.count = super::gather_free(&band.flags, &mut band.cells);
        band.inverse_diagonal.clear();
        band.inverse_diagonal.extend(
            band.cells[..band.count]
                .iter()
                .map(|&f| band.inverse_diagonal_by_mask[usize::from(band.masks[f])]),
        );
        band.current = true;
    }
}

/// y(c + t) += s_t r_c at a border cell c, the stencil's positions off the grid left out.
fn scatter_at_border(s: &[f64; 9], rc: f64, (rows, cols): (usize, usize), c: usize, y: &mut [f64]) {
    let (i, j) = (c / cols, c % cols);
    for (t, w) in s.iter().enumerate() {
        let (ii, jj) = ((i + t / 3).checked_sub(1), (j + t % 3).checked_sub(1));
        if let (Some(ii), Some(jj)) = (ii, jj)
            && ii < rows
            && jj < cols
        {
            y[ii * cols + jj] += w * rc;
        }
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

    /// M from its definition, S_CC − S_CF D⁻¹ S_FC with d_f = max(s₀ / EDGE_WEIGHT,
    /// Σ_{c ∈ C} |s_fc|), summed cell pair by cell pair over the whole grid.
    fn defined_matrix(solver: &ContactSolver, cells: &[usize]) -> nalgebra::DMatrix<f64> {
        let (rows, cols) = (solver.rows(), solver.cols());
        let s = solver.stencil;
        let coupling = |a: usize, b: usize| {
            let (di, dj) = (
                (b / cols) as isize - (a / cols) as isize,
                (b % cols) as isize - (a % cols) as isize,
            );
            if di.abs() <= 1 && dj.abs() <= 1 {
                s[((di + 1) * 3 + dj + 1) as usize]
            } else {
                0.0
            }
        };
        let band: Vec<(usize, f64)> = (0..rows * cols)
            .filter(|f| !cells.contains(f))
            .filter_map(|f| {
                let dominance: f64 = cells.iter().map(|&c| coupling(f, c).abs()).sum();
                (dominance > 0.0).then(|| (f, (s[4] / EDGE_WEIGHT).max(dominance)))
            })
            .collect();
        nalgebra::DMatrix::from_fn(cells.len(), cells.len(), |a, b| {
            let (ca, cb) = (cells[a], cells[b]);
            coupling(ca, cb)
                - band
                    .iter()
                    .map(|&(f, d)| coupling(ca, f) * coupling(f, cb) / d)
                    .sum::<f64>()
        })
    }

    /// The sweeps over the cached band give M as defined, on grids down to one row or column
    /// wide, for free sets with holes, checkerboards, concave corners and border cells.
    #[test]
    fn the_sweeps_give_the_defined_matrix_on_small_and_narrow_grids() {
        let patterns: [&dyn Fn(usize, usize) -> bool; 3] =
            [&|i, j| (i + j) % 2 == 0, &|i, j| i < 2 || j < 1, &|i, j| {
                (i * 7 + j * 5) % 11 < 4
            }];
        for (rows, cols) in [(11, 13), (5, 3), (2, 7), (1, 6), (6, 1)] {
            let mut solver = ContactSolver::new(&Surface::flat(rows, cols, 0.01).unwrap());
            let s0 = solver.stencil[4];
            for (n, inside) in patterns.iter().enumerate() {
                let cells: Vec<usize> = (0..rows * cols)
                    .filter(|&k| inside(k / cols, k % cols))
                    .collect();
                let m = preconditioner_matrix(&mut solver, &cells);
                let deviation = (&m - defined_matrix(&solver, &cells)).abs().max();
                assert!(
                    deviation < 1e-12 * s0,
                    "{rows} x {cols}, pattern {n}: {deviation:e}"
                );
            }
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
        let moved: Vec<usize> = first
            .iter()
            .map(|&k| if k == 56 { 67 } else { k })
            .collect();
        for next in [moved, spot(&[45])] {
            let mut cached = ContactSolver::new(&surface);
            let z = z_after_gap_passes(&mut cached, &[first.clone(), next.clone()]);
            let mut fresh = ContactSolver::new(&surface);
            let expected = z_after_gap_passes(&mut fresh, std::slice::from_ref(&next));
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

//! The two-level preconditioner: the edge-corrected stencil plus a deflation with one coarse
//! unknown per square block of the free set (docs/model.md#two-level-preconditioner).
//!
//! The stencil M is local: it settles the pressure within a few cells of each residual, but
//! how the load is shared between regions of the contact couples the whole plate through the
//! 1/r kernel, and the CG spends most of its iterations on it (docs/physics.md, round 11).
//! With V the indicator columns of the blocks of B × B cells, each restricted to the free set
//! C, the A-DEF2 preconditioner (Tang, Nabben, Vuik & Erlangga, J. Sci. Comput. 39, 2009) is
//!
//!   y = E⁻¹ Vᵀ r,  z = M (r − K̃ V y) + V y,  E ≈ Vᵀ K̃ V,
//!
//! so the blocks' shares are solved directly and M only corrects within them. K̃ is K by a
//! grid COARSE_FACTOR times coarser plus the exact kernel nearby (a two-level
//! multi-integration in the sense of Brandt & Lubrecht, J. Comput. Phys. 90, 1990):
//!
//!   (K̃ f)(x) = Σ_Y K_c(X − Y) f̄_Y + Σ_{|y − x|∞ ≤ NEAR_RADIUS} N(x, y) f(y),
//!   N(x, y) = K(x − y) − K_c(X − Y) / c²,
//!
//! with X the coarse cell of x, c = COARSE_FACTOR, f̄_Y the mean of f over the c² fine cells
//! of Y, and K_c the influence of uniform pressure on a coarse cell at a coarse cell's centre.
//! K̃ is symmetric. E is exact for K̃ between neighbouring blocks and uses the blocks'
//! centroids beyond: the far couplings matter (without them the CG stalls), their detail does
//! not.
//!
//! The free set changes in most of a solve's first iterations, and E with it. Its parts that
//! depend on single cells (the near sums and the coarse sums between neighbouring blocks) are
//! therefore kept up to date cell by cell as cells enter and leave the set, and only the
//! assembly of E from them and its dense Cholesky factor are redone per change.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::written;
use crate::contact::convolution::{HalfSpaceKernel, HalfSpaceOperator, Threads};

/// Fine cells per coarse cell along each axis.
const COARSE_FACTOR: usize = 4;
/// K̃ is exact between cells at most this many cells apart along each axis.
const NEAR_RADIUS: usize = 2;
const NEAR_WIDTH: usize = 2 * NEAR_RADIUS + 1;
/// The blocks' side, in m, rounded to whole coarse cells, and at least this many coarse cells:
/// on a planning grid 0.1 m is a coarse cell or two, and E would get an unknown per few cells
/// (measured on the 20 mm planning grid: blocks of one coarse cell factored 211 unknowns at a
/// time, 50 ms a curve, for a stage of 25 ms).
const BLOCK_SIDE_M: f64 = 0.1;
const MIN_BLOCK_COARSE: usize = 4;
/// Beyond neighbouring blocks K(d) is taken as K(D, 0) D / |d| (a point load; |d| in cells)
/// with D this many cells, where the cell's size already changes K by under 0.1 %.
const FAR_CALIBRATION: usize = 16;
/// A block with no free cell has no unknown; it reads y = 0 from this extra entry.
const NO_UNKNOWN: u32 = u32::MAX;

/// The coarse space, K̃ and the factored E of the current free set, with the work arrays of
/// one application.
pub(super) struct BlockDeflation {
    grid: BlockGrid,
    coarse: HalfSpaceOperator,
    /// N(x, y) by x's position in its coarse cell and the offset y − x (see [`near_index`]).
    near_weights: Vec<f64>,
    /// Whether the unknowns and E belong to the current free set.
    pub(super) current: bool,
    /// The set the sums below are kept for (1 per cell in it).
    members: Vec<u8>,
    /// The cells that entered (true) or left the set since the last rebuild.
    changed: Vec<(usize, bool)>,
    /// Per cell: Σ N(x, y) over the members y near x, by the slot of y's block (see
    /// [`BlockGrid::slot_block`]).
    near_sums: Vec<[f64; 4]>,
    /// Per block: its members and the sums of their rows and columns.
    block_cells: Vec<f64>,
    block_row_sum: Vec<f64>,
    block_col_sum: Vec<f64>,
    /// Per block and neighbouring block (3 × 3, row-major offsets): the near part Σ N and the
    /// coarse part Σ n_X n_Y K_c(X − Y) / c² of E between them.
    near_part: Vec<[f64; 9]>,
    coarse_part: Vec<[f64; 9]>,
    /// Members per coarse cell, and the change of the current rebuild per coarse cell (with
    /// the cells it touched).
    coarse_count: Vec<f64>,
    coarse_change: Vec<f64>,
    touched_coarse: Vec<usize>,
    /// The blocks with an unknown, and each block's unknown.
    unknown_blocks: Vec<usize>,
    unknown_of_block: Vec<u32>,
    /// Per position in the free list: the cell's unknowns by slot and its coarse cell.
    free_cells: Vec<FreeCell>,
    factor: Option<Cholesky<f64, Dyn>>,
    /// Vᵀ r, then y = E⁻¹ Vᵀ r, and a last entry 0.
    coarse_unknowns: DVector<f64>,
    coarse_pressure: Vec<f64>,
    coarse_deflection: Vec<f64>,
    /// r on the free list while the stencil works on r − K̃ V y.
    saved_residual: Vec<f64>,
    /// Coarse convolutions so far (for the solve reports).
    pub(super) coarse_convolutions: usize,
}

/// A free cell's unknowns by slot (the count of unknowns where the slot's block has none, so
/// that it reads y = 0), and its coarse cell.
struct FreeCell {
    slots: [u32; 4],
    coarse: u32,
}

/// The geometry: fine, coarse and block grids, and each fine row's and column's block row
/// and column and the neighbouring block its near window reaches.
struct BlockGrid {
    rows: usize,
    cols: usize,
    coarse_rows: usize,
    coarse_cols: usize,
    /// Coarse cells per block along each axis.
    block_coarse: usize,
    block_rows: usize,
    block_cols: usize,
    row_block: Vec<usize>,
    col_block: Vec<usize>,
    /// −1, 0 or 1: the offset of the block a cell's near window reaches along the axis
    /// besides its own (0 if none).
    row_reach: Vec<isize>,
    col_reach: Vec<isize>,
}

impl BlockGrid {
    fn new(rows: usize, cols: usize, block_coarse: usize) -> Self {
        let side = block_coarse * COARSE_FACTOR;
        let reach = |i: usize| {
            let within = i % side;
            if within < NEAR_RADIUS {
                -1
            } else if within + NEAR_RADIUS >= side {
                1
            } else {
                0
            }
        };
        BlockGrid {
            rows,
            cols,
            coarse_rows: rows.div_ceil(COARSE_FACTOR),
            coarse_cols: cols.div_ceil(COARSE_FACTOR),
            block_coarse,
            block_rows: rows.div_ceil(side),
            block_cols: cols.div_ceil(side),
            row_block: (0..rows).map(|i| i / side).collect(),
            col_block: (0..cols).map(|j| j / side).collect(),
            row_reach: (0..rows).map(reach).collect(),
            col_reach: (0..cols).map(reach).collect(),
        }
    }

    fn block_of(&self, i: usize, j: usize) -> usize {
        self.row_block[i] * self.block_cols + self.col_block[j]
    }

    fn coarse_of(&self, i: usize, j: usize) -> usize {
        (i / COARSE_FACTOR) * self.coarse_cols + j / COARSE_FACTOR
    }

    /// Slot s of cell (i, j) is its own block (0), the block its window reaches along the
    /// columns (1), along the rows (2), or both (3); None if the window reaches no such block
    /// on the grid.
    fn slot_block(&self, i: usize, j: usize, slot: usize) -> Option<usize> {
        let di = if slot & 2 != 0 { self.row_reach[i] } else { 0 };
        let dj = if slot & 1 != 0 { self.col_reach[j] } else { 0 };
        if (slot & 2 != 0 && di == 0) || (slot & 1 != 0 && dj == 0) {
            return None;
        }
        let bi = self.row_block[i].checked_add_signed(di)?;
        let bj = self.col_block[j].checked_add_signed(dj)?;
        (bi < self.block_rows && bj < self.block_cols).then(|| bi * self.block_cols + bj)
    }

    /// The slot of block (bi, bj) seen from cell (i, j), whose window reaches it.
    fn slot_of(&self, (i, j): (usize, usize), (bi, bj): (usize, usize)) -> usize {
        2 * usize::from(bi != self.row_block[i]) + usize::from(bj != self.col_block[j])
    }

    /// Index 0..9 of block b's offset from block a (both as (row, column)), which must be
    /// neighbours.
    fn neighbour_index(a: (usize, usize), b: (usize, usize)) -> usize {
        (b.0 + 1 - a.0) * 3 + (b.1 + 1 - a.1)
    }

    /// The block at neighbour index `t` of block `a`, if on the grid.
    fn neighbour(&self, a: usize, t: usize) -> Option<usize> {
        let (bi, bj) = (a / self.block_cols, a % self.block_cols);
        let bi = (bi + t / 3).checked_sub(1)?;
        let bj = (bj + t % 3).checked_sub(1)?;
        (bi < self.block_rows && bj < self.block_cols).then(|| bi * self.block_cols + bj)
    }

    /// (row, column) of every cell in `cells`, which must be in grid order (as the free list
    /// is), without a division per cell.
    fn positions<'a>(&self, cells: &'a [usize]) -> impl Iterator<Item = (usize, usize)> + 'a {
        let cols = self.cols;
        let mut row = 0;
        cells.iter().map(move |&k| {
            while k >= (row + 1) * cols {
                row += 1;
            }
            (row, k - row * cols)
        })
    }
}

/// Index of N(x, y) in the table: x at (pi, pj) in its coarse cell, y − x = (di, dj) shifted
/// by NEAR_RADIUS.
fn near_index(pi: usize, pj: usize, di: usize, dj: usize) -> usize {
    ((pi * COARSE_FACTOR + pj) * NEAR_WIDTH + di) * NEAR_WIDTH + dj
}

impl BlockDeflation {
    /// Bytes per fine cell the deflation may hold: per cell the near sums and the member
    /// flag; per free cell its unknowns, coarse cell and saved residual.
    pub(super) const BYTES_PER_CELL: u64 = 32 + 1 + 20 + 8;

    /// Bytes of the coarse grid's kernel and operator for a `rows × cols` fine grid.
    pub(super) fn coarse_memory_estimate_bytes(rows: usize, cols: usize) -> u64 {
        HalfSpaceKernel::memory_estimate_bytes(
            rows.div_ceil(COARSE_FACTOR),
            cols.div_ceil(COARSE_FACTOR),
        )
    }

    /// The deflation for the grid of kernel `fine` (square cells of `spacing_m`), or None on
    /// grids under two blocks across, where the stencil alone reaches every cell quickly.
    pub(super) fn for_grid(fine: &HalfSpaceKernel, spacing_m: f64) -> Option<Self> {
        let (rows, cols) = (fine.rows(), fine.cols());
        let coarse_spacing_m = spacing_m * COARSE_FACTOR as f64;
        let block_coarse =
            ((BLOCK_SIDE_M / coarse_spacing_m).round() as usize).max(MIN_BLOCK_COARSE);
        if rows.min(cols) < 2 * block_coarse * COARSE_FACTOR {
            return None;
        }
        let grid = BlockGrid::new(rows, cols, block_coarse);
        let coarse_kernel =
            HalfSpaceKernel::shared(grid.coarse_rows, grid.coarse_cols, coarse_spacing_m);
        let blocks = grid.block_rows * grid.block_cols;
        let coarse_cells = grid.coarse_rows * grid.coarse_cols;
        Some(BlockDeflation {
            near_weights: near_weights(fine, &coarse_kernel),
            coarse: HalfSpaceOperator::new(coarse_kernel, Threads::One),
            current: false,
            members: written(0, rows * cols),
            changed: Vec::new(),
            near_sums: written([0.0; 4], rows * cols),
            block_cells: vec![0.0; blocks],
            block_row_sum: vec![0.0; blocks],
            block_col_sum: vec![0.0; blocks],
            near_part: vec![[0.0; 9]; blocks],
            coarse_part: vec![[0.0; 9]; blocks],
            coarse_count: vec![0.0; coarse_cells],
            coarse_change: vec![0.0; coarse_cells],
            touched_coarse: Vec::new(),
            unknown_blocks: Vec::new(),
            unknown_of_block: vec![NO_UNKNOWN; blocks],
            free_cells: Vec::new(),
            factor: None,
            coarse_unknowns: DVector::zeros(1),
            coarse_pressure: vec![0.0; coarse_cells],
            coarse_deflection: vec![0.0; coarse_cells],
            saved_residual: Vec::new(),
            coarse_convolutions: 0,
            grid,
        })
    }

    /// Bring the sums up to the free set `free` (flags `is_free`), then number its unknowns
    /// and assemble and factor E; `fine` is the fine kernel.
    pub(super) fn rebuild(&mut self, free: &[usize], is_free: &[u8], fine: &HalfSpaceKernel) {
        self.follow_free_set(is_free);
        self.number_unknowns(free);
        self.factor = Cholesky::new(self.coarse_matrix(fine));
        self.current = true;
    }

    /// Add and remove the cells in which `is_free` differs from the members.
    fn follow_free_set(&mut self, is_free: &[u8]) {
        const CHUNK: usize = 32;
        let mut changed = std::mem::take(&mut self.changed);
        changed.clear();
        let chunks = is_free.chunks(CHUNK).zip(self.members.chunks(CHUNK));
        for (c, (now, before)) in chunks.enumerate() {
            if now != before {
                for (t, (&a, &b)) in now.iter().zip(before).enumerate() {
                    if a != b {
                        changed.push((c * CHUNK + t, a == 1));
                    }
                }
            }
        }
        for &(k, entering) in &changed {
            self.flip(k, entering);
        }
        self.changed = changed;
        let mut touched = std::mem::take(&mut self.touched_coarse);
        for &x in &touched {
            let delta = std::mem::take(&mut self.coarse_change[x]);
            if delta != 0.0 {
                self.update_coarse_part(x, delta);
            }
        }
        touched.clear();
        self.touched_coarse = touched;
    }

    /// Cell k enters (or leaves) the members: update the near sums of the cells around it,
    /// the near part of E, its block's counts, and the change of its coarse cell.
    fn flip(&mut self, k: usize, entering: bool) {
        let g = &self.grid;
        let delta = if entering { 1.0 } else { -1.0 };
        let (i0, j0) = (k / g.cols, k % g.cols);
        let (b0i, b0j) = (g.row_block[i0], g.col_block[j0]);
        let b0 = g.block_of(i0, j0);
        if entering {
            self.members[k] = 1;
        }
        for xi in i0.saturating_sub(NEAR_RADIUS)..(i0 + NEAR_RADIUS + 1).min(g.rows) {
            let ai = g.row_block[xi];
            for xj in j0.saturating_sub(NEAR_RADIUS)..(j0 + NEAR_RADIUS + 1).min(g.cols) {
                let x = xi * g.cols + xj;
                let index = near_index(
                    xi % COARSE_FACTOR,
                    xj % COARSE_FACTOR,
                    i0 + NEAR_RADIUS - xi,
                    j0 + NEAR_RADIUS - xj,
                );
                let w = delta * self.near_weights[index];
                self.near_sums[x][g.slot_of((xi, xj), (b0i, b0j))] += w;
                if self.members[x] == 1 {
                    let aj = g.col_block[xj];
                    let a = ai * g.block_cols + aj;
                    self.near_part[a][BlockGrid::neighbour_index((ai, aj), (b0i, b0j))] += w;
                    if x != k {
                        self.near_part[b0][BlockGrid::neighbour_index((b0i, b0j), (ai, aj))] += w;
                    }
                }
            }
        }
        if !entering {
            self.members[k] = 0;
        }
        self.block_cells[b0] += delta;
        self.block_row_sum[b0] += delta * i0 as f64;
        self.block_col_sum[b0] += delta * j0 as f64;
        let x = g.coarse_of(i0, j0);
        if self.coarse_change[x] == 0.0 {
            self.touched_coarse.push(x);
        }
        self.coarse_change[x] += delta;
    }

    /// Σ_{X,Y} n_X n_Y K_c(X − Y) changes by 2δ Σ_Y n_Y K_c(X₀ − Y) + δ² K_c(0) when n_X₀
    /// changes by δ: applied to the coarse parts between coarse cell X₀'s block and its
    /// neighbours.
    fn update_coarse_part(&mut self, x0: usize, delta: f64) {
        let g = &self.grid;
        let (x0i, x0j) = (x0 / g.coarse_cols, x0 % g.coarse_cols);
        let (b0i, b0j) = (x0i / g.block_coarse, x0j / g.block_coarse);
        let b0 = b0i * g.block_cols + b0j;
        let kernel = self.coarse.kernel();
        let scale = 1.0 / (COARSE_FACTOR * COARSE_FACTOR) as f64;
        for t in 0..9 {
            let Some(b) = g.neighbour(b0, t) else {
                continue;
            };
            let (bi, bj) = (b / g.block_cols, b % g.block_cols);
            let mut sum = 0.0;
            for yi in bi * g.block_coarse..((bi + 1) * g.block_coarse).min(g.coarse_rows) {
                let row = kernel.influence_row(x0i.abs_diff(yi));
                let counts = &self.coarse_count[yi * g.coarse_cols..(yi + 1) * g.coarse_cols];
                for yj in bj * g.block_coarse..((bj + 1) * g.block_coarse).min(g.coarse_cols) {
                    sum += counts[yj] * row[x0j.abs_diff(yj)];
                }
            }
            if b == b0 {
                let self_term = delta * delta * kernel.influence(0, 0);
                self.coarse_part[b0][t] += scale * (2.0 * delta * sum + self_term);
            } else {
                self.coarse_part[b0][t] += scale * delta * sum;
                self.coarse_part[b][BlockGrid::neighbour_index((bi, bj), (b0i, b0j))] +=
                    scale * delta * sum;
            }
        }
        self.coarse_count[x0] += delta;
    }

    /// One unknown per block that meets the free set; each free cell's unknowns by slot.
    fn number_unknowns(&mut self, free: &[usize]) {
        for &b in &self.unknown_blocks {
            self.unknown_of_block[b] = NO_UNKNOWN;
        }
        self.unknown_blocks.clear();
        let g = &self.grid;
        for (i, j) in g.positions(free) {
            let b = g.block_of(i, j);
            if self.unknown_of_block[b] == NO_UNKNOWN {
                self.unknown_of_block[b] = self.unknown_blocks.len() as u32;
                self.unknown_blocks.push(b);
            }
        }
        let n = self.unknown_blocks.len() as u32;
        self.free_cells.clear();
        for (i, j) in g.positions(free) {
            let own = self.unknown_of_block[g.block_of(i, j)];
            let slots = if g.row_reach[i] == 0 && g.col_reach[j] == 0 {
                [own, n, n, n]
            } else {
                std::array::from_fn(|slot| {
                    g.slot_block(i, j, slot)
                        .map(|b| self.unknown_of_block[b])
                        .filter(|&u| u != NO_UNKNOWN)
                        .unwrap_or(n)
                })
            };
            let coarse = g.coarse_of(i, j) as u32;
            self.free_cells.push(FreeCell { slots, coarse });
        }
        self.coarse_unknowns = DVector::zeros(self.unknown_blocks.len() + 1);
    }

    /// E ≈ Vᵀ K̃ V: the near and coarse parts between neighbouring blocks, and
    /// m_a m_b K(centroid offset) between the others, by the point-load form.
    fn coarse_matrix(&self, fine: &HalfSpaceKernel) -> DMatrix<f64> {
        let g = &self.grid;
        let n = self.unknown_blocks.len();
        let blocks: Vec<(usize, usize, f64, f64, f64)> = self
            .unknown_blocks
            .iter()
            .map(|&b| {
                let cells = self.block_cells[b];
                let centroid = (self.block_row_sum[b] / cells, self.block_col_sum[b] / cells);
                (
                    b / g.block_cols,
                    b % g.block_cols,
                    cells,
                    centroid.0,
                    centroid.1,
                )
            })
            .collect();
        let far_influence = FAR_CALIBRATION as f64 * fine.influence(FAR_CALIBRATION, 0);
        let mut e = DMatrix::zeros(n, n);
        for (a, &(ai, aj, ma, ca_i, ca_j)) in blocks.iter().enumerate() {
            let ba = self.unknown_blocks[a];
            for (b, &(bi, bj, mb, cb_i, cb_j)) in blocks.iter().enumerate().take(a + 1) {
                let value = if ai.abs_diff(bi) <= 1 && aj.abs_diff(bj) <= 1 {
                    let t = BlockGrid::neighbour_index((ai, aj), (bi, bj));
                    self.near_part[ba][t] + self.coarse_part[ba][t]
                } else {
                    let (di, dj) = (ca_i - cb_i, ca_j - cb_j);
                    ma * mb * far_influence / (di * di + dj * dj).sqrt()
                };
                e[(a, b)] = value;
                e[(b, a)] = value;
            }
        }
        e
    }

    /// Whether E of the current free set has a factor (the coarse correction applies).
    pub(super) fn is_factored(&self) -> bool {
        self.factor.is_some()
    }

    /// y = E⁻¹ Vᵀ r and r ← r − K̃ V y on the free set, keeping r. False (and r untouched) if
    /// E could not be factored.
    pub(super) fn subtract_coarse_response(
        &mut self,
        free: &[usize],
        residual: &mut [f64],
    ) -> bool {
        let Some(factor) = &self.factor else {
            return false;
        };
        let n = self.unknown_blocks.len();
        let y = &mut self.coarse_unknowns;
        y.fill(0.0);
        for (&k, cell) in free.iter().zip(&self.free_cells) {
            y[cell.slots[0] as usize] += residual[k];
        }
        factor.solve_mut(&mut y.rows_mut(0, n));
        // The mean of V y over each coarse cell: its block's y times its share of free cells.
        let scale = 1.0 / (COARSE_FACTOR * COARSE_FACTOR) as f64;
        let g = &self.grid;
        for (ci, (pressure, count)) in self
            .coarse_pressure
            .chunks_exact_mut(g.coarse_cols)
            .zip(self.coarse_count.chunks_exact(g.coarse_cols))
            .enumerate()
        {
            let block_row = g.row_block[ci * COARSE_FACTOR] * g.block_cols;
            for (cj, (p, &m)) in pressure.iter_mut().zip(count).enumerate() {
                *p = if m == 0.0 {
                    0.0
                } else {
                    let unknown =
                        self.unknown_of_block[block_row + g.col_block[cj * COARSE_FACTOR]];
                    scale * m * y[unknown as usize]
                };
            }
        }
        self.coarse
            .apply_single_precision(&self.coarse_pressure, &mut self.coarse_deflection);
        self.coarse_convolutions += 1;
        self.saved_residual.clear();
        for (&k, cell) in free.iter().zip(&self.free_cells) {
            let sums = &self.near_sums[k];
            let near: f64 = (0..4).map(|s| sums[s] * y[cell.slots[s] as usize]).sum();
            let coarse = self.coarse_deflection[cell.coarse as usize];
            self.saved_residual.push(residual[k]);
            residual[k] -= coarse + near;
        }
        true
    }

    /// After the stencil: r restored, z ← z + V y, and the Polak–Ribière sums (z·r, z·r_old).
    pub(super) fn add_coarse_pressure(
        &self,
        free: &[usize],
        residual: &mut [f64],
        previous_residual: &[f64],
        preconditioned: &mut [f64],
    ) -> (f64, f64) {
        let y = &self.coarse_unknowns;
        let (mut rz, mut z_rold) = (0.0, 0.0);
        let cells = free.iter().zip(&self.free_cells).zip(&self.saved_residual);
        for ((&k, cell), &r) in cells {
            residual[k] = r;
            let z = preconditioned[k] + y[cell.slots[0] as usize];
            preconditioned[k] = z;
            rz += z * r;
            z_rold += z * previous_residual[k];
        }
        (rz, z_rold)
    }
}

/// The table of N(x, y) = K(x − y) − K_c(X − Y) / c² for every position of x in its coarse
/// cell and every offset within NEAR_RADIUS.
fn near_weights(fine: &HalfSpaceKernel, coarse: &HalfSpaceKernel) -> Vec<f64> {
    let c = COARSE_FACTOR as isize;
    let r = NEAR_RADIUS as isize;
    let mut table = vec![0.0; COARSE_FACTOR * COARSE_FACTOR * NEAR_WIDTH * NEAR_WIDTH];
    for pi in 0..c {
        for pj in 0..c {
            for di in -r..=r {
                for dj in -r..=r {
                    let coarse_i = (pi + di).div_euclid(c).unsigned_abs();
                    let coarse_j = (pj + dj).div_euclid(c).unsigned_abs();
                    let exact = fine.influence(di.unsigned_abs(), dj.unsigned_abs());
                    let via_coarse = coarse.influence(coarse_i, coarse_j) / (c * c) as f64;
                    let index = near_index(
                        pi as usize,
                        pj as usize,
                        (di + r) as usize,
                        (dj + r) as usize,
                    );
                    table[index] = exact - via_coarse;
                }
            }
        }
    }
    table
}

impl super::ContactSolver {
    /// z by the two-level preconditioner (module doc) and the Polak–Ribière sums; the
    /// edge-corrected stencil alone where the grid has no coarse space or E is not positive
    /// definite.
    pub(super) fn precondition_two_level(&mut self) -> (f64, f64) {
        let Some(mut deflation) = self.deflation.take() else {
            return self.precondition_edge_corrected();
        };
        let free = &self.free[..self.free_cells];
        if !deflation.current {
            deflation.rebuild(free, &self.is_free, self.operator.kernel());
        }
        let sums = if deflation.subtract_coarse_response(free, &mut self.residual) {
            self.precondition_edge_corrected();
            deflation.add_coarse_pressure(
                &self.free[..self.free_cells],
                &mut self.residual,
                &self.previous_residual,
                &mut self.preconditioned,
            )
        } else {
            self.precondition_edge_corrected()
        };
        self.deflation = Some(deflation);
        sums
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;

    /// 48 × 64 cells of 5 mm: blocks of 5 × 5 coarse cells (20 fine cells), 3 × 4 of them.
    const ROWS: usize = 48;
    const COLS: usize = 64;
    const SPACING_M: f64 = 0.005;

    fn fine_kernel() -> Arc<HalfSpaceKernel> {
        HalfSpaceKernel::new(ROWS, COLS, SPACING_M)
    }

    /// A free set that changes by about a tenth of the cells per step, as the sets of a
    /// solve's first iterations do.
    fn evolving_sets(steps: usize) -> Vec<(Vec<usize>, Vec<u8>)> {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut flags = vec![0u8; ROWS * COLS];
        (0..steps)
            .map(|_| {
                for f in flags.iter_mut() {
                    if rng.random::<f64>() < 0.1 {
                        *f ^= 1;
                    }
                }
                let free = (0..flags.len()).filter(|&k| flags[k] == 1).collect();
                (free, flags.clone())
            })
            .collect()
    }

    fn new_deflation(fine: &HalfSpaceKernel) -> BlockDeflation {
        BlockDeflation::for_grid(fine, SPACING_M).expect("three blocks across")
    }

    /// The fine kernel and a deflation built on the last of `steps` evolving sets, with that
    /// set's free list and flags.
    fn built_on_set(steps: usize) -> (Arc<HalfSpaceKernel>, BlockDeflation, Vec<usize>, Vec<u8>) {
        let fine = fine_kernel();
        let mut d = new_deflation(&fine);
        let (free, flags) = evolving_sets(steps).pop().expect("at least one step");
        d.rebuild(&free, &flags, &fine);
        (fine, d, free, flags)
    }

    /// K̃(x, y) of the module doc, for cells x and y.
    fn k_tilde(fine: &HalfSpaceKernel, coarse: &HalfSpaceKernel, x: usize, y: usize) -> f64 {
        let (xi, xj, yi, yj) = (x / COLS, x % COLS, y / COLS, y % COLS);
        if xi.abs_diff(yi) <= NEAR_RADIUS && xj.abs_diff(yj) <= NEAR_RADIUS {
            fine.influence(xi.abs_diff(yi), xj.abs_diff(yj))
        } else {
            let c = COARSE_FACTOR;
            coarse.influence((xi / c).abs_diff(yi / c), (xj / c).abs_diff(yj / c)) / (c * c) as f64
        }
    }

    fn cells_of(d: &BlockDeflation, free: &[usize], unknown: usize) -> Vec<usize> {
        free.iter()
            .zip(&d.free_cells)
            .filter(|(_, cell)| cell.slots[0] as usize == unknown)
            .map(|(&k, _)| k)
            .collect()
    }

    #[test]
    fn the_sums_kept_cell_by_cell_equal_a_fresh_build() {
        let fine = fine_kernel();
        let mut kept = new_deflation(&fine);
        let sets = evolving_sets(6);
        for (free, flags) in &sets {
            kept.rebuild(free, flags, &fine);
        }
        let (free, flags) = &sets[sets.len() - 1];
        let mut fresh = new_deflation(&fine);
        fresh.rebuild(free, flags, &fine);
        let scale = fine.influence(0, 0) * (BLOCK_SIDE_M / SPACING_M).powi(2);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * scale;
        for (a, b) in kept
            .near_sums
            .iter()
            .flatten()
            .zip(fresh.near_sums.iter().flatten())
        {
            assert!(close(*a, *b), "near sums {a} against {b}");
        }
        let parts = |d: &BlockDeflation| {
            let near = d.near_part.iter().flatten();
            near.chain(d.coarse_part.iter().flatten())
                .copied()
                .collect::<Vec<f64>>()
        };
        for (a, b) in parts(&kept).iter().zip(&parts(&fresh)) {
            assert!(close(*a, *b), "parts of E {a} against {b}");
        }
        assert_eq!(kept.coarse_count, fresh.coarse_count);
        assert_eq!(kept.block_cells, fresh.block_cells);
        let (e_kept, e_fresh) = (kept.coarse_matrix(&fine), fresh.coarse_matrix(&fine));
        assert!((e_kept - e_fresh).amax() <= 1e-12 * scale);
    }

    #[test]
    fn the_coarse_matrix_is_v_transpose_k_tilde_v_between_neighbours_and_near_k_beyond() {
        let (fine, d, free, _) = built_on_set(3);
        let free = &free;
        let e = d.coarse_matrix(&fine);
        let coarse = d.coarse.kernel().clone();
        let n = d.unknown_blocks.len();
        assert_eq!(n, 12, "every block meets a random set of half the cells");
        let mut far_pairs = 0;
        for a in 0..n {
            for b in 0..n {
                let (xa, xb) = (cells_of(&d, free, a), cells_of(&d, free, b));
                let sum = |k: &dyn Fn(usize, usize) -> f64| {
                    xa.iter()
                        .map(|&x| xb.iter().map(|&y| k(x, y)).sum::<f64>())
                        .sum::<f64>()
                };
                let (ba, bb) = (d.unknown_blocks[a], d.unknown_blocks[b]);
                let g = &d.grid;
                let rows = (ba / g.block_cols).abs_diff(bb / g.block_cols);
                let cols = (ba % g.block_cols).abs_diff(bb % g.block_cols);
                if rows <= 1 && cols <= 1 {
                    let exact = sum(&|x, y| k_tilde(&fine, &coarse, x, y));
                    assert!((e[(a, b)] - exact).abs() <= 1e-9 * exact, "{a}, {b}");
                } else {
                    // The centroid form is within a few per cent of the true Vᵀ K V (4.1 % at
                    // worst here, between two partial blocks at the grid's edges).
                    let true_k = sum(&|x, y| {
                        fine.influence((x / COLS).abs_diff(y / COLS), (x % COLS).abs_diff(y % COLS))
                    });
                    assert!((e[(a, b)] - true_k).abs() <= 0.05 * true_k, "{a}, {b}");
                    far_pairs += 1;
                }
            }
        }
        assert!(far_pairs > 0);
    }

    #[test]
    fn the_coarse_response_is_k_tilde_v_y_for_y_solving_e() {
        let (fine, mut d, free, _) = built_on_set(2);
        let free = &free;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut residual = vec![0.0; ROWS * COLS];
        for &k in free {
            residual[k] = rng.random::<f64>() - 0.3;
        }
        let before = residual.clone();
        assert!(d.subtract_coarse_response(free, &mut residual));
        let n = d.unknown_blocks.len();
        let y: Vec<f64> = (0..n).map(|u| d.coarse_unknowns[u]).collect();
        // E y = Vᵀ r.
        let e = d.coarse_matrix(&fine);
        for a in 0..n {
            let vr: f64 = cells_of(&d, free, a).iter().map(|&k| before[k]).sum();
            let ey: f64 = (0..n).map(|b| e[(a, b)] * y[b]).sum();
            assert!(
                (ey - vr).abs() <= 1e-9 * vr.abs().max(1.0),
                "{a}: {ey} against {vr}"
            );
        }
        // r − K̃ V y, with K̃ V y summed cell by cell.
        let coarse = d.coarse.kernel().clone();
        let unknown_of: Vec<usize> = d.free_cells.iter().map(|c| c.slots[0] as usize).collect();
        let response: Vec<f64> = free
            .iter()
            .map(|&x| {
                let cells = free.iter().zip(&unknown_of);
                cells
                    .map(|(&c, &u)| k_tilde(&fine, &coarse, x, c) * y[u])
                    .sum()
            })
            .collect();
        let largest = response.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (&k, q) in free.iter().zip(&response) {
            let (r, expected) = (residual[k], before[k] - q);
            assert!(
                (r - expected).abs() <= 2e-6 * largest,
                "cell {k}: {r} against {expected}"
            );
        }
    }
}

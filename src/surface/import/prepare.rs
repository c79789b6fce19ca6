//! The preparation of a measured surface for the contact grid (docs/model.md#measured-surfaces):
//! the footprint placed on the data (cropped at a given corner or centred), point clouds
//! gridded by natural-neighbour interpolation (Sibson 1981, with the `spade` crate's Delaunay
//! triangulation), the least-squares plane removed, small gaps filled from their neighbours,
//! and a refusal naming how much is missing and where when the data do not cover the plate.

use std::path::Path;

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

use super::format::{HeightGrid, MeasuredFormat};
use super::xyz::Point;
use crate::error::{Error, Result};
use crate::surface::Surface;

/// What the preparation did.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparationReport {
    /// The file's format.
    pub format: MeasuredFormat,
    /// What the file held, in words ("GeoTIFF height map, 1200 x 800 pixels of 2 mm").
    pub source: String,
    /// The footprint's lower corner in the file's coordinates, in m (a grid's from its corner).
    pub origin_m: [f64; 2],
    /// Whether the footprint is the whole grid (a .npy or CSV map without a crop).
    pub whole_grid: bool,
    /// The least-squares plane of the heights over the footprint.
    pub tilt: Tilt,
    /// Whether that plane was removed.
    pub tilt_removed: bool,
    /// Share of the footprint's cells with data before gaps were filled.
    pub covered_fraction: f64,
    /// Cells filled from their neighbours.
    pub filled_cells: usize,
    /// Gaps (connected sets of missing cells) filled.
    pub filled_gaps: usize,
}

/// A surface ready for the contact solver, and how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedSurface {
    /// The heights on the contact grid.
    pub surface: Surface,
    /// What was done to them.
    pub report: PreparationReport,
}

/// Widest gap filled, in m, along x and along y: a laser profiler's dropout or the shadow
/// behind a stone in photogrammetry, small beside the plate. Wider holes are refused rather
/// than invented.
pub const MAX_GAP_WIDTH_M: f64 = 0.03;

/// A grid cell further than this many grid (or mean point) spacings from every measured point
/// holds no data, even inside the cloud's hull.
const REACH_SPACINGS: f64 = 1.0;

/// The least-squares plane h = h₀ + s_x (x − x̄) + s_y (y − ȳ) over the footprint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tilt {
    /// Slope along x, dh/dx (m/m).
    pub slope_x: f64,
    /// Slope along y, dh/dy (m/m).
    pub slope_y: f64,
}

impl Tilt {
    /// The plane's steepest slope |∇h| (m/m).
    pub fn magnitude(&self) -> f64 {
        self.slope_x.hypot(self.slope_y)
    }
}

/// The footprint's cells sampled from the data, NaN where there are none.
pub(super) struct Sampled {
    rows: usize,
    cols: usize,
    spacing_m: f64,
    origin_m: [f64; 2],
    whole_grid: bool,
    heights_m: Vec<f64>,
}

/// Footprint cells along one side: `length_m` in whole cells of `spacing_m`, at least one.
fn cells(length_m: f64, spacing_m: f64) -> usize {
    ((length_m / spacing_m).round() as usize).max(1)
}

/// The footprint on a grid, at whole pixels: the whole grid (`whole`), the pixel nearest to
/// the corner `crop_m`, or centred.
pub(super) fn from_grid(
    grid: HeightGrid,
    footprint_m: [f64; 2],
    crop_m: Option<[f64; 2]>,
    whole: bool,
) -> Sampled {
    let p = grid.spacing_m;
    if whole {
        return Sampled {
            rows: grid.rows,
            cols: grid.cols,
            spacing_m: p,
            origin_m: [0.0, 0.0],
            whole_grid: true,
            heights_m: grid.heights_m,
        };
    }
    let (rows, cols) = (cells(footprint_m[1], p), cells(footprint_m[0], p));
    let [c0, r0] = match crop_m {
        Some([x0, y0]) => [(x0 / p).round() as i64, (y0 / p).round() as i64],
        None => [
            (grid.cols as i64 - cols as i64).div_euclid(2),
            (grid.rows as i64 - rows as i64).div_euclid(2),
        ],
    };
    let mut heights_m = vec![f64::NAN; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            let (r, c) = (r0 + i as i64, c0 + j as i64);
            if (0..grid.rows as i64).contains(&r) && (0..grid.cols as i64).contains(&c) {
                heights_m[i * cols + j] = grid.heights_m[r as usize * grid.cols + c as usize];
            }
        }
    }
    Sampled {
        rows,
        cols,
        spacing_m: p,
        origin_m: [c0 as f64 * p, r0 as f64 * p],
        whole_grid: false,
        heights_m,
    }
}

/// A measured point as the triangulation holds it.
struct Vertex {
    position: Point2<f64>,
    z_m: f64,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// The footprint gridded from a point cloud at `spacing_m`: natural-neighbour interpolation at
/// each cell centre; no data outside the cloud's hull or further than [`REACH_SPACINGS`] from
/// every point.
pub(super) fn from_points(
    points: &[Point],
    footprint_m: [f64; 2],
    crop_m: Option<[f64; 2]>,
    spacing_m: f64,
) -> Result<Sampled> {
    let (rows, cols) = (
        cells(footprint_m[1], spacing_m),
        cells(footprint_m[0], spacing_m),
    );
    let low = |f: fn(&Point) -> f64| points.iter().map(f).fold(f64::INFINITY, f64::min);
    let high = |f: fn(&Point) -> f64| points.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let (x_lo, x_hi) = (low(|p| p.x_m), high(|p| p.x_m));
    let (y_lo, y_hi) = (low(|p| p.y_m), high(|p| p.y_m));
    let origin_m = crop_m.unwrap_or([
        0.5 * (x_lo + x_hi) - 0.5 * cols as f64 * spacing_m,
        0.5 * (y_lo + y_hi) - 0.5 * rows as f64 * spacing_m,
    ]);
    // Coordinates relative to the footprint's corner keep the triangulation well conditioned
    // for survey coordinates of thousands of km.
    let vertices: Vec<Vertex> = points
        .iter()
        .map(|p| Vertex {
            position: Point2::new(p.x_m - origin_m[0], p.y_m - origin_m[1]),
            z_m: p.z_m,
        })
        .collect();
    let triangulation = DelaunayTriangulation::<Vertex>::bulk_load(vertices).map_err(|e| {
        Error::invalid(
            "point cloud",
            format!("{e:?}"),
            "points a triangulation can take",
        )
    })?;
    let mean_point_spacing_m = ((x_hi - x_lo) * (y_hi - y_lo) / points.len() as f64).sqrt();
    let reach_m = REACH_SPACINGS * spacing_m.max(mean_point_spacing_m);
    let natural = triangulation.natural_neighbor();
    let mut heights_m = vec![f64::NAN; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            let at = Point2::new((j as f64 + 0.5) * spacing_m, (i as f64 + 0.5) * spacing_m);
            let near = triangulation
                .nearest_neighbor(at)
                .is_some_and(|v| v.position().distance_2(at) <= reach_m * reach_m);
            if near && let Some(z) = natural.interpolate(|v| v.data().z_m, at) {
                heights_m[i * cols + j] = z;
            }
        }
    }
    Ok(Sampled {
        rows,
        cols,
        spacing_m,
        origin_m,
        whole_grid: false,
        heights_m,
    })
}

/// The least-squares plane of the cells with data (at cell centres), by the normal equations
/// about the centroid.
fn fit_plane(s: &Sampled) -> Tilt {
    let known = || {
        s.heights_m
            .iter()
            .enumerate()
            .filter(|(_, h)| !h.is_nan())
            .map(|(k, h)| {
                let (i, j) = (k / s.cols, k % s.cols);
                (j as f64, i as f64, *h)
            })
    };
    let n = known().count() as f64;
    let (mx, my, mh) = known().fold((0.0, 0.0, 0.0), |(a, b, c), (x, y, h)| {
        (a + x, b + y, c + h)
    });
    let (mx, my, mh) = (mx / n, my / n, mh / n);
    let (mut sxx, mut sxy, mut syy, mut sxh, mut syh) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y, h) in known() {
        let (dx, dy, dh) = (x - mx, y - my, h - mh);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
        sxh += dx * dh;
        syh += dy * dh;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() <= 1e-12 * (sxx * syy).max(f64::MIN_POSITIVE) {
        return Tilt::default();
    }
    Tilt {
        slope_x: (sxh * syy - syh * sxy) / det / s.spacing_m,
        slope_y: (syh * sxx - sxh * sxy) / det / s.spacing_m,
    }
}

/// A connected set of missing cells (4-neighbours) and its extent in cells.
struct Gap {
    cells: usize,
    rows: [usize; 2],
    cols: [usize; 2],
}

fn gaps(s: &Sampled) -> Vec<Gap> {
    let mut seen = vec![false; s.heights_m.len()];
    let mut out = Vec::new();
    for start in 0..s.heights_m.len() {
        if seen[start] || !s.heights_m[start].is_nan() {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut gap = Gap {
            cells: 0,
            rows: [usize::MAX, 0],
            cols: [usize::MAX, 0],
        };
        while let Some(k) = stack.pop() {
            let (i, j) = (k / s.cols, k % s.cols);
            gap.cells += 1;
            gap.rows = [gap.rows[0].min(i), gap.rows[1].max(i)];
            gap.cols = [gap.cols[0].min(j), gap.cols[1].max(j)];
            let neighbours = [
                (i > 0).then(|| k - s.cols),
                (i + 1 < s.rows).then(|| k + s.cols),
                (j > 0).then(|| k - 1),
                (j + 1 < s.cols).then(|| k + 1),
            ];
            for n in neighbours.into_iter().flatten() {
                if !seen[n] && s.heights_m[n].is_nan() {
                    seen[n] = true;
                    stack.push(n);
                }
            }
        }
        out.push(gap);
    }
    out
}

/// Refuse a footprint with a gap wider than [`MAX_GAP_WIDTH_M`], naming how much is missing
/// and where the largest gap lies, in the file's coordinates.
fn check_coverage(s: &Sampled, gaps: &[Gap], origin: &Path) -> Result<()> {
    let width = |range: [usize; 2]| (range[1] - range[0] + 1) as f64 * s.spacing_m;
    let wide: Vec<&Gap> = gaps
        .iter()
        .filter(|g| {
            width(g.cols) > MAX_GAP_WIDTH_M + 1e-9 || width(g.rows) > MAX_GAP_WIDTH_M + 1e-9
        })
        .collect();
    let Some(largest) = wide.iter().max_by_key(|g| g.cells) else {
        return Ok(());
    };
    let missing: usize = gaps.iter().map(|g| g.cells).sum();
    let total = s.rows * s.cols;
    let span = |range: [usize; 2], origin_m: f64| {
        format!(
            "{:.3}-{:.3}",
            origin_m + range[0] as f64 * s.spacing_m,
            origin_m + (range[1] + 1) as f64 * s.spacing_m
        )
    };
    Err(Error::file(
        origin,
        format!(
            "the data do not cover the plate footprint ({:.3} x {:.3} m from ({:.3}, {:.3}) m): \
             {missing} of {total} cells ({:.1} %) have no data, {} gap(s) wider than {} mm; the \
             largest ({} cells) spans x {} m, y {} m in the file's coordinates. Move the \
             footprint (--crop X0,Y0) or measure the missing part",
            s.cols as f64 * s.spacing_m,
            s.rows as f64 * s.spacing_m,
            s.origin_m[0],
            s.origin_m[1],
            100.0 * missing as f64 / total as f64,
            wide.len(),
            MAX_GAP_WIDTH_M * 1e3,
            largest.cells,
            span(largest.cols, s.origin_m[0]),
            span(largest.rows, s.origin_m[1]),
        ),
    ))
}

/// Fill missing cells from their neighbours: each pass gives every missing cell with known
/// 4-neighbours their mean, until none is missing (a discrete harmonic fill, front by front).
fn fill(s: &mut Sampled) {
    if !s.heights_m.iter().any(|h| h.is_nan()) {
        return;
    }
    loop {
        let previous = s.heights_m.clone();
        let mut missing = false;
        for k in 0..previous.len() {
            if !previous[k].is_nan() {
                continue;
            }
            let (i, j) = (k / s.cols, k % s.cols);
            let neighbours = [
                (i > 0).then(|| k - s.cols),
                (i + 1 < s.rows).then(|| k + s.cols),
                (j > 0).then(|| k - 1),
                (j + 1 < s.cols).then(|| k + 1),
            ];
            let known: Vec<f64> = neighbours
                .into_iter()
                .flatten()
                .map(|n| previous[n])
                .filter(|h| !h.is_nan())
                .collect();
            if known.is_empty() {
                missing = true;
            } else {
                s.heights_m[k] = known.iter().sum::<f64>() / known.len() as f64;
            }
        }
        if !missing {
            return;
        }
    }
}

/// Fit (and remove) the plane, check the coverage, fill the small gaps and make the surface.
pub(super) fn finish(
    mut s: Sampled,
    origin: &Path,
    format: MeasuredFormat,
    source: String,
    remove_tilt: bool,
) -> Result<PreparedSurface> {
    let total = s.heights_m.len();
    let known = s.heights_m.iter().filter(|h| !h.is_nan()).count();
    if known < 3 {
        return Err(Error::file(
            origin,
            format!(
                "the data do not cover the plate footprint ({:.3} x {:.3} m from ({:.3}, {:.3}) \
                 m): {known} of its {total} cells have data. Move the footprint (--crop X0,Y0)",
                s.cols as f64 * s.spacing_m,
                s.rows as f64 * s.spacing_m,
                s.origin_m[0],
                s.origin_m[1]
            ),
        ));
    }
    let tilt = fit_plane(&s);
    let found = gaps(&s);
    check_coverage(&s, &found, origin)?;
    if remove_tilt {
        for (k, h) in s.heights_m.iter_mut().enumerate() {
            let (i, j) = (k / s.cols, k % s.cols);
            let (x, y) = (
                (j as f64 + 0.5) * s.spacing_m,
                (i as f64 + 0.5) * s.spacing_m,
            );
            *h -= tilt.slope_x * x + tilt.slope_y * y;
        }
    }
    fill(&mut s);
    if remove_tilt {
        let lowest = s.heights_m.iter().copied().fold(f64::INFINITY, f64::min);
        s.heights_m.iter_mut().for_each(|h| *h -= lowest);
    }
    let report = PreparationReport {
        format,
        source,
        origin_m: s.origin_m,
        whole_grid: s.whole_grid,
        tilt,
        tilt_removed: remove_tilt,
        covered_fraction: known as f64 / total as f64,
        filled_cells: total - known,
        filled_gaps: found.len(),
    };
    let surface = Surface::new(s.rows, s.cols, s.spacing_m, s.heights_m)
        .map_err(|e| Error::file(origin, e.to_string()))?;
    Ok(PreparedSurface { surface, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampled(rows: usize, cols: usize, f: impl Fn(usize, usize) -> f64) -> Sampled {
        Sampled {
            rows,
            cols,
            spacing_m: 0.01,
            origin_m: [0.0, 0.0],
            whole_grid: false,
            heights_m: (0..rows * cols).map(|k| f(k / cols, k % cols)).collect(),
        }
    }

    #[test]
    fn the_plane_of_a_plane_is_found_exactly_despite_gaps() {
        let s = sampled(20, 30, |i, j| {
            if (5..8).contains(&i) && (4..6).contains(&j) {
                f64::NAN
            } else {
                3.0 + 0.02 * (j as f64 + 0.5) * 0.01 - 0.005 * (i as f64 + 0.5) * 0.01
            }
        });
        let t = fit_plane(&s);
        assert!(
            (t.slope_x - 0.02).abs() < 1e-12 && (t.slope_y + 0.005).abs() < 1e-12,
            "{t:?}"
        );
    }

    #[test]
    fn a_small_gap_is_filled_and_a_wide_one_refused_with_its_place() {
        let mut s = sampled(10, 10, |i, j| if i == 4 && j < 2 { f64::NAN } else { 1.0 });
        let found = gaps(&s);
        assert_eq!(found.len(), 1);
        check_coverage(&s, &found, Path::new("g.xyz")).unwrap();
        fill(&mut s);
        assert!(s.heights_m.iter().all(|h| *h == 1.0));
        let s = sampled(10, 10, |_, j| if j >= 6 { f64::NAN } else { 1.0 });
        let e = check_coverage(&s, &gaps(&s), Path::new("g.xyz"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("40 of 100 cells (40.0 %) have no data, 1 gap(s) wider than 30 mm")
                && e.contains("spans x 0.060-0.100 m, y 0.000-0.100 m"),
            "{e}"
        );
    }
}

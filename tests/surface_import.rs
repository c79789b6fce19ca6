//! Measured surfaces (docs/model.md#measured-surfaces): a tilted, offset, gappy point cloud of a
//! known surface comes back as that surface and gives its force-displacement curve; GeoTIFF
//! height maps keep their pixels; bad files and uncovered footprints get clear errors.

mod common;

use std::io::Cursor;
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;
use vibrocontact::contact::{ForceDisplacement, compute_curve};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    build_surface, curve_options, import_options, scenario_contact_modulus_pa,
};
use vibrocontact::scenario::{Scenario, SurfaceKind};
use vibrocontact::surface::import::{
    ImportOptions, MeasuredFormat, PreparedSurface, import_surface, prepare_bytes,
};
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

use common::cli::{fails_with, ok, stdout};

/// The contact grid of the tests, in m.
const GRID_M: f64 = 0.01;
/// The plate footprint, in m.
const PLATE_M: [f64; 2] = [1.8, 1.0];
/// The measured area around the plate, in m.
const AREA_M: [f64; 2] = [1.9, 1.1];
/// Spacing of the fine grid the known surface is defined on, in m.
const FINE_M: f64 = 0.002;
/// Survey coordinates of the measured area's lower corner, in m.
const SURVEY_M: [f64; 2] = [512_300.0, 6_170_800.0];

/// The known surface: profile b (10 mm low-pass, 1 mm high) on a fine grid over the measured
/// area, evaluated between its nodes bilinearly; coordinates from the area's corner.
struct Known {
    fine: Surface,
}

impl Known {
    fn new() -> Self {
        let rows = (AREA_M[1] / FINE_M).round() as usize + 2;
        let cols = (AREA_M[0] / FINE_M).round() as usize + 2;
        let fine = paper_profile(PaperProfile::B, 3, rows, cols, FINE_M, 0.01, 1e-3).unwrap();
        Known { fine }
    }

    /// Height at (x, y) from the area's corner (node (i, j) sits at (j Δ, i Δ)).
    fn at(&self, x_m: f64, y_m: f64) -> f64 {
        let (u, v) = (x_m / FINE_M, y_m / FINE_M);
        let (j, i) = (u.floor() as usize, v.floor() as usize);
        let (fu, fv) = (u - j as f64, v - i as f64);
        let c = self.fine.cols();
        let h = |i: usize, j: usize| self.fine.heights_m()[i * c + j];
        (1.0 - fv) * ((1.0 - fu) * h(i, j) + fu * h(i, j + 1))
            + fv * ((1.0 - fu) * h(i + 1, j) + fu * h(i + 1, j + 1))
    }

    /// The known surface on the contact grid over the centred plate, its least-squares plane
    /// removed (what a levelled measurement can recover).
    fn on_plate(&self) -> Surface {
        let (rows, cols) = (
            (PLATE_M[1] / GRID_M) as usize,
            (PLATE_M[0] / GRID_M) as usize,
        );
        let corner = [
            (AREA_M[0] - PLATE_M[0]) / 2.0,
            (AREA_M[1] - PLATE_M[1]) / 2.0,
        ];
        let mut h: Vec<f64> = (0..rows * cols)
            .map(|k| {
                let (i, j) = (k / cols, k % cols);
                self.at(
                    corner[0] + (j as f64 + 0.5) * GRID_M,
                    corner[1] + (i as f64 + 0.5) * GRID_M,
                )
            })
            .collect();
        remove_plane(&mut h, cols);
        Surface::new(rows, cols, GRID_M, h).unwrap()
    }
}

/// Remove the least-squares plane a + b j + c i from row-major heights (normal equations).
fn remove_plane(h: &mut [f64], cols: usize) {
    let n = h.len() as f64;
    let coords = |k: usize| ((k % cols) as f64, (k / cols) as f64);
    let mean = |f: &dyn Fn(usize) -> f64| (0..h.len()).map(f).sum::<f64>() / n;
    let (mx, my) = (mean(&|k| coords(k).0), mean(&|k| coords(k).1));
    let mh = h.iter().sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy, mut sxh, mut syh) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, hk) in h.iter().enumerate() {
        let (x, y) = coords(k);
        let (dx, dy, dh) = (x - mx, y - my, hk - mh);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
        sxh += dx * dh;
        syh += dy * dh;
    }
    let det = sxx * syy - sxy * sxy;
    let (b, c) = ((sxh * syy - syh * sxy) / det, (syh * sxx - sxh * sxy) / det);
    for (k, hk) in h.iter_mut().enumerate() {
        let (x, y) = coords(k);
        *hk -= mh + b * (x - mx) + c * (y - my);
    }
}

/// Holes in the cloud: centre (from the area's corner) and radius, in m.
const HOLES_M: [(f64, f64, f64); 4] = [
    (0.40, 0.30, 0.020),
    (1.10, 0.70, 0.015),
    (1.50, 0.20, 0.015),
    (0.80, 0.90, 0.020),
];

/// The known surface as a laser scan would give it: points on a 3 mm jittered lattice over the
/// measured area (its four corners exactly), in survey coordinates, on a plane tilted 12 and
/// -7 mm/m at 42 m elevation, without the points inside `holes`, as XYZ text with a header.
fn scan(known: &Known, holes: &[(f64, f64, f64)], step_m: f64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (nx, ny) = (
        (AREA_M[0] / step_m).round() as usize,
        (AREA_M[1] / step_m).round() as usize,
    );
    let (step_x, step_y) = (AREA_M[0] / nx as f64, AREA_M[1] / ny as f64);
    let mut text = String::from("# synthetic scan of a known surface\nx y z\n");
    for i in 0..=ny {
        for j in 0..=nx {
            let edge = |k: usize, n: usize| k == 0 || k == n;
            let jitter = |rng: &mut ChaCha8Rng, on_edge: bool| {
                if on_edge {
                    0.0
                } else {
                    rng.random_range(-0.45..0.45) * step_m
                }
            };
            let x = j as f64 * step_x + jitter(&mut rng, edge(j, nx));
            let y = i as f64 * step_y + jitter(&mut rng, edge(i, ny));
            if holes.iter().any(|(cx, cy, r)| (x - cx).hypot(y - cy) < *r) {
                continue;
            }
            let z = 42.0 + known.at(x, y) + 0.012 * (x - 0.95) - 0.007 * (y - 0.55);
            text.push_str(&format!(
                "{:.6} {:.6} {:.9}\n",
                SURVEY_M[0] + x,
                SURVEY_M[1] + y,
                z
            ));
        }
    }
    text
}

fn plate_options() -> ImportOptions {
    ImportOptions {
        grid_spacing_m: GRID_M,
        pixel_m: None,
        footprint_m: PLATE_M,
        crop_m: None,
        remove_tilt: None,
    }
}

fn prepare(text: &str, format: MeasuredFormat, options: &ImportOptions) -> PreparedSurface {
    prepare_bytes(text.as_bytes(), format, Path::new("scan.xyz"), options).unwrap()
}

/// RMS of (a − mean a) − (b − mean b) relative to the rms of b about its mean.
fn relative_rms_difference(a: &Surface, b: &Surface) -> f64 {
    let mean = |s: &Surface| s.heights_m().iter().sum::<f64>() / s.heights_m().len() as f64;
    let (ma, mb) = (mean(a), mean(b));
    let (mut diff, mut reference) = (0.0, 0.0);
    for (x, y) in a.heights_m().iter().zip(b.heights_m()) {
        diff += ((x - ma) - (y - mb)).powi(2);
        reference += (y - mb).powi(2);
    }
    (diff / reference).sqrt()
}

fn curve_of(surface: &Surface) -> ForceDisplacement {
    let scenario = Scenario::paper_reference();
    let modulus = scenario_contact_modulus_pa(&scenario).unwrap();
    compute_curve(
        surface,
        modulus,
        &curve_options(&scenario),
        &Monitor::none(),
    )
    .unwrap()
    .curve
}

#[test]
fn a_tilted_offset_gappy_scan_comes_back_as_the_known_surface_and_gives_its_curve() {
    let known = Known::new();
    let original = known.on_plate();
    let prepared = prepare(
        &scan(&known, &HOLES_M, 0.003),
        MeasuredFormat::Xyz,
        &plate_options(),
    );
    let r = &prepared.report;
    assert_eq!(
        (prepared.surface.rows(), prepared.surface.cols()),
        (100, 180)
    );
    assert!(r.tilt_removed);
    assert!(
        r.filled_gaps >= 1 && r.filled_gaps <= HOLES_M.len(),
        "{r:?}"
    );
    // The fitted plane: the scan's tilt plus the known surface's own plane over the plate.
    assert!(
        (r.tilt.slope_x - 0.012).abs() < 1e-3 && (r.tilt.slope_y + 0.007).abs() < 1e-3,
        "{r:?}"
    );
    let expected_origin = [SURVEY_M[0] + 0.05, SURVEY_M[1] + 0.05];
    assert!((r.origin_m[0] - expected_origin[0]).abs() < 1e-6, "{r:?}");
    assert!((r.origin_m[1] - expected_origin[1]).abs() < 1e-6, "{r:?}");
    let height_error = relative_rms_difference(&prepared.surface, &original);
    let (a, b) = (curve_of(&prepared.surface), curve_of(&original));
    let worst_force = b
        .displacement_m()
        .iter()
        .zip(b.force_n())
        .filter(|(_, f)| **f >= 0.1 * b.max_force_n())
        .map(|(d, f)| (a.force_at(*d) / f - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "MEASURED height {height_error} force {worst_force} coverage {}",
        r.covered_fraction
    );
    assert!(height_error < 0.01, "rms height error {height_error}");
    assert!(worst_force < 0.01, "largest force error {worst_force}");
}

#[test]
fn a_footprint_the_scan_does_not_cover_is_refused_with_how_much_and_where() {
    let known = Known::new();
    let big_hole = [(0.30, 0.55, 0.12)];
    let text = scan(&known, &big_hole, 0.006);
    let e = prepare_bytes(
        text.as_bytes(),
        MeasuredFormat::Xyz,
        Path::new("s.xyz"),
        &plate_options(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.xyz: the data do not cover the plate footprint (1.800 x 1.000 m from")
            && e.contains("1 gap(s) wider than 30 mm")
            && e.contains("in the file's coordinates"),
        "{e}"
    );
    // The hole's centre lies inside the largest gap's span.
    let span = e.split("spans x ").nth(1).unwrap();
    let x: Vec<f64> = span
        .split(" m")
        .next()
        .unwrap()
        .split('-')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        x[0] < SURVEY_M[0] + 0.30 && SURVEY_M[0] + 0.30 < x[1],
        "{e}"
    );
    // A footprint moved off the scan.
    let mut options = plate_options();
    options.crop_m = Some([SURVEY_M[0] + 1.0, SURVEY_M[1]]);
    let e = prepare_bytes(
        text.as_bytes(),
        MeasuredFormat::Xyz,
        Path::new("s.xyz"),
        &options,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("9000 of 18000 cells (50.0 %) have no data"),
        "{e}"
    );
}

/// A GeoTIFF of `heights` (row-major, `cols` wide) as 32-bit floats with a pixel-scale tag and
/// a no-data value.
fn geotiff(heights: &[f32], cols: u32, scale: Option<[f64; 3]>, no_data: Option<&str>) -> Vec<u8> {
    let mut bytes = Cursor::new(Vec::new());
    let mut encoder = TiffEncoder::new(&mut bytes).unwrap();
    let rows = heights.len() as u32 / cols;
    let mut image = encoder
        .new_image::<colortype::Gray32Float>(cols, rows)
        .unwrap();
    if let Some(scale) = scale {
        image
            .encoder()
            .write_tag(Tag::ModelPixelScaleTag, &scale[..])
            .unwrap();
    }
    if let Some(text) = no_data {
        image.encoder().write_tag(Tag::GdalNodata, text).unwrap();
    }
    image.write_data(heights).unwrap();
    bytes.into_inner()
}

#[test]
fn a_geotiff_keeps_its_pixels_and_is_centred_levelled_and_filled() {
    // 120 x 200 pixels of 10 mm: a ramp of 5 mm/m along x plus a bump, a no-data pixel.
    let (rows, cols) = (120usize, 200usize);
    let bump = |i: usize, j: usize| 1e-3 * ((i as f64 * 0.3).sin() * (j as f64 * 0.2).cos());
    let mut heights: Vec<f32> = (0..rows * cols)
        .map(|k| {
            let (i, j) = (k / cols, k % cols);
            (0.005 * (j as f64 + 0.5) * 0.01 + bump(i, j)) as f32
        })
        .collect();
    heights[60 * cols + 100] = -9999.0;
    let bytes = geotiff(
        &heights,
        cols as u32,
        Some([0.01, 0.01, 0.0]),
        Some("-9999"),
    );
    let p = prepare_bytes(
        &bytes,
        MeasuredFormat::GeoTiff,
        Path::new("m.tif"),
        &plate_options(),
    )
    .unwrap();
    assert_eq!((p.surface.rows(), p.surface.cols()), (100, 180));
    assert_eq!(p.surface.spacing_m(), 0.01);
    assert_eq!(p.report.origin_m, [0.1, 0.1]);
    assert_eq!((p.report.filled_cells, p.report.filled_gaps), (1, 1));
    assert!(
        (p.report.tilt.slope_x - 0.005).abs() < 1e-4,
        "{:?}",
        p.report
    );
    // Levelled: the bump is what remains (up to the bump's own plane and an offset).
    let kept_tilt = ImportOptions {
        remove_tilt: Some(false),
        ..plate_options()
    };
    let raw = prepare_bytes(
        &bytes,
        MeasuredFormat::GeoTiff,
        Path::new("m.tif"),
        &kept_tilt,
    )
    .unwrap();
    let c = p.surface.cols();
    let at = |s: &Surface, i: usize, j: usize| s.heights_m()[i * c + j];
    assert_eq!(at(&raw.surface, 0, 0), f64::from(heights[10 * cols + 10]));
    // The pixel-scale tag is required, square, or overridden.
    let untagged = geotiff(&heights, cols as u32, None, None);
    let e = prepare_bytes(
        &untagged,
        MeasuredFormat::GeoTiff,
        Path::new("u.tif"),
        &plate_options(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no model-pixel-scale tag (33550)") && e.contains("--spacing-mm"),
        "{e}"
    );
    let oblong = geotiff(&heights, cols as u32, Some([0.01, 0.02, 0.0]), None);
    let e = prepare_bytes(
        &oblong,
        MeasuredFormat::GeoTiff,
        Path::new("o.tif"),
        &plate_options(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("o.tif: non-square pixels (10 x 20 mm"), "{e}");
    let given = ImportOptions {
        pixel_m: Some(0.01),
        ..plate_options()
    };
    prepare_bytes(&oblong, MeasuredFormat::GeoTiff, Path::new("o.tif"), &given).unwrap();
    // Through the command line: the tag gives the spacing, --crop places the footprint.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("site.tif");
    std::fs::write(&path, &bytes).unwrap();
    let text = stdout(&ok(&["surface", "--surface", path.to_str().unwrap()]));
    assert!(
        text.contains("grid        100 rows x 180 columns") && text.contains("spacing     10 mm"),
        "{text}"
    );
    let text = stdout(&ok(&[
        "surface",
        "--describe",
        path.to_str().unwrap(),
        "--crop",
        "0.2,0",
    ]));
    assert!(text.contains("origin      (0.2000, 0.0000) m"), "{text}");
    let oblong_path = dir.path().join("oblong.tif");
    std::fs::write(&oblong_path, &oblong).unwrap();
    fails_with(
        &["curve", "--surface", oblong_path.to_str().unwrap()],
        &["non-square pixels"],
    );
}

#[test]
fn an_image_without_a_height_band_is_refused() {
    let mut bytes = Cursor::new(Vec::new());
    let mut encoder = TiffEncoder::new(&mut bytes).unwrap();
    encoder
        .write_image::<colortype::RGB8>(4, 3, &[7u8; 36])
        .unwrap();
    let e = prepare_bytes(
        &bytes.into_inner(),
        MeasuredFormat::GeoTiff,
        Path::new("photo.tif"),
        &plate_options(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("photo.tif: no height band: the image holds RGB(8) pixels"),
        "{e}"
    );
}

fn xyz_error(name: &str, text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    import_surface(&path, &plate_options())
        .unwrap_err()
        .to_string()
        .replace(&dir.path().display().to_string(), "")
}

#[test]
fn bad_point_clouds_get_clear_errors() {
    let e = xyz_error("nan.xyz", "x,y,z\n0,0,0\n1,0,NaN\n0,1,0\n");
    assert_eq!(
        e,
        "/nan.xyz:3:3: z_m: 'NaN' is not finite; expected a finite number"
    );
    let e = xyz_error("twice.xyz", "0 0 0\n1 0 1e-3\n0 1 0\n1 0 2e-3\n");
    assert!(
        e.starts_with("/twice.xyz:4: duplicate point: (x, y) = (1, 0) m is also on line 2"),
        "{e}"
    );
    let e = xyz_error("few.xyz", "0 0 0\n1 0 0\n");
    assert!(e.contains("too few points: 2 point(s)"), "{e}");
}

#[test]
fn a_scenario_s_imported_scan_is_the_prepared_one_and_describe_reports_it() {
    let known = Known::new();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("site.xyz");
    std::fs::write(&path, scan(&known, &HOLES_M, 0.006)).unwrap();
    let mut scenario = Scenario::paper_reference();
    scenario.surface.kind = SurfaceKind::Imported;
    scenario.surface.imported_path = Some(path.clone());
    scenario.surface.grid_spacing_m = 0.02;
    let built = build_surface(&scenario.surface).unwrap();
    let prepared = import_surface(&path, &import_options(&scenario.surface)).unwrap();
    assert_eq!(built, prepared.surface);
    assert_eq!((built.rows(), built.cols()), (50, 90));
    let out = dir.path().join("prepared.npy");
    let run = ok(&[
        "surface",
        "--describe",
        path.to_str().unwrap(),
        "--spacing-mm",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = stdout(&run);
    for needle in [
        "source      XYZ point cloud,",
        "tilt        removed: ",
        "coverage    ",
        "grid        50 rows x 90 columns",
        "spacing     20 mm",
        "peak-valley ",
        "rms height  ",
    ] {
        assert!(text.contains(needle), "'{needle}' not in {text}");
    }
    let written = vibrocontact::surface::io::read_surface(&out, 0.02).unwrap();
    assert_eq!(written, built);
    fails_with(
        &[
            "surface",
            "--describe",
            path.to_str().unwrap(),
            "--crop",
            "1,x",
        ],
        &["X0,Y0"],
    );
    fails_with(
        &["curve", "--surface", "site.npy"],
        &["--spacing-mm is required for the .npy height map"],
    );
}

#[test]
fn a_preset_carries_the_preparation_of_its_imported_surface() {
    let text = Scenario::paper_reference()
        .to_ron()
        .replace("kind: ProfileC", "kind: Imported")
        .replace(
            "imported_path: None,",
            "imported_path: Some(\"scan.xyz\"), imported_crop_m: Some((512300.2, 6170800.1)), \
             imported_remove_tilt: Some(false), imported_pixel_m: Some(0.002),",
        );
    let s = Scenario::from_ron(&text, Path::new("p.ron")).unwrap();
    assert_eq!(s.surface.imported_crop_m, Some([512300.2, 6170800.1]));
    assert_eq!(s.surface.imported_remove_tilt, Some(false));
    assert_eq!(s.surface.imported_pixel_m, Some(0.002));
    assert_eq!(
        Scenario::from_ron(&s.to_ron(), Path::new("p.ron")).unwrap(),
        s
    );
    let bad = text.replace("Some(0.002)", "Some(-1.0)");
    let e = Scenario::from_ron(&bad, Path::new("p.ron"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("surface.imported_pixel_m"), "{e}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(100))]

    /// Any text as a point cloud: a surface of finite heights on the footprint's grid, or an
    /// error naming the file; never a panic.
    #[test]
    fn any_point_cloud_text_is_prepared_or_refused_by_name(
        points in proptest::collection::vec((-1.0f64..3.0, -1.0f64..2.0, -1e-2f64..1e-2), 0..60),
        junk in proptest::option::of("[ -~]{0,12}"),
    ) {
        let mut text: String = points.iter().map(|(x, y, z)| format!("{x} {y} {z}\n")).collect();
        if let Some(j) = junk {
            text.push_str(&j);
            text.push('\n');
        }
        let mut options = plate_options();
        options.grid_spacing_m = 0.1;
        match prepare_bytes(text.as_bytes(), MeasuredFormat::Xyz, Path::new("p.xyz"), &options) {
            Ok(p) => {
                proptest::prop_assert_eq!((p.surface.rows(), p.surface.cols()), (10, 18));
                proptest::prop_assert!(p.surface.heights_m().iter().all(|h| h.is_finite()));
            }
            Err(e) => proptest::prop_assert!(e.to_string().starts_with("p.xyz"), "{}", e),
        }
    }
}

//! The rough-profile generator (docs/model.md#surfaces, Fig. 3) and surface files.

use vibrocontact::atomic_file::Overwrite;
use vibrocontact::surface::io::{read_surface, write_surface};
use vibrocontact::surface::{
    PaperProfile, Surface, lattice_values, mirrored_spectrum_energy_above, paper_profile,
};

fn profile(p: PaperProfile, seed: u64, spacing: f64) -> Surface {
    let (rows, cols) = (
        (1.0 / spacing).round() as usize,
        (1.8 / spacing).round() as usize,
    );
    paper_profile(p, seed, rows, cols, spacing, 0.01, 1e-3).unwrap()
}

#[test]
fn the_lattices_of_seed_1_are_pinned_bit_for_bit() {
    // ChaCha8 seeded with seed_from_u64, top 53 bits of next_u64: a fixed algorithm, so these
    // values must never change across platforms or crate versions.
    let l = lattice_values(1);
    assert_eq!(
        l[0][..3],
        [0.40248566366484806, 0.08038370892978197, 0.5965601809348549]
    );
    assert_eq!(l[1][0], 0.6635078726076099);
    assert_eq!(l[2][8099], 0.828138316474558);
    let hash = l
        .iter()
        .flatten()
        .fold(0u64, |h, v| h.rotate_left(5) ^ v.to_bits());
    assert_eq!(hash, 0x4f4501f4c7080476);
}

#[test]
fn profile_c_of_seed_1_is_pinned() {
    // Interpolation and the FFT low-pass use floating point, so heights are pinned to 1e-12.
    let s = profile(PaperProfile::C, 1, 0.01);
    let sum: f64 = s.heights_m().iter().sum();
    assert!((sum - 8.895_856_536_118_51).abs() < 1e-10, "{sum:.17e}");
    assert!((s.heights_m()[9000] - 5.905_270_627_480_22e-4).abs() < 1e-15);
    let fine = profile(PaperProfile::C, 1, 0.0022);
    assert_eq!((fine.rows(), fine.cols()), (455, 818));
    let fine_sum: f64 = fine.heights_m().iter().sum();
    assert!(
        (fine_sum - 1.802_844_263_152_326e2).abs() < 1e-8,
        "{fine_sum:.17e}"
    );
    assert!((fine.heights_m()[123456] - 4.902_720_805_904_147e-4).abs() < 1e-15);
}

#[test]
fn same_seed_same_heights_different_seed_different_heights() {
    let a = profile(PaperProfile::C, 7, 0.01);
    assert_eq!(a, profile(PaperProfile::C, 7, 0.01));
    let b = profile(PaperProfile::C, 8, 0.01);
    let differing = a
        .heights_m()
        .iter()
        .zip(b.heights_m())
        .filter(|(x, y)| x != y)
        .count();
    assert!(differing > a.heights_m().len() * 9 / 10);
}

#[test]
fn heights_span_exactly_zero_to_max() {
    for p in [PaperProfile::A, PaperProfile::B, PaperProfile::C] {
        let s = profile(p, 3, 0.005);
        let sum = s.summary();
        assert_eq!(sum.min_height_m, 0.0);
        assert_eq!(sum.max_height_m, 1e-3);
    }
}

#[test]
fn profiles_gain_lateral_detail_from_a_to_c() {
    let slope = |p| profile(p, 1, 0.005).summary().rms_slope;
    let (a, b, c) = (
        slope(PaperProfile::A),
        slope(PaperProfile::B),
        slope(PaperProfile::C),
    );
    assert!(a < b && b < c, "{a} {b} {c}");
}

#[test]
fn the_low_pass_leaves_no_energy_below_10_mm() {
    let s = profile(PaperProfile::C, 1, 0.0022);
    let (above, total) =
        mirrored_spectrum_energy_above(s.heights_m(), s.rows(), s.cols(), 0.0022, 0.01);
    assert!(above / total < 1e-20, "{above:e} of {total:e}");
    // The same lattices without the low-pass would carry energy there.
    let (rows, cols) = (s.rows(), s.cols());
    let unfiltered = paper_profile(PaperProfile::C, 1, rows, cols, 0.0022, 0.001, 1e-3).unwrap();
    let (above, total) =
        mirrored_spectrum_energy_above(unfiltered.heights_m(), rows, cols, 0.0022, 0.01);
    assert!(above / total > 1e-6, "{above:e} of {total:e}");
}

#[test]
fn npy_and_csv_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let s = profile(PaperProfile::B, 2, 0.02);
    for name in ["s.npy", "s.csv"] {
        let path = dir.path().join(name);
        write_surface(&s, &path, Overwrite::Refuse).unwrap();
        let back = read_surface(&path, s.spacing_m()).unwrap();
        assert_eq!(back, s, "{name}");
        let again = write_surface(&s, &path, Overwrite::Refuse).unwrap_err();
        assert!(again.to_string().contains("already exists"));
    }
}

#[test]
fn float32_fortran_order_npy_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.npy");
    // A 2 x 3 float32 array in Fortran order: columns stored one after the other.
    let header = "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }";
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    let padded = format!("{header:<117}\n");
    bytes.extend((padded.len() as u16).to_le_bytes());
    bytes.extend(padded.as_bytes());
    for v in [1.0f32, 4.0, 2.0, 5.0, 3.0, 6.0] {
        bytes.extend(v.to_le_bytes());
    }
    std::fs::write(&path, bytes).unwrap();
    let s = read_surface(&path, 0.001).unwrap();
    assert_eq!((s.rows(), s.cols()), (2, 3));
    assert_eq!(s.heights_m(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
}

fn error_for(name: &str, content: &[u8]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, content).unwrap();
    read_surface(&path, 0.001).unwrap_err().to_string()
}

#[test]
fn bad_surface_files_get_clear_errors() {
    let e = error_for("empty.csv", b"");
    assert!(e.contains("empty.csv") && e.contains("no numbers"), "{e}");
    let e = error_for("ragged.csv", b"1,2,3\n4,5\n");
    assert!(
        e.contains("ragged.csv:2") && e.contains("2 values; the first row has 3"),
        "{e}"
    );
    let e = error_for("nan.csv", b"1,2\n3,nan\n");
    assert!(e.contains("nan.csv:2:2") && e.contains("not finite"), "{e}");
    let e = error_for("text.csv", b"1,x\n");
    assert!(
        e.contains("text.csv:1:2") && e.contains("'x' is not a number"),
        "{e}"
    );
    let e = error_for("empty.npy", b"");
    assert!(e.contains("empty.npy") && e.contains("empty"), "{e}");
    let e = error_for("garbage.npy", b"not numpy at all");
    assert!(e.contains("not a valid .npy"), "{e}");
    let e = error_for("heights.txt.gz", b"1");
    assert!(e.contains("expected a .npy or .csv"), "{e}");
    // Truncated: the header promises 4 x 4 doubles, the data holds 3.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.npy");
    let full = Surface::flat(4, 4, 0.001).unwrap();
    write_surface(&full, &path, Overwrite::Allow).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 13 * 8]).unwrap();
    let e = read_surface(&path, 0.001).unwrap_err().to_string();
    assert!(e.contains("truncated"), "{e}");
    // Wrong shape: one dimension.
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }";
    let mut one_d = b"\x93NUMPY\x01\x00".to_vec();
    let padded = format!("{header:<117}\n");
    one_d.extend((padded.len() as u16).to_le_bytes());
    one_d.extend(padded.as_bytes());
    one_d.extend([0u8; 24]);
    let e = error_for("one_d.npy", &one_d);
    assert!(e.contains("expected two dimensions"), "{e}");
    // NaN inside an npy.
    let nan = Surface::new(1, 2, 0.001, vec![0.0, 1.0]).unwrap();
    let path = dir.path().join("nan.npy");
    write_surface(&nan, &path, Overwrite::Allow).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len();
    bytes[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
    std::fs::write(&path, bytes).unwrap();
    let e = read_surface(&path, 0.001).unwrap_err().to_string();
    assert!(e.contains("row 1, column 2") && e.contains("NaN"), "{e}");
}

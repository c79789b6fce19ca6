//! Every input the fuzzers found a fault with, kept in `tests/fuzz/regressions/<target>/`, run
//! through the same checks as the fuzz targets (`tests/fuzz/checks.rs`) in the normal test run.
//! An out-of-memory finding is a single huge allocation, which would not fail here (memory is
//! plentiful and untouched pages cost nothing), so every allocation is watched as well; a
//! timeout finding is bounded in time, generously.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use vibrocontact::surface::io::SurfaceFormat;

#[path = "fuzz/checks.rs"]
mod checks;

/// The largest single allocation an input may cause (the inputs are a few hundred bytes).
const MAX_ALLOCATION_BYTES: usize = 64 << 20;
/// The longest an input may take: a timeout finding took tens of seconds, a fixed one
/// milliseconds.
const MAX_SECONDS_PER_INPUT: f64 = 5.0;

/// The system allocator, remembering the largest request since the last reset.
struct Watched;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on unchanged to the system allocator.
unsafe impl GlobalAlloc for Watched {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Watched = Watched;

/// The check a fuzz target runs on one input.
fn check_of(target: &str) -> Option<fn(&[u8])> {
    match target {
        "preset" => Some(checks::preset),
        "surface_csv" => Some(|data| checks::surface(data, SurfaceFormat::Csv)),
        "surface_npy" => Some(|data| checks::surface(data, SurfaceFormat::Npy)),
        "record_csv" => Some(checks::record),
        "parameter_text" => Some(checks::parameter_text),
        _ => None,
    }
}

#[test]
fn every_kept_fuzz_finding_is_handled() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/regressions");
    let mut replayed = 0;
    for target in std::fs::read_dir(&root).expect("the regressions folder") {
        let target = target.unwrap().path();
        let name = target.file_name().unwrap().to_string_lossy().into_owned();
        let check = check_of(&name).unwrap_or_else(|| panic!("no fuzz target named {name}"));
        for input in std::fs::read_dir(&target).unwrap() {
            let input = input.unwrap().path();
            let data = std::fs::read(&input).unwrap();
            LARGEST.store(0, Ordering::Relaxed);
            let started = Instant::now();
            check(&data);
            let seconds = started.elapsed().as_secs_f64();
            assert!(
                seconds <= MAX_SECONDS_PER_INPUT,
                "{}: {seconds:.1} s",
                input.display()
            );
            let largest = LARGEST.load(Ordering::Relaxed);
            assert!(
                largest <= MAX_ALLOCATION_BYTES,
                "{}: one allocation of {largest} bytes",
                input.display()
            );
            replayed += 1;
        }
    }
    assert!(replayed > 0, "no inputs in {}", root.display());
}

//! Loops compiled twice, for the baseline target and for AVX2, and chosen at run time.
//!
//! The machine's toolchain builds for baseline x86-64 (SSE2), where the wide loops of the
//! contact solver run two f64 lanes; with AVX2 they run four. The same source is compiled
//! both ways, so the operations and their order, and hence the values, are the same: Rust
//! never contracts a multiply and an add into a fused one. Written here because no crate does
//! this without `unsafe` at every call or a whole-binary `target-cpu`, which ties the build
//! to its machine (measured no faster, docs/physics.md, round 6).

/// `fn name<T: Bound>(args) { body }` (the generic parameter optional) becomes a function that
/// runs `body` compiled for AVX2 where the processor has it, and as built elsewhere.
macro_rules! dispatch_avx2 {
    ($(#[$doc:meta])* fn $name:ident $(<$t:ident: $bound:path>)? ($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$doc])*
        fn $name $(<$t: $bound>)? ($($arg: $ty),*) {
            #[inline(always)]
            fn lanes $(<$t: $bound>)? ($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn avx2 $(<$t: $bound>)? ($($arg: $ty),*) {
                lanes($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor has AVX2, checked just above.
                return unsafe { avx2($($arg),*) };
            }
            lanes($($arg),*)
        }
    };
}

pub(crate) use dispatch_avx2;

/// Asks the processor to bring the cache lines holding `data[run]` towards L1 ahead of a read:
/// those of its first and last elements, so a short run (a tile's bins) that straddles two
/// lines gets both. Elements past the end are skipped, and nothing happens off x86-64. A hint
/// only: it changes no value.
#[inline(always)]
pub(crate) fn prefetch_read<V>(data: &[V], run: std::ops::Range<usize>) {
    #[cfg(target_arch = "x86_64")]
    for index in [run.start, run.end.saturating_sub(1).max(run.start)] {
        if let Some(v) = data.get(index) {
            // SAFETY: a prefetch never faults and reads nothing into the program; the address
            // is that of a live element. (The intrinsic is safe to call from Rust 1.87 on.)
            #[allow(unused_unsafe)]
            unsafe {
                std::arch::x86_64::_mm_prefetch(
                    std::ptr::from_ref(v).cast::<i8>(),
                    std::arch::x86_64::_MM_HINT_T0,
                );
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (data, run);
}

//! Refusing work that would not fit in memory, before any of it is allocated.

use crate::error::{Error, Result};

/// Memory assumed available where the operating system does not say (8 GiB).
const FALLBACK_AVAILABLE_BYTES: u64 = 8 << 30;

/// Memory the system reports as available (Linux `MemAvailable`), or a fixed 8 GiB elsewhere.
pub fn available_memory_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(FALLBACK_AVAILABLE_BYTES, |kb| kb * 1024)
}

/// `Err(TooLarge)` when `needed_bytes` exceeds what the machine has available.
pub fn ensure_fits(what: impl FnOnce() -> String, needed_bytes: u64) -> Result<()> {
    let available = available_memory_bytes();
    if needed_bytes > available {
        return Err(Error::TooLarge {
            what: what(),
            needed_bytes,
            available_bytes: available,
        });
    }
    Ok(())
}

//! glibc's malloc set to keep freed memory for reuse, as it does by itself
//! in a process that has not been told otherwise.
//!
//! Dask's nanny starts its workers with `MALLOC_TRIM_THRESHOLD_=65536`, which
//! turns glibc's dynamic thresholds off: every temporary of 128 KiB or more
//! is then mapped, faulted in page by page and unmapped again. A brake map's
//! points took 1.8 to 4 times as long in a worker as in the serial run, a
//! third of the worker's time in the kernel (116 000 page faults a second).

/// Sets the mmap threshold to 32 MiB and the trim threshold to 64 MiB: the
/// values glibc's dynamic thresholds reach by themselves (their ceiling on
/// 64-bit systems). No effect on results: only where freed memory goes.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn keep_freed_memory() {
    // SAFETY: mallopt changes the allocator's parameters under its own lock
    // and accepts any value (it returns 0 for one it refuses).
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 64 << 20);
    }
}

/// Other allocators are left as they are.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn keep_freed_memory() {}

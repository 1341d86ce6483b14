//! Heap settings for the analysis: freed memory stays in the process.
//!
//! Each analysed frame allocates and frees a few MB of columns (network, faces, quadrons, table
//! pages), a few frames at a time per worker. glibc's malloc hands the free top of a thread's
//! heap back to the kernel once it exceeds the trim threshold, and serves blocks above the mmap
//! threshold by `mmap` — and both thresholds adapt to the largest block freed so far, i.e. to
//! exactly these per-frame columns. The next frame then faults the same pages in again, zeroed
//! by the kernel: half of the ≈ 21 000 page faults of `cells analyze` on the 400-frame bench
//! file (the other half map in the recording). [`keep_freed_memory`] fixes both thresholds
//! high, so the columns of one frame reuse the memory of the previous one. The footprint stays
//! what the pipeline holds at its peak (a few frames per worker).
//!
//! A worker's arena (a heap of its own, at most 64 MiB) is made writable piece by piece as it
//! grows, one `mprotect` per growth: ≈ 500 calls per worker on the 400-frame bench file, where
//! each arena grows to ≈ 24 MB. With a top pad of 64 MiB the whole heap is made writable when it
//! is created (2 calls per worker; `strace -c`: 1021 → 12 calls). That reserves address space
//! only: a page still becomes resident when it is first written.

/// Keep freed memory for reuse instead of returning it to the kernel (glibc; elsewhere a no-op).
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // 32 MiB is glibc's largest mmap threshold on 64-bit targets; blocks above it (none per
        // frame) are still mapped and unmapped on their own
        const MMAP_THRESHOLD: libc::c_int = 32 << 20;
        const TRIM_THRESHOLD: libc::c_int = 256 << 20;
        const TOP_PAD: libc::c_int = 64 << 20;
        // SAFETY: mallopt only sets allocator parameters; it is called before any worker thread
        // exists, with parameters and values glibc documents.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
            libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
            libc::mallopt(libc::M_TOP_PAD, TOP_PAD);
        }
    }
}

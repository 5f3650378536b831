//! How the process's heap treats a freed trace: kept for the next case instead of given back
//! to the kernel. A case's trace is one large block per column (a 45 s tractor case at 1 ms:
//! 52 columns of 360 kB); glibc's defaults hand blocks that large back to the kernel when
//! freed and take fresh pages for the next, so every case of a suite (and every repeat of a
//! `perf` figure) paid the kernel for zeroed pages again: a sixth of a tractor case's time.

/// Blocks up to 32 MiB (the most glibc takes on 64-bit; a column of an hour at 1 ms) come
/// from the heap, and the heap keeps up to 1 GiB it no longer uses (the largest suites'
/// traces, several at once on parallel jobs, fit below it). Where glibc refuses the first,
/// the second is not set either (it alone would turn off glibc's own adaptive threshold).
pub fn keep_freed_pages() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets the allocator's thresholds; it is called before any other
    // thread exists, and a refused setting (return 0) leaves glibc's defaults.
    unsafe {
        if libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20) == 1 {
            libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        }
    }
}

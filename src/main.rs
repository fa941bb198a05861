//! The `modescope` binary: parse arguments, run, map errors to exit code 2.

use std::process::ExitCode;

fn main() -> ExitCode {
    match modescope::cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that closed the pipe early (`| head`) is not an error.
        Err(e) if modescope::cli::output::is_closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// mimalloc, asking the kernel to back each large block (several MiB:
/// factors, Krylov spaces, mode shapes of a large model) with 2 MiB pages
/// where it allows them on request (Linux transparent huge pages in
/// `madvise` mode): one page fault per 2 MiB instead of per 4 KiB.
/// mimalloc keeps freed memory for the next block where the system
/// allocator hands every block above 32 MiB back to the kernel, which
/// zeroes it again on the next touch: on the 10 000-tile lattice
/// 45 700 page faults become 4 700 and the process's CPU time falls by a
/// tenth. Elsewhere mimalloc as it is.
#[global_allocator]
#[cfg(not(target_os = "linux"))]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// See the other platforms' allocator.
#[cfg(target_os = "linux")]
#[global_allocator]
static ALLOCATOR: large_pages::LargePages = large_pages::LargePages;

#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
mod large_pages {
    use std::alloc::{GlobalAlloc, Layout};

    use mimalloc::MiMalloc as Inner;

    /// mimalloc with large blocks hinted for huge pages.
    pub struct LargePages;

    /// Blocks from this size on are hinted, bytes.
    const LARGE_BLOCK: usize = 4 << 20;

    const HUGE_PAGE: usize = 2 << 20;

    fn hint(p: *mut u8, size: usize) {
        if size < LARGE_BLOCK || p.is_null() {
            return;
        }
        let start = (p as usize).next_multiple_of(HUGE_PAGE);
        let end = (p as usize + size) / HUGE_PAGE * HUGE_PAGE;
        if end > start {
            // SAFETY: the range lies inside the block just allocated; the
            // advice changes how it is backed, not its contents (a refusal
            // leaves it as it was, so the result is not needed).
            unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
        }
    }

    // SAFETY: every call is passed to mimalloc unchanged.
    unsafe impl GlobalAlloc for LargePages {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            let p = unsafe { Inner.alloc(l) };
            hint(p, l.size());
            p
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            let p = unsafe { Inner.alloc_zeroed(l) };
            hint(p, l.size());
            p
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            unsafe { Inner.dealloc(p, l) };
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
            let q = unsafe { Inner.realloc(p, l, new) };
            hint(q, new);
            q
        }
    }
}

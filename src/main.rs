//! The `modescope` binary: parse arguments, run, map errors to exit code 2.

use std::process::ExitCode;

fn main() -> ExitCode {
    small_pages_only();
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

/// mimalloc: freed blocks stay with the process for the next one (the
/// system allocator hands every block above 32 MiB back to the kernel,
/// which zeroes it again on the next touch).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Turns transparent huge pages off for this process (Linux; elsewhere
/// nothing), which mimalloc otherwise asks for on its arenas.
///
/// Under a hypervisor that takes back the guest's free memory (free page
/// reporting, which reports whole 2 MiB blocks a few seconds after they
/// are freed) a huge page it took back costs 7–8 ms at its first touch,
/// against 0.06 ms for one it still backs; 4 KiB pages come from smaller
/// free blocks, which it never takes, at about 1.3 ms per 2 MiB. On the
/// 10 000-tile lattice (440–470 MB touched), `solve --modes 20 --json`
/// after a few idle seconds took 1.5–2.3 s with huge pages and 0.9–1.2 s
/// without, in every one of six interleaved pairs; run after run, huge
/// pages took 0.63–0.71 s while the pages they freed were still backed.
/// Keeping huge pages only where a probe at start found them quick did
/// not pay: memory freed as small pages does not come back as backed huge
/// pages, so after one slow probe every later run chose small pages too.
fn small_pages_only() {
    #[cfg(target_os = "linux")]
    #[allow(unsafe_code)]
    // SAFETY: sets a flag of this process and touches no memory; a refusal
    // (an older kernel) leaves the pages as they were.
    unsafe {
        libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0);
    }
}

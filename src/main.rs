//! The `modescope` binary: parse arguments, run, map errors to exit code 2.

use std::process::ExitCode;

fn main() -> ExitCode {
    match modescope::cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

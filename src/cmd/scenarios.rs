//! `yawc scenarios`: list the built-in scenarios, one line each.

use std::process::ExitCode;

pub fn run() -> ExitCode {
    eprintln!("error: `yawc scenarios` is not built yet");
    ExitCode::from(1)
}

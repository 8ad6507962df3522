//! `yawc build FILE --out DIR`: generate a standalone `no_std` controller crate.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The strategy file.
    pub file: PathBuf,
    /// Directory of the generated crate (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Where the generated Cargo.toml finds yawc-runtime (default: this checkout's runtime/).
    #[arg(long)]
    pub runtime_path: Option<PathBuf>,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc build` is not built yet");
    ExitCode::from(1)
}

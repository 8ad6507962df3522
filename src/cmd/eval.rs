//! `yawc eval FILE --fuzzy NAME`: CSV of inputs on stdin → CSV of outputs on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The strategy file.
    pub file: PathBuf,
    /// Name of the fuzzy system to evaluate.
    #[arg(long)]
    pub fuzzy: String,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc eval` is not built yet");
    ExitCode::from(1)
}

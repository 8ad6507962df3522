//! `yawc check FILE... [--ir]`: parse and check strategies, render diagnostics.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print the checked IR of each file as JSON on stdout.
    #[arg(long)]
    pub ir: bool,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc check` is not built yet");
    ExitCode::from(1)
}

//! `yawc fmt [--check] FILE...`: rewrite strategies in the canonical layout.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to format.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Do not write; exit 1 and name every file whose layout differs.
    #[arg(long)]
    pub check: bool,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc fmt` is not built yet");
    ExitCode::from(1)
}

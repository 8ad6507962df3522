//! `yawc report [--out DIR] [FILE...]`: the paper's comparison as a Markdown report with plots.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files (default: the three strategies in strategies/).
    pub files: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc report` is not built yet");
    ExitCode::from(1)
}
